"""Issue 21 item 4: the design search on a network (``airspring design`` on a network base).

Runs examples/design/three_chamber.toml (the large chamber's volume and the small valve's pipe
diameter, a schedule of the two valves over three cases) and a one-variable target design (the
small chamber for f_n = 1.3 Hz with it open, against the closed form of the static stiffness),
each twice, and prints the search's wall time, the design points evaluated and the answer
(benchmarks/results.md, "Design on networks"):

    python benchmarks/network_design.py
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from airspring.design import design, load_design_spec, parse_design_spec

ROOT = Path(__file__).parents[1]
TARGET = (f'base = "{(ROOT / "examples" / "three_chamber_mass.toml").as_posix()}"\n'
          '[limits]\n"chambers.small.volume" = ["0.5 L", "4 L"]\n'
          '[[cases]]\nname = "comfort"\nnatural_frequency = "1.3 Hz"\n')


def main() -> None:
    for name, load in (("examples/design/three_chamber.toml",
                        lambda: load_design_spec(ROOT / "examples" / "design" / "three_chamber.toml")),
                       ("target f_n = 1.3 Hz (chambers.small.volume)", lambda: parse_design_spec(TARGET, source="target"))):
        spec = load()
        for _ in range(2):
            t = time.perf_counter()
            r = design(spec)
            wall = time.perf_counter() - t
            sched = ", ".join(f"{c.name}: {s}" for c, s in zip(spec.cases, r.schedule))
            print(f"{name}: {r.evaluations} points ({r.grid_points} grid, {r.refinement['nfev']} Nelder-Mead) in "
                  f"{wall:.2f} s; objective {r.objective:.6g}, best fixed {r.best_fixed} {r.fixed[r.best_fixed]:.6g}; "
                  f"{r.values}; {sched}")
        if name.startswith("target"):
            s = spec.base
            sp, pg = s.spring, s.load.pressure
            K_t = s.load.mass * (2 * math.pi * 1.3) ** 2
            v = (pg + s.gas.atmospheric_pressure) * sp.area * sp.volume_slope / (K_t + pg * sp.area_slope) - sp.volume
            print(f"  closed form V_small = {v * 1e3:.6g} L; relative error {r.values['chambers.small.volume'] / v - 1:.2e}")


if __name__ == "__main__":
    main()
