"""Harmonic balance for every built-in law (issue 18 item 1): points accepted, time, and error
against a marching reference, for the cases beyond the bus spring with inertance (case 8).

1. the bus spring (``examples/bus.toml``) with the `pipe` law **without inertance**:
   transmissibility (0.5-7 Hz, 1.5 mm) and dynamic stiffness (0.1-25 Hz, 5 mm), 60 points each;
2. the paper's rig with the Beyond section's two physical pipes, `pipe` law without inertance,
   dynamic stiffness, 2 x 30 points 0.1-25 Hz, 5 mm;
3. the quarter car (``examples/quarter_car.toml``, its levelling valve removed) at 1.5, 10 and
   30 mm of road: transmissibility, 4 pipes x 8 points 0.5-25 Hz (stops and tyre lift at the
   larger amplitudes), with the march fallback;
4. the same quarter car with its levelling valve at 10 mm: points declined because the sensed
   height leaves the dead band.

Times are ``harmonic_balance`` alone (1, 2) or the analysis with its fallback (3, 4), wall clock,
one run. The reference: time marching at rtol 1e-10 (tolerance 1e-9) at sampled points.
``--quick``: 12 points in case 1, 10 in case 2, the 30 mm road on one pipe. Prints a Markdown
table; nothing here asserts. Run: ``python benchmarks/hb_every_law.py [--quick]``.
"""

from __future__ import annotations

import argparse
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np

import airspring as air
from airspring.config import parse_config, preset_text
from airspring.paper.beyond import PHYSICAL_PIPES
from airspring.solvers.harmonic import harmonic_balance
from airspring.solvers.steady import SteadyStateOptions

EXAMPLES = Path(__file__).parents[1] / "examples"
REF = SteadyStateOptions(method="march", solver=air.SolverOptions(rtol=1e-10, atol=1e-12), tolerance=1e-9)


def bus_without_inertance():
    data = tomllib.loads((EXAMPLES / "bus.toml").read_text())
    data["pipe"]["inertance"] = False
    return parse_config(data, source="bus.toml, inertance = false")


def beyond_without_inertance():
    data = tomllib.loads(preset_text("nieto2008-rig"))
    data["pipes"] = {label: {"law": "pipe", "diameter": f"{d * 1e3:g} mm", "length": f"{l:g} m", "inertance": False}
                     for label, (d, l) in PHYSICAL_PIPES.items()}
    return parse_config(data, source="nieto2008-rig, physical pipes, inertance = false")


def error(fn, s, f, a, value):
    ref = fn(s, [f], amplitude=a, options=REF, show_progress=False).response[0, 0]
    return abs(abs(value) / abs(ref) - 1.0), abs(float(np.degrees(np.angle(value / ref))))


def hb_row(name, variants, f, a, rig):
    V, F = [v for v in variants for _ in f], np.tile(f, len(variants))
    t0 = time.perf_counter()
    sol = harmonic_balance(V, F, a, rig=rig, samples=256)
    t = time.perf_counter() - t0
    return (f"| {name} | {int(sol.converged.sum())} of {F.size} | {t:.1f} s (harmonic balance alone) | "
            f"up to {int(np.max(sol.harmonics[sol.converged], initial=0))} harmonics |")


def analysis_row(name, s, f, a, kind, sample=()):
    fn = air.dynamic_stiffness if kind == "stiffness" else air.transmissibility
    t0 = time.perf_counter()
    r = fn(s, f, amplitude=a, show_progress=False)
    t = time.perf_counter() - t0
    n = {m: int(np.sum(r.method == m)) for m in ("harmonic", "march")}
    errs = []
    for j in sample:
        if r.method[0, j] == "harmonic":
            try:
                e = error(fn, s.replace(pipes=s.pipes[:1]), f[j], a, r.response[0, j])
            except air.SimulationError as exc:  # the reference did not settle
                errs.append(f"{f[j]:.3g} Hz: no reference ({str(exc)[:60]})")
                continue
            errs.append(f"{f[j]:.3g} Hz: {e[0]:.1e}, {e[1]:.1e} deg")
    return (f"| {name} | {n['harmonic']} of {r.method.size} ({n['march']} marched, {len(r.failures)} failed) | "
            f"{t:.1f} s (the analysis) | {'; '.join(errs) or '-'} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    rows = ["| case | points by harmonic balance | time | error vs rtol-1e-10 marching (modulus, phase) |",
            "|---|---|---|---|"]
    bus = bus_without_inertance()
    n = 12 if args.quick else 60
    for kind, band, a in (("transmissibility", (0.5, 7.0), 1.5e-3), ("stiffness", (0.1, 25.0), 5e-3)):
        f = np.geomspace(*band, n)
        v = bus.variants()[0]
        rows.append(hb_row(f"1. bus, pipe without inertance, {kind}, {n} points", [v.without_mass() if kind ==
                           "stiffness" else v], f, a, "stiffness" if kind == "stiffness" else "mass"))
        rows.append(analysis_row(f"1. the same, the analysis on every 6th point", bus, f[::6], a, kind, (0, 1)))
    f = np.geomspace(0.1, 25.0, 10 if args.quick else 30)
    rows.append(hb_row("2. nieto2008-rig, Beyond pipes, pipe without inertance, stiffness",
                       [v.without_mass() for v in beyond_without_inertance().variants()], f, 5e-3, "stiffness"))
    qc = air.load_config(EXAMPLES / "quarter_car.toml")
    f = np.geomspace(0.5, 25.0, 8)
    for a in (1.5e-3, 10e-3, 30e-3):
        s = qc.replace(levelling=None)
        if a == 30e-3 and args.quick:
            s = s.replace(pipes=s.pipes[:1])
        rows.append(analysis_row(f"3. quarter car (no valve), {a * 1e3:g} mm road, transmissibility", s, f, a,
                                 "transmissibility", (5,)))
    rows.append(analysis_row("4. quarter car with its levelling valve, 10 mm road", qc, f, 10e-3, "transmissibility"))
    print("\n".join(rows))


if __name__ == "__main__":
    main()
