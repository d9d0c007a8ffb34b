"""The runs of a strategy evaluation, shared by the pipes' (:mod:`.evaluate`) and a network's
(:mod:`.network`): one switching run as a job a worker process can take (:func:`simulate_job`), the
excitation of a kind (:func:`build_excitation`), and the progress lines of the runs."""

from __future__ import annotations

import sys
import time

from ...errors import InputError, SimulationError
from ...parallel import run_parallel
from ...signals.excitation import Chirp, RunUpDown, SteppedSine
from ...signals.road import RoadExcitation
from ...solvers.simulate import SolverOptions
from ...solvers.switching import simulate_switching
from .measures import failed_run, stepped_frequencies
from .options import DEFAULT_DURATION

__all__ = ["simulate_job", "build_excitation", "stderr_is_terminal", "progress_line", "run_jobs", "measure_runs"]


def simulate_job(job):
    """Run one job (top level, so that worker processes can pickle it): ``(SwitchingResult or
    None, wall time [s], error message or "")``."""
    name, suspension, excitation, duration, controller, control_period, t_eval, rtol, method, *positions = job
    t0 = time.perf_counter()
    try:
        sw = simulate_switching(suspension, excitation, duration, controller, control_period=control_period,
                                t_eval=t_eval, options=SolverOptions(method=method, rtol=rtol), warn=False,
                                name=name, positions=positions[0] if positions else None)
    except SimulationError as exc:
        return None, time.perf_counter() - t0, str(exc)
    return sw, time.perf_counter() - t0, ""


def build_excitation(kind, band, duration, amplitude, road_class, speed, seed, road_csv, f_tr, opt,
                      interpolation="linear", road=None):
    """(excitation, duration [s], description dict); a road interpolated by ``interpolation``
    (``road``: a road excitation given, run for ``duration`` or its own)."""
    if road is not None:
        T = float(road.duration) if duration is None else duration
        return road, T, {"kind": kind, "road": road.road_class if road.measured is None else road.measured.source,
                         "speed_m_per_s": float(road.speed), "interpolation": road.interpolation}
    if kind == "stepped":
        f = stepped_frequencies(band, opt.points, f_tr)
        dwell = opt.dwell if duration is None else duration / f.size
        if dwell * f.min() < 1 - 1e-9:
            raise InputError(f"dwell = {dwell:.6g} s: shorter than one period of the lowest frequency "
                             f"{f.min():g} Hz ({1 / f.min():.6g} s); give duration >= {f.size / f.min():.6g} s "
                             f"for {f.size} dwells")
        ex = SteppedSine(amplitude, tuple(f), dwell)
        info = {"kind": kind, "amplitude_m": amplitude, "frequency_hz": [float(v) for v in f], "dwell_s": dwell}
        return ex, ex.duration, info
    T = DEFAULT_DURATION if duration is None else duration
    if kind == "chirp":
        ex = Chirp(amplitude, band[0], band[1], T)
        return ex, T, {"kind": kind, "amplitude_m": amplitude, "band_hz": [band[0], band[1]],
                       "method": "logarithmic"}
    if kind == "startstop":
        ex = RunUpDown(amplitude, band[0], band[1], T / 2)
        return ex, T, {"kind": kind, "amplitude_m": amplitude, "band_hz": [band[0], band[1]],
                       "ramp_s": T / 2}
    if road_csv is not None:
        ex = RoadExcitation.from_csv(road_csv, speed, duration, interpolation=interpolation)
        return ex, ex.duration, {"kind": kind, "profile": str(road_csv), "speed_m_per_s": speed,
                                 "interpolation": interpolation}
    ex = RoadExcitation(road_class, speed, T, seed=seed, interpolation=interpolation)
    return ex, T, {"kind": kind, "road_class": ex.road_class, "speed_m_per_s": speed, "seed": seed,
                   "interpolation": interpolation}


def stderr_is_terminal() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def progress_line(desc: str, names: list):
    """``on_done`` for :func:`run_parallel`: ``desc: run 'oracle' done in 12.3 s (2/5)`` on stderr."""
    done = []

    def on_done(i, output):
        done.append(i)
        _, elapsed, error = output
        what = f"failed after {elapsed:.1f} s" if error else f"done in {elapsed:.1f} s"
        print(f"{desc}: run {names[i]!r} {what} ({len(done)}/{len(names)})", file=sys.stderr, flush=True)

    return on_done


def measure_runs(jobs, outputs, quarter: bool, measure):
    """The measured runs of an evaluation: ``(runs, notes, validity, switching results by name)``.

    ``jobs`` are ``(name, kind, label, job)``, ``outputs`` what :func:`simulate_job` returned for
    each; ``measure(name, kind, label, result, elapsed)`` measures a run that finished (a run that
    failed is :func:`~.measures.failed_run`, with a note); ``quarter``: the runs are the quarter
    car's.
    """
    runs, notes, validity, done = [], [], [], {}
    for (name, kind, label, _), (sw, elapsed, error) in zip(jobs, outputs):
        if sw is None:
            runs.append(failed_run(name, kind, label, elapsed, error, quarter))
            notes.append(f"run {name!r} failed: {error}")
            continue
        runs.append(measure(name, kind, label, sw, elapsed))
        validity.extend(sw.validity)
        done[name] = sw
    return runs, notes, validity, done


def run_jobs(jobs, suspension, excitation, duration, options, t_eval, *, excitation_kind: str, quarter: bool,
             workers, show_progress, desc: str, positions=None) -> list:
    """Every job ``(name, kind, label, controller)`` as a switching run (:func:`simulate_job`) in
    worker processes: at ``options.rtol`` (default 1e-5 on a road, else 1e-7), by BDF on the quarter
    car and Radau on the mass rig; a bar on a terminal, elsewhere (a batch job's log) one line per
    finished run. ``positions``: a network's valve states (None: the pipes). Returns each job's
    ``(result or None, wall time [s], error message)``."""
    rtol = options.rtol or (1e-5 if excitation_kind == "road" else 1e-7)
    method = "BDF" if quarter else "Radau"
    extra = () if positions is None else (positions,)
    payload = [(name, suspension, excitation, duration, ctrl, options.control_period, t_eval, rtol, method, *extra)
               for name, _, _, ctrl in jobs]
    lines = show_progress is None and not stderr_is_terminal()
    on_done = progress_line(desc, [j[0] for j in jobs]) if lines else None
    return run_parallel(simulate_job, payload, workers, progress=False if lines else show_progress, desc=desc,
                        on_done=on_done)
