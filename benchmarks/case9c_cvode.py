"""Case 9c: the C-level CVODE path of the compiled engine (issue 18 item 2, "Done when": road runs
and steps), measured in one run against the engines before it.

* **Road**: ``road_run`` of examples/quarter_car.toml (4 pipes, class C, 20 m/s, 20 s, BDF at
  rtol 1e-8: what ``airspring road examples/quarter_car.toml --duration 20s`` computes) on the C-level
  engine, on main's scikit-sundae path (a Python callback per evaluation,
  ``compiled_march.C_LEVEL = False``), on the scipy engine and on the code before issue 18
  (/work/base, its own venv, in a subprocess: only the computation timed). Error of each: the
  largest relative difference of the 4 pipes' comfort values, travel and tyre-load r.m.s. from
  the same run at rtol 1e-10 on the C-level engine (base and main compute the same run: equal to
  all digits at 2 s on the scipy engine).
* **Step**: ``step_response`` of examples/bus.toml (10 mm, 20 s; what ``airspring step
  examples/bus.toml --size 10mm --duration 20s`` computes), C-level engine against the code
  before issue 18.
* **Cost per step**: the bus step's ``simulate`` (2001 output points) against hand-written
  compiled references of the same equations (benchmarks/case9_compiled.py ``hand_rhs``): numba
  right-hand side with CVODE through scikit-sundae (a Python callback per evaluation) and the same
  right-hand side as a numba cfunc called by CVODE through ctypes (no Python per evaluation,
  CVODE's difference-quotient Jacobian): time per step and per RHS evaluation.

Times are wall-clock and CPU time of this process (``time.process_time``; the machine is shared:
the CPU time is the fairer one when it is loaded). Run: ``python benchmarks/case9c_cvode.py``
(``--base /work/base`` to name the code before issue 18).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
import warnings
from ctypes import byref, c_double, c_long, c_void_p
from pathlib import Path

import numpy as np
from numba import carray, cfunc, types

sys.path.insert(0, str(Path(__file__).resolve().parent))
import case9_compiled as c9  # noqa: E402

from airspring.solvers import sundials  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
QUARTER = ROOT / "examples" / "quarter_car.toml"
BUS = ROOT / "examples" / "bus.toml"
ROAD_S = 20.0
LIB = sundials.load()
NP = 19  # parameters of hand_rhs


@cfunc(types.int32(types.float64, types.voidptr, types.voidptr, types.voidptr), nopython=True, cache=True)
def hand_rhs_c(t, y, ydot, ud):
    """The hand-written bus equations as a CVRhsFn (parameters in user_data)."""
    p = carray(ud, NP, np.float64)
    c9.hand_rhs(carray(sundials.nv_data(y), 5, np.float64), p, carray(sundials.nv_data(ydot), 5, np.float64))
    return 0


def _timed(fn, repeat=1):
    """``(best wall [s], its CPU [s], result)``."""
    best, cpu, out = math.inf, math.nan, None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        w = time.perf_counter() - w0
        if w < best:
            best, cpu = w, time.process_time() - c0
    return best, cpu, out


def hand_cvode_c(p, u0, atol, T, rtol):
    """The hand-written cfunc RHS on CVODE through ctypes: ``(x (len(T),), steps, nfev)``."""
    lib = LIB
    n = 5
    ctx, mem = c_void_p(), c_void_p()
    lib.SUNContext_Create(0, byref(ctx))
    lib.SUNContext_ClearErrHandlers(ctx)
    y, av = lib.N_VNew_Serial(n, ctx), lib.N_VNew_Serial(n, ctx)
    yv = np.ctypeslib.as_array(sundials_ptr(lib.N_VGetArrayPointer(y)), (n,))
    np.ctypeslib.as_array(sundials_ptr(lib.N_VGetArrayPointer(av)), (n,))[:] = atol
    yv[:] = u0
    P = np.ascontiguousarray(p, float)
    mem.value = lib.CVodeCreate(2, ctx)
    A = lib.SUNDenseMatrix(n, n, ctx)
    LS = lib.SUNLinSol_Dense(y, A, ctx)
    try:
        lib.CVodeSetUserData(mem, P.ctypes.data)
        lib.CVodeInit(mem, hand_rhs_c.address, float(T[0]), y)
        lib.CVodeSVtolerances(mem, rtol, av)
        lib.CVodeSetLinearSolver(mem, LS, A)
        lib.CVodeSetMaxNumSteps(mem, 10**7)
        lib.CVodeSetStopTime(mem, float(T[-1]))
        x = np.empty(T.size)
        x[0] = u0[0]
        tr = c_double()
        for i in range(1, T.size):
            flag = lib.CVode(mem, float(T[i]), y, byref(tr), 1)
            if flag < 0:
                raise RuntimeError(f"CVode flag {flag}")
            x[i] = yv[0]
        st, nf = c_long(), c_long()
        lib.CVodeGetNumSteps(mem, byref(st))
        lib.CVodeGetNumRhsEvals(mem, byref(nf))
        return x, int(st.value), int(nf.value)
    finally:
        lib.CVodeFree(byref(mem))
        lib.SUNLinSolFree(LS)
        lib.SUNMatDestroy(A)
        lib.N_VDestroy(y)
        lib.N_VDestroy(av)
        lib.SUNContext_Free(byref(ctx))


def sundials_ptr(address):
    import ctypes

    return ctypes.cast(address, ctypes.POINTER(ctypes.c_double))


_BASE = r"""
import json, sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np
from airspring import load_config
what, path = sys.argv[1], sys.argv[2]
s = load_config(path)
if what == "road":
    from airspring.analysis.quarter_car import road_run
    fn = lambda: road_run(s, "C", 20.0, float(sys.argv[3]))
