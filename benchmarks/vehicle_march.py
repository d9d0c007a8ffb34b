"""The nonlinear vehicle's road run (airspring vehicle --march): CPU seconds of a 20 s run, and the choice
of integrator by measurement.

    .venv/bin/python benchmarks/vehicle_march.py [--duration 20] [--repeat 2] [--quick]

Cases: examples/full_car.toml (four quarter_car.toml corners, class B, 20 m/s), examples/full_car_linked.toml
(its axles linked) and examples/rail_car.toml (four bus-spring corners, rail_corner.toml, class A, 30 m/s).
Per case CVODE with the compiled composite (the default); on the first case also CVODE with the Python
composite over the groups' compiled kernels, scipy's BDF on the compiled composite and CVODE at looser
tolerances. Each against a reference (CVODE at 100 times tighter tolerances): the largest error of the
heave and of the first corner's travel over their largest values, right-hand sides, CPU seconds (best of
``--repeat`` runs after a warm-up run that compiles).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from airspring.analysis.vehicle_march import MARCH_TOLERANCES, march_vehicle
from airspring.config.vehicle_config import load_vehicle
from airspring.model.vehicle_kernel import VehicleKernel
from airspring.model.vehicle_nonlinear import VehicleNonlinear
from airspring.signals.tracks import corner_roads

ROOT = Path(__file__).resolve().parents[1]
CASES = {"full_car": ("full_car.toml", "B", 20.0),
         "full_car_linked (two linked axles)": ("full_car_linked.toml", "B", 20.0),
         "rail_car (bus corners)": ("rail_car.toml", "A", 30.0)}


def scipy_bdf(vn, roads, duration, fs=200.0, rtol=1e-8, atol=1e-10):
    """scipy's BDF over the same compiled composite and segments (restarted at the rear's lag)."""
    from scipy.integrate import solve_ivp

    K = VehicleKernel(vn, roads)
    t_out = np.arange(int(math.floor(duration * fs + 1e-9)) + 1) / fs
    bps = sorted({0.0, duration, *[p for r in roads for p in r.breakpoints(0.0, duration)]})
    X = vn.equilibrium()
    out, ts = [], []
    nfev = 0
    cpu = time.process_time()
    sc = vn.scales()
    J = np.zeros((vn.N, vn.N))
    max_step = min(r.max_step() for r in roads)
    for a, b in zip(bps[:-1], bps[1:]):
        d = 1e-10 * (b - a)
        K.clip(a + d, b - d)
        keep = t_out[(t_out > a) & (t_out <= b)] if a > 0 else t_out[t_out <= b]

        def f(t, y):
            r = np.empty(vn.N)
            K.rhs(t, y, r)
            return r

        def jac(t, y):
            K.jac(t, y, J)
            return J.copy()

        sol = solve_ivp(f, (a, b), X, method="BDF", jac=jac, rtol=rtol, atol=atol * sc, t_eval=keep,
                        max_step=max_step)
        nfev += sol.nfev
        out.append(sol.y.T)
        ts.append(sol.t)
        X = sol.y[:, -1].copy()
    return np.concatenate(ts), np.concatenate(out), {"nfev": nfev, "cpu_s": time.process_time() - cpu}


def error(vn, X, Xref):
    travel = lambda Z: Z[:, :vn.nq] @ vn.T[0] - Z[:, vn.ixw]  # noqa: E731
    e_h = np.max(np.abs(X[:, 0] - Xref[:, 0])) / np.max(np.abs(Xref[:, 0]))
    e_t = np.max(np.abs(travel(X) - travel(Xref))) / np.max(np.abs(travel(Xref)))
    return max(e_h, e_t)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--quick", action="store_true", help="skip scipy's BDF and the Python composite")
    ap.add_argument("--repeat", type=int, default=2, help="runs of each engine (the best CPU time is kept)")
    args = ap.parse_args()
    T = args.duration
    rtol, atol = MARCH_TOLERANCES
    print(f"{T:g} s runs; default tolerances rtol {rtol:g}, atol {atol:g} x scales (CVODE's times 0.01)")
    for name, (cfg, cls, V) in CASES.items():
        v = load_vehicle(ROOT / "examples" / cfg)[0]
        vn = VehicleNonlinear(v)
        roads = list(corner_roads(v, cls, V, T).values())
        march_vehicle(vn, roads, min(T, 1.0))  # warm-up: compiles
        _, Xref, _ = march_vehicle(vn, roads, T, rtol=rtol * 0.01, atol=atol * 0.01)
        rows = []
        runs = [("CVODE, compiled composite", lambda: march_vehicle(vn, roads, T))]
        if not args.quick and name == "full_car":  # the other engines on the first case only
            runs += [("CVODE, Python composite", lambda: march_vehicle(vn, roads, T, compiled=False)),
                     ("scipy BDF, compiled composite, rtol 1e-8", lambda: scipy_bdf(vn, roads, T)),
                     ("scipy BDF, compiled composite, rtol 1e-10", lambda: scipy_bdf(vn, roads, T, rtol=1e-10,
                                                                                    atol=1e-12)),
                     ("CVODE, compiled composite, rtol 1e-6", lambda: march_vehicle(vn, roads, T, rtol=1e-6,
                                                                                     atol=1e-8))]
        for label, run in runs:
            best = None
            for _ in range(args.repeat):
                _, X, st = run()
                best = st if best is None or st["cpu_s"] < best["cpu_s"] else best
            rows.append((label, best["nfev"], best["cpu_s"], error(vn, X, Xref)))
        print(f"\n{name}: {cfg}, class {cls}, {V:g} m/s, {vn.N} states")
        print(f"{'engine':44s} {'rhs':>8s} {'CPU [s]':>8s} {'error':>9s}")
        for label, nf, cpu, err in rows:
            print(f"{label:44s} {nf:8d} {cpu:8.2f} {err:9.2e}")


if __name__ == "__main__":
    main()
