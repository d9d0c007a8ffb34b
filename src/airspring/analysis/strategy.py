"""Evaluation of the operating strategy (Nieto et al. 2008, section 5; MODEL_NOTES 9).

Every transmissibility curve of the linear model passes through the transition point
``(f_tr, |X/Y|_tr)`` of eqs. (39), (40), whatever the pipe's restriction C_r. Below f_tr the
smallest-C_r pipe transmits least, above it the largest-C_r pipe does, so a valve that switches
between those two pipes at f_tr follows the lower envelope of the two curves, whose maximum is
``|X/Y|_tr`` itself. :func:`evaluate_strategy` checks that promise on the nonlinear model: on one
excitation it runs

* ``switching``: the valve driven by a realisable controller (:mod:`airspring.solvers.switching`):
  ``"known"`` (:class:`~airspring.control.controllers.KnownFrequency`, the excitation frequency known, with
  a small hysteresis and dwell), ``"estimated"``
  (:class:`~airspring.control.controllers.ZeroCrossingFrequency`, the frequency estimated from zero
  crossings of the base acceleration) or ``"psd"`` (:class:`~airspring.control.controllers.PSDRule`, a
  sliding Welch PSD of the base acceleration for broadband input);
* ``oracle``: the same switching with perfect knowledge: for sine-type excitations
  :class:`~airspring.control.controllers.KnownFrequency` with no hysteresis and no minimum dwell; for roads
  :class:`TruePSDRule`, the PSD rule fed with the true spectrum (the ISO 8608 PSD of a generated
  road, or a non-causal centred window of a measured one);
* every pipe of the suspension as a passive suspension
  (:class:`~airspring.control.controllers.FixedValve`),

all through the same integrator (:func:`~airspring.solvers.switching.simulate_switching`) on the same
excitation, and measures each run (:class:`StrategyRun`).

Excitations (``excitation_kind``):

* ``"stepped"``: :class:`~airspring.signals.excitation.SteppedSine` dwells at log-spaced frequencies over
  the band, with the transition frequency included among them: the switching envelope peaks
  exactly there, so leaving it out would hide the value the acceptance test is about. The
  transmissibility of a dwell is the ratio of the least-squares sine fits (with an offset) of x
  and y over the whole periods in the last half of the dwell (at least one period), where the
  transient of the previous dwell and of a switch has decayed;
* ``"chirp"``: :class:`~airspring.signals.excitation.Chirp`, logarithmic over the band;
* ``"startstop"``: :class:`~airspring.signals.excitation.RunUpDown`, band[0] -> band[1] -> band[0]
  (the run-up and run-down of a machine);
* ``"road"``: :class:`~airspring.signals.road.RoadExcitation`, an ISO 8608 road of a class at a speed,
  or a measured profile from CSV.

Metrics of a run (:class:`StrategyRun`):

* ``rms_transmissibility``, ``peak_transmissibility`` [-]: stepped: the RMS and the maximum of the
  per-dwell amplitude ratios ``|X/Y|`` over the dwell frequencies; other excitations: of the H1
  estimate ``|P_yx / P_yy|`` (:func:`scipy.signal.csd`, :func:`scipy.signal.welch` over the whole
  run, Hann segments of ``StrategyOptions.segment`` seconds, half overlap) over its frequency bins
  inside the band. For a switching run H1 is the best linear fit of a time-varying system, and a
  fast sweep never reaches the steady state: compare runs with each other, not with eq. (30);
* ``wk_rms_acceleration`` [m/s^2]: the ISO 2631-1 Wk-weighted RMS of the mass acceleration
  (:func:`airspring.signals.comfort.weighted_rms`), the acceleration taken from the model's force,
  ``a = F / M - g``, exactly the right-hand side of the integrated Newton equation;
* ``rms_rattle``, ``max_rattle`` [m]: RMS and largest modulus of the spring deflection
  ``z - z0 = x - y``;
* ``switches``: valve switches in the run;
* for the switching run, where measurable, the estimator's delay (:func:`crossing_delays`): the
  time from the true frequency crossing f_tr to the estimate crossing it (``delay_s``), and to
  the valve actually switching (``switch_delay_s``).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import signal

from .. import checks
from ..signals.comfort import weighted_rms, wk_response
from ..errors import InputError, SimulationError, ValidityWarning
from ..signals.excitation import Chirp, Excitation, RunUpDown, SteppedSine
from ..model.linear import LinearModel
from ..solvers.simulate import SolverOptions
from ..signals.road import ROAD_CLASSES, RoadExcitation
from ..model.suspension import Suspension
from ..control.controllers import FixedValve, KnownFrequency, PSDRule, ZeroCrossingFrequency
from ..control.names import CONTROLLERS, KINDS
from ..solvers.switching import SwitchingResult, simulate_switching, strategy_pipes

__all__ = ["KINDS", "CONTROLLERS", "METRICS", "StrategyOptions", "TruePSDRule", "StrategyRun",
           "StrategyResult", "evaluate_strategy", "stepped_frequencies", "sine_fit", "dwell_transmissibility",
           "h1_transmissibility", "crossing_delays"]

#: The metrics of every run, in the order of tables and :meth:`StrategyResult.to_dict`.
METRICS = ("rms_transmissibility", "peak_transmissibility", "wk_rms_acceleration", "rms_rattle",
           "max_rattle", "switches")
#: Units of the metrics, for tables.
METRIC_UNITS = {"rms_transmissibility": "-", "peak_transmissibility": "-", "wk_rms_acceleration": "m/s^2",
                "rms_rattle": "m", "max_rattle": "m", "switches": "-"}

SINE_KINDS = ("stepped", "chirp", "startstop")
DEFAULT_DURATION = 60.0  # [s] chirp, start-stop and road runs


@dataclass(frozen=True)
class StrategyOptions:
    """How the excitations are built and the runs measured.

    Parameters
    ----------
    points : int
        Log-spaced stepped-sine frequencies over the band, >= 2; the transition frequency is
        added to them (or replaces the nearest one when closer than a quarter of a step).
    dwell : float
        Time per stepped-sine frequency [s] when no duration is given (else duration / dwells).
    fit_fraction : float
        Part of each dwell, at its end, over which the whole periods are fitted, in (0, 1].
    control_period : float
        Controller sampling period [s].
    sample_rate : float
        Output sampling rate of the runs [Hz], >= 20 Hz (the Wk filter needs >= 10 Hz and the
        metrics a few samples per period of band[1]).
    segment : float
        Welch segment length of the H1 estimate [s] (at most half the run).
    rtol : float or None
        Relative tolerance of the integration; None: 1e-7 for the sine-type excitations and 1e-5
        for roads. A road is a linear interpolation of its samples, so the base displacement has a
        kink at every sample (every 2.5 ms at 20 m/s) and a tight tolerance only spends steps on
        resolving those kinks: on a class C road at 20 m/s the Wk-weighted acceleration and the
        RMS deflection of rtol 1e-5 agree with rtol 1e-8 within 1e-5 relative, 9 times faster.
    """

    points: int = 15
    dwell: float = 4.0
    fit_fraction: float = 0.5
    control_period: float = 0.005
    sample_rate: float = 200.0
    segment: float = 8.0
    rtol: float | None = None

    def __post_init__(self) -> None:
        if isinstance(self.points, bool) or not isinstance(self.points, (int, np.integer)) or self.points < 2:
            raise InputError(f"points = {self.points!r}: must be an integer >= 2")
        checks.positive("dwell", self.dwell, "time")
        checks.in_range("fit_fraction", self.fit_fraction, "dimensionless", 0.0, 1.0, lo_open=True)
        checks.positive("control_period", self.control_period, "time")
        checks.in_range("sample_rate", self.sample_rate, "frequency", 20.0, math.inf)
        checks.positive("segment", self.segment, "time")
        if self.rtol is not None:
            checks.in_range("rtol", self.rtol, "dimensionless", 0.0, 1.0, lo_open=True, hi_open=True)


# --- the oracle of the PSD rule ----------------------------------------------------------------
class TruePSDRule(PSDRule):
    """:class:`~airspring.control.controllers.PSDRule` with perfect knowledge of the spectrum (the oracle of
    road runs), without hysteresis or minimum dwell.

    For a generated ISO 8608 road the base acceleration's PSD is known exactly,
    ``S_a(f) = (2 pi f)^4 G(f)`` with ``G`` from :meth:`RoadExcitation.psd_time`; it is stationary,
    so the decision is made once, before the run, on a fine frequency grid (``grid`` points up to
    the control Nyquist frequency). For any other excitation (a measured profile) the Welch PSD of
    the true base acceleration over a window centred on the current time (non-causal: half of it
    lies in the future) replaces the rule's trailing window.

    The decision compares, as the rule does, the energy the better pipe saves on each side of
    f_tr: ``w(f) = |T_above|^2 - |T_below|^2`` from the linear models, times ``|Wk|^2`` with
    ``comfort=True``; 'above' when ``-sum_{f > f_tr} w S > sum_{f < f_tr} w S``.

    Parameters
    ----------
    f_transition : float
        [Hz].
    below, above : str
    linear_below, linear_above : LinearModel
    window, update_period : float
        Centred window and decision period for a measured profile [s].
    comfort : bool
        Weight by Wk (ISO 2631-1).
    grid : int
        Frequency points of the exact decision.
    """

    def __init__(self, f_transition, below, above, linear_below: LinearModel, linear_above: LinearModel, *,
                 window: float = 4.0, update_period: float = 0.25, comfort: bool = True, grid: int = 20000):
        super().__init__(f_transition, below, above, linear_below, linear_above, window=window,
                         update_period=update_period, comfort=comfort, hysteresis=0.0, min_dwell=0.0)
        self.grid = int(grid)

    def true_score(self, f: np.ndarray, psd_accel: np.ndarray) -> float:
        """``E_above / E_below`` of a base-acceleration PSD [(m/s^2)^2/Hz] given at frequencies f
        [Hz] (uniform grid); inf when nothing is saved below f_tr."""
        w = np.abs(self.lin_a.transmissibility(f)) ** 2 - np.abs(self.lin_b.transmissibility(f)) ** 2
        if self.comfort:
            w = w * np.abs(wk_response(f)) ** 2
        ws = w * psd_accel
        e_below = float(np.sum(ws[(f < self.f_tr) & (ws > 0)]))
        e_above = float(-np.sum(ws[(f >= self.f_tr) & (ws < 0)]))
        return math.inf if e_below <= 0 else e_above / e_below

    def reset(self, positions, control_period, excitation):
        super().reset(positions, control_period, excitation)
        self.fixed = isinstance(excitation, RoadExcitation) and excitation.road_class is not None
        if self.fixed:
            f = np.linspace(0.0, 0.5 / control_period, self.grid + 1)[1:]
            s_a = (2 * np.pi * f) ** 4 * excitation.psd_time(f)
            self.score_value = self.true_score(f, s_a)
            self.state = self.index(self.above if self.score_value > 1 else self.below)
            return self.state
        end = float(getattr(excitation, "duration", 0.0) or 0.0)
        tt = np.arange(-1, int(math.ceil(end / control_period)) + 2) * control_period
        y = np.asarray(excitation(np.maximum(tt, 0.0)), float)
        self.t_true = tt[1:-1]
        self.a_true = (y[2:] - 2 * y[1:-1] + y[:-2]) / control_period**2
        sc = self._centred(0.0)
        if sc is not None:
            self.state = self.index(self.above if sc > 1 else self.below)
        self.next_update = self.update_period
        return self.state

    def _centred(self, t: float):
        half = self.window / 2
        lo, hi = t - half, t + half
        if lo < self.t_true[0]:
            lo, hi = self.t_true[0], self.t_true[0] + self.window
        if hi > self.t_true[-1]:
            lo, hi = max(self.t_true[-1] - self.window, self.t_true[0]), self.t_true[-1]
        sel = (self.t_true >= lo - 1e-12) & (self.t_true <= hi + 1e-12)
        return self.score(self.a_true[sel])

    def update(self, m):
        if self.fixed:
            self.log_t.append(m.t)
            self.log_estimate.append(self.score_value)
            return self.state
        if m.t + 1e-12 < self.next_update:
            return self.state
        self.next_update = m.t + self.update_period
        sc = self._centred(m.t)
        self.log_t.append(m.t)
        self.log_estimate.append(np.nan if sc is None else sc)
        return self.decide(m.t, sc)


# --- measurements (pure functions) ---------------------------------------------------------
def stepped_frequencies(band: tuple[float, float], points: int, f_transition: float | None) -> np.ndarray:
    """``points`` log-spaced frequencies over ``band`` [Hz] with ``f_transition`` [Hz] among them
    (added, or replacing the nearest point when closer than a quarter of the log step; left out
    when outside the band)."""
    f = np.geomspace(band[0], band[1], points)
    if f_transition is None or not band[0] <= f_transition <= band[1]:
        return f
    step = math.log(band[1] / band[0]) / (points - 1)
    k = int(np.argmin(np.abs(np.log(f / f_transition))))
    if abs(math.log(f[k] / f_transition)) < 0.25 * step:
        f[k] = f_transition
        return f
    return np.sort(np.append(f, f_transition))


def sine_fit(t, values, frequency: float) -> complex:
    """Complex amplitude ``c`` of the least-squares fit ``Im(c e^{j 2 pi f t}) + offset`` of a
    signal (so that ``values ~ |c| sin(2 pi f t + arg c) + offset``).

    Parameters
    ----------
    t : array_like
        [s].
    values : array_like
        The signal (any unit).
    frequency : float
        [Hz].
    """
    t = np.asarray(t, float)
    ph = 2 * np.pi * frequency * t
    A = np.column_stack([np.sin(ph), np.cos(ph), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(A, np.asarray(values, float), rcond=None)
    return complex(a, b)


def dwell_transmissibility(t, x, y, excitation: SteppedSine, fraction: float = 0.5) -> np.ndarray:
    """Complex ``X/Y`` of each dwell of a stepped sine: the ratio of the sine fits
    (:func:`sine_fit`) of the mass and base displacements over the whole periods in the last
    ``fraction`` of the dwell (at least one period).

    Parameters
    ----------
    t : array_like
        Uniformly sampled time [s] covering the excitation.
    x, y : array_like
        Mass and base displacement [m].
    excitation : SteppedSine
    fraction : float
        In (0, 1].

    Returns
    -------
    numpy.ndarray of complex, one per dwell.
    """
    t, x, y = (np.asarray(a, float) for a in (t, x, y))
    dt = float(np.median(np.diff(t)))
    out = np.empty(len(excitation.frequencies), complex)
    for k, f in enumerate(excitation.frequencies):
        end = (k + 1) * excitation.dwell
        periods = max(1, math.floor(fraction * excitation.dwell * f + 1e-9))
        start = end - periods / f
        sel = (t >= start - 0.5 * dt) & (t < end - 0.5 * dt)
        out[k] = sine_fit(t[sel], x[sel], f) / sine_fit(t[sel], y[sel], f)
    return out


def h1_transmissibility(y, x, fs: float, nperseg: int):
    """H1 estimate ``P_yx / P_yy`` of X/Y from base and mass displacement records.

    Parameters
    ----------
    y, x : array_like
        Base and mass displacement [m], sampled at ``fs``.
    fs : float
        [Hz].
    nperseg : int
        Welch segment length [samples] (Hann window, half overlap).

    Returns
    -------
    f : ndarray
        [Hz].
    H : ndarray of complex
    """
    f, p_yx = signal.csd(y, x, fs=fs, nperseg=nperseg)
    _, p_yy = signal.welch(y, fs=fs, nperseg=nperseg)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(p_yy > 0, p_yx / p_yy, np.nan)
    return f, h


def sweep_transmissibility(t, x, y, excitation, band, *, points: int = 40, periods: float = 4.0):
    """|X/Y| of a swept sine (chirp, run-up/run-down) tracked at its instantaneous frequency.

    For each of ``points`` log-spaced frequencies f_k in ``band``, at every time the excitation's
    frequency passes f_k, the mass and base displacements are fitted by a sine at f_k over
    ``periods`` periods centred there (:func:`sine_fit`) and their amplitude ratio taken; the
    passes are averaged. A tracking estimate, as a sweep analyser makes: unlike a Welch H1
    estimate over the whole record, it is not corrupted where the sweep spends little time or the
    response has harmonics of an earlier part of the sweep.

    Returns
    -------
    f : ndarray
        [Hz] (frequencies the sweep does not pass with a whole window are dropped).
    T : ndarray of complex
        X/Y at those frequencies (phase from the last pass).
    """
    t, x, y = (np.asarray(a, float) for a in (t, x, y))
    fk = np.geomspace(band[0], band[1], points)
    ft = np.asarray(excitation.frequency_at(t), float)
    out_f, out_T = [], []
    for f in fk:
        crossings = _crossings(t, ft, f, +1) + _crossings(t, ft, f, -1)
        if not crossings and np.any(np.isclose(ft, f, rtol=1e-9)):
            crossings = [float(t[np.argmin(np.abs(ft - f))])]
        ratios, last = [], None
        for tc in crossings:
            half = 0.5 * periods / f
            sel = (t >= tc - half) & (t <= tc + half)
            if tc - half < t[0] or tc + half > t[-1] or sel.sum() < 8:
                continue
            cy = sine_fit(t[sel], y[sel], f)
            cx = sine_fit(t[sel], x[sel], f)
            if abs(cy) > 0:
                ratios.append(abs(cx / cy))
                last = cx / cy
        if ratios:
            out_f.append(f)
            out_T.append(np.mean(ratios) * np.exp(1j * np.angle(last)))
    return np.asarray(out_f), np.asarray(out_T, complex)


def _crossings(t, f, level, direction):
    """Times where f crosses ``level`` upwards (direction +1: from <= to >) or downwards."""
    t, f = np.asarray(t, float), np.asarray(f, float)
    d = direction * (f - level)
    idx = np.nonzero((d[:-1] <= 0) & (d[1:] > 0))[0] + 1
    out = []
    for i in idx:
        f0, f1 = d[i - 1], d[i]
        frac = 0.0 if f1 == f0 else -f0 / (f1 - f0)
        out.append(t[i - 1] + min(max(frac, 0.0), 1.0) * (t[i] - t[i - 1]))
    return out


def crossing_delays(t, f_true, t_estimate, f_estimate, f_transition: float) -> list[float]:
    """Delays [s] of an estimate crossing the transition frequency after the true frequency does.

    For each crossing of ``f_true`` through ``f_transition`` (upwards from <= to >, or downwards),
    the time until ``f_estimate`` first crosses it in the same direction afterwards (NaNs of the
    estimate skipped). Crossings the estimate never follows are left out.

    Parameters
    ----------
    t, f_true : array_like
        Times [s] and true frequency [Hz].
    t_estimate, f_estimate : array_like
        Times [s] and estimated frequency [Hz] (NaN where none).
    f_transition : float
        [Hz].
    """
    te = np.asarray(t_estimate, float)
    fe = np.asarray(f_estimate, float)
    ok = np.isfinite(fe)
    te, fe = te[ok], fe[ok]
    out = []
    for direction in (1, -1):
        true = _crossings(t, f_true, f_transition, direction)
        est = _crossings(te, fe, f_transition, direction)
        for i, tc in enumerate(true):
            nxt = true[i + 1] if i + 1 < len(true) else math.inf
            later = [e for e in est if tc <= e < nxt]
            if not later and fe.size:
                # the estimate may already be on the new side at the true crossing (or appear
                # there only after it): the first estimate from then on counts
                j = int(np.searchsorted(te, tc))
                if j < te.size and direction * (fe[j] - f_transition) > 0:
                    later = [te[j]]
            if later:
                out.append(float(later[0] - tc))
    return out


def _switch_delays(run: SwitchingResult, t, f_true, f_transition, below, above) -> list[float]:
    """Time from each true crossing of f_tr to the next switch to the pipe of the new side [s]."""
    if run.switch_times.size == 0:
        return []
    tt = run.result.t
    after = [run.positions[run.valve[min(int(np.searchsorted(tt, ts + 1e-9)), tt.size - 1)]]
             for ts in run.switch_times]
    out = []
    for direction, target in ((1, above), (-1, below)):
        true = _crossings(t, f_true, f_transition, direction)
        for i, tc in enumerate(true):
            nxt = true[i + 1] if i + 1 < len(true) else math.inf
            later = [ts for ts, p in zip(run.switch_times, after) if p == target and tc <= ts < nxt]
            if later:
                out.append(float(later[0] - tc))
    return out


# --- results -------------------------------------------------------------------------------
@dataclass
class StrategyRun:
    """One run of a strategy evaluation and its metrics.

    Attributes
    ----------
    name : str
        ``"switching"``, ``"oracle"`` or a pipe name.
    kind : {"switching", "oracle", "passive"}
    controller : str
        What drove the valve.
    run : SwitchingResult or None
        The time history (``run.result``), valve positions and the controller's estimate.
    rms_transmissibility, peak_transmissibility : float
        Over the band [-] (see the module docstring).
    wk_rms_acceleration : float
        Wk-weighted RMS mass acceleration [m/s^2].
    rms_rattle, max_rattle : float
        RMS and largest modulus of z - z0 [m].
    switches : int
    frequency : ndarray
        Frequencies of the transmissibility [Hz]: the dwells (stepped) or the H1 bins in the band.
    transmissibility : ndarray of complex
        X/Y at ``frequency``.
    delays, switch_delays : list of float
        Estimator and switch delays [s] (switching run, sine-type excitations).
    elapsed : float
        Wall time of the simulation [s].
    success : bool
        False when the simulation failed (e.g. the spring left the physical range of its laws):
        then ``run`` is None, the metrics are NaN and ``message`` says why.
    message : str
    """

    name: str
    kind: str
    controller: str
    run: SwitchingResult
    rms_transmissibility: float
    peak_transmissibility: float
    wk_rms_acceleration: float
    rms_rattle: float
    max_rattle: float
    switches: int
    frequency: np.ndarray
    transmissibility: np.ndarray
    delays: list = field(default_factory=list)
    switch_delays: list = field(default_factory=list)
    elapsed: float = 0.0
    success: bool = True
    message: str = ""

    @property
    def delay(self) -> float | None:
        """Mean estimator delay [s]; None where not measured."""
        return float(np.mean(self.delays)) if self.delays else None

    @property
    def switch_delay(self) -> float | None:
        """Mean delay from a true crossing of f_tr to the valve switching [s]; None if none."""
        return float(np.mean(self.switch_delays)) if self.switch_delays else None

    def metrics(self) -> dict:
        """The metrics by name (:data:`METRICS`)."""
        return {k: getattr(self, k) for k in METRICS}

    def to_dict(self) -> dict:
        d = {"name": self.name}
        d.update({k: _json_number(v) for k, v in self.metrics().items()})
        d.update({"kind": self.kind, "controller": self.controller, "delay_s": _json_number(self.delay),
                  "switch_delay_s": _json_number(self.switch_delay), "elapsed_s": round(self.elapsed, 3),
                  "success": self.success})
        if not self.success:
            d["error"] = self.message
        return d


def _json_number(v):
    if v is None:
        return None
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return int(v)
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass
class StrategyResult:
    """The operating strategy evaluated on one excitation (:func:`evaluate_strategy`).

    Attributes
    ----------
    f_transition : float
        Transition frequency of the linear model [Hz], eq. (39).
    transmissibility_at_transition : float
        ``|X/Y|_tr`` [-], eq. (40).
    below, above : str
        Pipes used below and above f_tr (smallest and largest C_r).
    excitation_kind : str
    controller : str
        Controller of the switching run.
    excitation : Excitation
    duration : float
        [s].
    band : tuple of float
        [Hz].
    runs : list of StrategyRun
        ``switching``, ``oracle``, then every pipe passive, in the suspension's order.
    notes : list of str
        Validity notes of the runs (laminar flow, stroke).
    elapsed : float
        Wall time of the evaluation [s].
    """

    f_transition: float
    transmissibility_at_transition: float
    below: str
    above: str
    excitation_kind: str
    controller: str
    excitation: Excitation
    duration: float
    band: tuple
    runs: list
    notes: list = field(default_factory=list)
    elapsed: float = 0.0
    excitation_info: dict = field(default_factory=dict)

    def run(self, name: str) -> StrategyRun:
        """The run called ``name``."""
        for r in self.runs:
            if r.name == name:
                return r
        raise InputError(f"run {name!r}: none; runs are {', '.join(r.name for r in self.runs)}")

    @property
    def passive(self) -> list:
        """The passive runs."""
        return [r for r in self.runs if r.kind == "passive"]

    def best_passive(self, metric: str = "rms_transmissibility") -> StrategyRun | None:
        """The successful passive run with the smallest ``metric``; None if every one failed."""
        if metric not in METRICS:
            raise InputError(f"metric = {metric!r}: must be one of {', '.join(METRICS)}")
        ok = [r for r in self.passive if r.success]
        return min(ok, key=lambda r: getattr(r, metric)) if ok else None

    def improvement(self, metric: str = "rms_transmissibility", run: str = "switching") -> float:
        """``1 - metric(run) / metric(best passive run)`` [-]: > 0 where ``run`` does better
        (NaN where a run failed)."""
        best = self.best_passive(metric)
        if best is None:
            return math.nan
        return 1.0 - getattr(self.run(run), metric) / getattr(best, metric)

    def penalty(self, metric: str = "wk_rms_acceleration") -> float:
        """``metric(switching) / metric(oracle) - 1`` [-]: what the realisable controller loses
        against perfect knowledge."""
        if metric not in METRICS or metric == "switches":
            raise InputError(f"metric = {metric!r}: must be one of {', '.join(METRICS[:-1])}")
        return getattr(self.run("switching"), metric) / getattr(self.run("oracle"), metric) - 1.0

    # -- output -------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """JSON-ready: ``f_transition`` [Hz], ``transmissibility_at_transition``, ``below``,
        ``above``, ``runs`` (``name`` and the :data:`METRICS`, plus ``kind``, ``controller``,
        ``delay_s``, ``switch_delay_s``, ``elapsed_s``), and ``excitation``, ``controller``,
        ``duration_s``, ``band_hz``, ``best_passive``, ``improvement_vs_best_passive``,
        ``penalty_vs_oracle``, ``notes``, ``elapsed_s``. Non-finite numbers become null."""
        metrics = METRICS[:-1]
        return {
            "f_transition": self.f_transition,
            "transmissibility_at_transition": self.transmissibility_at_transition,
            "below": self.below,
            "above": self.above,
            "runs": [r.to_dict() for r in self.runs],
            "excitation": dict(self.excitation_info),
            "controller": self.controller,
            "duration_s": self.duration,
            "band_hz": list(self.band),
            "best_passive": {m: getattr(self.best_passive(m), "name", None) for m in metrics},
            "improvement_vs_best_passive": {m: _json_number(self.improvement(m)) for m in metrics},
            "penalty_vs_oracle": {m: _json_number(self.penalty(m)) for m in metrics},
            "notes": list(self.notes),
            "elapsed_s": round(self.elapsed, 3),
        }

    def to_csv(self, path: str | Path) -> None:
        """Write the metrics table, one row per run (columns ``name``, ``kind``, the
        :data:`METRICS` in SI, ``delay_s``, ``switch_delay_s``), atomically."""
        from ..io.results import write_table

        cols = {"name": [r.name for r in self.runs], "kind": [r.kind for r in self.runs]}
        for m in METRICS:
            cols[m] = np.array([getattr(r, m) for r in self.runs], dtype=float if m != "switches" else int)
        cols["delay_s"] = np.array([np.nan if r.delay is None else r.delay for r in self.runs])
        cols["switch_delay_s"] = np.array([np.nan if r.switch_delay is None else r.switch_delay for r in self.runs])
        write_table(path, cols)

    def report(self) -> str:
        """A readable summary: the transition point, the metrics table, the comparisons."""
        head = (f"strategy: {self.excitation_kind} excitation, {self.controller} controller, "
                f"{self.duration:.6g} s, band {self.band[0]:g}-{self.band[1]:g} Hz\n"
                f"transition: f_tr = {self.f_transition:.6g} Hz, |X/Y|_tr = "
                f"{self.transmissibility_at_transition:.6g}; below: {self.below}, above: {self.above}")
        header = ["run"] + [f"{m} [{METRIC_UNITS[m]}]" for m in METRICS] + ["delay [s]"]
        rows = [[r.name] + ([getattr(r, m) for m in METRICS] if r.success else ["failed"] * len(METRICS))
                + ["-" if r.delay is None else r.delay] for r in self.runs]
        lines = [head, _text_table(rows, header)]
        for m in ("rms_transmissibility", "wk_rms_acceleration"):
            best, imp, pen = self.best_passive(m), self.improvement(m), self.penalty(m)
            if best is None or not math.isfinite(imp):
                lines.append(f"{m}: no comparison with the passive pipes (runs failed)")
                continue
            against = f"{100 * pen:+.1f} % against the oracle" if math.isfinite(pen) else "oracle failed"
            lines.append(f"{m}: switching {-100 * imp:+.1f} % against the best passive pipe ({best.name}), "
                         f"{against} (negative: switching lower)")
        for n in self.notes:
            lines.append(f"note: {n}")
        return "\n".join(lines)

    def plot(self, path=None, *, title: str | None = None):
        """(i) Time histories of the switching run: base y and mass x, deflection z - z0, and
        the valve position as a step trace; (ii) the transmissibility of every run over
        frequency (stepped: a point per dwell; others: H1 curves), the transition point marked.

        Parameters
        ----------
        path : str or Path, optional
            Save the figure there (PNG unless the suffix says otherwise), atomically.
        title : str, optional
            Figure title (default: the excitation kind).

        Returns ``(fig, axes)`` (axes: displacement, deflection, valve, transmissibility)."""
        from matplotlib.figure import Figure

        from ..plotting.common import log_frequency_axis, pipe_colors, save

        fig = Figure(figsize=(12, 6.5), layout="constrained")
        gs = fig.add_gridspec(3, 2, width_ratios=(1.35, 1.0), height_ratios=(1.2, 1.0, 0.6))
        ax_d = fig.add_subplot(gs[0, 0])
        ax_r = fig.add_subplot(gs[1, 0], sharex=ax_d)
        ax_v = fig.add_subplot(gs[2, 0], sharex=ax_d)
        ax_t = fig.add_subplot(gs[:, 1])
        sw = self.run("switching").run
        if sw is None:
            raise SimulationError(f"the switching run failed ({self.run('switching').message}): nothing to plot")
        res = sw.result
        ax_d.plot(res.t, res.y * 1e3, lw=0.7, color="0.45", label="y (base)")
        ax_d.plot(res.t, res.x * 1e3, lw=0.9, color="C0", label="x (mass)")
        ax_d.set_ylabel("displacement [mm]")
        ax_d.legend(fontsize=8, loc="upper right")
        ax_r.plot(res.t, (res.x - res.y) * 1e3, lw=0.8, color="C2")
        ax_r.set_ylabel("z - z0 [mm]")
        ax_v.step(res.t, sw.valve, where="post", color="C3", lw=1.0)
        used = sorted(set(int(v) for v in np.unique(sw.valve)) | {sw.positions.index(self.below),
                                                                  sw.positions.index(self.above)})
        ax_v.set_yticks(used, [sw.positions[i] for i in used])
        ax_v.set_ylim(min(used) - 0.5, max(used) + 0.5)
        ax_v.set_ylabel("valve")
        ax_v.set_xlabel("time [s]")
        for a in (ax_d, ax_r, ax_v):
            a.grid(True, alpha=0.3)
        ax_d.set_title(f"switching run ({self.controller} controller, {sw.switches} "
                       f"switch{'' if sw.switches == 1 else 'es'})", fontsize=9)

        passive = self.passive
        colors = dict(zip([r.name for r in passive], pipe_colors(len(passive))))
        stepped = self.excitation_kind == "stepped"
        for r in self.runs:
            if not r.success:
                continue
            if r.kind == "switching":
                style = dict(color="C3", lw=2.0, zorder=5)
            elif r.kind == "oracle":
                style = dict(color="k", lw=1.2, ls="--", zorder=6)
            else:
                style = dict(color=colors[r.name], lw=1.0, alpha=0.9)
            mag = np.abs(r.transmissibility)
            if stepped:
                ax_t.plot(r.frequency, mag, marker="o", ms=3.5, label=r.name, **style)
            else:
                ax_t.plot(r.frequency, mag, label=r.name, **style)
        ax_t.axvline(self.f_transition, color="0.5", ls=":", lw=0.8)
        ax_t.plot([self.f_transition], [self.transmissibility_at_transition], marker="*", ms=13, color="gold",
                  markeredgecolor="k", zorder=6, ls="none",
                  label=f"transition ({self.f_transition:.3g} Hz, {self.transmissibility_at_transition:.3g})")
        log_frequency_axis(ax_t)
        ax_t.set_xlabel("frequency [Hz]")
        how = {"stepped": "", "road": " (H1 estimate)"}.get(self.excitation_kind, " (tracked sweep)")
        ax_t.set_ylabel("|X/Y| [-]" + how)
        ax_t.grid(True, which="both", alpha=0.3)
        ax_t.legend(fontsize=8)
        ax_t.set_title("transmissibility" + (" per dwell" if stepped else ""), fontsize=9)
        fig.suptitle(title or f"operating strategy: {self.excitation_kind} excitation")
        if path is not None:
            save(fig, path)
        return fig, (ax_d, ax_r, ax_v, ax_t)


def _text_table(rows, header) -> str:
    def cell(c):
        if isinstance(c, (float, np.floating)):
            return "%.6g" % c
        return str(c)

    cells = [header] + [[cell(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells)


# --- the evaluation ------------------------------------------------------------------------
def _simulate(job):
    """Run one job (top level, so that worker processes can pickle it): ``(SwitchingResult or
    None, wall time [s], error message or "")``."""
    name, suspension, excitation, duration, controller, control_period, t_eval, rtol = job
    t0 = time.perf_counter()
    try:
        sw = simulate_switching(suspension, excitation, duration, controller, control_period=control_period,
                                t_eval=t_eval, options=SolverOptions(rtol=rtol), warn=False)
    except SimulationError as exc:
        return None, time.perf_counter() - t0, str(exc)
    # simulate_switching names its validity notes after the first valve position: use the run's name
    first = f"in run {sw.positions[0]!r}"
    sw.notes = [n.replace(first, f"in run {name!r}") if n.endswith(first) else n for n in sw.notes]
    sw.result.notes = list(sw.notes)
    sw.result.name = name
    return sw, time.perf_counter() - t0, ""


def _check_band(band) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise InputError(f"band = {band!r}: must be two frequencies (f_min, f_max) in Hz") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise InputError(f"band = ({lo:g} Hz, {hi:g} Hz): must satisfy 0 < f_min < f_max")
    return lo, hi


def _build_excitation(kind, band, duration, amplitude, road_class, speed, seed, road_csv, f_tr, opt):
    """(excitation, duration [s], description dict)."""
    if kind == "stepped":
        f = stepped_frequencies(band, opt.points, f_tr)
        dwell = opt.dwell if duration is None else duration / f.size
        if dwell * f.min() < 1 - 1e-9:
            raise InputError(f"dwell = {dwell:.6g} s: shorter than one period of the lowest frequency "
                             f"{f.min():g} Hz ({1 / f.min():.6g} s); give duration >= {f.size / f.min():.6g} s "
                             f"for {f.size} dwells")
        ex = SteppedSine(amplitude, tuple(f), dwell)
        info = {"kind": kind, "amplitude_m": amplitude, "frequencies_hz": [float(v) for v in f], "dwell_s": dwell}
        return ex, ex.duration, info
    T = DEFAULT_DURATION if duration is None else duration
    if kind == "chirp":
        ex = Chirp(amplitude, band[0], band[1], T)
        return ex, T, {"kind": kind, "amplitude_m": amplitude, "f0_hz": band[0], "f1_hz": band[1],
                       "method": "logarithmic"}
    if kind == "startstop":
        ex = RunUpDown(amplitude, band[0], band[1], T / 2)
        return ex, T, {"kind": kind, "amplitude_m": amplitude, "f_min_hz": band[0], "f_max_hz": band[1],
                       "ramp_s": T / 2}
    if road_csv is not None:
        ex = RoadExcitation.from_csv(road_csv, speed, duration)
        return ex, ex.duration, {"kind": kind, "profile": str(road_csv), "speed_m_s": speed}
    ex = RoadExcitation(road_class, speed, T, seed=seed)
    return ex, T, {"kind": kind, "road_class": ex.road_class, "speed_m_s": speed, "seed": seed}


def evaluate_strategy(suspension: Suspension, excitation_kind: str = "stepped", *, controller: str | None = None,
                      road_class: str = "C", speed: float = 20.0, duration: float | None = None,
                      amplitude: float = 1.5e-3, seed: int = 0, road_csv: str | Path | None = None,
                      band: tuple[float, float] = (0.5, 7.0), show_progress: bool | None = None,
                      options: StrategyOptions = StrategyOptions(), workers: int = 1) -> StrategyResult:
    """Evaluate the switching strategy against its oracle and every passive pipe (module docstring).

    Parameters
    ----------
    suspension : Suspension
        The mass rig with a reservoir and at least two pipes; the valve switches between the
        smallest-C_r pipe (below f_tr) and the largest (above), :func:`strategy_pipes`.
    excitation_kind : {"stepped", "chirp", "startstop", "road"}
    controller : {"known", "estimated", "psd"} or None
        Controller of the switching run; None: ``"known"`` for the sine-type excitations,
        ``"psd"`` for roads. ``"known"`` needs a sine-type excitation.
    road_class : str
        ISO 8608 class "A" to "H" of a generated road (ignored with ``road_csv``).
    speed : float
        Vehicle speed [m/s], > 0 (roads).
    duration : float or None
        Simulated time [s], > 0. None: stepped ``points + 1`` dwells of ``options.dwell``; chirp,
        start-stop and generated road 60 s; a measured road the whole profile. For stepped sines a
        duration sets the dwell (duration / dwells).
    amplitude : float
        Base displacement amplitude of the sine-type excitations [m], > 0.
    seed : int
        Seed of the generated road's phases, >= 0.
    road_csv : str or Path or None
        A measured road profile (``distance [m], height [mm]``, :meth:`RoadExcitation.from_csv`)
        instead of a generated one; only with ``excitation_kind="road"``.
    band : (float, float)
        Frequency band [Hz] of the sine-type excitations and of the metrics.
    show_progress : bool or None
        A progress bar over the runs on stderr; None: only on a terminal.
    options : StrategyOptions
        Dwells, fit window, control and sampling rates, Welch segment.
    workers : int
        Processes running the simulations in parallel (1: in this process).

    Returns
    -------
    StrategyResult

    Raises
    ------
    InputError
        An unknown excitation kind or controller, a non-physical value, a suspension without a
        sprung mass or with fewer than two pipes.
    SimulationError
        A run failed (the run is named).
    """
    t_start = time.perf_counter()
    if excitation_kind not in KINDS:
        raise InputError(f"excitation_kind = {excitation_kind!r}: must be one of {', '.join(KINDS)}")
    if controller is None:
        controller = "psd" if excitation_kind == "road" else "known"
    if controller not in CONTROLLERS:
        raise InputError(f"controller = {controller!r}: must be one of {', '.join(CONTROLLERS)} "
                         "(known frequency, zero-crossing estimate, running PSD)")
    if controller == "known" and excitation_kind == "road":
        raise InputError("controller = 'known' needs an excitation with a frequency (stepped, chirp, startstop), "
                         "not a road; use controller = 'psd' or 'estimated'")
    if not isinstance(options, StrategyOptions):
        raise InputError(f"options = {options!r}: must be a StrategyOptions")
    speed = checks.positive("speed", speed, "velocity")
    amplitude = checks.positive("amplitude", amplitude, "length")
    if duration is not None:
        duration = checks.positive("duration", duration, "time")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed = {seed!r}: must be an integer >= 0")
    if road_csv is not None and excitation_kind != "road":
        raise InputError(f"road_csv = {str(road_csv)!r} with excitation_kind = {excitation_kind!r}: "
                         "a road profile needs excitation_kind = 'road'")
    if road_csv is None and excitation_kind == "road":
        letter = road_class.strip().upper() if isinstance(road_class, str) else None
        if letter not in ROAD_CLASSES:
            raise InputError(f"road_class = {road_class!r}: must be one of {', '.join(ROAD_CLASSES)} "
                             "(ISO 8608, A very good to H very poor)")
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InputError(f"workers = {workers!r}: must be an integer >= 1")
    band = _check_band(band)
    if suspension.mass is None:
        raise InputError("the strategy runs on the mass rig: load.mass is not set")
    if suspension.reservoir is None:
        raise InputError("the switching strategy needs a reservoir and at least two pipes; the suspension "
                         "is a closed spring")
    below, above = strategy_pipes(suspension)
    for p in suspension.pipes:
        if p.name in ("switching", "oracle"):
            raise InputError(f"pipe name {p.name!r}: reserved for a run of the evaluation; rename the pipe")
    lin_b = LinearModel.from_suspension(suspension.with_pipe(below))
    lin_a = LinearModel.from_suspension(suspension.with_pipe(above))
    f_tr = lin_b.transition_frequency
    t_tr = lin_b.transmissibility_at_transition
    if f_tr is None or not (math.isfinite(t_tr) and t_tr > 0):
        raise InputError(f"the linear model has no transition point (theta = {lin_b.theta:.6g})")

    excitation, T, info = _build_excitation(excitation_kind, band, duration, amplitude, road_class, speed,
                                            seed, road_csv, f_tr, options)
    if options.control_period > T:
        raise InputError(f"control_period = {options.control_period:g} s: longer than the run ({T:g} s)")
    n = int(math.floor(T * options.sample_rate + 1e-9)) + 1
    t_eval = np.arange(n) / options.sample_rate

    def make_controller():
        if controller == "known":
            return KnownFrequency(f_tr, below, above)
        if controller == "estimated":
            return ZeroCrossingFrequency(f_tr, below, above)
        return PSDRule(f_tr, below, above, lin_b, lin_a)

    if excitation_kind in SINE_KINDS:
        oracle = KnownFrequency(f_tr, below, above, hysteresis=0.0, min_dwell=0.0)
        oracle_label = "known frequency, no hysteresis, no dwell"
    else:
        oracle = TruePSDRule(f_tr, below, above, lin_b, lin_a)
        oracle_label = ("PSD rule on the true ISO 8608 PSD" if road_csv is None
                        else "PSD rule on a centred (non-causal) window")
    labels = {"known": "known frequency", "estimated": "zero-crossing estimate", "psd": "running PSD rule"}
    jobs = [("switching", "switching", labels[controller], make_controller()),
            ("oracle", "oracle", oracle_label, oracle)]
    jobs += [(p.name, "passive", f"fixed valve {p.name}", FixedValve(p.name)) for p in suspension.pipes]
    rtol = options.rtol or (1e-5 if excitation_kind == "road" else 1e-7)
    payload = [(name, suspension, excitation, T, ctrl, options.control_period, t_eval, rtol)
               for name, _, _, ctrl in jobs]

    from .common import progress

    outputs: list = [None] * len(jobs)
    with progress(len(jobs), f"strategy ({excitation_kind})", show_progress) as bar:
        if workers == 1:
            for i, job in enumerate(payload):
                outputs[i] = _simulate(job)
                bar.update(1)
        else:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor, as_completed

            # fork where there is one: spawn would re-run a calling script without a main guard
            methods = multiprocessing.get_all_start_methods()
            context = multiprocessing.get_context("fork" if "fork" in methods else None)
            with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=context) as pool:
                futures = {pool.submit(_simulate, job): i for i, job in enumerate(payload)}
                for fut in as_completed(futures):
                    outputs[futures[fut]] = fut.result()
                    bar.update(1)

    runs, notes = [], []
    for (name, kind, label, _), (sw, elapsed, error) in zip(jobs, outputs):
        if sw is None:
            runs.append(_failed(name, kind, label, elapsed, error))
            notes.append(f"run {name!r} failed: {error}")
            continue
        runs.append(_measure(name, kind, label, sw, elapsed, excitation, excitation_kind, band, f_tr, below,
                             above, suspension, options, controller in ("known", "estimated")))
        notes.extend(sw.notes)
    for note in notes:
        warnings.warn(note, ValidityWarning, stacklevel=2)
    return StrategyResult(f_transition=float(f_tr), transmissibility_at_transition=float(t_tr), below=below,
                          above=above, excitation_kind=excitation_kind, controller=controller,
                          excitation=excitation, duration=float(T), band=band, runs=runs, notes=notes,
                          elapsed=time.perf_counter() - t_start, excitation_info=info)


def _failed(name, kind, label, elapsed, error) -> StrategyRun:
    nan = math.nan
    return StrategyRun(name=name, kind=kind, controller=label, run=None, rms_transmissibility=nan,
                       peak_transmissibility=nan, wk_rms_acceleration=nan, rms_rattle=nan, max_rattle=nan,
                       switches=0, frequency=np.array([]), transmissibility=np.array([], complex), elapsed=elapsed,
                       success=False, message=error)


def _measure(name, kind, label, sw: SwitchingResult, elapsed, excitation, excitation_kind, band, f_tr, below,
             above, suspension, opt: StrategyOptions, estimates_frequency: bool) -> StrategyRun:
    res = sw.result
    fs = opt.sample_rate
    if excitation_kind == "stepped":
        freq = np.asarray(excitation.frequencies)
        T = dwell_transmissibility(res.t, res.x, res.y, excitation, opt.fit_fraction)
    elif hasattr(excitation, "frequency_at"):  # chirp, run-up/run-down: track the sweep
        freq, T = sweep_transmissibility(res.t, res.x, res.y, excitation, band)
        if freq.size == 0:
            raise InputError(f"the run ({res.t[-1]:.6g} s) is too short to track the sweep over "
                             f"{band[0]:g}-{band[1]:g} Hz")
    else:
        seg = min(opt.segment, res.t[-1] / 2)
        nperseg = max(16, int(round(seg * fs)))
        f, h = h1_transmissibility(res.y, res.x, fs, nperseg)
        inside = (f >= band[0]) & (f <= band[1])
        if not np.any(inside):
            raise InputError(f"the run ({res.t[-1]:.6g} s) is too short for a transmissibility estimate over "
                             f"{band[0]:g}-{band[1]:g} Hz: Welch bins are {fs / nperseg:.3g} Hz apart")
        freq, T = f[inside], h[inside]
    mag = np.abs(T)
    accel = res.force / suspension.mass - suspension.load.gravity
    rattle = res.x - res.y
    delays, sdelays = [], []
    if kind == "switching" and hasattr(excitation, "frequency_at"):
        tc = np.arange(0, int(round(res.t[-1] / opt.control_period)) + 1) * opt.control_period
        f_true = np.asarray(excitation.frequency_at(tc), float)
        if estimates_frequency:
            delays = crossing_delays(tc, f_true, sw.estimate_t, sw.estimate, f_tr)
        sdelays = _switch_delays(sw, tc, f_true, f_tr, below, above)
    return StrategyRun(name=name, kind=kind, controller=label, run=sw,
                       rms_transmissibility=float(np.sqrt(np.mean(mag**2))),
                       peak_transmissibility=float(np.max(mag)),
                       wk_rms_acceleration=weighted_rms(accel, fs, "k"),
                       rms_rattle=float(np.sqrt(np.mean(rattle**2))),
                       max_rattle=float(np.max(np.abs(rattle))),
                       switches=sw.switches, frequency=np.asarray(freq, float), transmissibility=np.asarray(T),
                       delays=delays, switch_delays=sdelays, elapsed=elapsed)