else:
    from airspring.analysis.step import step_response
    fn = lambda: step_response(s, 0.01, 20.0)
fn() if what == "step" else None  # the step: warm (imports, caches); the road run: once
w0, c0 = time.perf_counter(), time.process_time()
r = fn()
out = {"time": time.perf_counter() - w0, "cpu": time.process_time() - c0}
if what == "road":
    out["values"] = np.concatenate([r.comfort, r.travel_rms, r.tyre_load_rms]).tolist()
else:
    out["x"] = np.asarray(r.x).tolist(); out["t"] = np.asarray(r.t).tolist()
print(json.dumps(out))
"""


def base_run(base: Path, what: str, *args) -> dict:
    py = base / ".venv" / "bin" / "python"
    path = QUARTER if what == "road" else BUS  # base has no bus.toml: main's (it parses the same)
    r = subprocess.run([str(py), "-c", _BASE, what, str(path), *map(str, args)], capture_output=True, text=True,
                       cwd=str(base), check=True, env={**os.environ, "PYTHONWARNINGS": "ignore"})
    return json.loads(r.stdout.strip().splitlines()[-1])


def road(base: Path) -> dict:
    import airspring.solvers.compiled_march as cm
    from airspring.analysis.quarter_car import road_run
    from airspring.config import load_config
    from airspring.solvers.simulate import SolverOptions

    s = load_config(QUARTER)

    def run(engine="compiled", rtol=1e-8):
        return road_run(s, "C", 20.0, ROAD_S, options=SolverOptions(method="BDF", rtol=rtol, engine=engine))

    def values(r):
        return np.concatenate([r.comfort, r.travel_rms, r.tyre_load_rms])

    road_run(s, "C", 20.0, 0.5, options=SolverOptions(method="BDF"))  # numba's caches loaded
    ref = values(run(rtol=1e-10))
    err = lambda v: float(np.max(np.abs(np.asarray(v) - ref) / np.abs(ref)))  # noqa: E731
    out = {}
    for k in cm.STATS:
        cm.STATS[k] = 0
    w, c, r = _timed(run, repeat=3)
    out["c"] = {"time": w, "cpu": c, "error": err(values(r)), **{k: v // 3 for k, v in cm.STATS.items()}}
    cm.C_LEVEL = False
    try:
        w, c, r = _timed(run)
    finally:
        cm.C_LEVEL = True
    out["sksundae"] = {"time": w, "cpu": c, "error": err(values(r))}
    w, c, r = _timed(lambda: run("scipy"))
    out["scipy"] = {"time": w, "cpu": c, "error": err(values(r))}
    b = base_run(base, "road", ROAD_S)
    out["base"] = {"time": b["time"], "cpu": b["cpu"], "error": err(b["values"])}
    return out


def step(base: Path) -> dict:
    from airspring.analysis.step import step_response
    from airspring.config import load_config

    s = load_config(BUS)
    step_response(s, 0.01, 20.0)
    w, c, r = _timed(lambda: step_response(s, 0.01, 20.0), repeat=3)
    b = base_run(base, "step")
    x, xb = np.asarray(r.x, float).reshape(-1, np.size(r.t))[0], np.asarray(b["x"], float).reshape(-1, len(b["t"]))[0]
    diff = float(np.max(np.abs(np.interp(b["t"], r.t, x) - xb)) / np.max(np.abs(x)))
    return {"c": {"time": w, "cpu": c}, "base": {"time": b["time"], "cpu": b["cpu"]}, "difference": diff}


def per_step() -> dict:
    """The bus step's simulate (2001 points) on the C-level engine against the hand-written ones."""
    import airspring.solvers.compiled_march as cm
    from airspring.signals.excitation import Step
    from airspring.solvers.simulate import SolverOptions, simulate
    from sksundae.cvode import CVODE

    s, model = c9._bus()
    p = c9.parameters(model)
    u0 = model.equilibrium()[0]
    atol = 1e-10 * model.scales()[0]
    T, rtol = c9.T, c9.RTOL
    out = {}
    opt = SolverOptions(engine="compiled")
    simulate(s, Step(c9.SIZE), 1.0, t_eval=T[:101], options=opt, warn=False)
    for k in cm.STATS:
        cm.STATS[k] = 0
    w, c, r = _timed(lambda: simulate(s, Step(c9.SIZE), c9.DURATION, t_eval=T, options=opt, warn=False), repeat=3)
    out["engine"] = {"time": w, "cpu": c, "steps": cm.STATS["steps"] // 3, "nfev": int(r.nfev), "x": r.x}
    # the march alone (no outputs, validity checks): what CVODE and the callbacks cost
    from airspring.solvers.simulate import march
    from airspring.model.core import Model

    core = Model([s], "mass")
    w, c, _ = _timed(lambda: march(core, [Step(c9.SIZE)], (0.0, c9.DURATION), core.equilibrium(), options=opt,
                                   t_eval=T), repeat=3)
    out["engine_march"] = {"time": w, "cpu": c}
    # the same tolerances as the engine's CVODE (CVODE_TIGHTEN) for the hand-written C-level one
    buf = np.empty(5)

    def f_sk(t, y, yp):
        c9.hand_rhs(y, p, yp)

    c9.hand_rhs(u0, p, buf)
    for label, tight in (("", 1.0), ("_tight", cm.CVODE_TIGHTEN)):
        w, c, (x, st, nf) = _timed(lambda: hand_cvode_c(p, u0, atol * tight, T, rtol * tight), repeat=3)
        out["hand_c" + label] = {"time": w, "cpu": c, "steps": st, "nfev": nf, "x": x}
        w, c, sol = _timed(lambda: CVODE(f_sk, method="BDF", rtol=rtol * tight, atol=atol * tight,
                                         max_num_steps=10**7).solve(T, u0), repeat=3)
        out["hand_sk" + label] = {"time": w, "cpu": c, "steps": math.nan, "nfev": int(sol.nfev),
                                  "x": np.asarray(sol.y)[:, 0]}
    return out


def measure(base: Path) -> dict:
    warnings.simplefilter("ignore")
    res = {"per_step": per_step(), "step": step(base), "road": road(base)}
    # the bus reference (scipy Radau at rtol 1e-10 over the compiled kernels), as case 9
    from scipy.integrate import solve_ivp

    from airspring.model.compiled import CompiledModel

    s, model = c9._bus()
    cmod = CompiledModel(model)
    n = model.n
    u = model.equilibrium()[0]

    def f(t, y):
        r = np.zeros(n)
        cmod.evaluate_kernel(np.ascontiguousarray(y), c9.SIZE, 0.0, cmod.P, r, np.zeros((n, n + 2)), False)
        return r

    def jac(t, y):
        J = np.zeros((n, n + 2))
        cmod.evaluate_kernel(np.ascontiguousarray(y), c9.SIZE, 0.0, cmod.P, np.zeros(n), J, True)
        return J[:, :n]

    ref = solve_ivp(f, (0, c9.DURATION), u, method="Radau", rtol=1e-10, atol=1e-12 * model.scales()[0], jac=jac,
                    t_eval=c9.T).y[0]
    for d in res["per_step"].values():
        if "x" in d:
            d["error"] = float(np.max(np.abs(np.asarray(d.pop("x")) - ref)) / np.max(np.abs(ref)))
    res["load"] = os.getloadavg()
    return res


def section(r) -> list[str]:
    rd, st, ps = r["road"], r["step"], r["per_step"]
    c = rd["c"]
    rows = ["## 9c: the C-level CVODE path (issue 18 item 2): road runs and steps, in one run", "",
            f"Run: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, `python benchmarks/case9c_cvode.py`. "
            f"Load average at the end: {' '.join(f'{x:.2f}' for x in r['load'])} (2 cores, shared). "
            "Wall and CPU time of the computation only (the code before issue 18 in a subprocess of its own "
            "venv, its start-up not timed). Best of 3 for the C-level engine, one run for the others.", "",
            f"**Road**: `road_run` of examples/quarter_car.toml, 4 pipes, class C, 20 m/s, {ROAD_S:g} s, BDF at "
            "rtol 1e-8; error: the largest relative difference of the comfort values, travel and tyre-load "
            "r.m.s. from the C-level engine at rtol 1e-10.", "",
            "| engine | wall [s] | CPU [s] | error |", "|---|---|---|---|"]
    names = {"c": "compiled, C-level CVODE (cfunc callbacks)", "sksundae": "compiled, scikit-sundae (main before this)",
             "scipy": "scipy (BDF + Python core)", "base": "before issue 18 (/work/base, scipy BDF)"}
    for k, label in names.items():
        d = rd[k]
        rows.append(f"| {label} | {d['time']:.2f} | {d['cpu']:.2f} | {d['error']:.1e} |")
    b = rd["base"]
    rows += ["", f"- C-level against before issue 18: **{b['time'] / c['time']:.0f}x** wall, "
             f"**{b['cpu'] / c['cpu']:.0f}x** CPU; against main's scikit-sundae path "
             f"{rd['sksundae']['time'] / c['time']:.1f}x wall, {rd['sksundae']['cpu'] / c['cpu']:.1f}x CPU; "
             f"against the scipy engine {rd['scipy']['time'] / c['time']:.0f}x wall.",
             f"- C-level road run, 4 designs: {c['steps']} CVODE steps, {c['rhs']} RHS evaluations, {c['jac']} "
             f"Jacobians, {c['setups']} linear-solver setups; {c['cpu'] / c['steps'] * 1e6:.2f} us CPU per step, "
             f"{c['cpu'] / c['rhs'] * 1e6:.2f} us CPU per RHS evaluation (everything: CVODE, callbacks, the "
             "Python per output point, the analysis).", "",
             "**Step**: `step_response` of examples/bus.toml, 10 mm, 20 s (what `airspring step examples/bus.toml "
             "--size 10mm --duration 20s` computes).", "",
             "| code | wall [s] | CPU [s] |", "|---|---|---|",
             f"| C-level engine | {st['c']['time']:.3f} | {st['c']['cpu']:.3f} |",
             f"| before issue 18 | {st['base']['time']:.2f} | {st['base']['cpu']:.2f} |", "",
             f"- **{st['base']['time'] / st['c']['time']:.0f}x** wall, **{st['base']['cpu'] / st['c']['cpu']:.0f}x** "
             f"CPU; the two responses differ by {st['difference']:.1e} of the motion's size.", "",
             "**Cost per step**: the bus step's `simulate` (2001 output points, rtol 1e-8) against hand-written "
             "compiled references of the same equations; error against scipy Radau at rtol 1e-10. The engine "
             f"runs CVODE at {c9.RTOL:g} x CVODE_TIGHTEN (0.01); the hand-written ones at the plain tolerance and "
             "at the engine's.", "",
             "| code | wall [s] | CPU [s] | steps | RHS evaluations | us/step (CPU) | us/RHS (CPU) | error |",
             "|---|---|---|---|---|---|---|---|"]
    labels = {"engine": "airspring `simulate`, C-level engine (exact Jacobian)",
              "hand_c": "hand-written cfunc RHS + CVODE via ctypes (DQ Jacobian)",
              "hand_c_tight": "the same at the engine's tolerances",
              "hand_sk": "hand-written numba RHS + scikit-sundae (DQ Jacobian)",
              "hand_sk_tight": "the same at the engine's tolerances"}
    for k, label in labels.items():
        d = ps[k]
        steps = d["steps"]
        per = f"{d['cpu'] / steps * 1e6:.2f}" if isinstance(steps, int) else ""
        rows.append(f"| {label} | {d['time']:.3f} | {d['cpu']:.3f} | {steps if isinstance(steps, int) else ''} | "
                    f"{d['nfev']} | {per} | {d['cpu'] / d['nfev'] * 1e6:.2f} | {d['error']:.1e} |")
    e = ps["engine"]
    rows += ["", f"- The engine against the hand-written C-level script at the same (engine's) tolerances: "
             f"{e['time'] / ps['hand_c_tight']['time']:.1f}x wall; against the hand-written scikit-sundae script "
             f"at the plain tolerance (the issue's \"CVODE with a compiled right-hand side\"): "
             f"{e['time'] / ps['hand_sk']['time']:.1f}x. The engine's march alone (no outputs, no validity "
             f"checks): {ps['engine_march']['time']:.3f} s wall.", ""]
    return rows


if __name__ == "__main__":
    if "--base" in sys.argv:
        base = Path(sys.argv[sys.argv.index("--base") + 1])
    else:
        from baseline import base_dir

        base = base_dir()
    res = measure(base)
    print(json.dumps(res, default=float), file=sys.stderr)
    print("\n".join(section(res)))
