"""Case 10 (issue 18 item 3): the step-record fit and a sweep with a step objective, on the
compiled engine, against the code before issue 18, in one run.

* **fit**: the documented step-record fit (``examples/identification/README.md``: ``airspring fit
  nieto2008 step@cr1e-7:step.csv --free pipes.cr1e-7.restriction --model nonlinear``), i.e.
  :func:`airspring.fit.fit` of the restriction to the 3 s, 601-sample step record (the linear
  model's fit, 8 starts, then the nonlinear one by time marching);
* **sweep**: 50 designs (Latin hypercube over the reservoir volume and the restriction of
  ``nieto2008``'s pipe cr1e-7), a nonlinear 10 mm step of 3 s each (objectives: f_n, damping
  ratio), on a Dask LocalCluster of 2 worker processes (one thread each); afterwards every
  worker is asked how numba loaded the compiled model (its cache's hits and misses: a miss is a
  compilation in that worker).

Each job runs in a fresh subprocess of this venv's Python ("new") and of the pre-issue venv
(``--base``, default: benchmarks/baseline.py's), one after the other in the same run. The time
is the computation only: inside the subprocess the modules are imported first (airspring's, SciPy's
and, where present, the compiled engine's numba and scikit-sundae), and for the sweep the cluster is
started before the clock (the workers' own imports and their first load of the compiled model are
inside it). Run: ``python benchmarks/case10_fit_sweep.py [--base PYTHON] [--only fit|sweep]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASE_PYTHON = None  # the pre-issue Python: benchmarks/baseline.py (resolved when a case runs)
STEP = ROOT / "examples" / "identification" / "step.csv"
FREE = "pipes.cr1e-7.restriction"

SWEEP_SPEC = """
title = "step objective, 50 designs"
base = "nieto2008"
pipes = ["cr1e-7"]
[vary]
"reservoir.volume" = { range = ["1 L", "4 L"], spacing = "log" }
"pipe.restriction" = { range = ["1e-8 m^3/(Pa*s)", "1e-7 m^3/(Pa*s)"], spacing = "log" }
[sampling]
method = "lhs"
n = 50
seed = 0
[analyses]
step = { size = "10 mm", duration = "3 s", model = "nonlinear" }
"""

_PRELUDE = """
import json, sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np, scipy.optimize, scipy.signal, scipy.stats, scipy.integrate
try:  # the compiled engine's libraries (new code only): start-up, not computation
    import airspring.solvers.compiled_march, numba, sksundae  # noqa: F401
except ImportError:
    pass
"""

FIT_JOB = _PRELUDE + """
from airspring import load_config
from airspring.fit.records import read_records
from airspring.fit.solve import fit
s = load_config("nieto2008")
recs = read_records(["step@cr1e-7:" + sys.argv[1]])
t0 = time.perf_counter()
res = fit(s, recs, [sys.argv[2]], model="nonlinear")
t = time.perf_counter() - t0
P = res.problem
print(json.dumps({"time": t, "value": res.values[sys.argv[2]], "stderr": float(res.uncertainty.stderr[0]),
                  "evaluations": P.evaluations, "requested": getattr(P, "requested", P.evaluations)}))
"""

SWEEP_JOB = _PRELUDE + """
from airspring.sweep import run_sweep
from airspring.sweep.cluster import dask_client
from airspring.sweep.spec import load_spec


def numba_stats():
    import sys
    mod = sys.modules.get("airspring.model.assembly")
    if mod is None:
        return None
    hits = misses = 0
    for name in ("evaluate", "evaluate_at", "height", "height_at", "excitation"):
        st = getattr(getattr(mod, name, None), "stats", None)
        if st is not None:
            hits += sum(st.cache_hits.values())
            misses += sum(st.cache_misses.values())
    return {"hits": hits, "misses": misses}


spec = load_spec(sys.argv[1])
with dask_client(None, 2) as client:
    client.wait_for_workers(2)
    t0 = time.perf_counter()
    ds = run_sweep(spec, None, scheduler=client.scheduler.address, progress=False)
    t = time.perf_counter() - t0
    stats = client.run(numba_stats)
