"""The nonlinear record of tests/fit/test_adequacy.py: the bus spring of examples/bus.toml (10 mm x
1.5 m pipe, `pipe` law with turbulent friction and inertance, isothermal) on the stiffness rig,
its periodic steady state at 5 mm (airspring.solvers.steady), 16 frequencies over 0.2-20 Hz, with
1 % magnitude and 0.5 deg phase noise (seed 17). Too slow for a test (minutes on a loaded
machine), so the test reads the file this writes.

Run from the repository root: python tests/fit/data/make_bus_record.py
"""

from pathlib import Path

import numpy as np

from airspring.analysis.frequency import dynamic_stiffness
from airspring.config import load_config

HERE = Path(__file__).parent
ROOT = HERE.parents[2]
rng = np.random.default_rng(17)
bus = load_config(ROOT / "examples" / "bus.toml")
f = np.geomspace(0.2, 20.0, 16)
k = np.ravel(dynamic_stiffness(bus, f, amplitude=5e-3, show_progress=False).response)
k = k * np.exp(0.01 * rng.standard_normal(f.size) + 1j * np.radians(0.5) * rng.standard_normal(f.size))
rows = "\n".join(f"pipe,{a:.6g},{abs(b):.8g},{np.degrees(np.angle(b)):.6g}" for a, b in zip(f, k))
(HERE / "bus_nonlinear_stiffness.csv").write_text(
    "# synthetic: examples/bus.toml on the stiffness rig, nonlinear periodic steady state at 5 mm, 1 % and 0.5 deg "
    "noise, seed 17 (tests/fit/data/make_bus_record.py)\n# amplitude = 5 mm\n"
    f"pipe,frequency_hz,magnitude_n_per_m,phase_deg\n{rows}\n")
print("wrote", HERE / "bus_nonlinear_stiffness.csv")
