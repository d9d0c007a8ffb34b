"""Case 9: time marching at compiled speed (issue 18 item 2), on the bus spring's 10 mm step, 20 s.

The bus spring (examples/bus.toml: mass rig, 2039 kg, 6 L spring, 20 L tank, a 10 mm x 1.5 m
pipe, `pipe` law with inertance, isothermal chambers): states x, v, m_s, m_r, mdot. Measured in
one process:

* **libraries** on hand-written code of the same equations (the choice of item 1):
  numba right-hand side + SUNDIALS CVODE (scikit-sundae, its difference-quotient Jacobian);
  CasADi (the same equations as a symbolic graph, its CVODES with exact Jacobian); a plain scipy
  Radau script over the numba right-hand side (scipy's finite-difference Jacobian);
* **airspring's engines** end to end (``simulate``: the compiled one, CVODE over the assembled
  kernels with the exact Jacobian, and the scipy one over the Python core), and ``step_response``
  (what ``airspring step examples/bus.toml --size 10mm --duration 20s`` computes);
* accuracy of each against a reference of rtol 1e-10 (scipy Radau over the compiled kernels, which
  equal the Python core to 1e-15, tests/solvers/test_compiled.py);
* the compiled engine's first-run time with numba's cache cold and warm (subprocesses).

All runs at rtol 1e-8 and airspring's absolute tolerances (1e-10 times each state's scale).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
BUS = ROOT / "examples" / "bus.toml"
SIZE, DURATION, RTOL = 0.01, 20.0, 1e-8
T = np.linspace(0.0, DURATION, 2001)


def _best(fn, repeat=3):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _bus():
    from airspring.config import load_config
    from airspring.model.core import Model

    s = load_config(BUS)
    return s, Model([s], "mass")


def parameters(model):
    """The bus's SI numbers from the model (the hand-written codes take them as a vector)."""
    f = lambda x: float(np.asarray(x).reshape(-1)[0])  # noqa: E731
    law = model.connections[0][0]
    return np.array([f(model.geometry.z0), f(model.geometry.A0), f(model.geometry.lam), f(model.geometry.V0),
                     f(model.geometry.kap), f(model.rig.M), f(model.rig.g), f(model.p_atm),
                     f(model.chamber_laws[0].RT), f(model.fixed_volume[1]), f(law.diameter), f(law.length),
                     f(law.roughness), f(law.minor_loss), f(law.gas_constant), f(law.temperature), f(law.viscosity),
                     f(law.inductance), SIZE])


# --- hand-written numba reference ------------------------------------------------------------------
@njit(cache=True)
def _churchill(re, e):
    r = max(re, 1.0)
    t = (7.0 / r) ** 0.9
    w = t + 0.27 * e
    a0 = -2.457 * math.log(w)
    A = (a0 * a0) ** 2.0
    B = (37530.0 / r) ** 4.0
    return (1.0 + (r / 8.0) ** 4.0 * (A + B) ** -2.0) ** 0.25


@njit(cache=True)
def hand_rhs(u, p, out):
    """The bus's equations written out: mass rig, isothermal chambers, the pipe's air column
    (PipeInertanceFlow, never choked on this run)."""
    z0, A0, lam, V0, kap, M, g, patm, RT, Vr, D, L, eps, K, R, T0, mu, ind, y = p
    z = z0 + u[0] - y
    A = A0 + lam * (z - z0)
    Vs = V0 + kap * (z - z0)
    ps, pr = u[2] * RT / Vs, u[3] * RT / Vr
    k = math.pi * D * mu / 4.0
    c = mu * math.sqrt(R * T0) / D
    rho = u[4] / k
    phi = 64.0 * (L / D) * rho * _churchill(abs(rho), eps / D) + K * rho**3 / math.sqrt(rho * rho + 1.0)
    drive = ps - pr - c * c * (phi + 2.0 * rho * rho * math.log(ps / pr)) / (ps + pr)
    out[0] = u[1]
    out[1] = (ps - patm) * A / M - g
    out[2] = -u[4]
    out[3] = u[4]
    out[4] = drive / ind


