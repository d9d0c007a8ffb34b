"""The nonlinear half car or full car over an ISO 8608 road, marched in time
(:class:`~airspring.model.vehicle_nonlinear.VehicleNonlinear`, ``airspring vehicle CONFIG --march``).

The roads: one track (half car) or two (full car, left and right), each an ISO 8608 profile
(:func:`airspring.signals.road.road_profile`, through :class:`~airspring.signals.road.RoadExcitation`
with its quintic spline, as the quarter car's road run: smooth, its exact derivative the tyre
damping's road velocity). Corner k, at x_k ahead of the centre of gravity, drives its track
``lag_k = (x_front - x_k) / V`` later than the front axle (the wheelbase delay):

    y_k(t) = y_track(t - lag_k),   y_track(t) = 0 for t <= 0

(the rear wheels run on the level start of the road until they reach it: the front's input
exactly, delayed). The left and right tracks: ``tracks="independent"`` (the default for now:
seeds ``seed`` and ``seed + 1``, no two-track coherence; the linear run's cross-spectrum has the
isotropic coherence, :func:`airspring.signals.road.isotropic_coherence`), or ``"same"`` (one profile
under both: fully coherent, a pure heave and pitch input).

The march: SUNDIALS CVODE (BDF, dense direct solver) through scikit-sundae's Python callbacks
with the composite's exact Jacobian, restarted at each corner's lag (the rear road's start: its rate
jumps from 0), at the tolerances of the quarter car's road run (rtol 1e-8, atol 1e-10 times each
state's scale, both times :data:`~airspring.solvers.compiled_march.CVODE_TIGHTEN` as the compiled
engine does). Chosen by measurement (benchmarks/results.md, "vehicle march"): scipy's BDF on the
same callbacks took more right-hand sides and its Python step loop costs more than CVODE's.
A spring leaving its laws' height range stops the run with a :class:`SimulationError` naming the
corner, the time and the height (a root of ``min(z - lo, hi - z)`` per corner, as the quarter car's);
a tyre leaving the road is counted, not refused.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SimulationError

__all__ = ["CornerRoad", "corner_roads", "march_vehicle", "vehicle_march", "TRACKS", "MARCH_TOLERANCES"]

#: How the left and right tracks of a full car are made.
TRACKS = ("independent", "same")
#: ``(rtol, atol)`` of the march (atol times each state's scale), as the quarter car's road run.
MARCH_TOLERANCES = (1e-8, 1e-10)


@dataclass(frozen=True)
class CornerRoad:
    """The road under one corner: its track's excitation (``y(0) = 0``) and the lag [s] after the
    front axle: ``y(t) = track(t - lag)``, 0 before (its rate from ``t = lag`` on the track's: the
    march restarts there)."""

    track: str
    excitation: object
    lag: float

    def __call__(self, t: float) -> float:
        s = t - self.lag
        return float(self.excitation(s)) if s >= 0.0 else 0.0

    def rate(self, t: float) -> float:
        s = t - self.lag
        return float(self.excitation.rate(s)) if s >= 0.0 else 0.0


def corner_roads(vehicle, road_class: str, speed: float, duration: float, *, seed: int = 0,
                 tracks: str = "independent", delay: bool = True) -> list:
    """The roads under ``vehicle``'s corners (module docstring): one :class:`CornerRoad` each.
    ``delay=False`` puts every axle on the front's road at the same time (a test's input)."""
    from ..signals.road import RoadExcitation

    if tracks not in TRACKS:
        raise InputError(f"tracks = {tracks!r}: must be one of {', '.join(TRACKS)}")
    names = sorted({c.track for c in vehicle.corners})
    ex = {}
    for i, name in enumerate(names):
        s = seed if tracks == "same" else seed + i
        ex[name] = RoadExcitation(road_class, speed, duration, seed=s, interpolation="quintic")
    if tracks == "same":
        ex = {n: ex[names[0]] for n in names}
    front = max(c.x for c in vehicle.corners)
    return [CornerRoad(c.track, ex[c.track], (front - c.x) / speed if delay else 0.0) for c in vehicle.corners]


def _failed(when: str, why) -> SimulationError:
    return SimulationError(f"the vehicle march failed at {when}: {why}")


def march_vehicle(vn, roads, duration: float, *, fs: float = 200.0, rtol: float | None = None,
                  atol: float | None = None, max_step: float | None = None, progress: bool | None = False):
    """March ``vn`` (:class:`VehicleNonlinear`) from its static state over ``roads`` (one per corner)
    for ``duration`` [s], sampled at ``fs`` [Hz].

    Returns ``(t (n_t,), X (n_t, N), stats)``, ``stats`` the solver's work (``nfev`` right-hand
    sides, ``njev`` Jacobians) and its CPU time ``cpu_s`` [s].

    Raises
    ------
    SimulationError
        A spring leaves its laws' height range (naming the corner, the time and the height), or the
        solver fails.
    """
    from sksundae.cvode import CVODE

    from ..parallel import progress_bar
    from ..solvers.compiled_march import CVODE_TIGHTEN

    duration = float(duration)
    rt, at = MARCH_TOLERANCES
    rtol = (rt if rtol is None else float(rtol)) * CVODE_TIGHTEN
    atol_v = (at if atol is None else float(atol)) * CVODE_TIGHTEN * vn.scales()
    if max_step is None:  # one sample of the road at the speed, as the quarter car's
        max_step = min(r.excitation.max_step() for r in roads)
    nc = vn.nc
    lims = vn.spring_limits()
    z0 = np.array([x[0] for x in lims])
    lo = np.array([x[1] for x in lims])
    hi = np.array([x[2] for x in lims])
    t_out = np.arange(int(math.floor(duration * fs + 1e-9)) + 1) / fs
    bps = sorted({0.0, duration, *[r.lag for r in roads if 0.0 < r.lag < duration]})
    X = vn.equilibrium()
    out = np.empty((t_out.size, vn.N))
    out[0] = X
    ybuf, ydbuf = np.zeros(nc), np.zeros(nc)
    clip = [0.0, duration]

    def inputs(t):
        tt = min(max(t, clip[0]), clip[1])
        for k, r in enumerate(roads):
            ybuf[k], ydbuf[k] = r(tt), r.rate(tt)
        return ybuf, ydbuf

    count = {"nfev": 0, "njev": 0}

    def rhs(t, yy, yp):
        count["nfev"] += 1
        y, yd = inputs(t)
        yp[:] = vn.evaluate(yy, y, yd)[0]

    def jac(t, yy, yp, JJ):
        count["njev"] += 1
        y, yd = inputs(t)
        JJ[:, :] = vn.evaluate(yy, y, yd, jacobian=True)[1]

    def event(t, yy, g):
        d, _ = vn.ports(yy)
        z = z0 + d
        g[:] = np.minimum(z - lo, hi - z)

    event.terminal = [True] * nc

    def outside(yy, t):
        d, _ = vn.ports(yy)
        z = z0 + d
        k = int(np.argmin(np.minimum(z - lo, hi - z)))
        name = vn.vehicle.corners[k].name
        return SimulationError(
            f"corner {name!r}: spring height z = {z[k] * 1e3:.2f} mm at t = {t:.4g} s left the physical range of "
            f"its spring laws [{lo[k] * 1e3:.2f} mm, {hi[k] * 1e3:.2f} mm] (volume or area would be <= 0) on the "
            "road run; reduce the road class or speed, or widen the characterization")

    cpu = time.process_time()
    j = 1
    with progress_bar(t_out.size - 1, "vehicle march", progress, unit="sample") as bar:
        for a, b in zip(bps[:-1], bps[1:]):
            d = 1e-10 * (b - a)
            clip[0], clip[1] = a + d, b - d
            solver = CVODE(rhs, method="BDF", rtol=rtol, atol=atol_v, jacfn=jac, eventsfn=event,
                           num_events=nc, max_step=min(max_step, b - a), max_num_steps=10**7)
            with np.errstate(all="ignore"):
                try:
                    solver.init_step(a, X)
                    t_last = a
                    while t_last < b:
                        target = t_out[j] if j < t_out.size and t_out[j] <= b + 1e-12 else b
                        sol = solver.step(min(target, b), tstop=b)
                        if sol.status == 2 or (sol.t_events is not None and np.size(sol.t_events)):
                            raise outside(np.asarray(sol.y, float).reshape(-1), float(np.ravel(sol.t)[-1]))
                        if not sol.success:
                            raise _failed(f"t = {float(np.ravel(sol.t)[-1]):.6g} s", sol.message)
                        X = np.asarray(sol.y, float).reshape(-1).copy()
                        t_last = float(np.ravel(sol.t)[-1])
                        if not np.all(np.isfinite(X)):
                            raise _failed(f"t = {t_last:.6g} s", "the solution became non-finite")
                        if j < t_out.size and abs(t_last - t_out[j]) <= 1e-9 * max(1.0, b):
                            out[j] = X
                            j += 1
                            bar.update(1)
                        elif t_last >= b - 1e-12:
                            break
                except (ValueError, ZeroDivisionError, FloatingPointError, RuntimeError) as exc:
                    if isinstance(exc, SimulationError):
                        raise
                    raise _failed(f"t in [{a:.6g}, {b:.6g}] s", exc) from None
    if j < t_out.size:
        raise _failed(f"t = {t_out[j]:.6g} s", "no output sample reached")
    return t_out, out, {**count, "cpu_s": time.process_time() - cpu}


def vehicle_march(vehicle, road_class: str = "C", speed: float = 20.0, duration: float = 20.0, *, seed: int = 0,
                  fs: float = 200.0, discard: float | None = None, tracks: str = "independent", delay: bool = True,
                  levelling: bool = False, engine: str = "compiled", rtol: float | None = None,
                  progress: bool | None = False, groups=None):
    """The nonlinear ``vehicle`` over an ISO 8608 road of ``road_class`` at ``speed`` [m/s] for
    ``duration`` [s] (module docstring), sampled at ``fs`` [Hz]; the measures leave out the first
    ``discard`` seconds (default: the smaller of 2 s and a fifth of the run, as the quarter car's).
    ``levelling`` includes the corners' levelling valves; ``groups`` the corner groups
    (:class:`~airspring.model.vehicle_nonlinear.CornerGroup`, default one per corner). Returns a
    :class:`~airspring.analysis.vehicle_march_result.VehicleMarch`."""
    from .. import checks
    from ..model.vehicle_nonlinear import VehicleNonlinear
    from .vehicle_march_result import VehicleMarch

    speed = checks.positive("speed", speed, "velocity")
    duration = checks.positive("duration", duration, "time")
    fs = checks.positive("fs", fs, "frequency")
    if fs < 10.0:
        raise InputError(f"fs = {fs:g} Hz: must be >= 10 Hz (the comfort weightings)")
    discard = min(2.0, 0.2 * duration) if discard is None else float(discard)
    if not 0.0 <= discard < duration:
        raise InputError(f"discard = {discard} s: must be in [0, duration = {duration} s)")
    vn = VehicleNonlinear(vehicle, groups, levelling=levelling, engine=engine)
    roads = corner_roads(vehicle, road_class, speed, duration, seed=seed, tracks=tracks, delay=delay)
    t, X, stats = march_vehicle(vn, roads, duration, fs=fs, rtol=rtol, progress=progress)
    notes = []
    if vehicle.kind == "full_car" and tracks == "independent":
        notes.append(f"left and right tracks independent (seeds {seed} and {seed + 1}): no ISO 8608 two-track "
                     "coherence in the march (the linear run's cross-spectrum has it)")
    return VehicleMarch.from_march(vn, roads, t, X, stats, road_class=roads[0].excitation.road_class, speed=speed,
                                   duration=duration, seed=seed, fs=fs, discard=discard, tracks=tracks,
                                   delay=delay, levelling=levelling, notes=notes)
