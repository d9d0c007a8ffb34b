"""Why the linear rail car overstates the floor end's comfort: its air columns (issue 21, branch `railgap`).

    .venv/bin/python benchmarks/rail_air_column.py [--march 20]

examples/rail_car.toml's corners (the bus spring, 20 L tank, 10 mm x 1.5 m pipe, `pipe` law with
inertance) have four air-column (Helmholtz) modes at 4.68-4.82 Hz with zeta 0.031-0.035 in the linear
vehicle: the law's zero-amplitude limit. This script measures, on the linear side only:

1. The same car with ``law = "laminar"`` (the `pipe` law's zero-amplitude limit, amplitude independent):
   the same linear vehicle (its Wk and N_MV), and no ``amplitude_mode`` note.
2. The describing function of the corner's pipe at 4.75 Hz (``analysis.conductance.equivalent_linearization``,
   the air spring on the stiffness rig, harmonic balance) at a few travel amplitudes: ``|G_eq|/|G_lin|``
   and the ratio of the pipe's resistances ``Re(1/G_eq) / Re(1/G_lin)`` (with inertance
   ``1/G = R + j w L``, so the resistance grows much more than ``|G|`` falls).
3. The linear car with each pipe's equivalent resistance: a laminar pipe of the same inertance
   (``L/d^2``) and k times the Poiseuille resistance (``L/d^4``): diameter ``d/sqrt(k)``, length
   ``L/k``; k from the describing function at the amplitude ``A = (3 pi/8) sqrt(8/pi) sigma`` (the
   sine amplitude whose quadratic-loss describing function equals the Gaussian equivalent gain of a
   band of r.m.s. sigma, Caughey), sigma the corner's travel r.m.s. within 20 % of the air-column
   modes, iterated. Its seats' Wk and N_MV against the march's (docs/full_car.md).
4. ``--march S``: the laminar car marched S seconds (seed 0), against its linear run.
"""

from __future__ import annotations

import argparse
import cmath
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from airspring.analysis.conductance import equivalent_linearization
from airspring.analysis.vehicle import vehicle_report
from airspring.config.vehicle_config import load_vehicle

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples"
F_AIR = 4.75  # [Hz] the air columns' middle (4.68-4.82 Hz)


def _car(folder: Path, tag: str, pipe_lines: str):
    """The rail car with its corners' [pipe] diameter/length lines replaced by ``pipe_lines``."""
    corner = (EX / "rail_corner.toml").read_text().replace('diameter = "10 mm"\nlength = "1.5 m"', pipe_lines, 1)
    (folder / f"corner_{tag}.toml").write_text(corner)
    (folder / f"car_{tag}.toml").write_text((EX / "rail_car.toml").read_text().replace("rail_corner.toml",
                                                                                   f"corner_{tag}.toml"))
    return load_vehicle(folder / f"car_{tag}.toml")[0]


def _laminar(folder, tag, d, L):
    return _car(folder, tag, f'diameter = "{d * 1e3:.9g} mm"\nlength = "{L:.9g} m"\nlaw = "laminar"\ninertance = true')


def _row(name, rep):
    s = rep.run.seats()
    air = [m for m in rep.modes if m.name.startswith("pneumatic") and m.frequency]
    z = f"{min(m.damping_ratio for m in air):.3g}-{max(m.damping_ratio for m in air):.3g}" if air else "-"
    kinds = ",".join(n.kind for n in rep.validity) or "-"
    print(f"| {name} | {s['floor_centre']['a_wz']:.3f} | {s['floor_end']['a_wz']:.3f} | {s['floor_centre']['n_mv']:.2f} "
          f"| {s['floor_end']['n_mv']:.2f} | {z} | {kinds} |")


def _k(sus, A):
    r = equivalent_linearization(sus, A, F_AIR)[0]
    G = r["conductance"] * cmath.exp(1j * math.radians(r["phase_deg"]))
    Gl = r["linear_conductance"] * cmath.exp(1j * math.radians(r["linear_phase_deg"]))
    return r["ratio"], (1 / G).real / (1 / Gl).real, r["method"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--march", type=float, default=0.0, help="march the laminar car this many seconds")
    args = ap.parse_args()
    rail, road = load_vehicle(EX / "rail_car.toml")
    rc, v, T = road["road_class"], road["speed"], road["duration"]
    sus = rail.corners[0].suspension
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        print(f"class {rc} at {v:g} m/s, linear, Gaussian; seats' Wk [m/s^2] and N_MV [-]\n")
        print("| vehicle | Wk centre | Wk end | N_MV centre | N_MV end | air-column zeta | notes |\n|---|---|---|---|---|---|---|")
        rep = vehicle_report(rail, rc, v, T)
        _row("rail_car.toml (`pipe` law)", rep)
        lam = _laminar(tmp, "lam", 0.010, 1.5)
        _row("same, `laminar` law", vehicle_report(lam, rc, v, T))
        print("\ndescribing function of the corner's pipe at 4.75 Hz (stiffness rig):\n")
        print("| travel amplitude [mm] | abs(G_eq)/abs(G_lin) | R_eq/R_lin | method |\n|---|---|---|---|")
        for A in (1e-4, 1e-3, 2e-3, 5e-3):
            ratio, k, method = _k(sus, A)
            print(f"| {A * 1e3:g} | {ratio:.3f} | {k:.3g} | {method} |")
        print("\nthe linear car at its pipes' equivalent resistance (iterated):\n")
        print("| iteration | band travel r.m.s. FL, RL [mm] | A [mm] | R_eq/R_lin |\n|---|---|---|---|")
        t0 = time.process_time()
        for it in range(3):
            run = rep.run
            band = (run.f > 0.8 * 4.68) & (run.f < 1.2 * 4.82)
            sig = [math.sqrt(np.trapezoid(np.where(band, run._psd("travel", c), 0.0), run.f)) for c in ("FL", "RL")]
            A = (3 * math.pi / 8) * math.sqrt(8 / math.pi) * max(sig)
            _, k, _ = _k(sus, A)
            print(f"| {it + 1} | {sig[0] * 1e3:.3f}, {sig[1] * 1e3:.3f} | {A * 1e3:.3f} | {k:.3g} |")
            rep = vehicle_report(_laminar(tmp, f"eq{it}", 0.010 / math.sqrt(k), 1.5 / k), rc, v, T)
        print(f"\n({time.process_time() - t0:.1f} s CPU)\n")
        print("| vehicle | Wk centre | Wk end | N_MV centre | N_MV end | air-column zeta | notes |\n|---|---|---|---|---|---|---|")
        _row("linear at the equivalent resistance", rep)
        if args.march:
            from airspring.analysis.vehicle_march import vehicle_march

            m = vehicle_march(lam, rc, v, args.march, seed=0)
            s = m.seat_measures()
            print(f"\nthe `laminar` car marched {args.march:g} s (seed 0): "
                  + ", ".join(f"{n} Wk {d['a_wz_wk_m_per_s2']:.3f} N_MV {d['n_mv']}" for n, d in s.items()))

if __name__ == "__main__":
    main()