def _casadi_function(p, scale):
    """The same equations as a CasADi graph in scaled states w = u / scale."""
    import casadi as ca

    z0, A0, lam, V0, kap, M, g, patm, RT, Vr, D, L, eps, K, R, T0, mu, ind, y = p
    w = ca.SX.sym("w", 5)
    u = [w[i] * scale[i] for i in range(5)]
    z = z0 + u[0] - y
    A = A0 + lam * (z - z0)
    Vs = V0 + kap * (z - z0)
    ps, pr = u[2] * RT / Vs, u[3] * RT / Vr
    k = math.pi * D * mu / 4.0
    c = mu * math.sqrt(R * T0) / D
    rho = u[4] / k
    r = ca.fmax(ca.fabs(rho), 1.0)
    a0 = -2.457 * ca.log((7.0 / r) ** 0.9 + 0.27 * eps / D)
    gch = (1.0 + (r / 8.0) ** 4 * (a0**4 + (37530.0 / r) ** 4) ** -2) ** 0.25
    phi = 64.0 * (L / D) * rho * gch + K * rho**3 / ca.sqrt(rho * rho + 1.0)
    drive = ps - pr - c * c * (phi + 2.0 * rho * rho * ca.log(ps / pr)) / (ps + pr)
    f = [u[1], (ps - patm) * A / M - g, -u[4], u[4], drive / ind]
    return w, ca.vertcat(*[f[i] / scale[i] for i in range(5)])


def libraries():
    """Hand-written code of the bus's equations on each library."""
    from scipy.integrate import solve_ivp
    from sksundae.cvode import CVODE

    s, model = _bus()
    p = parameters(model)
    u0 = model.equilibrium()[0]
    scale = model.scales()[0]
    atol = 1e-10 * scale
    out = {}
    t0 = time.perf_counter()
    rhs = hand_rhs
    buf = np.empty(5)
    rhs(u0, p, buf)
    out["numba_first_call_s"] = time.perf_counter() - t0
    calls = [0]

    def f_sk(t, y, yp):
        calls[0] += 1
        rhs(y, p, yp)

    def run_sk():
        return CVODE(f_sk, method="BDF", rtol=RTOL, atol=atol, max_num_steps=10**7).solve(T, u0)

    tm, sol = _best(run_sk)
    steps = len(CVODE(f_sk, method="BDF", rtol=RTOL, atol=atol, max_num_steps=10**7).solve(
        np.array([0.0, DURATION]), u0).t) - 1
    out["cvode_numba"] = dict(time=tm, nfev=int(sol.nfev), steps=steps, x=np.asarray(sol.y)[:, 0])

    def f_np(t, y):
        o = np.empty(5)
        rhs(y, p, o)
        return o

    tm, sol = _best(lambda: solve_ivp(f_np, (0, DURATION), u0, method="Radau", rtol=RTOL, atol=atol, t_eval=T),
                    repeat=1)
    steps = len(solve_ivp(f_np, (0, DURATION), u0, method="Radau", rtol=RTOL, atol=atol).t) - 1
    out["scipy_numba"] = dict(time=tm, nfev=int(sol.nfev), steps=steps, x=sol.y[0])
    try:
        import casadi as ca

        t0 = time.perf_counter()
        w, fw = _casadi_function(p, scale)
        F = ca.integrator("F", "cvodes", {"x": w, "ode": fw}, 0.0, T[1:],
                          {"reltol": RTOL, "abstol": 1e-10, "max_num_steps": 10**7})
        out["casadi_build_s"] = time.perf_counter() - t0
        tm, res = _best(lambda: F(x0=u0 / scale))
        st = F.stats()
        x = np.concatenate([[u0[0]], np.asarray(res["xf"])[0] * scale[0]])
        out["casadi_cvodes"] = dict(time=tm, nfev=int(st.get("nfevals", -1)), steps=int(st.get("nsteps", -1)), x=x)
    except ImportError:  # pragma: no cover - casadi is a benchmark-only dependency
        out["casadi_cvodes"] = None
    return out


