"""Case 11: a level run, the switching strategy's runs and a step response on the compiled engine
against the code before issue 18 (issue 18 item 3: "step responses, the strategy's runs and a
level run at least 20x faster"), measured in one run.

The jobs (what the CLI computes on the documented examples):

* ``level``: ``airspring level examples/quarter_car.toml --pipe cr1e-6 --load "+30 kg"`` (the
  quarter car, the levelling valve into the spring, 60 s, 6001 points, rtol 1e-7);
* ``strategy``: ``airspring strategy nieto2008`` (stepped sines 0.5-7 Hz, the known-frequency
  rule: the switching run, its oracle and every passive pipe, 64 s each, in this process);
* ``step``: ``airspring step examples/bus.toml --size 10mm --duration 20s`` (the bus spring,
  `pipe` law with inertance, 6001 points).

"Before" is the same job run by the code before issue 18 (/work/base, commit 1906c10, its own
venv) in a subprocess; "after" is this worktree's code, each job timed in its own subprocess after
one warm-up run of it (numba's cache loaded; only the computation timed, not the imports or the
configuration). Errors are against this code at rtol 1e-10 (the compiled engine): the level run's
height, max |z - z_ref| / max |z_ref - z0|; the strategy's metrics (RMS and peak transmissibility,
Wk RMS acceleration, RMS and largest rattle), the largest relative difference over the runs; the
step's displacement, max |x - x_ref| / max |x_ref|.

Usage: ``python benchmarks/case11_level_strategy.py [--base /work/base/.venv/bin/python]
[--jobs level,strategy,step]``; ``--job NAME [--rtol R] [--warm]`` runs one job and prints JSON
(the subprocess side).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
QUARTER = ROOT / "examples" / "quarter_car.toml"
BUS = ROOT / "examples" / "bus.toml"
JOBS = ("level", "strategy", "step")


def _run(name: str, rtol: float | None):
    """Run job ``name`` once: ``(wall seconds, CPU seconds, result dict of lists)``; rtol None: the
    job's default."""
    import airspring as air

    warnings.simplefilter("ignore")
    if name == "level":
        try:
            from airspring.analysis.load_step import level
        except ImportError:  # the code before issue 19 (the baseline): analysis/levelling.py
            from airspring.analysis.levelling import level
        from airspring.solvers.simulate import SolverOptions

        car = air.load_config(QUARTER).with_pipe("cr1e-6")
        opts = None if rtol is None else SolverOptions(rtol=rtol, atol=1e-12)
        t0, c0 = time.perf_counter(), time.process_time()
        r = level(car, 30.0, 60.0, options=opts, warn=False).runs[0]
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        return dt, cpu, {"z": r.z.tolist(), "z0": float(car.spring.height), "relevel_time": r.relevel_time}
    if name == "strategy":
        from airspring.analysis.strategy import evaluate_strategy
        from airspring.analysis.strategy.options import StrategyOptions

        s = air.load_config("nieto2008")
        opts = StrategyOptions() if rtol is None else StrategyOptions(rtol=rtol)
        t0, c0 = time.perf_counter(), time.process_time()
        res = evaluate_strategy(s, "stepped", options=opts, workers=1, show_progress=False)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        keys = ("rms_transmissibility", "peak_transmissibility", "wk_rms_acceleration", "rms_rattle", "max_rattle")
        return dt, cpu, {"runs": {r.name: {k: float(getattr(r, k)) for k in keys} | {"switches": int(r.switches)}
                             for r in res.runs}}
    from airspring.analysis.step import step_response
    from airspring.solvers.simulate import SolverOptions

    s = air.load_config(BUS)
    opts = SolverOptions() if rtol is None else SolverOptions(rtol=rtol, atol=1e-12)
    t0, c0 = time.perf_counter(), time.process_time()
    r = step_response(s, size=0.01, duration=20.0, options=opts)
    dt, cpu = time.perf_counter() - t0, time.process_time() - c0
    return dt, cpu, {"x": np.asarray(r.x).reshape(-1).tolist()}


