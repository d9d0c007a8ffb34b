"""Frequency responses: dynamic stiffness (stiffness rig) and transmissibility (mass rig).

Linear: eqs. (24) and (30). Nonlinear: the periodic steady state of the nonlinear model under a sine
of the given amplitude (transients decayed and verified, :mod:`airspring.solvers.steady`), reduced to first
harmonics: ``k = -F1/Z1`` (docs/theory.md section 3), ``T = X1/Y1``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from .. import plotting
from ..errors import InputError
from ..model.linear import LinearModel
from ..model.linearize import linearize
from ..model.problem import Problem
from ..model.rigs import rig_class
from ..io.results import finite_list, result_dict, stack_tables, write_table
from ..io.tables import text_table
from ..solvers.steady import SteadyStateOptions, check_on_failure, settle_failures, steady_states
from ..model.suspension import Suspension
from ..diagnostics.linear_notes import small_amplitude_notes
from ..diagnostics.validity import band_notes, notes_to_dicts, regime as flow_regime
from ..parallel import progress_bar
from .common import check_frequencies, check_model
from .quarter_car import analysis_rig

__all__ = ["FrequencyResponse", "dynamic_stiffness", "transmissibility", "refine_grid", "POLE_GAP"]

#: A refined grid adds no point closer than this (relative) to an undamped resonance, where the
#: linear X/Y is infinite (a point on it would read 1e15): |X/Y| stays below about 1/(2 POLE_GAP).
POLE_GAP = 1e-3


@dataclass
class FrequencyResponse:
    """A frequency response per pipe.

    Attributes
    ----------
    kind : {"stiffness", "transmissibility"}
    model : {"linear", "nonlinear"}
    pipes : list of str
    frequency : ndarray, shape (n_f,)
        [Hz].
    response : ndarray, complex, shape (n_pipes, n_f)
        k(j w) = -F1/Z1 [N/m] or X1/Y1 [-].
    linear : ndarray, complex, shape (n_pipes, n_f)
        The linear model's response at the same frequencies (for comparison).
    amplitude : float or None
        Excitation amplitude [m] (nonlinear).
    periods : ndarray or None
        Work per point (nonlinear): harmonics retained (harmonic balance) or periods integrated
        (time marching).
    method : ndarray of str or None
        Steady-state method used per point ("harmonic" or "march").
    notes : list of str
        Validity notes (laminar flow, stroke): the messages of ``validity``.
    validity : list of ValidityNote
        Where the response was computed outside the model's validity, one note per pipe and kind
        (the worst frequency named; :mod:`airspring.diagnostics.validity`).
    regime : dict of str -> Regime
        Each pipe's flow regime: peak Reynolds and Mach numbers and time fraction choked (the
        nonlinear model), the Helmholtz frequency against the band of ``frequency``.
    rig : str
        The rig: ``"stiffness"``, ``"mass"``, or ``"quarter"`` (a suspension with ``[wheel]``:
        ``response`` is then body over road, X1/Y1).
    outputs, linear_outputs : dict of ndarray, complex, (n_pipes, n_f)
        The quarter car's other responses per road displacement (nonlinear and linear): ``a``
        (body acceleration [1/s^2]), ``travel`` [-], ``tyre_force`` (dynamic tyre load [N/m]).
    undamped : list of (float or None)
        Per pipe, the linear model's undamped resonance [Hz] (a closed spring on the mass rig:
        X/Y is infinite there), None where it is damped; a refined grid has no point within
        :data:`POLE_GAP` of it, and the plot's range leaves it out.
    failures : list of PointFailure
        The (pipe, frequency) points without a verified steady state (nonlinear model,
        ``on_failure="record"``): their ``response`` and ``outputs`` are NaN.
    """

    kind: str
    model: str
    pipes: list
    frequency: np.ndarray
    response: np.ndarray
    linear: np.ndarray
    amplitude: float | None = None
    periods: np.ndarray | None = None
    notes: list = field(default_factory=list)
    f_transition: list | None = None
    method: np.ndarray | None = None
    validity: list = field(default_factory=list)
    regime: dict = field(default_factory=dict)
    rig: str = ""
    outputs: dict = field(default_factory=dict)
    linear_outputs: dict = field(default_factory=dict)
    undamped: list = field(default_factory=list)
    failures: list = field(default_factory=list)

    @property
    def magnitude(self) -> np.ndarray:
        """|response| [N/m or -]."""
        return np.abs(self.response)

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of the response [deg]."""
        return np.degrees(np.angle(self.response))

    def columns(self) -> dict:
        """Table columns, one row per pipe and frequency."""
        mag = "magnitude_n_per_m" if self.kind == "stiffness" else "magnitude"
        tables = [{"pipe": p, "frequency_hz": self.frequency, mag: self.magnitude[i],
                   "phase_deg": self.phase_deg[i]} for i, p in enumerate(self.pipes)]
        if self.failures:  # which rows failed, and why
            why = {(x.pipe, float(x.frequency)): x.reason for x in self.failures}
            for t, p in zip(tables, self.pipes):
                t["status"] = np.array([f"failed: {why[(p, float(f))]}" if (p, float(f)) in why else "ok"
                                        for f in self.frequency], dtype=object)
        return stack_tables(tables)

    def to_csv(self, path) -> None:
        """Write ``pipe,frequency_hz,magnitude[_n_per_m],phase_deg`` (atomically); with failed
        points their values empty and a ``status`` column (``ok`` or ``failed: REASON``)."""
        write_table(path, self.columns())

    #: The key of the response's modulus (:mod:`airspring.io.glossary`), by kind.
    _MAGNITUDE = {"stiffness": "magnitude_n_per_m", "transmissibility": "magnitude"}
    #: The key of the modulus of each of the quarter car's outputs per road displacement.
    _OUTPUT_KEYS = {"x": "x_magnitude", "a": "a_magnitude_per_s2", "travel": "travel_magnitude",
                    "tyre_force": "tyre_force_magnitude_n_per_m"}

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): ``frequency_hz`` at the
        top; per pipe ``magnitude`` (|X/Y|) or ``magnitude_n_per_m`` (|k|) and ``phase_deg``,
        null at a failed point (and on a quarter car the modulus of each output per road
        displacement); ``kind``, ``model``, ``rig``, ``amplitude_m``, ``notes``, ``validity``,
        ``regime`` (per pipe), ``failures``."""
        mag = self._MAGNITUDE.get(self.kind, "magnitude")
        pipes = {p: {mag: finite_list(self.magnitude[i]), "phase_deg": finite_list(self.phase_deg[i])}
                 for i, p in enumerate(self.pipes)}
        if self.outputs:  # a quarter car's body acceleration, travel and dynamic tyre load per road displacement
            for i, p in enumerate(self.pipes):
                for k, v in self.outputs.items():
                    pipes[p][self._OUTPUT_KEYS.get(k, f"{k}_magnitude")] = finite_list(np.abs(v[i]))
        for p, g in self.regime.items():
            if p in pipes:
                pipes[p]["regime"] = g.to_dict()
        return result_dict("frequency_response", pipes, kind=self.kind, model=self.model, rig=self.rig or None,
                           amplitude_m=self.amplitude, frequency_hz=self.frequency.tolist(),
                           notes=list(self.notes), validity=notes_to_dicts(self.validity),
                           failures=[x.to_dict() for x in self.failures])

    def table(self) -> str:
        """The text table: one row per frequency, each pipe's modulus and phase (``failed`` where
        the point failed)."""
        what = "|k| [N/m]" if self.kind == "stiffness" else "|X/Y|"
        head = (["frequency [Hz]"] + [f"{p} {what}" for p in self.pipes]
                + [f"{p} phase [deg]" for p in self.pipes])

        def cell(v):
            return float(v) if np.isfinite(v) else "failed"

        rows = [[float(f)] + [cell(m) for m in self.magnitude[:, j]] + [cell(p) for p in self.phase_deg[:, j]]
                for j, f in enumerate(self.frequency)]
        return text_table(rows, head)

    def plot(self, path=None, *, layout: str = "overlay", title: str | None = None):
        """Bode plot (modulus and phase) of every pipe; the linear model dashed when nonlinear.

        ``layout="grid"``: one column per pipe, as in the paper's Figs. 3, 6, 8, 12. Returns
        (fig, axes); saves to ``path`` if given.
        """
        return plotting.plot_frequency_response(self, path=path, layout=layout, title=title)


def refine_grid(frequencies, curves, *, tolerance: float = 5e-3, max_added: int | None = None) -> np.ndarray:
    """The log grid ``frequencies`` [Hz] with points added where the curves bend.

    ``curves`` are callables ``f -> response`` (complex, e.g. the linear model's k or X/Y). On a
    16 times finer log grid between the ends, every local maximum and minimum of ``|response|``
    is added, then the point where ``|response|`` interpolated linearly in log-log between the
    points kept is furthest from the curve, until it is within ``tolerance`` (relative)
    everywhere or ``max_added`` points (default: as many as given) were added. A peak's height
    is then that of the curve, not of the grid.
    """
    f = np.unique(np.asarray(frequencies, float))
    if f.size < 2:
        return f
    max_added = f.size if max_added is None else int(max_added)
    fine = np.unique(np.concatenate([f, np.geomspace(f[0], f[-1], 16 * f.size)]))
    with np.errstate(all="ignore"):
        mags = [np.abs(np.asarray(c(fine))) for c in curves]
    ok = [i for i, m in enumerate(mags) if np.all(np.isfinite(m)) and np.all(m > 0)]
    curves = [curves[i] for i in ok]
    extrema = []
    for c, m in zip(curves, (mags[i] for i in ok)):  # resonance peaks, antiresonances: located exactly
        up = (m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:])
        down = (m[1:-1] < m[:-2]) & (m[1:-1] <= m[2:])
        for k in np.flatnonzero(up | down)[:max_added] + 1:
            extrema.append(_extremum(c, fine[k - 1], fine[k + 1], 1.0 if up[k - 1] else -1.0))
    if extrema:  # and a local grid around each, for a sharp peak's flanks
        local = [np.geomspace(e / (1 + 0.02), e * (1 + 0.02), 33) for e in extrema]
        fine = np.unique(np.concatenate([fine, extrema, *local]))
        fine = fine[(fine >= f[0]) & (fine <= f[-1])]
    with np.errstate(all="ignore"):
        mags = [np.abs(np.asarray(c(fine))) for c in curves]
    keep = np.isin(fine, np.concatenate([f, extrema]))
    n0 = f.size
    lf = np.log(fine)
    while int(keep.sum()) - n0 < max_added:
        idx = np.flatnonzero(keep)
        worst, at = 0.0, -1
        for m in mags:
            lm = np.log(m)
            err = np.abs(np.expm1(np.interp(lf, lf[idx], lm[idx]) - lm))
            k = int(np.argmax(err))
            if err[k] > worst:
                worst, at = float(err[k]), k
        if worst <= tolerance:
            break
        keep[at] = True
    return fine[keep]


def _extremum(curve, a: float, b: float, sign: float) -> float:
    """The frequency in [a, b] [Hz] where ``sign * |curve|`` is largest (golden section in log f)."""
    g = (math.sqrt(5) - 1) / 2
    lo, hi = math.log(a), math.log(b)

    def h(x):
        with np.errstate(all="ignore"):  # an undamped pole: |curve| = inf there
            return -sign * float(np.abs(np.asarray(curve(np.array([math.exp(x)]))))[0])

    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    h1, h2 = h(x1), h(x2)
    for _ in range(80):
        if h1 <= h2:
            hi, x2, h2 = x2, x1, h1
            x1 = hi - g * (hi - lo)
            h1 = h(x1)
        else:
            lo, x1, h1 = x1, x2, h2
            x2 = lo + g * (hi - lo)
            h2 = h(x2)
    return math.exp(0.5 * (lo + hi))


def _response(suspension: Suspension, kind: str, frequencies, amplitude: float, model: str,
              options: SteadyStateOptions, show_progress: bool | None, refine: bool = False,
              on_failure: str = "record") -> FrequencyResponse:
    model = check_model(model)
    check_on_failure(on_failure)
    f = check_frequencies(frequencies)
    if not amplitude > 0:
        raise InputError(f"amplitude = {amplitude!r} m: must be > 0")
    rig = rig_class("stiffness" if kind == "stiffness" else analysis_rig(suspension))
    if rig.requires_mass and suspension.mass is None:
        raise InputError(f"{kind} needs a sprung mass: load.mass is not set")
    variants = [rig.on_rig(v) for v in suspension.variants()]
    names = [v.name for v in variants]
    lms = [LinearModel.from_suspension(v) for v in variants]
    # the linear curve of each variant: the rig's (k on the stiffness rig, X/Y on the mass rig), or
    # on a rig with further outputs (the quarter car) its LinearSystem's body/road and outputs
    systems = [linearize(v, rig.name) for v in variants] if rig.extra_outputs else None
    curves = ([q.frequency_response for q in systems] if systems else
              [functools.partial(rig.linear_response, lm) for lm in lms])
    undamped = [_undamped_resonance(lm) if rig.undamped_pole else None for lm in lms]
    if refine:
        g = refine_grid(f, curves)
        for fp in undamped:  # no added point on an undamped pole: |X/Y| is infinite there, not a number
            if fp:
                g = g[np.isin(g, f) | (np.abs(g / fp - 1.0) >= POLE_GAP)]
        if model == "nonlinear" and not rig.drives_height:
            # an added point never makes the run fail: none where the linear model's height
            # z0 +- a |X/Y - 1| leaves the spring laws' range (the sharp peak of a light damping)
            keep = np.isin(g, f)
            inside = np.ones_like(keep)
            with np.errstate(all="ignore"):
                for i, v in enumerate(variants):
                    lo, hi = v.spring.physical_range
                    dz = amplitude * np.abs(systems[i].frequency_response(g, "travel") if systems
                                            else rig.linear_travel(lms[i], g))
                    inside &= (v.spring.height - dz > lo) & (v.spring.height + dz < hi)
            g = g[keep | inside]
        f = g
    lin = np.array([curve(f) for curve in curves])
    ftr = [lm.transition_frequency for lm in lms]
    outputs, linear_outputs = {}, {}
    if rig.extra_outputs:
        linear_outputs = {k: np.array([q.frequency_response(f, k) for q in systems]) for k in rig.extra_outputs}
    periods = None
    validity: list = []
    method = None
    failures: list = []
    if model == "linear":
        resp = lin.copy()
        outputs = {k: v.copy() for k, v in linear_outputs.items()}
        band = (float(np.min(f)), float(np.max(f)))
        regimes = {v.name: flow_regime(v, band=band) for v in variants}
        # the zero-amplitude limit of an amplitude-dependent flow law (pipe, orifice), then the band's notes
        validity = small_amplitude_notes(suspension) + [n for g in regimes.values() for n in band_notes(g)]
    else:
        with progress_bar(len(variants) * f.size, f"{kind} ({model})", show_progress) as bar:
            batch = steady_states(Problem(variants, rig), f, amplitude, options=options,
                                  bar=bar, on_failure=on_failure)
        settle_failures(batch.failures, len(variants) * f.size, kind)
        h = batch.harmonics
        with np.errstate(invalid="ignore"):  # a failed point: NaN
            resp = rig.response(h)
            outputs = rig.extra_responses(h)
        periods, validity, method, failures = batch.work, batch.validity, batch.method, batch.failures
        regimes = batch.regime
    return FrequencyResponse(kind=kind, model=model, pipes=names, frequency=f, response=resp, linear=lin,
                             amplitude=amplitude if model == "nonlinear" else None, periods=periods,
                             notes=[n.message for n in validity], f_transition=ftr, method=method,
                             validity=validity, regime=regimes, rig=rig.name, outputs=outputs,
                             linear_outputs=linear_outputs, undamped=undamped, failures=failures)


def _undamped_resonance(lm) -> float | None:
    """The natural frequency [Hz] of ``lm`` if its pole pair is undamped (xi = 0), else None."""
    try:
        xi, fn = lm.damping_ratio, lm.natural_frequency
    except (AttributeError, InputError):
        return None
    return float(fn) if xi == 0 and fn else None


def dynamic_stiffness(suspension: Suspension, frequencies, *, amplitude: float = 5e-3,
                      model: str = "nonlinear", options: SteadyStateOptions = SteadyStateOptions(),
                      show_progress: bool | None = None, refine: bool = False,
                      on_failure: str = "record") -> FrequencyResponse:
    """Dynamic stiffness of the stiffness rig, ``k(j w) = -F1/Z1`` [N/m].

    The rig has no mass (any sprung mass is unused) and is at the suspension's static pressure;
    the height is driven as ``z = z0 + a sin(2 pi f t)``.

    Parameters
    ----------
    suspension : Suspension
        One or several pipes (each analysed).
    frequencies : array_like
        [Hz], > 0.
    amplitude : float
        a [m] (nonlinear model only).
    model : {"nonlinear", "linear"}
    options : SteadyStateOptions
    show_progress : bool or None
        Progress bar (None: only on a terminal).
    refine : bool
        Add frequencies where the linear model's response bends (its peaks, :func:`refine_grid`),
        so that a peak's height is right to 0.5 % and not an artefact of a coarse grid.
    on_failure : {"record", "raise"}
        A point without a verified steady state (nonlinear model): "record" (default) keeps the
        others, the point NaN and listed in ``failures`` (a :class:`~airspring.errors.FailureWarning`
        says so; if every point fails, :class:`~airspring.errors.SimulationError`); "raise": the
        first failure raises.

    Returns
    -------
    FrequencyResponse
    """
    return _response(suspension, "stiffness", frequencies, amplitude, model, options, show_progress, refine,
                     on_failure)


def transmissibility(suspension: Suspension, frequencies, *, amplitude: float = 1.5e-3,
                     model: str = "nonlinear", options: SteadyStateOptions = SteadyStateOptions(),
                     show_progress: bool | None = None, refine: bool = False,
                     on_failure: str = "record") -> FrequencyResponse:
    """Transmissibility of the mass rig, ``X1/Y1`` (absolute mass displacement over base).

    Parameters are as for :func:`dynamic_stiffness`; the base moves as ``y = a sin(2 pi f t)``.
    A suspension with ``[wheel]`` is a quarter car: the road moves as y, the response is the
    body's X1/Y1 and ``outputs`` hold body acceleration, travel and dynamic tyre load per road.
    """
    return _response(suspension, "transmissibility", frequencies, amplitude, model, options, show_progress, refine,
                     on_failure)
