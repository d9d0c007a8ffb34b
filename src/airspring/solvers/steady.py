"""Periodic steady state of the nonlinear model under sinusoidal excitation, and first harmonics.

The engine behind the nonlinear dynamic stiffness, transmissibility and Carding analyses. The
analyses call :func:`steady_states` (a batch of designs x frequencies); how the steady state is
found is this module's business.

Method "harmonic" (:mod:`airspring.harmonic`): spectral collocation over one period, all
(design, frequency) problems solved together by Newton; verified by its Newton step and the decay
of the retained harmonics. Method "auto" (default) uses it wherever it applies and converges, and
time marching for the rest (tabulated springs, unconverged cases).

Method "march": start from the linear model's periodic solution (so the transient left to decay is
only the nonlinear correction), integrate one period at a time and stop when the first harmonics
of the outputs have converged. The convergence test accounts for slow decay: with successive
period-to-period changes d_(k-1), d_k and contraction rate rho = d_k / d_(k-1), the change still to
come is about d_k rho / (1 - rho); both d_k and that estimate must be below the tolerance. A run
that does not converge within ``max_periods`` raises :class:`SimulationError`; an unconverged
answer is never returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError, SimulationError
from ..signals.excitation import Sine
from .dead_band import dead_band_reason
from .harmonic import HarmonicOptions, harmonic_balance
from .hysteresis_hb import has_operator, regularized_notes
from ..model.problem import Problem, as_problem
from ..model.rigs import QuarterCarRig, analysis_rig, rig_class
from ..diagnostics.validity import (flow_numbers, gather, band_notes, merge_regimes, out_of_range, regime,
                              reraise_out_of_range, validity_notes, warn as warn_validity)
from .simulate import NonlinearModel, SimulationResult, SolverOptions, integrate, make_result
from ..model.suspension import Suspension

__all__ = ["SteadyStateOptions", "PeriodicSolution", "periodic_steady_state", "first_harmonic",
           "linear_periodic_state", "steady_states", "SteadyBatch", "METHODS", "PointFailure", "ON_FAILURE",
           "slowest_mode", "settle_failures", "check_on_failure"]

#: Steady-state methods.
METHODS = ("auto", "harmonic", "march")
#: What a batch does with a problem that has no verified steady state: raise, or record it.
ON_FAILURE = ("record", "raise")
#: A mode whose damping ratio is below this is undamped: its transients never decay.
UNDAMPED = 1e-9
#: Problems per harmonic-balance call of :func:`steady_states` (progress is shown per call).
HB_CHUNK = 512


@dataclass(frozen=True)
class PointFailure:
    """A problem of a batch (one pipe, one frequency) that has no verified steady state.

    Attributes
    ----------
    pipe : str
    frequency : float or None
        [Hz]; None for a run that is not at a frequency (a step response).
    reason : str
        Why (the message of the error the problem raised).
    """

    pipe: str
    frequency: float | None
    reason: str

    def to_dict(self) -> dict:
        out = {"pipe": self.pipe, "frequency_hz": None if self.frequency is None else float(self.frequency)}
        return {**out, "reason": self.reason}

    def __str__(self) -> str:
        at = "" if self.frequency is None else f" at {self.frequency:.6g} Hz"
        return f"pipe {self.pipe!r}{at}: {self.reason}"


def settle_failures(failures: list, total: int, what: str) -> None:
    """After a batch with ``on_failure="record"``: raise a :class:`SimulationError` if all
    ``total`` problems failed (nothing to return: the first one's reason), else warn
    (:class:`~airspring.errors.FailureWarning`) naming the failed ones, if any."""
    if not failures:
        return
    first = failures[0]
    if len(failures) >= total:
        more = f" (and the other {len(failures) - 1} points)" if len(failures) > 1 else ""
        raise SimulationError(f"{first.reason}{more}")
    import warnings

    from ..errors import FailureWarning

    warnings.warn(f"{what}: {len(failures)} of {total} points failed, their values are NaN (see .failures); "
                  f"the first: {first}", FailureWarning, stacklevel=3)


def check_on_failure(on_failure: str) -> str:
    """``on_failure`` if it is one of :data:`ON_FAILURE`."""
    if on_failure not in ON_FAILURE:
        raise InputError(f"on_failure = {on_failure!r}: must be one of {', '.join(map(repr, ON_FAILURE))}")
    return on_failure


@dataclass(frozen=True)
class SteadyStateOptions:
    """Options of the periodic-steady-state search.

    Parameters
    ----------
    method : {"auto", "harmonic", "march"}
        Harmonic balance where it applies, else time marching ("auto"); harmonic balance only
        (unsupported or unconverged problems raise); time marching only.
    harmonic : HarmonicOptions
        Options of the harmonic-balance engine.
    solver : SolverOptions
        Time integration options (time marching).
    tolerance : float
        Convergence tolerance on the first harmonics, relative [-].
    min_periods, max_periods : int
        Periods integrated at least / at most.
    samples : int
        Samples per period for the harmonic analysis (and the returned period).
    """

    method: str = "auto"
    harmonic: HarmonicOptions = HarmonicOptions()
    solver: SolverOptions = SolverOptions()
    tolerance: float = 1e-7
    min_periods: int = 2
    max_periods: int = 400
    samples: int = 256

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InputError(f"method = {self.method!r}: must be one of {', '.join(METHODS)}")
        if not 0 < self.tolerance < 1:
            raise InputError(f"tolerance = {self.tolerance!r}: must be in (0, 1)")
        if not 1 <= self.min_periods <= self.max_periods:
            raise InputError(f"min_periods = {self.min_periods}, max_periods = {self.max_periods}: "
                             "need 1 <= min_periods <= max_periods")
        if self.samples < 16:
            raise InputError(f"samples = {self.samples}: must be >= 16")


def first_harmonic(signal: np.ndarray, axis: int = -1) -> np.ndarray:
    """Complex first-harmonic amplitude of samples over exactly one period.

    ``signal[k]`` sampled at ``t_k = t0 + k T / N`` (k = 0..N-1, endpoint excluded); returns ``c``
    with ``signal ~ mean + Re(c exp(j w (t - t0)))``. Exact for trigonometric polynomials of degree
    < N/2.
    """
    s = np.asarray(signal)
    N = s.shape[axis]
    k = np.arange(N)
    w = np.exp(-2j * np.pi * k / N)
    return 2.0 / N * np.tensordot(s, w, axes=([axis], [0]))


@dataclass
class PeriodicSolution:
    """One period of the periodic steady state.

    Attributes
    ----------
    frequency : float
        [Hz].
    amplitude : float
        Excitation amplitude [m].
    result : SimulationResult
        The last period, sampled at ``samples`` points (endpoint excluded).
    harmonics : dict
        Complex first harmonics of ``excitation``, ``z``, ``force``, and for the mass rig ``x``.
    periods : int
        Periods integrated (0: a model with no state but its air masses, which needs none).
    change : float
        Last relative period-to-period change of the harmonics [-].
    estimate : float
        Estimated remaining change [-].
    nfev : int
    """

    frequency: float
    amplitude: float
    result: SimulationResult
    harmonics: dict
    periods: int
    change: float
    estimate: float
    nfev: int
    notes: list = field(default_factory=list)
    validity: list = field(default_factory=list)


def linear_periodic_state(model: NonlinearModel, excitation: Sine) -> np.ndarray:
    """The nonlinear state at t = 0 on the linearization's periodic solution (docs/theory.md section 10):
    ``u0 + Im(X e^{j phase})`` with ``X = (j w I - A)^-1 B a`` from the core's Jacobian at the static
    state (the invariant air mass is not excited: ``c B = 0``)."""
    core = model.core
    u0 = core.equilibrium()
    ev = core.evaluate(u0, np.zeros(1), jacobian=True)
    w = 2 * math.pi * excitation.frequency
    phasor = excitation.amplitude * np.exp(1j * excitation.phase)
    b = ev.input_jacobian[0] + (0.0 if ev.input_rate_jacobian is None else 1j * w * ev.input_rate_jacobian[0])
    X = np.linalg.solve(1j * w * np.eye(core.n) - ev.jacobian[0], b * phasor)
    return u0[0] + X.imag


def slowest_mode(model: NonlinearModel) -> tuple[float, float]:
    """The least damped mode of the linearization at the static state: ``(f, zeta)``, its
    frequency ``|lambda| / (2 pi)`` [Hz] and damping ratio ``-Re(lambda) / |lambda|`` [-] over
    the eigenvalues ``lambda`` of the core's Jacobian (those of the invariant air masses, zero,
    left out). A transient of that mode decays as ``exp(-zeta 2 pi f t)``: by ``e^-1`` in
    ``1 / (2 pi zeta f)`` s; ``zeta = 0`` (an undamped system: a closed spring with no pipe, damper
    or heat transfer) never. ``(nan, inf)`` if the model has no mode."""
    core = model.core
    u0 = core.equilibrium()
    ev = core.evaluate(u0, np.zeros(1), jacobian=True)
    lam = np.linalg.eigvals(ev.jacobian[0])
    size = np.abs(lam)
    lam = lam[size > 1e-9 * max(float(size.max(initial=0.0)), 1e-300)]
    if lam.size == 0:
        return math.nan, math.inf
    from ..model.linearize import damp

    f_n, zeta = damp(lam)
    k = int(np.argmin(zeta))
    return float(f_n[k]), float(max(zeta[k], 0.0)) + 0.0


def _decay_advice(excitation, mode, options) -> str:
    """Why a march does not settle, from the slowest mode ``(f, zeta)``, and what to do."""
    f_mode, zeta = mode
    if not math.isfinite(f_mode):
        return ""
    if zeta < UNDAMPED:
        return (f": the system is undamped (its mode at {f_mode:.4g} Hz has damping ratio {zeta:.1e}: a closed "
                "spring with no pipe, damper or heat transfer), so a transient never decays and time marching "
                "cannot settle; give it damping (a [damper], thermal = \"heat_transfer\", a pipe and a "
                f"reservoir) or leave out the frequencies near {f_mode:.4g} Hz, where its response is unbounded")
    periods = math.log(1.0 / options.tolerance) * excitation.frequency / (2 * math.pi * zeta * f_mode)
    if periods <= options.max_periods:
        return ""
    return (f": its least damped mode ({f_mode:.4g} Hz, damping ratio {zeta:.2e}) needs about {periods:.3g} "
            f"periods to decay to the tolerance; raise max_periods, add damping, or leave out the frequencies "
            f"near {f_mode:.4g} Hz")


def periodic_steady_state(suspension: Suspension, excitation: Sine, *, rig: str = "mass",
                          options: SteadyStateOptions = SteadyStateOptions(), warn: bool = True,
                          initial_state=None) -> PeriodicSolution:
    """Periodic steady state of the nonlinear model under a sine.

    Parameters
    ----------
    suspension : Suspension, Problem or Model
        Single pipe or closed spring (a problem or built core of one design: its rig is used).
    excitation : Sine
        Base displacement (mass rig) or height change (stiffness rig).
    rig : {"mass", "stiffness", "quarter"} or Rig subclass
    options : SteadyStateOptions
    warn : bool
        Issue validity warnings for the returned period.
    initial_state : array_like, optional
        The state at t = 0 to march from (default: on the linear model's periodic solution).

    Returns
    -------
    PeriodicSolution

    Raises
    ------
    SimulationError
        If the steady state is not reached within ``options.max_periods`` periods.
    """
    if not isinstance(excitation, Sine):
        raise InputError(f"periodic steady state needs a Sine excitation, got {type(excitation).__name__}")
    analysis_rig(as_problem(suspension, rig).rig)
    model = NonlinearModel(suspension, rig)
    T = excitation.period
    N = options.samples
    tau = np.arange(N + 1) * (T / N)
    if initial_state is None and _no_dynamics(model.core):
        # no state but the air masses (a closed spring on the stiffness rig, no heat transfer): the
        # state is the static one at all times, the outputs follow the driven height; nothing to march
        U = np.repeat(model.equilibrium()[:, None], N, axis=1)
        return _solution(model, excitation, tau[:N], 0.0, U, 0, None, 0, 0.0, 0.0, warn)
    mode = slowest_mode(model)
    if mode[1] < UNDAMPED:  # nothing decays: 400 periods would be marched in vain
        err = SimulationError(f"no periodic steady state at f = {excitation.frequency:.6g} Hz for pipe "
                              f"{model.suspension.name!r} by time marching" + _decay_advice(excitation, mode, options))
        err.undamped = mode
        raise err
    u = linear_periodic_state(model, excitation) if initial_state is None else np.asarray(initial_state, float)
    out_key = model.core.rig.primary_output
    prev_h = prev_mean = None
    prev_d = None
    nfev = 0
    change = est = math.inf
    for k in range(1, options.max_periods + 1):
        t0 = (k - 1) * T
        t, U, nf, steps, u_end = integrate(model, excitation, (t0, t0 + T), u, options=options.solver,
                                           t_eval=t0 + tau)
        nfev += nf
        U = U[:, :N]
        t = t[:N]
        outs = model.outputs(t, U, excitation)
        h = first_harmonic(outs[out_key])
        mean = float(np.mean(outs[out_key]))
        u = u_end
        if prev_h is not None:
            scale = abs(h) if abs(h) > 0 else 1.0
            d = max(abs(h - prev_h), abs(mean - prev_mean)) / scale
            change = d
            rho = d / prev_d if prev_d not in (None, 0.0) else 0.0
            est = d * rho / (1.0 - rho) if rho < 1.0 else math.inf
            if k >= options.min_periods and d < options.tolerance and est < options.tolerance:
                return _solution(model, excitation, t, t0, U, nfev, steps, k, change, est, warn)
            prev_d = d
        prev_h, prev_mean = h, mean
    raise SimulationError(
        f"no periodic steady state at f = {excitation.frequency:.6g} Hz within {options.max_periods} periods "
        f"(last relative change {change:.2e}, estimated remaining {est:.2e}, tolerance {options.tolerance:.1e}) "
        f"for pipe {model.suspension.name!r}" + _decay_advice(excitation, mode, options)
    )


def _no_dynamics(core) -> bool:
    """Whether the model core's only states are its invariant air masses (its state is then constant)."""
    return core.n == len(core.invariants())


def _solution(model, excitation, t, t0, U, nfev, steps, periods, change, est, warn) -> PeriodicSolution:
    """The :class:`PeriodicSolution` of one period of states ``U`` (n, N) at times ``t`` (from
    ``t0``), its validity checked (at the solver's ``steps`` too, if given)."""
    res = make_result(model, excitation, t, U, nfev, warn=warn, steps=steps, at=f"{excitation.frequency:.4g} Hz")
    res.t = t - t0
    harm = {"excitation": first_harmonic(excitation(t)), "z": first_harmonic(res.z),
            "force": first_harmonic(res.force)}
    if res.x is not None:
        harm["x"] = first_harmonic(res.x)
    harm.update({k: first_harmonic(res.signals[k]) for k in QUARTER_CAR_HARMONICS if k in res.signals})
    return PeriodicSolution(frequency=excitation.frequency, amplitude=excitation.amplitude, result=res,
                            harmonics=harm, periods=periods, change=change, estimate=est, nfev=nfev,
                            notes=res.notes, validity=res.validity)


#: The quarter car's outputs whose first harmonics a steady state keeps.
QUARTER_CAR_HARMONICS = QuarterCarRig.extra_outputs


@dataclass
class SteadyBatch:
    """Periodic steady states of several single-pipe designs at several frequencies.

    Attributes
    ----------
    pipes : list of str
    frequency : ndarray, (n_f,)
        [Hz].
    amplitude : float
        [m].
    harmonics : dict of ndarray, complex, (n_designs, n_f)
        First harmonics of ``excitation``, ``z``, ``force``, (mass rig, quarter car) ``x`` and (quarter
        car) ``a`` (body acceleration), ``travel`` and ``tyre_force`` (dynamic tyre load).
    height, force : ndarray, (n_designs, n_f, samples)
        One period of the spring height [m] and force [N].
    method : ndarray of str, (n_designs, n_f)
        "harmonic" or "march", per problem.
    work : ndarray of int, (n_designs, n_f)
        Harmonics retained (harmonic) or periods integrated (march).
    notes : list of str
        Validity notes: the messages of ``validity``.
    validity : list of ValidityNote
        Where the problems left the model's validity, one note per design and kind (the worst
        frequency named).
    regime : dict of str -> Regime
        Each design's flow regime over the frequencies (the worst; the band: the frequencies).
    failures : list of PointFailure
        The problems without a verified steady state (``on_failure="record"``): their harmonics,
        height and force are NaN, their method "".
    """

    pipes: list
    frequency: np.ndarray
    amplitude: float
    harmonics: dict
    height: np.ndarray
    force: np.ndarray
    method: np.ndarray
    work: np.ndarray
    notes: list
    validity: list = field(default_factory=list)
    regime: dict = field(default_factory=dict)
    failures: list = field(default_factory=list)

    @property
    def ok(self) -> np.ndarray:
        """Which problems have a verified steady state, (n_designs, n_f) of bool."""
        return self.method != ""


def steady_states(variants: "list[Suspension] | Problem", frequencies, amplitude: float, *, rig=None,
                  options: SteadyStateOptions = SteadyStateOptions(), bar=None,
                  on_failure: str = "raise") -> SteadyBatch:
    """Periodic steady states of every design in ``variants`` at every frequency.

    Parameters
    ----------
    variants : list of Suspension, or Problem
        Single-pipe suspensions (or closed springs); for ``rig="stiffness"`` any mass is unused. A
        :class:`~airspring.model.problem.Problem` brings its rig and its models, built once for
        every engine the points need.
    frequencies : array_like
        [Hz].
    amplitude : float
        Sine amplitude [m] (base displacement, or height on the stiffness rig).
    rig : {"mass", "stiffness", "quarter"} or Rig subclass (with a list of Suspension)
    options : SteadyStateOptions
    bar : tqdm-like, optional
        Updated as problems finish (harmonic balance: per call of :data:`HB_CHUNK` problems).
    on_failure : {"raise", "record"}
        A problem without a verified steady state raises (the first one), or is recorded in
        ``failures`` (its results NaN) and the others are returned.

    Returns
    -------
    SteadyBatch

    Raises
    ------
    SimulationError
        If a problem has no verified periodic steady state (``on_failure="raise"``).
    """
    check_on_failure(on_failure)
    problem = as_problem(variants, rig)
    analysis_rig(problem.rig)
    variants, rig = problem.suspensions, problem.rig
    failures: list = []
    f = np.asarray(frequencies, float)
    nd, nf, S = len(variants), f.size, options.samples
    keys = ["excitation", "z", "force"] + (["x"] if "x" in rig_class(rig).state_names else [])
    keys += list(rig_class(rig).extra_outputs)
    harm = {k: np.full((nd, nf), np.nan + 0j) for k in keys}
    height = np.full((nd, nf, S), np.nan)
    force = np.full_like(height, np.nan)
    method = np.full((nd, nf), "", dtype=object)
    work = np.zeros((nd, nf), int)
    found, regimes = [], []
    if rig_class(rig).drives_height:  # z = z0 +- a must stay inside the laws' range
        for v in variants:
            lo, hi = v.spring.physical_range
            z0 = v.spring.height
            if not lo < z0 - amplitude or not z0 + amplitude < hi:
                z = z0 - amplitude if not lo < z0 - amplitude else z0 + amplitude
                raise InputError(out_of_range(f"amplitude = {amplitude * 1e3:.4g} mm", "reduce the amplitude",
                                              z, (lo, hi), pipe=v.name))

    def march(i, j, initial_state=None):
        """Time marching for problem (i, j), its results stored."""
        try:
            sol1 = periodic_steady_state(problem.select([i]), Sine(amplitude, float(f[j])), options=options,
                                         warn=False, initial_state=initial_state)
        except SimulationError as exc:
            err = reraise_out_of_range(exc, f"amplitude {amplitude * 1e3:.4g} mm at {f[j]:.4g} Hz",
                                       "reduce the amplitude")
            if options.method == "auto" and getattr(exc, "undamped", None) is not None:
                err = SimulationError(f"{err} (harmonic balance, which needs no decay, did not converge there "
                                      "either)")
            if on_failure == "raise":
                raise err from None
            failures.append(PointFailure(variants[i].name, float(f[j]), " ".join(str(err).split())))
            if bar is not None:
                bar.update()
            return
        if valve_opens(i, j, sol1.result.z):
            return
        for k in keys:
            harm[k][i, j] = sol1.harmonics[k]
        height[i, j], force[i, j] = sol1.result.z, sol1.result.force
        method[i, j], work[i, j] = "march", sol1.periods
        found.extend(sol1.validity)
        regimes.append(sol1.result.regime)
        if bar is not None:
            bar.update()

    shut: set = set()  # points whose solution opens the levelling valve (solved with it shut): failed

    def valve_opens(i, j, z) -> bool:
        """Whether the solution's sensed height leaves design i's dead band (solvers.dead_band);
        if so the point fails (raises, or is recorded) and is not marched."""
        why = dead_band_reason(variants[i], z, float(f[j]), amplitude)
        if why is None:
            return False
        shut.add((i, j))
        if on_failure == "raise":
            raise SimulationError(f"pipe {variants[i].name!r}: {why}")
        failures.append(PointFailure(variants[i].name, float(f[j]), why))
        if bar is not None:
            bar.update()
        return True

    modes: dict = {}

    def undamped(i) -> bool:
        """Whether design i's linearization has an undamped mode."""
        if i not in modes:
            modes[i] = slowest_mode(NonlinearModel(problem.select([i])))[1] < UNDAMPED
        return modes[i]

    def operator(i) -> bool:
        """Whether harmonic balance runs a force law of design i as its hysteresis operator."""
        return options.harmonic.hysteresis and has_operator(problem.core([i]))

    todo = [(i, j) for i in range(nd) for j in range(nf)]
    if options.method == "auto":  # a design with no state but its air masses needs no solver (march: at once),
        # nor does one with a force law harmonic balance cannot resolve (ForceLaw.harmonic_balance)
        held = {i for i in range(nd) if _no_dynamics(problem.core([i]))
                or not all(type(law).harmonic_balance for law in problem.core([i]).elements.laws)}
        todo = [(i, j) for (i, j) in todo if i not in held]
        for i, j in [(i, j) for i in sorted(held) for j in range(nf)]:
            march(i, j)
    if options.method in ("auto", "harmonic"):
        chunk = max(HB_CHUNK, -(-len(todo) // 100))  # progress in at most 100 steps
        for start in range(0, len(todo), chunk):
            hb = todo[start:start + chunk]
            sol = harmonic_balance(problem.select([i for i, _ in hb]), [f[j] for _, j in hb], amplitude,
                                   options=options.harmonic, samples=S)
            hx = {"excitation": first_harmonic(sol.excitation), "z": first_harmonic(sol.z),
                  "force": first_harmonic(sol.force)}
            if sol.x is not None:
                hx["x"] = first_harmonic(sol.x)
            hx.update({k: first_harmonic(sol.signals[k]) for k in QUARTER_CAR_HARMONICS if k in sol.signals})
            for b, (i, j) in enumerate(hb):
                if not sol.converged[b]:
                    continue
                if sol.arclength is not None and sol.arclength[b] and not undamped(i):
                    # a branch reached through a fold: march from it, so that an unstable branch is
                    # left for the stable one a run settles on (a stable one is confirmed in a few
                    # periods; an undamped system settles on none: its branch is kept); a force law
                    # run as its hysteresis operator has no states there: from rest
                    march(i, j, None if operator(i) else sol.states[b][:, 0])
                    continue
                if valve_opens(i, j, sol.z[b]):
                    continue
                for k in keys:
                    harm[k][i, j] = hx[k][b]
                height[i, j], force[i, j] = sol.z[b], sol.force[b]
                method[i, j], work[i, j] = "harmonic", sol.harmonics[b]
                re, ma = flow_numbers(variants[i], sol.mass_flow[b], sol.ps[b], sol.pr[b])
                reg = regime(variants[i], sol.mass_flow[b], sol.ps[b], sol.pr[b])
                regimes.append(reg)
                found.extend(validity_notes(variants[i].name, variants[i].spring, sol.z[b], re, ma,
                                            at=f"{f[j]:.4g} Hz", regime=reg, gamma=variants[i].gas.gamma))
                if bar is not None:
                    bar.update()
            failed = [(i, j) for b, (i, j) in enumerate(hb) if not sol.converged[b]]
            if failed and options.method == "harmonic":
                for i, j in failed:
                    err = (f"harmonic balance did not converge for pipe {variants[i].name!r} at "
                           f"{f[j]:.6g} Hz (up to {options.harmonic.max_harmonics} harmonics); "
                           "use method 'auto' to fall back to time marching")
                    if on_failure == "raise":
                        raise SimulationError(err)
                    failures.append(PointFailure(variants[i].name, float(f[j]), err))
                    if bar is not None:
                        bar.update()
        todo = [] if options.method == "harmonic" else [(i, j) for (i, j) in todo
                                                         if method[i, j] == "" and (i, j) not in shut]
        found.extend(regularized_notes(variants[i], f"{f[j]:.4g} Hz") for i, j in todo if operator(i))
    for i, j in todo:
        march(i, j)
    band = (float(f.min()), float(f.max()))
    regs = {k: replace(g, band=band) for k, g in merge_regimes(g for g in regimes if g is not None).items()}
    for g in regs.values():
        found.extend(band_notes(g))
    validity = gather(found)
    warn_validity(validity, stacklevel=3)
    return SteadyBatch(pipes=[v.name for v in variants], frequency=f, amplitude=amplitude, harmonics=harm,
                       height=height, force=force, method=method, work=work,
                       notes=[n.message for n in validity], validity=validity, regime=regs,
                       failures=sorted(failures, key=lambda x: (x.pipe, x.frequency)))
