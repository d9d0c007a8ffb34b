"""Labelled synthetic records for `airspring fit`, from airspring's own models at known
parameters (the presets nieto2008-rig and nieto2008), with seeded noise.

Run from the repository root: python examples/identification/make_records.py
The true values are those of the presets; the commands are in README.md beside this script.
"""

from pathlib import Path

import numpy as np

from airspring.config import load_config
from airspring.model.linear import LinearModel
from airspring.solvers.simulate import simulate_batch
from airspring.solvers.steady import steady_states
from airspring.signals.excitation import Step

HERE = Path(__file__).parent
rng = np.random.default_rng(2008)
rig = load_config("nieto2008-rig").with_pipe("cr1e-7").without_mass()
mass = load_config("nieto2008").with_pipe("cr1e-7")


def noisy(k, mag=0.01, phase_deg=0.5):
    n = k.size
    return k * np.exp(mag * rng.standard_normal(n)) * np.exp(1j * np.radians(phase_deg) * rng.standard_normal(n))


def write_freq(name, f, k, header, comment):
    rows = "\n".join(f"cr1e-7,{a:.6g},{abs(b):.8g},{np.degrees(np.angle(b)):.6g}" for a, b in zip(f, k))
    (HERE / name).write_text(f"# {comment}\npipe,frequency_hz,{header},phase_deg\n{rows}\n")


# 1. a dynamic-stiffness sweep of the stiffness rig (linear model; 1 % magnitude, 0.5 deg phase noise)
f = np.geomspace(0.1, 25.0, 25)
write_freq("stiffness.csv", f, noisy(LinearModel.from_suspension(rig).stiffness(f)), "magnitude_n_per_m",
           "synthetic: nieto2008-rig, pipe cr1e-7, linear model, seed 2008")
# 2. the same rig well below the transition only: V_s and V_r enter as their sum
f = np.geomspace(0.01, 0.1, 12)
write_freq("stiffness_low.csv", f, noisy(LinearModel.from_suspension(rig).stiffness(f)), "magnitude_n_per_m",
           "synthetic: nieto2008-rig, pipe cr1e-7, 0.01-0.1 Hz only, seed 2008")
# 3. a stepped sine on the stiffness rig (nonlinear steady state, 5 mm; 4 periods per dwell, noise)
dwell = np.array([0.5, 1.0, 2.0, 4.0, 8.0, 16.0])
batch = steady_states([rig], dwell, 5e-3, rig="stiffness")
S = batch.height.shape[-1]
lines = ["# synthetic: nieto2008-rig, pipe cr1e-7, nonlinear steady state, 5 mm, 0.02 mm and 2 N noise, seed 2008",
         "time [s],frequency [Hz],displacement [mm],force [N]"]
t0 = 0.0
z0 = rig.spring.height
for j, fv in enumerate(dwell):
    z = np.tile(batch.height[0, j] - z0, 4)
    F = np.tile(batch.force[0, j], 4)
    t = t0 + np.arange(4 * S) / (S * fv)
    z = z + 2e-5 * rng.standard_normal(z.size)
    F = F + 2.0 * rng.standard_normal(F.size)
    lines += [f"{a:.9g},{fv:g},{b * 1e3:.7g},{c:.7g}" for a, b, c in zip(t, z, F)]
    t0 = t[-1] + 1.0 / (S * fv)
(HERE / "stiffness_series.csv").write_text("\n".join(lines) + "\n")
# 4. a 10 mm base step of the mass rig (time marching; 0.02 mm noise)
t = np.linspace(0.0, 3.0, 601)
res = simulate_batch([mass], Step(10e-3), 3.0, t_eval=t)[0]
x = res.x + 2e-5 * rng.standard_normal(t.size)
(HERE / "step.csv").write_text("# synthetic: nieto2008, pipe cr1e-7, nonlinear, 10 mm step, 0.02 mm noise, seed 2008\n"
                               "# size = 10 mm\ntime_s,x_m\n" + "\n".join(f"{a:.6g},{b:.9g}" for a, b in zip(t, x)) + "\n")
print("wrote", ", ".join(p.name for p in sorted(HERE.glob("*.csv"))))