def engines():
    """airspring's two engines on the same run, and the tight reference."""
    from scipy.integrate import solve_ivp

    from airspring.analysis.step import step_response
    from airspring.model.compiled import CompiledModel
    from airspring.signals.excitation import Step
    from airspring.solvers.simulate import SolverOptions, simulate

    s, model = _bus()
    out = {}
    warnings.simplefilter("ignore")
    for eng in ("compiled", "scipy"):
        opt = SolverOptions(engine=eng)
        tm, r = _best(lambda: simulate(s, Step(SIZE), DURATION, t_eval=T, options=opt, warn=False),
                      repeat=3 if eng == "compiled" else 1)
        tstep, _ = _best(lambda: step_response(s, SIZE, DURATION, options=opt), repeat=3 if eng == "compiled" else 1)
        out[eng] = dict(time=tm, nfev=r.nfev, x=r.x, step_time=tstep)
    # per-evaluation cost of the compiled kernel (rates; rates + Jacobian) and of the Python core
    cm = CompiledModel(model)
    u = model.equilibrium()[0]
    rates, J = np.zeros(model.n), np.zeros((model.n, model.n + 2))
    k = cm.evaluate_kernel
    N = 20000
    t0 = time.perf_counter()
    for _ in range(N):
        k(u, SIZE, 0.0, cm.P, rates, J, False)
    out["kernel_rhs_us"] = (time.perf_counter() - t0) / N * 1e6
    t0 = time.perf_counter()
    for _ in range(N):
        k(u, SIZE, 0.0, cm.P, rates, J, True)
    out["kernel_jac_us"] = (time.perf_counter() - t0) / N * 1e6
    uu, ee = u[None], np.array([SIZE])
    t0 = time.perf_counter()
    for _ in range(2000):
        model.evaluate(uu, ee, want_signals=False)
    out["core_rhs_us"] = (time.perf_counter() - t0) / 2000 * 1e6
    # the reference: scipy Radau at rtol 1e-10 over the compiled kernels (exact Jacobian)
    scale = model.scales()[0]

    def f(t, y):
        r = np.zeros(model.n)
        k(np.ascontiguousarray(y), SIZE, 0.0, cm.P, r, J, False)
        return r

    def jac(t, y):
        JJ = np.zeros((model.n, model.n + 2))
        k(np.ascontiguousarray(y), SIZE, 0.0, cm.P, rates, JJ, True)
        return JJ[:, :model.n]

    ref = solve_ivp(f, (0, DURATION), u, method="Radau", rtol=1e-10, atol=1e-12 * scale, jac=jac, t_eval=T)
    out["reference_x"] = ref.y[0]
    return out


_FIRST_RUN = """
import time, warnings
t0 = time.perf_counter()
warnings.simplefilter("ignore")
from airspring import load_config
from airspring.signals.excitation import Step
from airspring.solvers.simulate import SolverOptions, simulate
s = load_config({bus!r})
t1 = time.perf_counter()
simulate(s, Step(0.01), 20.0, options=SolverOptions(engine="compiled"), warn=False)
print(time.perf_counter() - t1)
"""


def first_run() -> dict:
    """The compiled engine's first run in a fresh process: numba's cache cold (a new, empty
    NUMBA_CACHE_DIR: every kernel and the assembly compiled) and warm (the default cache)."""
    code = _FIRST_RUN.format(bus=str(BUS))
    out = {}
    with tempfile.TemporaryDirectory() as d:
        for label, env in (("cold", {"NUMBA_CACHE_DIR": d}), ("warm", {})):
            e = {**os.environ, **env}
            r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e, check=True)
            out[label] = float(r.stdout.strip().splitlines()[-1])
    return out


def measure() -> dict:
    lib = libraries()
    eng = engines()
    ref = eng.pop("reference_x")
    scale = np.max(np.abs(ref))

    def err(x):
        return float(np.max(np.abs(np.asarray(x) - ref)) / scale)

    for d in list(lib.values()) + [eng["compiled"], eng["scipy"]]:
        if isinstance(d, dict) and "x" in d:
            d["error"] = err(d.pop("x"))
    return {"libraries": lib, "engines": eng, "first_run": first_run()}


