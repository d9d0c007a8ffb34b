"""Analyses on the quarter car (a suspension with ``[wheel]``, the rig ``"quarter"``): what the
body feels and how the tyre holds the road.

* :func:`analysis_rig` -- the rig the analyses drive a suspension on: ``"quarter"`` with a wheel,
  else ``"mass"``;
* :func:`quarter_car_linear` -- the linearized quarter car's responses to the road, per unit road
  displacement: body displacement ``x`` [-], body acceleration ``a`` [1/s^2], travel [-] and
  dynamic tyre load ``tyre_force`` [N/m] (the outputs of the quarter car's
  :class:`~airspring.model.linearize.LinearSystem` from :func:`airspring.model.linearize.linearize`);
* :func:`road_run` -- time marching over an ISO 8608 road (:mod:`airspring.signals.road`) for every
  pipe: ISO 2631 Wk-weighted RMS body acceleration (comfort), RMS travel, RMS dynamic tyre load
  over the static tyre load (road holding), and when the tyre left the road.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..model.rigs import QuarterCarRig
from ..model.suspension import Suspension
from ..diagnostics.validity import response_thermal_notes, warn as warn_validity
from .common import response_frequency

__all__ = ["analysis_rig", "quarter_car_linear", "QUARTER_CAR_OUTPUTS", "RoadRun", "road_run", "road_holding"]

#: The quarter car's outputs a frequency response gives beside the body's transmissibility.
QUARTER_CAR_OUTPUTS = QuarterCarRig.extra_outputs


def analysis_rig(suspension: Suspension) -> str:
    """``"quarter"`` for a suspension with ``[wheel]``, else ``"mass"``."""
    return "quarter" if suspension.is_quarter_car else "mass"


def quarter_car_linear(suspension: Suspension, frequencies) -> dict:
    """The linearized quarter car's responses to a road displacement Y at frequencies f [Hz]:
    ``{"x": X/Y, "a": A/Y, "travel": (X - X_w)/Y, "tyre_force": F_t/Y}`` (complex arrays)."""
    from ..model.linearize import linearize

    if not suspension.is_quarter_car:
        raise InputError(f"pipe {suspension.name!r}: the quarter car's responses need [wheel]")
    lin = linearize(suspension, "quarter")
    return {k: lin.frequency_response(np.asarray(frequencies, float).ravel(), k) for k in ("x", "a", "travel", "tyre_force")}


def road_holding(result, suspension: Suspension, fs: float, discard: float = 0.0) -> tuple:
    """A quarter car's road holding over a run sampled uniformly at ``fs`` [Hz]: (RMS dynamic
    tyre load over the static tyre load (M + m_w) g from ``discard`` [s] on [-], time with the
    tyre off the road [s], when it first left the road [s] or None)."""
    keep = result.t >= discard
    static = (suspension.mass + suspension.wheel.mass) * suspension.load.gravity
    ratio = float(np.sqrt(np.mean(result.signals["tyre_force"][keep] ** 2))) / static
    off = ~np.asarray(result.signals["contact"], bool)
    first = float(result.t[np.argmax(off)]) if np.any(off) else None
    return ratio, float(np.sum(off)) / fs, first


@dataclass
class RoadRun:
    """A quarter car's run over a road, per pipe.

    Attributes
    ----------
    pipes : list of str
    comfort : ndarray
        Wk-weighted RMS body acceleration (ISO 2631-1) [m/s^2].
    travel_rms : ndarray
        RMS suspension travel [m].
    tyre_load_rms : ndarray
        RMS dynamic tyre load over the static tyre load (M + m_w) g [-] (road holding).
    lift_time : ndarray
        Time with the tyre off the road [s] (0: it never lifted).
    first_lift : list of float or None
        When the tyre first left the road [s].
    speed, duration : float
    road_class : str
    results : list of SimulationResult
    notes : list of str
    """

    pipes: list
    comfort: np.ndarray
    travel_rms: np.ndarray
    tyre_load_rms: np.ndarray
    lift_time: np.ndarray
    first_lift: list
    speed: float
    duration: float
    road_class: str
    results: list = field(default_factory=list, repr=False)
    notes: list = field(default_factory=list)

    def _measures(self, i: int) -> dict:
        return {"comfort_m_per_s2": float(self.comfort[i]), "travel_rms_m": float(self.travel_rms[i]),
                "tyre_load_rms": float(self.tyre_load_rms[i]), "lift_time_s": float(self.lift_time[i]),
                "first_lift_s": self.first_lift[i]}

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): per pipe
        ``comfort_m_per_s2``, ``travel_rms_m``, ``tyre_load_rms``, ``lift_time_s``,
        ``first_lift_s`` (null: never); ``road_class``, ``speed_m_per_s``, ``duration_s``, ``notes``."""
        from ..io.results import result_dict

        return result_dict("road", {p: self._measures(i) for i, p in enumerate(self.pipes)},
                           road_class=self.road_class, speed_m_per_s=float(self.speed), duration_s=float(self.duration),
                           notes=list(self.notes))

    def to_csv(self, path) -> None:
        """Write ``pipe, comfort_m_per_s2, travel_rms_m, tyre_load_rms, lift_time_s, first_lift_s``,
        one row per pipe, atomically."""
        from ..io.results import write_table

        rows = [self._measures(i) for i in range(len(self.pipes))]
        cols = {"pipe": np.array(self.pipes, dtype=object)}
        for k in rows[0] if rows else ():
            cols[k] = np.array([math.nan if r[k] is None else r[k] for r in rows], float)
        write_table(path, cols)

    def table(self) -> str:
        """The text the command line prints: the road, then one row per pipe, then the notes."""
        from ..io.tables import text_table

        rows = [[p, float(c), float(t) * 1e3, float(r), float(lt), "-" if fl is None else f"{fl:.4g}"]
                for p, c, t, r, lt, fl in zip(self.pipes, self.comfort, self.travel_rms, self.tyre_load_rms,
                                              self.lift_time, self.first_lift)]
        lines = [f"ISO 8608 class {self.road_class} at {self.speed:g} m/s for {self.duration:g} s",
                 text_table(rows, ["pipe", "comfort a_w [m/s^2]", "travel RMS [mm]", "tyre_load_rms",
                                   "lift_time [s]", "first_lift [s]"])]
        return "\n".join(lines + [f"note: {n}" for n in self.notes])

    def plot(self, path=None, *, title: str | None = None):
        """Body acceleration, travel and dynamic tyre load against time, one line per pipe
        (:func:`airspring.plotting.runs.plot_road_run`)."""
        from ..plotting.runs import plot_road_run

        return plot_road_run(self, path=path, title=title)


