"""The evaluation of the strategy (:func:`evaluate_strategy`): the switching run, its oracle and
every passive pipe on one excitation, simulated in worker processes
(:func:`airspring.parallel.run_parallel`) and measured (:mod:`.measures`)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from ... import checks
from ...control.controllers import FixedValve, KnownFrequency, PSDRule, ZeroCrossingFrequency
from ...errors import InputError
from ...model.linear import LinearModel
from ...model.suspension import Suspension
from ...diagnostics.validity import warn as warn_validity
from ...parallel import check_workers
from ...signals.road import ROAD_CLASSES, RoadExcitation
from ...solvers.switching import strategy_pipes
from .measures import measure_run
from .options import CONTROLLERS, KINDS, SINE_KINDS, StrategyOptions
from .oracle import TruePSDRule
from .result import StrategyResult
from .runs import build_excitation as _build_excitation
from .runs import measure_runs, run_jobs

__all__ = ["evaluate_strategy"]


def _check_band(band) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise InputError(f"band = {band!r}: must be two frequencies (f_min, f_max) in Hz") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise InputError(f"band = ({lo:g} Hz, {hi:g} Hz): must satisfy 0 < f_min < f_max")
    return lo, hi


def evaluate_strategy(suspension: Suspension, excitation_kind: str = "stepped", *, controller: str | None = None,
                      road_class: str = "C", speed: float = 20.0, duration: float | None = None,
                      amplitude: float = 1.5e-3, seed: int = 0, road_csv: str | Path | None = None,
                      band: tuple[float, float] = (0.5, 7.0), show_progress: bool | None = None,
                      options: StrategyOptions = StrategyOptions(), workers: int | None = 1, valves=None,
                      road: RoadExcitation | None = None) -> StrategyResult:
    """Evaluate the switching strategy against its oracle and every passive pipe (module docstring);
    on a network (``[chambers.*]``, ``[connections.*]``) against every fixed valve state
    (:func:`~.network.evaluate_network`).

    Parameters
    ----------
    suspension : Suspension
        The mass rig with a reservoir and at least two pipes, or a network with valves (its valve
        states switched, :func:`~.network.evaluate_network`); the valve switches between the
        smallest-C_r pipe (below f_tr) and the largest (above), :func:`strategy_pipes`. With
        ``[wheel]`` every run is on the quarter car (:func:`simulate_switching`): f_tr is still
        the air spring's on the body (the mass rig's linear model: the body mode; the wheel hop
        is far above the band), the metrics are the body's, ``rms_rattle`` is the travel, and
        each run adds its road holding (:data:`~.result.QUARTER_CAR_METRICS`); a road is then
        the quintic spline through its samples, integrated with BDF (as
        :func:`airspring.analysis.quarter_car.road_run`).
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
        A progress bar over the runs on stderr; None: a bar on a terminal, else one line per
        finished run (its name and wall time).
    options : StrategyOptions
        Dwells, fit window, control and sampling rates, Welch segment.
    workers : int or None
        Processes running the simulations in parallel (1: in this process; None: the cores
        available, :func:`airspring.parallel.available_cores`).
    valves : list of str, dict or None
        A network's valve states: the connections whose valves switch (every open/closed
        combination, :func:`~airspring.solvers.switching.network_positions`), or the states
        themselves ``{name: {connection: open factor}}``; None: every connection's valve. Only
        for a network.
    road : RoadExcitation or None
        A road built by the caller (e.g. :func:`~.stiffness.undulating_road`, a road of two
        sections) instead of a generated or measured one; only with ``excitation_kind="road"``,
        run for ``duration`` (None: the road's).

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
    if road is not None and (excitation_kind != "road" or road_csv is not None
                             or not isinstance(road, RoadExcitation)):
        raise InputError(f"road = {road!r}: must be a RoadExcitation, with excitation_kind = 'road' "
                         f"(not {excitation_kind!r}) and no road_csv")
    if road_csv is None and road is None and excitation_kind == "road":
        letter = road_class.strip().upper() if isinstance(road_class, str) else None
        if letter not in ROAD_CLASSES:
            raise InputError(f"road_class = {road_class!r}: must be one of {', '.join(ROAD_CLASSES)} "
                             "(ISO 8608, A very good to H very poor)")
    workers = check_workers(workers)
    band = _check_band(band)
    if suspension.mass is None:
        raise InputError("the strategy runs on the mass rig: load.mass is not set")
    if suspension.network is not None:  # (a network has no [reservoir]: it is not a closed spring)
        from .network import evaluate_network

        return evaluate_network(suspension, excitation_kind, controller, dict(
            road_class=road_class, speed=speed, duration=duration, amplitude=amplitude, seed=seed, road_csv=road_csv,
            road=road), band, show_progress, options, workers, valves, t_start)
    if valves is not None:
        raise InputError(f"valves = {valves!r}: only a network's valve states are chosen so; this suspension's "
                         "valve switches between its pipes")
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

    quarter = suspension.is_quarter_car
    excitation, T, info = _build_excitation(excitation_kind, band, duration, amplitude, road_class, speed,
                                            seed, road_csv, f_tr, options, "quintic" if quarter else "linear", road)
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
        oracle_label = ("PSD rule on the true ISO 8608 PSD" if excitation.road_class is not None
                        else "PSD rule on a centred (non-causal) window")
    labels = {"known": "known frequency", "estimated": "zero-crossing estimate", "psd": "running PSD rule"}
    jobs = [("switching", "switching", labels[controller], make_controller()),
            ("oracle", "oracle", oracle_label, oracle)]
    jobs += [(p.name, "passive", f"fixed valve {p.name}", FixedValve(p.name)) for p in suspension.pipes]
    outputs = run_jobs(jobs, suspension, excitation, T, options, t_eval, excitation_kind=excitation_kind, quarter=quarter,
                       workers=workers, show_progress=show_progress, desc=f"strategy ({excitation_kind})")

    runs, notes, validity, _ = measure_runs(jobs, outputs, quarter, lambda name, kind, label, sw, elapsed: measure_run(
        name, kind, label, sw, elapsed, excitation, excitation_kind, band, f_tr, below, above, suspension, options,
        controller in ("known", "estimated")))
    warn_validity(validity, stacklevel=2)
    return StrategyResult(f_transition=float(f_tr), transmissibility_at_transition=float(t_tr), below=below,
                          above=above, excitation_kind=excitation_kind, controller=controller,
                          excitation=excitation, duration=float(T), band=band, runs=runs, notes=notes,
                          elapsed=time.perf_counter() - t_start, excitation_info=info, validity=validity)
