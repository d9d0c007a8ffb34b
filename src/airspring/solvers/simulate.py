"""Time marching of the nonlinear model: one run or a batch of designs in one stiff solver call.

The model is the one core (:class:`airspring.model.core.Model`): states, right-hand side and
analytic Jacobian come from it (Nieto et al. 2008, eq. 20 corrected; docs/theory.md sections 2, 4, 5). Air
masses are states, so a step of the base moves the spring's volume and its pressure follows
exactly, with no air lost.

A batch of B designs is integrated as one system of B n states with a block-diagonal Jacobian:
the Python overhead per step is paid once, not B times. The solver controls the RMS of the scaled
error over all states; to keep each design's error as small as when integrated alone, the
tolerances are divided by sqrt(B). Designs of different structure (laws, closed or not) are
integrated in separate groups.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SimulationError
from ..model.core import Model
from ..model.problem import Problem, as_problem
from ..model.rigs import analysis_rig
from ..model.suspension import Suspension
from ..diagnostics.validity import flow_numbers, regime as flow_regime, validity_notes, warn as warn_validity
from ..signals.excitation import Excitation
from .simulation_result import SimulationResult, segment_outputs

__all__ = ["NonlinearModel", "SimulationResult", "simulate", "simulate_batch", "SolverOptions", "integrate",
           "march", "make_result", "engine_for", "ENGINES"]


#: The marching engines of :class:`SolverOptions`.
ENGINES = ("auto", "compiled", "scipy")


def engine_for(core: Model, options: "SolverOptions", t_eval=None) -> str:
    """The engine ``options.engine`` resolves to for ``core``: ``"compiled"`` or ``"scipy"``.

    Raises
    ------
    InputError
        For ``engine = "compiled"`` on a model the compiled engine does not cover (naming what).
    """
    if options.engine == "scipy":
        return "scipy"
    from ..model.compiled import unsupported

    why = unsupported(core)
    if why is None:
        import importlib.util

        missing = [m for m in ("numba", "sksundae") if importlib.util.find_spec(m) is None]
        if missing:
            why = f"{' and '.join(missing)} not installed (pip install -e . installs them)"
    if why is None and t_eval is None and core.B > 1:
        why = "a batch without output times"
    if why is None:
        return "compiled"
    if options.engine == "compiled":
        raise InputError(f"engine = 'compiled': not available for this model: {why}; use engine = 'scipy'")
    return "scipy"


@dataclass(frozen=True)
class SolverOptions:
    """Options of the time integration.

    Parameters
    ----------
    method : str
        A stiff-capable :func:`scipy.integrate.solve_ivp` method ("Radau", "BDF", "LSODA").
    rtol : float
        Relative tolerance [-].
    atol : float
        Absolute tolerance relative to each state's scale [-] (:meth:`Model.scales`: 1 mm,
        1 mm * omega_ref, the static air mass of each chamber).
    max_step : float or None
        Largest step [s]; None: from the excitation.
    engine : {"auto", "compiled", "scipy"}
        ``"compiled"``: SUNDIALS CVODE (BDF) over the compiled right-hand side and Jacobian
        (:mod:`airspring.solvers.compiled_march`; ``method`` is then not used); ``"scipy"``:
        :func:`scipy.integrate.solve_ivp` with ``method`` over the Python core, the reference
        engine; ``"auto"`` (default): compiled where the model's structure is on the compiled
        path (:func:`airspring.model.compiled.unsupported`) and output times are given for a
        batch, else scipy.
    """

    method: str = "Radau"
    rtol: float = 1e-8
    atol: float = 1e-10
    max_step: float | None = None
    engine: str = "auto"

    def __post_init__(self) -> None:
        if self.method not in ("Radau", "BDF", "LSODA"):
            raise InputError(f"method = {self.method!r}: must be a stiff solver, one of Radau, BDF, LSODA")
        if self.engine not in ENGINES:
            raise InputError(f"engine = {self.engine!r}: must be one of {', '.join(ENGINES)}")
        if not 0 < self.rtol < 1:
            raise InputError(f"rtol = {self.rtol!r}: must be in (0, 1)")
        if not 0 < self.atol < 1:
            raise InputError(f"atol = {self.atol!r}: must be in (0, 1)")


class NonlinearModel:
    """The core model of one single-pipe suspension, with the one-design calling convention of
    :func:`scipy.integrate.solve_ivp` (states of shape (n,), a scalar input).

    Parameters
    ----------
    suspension : Suspension, Problem or Model
        A single pipe or a closed spring (a problem or built core of one design: its rig is used).
    rig : {"mass", "stiffness", "quarter"} or Rig subclass
    """

    def __init__(self, suspension, rig: str = "mass") -> None:
        self.suspension, self.core = as_problem(suspension, rig).single()
        self.rig = self.core.rig.name
        self.spring = self.suspension.spring
        self.closed = self.suspension.is_closed
        self.state_names = list(self.core.state_names)

    def equilibrium(self) -> np.ndarray:
        """The static equilibrium state (n,)."""
        return self.core.equilibrium()[0]

    def scales(self) -> np.ndarray:
        """Typical magnitude of each state (n,)."""
        return self.core.scales()[0]

    def rhs(self, t: float, u, e: float, edot: float = 0.0) -> np.ndarray:
        """du/dt at time t [s], state u (n,), input e [m] (y, or z - z0 on the stiffness rig) and
        its rate edot [m/s]."""
        return self.core.evaluate(np.asarray(u, float)[None, :], np.array([e], float), edot=np.array([edot]),
                                  want_signals=False).rates[0]

    def jac(self, t: float, u, e: float, edot: float = 0.0) -> np.ndarray:
        """The analytic Jacobian d(du/dt)/du (n, n)."""
        return self.core.evaluate(np.asarray(u, float)[None, :], np.array([e], float), edot=np.array([edot]),
                                  jacobian=True, want_signals=False).jacobian[0]

    def height_from(self, u, e: float) -> float:
        """Spring height z [m] from state u and input e [m]."""
        return float(self.core.height(np.asarray(u, float)[None, :], np.array([e], float))[0])

    def outputs(self, t, U, excitation: Excitation) -> dict:
        """Physical signals along a trajectory U (n, n_t) at times t."""
        t = np.asarray(t, float)
        edot = None
        if self.core.uses_input_rate:  # vectorised where the excitation has it (Excitation.rates)
            edot = (excitation.rates(t) if hasattr(excitation, "rates")
                    else np.array([excitation.rate(float(tt)) for tt in t]))
        return _signals(self.core, self.suspension, U, excitation(t), edot)


#: Signals of the force elements and the quarter car kept in ``SimulationResult.signals``.
EXTRA_SIGNALS = ("air_force", "damper_force", "stop_force", "friction_force", "rubber_force", "element_force", "a",
                 "x_w", "v_w", "travel", "tyre_force", "contact", "emergency_deflection")


def _signals(core: Model, suspension: Suspension, U, e, edot=None) -> dict:
    sig = core.outputs(U, e, edot)
    re, ma = flow_numbers(suspension, sig["mass_flow"], sig["ps"], sig["pr"])
    out = {k: sig.get(k) for k in ("x", "v", "y")}  # the mass rig's; None on the stiffness rig
    out.update({k: sig[k] for k in ("z", "ps", "pr", "force", "mass_flow", "air_mass")})
    out.update(reynolds=re, mach=ma, ts=sig.get("ts"), tr=sig.get("tr"))
    out["signals"] = {k: sig[k] for k in EXTRA_SIGNALS if k in sig}
    return out


def describe_excitation(ex) -> str:
    """``"a Sine excitation (amplitude = 5 mm, frequency = 1 Hz)"``: the input a failure is under."""
    parts = []
    for field, scale, unit in (("amplitude", 1e3, "mm"), ("size", 1e3, "mm"), ("frequency", 1.0, "Hz"),
                               ("f0", 1.0, "Hz"), ("f1", 1.0, "Hz"), ("f_min", 1.0, "Hz"), ("f_max", 1.0, "Hz"),
                               ("rise_time", 1.0, "s"), ("duration", 1.0, "s")):
        v = getattr(ex, field, None)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            parts.append(f"{field} = {v * scale:.4g} {unit}")
    return f"a {type(ex).__name__} excitation" + (f" ({', '.join(parts)})" if parts else "")



def march(core: Model, excitations, t_span, u0, *, options: SolverOptions = SolverOptions(), t_eval=None,
          names=None):
    """Integrate the B designs of ``core`` together from states ``u0`` (B, n) over ``t_span`` [s],
    restarting at every breakpoint of the excitations.

    Parameters
    ----------
    core : Model
    excitations : list of Excitation
        One per design (the same object may repeat; each distinct one is evaluated once a call).
    t_span : (float, float)
    u0 : array_like, (B, n)
    options : SolverOptions
        Tolerances as for one design (divided by sqrt(B) inside on the scipy engine); the engine
        (:func:`engine_for`).
    t_eval : array_like, optional
        Output times; default: the solver's steps.
    names : list of str, optional
        Design names for messages.

    Returns
    -------
    tuple
        ``(t, U, nfev, steps, u_end)``: U (B, n, n_t), ``steps = (t_steps, U_steps)`` the states
        at every step the solver took (B, n, n_s), and the final states (B, n).

    Raises
    ------
    SimulationError
        If the solver fails, the solution becomes non-finite, or a spring height leaves the
        physical range of the spring laws (at a crossing, or at once after a jump of the input).
    """
    B, n = core.B, core.n
    exc_list: list[Excitation] = []
    exc_index = np.empty(B, int)
    for b, ex in enumerate(excitations):
        for k, known in enumerate(exc_list):
            if known is ex or known == ex:
                exc_index[b] = k
                break
        else:
            exc_list.append(ex)
            exc_index[b] = len(exc_list) - 1
    names = names or [s.name for s in core.suspensions]
    t0, t1 = map(float, t_span)
    bps = sorted({t0, t1, *[p for ex in exc_list for p in ex.breakpoints(t0, t1)]})
    shrink = 1.0 / math.sqrt(B)
    atol = (options.atol * shrink * core.scales()).ravel()
    rtol = options.rtol * shrink
    max_step = options.max_step or min(ex.max_step() for ex in exc_list)
    lo, hi = core.height_limits

    def inputs(t, clip):
        tt = min(max(t, clip[0]), clip[1])
        return np.array([float(ex(tt)) for ex in exc_list])[exc_index]

    def input_rates(t, clip):  # the excitations' derivatives, where a part uses them
        if not core.uses_input_rate:
            return None
        tt = min(max(t, clip[0]), clip[1])
        return np.array([ex.rate(tt, *clip) for ex in exc_list])[exc_index]

    def outside(k, z, t):
        err = SimulationError(
            f"pipe {names[k]!r}: spring height z = {z * 1e3:.2f} mm at t = {t:.4g} s left the physical range "
            f"of the spring laws [{lo[k] * 1e3:.2f} mm, {hi[k] * 1e3:.2f} mm] (volume or area would be <= 0) "
            f"under {describe_excitation(excitations[k])}; reduce the excitation or widen the characterization")
        # for the callers that know which input drove it there (amplitude, step size)
        err.outside = {"pipe": names[k], "height": float(z), "time": float(t),
                       "range": (float(lo[k]), float(hi[k]))}
        return err

    def failed(when: str, why) -> SimulationError:
        shown = ", ".join(repr(x) for x in names[:4]) + (f" and {B - 4} more" if B > 4 else "")
        under = "; ".join(dict.fromkeys(describe_excitation(ex) for ex in exc_list[:4]))
        return SimulationError(f"the solver failed at {when} for pipe{'s' if B > 1 else ''} {shown} under "
                               f"{under}: {why}")

    if engine_for(core, options, t_eval) == "compiled":
        from .compiled_march import march_compiled

        return march_compiled(core, list(excitations), t_span, u0, options=options, t_eval=t_eval,
                              outside=outside, failed=failed)
    from scipy import sparse
    from scipy.integrate import solve_ivp

    outs, steps_t, steps_y = [], [], []
    nfev = 0
    y = np.asarray(u0, float).reshape(B * n)
    t_eval = None if t_eval is None else np.asarray(t_eval, float)
    for a, b in zip(bps[:-1], bps[1:]):
        if b <= a:
            continue
        # inside a segment the excitation is smooth: evaluate it strictly inside, so that a jump at
        # a breakpoint is never smeared into the neighbouring segment
        d = 1e-10 * (b - a)
        clip = (a + d, b - d)
        z = core.height(y.reshape(B, n), inputs(a, clip))
        bad = (z <= lo) | (z >= hi)
        if np.any(bad):
            k = int(np.argmax(bad))
            raise outside(k, z[k], a)

        def f(t, yy, _c=clip):
            return core.evaluate(yy.reshape(B, n), inputs(t, _c), edot=input_rates(t, _c),
                                 want_signals=False).rates.ravel()

        def jac(t, yy, _c=clip):
            J = core.evaluate(yy.reshape(B, n), inputs(t, _c), edot=input_rates(t, _c), jacobian=True,
                              want_signals=False).jacobian
            if B == 1:
                return J[0]
            if B <= 16:  # small: a dense LU is cheaper than a sparse one
                out = np.zeros((B * n, B * n))
                for k in range(B):
                    out[k * n:(k + 1) * n, k * n:(k + 1) * n] = J[k]
                return out
            return sparse.block_diag(list(J), format="csc")

        def event(t, yy, _c=clip):
            zz = core.height(yy.reshape(B, n), inputs(t, _c))
            return float(np.min(np.minimum(zz - lo, hi - zz)))

        event.terminal = True
        try:
            with np.errstate(all="ignore"):
                sol = solve_ivp(f, (a, b), y, method=options.method, rtol=rtol, atol=atol,
                                max_step=min(max_step, b - a), jac=jac, events=[event], dense_output=True)
        except (ValueError, ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError) as exc:
            raise failed(f"t in [{a:.6g}, {b:.6g}] s", exc) from None
        nfev += sol.nfev
        if sol.status == 1:
            te = float(sol.t_events[0][0])
            zz = core.height(sol.y_events[0][0].reshape(B, n), inputs(te, clip))
            k = int(np.argmin(np.minimum(zz - lo, hi - zz)))
            raise outside(k, zz[k], te)
        if not sol.success:
            raise failed(f"t = {sol.t[-1]:.6g} s", sol.message)
        if not np.all(np.isfinite(sol.y)):
            raise failed(f"t <= {b:.6g} s", "the solution became non-finite")
        if t_eval is not None:
            keep = segment_outputs(t_eval, a, b, t1)
            if keep.size:
                outs.append((keep, np.atleast_2d(sol.sol(keep)).reshape(B * n, -1)))
        else:
            outs.append((sol.t, sol.y))
        steps_t.append(sol.t)
        steps_y.append(sol.y)
        y = sol.y[:, -1].copy()
    t = np.concatenate([o[0] for o in outs]) if outs else np.array([])
    U = (np.concatenate([o[1] for o in outs], axis=1) if outs else np.zeros((B * n, 0))).reshape(B, n, -1)
    steps = (np.concatenate(steps_t), np.concatenate(steps_y, axis=1).reshape(B, n, -1))
    return t, U, nfev, steps, y.reshape(B, n)


def integrate(model: NonlinearModel, excitation: Excitation, t_span: tuple[float, float], u0,
              *, options: SolverOptions = SolverOptions(), t_eval=None):
    """Integrate one design from state ``u0`` (n,) over ``t_span`` [s] (see :func:`march`).

    Returns ``(t, U, nfev, steps, u_end)`` with U (n, n_t), ``steps = (t_steps, U_steps)`` and the
    final state (n,).
    """
    t, U, nfev, (st, su), u_end = march(model.core, [excitation], t_span, np.asarray(u0, float)[None, :],
                                        options=options, t_eval=t_eval)
    return t, U[0], nfev, (st, su[0]), u_end[0]


def _check_duration(duration) -> float:
    if not (isinstance(duration, numbers.Real) and not isinstance(duration, bool) and duration > 0
            and math.isfinite(duration)):
        raise InputError(f"duration = {duration} s: must be a number > 0")
    return float(duration)


def simulate(suspension: Suspension, excitation: Excitation, duration: float, *,
             rig: str = "mass", t_eval=None, n_points: int = 2001, initial_state=None,
             options: SolverOptions = SolverOptions(), warn: bool = True) -> SimulationResult:
    """Simulate the nonlinear model from static equilibrium.

    Parameters
    ----------
    suspension : Suspension, Problem or Model
        A single-pipe suspension or closed spring (or a problem or built core of one: its rig used).
    excitation : Excitation
        Base displacement y(t) [m] (mass rig) or height change z(t) - z0 [m] (stiffness rig).
    duration : float
        Simulated time [s], from t = 0.
    rig : {"mass", "stiffness", "quarter"} or Rig subclass
    t_eval : array_like, optional
        Output times [s]; default ``n_points`` uniform points.
    initial_state : array_like, optional
        Start state (default: static equilibrium).
    options : SolverOptions
    warn : bool
        Issue :class:`ValidityWarning` when the run leaves laminar flow or the stroke.

    Returns
    -------
    SimulationResult
    """
    duration = _check_duration(duration)
    analysis_rig(as_problem(suspension, rig).rig)
    model = NonlinearModel(suspension, rig)
    if t_eval is None:
        t_eval = np.linspace(0.0, duration, int(n_points))
    u0 = model.equilibrium() if initial_state is None else np.asarray(initial_state, float)
    t, U, nfev, steps, _ = integrate(model, excitation, (0.0, duration), u0, options=options, t_eval=t_eval)
    return make_result(model, excitation, t, U, nfev, warn=warn, steps=steps)


def simulate_batch(suspensions: "list[Suspension] | Problem", excitations, duration: float, *, rig: str = "mass",
                   t_eval=None, n_points: int = 2001, options: SolverOptions = SolverOptions(),
                   warn: bool = True) -> list[SimulationResult]:
    """Simulate several designs (and/or excitations) together, each from its static equilibrium.

    Parameters
    ----------
    suspensions : list of Suspension, or Problem (its rig and built models used)
        Single-pipe suspensions or closed springs (designs of one structure share a solver call).
    excitations : Excitation or list of Excitation
        One for all, or one per suspension.
    duration : float
        [s].
    rig : {"mass", "stiffness", "quarter"} or Rig subclass
    t_eval : array_like, optional
        Output times [s] (default ``n_points`` uniform points).
    options : SolverOptions
        Tolerances as for one design (scaled internally by 1/sqrt(B)).
    warn : bool

    Returns
    -------
    list of SimulationResult
        In the order of ``suspensions``; the same as :func:`simulate` gives for each, to the
        solver's tolerance.
    """
    problem = as_problem(suspensions, rig)
    analysis_rig(problem.rig)
    suspensions, B = problem.suspensions, len(problem)
    if B == 0:
        return []
    excitations = [excitations] * B if isinstance(excitations, Excitation) else list(excitations)
    if len(excitations) != B:
        raise InputError(f"{len(excitations)} excitations for {B} suspensions: give one, or one each")
    duration = _check_duration(duration)
    t_eval = np.linspace(0.0, duration, int(n_points)) if t_eval is None else np.asarray(t_eval, float)
    results: list[SimulationResult | None] = [None] * B
    found = []
    for idx in problem.groups():
        core = problem.core(idx)
        if engine_for(core, options, t_eval) == "compiled":  # one design at a time, each with its steps
            for i in idx:
                model = NonlinearModel(problem.select([i]))
                t, U, nfev, steps, _ = integrate(model, excitations[i], (0.0, duration), model.equilibrium(),
                                                 options=options, t_eval=t_eval)
                results[i] = make_result(model, excitations[i], t, U, nfev, warn=False, steps=steps)
                found += results[i].validity
            continue
        t, U, nfev, (st, su), _ = march(core, [excitations[i] for i in idx], (0.0, duration), core.equilibrium(),
                                        options=options, t_eval=t_eval)
        for k, i in enumerate(idx):
            model = NonlinearModel(problem.select([i]))
            results[i] = make_result(model, excitations[i], t, U[k], nfev // len(idx), warn=False,
                                     steps=(st, su[k]))
            found += results[i].validity
    if warn:
        warn_validity(found, stacklevel=2)
    return results


def step_numbers(model: NonlinearModel, t, U, excitation: Excitation):
    """``(z, reynolds, mach)`` at the solver's steps ``t`` (states U (n, n_t)): what
    :func:`~airspring.diagnostics.validity.validity_notes` checks there. The spring height from the
    rig alone (its :meth:`~airspring.model.rigs.Rig.height`, the same floats as the outputs'
    ``z``; the excitation evaluated only where the height depends on it); the Reynolds and Mach
    numbers (from the full :meth:`NonlinearModel.outputs`) only where the pipe's diameter makes
    them known (:func:`~airspring.diagnostics.validity.flow_numbers`), else None."""
    t = np.asarray(t, float)
    U = np.asarray(U, float)
    none = np.zeros(0)
    if flow_numbers(model.suspension, none, none, none)[0] is not None:
        o = model.outputs(t, U, excitation)
        return o["z"], o["reynolds"], o["mach"]
    core = model.core
    ur = [U[j] for j in range(core.layout.rig.start, core.layout.rig.stop)]
    z, _, dz_de = core.rig.height(ur, np.zeros(t.size))
    if np.any(np.asarray(dz_de) != 0.0):  # the height depends on the input (not on the quarter car)
        z = core.rig.height(ur, np.asarray(excitation(t), float))[0]
    return np.broadcast_to(np.asarray(z, float), t.shape).copy(), None, None


def make_result(model: NonlinearModel, excitation: Excitation, t, U, nfev, *, warn=True,
                steps=None, name: str | None = None, at: str = "") -> SimulationResult:
    """Wrap states into a :class:`SimulationResult` and check validity, at the output times and,
    given ``steps = (t_steps, U_steps)``, at every solver step as well (``at``: where the run is,
    e.g. ``"2.5 Hz"``, for the validity notes)."""
    out = model.outputs(t, U, excitation)
    res = SimulationResult(t=t, states=U, success=True, message="ok", nfev=int(nfev), rig=model.rig,
                           name=name or model.suspension.name,
                           atmospheric_pressure=model.suspension.gas.atmospheric_pressure,
                           state_names=list(model.state_names), **out)
    z, re, ma, tt = res.z, res.reynolds, res.mach, t
    if steps is not None and steps[0].size:
        z2, re2, ma2 = step_numbers(model, steps[0], steps[1], excitation)
        z, tt = np.concatenate([z, z2]), np.concatenate([t, steps[0]])
        if re is not None:
            re, ma = np.concatenate([re, re2]), np.concatenate([ma, ma2])
    res.regime = flow_regime(model.suspension, res.mass_flow, res.ps, res.pr, name=res.name)
    res.validity = validity_notes(res.name, model.spring, z, re, ma, t=tt, at=at, regime=res.regime,
                                  gamma=model.suspension.gas.gamma,
                                  stop_force=res.signals["stop_force"] if model.suspension.stops else None,
                                  contact=res.signals.get("contact"))
    res.notes = [n.message for n in res.validity]
    if warn:
        warn_validity(res.validity, stacklevel=3)
    return res