#: How a road run integrates by default: BDF (on a smooth road 2-3 times fewer right-hand sides than
#: Radau for the same tolerance; docs/quarter_car.md has the numbers).
ROAD_SOLVER = ("BDF", 1e-8)


def _own_thermal_notes(v) -> list:
    """The thermal note of a run of ``v`` at its linear body mode's frequency
    (:func:`~airspring.analysis.common.response_frequency`)."""
    f, what = response_frequency(v)
    return response_thermal_notes(v, f, name=v.name, frequency_of=what)


def road_run(suspension: Suspension, road_class: str = "C", speed: float = 20.0, duration: float = 20.0, *,
             seed: int = 0, fs: float = 200.0, discard: float | None = None, options=None,
             interpolation: str = "quintic") -> RoadRun:
    """Every passive pipe of a quarter car over an ISO 8608 road of ``road_class`` at ``speed``
    [m/s] for ``duration`` [s] (the first ``discard`` seconds left out of the measures, default
    the smaller of 2 s and a fifth of the run; sampled at ``fs`` [Hz]); the same road for every
    pipe (``seed``), interpolated between its samples by ``interpolation``
    (:class:`airspring.signals.road.RoadExcitation`; the default quintic spline is smooth, so the
    integrator is not stopped by a kink every sample, and its exact derivative is the tyre
    damping's road velocity). ``options`` default: BDF at rtol 1e-8 (:data:`ROAD_SOLVER`)."""
    from ..signals.comfort import weighted_rms
    from ..signals.road import RoadExcitation
    from ..solvers.simulate import SolverOptions, simulate_batch

    if not suspension.is_quarter_car:
        raise InputError("a quarter-car road run needs a config with [wheel] (wheel.mass, wheel.tyre_stiffness)")
    discard = min(2.0, 0.2 * duration) if discard is None else discard
    if not 0.0 <= discard < duration:
        raise InputError(f"discard = {discard} s: must be in [0, duration = {duration} s)")
    ex = RoadExcitation(road_class, speed, duration, seed=seed, interpolation=interpolation)
    t = np.arange(int(round(duration * fs)) + 1) / fs
    variants = suspension.variants()
    method, rtol = ROAD_SOLVER
    sims = simulate_batch(variants, ex, duration, rig="quarter", t_eval=t,
                          options=options or SolverOptions(method=method, rtol=rtol))
    keep = t >= discard
    comfort = np.array([weighted_rms(r.signals["a"], fs, "k", discard=discard) for r in sims])
    travel = np.array([float(np.sqrt(np.mean(r.signals["travel"][keep] ** 2))) for r in sims])
    held = [road_holding(r, v, fs, discard) for r, v in zip(sims, variants)]
    tyre = np.array([h[0] for h in held])
    lift = np.array([h[1] for h in held])
    first = [h[2] for h in held]
    # the chambers' law over the road's band (a measured road: at the body mode), as a frequency run's
    band = (ex.n_min * ex.speed, ex.n_max * ex.speed) if ex.road_class is not None else None
    own = [n for v in variants for n in (response_thermal_notes(v, band, name=v.name) if band else
                                         _own_thermal_notes(v))]
    warn_validity(own, stacklevel=2)
    for r, v in zip(sims, variants):
        r.validity += [n for n in own if n.run == v.name]
    notes = list(dict.fromkeys(m for r in sims for m in r.notes + [n.message for n in r.validity]))
    return RoadRun(pipes=[v.name for v in variants], comfort=comfort, travel_rms=travel, tyre_load_rms=tyre,
                   lift_time=lift, first_lift=first, speed=float(speed), duration=float(duration),
                   road_class=ex.road_class, results=sims, notes=notes)
