"""Issue 21: the strategy evaluation on networks (``evaluate_strategy`` / ``airspring strategy`` on a
network config): stiffness switching between the three-chamber spring's four valve states, the
envelope PSD rule against its oracle (TrueEnvelopePSDRule) and every fixed state, on the mass rig
(examples/three_chamber_mass.toml) and on the quarter car (examples/three_chamber_quarter.toml), at
20 m/s for 60 s: the quarter car on an ISO 8608 class C road (seed 0) and both on the two-section
road of ``undulating_road`` (30 s class A with a 20 m, 10 mm swell, then 30 s class C; the mass
rig's ISO road is in benchmarks/stiffness_switching.py). Prints each
evaluation's report and its wall time (benchmarks/results.md, "Network strategy"):

    python benchmarks/network_strategy.py
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import airspring as air
from airspring.analysis.strategy import evaluate_strategy
from airspring.analysis.strategy.stiffness import undulating_road
from airspring.errors import ValidityWarning

EXAMPLES = Path(__file__).parents[1] / "examples"


def main() -> None:
    T = 60.0
    cases = [("three_chamber_quarter.toml", "two sections"), ("three_chamber_quarter.toml", "ISO"),
             ("three_chamber_mass.toml", "two sections")]
    for example, which in cases:
        s = air.load_config(EXAMPLES / example)
        interpolation = "quintic" if s.is_quarter_car else "cubic"
        title, road = (("ISO 8608 class C, seed 0", None) if which == "ISO" else
                       ("class A + 20 m 10 mm swell, then class C",
                        undulating_road(20.0, T, interpolation=interpolation)))
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            res = evaluate_strategy(s, "road", road_class="C", speed=20.0, duration=T, road=road, workers=1,
                                    show_progress=False)
        print(f"\n== {example}: {title}, 20 m/s, {T:g} s (wall {time.perf_counter() - t0:.1f} s)", flush=True)
        print(res.report(), flush=True)


if __name__ == "__main__":
    main()
