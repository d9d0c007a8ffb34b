"""Case 12: marching a suspension with a force law with states (issue 20's friction and rubber) on
the compiled engine against the scipy engine, in one process.

The spring is examples/bus.toml (10 mm x 1.5 m pipe, ``pipe`` law with inertance, isothermal) with
a force element; the jobs march the mass rig from equilibrium with :func:`airspring.solvers.simulate.march`
(what ``airspring step`` and a road run compute, without the analysis):

* ``step``: a 10 mm base step, 10 s, 6001 output points (``airspring step examples/bus.toml
  --size 10mm --duration 10s`` with the element);
* ``road``: a class C road profile at 20 m/s under the base, 20 s, 4001 output points (seed 3,
  cubic spline: the road command's default, evaluated in the compiled code).

Elements: none (the bus as it is), ``berg`` (``[spring.friction] law = "berg" max_force = "150 N"
half_displacement = "0.5 mm"``, its reversal detector's travel delta = x_2/1000 = 0.5 um),
``berg_5um`` (the same with ``regularization = "5 um"``: delta = x_2/100),
``dahl`` (the same F_c = 150 N and rest stiffness F_max/x_2 = 300 kN/m), ``maxwell`` (50 kN/m in
series with 500 N s/m) and ``fractional`` (20 kN/m at 1 Hz, alpha 0.3: 8 Maxwell branches).

Each run is timed once on each engine after one warm-up run on the compiled engine (numba's cache
loaded): wall and CPU time (``time.process_time``; the machine is shared). Steps: the solver's
internal steps (CVODE's counters on the compiled engine, with its Jacobian evaluations, error-test
and Newton convergence failures; the step record on scipy). Error: max |x - x_ref| / max |x_ref| against the compiled engine
at rtol 1e-10 (atol 1e-12 of the scales). Usage: ``python benchmarks/case12_friction.py
[--jobs step,road] [--elements none,berg,...] [--skip-scipy E1,E2]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BUS = ROOT / "examples" / "bus.toml"
ELEMENTS = {
    "none": "",
    "berg": '[spring.friction]\nlaw = "berg"\nmax_force = "150 N"\nhalf_displacement = "0.5 mm"\n',
    "berg_5um": '[spring.friction]\nlaw = "berg"\nmax_force = "150 N"\nhalf_displacement = "0.5 mm"\n'
                'regularization = "5 um"\n',
    "dahl": '[spring.friction]\nlaw = "dahl"\ncoulomb_force = "150 N"\nstiffness = "300 kN/m"\n',
    "maxwell": '[spring.rubber]\nlaw = "maxwell"\nbranch_stiffness = "50 kN/m"\nbranch_damping = "500 N*s/m"\n',
    "fractional": '[spring.rubber]\nlaw = "fractional"\nfractional_stiffness = "20 kN/m"\norder = 0.3\n',
}
JOBS = {"step": (10.0, 6001), "road": (20.0, 4001)}


def suspension(element: str):
    """examples/bus.toml with the force element ``element`` (:data:`ELEMENTS`)."""
    from airspring.io.config import parse_config

    return parse_config(tomllib.loads(BUS.read_text() + "\n" + ELEMENTS[element]))


def excitation(job: str):
    from airspring.signals.excitation import Step
    from airspring.signals.road import RoadExcitation

    return Step(0.01) if job == "step" else RoadExcitation("C", 20.0, JOBS["road"][0], seed=3, interpolation="cubic")


def run(job: str, element: str, engine: str, rtol: float = 1e-8, atol: float = 1e-8):
    """One march: ``{wall, cpu, x, nfev, steps, min_step}``."""
    from airspring.model.core import Model
    from airspring.solvers import compiled_march as cmarch
    from airspring.solvers.simulate import SolverOptions, march

    T, npts = JOBS[job]
    core = Model([suspension(element)], "mass")
    ex = excitation(job)
    u0 = core.equilibrium()
    t = np.linspace(0.0, T, npts)
    opts = SolverOptions(engine=engine, rtol=rtol, atol=atol)
    for k in cmarch.STATS:
        cmarch.STATS[k] = 0
    w0, c0 = time.perf_counter(), time.process_time()
    _, U, nfev, steps, _ = march(core, [ex], (0.0, T), u0, options=opts, t_eval=t)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    out = {"wall": wall, "cpu": cpu, "x": U[0, 0], "nfev": int(nfev),
           "reversals": int(np.sum(np.diff(np.sign(np.diff(U[0, 0] - (ex(t) if job == "road" else 0.0)))) != 0))}
    if engine == "compiled":  # CVODE's own counters
        out.update({k: int(v) for k, v in cmarch.STATS.items() if k != "rhs"})
    else:  # scipy's steps: the step record
        out["steps"] = int(np.unique(np.asarray(steps[0], float)).size)
    return out


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--jobs", default="step,road")
    p.add_argument("--elements", default="none,berg,berg_5um,dahl,maxwell,fractional")
    p.add_argument("--skip-scipy", default="", help="elements whose scipy run is skipped (too slow)")
    p.add_argument("--json", default=None, help="write the numbers to this file")
    a = p.parse_args(argv)
    warnings.simplefilter("ignore")
    skip = set(filter(None, a.skip_scipy.split(",")))
    out = {}
    for job in a.jobs.split(","):
        for el in a.elements.split(","):
            run(job, el, "compiled")  # warm-up: numba's cache, the callbacks
            ref = run(job, el, "compiled", rtol=1e-10, atol=1e-12)
            c = run(job, el, "compiled")
            s = None if el in skip else run(job, el, "scipy")
            scale = np.max(np.abs(ref["x"]))
            row = {"compiled": {k: v for k, v in c.items() if k != "x"},
                   "compiled_error": float(np.max(np.abs(c["x"] - ref["x"])) / scale),
                   "reference_steps": ref["steps"]}
            if s is not None:
                row["scipy"] = {k: v for k, v in s.items() if k != "x"}
                row["scipy_error"] = float(np.max(np.abs(s["x"] - ref["x"])) / scale)
                row["ratio_wall"] = s["wall"] / c["wall"]
                row["ratio_cpu"] = s["cpu"] / c["cpu"]
            out[f"{job}/{el}"] = row
            print(job, el, json.dumps(row), flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))
    print(table(out))
    return out


def table(out: dict) -> str:
    """The results as a markdown table."""
    lines = ["| job | element | compiled wall / CPU [s] | scipy wall / CPU [s] | ratio wall / CPU | steps compiled / scipy "
             "| nfev compiled / scipy | CVODE Jacobians / error-test fails / Newton fails | error compiled / scipy |",
             "|---|" * 1 + "---|" * 8]
    for key, r in out.items():
        job, el = key.split("/")
        c, s = r["compiled"], r.get("scipy")
        sc = f"{s['wall']:.2f} / {s['cpu']:.2f}" if s else "-"
        ra = f"**{r['ratio_wall']:.0f}x** / {r['ratio_cpu']:.0f}x" if s else "-"
        st = f"{c['steps']} / {s['steps'] if s else '-'}"
        nf = f"{c['nfev']} / {s['nfev'] if s else '-'}"
        er = f"{r['compiled_error']:.1e} / {r['scipy_error']:.1e}" if s else f"{r['compiled_error']:.1e} / -"
        lines.append(f"| {job} | {el} | {c['wall']:.3f} / {c['cpu']:.3f} | {sc} | {ra} | {st} | {nf} | "
                     f"{c['jac']} / {c['errfails']} / {c['convfails']} | {er} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