def section(r) -> list[str]:
    lib, eng, fr = r["libraries"], r["engines"], r["first_run"]
    c, s = eng["compiled"], eng["scipy"]
    rows = ["## 8: time marching at compiled speed (issue 18 item 2): the bus spring's 10 mm step, 20 s", "",
            "Mass rig, `pipe` law with inertance, isothermal (examples/bus.toml); 2001 output points; rtol 1e-8, "
            "atol 1e-10 x each state's scale; error: max |x - x_ref| / max |x_ref| against scipy Radau at "
            "rtol 1e-10. Best of 3 (one run for the scipy ones).", "",
            "| code | time [s] | steps | RHS evaluations | error |", "|---|---|---|---|---|"]
    names = {"cvode_numba": "hand-written: numba RHS + CVODE (scikit-sundae, DQ Jacobian)",
             "casadi_cvodes": "hand-written: CasADi graph + CVODES (exact Jacobian)",
             "scipy_numba": "hand-written: numba RHS + scipy Radau (FD Jacobian)"}
    for key, label in names.items():
        d = lib.get(key)
        if d:
            rows.append(f"| {label} | {d['time']:.3f} | {d['steps']} | {d['nfev']} | {d['error']:.1e} |")
    rows.append(f"| airspring `simulate`, engine compiled (CVODE + assembled kernels, exact Jacobian) | "
                f"{c['time']:.3f} | | {c['nfev']} | {c['error']:.1e} |")
    rows.append(f"| airspring `simulate`, engine scipy (Radau + Python core) | {s['time']:.3f} | | {s['nfev']} | "
                f"{s['error']:.1e} |")
    best = lib["cvode_numba"]["time"]
    rows += ["", f"- `step_response` (what `airspring step examples/bus.toml --size 10mm --duration 20s` computes): "
             f"compiled {c['step_time']:.3f} s, scipy {s['step_time']:.2f} s: **{s['step_time'] / c['step_time']:.0f}x**.",
             f"- `simulate`: compiled engine {s['time'] / c['time']:.0f}x faster than the scipy engine, "
             f"{c['time'] / best:.1f}x the hand-written numba + CVODE script.",
             f"- Cost per evaluation: compiled kernel {eng['kernel_rhs_us']:.2f} us (rates), "
             f"{eng['kernel_jac_us']:.2f} us (rates + Jacobian), called from Python; the Python core "
             f"{eng['core_rhs_us']:.1f} us (rates). Per RHS evaluation of the whole compiled run "
             f"{c['time'] / c['nfev'] * 1e6:.1f} us, of the hand-written CVODE run "
             f"{best / lib['cvode_numba']['nfev'] * 1e6:.1f} us.",
             f"- Compile / first call: hand-written numba RHS {lib['numba_first_call_s']:.2f} s (this process; "
             f"cached on disk after the first); CasADi graph + integrator built in {lib.get('casadi_build_s', float('nan')):.2f} s "
             "(not cached: rebuilt every process). airspring's compiled engine, first run in a fresh process "
             f"(20 s step, after the imports): numba cache cold {fr['cold']:.1f} s, warm {fr['warm']:.2f} s.", ""]
    return rows


QUARTER = ROOT / "examples" / "quarter_car.toml"