def _error(name: str, a: dict, ref: dict) -> float:
    if name == "level":
        z, zr = np.asarray(a["z"]), np.asarray(ref["z"])
        return float(np.max(np.abs(z - zr)) / np.max(np.abs(zr - ref["z0"])))
    if name == "strategy":
        err = 0.0
        for run, m in ref["runs"].items():
            for k, v in m.items():
                if k != "switches":
                    err = max(err, abs(a["runs"][run][k] - v) / abs(v))
        return err
    x, xr = np.asarray(a["x"]), np.asarray(ref["x"])
    return float(np.max(np.abs(x - xr)) / np.max(np.abs(xr)))


def _subprocess(python: str, name: str, rtol: float | None = None, warm: bool = False, cwd: Path = ROOT) -> dict:
    cmd = [python, str(Path(__file__).resolve()), "--job", name] + (["--rtol", repr(rtol)] if rtol else []) + \
        (["--warm"] if warm else [])
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=env, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--job", choices=JOBS)
    ap.add_argument("--rtol", type=float)
    ap.add_argument("--warm", action="store_true", help="run the job once before the timed run")
    ap.add_argument("--base", default=None)
    ap.add_argument("--jobs", default=",".join(JOBS))
    a = ap.parse_args(argv)
    if a.job:
        if a.warm:
            _run(a.job, a.rtol)
        dt, cpu, res = _run(a.job, a.rtol)
        print(json.dumps({"time": dt, "cpu": cpu, "result": res}))
        return
    r = measure(a.base, a.jobs.split(","))
    for row in r["rows"]:
        print(json.dumps(row), flush=True)
    print(f"\nRun: {r['start']}, `python benchmarks/case11_level_strategy.py`. Load average at the end: "
          f"{' '.join(f'{x:.2f}' for x in r['load'])}.\n")
    print(table(r["rows"]))


def measure(base: str | None = None, jobs=JOBS) -> dict:
    """Every job before and after (as :func:`main`), for benchmarks/bench.py: ``{"rows", "load", "start"}``."""
    if base is None:  # the pre-issue code's Python (benchmarks/baseline.py)
        from baseline import base_python

        base = base_python()
    start = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    rows = []
    for name in jobs:
        before = _subprocess(base, name, cwd=Path("/tmp"))
        after = _subprocess(sys.executable, name, warm=True)
        ref = _subprocess(sys.executable, name, rtol=1e-10, warm=False)
        row = dict(job=name, before=before["time"], after=after["time"], cpu_before=before["cpu"],
                   cpu_after=after["cpu"], err_before=_error(name, before["result"], ref["result"]),
                   err_after=_error(name, after["result"], ref["result"]))
        if name == "strategy":
            row["switches"] = {k: (before["result"]["runs"][k]["switches"], v["switches"])
                               for k, v in after["result"]["runs"].items()}
        if name == "level":
            row["relevel"] = (before["result"]["relevel_time"], after["result"]["relevel_time"],
                              ref["result"]["relevel_time"])
        rows.append(row)
    return {"rows": rows, "load": os.getloadavg(), "start": start}


def table(rows) -> str:
    """The rows as a Markdown table (wall and CPU time, their ratios, the errors)."""
    out = ["| job | before [s] | after [s] | ratio | CPU before [s] | CPU after [s] | CPU ratio | error before | "
           "error after |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['job']} | {r['before']:.3f} | {r['after']:.3f} | {r['before'] / r['after']:.1f}x | "
                   f"{r['cpu_before']:.3f} | {r['cpu_after']:.3f} | {r['cpu_before'] / r['cpu_after']:.1f}x | "
                   f"{r['err_before']:.1e} | {r['err_after']:.1e} |")
    return "\n".join(out)


def section(r: dict) -> list[str]:
    """The case's section of benchmarks/results.md."""
    return ["## 11: a level run, the strategy's runs and a step response against the code before issue 18", "",
            f"Run: {r['start']}, `python benchmarks/bench.py --cases 11`. Load average at the end: "
            f"{' '.join(f'{x:.2f}' for x in r['load'])} (2 cores, shared). Before: /work/base in a subprocess; "
            "after: this code, each job warmed up once in its subprocess, only the computation timed.", "",
            table(r["rows"]), ""]


if __name__ == "__main__":
    main()
