"""The switching suspension: a valve that connects the spring to the reservoir through one of
several pipes (or closes), driven by a controller (Nieto et al. 2008, section 5).

Physics. The states are those of :mod:`airspring.solvers.simulate` on the suspension's rig: the mass
rig (x, v and the two air masses) or, for a suspension with ``[wheel]``, the quarter car (body
and wheel, :class:`airspring.model.rigs.QuarterCarRig`, the road as its input and the road's
velocity as the core's input rate ``edot``); the valve changes only the connection between the chambers (each position is the model core of
that pipe, :class:`airspring.model.core.Model`; a closed valve is the connection's valve shut; on a
network, :func:`network_positions`, each position is the one core with its connections' open
factors: a volume switched in or out, the stiffness switched),
applied to whatever pressure difference the switch meets, so air mass is conserved through every
switch exactly. The positions' laws must have the same states.

Integration. One stiff solver (Radau) steps through the run; at every control instant (period
``control_period``) the controller reads what a real controller could measure, interpolated from
the solver's dense output, and picks the valve position. When the position changes, the solver is
restarted at that instant from the interpolated state, so each stretch of constant valve position
is integrated as a smooth problem. On the compiled engine (``SolverOptions(engine="auto")``, the
default, where every position's model is on the compiled path,
:func:`airspring.model.compiled.unsupported`) the solver is SUNDIALS CVODE over the positions'
compiled right-hand sides, stepped from one control instant or output time to the next and
restarted at a switch; ``engine="scipy"`` keeps scipy's Radau or BDF over the Python core.

What the controller measures (:class:`~airspring.control.controllers.Measurement`): the input
(base displacement; on the quarter car the road height under the tyre), the mass's (the body's)
displacement, velocity and acceleration, and the spring's deflection z - z0 (on the quarter car
the suspension travel x - x_w, what the height sensor of a levelling valve reads). The rules'
frequency estimates and PSDs are of the input, as the linear transmissibility their thresholds
come from is the response to it; the travel is offered as the relative displacement, not used as
the rules' input: it is already filtered by the suspension and by the valve's own choice.

The controllers (:class:`~airspring.control.controllers.KnownFrequency`,
:class:`~airspring.control.controllers.ZeroCrossingFrequency`,
:class:`~airspring.control.controllers.PSDRule`, ...) live in :mod:`airspring.control.controllers`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..control.controllers import Controller, Measurement
from ..errors import InputError, SimulationError
from ..model.problem import Problem
from ..model.suspension import Suspension
from ..diagnostics.connection_notes import connection_notes
from ..diagnostics.validity import flow_numbers, regime as flow_regime, validity_notes, warn as warn_validity
from ..signals.excitation import Excitation
from .simulate import NonlinearModel, SimulationResult, SolverOptions
from .switching_c import stop_schedule, too_close

__all__ = ["SwitchingResult", "simulate_switching", "valve_positions", "network_positions", "position_models",
           "strategy_pipes", "CLOSED"]

CLOSED = "closed"


def valve_positions(suspension: Suspension, closed: bool = False) -> tuple[str, ...]:
    """Valve positions of a suspension: its pipes by name (and ``"closed"``)."""
    if suspension.reservoir is None or not suspension.pipes:
        raise InputError("a switching valve needs a reservoir and at least one pipe")
    names = tuple(p.name for p in suspension.pipes)
    return names + ((CLOSED,) if closed else ())


def network_positions(suspension: Suspension, valves=None) -> dict:
    """The valve positions of a network (``[chambers.*]``, ``[connections.*]``): every open/closed
    combination of the valves of the connections ``valves`` (default: all of the network's
    connections), each as ``{connection: open factor}`` of every connection (the others keep their
    config's valve). Named by the valves open, joined by ``+`` (``"closed"``: none open), fewest
    open first: for the three-chamber spring ``closed``, ``valve_small``, ``valve_large``,
    ``valve_small+valve_large``."""
    from itertools import combinations

    net = suspension.network
    if net is None or not net.connections:
        raise InputError("network valve positions need a network with connections ([chambers.*], [connections.*])")
    names = [c.name for c in net.connections]
    valves = list(names if valves is None else valves)
    for v in valves:
        if v not in names:
            raise InputError(f"valve {v!r}: no such connection; connections: {', '.join(names)}")
    if len(set(valves)) != len(valves) or not valves:
        raise InputError(f"valves = {valves!r}: must name one or more different connections")
    base = {c.name: c.open_factor for c in net.connections}
    out = {}
    for k in range(len(valves) + 1):
        for opened in combinations(valves, k):
            out["+".join(opened) if opened else CLOSED] = {**base, **{v: (1.0 if v in opened else 0.0)
                                                                      for v in valves}}
    return out


def _network_models(suspension: Suspension, rig: str, positions) -> tuple[tuple[str, ...], list]:
    """:func:`position_models` of network positions ``{name: {connection: open factor}}``: one
    model core (built once), each position that core with its connections' open factors
    (:meth:`~airspring.model.core.Model.with_open`); the same states in all, so the air masses are
    carried through a switch and a closed valve isolates its volume's air, at its pressure."""
    net = suspension.network
    if net is None:
        raise InputError("valve positions as open factors need a network ([chambers.*], [connections.*])")
    names = [c.name for c in net.connections]
    positions = dict(positions)
    if not positions:
        raise InputError("positions: give at least one valve position")
    problem = Problem([suspension], rig)
    models = []
    for pname, factors in positions.items():
        m = NonlinearModel(problem.select([0]))
        for conn, o in dict(factors).items():
            if conn not in names:
                raise InputError(f"position {pname!r}: connection {conn!r}: no such connection; connections: "
                                 f"{', '.join(names)}")
            if not (isinstance(o, (int, float)) and 0.0 <= float(o) <= 1.0):
                raise InputError(f"position {pname!r}: open factor of {conn!r} = {o!r}: must be in [0, 1]")
            m.core = m.core.with_open(names.index(conn), float(o))
        models.append(m)
    return tuple(str(p) for p in positions), models


def position_models(suspension: Suspension, rig: str, closed: bool = False,
                    positions=None) -> tuple[tuple[str, ...], list]:
    """The valve positions (:func:`valve_positions`) and a :class:`NonlinearModel` of each on
    ``rig``: the suspension with that pipe (``"closed"``: the first pipe's, its valve shut), all
    with the same states (else :class:`InputError`, naming the pipe).

    ``positions`` (a network's, ``{name: {connection: open factor}}``, :func:`network_positions`):
    each position is the network's one model core with those open factors instead."""
    if positions is not None:
        return _network_models(suspension, rig, positions)
    positions = valve_positions(suspension, closed)
    first = suspension.with_pipe(positions[0])
    # one problem of the valve positions: a model core per structure, built once
    problem = Problem([first if name in (CLOSED, positions[0]) else suspension.with_pipe(name) for name in positions],
                      rig)
    models = []
    for j, name in enumerate(positions):
        m = NonlinearModel(problem.select([j]))
        if name == CLOSED:
            m.core = m.core.with_open(0, 0.0)
        if models and m.state_names != models[0].state_names:
            raise InputError(f"pipe {name!r}: its flow law has states {m.state_names}, pipe {positions[0]!r} "
                             f"has {models[0].state_names}; a valve switches between pipes of one kind of law")
        models.append(m)
    return positions, models


def strategy_pipes(suspension: Suspension) -> tuple[str, str]:
    """The paper's pair: (smallest-C_r pipe, largest-C_r pipe); a law without a C_r by its
    equivalent one (:func:`airspring.model.linear.equivalent_restriction`)."""
    from ..model.linear import equivalent_restriction

    pipes = sorted(suspension.pipes, key=lambda p: equivalent_restriction(p, suspension))
    if len(pipes) < 2:
        raise InputError(f"the switching strategy needs at least two pipes, got {len(pipes)}")
    return pipes[0].name, pipes[-1].name


@dataclass
class SwitchingResult:
    """A run of the switching suspension.

    Attributes
    ----------
    result : SimulationResult
        The time history (x, y, z, pressures, force, mass flow, air mass ...).
    valve : ndarray of int
        Valve position index at each output time.
    positions : tuple of str
    switch_times : ndarray
        Times of the switches [s].
    estimate_t, estimate : ndarray
        The controller's estimate over time (frequency [Hz] or PSD score), for its delay.
    notes : list of str
        The messages of ``validity``.
    validity : list of ValidityNote
        Where the run left the model's validity (:mod:`airspring.diagnostics.validity`).
    """

    result: SimulationResult
    valve: np.ndarray
    positions: tuple
    switch_times: np.ndarray
    estimate_t: np.ndarray
    estimate: np.ndarray
    notes: list = field(default_factory=list)
    validity: list = field(default_factory=list)

    @property
    def switches(self) -> int:
        return int(self.switch_times.size)

    def to_dict(self) -> dict:
        """The one JSON shape: the time history's (:meth:`SimulationResult.to_dict`) with the
        ``valve`` position over ``time_s``, ``positions``, ``switch_times_s`` and ``switches``."""
        d = self.result.to_dict()
        d["result"] = "switching"
        run = next(iter(d["pipes"].values()))
        run["valve"] = [int(v) for v in self.valve]
        d.update(positions=[str(p) for p in self.positions], switch_times_s=[float(t) for t in self.switch_times],
                 switches=self.switches)
        d["units"].update(valve="1", switch_times_s="s", switches="1")
        return d

    def to_csv(self, path) -> None:
        """Write ``time_s, [x_m, y_m,] z_m, ps_pa, pr_pa, force_n, valve``, atomically."""
        from ..io.results import write_table

        r = self.result
        cols = {"time_s": r.t}
        if r.x is not None:
            cols.update(x_m=r.x, y_m=r.y)
        cols.update(z_m=r.z, ps_pa=r.ps, pr_pa=r.pr, force_n=r.force, valve=np.asarray(self.valve))
        write_table(path, cols)

    def table(self) -> str:
        """The run's summary (:meth:`SimulationResult.table`) and its switches."""
        return self.result.table() + f"\n{self.switches} switches between {', '.join(map(str, self.positions))}"

    def plot(self, path=None, *, title: str | None = None):
        """Displacements and the valve against time (:func:`airspring.plotting.runs.plot_switching`)."""
        from ..plotting.runs import plot_switching

        return plot_switching(self, path=path, title=title)


def simulate_switching(suspension: Suspension, excitation: Excitation, duration: float,
                       controller: Controller, *, control_period: float = 0.005, closed_position: bool = False,
                       t_eval=None, n_points: int | None = None, options: SolverOptions = SolverOptions(rtol=1e-7),
                       warn: bool = True, name: str = "switching", positions=None) -> SwitchingResult:
    """Simulate the mass rig (or, with ``[wheel]``, the quarter car) with a valve switching
    between the suspension's pipes.

    Parameters
    ----------
    suspension : Suspension
        A sprung mass with a reservoir and the pipes the valve chooses from; with ``[wheel]`` it
        runs on the quarter car.
    excitation : Excitation
        Base displacement y(t) [m] (the road height on the quarter car).
    duration : float
        [s].
    controller : Controller
    control_period : float
        Controller sampling period [s].
    closed_position : bool
        Offer a closed valve as a position too.
    t_eval : array_like, optional
        Output times [s]; default ``n_points`` (or 200 per second) uniform points.
    options : SolverOptions
        Tolerances, the engine and, on the scipy engine, the method (Radau or BDF; LSODA is not
        offered here).
    warn : bool
        Issue :class:`~airspring.errors.ValidityWarning` (one a kind) when the run leaves laminar flow or the stroke
        (or hits a stop, or the tyre leaves the road).
    name : str
        The run's name (of its result and in its validity notes).
    positions : dict or None
        A network's valve positions ``{name: {connection: open factor}}``
        (:func:`network_positions`: e.g. the volume states of a three-chamber spring); None: the
        pipes between spring and reservoir (:func:`valve_positions`).

    Returns
    -------
    SwitchingResult
    """
    run_name = name  # (``name`` names valve positions below)
    if suspension.mass is None:
        raise InputError("the switching suspension runs on the mass rig or the quarter car: load.mass is not set")
    rig = "quarter" if suspension.is_quarter_car else "mass"
    from scipy.integrate import BDF, Radau  # here: loading scipy.integrate costs start-up

    stepper = {"Radau": Radau, "BDF": BDF}.get(options.method)
    if stepper is None:
        raise InputError(f"options.method = {options.method!r}: the switching engine steps with Radau or BDF")
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration = {duration} s: must be > 0")
    if not 0 < control_period <= duration:
        raise InputError(f"control_period = {control_period} s: must be in (0, duration]")
    positions, models = position_models(suspension, rig, closed_position, positions)
    by_pipe = suspension.network is None  # positions are pipes (their flow numbers checked below)
    model = models[0]
    if t_eval is None:
        n = n_points or int(round(200 * duration)) + 1
        t_eval = np.linspace(0.0, duration, n)
    t_eval = np.asarray(t_eval, float)
    pos = controller.reset(positions, control_period, excitation)
    scales = model.scales()
    atol = options.atol * scales
    max_step = min(options.max_step or math.inf, excitation.max_step(), control_period * 4)
    lo, hi = model.spring.physical_range
    bps = [p for p in excitation.breakpoints(0.0, duration)]

    def make_solver(t0, u0, pos_):
        model = models[pos_]
        t_bound = next((b for b in bps if b > t0 + 1e-12), duration)
        d = 1e-10 * max(t_bound - t0, 1e-9)
        lo_t, hi_t = t0 + d, t_bound - d

        def ex(t):
            return float(excitation(min(max(t, lo_t), hi_t)))

        def rate(t):  # the input's rate, where a part (a damper) uses it
            return excitation.rate(min(max(t, lo_t), hi_t), lo_t, hi_t) if model.core.uses_input_rate else 0.0

        return stepper(lambda t, u: model.rhs(t, u, ex(t), rate(t)), t0, u0, t_bound, rtol=options.rtol, atol=atol,
                     max_step=min(max_step, t_bound - t0), jac=lambda t, u: model.jac(t, u, ex(t), rate(t))), ex

    lower = model.core.rig.lower_state  # the state the spring's lower end follows (None: the base)
    u = model.equilibrium()
    if _engine(models, options, t_eval) == "compiled":
        U, valve, switch_times, nfev, steps_t, steps_u = _switch_compiled(
            models, excitation, duration, controller, pos, control_period, t_eval, options, max_step, lo, hi, u,
            lower, bps)
        return _finish(suspension, excitation, controller, models, positions, rig, run_name, t_eval, U, valve,
                       switch_times, nfev, steps_t, steps_u, warn, by_pipe)
    t = 0.0
    solver, ex = make_solver(t, u, pos)
    pieces = []  # (t_start, t_end, interpolant, position)
    switch_times = []
    k = 1
    nfev = 0
    steps_t, steps_u = [0.0], [u.copy()]
    while t < duration - 1e-12:
        if solver.status == "finished":
            u = solver.y.copy()
            nfev += solver.nfev
            solver, ex = make_solver(solver.t, u, pos)
            continue
        msg = solver.step()
        if solver.status == "failed":
            raise SimulationError(f"the solver failed at t = {solver.t:.6g} s: {msg}")
        t_old, t_new = solver.t_old, solver.t
        dense = solver.dense_output()
        z_new = float(model.height_from(solver.y, ex(t_new)))
        if not (lo < z_new < hi) or not np.all(np.isfinite(solver.y)):
            raise SimulationError(f"spring height z = {z_new * 1e3:.2f} mm at t = {t_new:.4g} s left the physical "
                                  f"range of the spring laws [{lo * 1e3:.2f} mm, {hi * 1e3:.2f} mm]")
        t_end = t_new
        restarted = False
        while k * control_period <= t_new + 1e-12 and k * control_period <= duration + 1e-12:
            tk = k * control_period
            uk = dense(tk)
            e = ex(tk)
            du = models[pos].rhs(tk, uk, e, excitation.rate(tk) if model.core.uses_input_rate else 0.0)
            m = Measurement(t=tk, base_displacement=e, mass_displacement=float(uk[0]), mass_velocity=float(uk[1]),
                            mass_acceleration=float(du[1]),
                            relative_displacement=float(uk[0] - (e if lower is None else uk[lower])))
            new = int(controller.update(m))
            k += 1
            if new != pos and tk < duration - 1e-12:  # (a decision at the run's end moves nothing)
                pieces.append((t_old, tk, dense, pos))
                pos = new
                switch_times.append(tk)
                nfev += solver.nfev
                solver, ex = make_solver(tk, uk, pos)
                t = tk
                steps_t.append(tk)
                steps_u.append(uk)
                restarted = True
                break
        if restarted:
            continue
        pieces.append((t_old, t_end, dense, pos))
        steps_t.append(t_end)
        steps_u.append(solver.y.copy())
        t = t_end
    nfev += solver.nfev
    # outputs at t_eval from the step interpolants
    U = np.empty((len(u), t_eval.size))
    valve = np.empty(t_eval.size, int)
    starts = np.array([p[0] for p in pieces])
    ends = np.array([p[1] for p in pieces])
    idx = np.clip(np.searchsorted(ends, t_eval, side="left"), 0, len(pieces) - 1)
    for i in np.unique(idx):
        sel = idx == i
        U[:, sel] = np.atleast_2d(pieces[i][2](t_eval[sel])).reshape(len(u), -1)
        valve[sel] = pieces[i][3]
    del starts
    return _finish(suspension, excitation, controller, models, positions, rig, run_name, t_eval, U, valve,
                   switch_times, nfev, steps_t, steps_u, warn, by_pipe)


def _finish(suspension, excitation, controller, models, positions, rig, run_name, t_eval, U, valve, switch_times,
            nfev, steps_t, steps_u, warn, by_pipe=True) -> SwitchingResult:
    """The result of a switching run from its states U (n, n_t) at ``t_eval``, the valve there, the
    switch times and the states at the solver's steps (both engines); ``by_pipe`` False (a
    network's positions): the mass flow is each position's model's, no pipe's flow numbers."""
    model = models[0]
    out = model.outputs(t_eval, U, excitation)
    # pipe flow with the valve actually open at each time, and its Reynolds and Mach numbers
    mdot = np.zeros(t_eval.size)
    re = np.full(t_eval.size, np.nan)
    ma = np.full(t_eval.size, np.nan)
    flow_notes = []  # each open pipe's Reynolds and Mach numbers checked against its own law
    for j, name in enumerate(positions):
        sel = valve == j
        if (by_pipe and name == CLOSED) or not np.any(sel):
            re[sel] = ma[sel] = 0.0
            continue
        o_j = models[j].outputs(t_eval[sel], U[:, sel], excitation)
        mdot[sel] = o_j["mass_flow"]
        if not by_pipe:  # a network's valve state: every open connection against its own law
            sig_j = models[j].core.outputs(U[:, sel], excitation(t_eval[sel]))
            flow_notes += connection_notes(run_name, suspension, sig_j, t=t_eval[sel],
                                           at=f"valve state {name!r}")
            continue
        open_j = suspension.with_pipe(name)
        re_j, ma_j = flow_numbers(open_j, o_j["mass_flow"], o_j["ps"], o_j["pr"])
        if re_j is not None:
            re[sel], ma[sel] = re_j, ma_j
            g = flow_regime(open_j, o_j["mass_flow"], o_j["ps"], o_j["pr"], name=run_name)
            flow_notes += validity_notes(run_name, model.spring, [], re_j, ma_j, t=t_eval[sel],
                                         at=f"valve on pipe {name!r}", regime=g,
                                         gamma=suspension.gas.gamma)
    known = bool(np.any(np.isfinite(re) & (re > 0)))  # NaN where the open pipe's diameter is unknown
    out.update(mass_flow=mdot, reynolds=re if known else None, mach=ma if known else None)
    res = SimulationResult(t=t_eval, states=U, success=True, message="ok", nfev=int(nfev), rig=rig,
                           name=run_name, atmospheric_pressure=suspension.gas.atmospheric_pressure,
                           state_names=list(model.state_names), **out)
    z_steps = model.outputs(np.asarray(steps_t, float), np.asarray(steps_u, float).reshape(-1, U.shape[0]).T,
                            excitation)["z"]
    res.validity = flow_notes + validity_notes(
        run_name, model.spring, np.concatenate([res.z, z_steps]), t=np.concatenate([t_eval, np.asarray(steps_t, float)]),
        **({"stop_force": res.signals["stop_force"]} if suspension.stops else {}),
        **({"contact": res.signals["contact"]} if "contact" in res.signals else {}))
    res.notes = [n.message for n in res.validity]
    if warn:
        warn_validity(res.validity, stacklevel=2)
    return SwitchingResult(result=res, valve=valve, positions=positions, switch_times=np.array(switch_times),
                           estimate_t=np.array(controller.log_t), estimate=np.array(controller.log_estimate),
                           notes=list(res.notes), validity=list(res.validity))


def _engine(models, options: SolverOptions, t_eval) -> str:
    """The marching engine of a switching run (:func:`airspring.solvers.simulate.engine_for` of
    every valve position's model: compiled only when all are)."""
    from .simulate import engine_for

    engines = {engine_for(m.core, options, t_eval) for m in models}
    return "compiled" if engines == {"compiled"} else "scipy"


def _switch_compiled(models, excitation, duration, controller, pos, control_period, t_eval, options, max_step, lo,
                     hi, u, lower, bps):
    """The switching run on the compiled engine: SUNDIALS CVODE (BDF) step by step over each
    position's compiled right-hand side and Jacobian (:mod:`airspring.model.compiled`), with the
    same control instants, restarts (at a switch, from the state there, and at the excitation's
    breakpoints) and stroke-limit check (at every control instant and output time, which are
    also the states the validity checks see) as the scipy loop above, and CVODE's tolerances tightened
    as the compiled engine's march (:data:`~airspring.solvers.compiled_march.CVODE_TIGHTEN`).
    Returns ``(U, valve, switch_times, nfev, steps_t, steps_u)``.

    On the C level (:func:`~airspring.solvers.compiled_march.engine_c`: numba cfunc callbacks
    called by SUNDIALS, :func:`~airspring.solvers.switching_c.switch_c`) where the excitation has a compiled form (or is an
    ideal step) and the positions share their assembly; else through scikit-sundae's Python
    callbacks (below). Both make the same CVODE calls: the same numbers."""
    from . import compiled_march as cmarch

    uses_rate = models[0].core.uses_input_rate
    X = cmarch.pack_input(excitation, uses_rate)
    constant = cmarch.scalar_input(excitation)[2]
    lib = cmarch.engine_c()[0] if cmarch.C_LEVEL else None
    if lib is not None and (X is not None or constant):
        from .switching_c import switch_c

        return switch_c(lib, models, excitation, duration, controller, pos, control_period, t_eval, options,
                         max_step, lo, hi, u, lower, bps, X)
    from sksundae.cvode import CVODE

    from ..model.compiled import CompiledModel
    from .compiled_march import CVODE_TIGHTEN, pack_input

    n = u.size
    uses_rate = models[0].core.uses_input_rate
    cms = [CompiledModel(m.core) for m in models]
    X = pack_input(excitation, uses_rate)  # None: the input evaluated in Python
    clip = [0.0, duration]  # the current segment, strictly inside (as the scipy loop's ex(t))
    buf, tmp, Jbuf = np.empty(n), np.empty(n), np.zeros((n, n + 2))
    steps_t, steps_u = [0.0], [u.copy()]

    def inputs(t):
        tt = min(max(t, clip[0]), clip[1])
        return float(excitation(tt)), (excitation.rate(tt, clip[0], clip[1]) if uses_rate else 0.0)

    def make(cm):
        P, kern, kern_at = cm.P, cm.module.evaluate, cm.module.evaluate_at
        if X is not None:
            def rhs(t, yy, yp):
                buf[:] = yy
                kern_at(t, buf, X, P, yp, Jbuf, False)

            def jac(t, yy, yp, JJ):
                buf[:] = yy
                kern_at(t, buf, X, P, tmp, Jbuf, True)
                JJ[:, :] = Jbuf[:, :n]
        else:
            def rhs(t, yy, yp):
                e, ed = inputs(t)
                buf[:] = yy
                kern(buf, e, ed, P, yp, Jbuf, False)

            def jac(t, yy, yp, JJ):
                e, ed = inputs(t)
                buf[:] = yy
                kern(buf, e, ed, P, tmp, Jbuf, True)
                JJ[:, :] = Jbuf[:, :n]

        atol = options.atol * models[0].scales() * CVODE_TIGHTEN
        return CVODE(rhs, method="BDF", rtol=options.rtol * CVODE_TIGHTEN, atol=atol, jacfn=jac,
                     max_step=max_step if math.isfinite(max_step) else 0.0, max_num_steps=10**7)

    solvers: dict = {}
    nfev = 0

    def height(t, yy):
        cm = cms[pos]
        if X is not None:
            return cm.module.height_at(t, yy.copy(), X, cm.P)
        return cm.module.height(yy.copy(), inputs(t)[0], cm.P)
    bounds = sorted({b for b in bps if 0.0 < b < duration} | {duration})

    def start(t0, y0, p):
        """(Re)start CVODE at t0 from y0 on position p, up to the next breakpoint."""
        nonlocal nfev
        for sv in solvers.values():
            nfev += sv[1]
            sv[1] = 0
        t_bound = next((b for b in bounds if b > t0 + 1e-12), duration)
        d = 1e-10 * max(t_bound - t0, 1e-9)
        clip[0], clip[1] = t0 + d, t_bound - d
        if X is not None:
            X[1], X[2] = clip
        if p not in solvers:
            solvers[p] = [make(cms[p]), 0]
        solvers[p][0].init_step(t0, np.asarray(y0, float).copy())
        return solvers[p][0], t_bound

    stops = stop_schedule(t_eval, control_period, duration, bounds)
    U = np.empty((n, t_eval.size))
    valve = np.empty(t_eval.size, int)
    switch_times = []
    t_cur, y = 0.0, u.copy()
    solver, t_bound = start(t_cur, y, pos)
    fresh = True  # no step since the last (re)start (CVODE's first step has a least length)
    with np.errstate(all="ignore"):  # a failed trial step is the solver's to handle
        for tk, kind, i_out in stops:
            if tk > t_cur and not (fresh and too_close(t_cur, tk)):
                try:
                    sol = solver.step(min(tk, t_bound), tstop=t_bound)
                except (ValueError, ZeroDivisionError, FloatingPointError, RuntimeError) as exc:
                    raise SimulationError(f"the solver failed at t in [{t_cur:.6g}, {tk:.6g}] s: {exc}") from None
                solvers[pos][1] = int(sol.nfev)
                yk = np.asarray(sol.y, float).reshape(-1)[-n:]
                # the height checked at every stop (a control instant at least), as the scipy loop at its steps
                z_k = height(tk, yk) if sol.success else math.nan
                if not sol.success or not (lo < z_k < hi) or not math.isfinite(float(np.sum(yk))):
                    z_k = height(t_cur, y) if math.isnan(z_k) else z_k
                    if not lo < z_k < hi:
                        raise SimulationError(f"spring height z = {z_k * 1e3:.2f} mm at t = {tk:.4g} s left the "
                                              f"physical range of the spring laws [{lo * 1e3:.2f} mm, "
                                              f"{hi * 1e3:.2f} mm]")
                    raise SimulationError(f"the solver failed at t in [{t_cur:.6g}, {tk:.6g}] s: "
                                          + (sol.message if not sol.success else "the solution became non-finite"))
                y, t_cur, fresh = yk.copy(), tk, False
                steps_t.append(tk)
                steps_u.append(y)
            if kind == 0:
                U[:, i_out] = y
                valve[i_out] = pos
            elif kind == 1:
                cm = cms[pos]
                if X is not None:  # the input in the kernel too (clamped to the segment as inputs())
                    e = float(cm.module.excitation(tk, X)[0])
                    cm.module.evaluate_at(tk, y.copy(), X, cm.P, tmp, Jbuf, False)
                else:
                    e, _ = inputs(tk)
                    cm.module.evaluate(y.copy(), e, excitation.rate(tk) if uses_rate else 0.0, cm.P, tmp, Jbuf, False)
                m = Measurement(t=tk, base_displacement=e, mass_displacement=float(y[0]), mass_velocity=float(y[1]),
                                mass_acceleration=float(tmp[1]),
                                relative_displacement=float(y[0] - (e if lower is None else y[lower])))
                new = int(controller.update(m))
                if new != pos and tk < duration - 1e-12:  # (a decision at the run's end moves nothing)
                    pos = new
                    switch_times.append(tk)
                    steps_t.append(tk)
                    steps_u.append(y.copy())
                    solver, t_bound = start(tk, y, pos)
                    t_cur, fresh = tk, True
            elif tk >= t_bound - 1e-12 and tk < duration - 1e-12:  # a breakpoint: restart past it
                solver, t_bound = start(tk, y, pos)
                t_cur, fresh = tk, True
    for sv in solvers.values():
        nfev += sv[1]
    return U, valve, switch_times, nfev, steps_t, steps_u
