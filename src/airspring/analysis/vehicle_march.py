"""The nonlinear half car or full car over an ISO 8608 road, marched in time
(:class:`~airspring.model.vehicle_nonlinear.VehicleNonlinear`, ``airspring vehicle CONFIG --march``).

The roads: one track (half car) or two (full car, left and right) of an ISO 8608 road, the two with
the isotropic surface's coherence at the track width by default (``coherence``: ``"isotropic"``,
``"none"``, ``"full"``), each corner's excitation from :func:`airspring.signals.tracks.corner_roads`
(a :class:`~airspring.signals.road.RoadExcitation` with its quintic spline, as the quarter car's road
run: smooth, its exact derivative the tyre damping's road velocity): corner k, at x_k ahead of the
centre of gravity, drives its track from ``x_k - x_rear``, so the rear wheels see the front's road a
wheelbase later (the linear run's ``y_k(t) = h(V t + x_k)``). Any other road per corner may be given
(``roads``: the same excitation under every wheel is a test's input).

The march: SUNDIALS CVODE (BDF, dense direct solver) through scikit-sundae's Python callbacks
with the composite's exact Jacobian (one compiled call, :class:`~airspring.model.vehicle_kernel.VehicleKernel`),
at the tolerances of the quarter car's road run (rtol 1e-8, atol 1e-10 times each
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
import numpy as np

from ..errors import InputError, SimulationError

__all__ = ["march_vehicle", "vehicle_march", "MARCH_TOLERANCES"]

#: ``(rtol, atol)`` of the march (atol times each state's scale), as the quarter car's road run.
MARCH_TOLERANCES = (1e-8, 1e-10)


def _failed(when: str, why) -> SimulationError:
    return SimulationError(f"the vehicle march failed at {when}: {why}")


def march_vehicle(vn, roads, duration: float, *, fs: float = 200.0, rtol: float | None = None,
                  atol: float | None = None, max_step: float | None = None, progress: bool | None = False,
                  compiled: bool = True, start=None):
    """March ``vn`` (:class:`VehicleNonlinear`) from its static state (or ``start``, a state (N,):
    e.g. a spring's air below its static mass, a load change the levelling valves correct) over ``roads`` (one
    :class:`~airspring.signals.excitation.Excitation` per corner, in the vehicle's corner order, each
    with ``y(0) = 0``) for ``duration`` [s], sampled at ``fs`` [Hz].

    ``compiled``: the right-hand side and Jacobian in one compiled call
    (:class:`~airspring.model.vehicle_kernel.VehicleKernel`) where the groups and roads allow it,
    else the Python composite over the groups' kernels (the same numbers to rounding).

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
        max_step = min(r.max_step() for r in roads)
    nc = vn.nc
    lims = vn.spring_limits()
    z0 = np.array([x[0] for x in lims])
    lo = np.array([x[1] for x in lims])
    hi = np.array([x[2] for x in lims])
    t_out = np.arange(int(math.floor(duration * fs + 1e-9)) + 1) / fs
    bps = sorted({0.0, duration, *[p for r in roads for p in r.breakpoints(0.0, duration)]})
    X = vn.equilibrium()
    if start is not None:
        start = np.asarray(start, float)
        if start.shape != X.shape or not np.all(np.isfinite(start)):
            raise InputError(f"start: must be a finite state of the vehicle's {X.size} states "
                             f"(VehicleNonlinear.state_names), got shape {start.shape}")
        X = start.copy()
    out = np.empty((t_out.size, vn.N))
    out[0] = X
    ybuf, ydbuf = np.zeros(nc), np.zeros(nc)
    clip = [0.0, duration]

    def inputs(t):
        tt = min(max(t, clip[0]), clip[1])
        for k, r in enumerate(roads):
            ybuf[k], ydbuf[k] = float(r(tt)), r.rate(tt, clip[0], clip[1])
        return ybuf, ydbuf

    count = {"nfev": 0, "njev": 0}

    kernel = None
    if compiled:
        from ..model.vehicle_kernel import VehicleKernel

        kernel = VehicleKernel(vn, roads)
        if kernel.why is not None:
            kernel = None
    if kernel is not None:  # one compiled call per evaluation
        Jbuf = np.zeros((vn.N, vn.N))

        def rhs(t, yy, yp):
            count["nfev"] += 1
            kernel.rhs(t, yy, yp)

        def jac(t, yy, yp, JJ):
            count["njev"] += 1
            kernel.jac(t, yy, Jbuf)
            JJ[:, :] = Jbuf
    else:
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
            if kernel is not None:
                kernel.clip(a + d, b - d)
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
    return t_out, out, {**count, "cpu_s": time.process_time() - cpu,
                        "composite": "compiled" if kernel is not None else "python"}