def road(duration=20.0, scipy_duration=None) -> dict:
    """Road runs (issue 18 item 3): ``road_run`` of examples/quarter_car.toml (4 pipes, class C,
    20 m/s, BDF at rtol 1e-8; what ``airspring road examples/quarter_car.toml`` computes) on the
    compiled engine with the excitation in the kernel, on the compiled engine with the excitation
    evaluated in Python per call (the engine before it had a compiled excitation) and on the scipy
    engine (over ``scipy_duration`` s of road, default the same), each against a reference of the
    same run at rtol 1e-10 (the compiled engine; CVODE then at 1e-12). Error: the largest relative
    difference of the comfort values, travel r.m.s. and tyre load r.m.s. of the 4 pipes."""
    from unittest import mock

    import airspring.solvers.compiled_march as cm
    from airspring.analysis.quarter_car import road_run
    from airspring.config import load_config
    from airspring.signals.excitation import Excitation
    from airspring.signals.road import RoadExcitation
    from airspring.solvers.simulate import SolverOptions

    warnings.simplefilter("ignore")
    s = load_config(QUARTER)
    scipy_duration = scipy_duration or duration

    def run(d, engine, rtol=1e-8):
        return road_run(s, "C", 20.0, d, options=SolverOptions(method="BDF", rtol=rtol, engine=engine))

    def values(r):
        return np.concatenate([r.comfort, r.travel_rms, r.tyre_load_rms])

    def err(r, ref):
        return float(np.max(np.abs(values(r) - values(ref)) / np.abs(values(ref))))

    run(0.5, "compiled")  # numba's cache loaded
    out = {"duration": duration, "scipy_duration": scipy_duration}
    ref = run(duration, "compiled", 1e-10)
    t_new, r_new = _best(lambda: run(duration, "compiled"), repeat=2)
    with mock.patch.object(cm, "pack_input", lambda ex, uses_rate=True: None), \
            mock.patch.object(RoadExcitation, "rates", Excitation.rates):
        t_old, r_old = _best(lambda: run(duration, "compiled"), repeat=1)
    out["compiled"] = {"time": t_new, "error": err(r_new, ref)}
    out["compiled_python_input"] = {"time": t_old, "error": err(r_old, ref)}
    ref_s = ref if scipy_duration == duration else run(scipy_duration, "compiled", 1e-10)
    t_c = t_new if scipy_duration == duration else _best(lambda: run(scipy_duration, "compiled"), repeat=2)[0]
    t_s, r_s = _best(lambda: run(scipy_duration, "scipy"), repeat=1)
    out["scipy"] = {"time": t_s, "error": err(r_s, ref_s), "compiled_time": t_c}
    # where the compiled run's time goes: one design's run, its RHS evaluations, the kernel alone
    from airspring.model.compiled import CompiledModel
    from airspring.model.core import Model
    from airspring.solvers.simulate import simulate

    one = s.variants()[0]
    ex = RoadExcitation("C", 20.0, duration, interpolation="quintic")
    t_eval = np.arange(0.0, duration + 1e-12, 1.0 / 200.0)
    t1, sim = _best(lambda: simulate(one, ex, duration, rig="quarter", t_eval=t_eval,
                                     options=SolverOptions(method="BDF", engine="compiled"), warn=False), repeat=1)
    model = Model([one], "quarter")
    k = CompiledModel(model)
    X = cm.pack_input(ex)
    u = model.equilibrium()[0]
    rates, J = np.zeros(model.n), np.zeros((model.n, model.n + 2))
    k.module.evaluate_at(0.1, u, X, k.P, rates, J, False)
    n_calls = 100000
    t0 = time.perf_counter()
    for i in range(n_calls):
        k.module.evaluate_at(0.1 + 1e-6 * i, u, X, k.P, rates, J, False)
    out["one_design"] = {"time": t1, "nfev": int(sim.nfev), "kernel_us": (time.perf_counter() - t0) / n_calls * 1e6}
    return out


def road_section(r) -> list[str]:
    c, o, s, one = r["compiled"], r["compiled_python_input"], r["scipy"], r["one_design"]
    d, ds = r["duration"], r["scipy_duration"]
    rows = ["### 9b: road runs (issue 18 item 3): `road_run` of examples/quarter_car.toml, 4 pipes, class C, 20 m/s", "",
            "BDF at rtol 1e-8 (the road command's default); error: the largest relative difference of the 4 pipes' "
            "comfort values, travel and tyre-load r.m.s. from the same run at rtol 1e-10 (compiled engine). "
            "`python benchmarks/case9_compiled.py --road`.", "",
            "| engine | road [s] | time [s] | error |", "|---|---|---|---|",
            f"| compiled, excitation in the kernel | {d:g} | {c['time']:.2f} | {c['error']:.1e} |",
            f"| compiled, excitation in Python per call (before) | {d:g} | {o['time']:.2f} | {o['error']:.1e} |"]
    if ds != d:
        rows.append(f"| compiled, excitation in the kernel | {ds:g} | {s['compiled_time']:.2f} | |")
    rows += [f"| scipy (BDF + Python core) | {ds:g} | {s['time']:.2f} | {s['error']:.1e} |", "",
             f"- Compiled excitation: {o['time'] / c['time']:.1f}x the engine with the excitation in Python; "
             f"{s['time'] / s['compiled_time']:.0f}x the scipy engine on {ds:g} s of road.",
             f"- One design ({d:g} s): {one['time']:.2f} s, {one['nfev']} RHS evaluations, "
             f"{one['time'] / one['nfev'] * 1e6:.1f} us per evaluation of the whole run; the compiled "
             f"right-hand side with its excitation alone {one['kernel_us']:.2f} us per call from Python.", ""]
    return rows


if __name__ == "__main__":
    if "--road" in sys.argv:
        scipy_d = float(sys.argv[sys.argv.index("--scipy-duration") + 1]) if "--scipy-duration" in sys.argv else None
        print("\n".join(road_section(road(scipy_duration=scipy_d))))
    else:
        res = measure()
        print("\n".join(section(res)))
