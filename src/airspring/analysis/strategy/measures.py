"""Measurements of the strategy's runs: the transmissibility of a stepped sine (per-dwell sine
fits), of a sweep (tracked at its instantaneous frequency) and of a road (H1 estimate), the
estimator's and the valve's delays after the true frequency crosses f_tr, and the metrics of a
whole run (:func:`measure_run`)."""

from __future__ import annotations

import math

import numpy as np

from ...errors import InputError
from ...signals.comfort import weighted_rms
from ..quarter_car import road_holding
from ...signals.excitation import SteppedSine
from ...solvers.switching import SwitchingResult
from .options import StrategyOptions
from .result import StrategyRun

__all__ = ["stepped_frequencies", "sine_fit", "dwell_transmissibility", "h1_transmissibility",
           "sweep_transmissibility", "crossing_delays", "measure_run", "failed_run"]


def stepped_frequencies(band: tuple[float, float], points: int, f_transition) -> np.ndarray:
    """``points`` log-spaced frequencies over ``band`` [Hz] with ``f_transition`` [Hz] among them
    (added, or replacing the nearest point when closer than a quarter of the log step; left out
    when outside the band). ``f_transition`` may be several frequencies (a network's envelope
    breaks), each placed so in turn."""
    f = np.geomspace(band[0], band[1], points)
    step = math.log(band[1] / band[0]) / (points - 1)
    for f_tr in np.atleast_1d(np.asarray([] if f_transition is None else f_transition, float)):
        if not band[0] <= f_tr <= band[1]:
            continue
        k = int(np.argmin(np.abs(np.log(f / f_tr))))
        if abs(math.log(f[k] / f_tr)) < 0.25 * step:
            f[k] = f_tr
        else:
            f = np.sort(np.append(f, f_tr))
    return f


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
    from scipy.signal import csd, welch  # here: loading scipy.signal costs start-up

    f, p_yx = csd(y, x, fs=fs, nperseg=nperseg)
    _, p_yy = welch(y, fs=fs, nperseg=nperseg)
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


def failed_run(name, kind, label, elapsed, error, quarter: bool = False) -> StrategyRun:
    """The :class:`StrategyRun` of a simulation that failed: NaN metrics (with ``quarter`` the
    quarter car's too), ``error`` as message."""
    nan = math.nan
    return StrategyRun(name=name, kind=kind, controller=label, run=None, rms_transmissibility=nan,
                       peak_transmissibility=nan, wk_rms_acceleration=nan, rms_rattle=nan, max_rattle=nan,
                       switches=0, frequency=np.array([]), transmissibility=np.array([], complex), elapsed=elapsed,
                       success=False, message=error, tyre_load_rms=nan if quarter else None,
                       lift_time=nan if quarter else None)



def measure_run(name, kind, label, sw: SwitchingResult, elapsed, excitation, excitation_kind, band, f_tr, below,
                above, suspension, opt: StrategyOptions, estimates_frequency: bool) -> StrategyRun:
    """The metrics of one run (the package docstring says which) as a :class:`StrategyRun`.

    Raises InputError when the run is too short for a transmissibility estimate over ``band``."""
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
    quarter = "tyre_force" in res.signals  # a rig with a tyre (the quarter car): its road holding
    accel = res.force / suspension.mass - suspension.load.gravity
    rattle = res.signals["travel"] if quarter else res.x - res.y
    tyre, lift, first = road_holding(res, suspension, fs) if quarter else (None, None, None)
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
                       delays=delays, switch_delays=sdelays, elapsed=elapsed, tyre_load_rms=tyre, lift_time=lift,
                       first_lift=first)