def vehicle_march(vehicle, road_class: str = "C", speed: float = 20.0, duration: float = 20.0, *, seed: int = 0,
                  coherence: str = "isotropic", roads=None, fs: float = 200.0, discard: float | None = None,
                  levelling: bool = False, engine: str = "compiled", rtol: float | None = None,
                  progress: bool | None = False, groups=None, start=None):
    """The nonlinear ``vehicle`` over an ISO 8608 road of ``road_class`` at ``speed`` [m/s] for
    ``duration`` [s] (module docstring), its tracks from ``seed`` with the left/right ``coherence``
    (:func:`airspring.signals.tracks.corner_roads`), or ``roads`` (corner name -> excitation) given;
    sampled at ``fs`` [Hz]; the measures leave out the first ``discard`` seconds (default: the smaller
    of 2 s and a fifth of the run, as the quarter car's). ``levelling`` includes the corners' levelling
    valves and the axle valves (``vehicle.levelling``, :mod:`airspring.model.axle_levelling`); ``groups`` the corner groups (:class:`~airspring.model.vehicle_nonlinear.CornerGroup`,
    default :func:`~airspring.model.vehicle_nonlinear.corner_groups`); ``start`` the march's first state
    (default the static state; :func:`march_vehicle`). Returns a
    :class:`~airspring.analysis.vehicle_march_result.VehicleMarch`."""
    from .. import checks
    from ..model.vehicle_nonlinear import VehicleNonlinear
    from ..signals.tracks import corner_roads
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
    given = roads is not None
    if not given:
        roads = corner_roads(vehicle, road_class, speed, duration, seed=seed, coherence=coherence)
    names = [c.name for c in vehicle.corners]
    missing = [n for n in names if n not in roads]
    if missing:
        raise InputError(f"roads: no road for the corner{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
    ordered = [roads[n] for n in names]
    t, X, stats = march_vehicle(vn, ordered, duration, fs=fs, rtol=rtol, progress=progress, start=start)
    prof = getattr(ordered[0], "profile", None)
    res = VehicleMarch.from_march(vn, ordered, t, X, stats, road_class=getattr(prof, "road_class", None)
                                  or road_class.upper(), speed=speed, duration=duration, seed=seed, fs=fs,
                                  discard=discard, coherence="given" if given else coherence, levelling=levelling)
    res.validity = _thermal_notes(vehicle, ordered)
    res.notes += list(dict.fromkeys(n.message for n in res.validity))
    return res


def _thermal_notes(vehicle, roads) -> list:
    """The chambers of each distinct corner suspension (the corners that share it named together)
    against their law over the road's band, as the quarter car's road run
    (:func:`~airspring.diagnostics.validity.response_thermal_notes`); none on a measured road."""
    from ..diagnostics.validity import response_thermal_notes

    prof = getattr(roads[0], "profile", None)  # a generated track (its class and band), not a measured one
    if prof is None or prof.road_class is None:
        return []
    band = (prof.n_min * roads[0].speed, prof.n_max * roads[0].speed)
    alike: list = []  # [suspension, corner names]
    for c in vehicle.corners:
        for entry in alike:
            if entry[0] == c.suspension:
                entry[1].append(c.name)
                break
        else:
            alike.append([c.suspension, [c.name]])
    return [n for s, who in alike for n in response_thermal_notes(s, band, name="+".join(who))]