print(json.dumps({"time": t, "variants": int(ds.sizes["variant"]), "failed": int(ds.attrs["n_failed"]),
                  "f_n": np.asarray(ds["step_f_n"]).ravel().tolist(),
                  "xi": np.asarray(ds["step_damping_ratio"]).ravel().tolist(), "workers": list(stats.values())}))
"""


def _run(python: str | None, job: str, *args) -> dict:
    if python is None:  # the pre-issue code's Python (benchmarks/baseline.py)
        from baseline import base_python

        python = base_python()
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    r = subprocess.run([python, "-c", job, *map(str, args)], capture_output=True, text=True, env=env,
                       cwd=tempfile.gettempdir())
    if r.returncode != 0:
        raise RuntimeError(f"{python}: the job failed:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def measure_fit(base: str = BASE_PYTHON) -> dict:
    new = _run(sys.executable, FIT_JOB, STEP, FREE)
    old = _run(base, FIT_JOB, STEP, FREE)
    return {"new": new, "old": old, "ratio": old["time"] / new["time"],
            "relative_difference": abs(new["value"] / old["value"] - 1.0)}


def measure_sweep(base: str = BASE_PYTHON) -> dict:
    import numpy as np

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "step_sweep.toml"
        path.write_text(textwrap.dedent(SWEEP_SPEC))
        new = _run(sys.executable, SWEEP_JOB, path)
        old = _run(base, SWEEP_JOB, path)
    diff = {k: float(np.nanmax(np.abs(np.array(new[k]) / np.array(old[k]) - 1.0))) for k in ("f_n", "xi")}
    return {"new": {k: v for k, v in new.items() if k not in ("f_n", "xi")},
            "old": {k: v for k, v in old.items() if k not in ("f_n", "xi")},
            "ratio": old["time"] / new["time"], "relative_difference": diff}


def measure(base: str = BASE_PYTHON, only=None) -> dict:
    out = {}
    if only in (None, "fit"):
        out["fit"] = measure_fit(base)
    if only in (None, "sweep"):
        out["sweep"] = measure_sweep(base)
    return out


def section(r: dict) -> list[str]:
    L = ["## 10: the step-record fit and a sweep with a step objective (issue 18 item 3)", ""]
    if "fit" in r:
        f = r["fit"]
        L += ["| fit of `pipes.cr1e-7.restriction` to `step.csv` | time [s] | fitted value [m^3/(Pa s)] | stderr | "
              "model runs (asked for) |", "|---|---|---|---|---|"]
        for name, k in (("before issue 18 (scipy Radau, Python core)", "old"), ("now (compiled engine)", "new")):
            x = f[k]
            L.append(f"| {name} | {x['time']:.2f} | {x['value']:.10e} | {x['stderr']:.4e} | "
                     f"{x['evaluations']} ({x['requested']}) |")
        L += ["", f"**{f['ratio']:.0f}x**; the fitted values differ by {f['relative_difference']:.1e} (relative).", ""]
    if "sweep" in r:
        s = r["sweep"]
        L += ["| sweep: 50 designs, nonlinear 10 mm step of 3 s, LocalCluster of 2 workers | time [s] | failed | "
              "numba cache per worker (hits / misses) |", "|---|---|---|---|"]
        for name, k in (("before issue 18", "old"), ("now (compiled engine)", "new")):
            x = s[k]
            w = ", ".join("-" if a is None else f"{a['hits']} / {a['misses']}" for a in x["workers"])
            L.append(f"| {name} | {x['time']:.1f} | {x['failed']} of {x['variants']} | {w} |")
        d = s["relative_difference"]
        L += ["", f"**{s['ratio']:.1f}x**; f_n and damping ratio differ by at most {d['f_n']:.1e} and {d['xi']:.1e} "
              "(relative).", ""]
    return L


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default=None, help="the pre-issue Python (default: benchmarks/baseline.py)")
    ap.add_argument("--only", choices=("fit", "sweep"), help="one of the two jobs")
    args = ap.parse_args()
    r = measure(args.base, args.only)
    print(json.dumps(r), file=sys.stderr)
    print("\n".join(section(r)))


if __name__ == "__main__":
    main()
