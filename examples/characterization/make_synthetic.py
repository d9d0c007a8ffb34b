"""Regenerate the SYNTHETIC characterization tests area_test.csv and volume_test.csv.

SYNTHETIC DATA, NOT MEASUREMENTS. The paper's measured curves (Nieto et al. 2008, Fig. 1) are lost
with its figures; these files only exercise ``airspring.characterization`` with data shaped like
the paper's tests (section 2.1): heights 90-175 mm, gauge pressures 2, 3 and 4 bar.

The made-up spring, z in m, z0 = 0.130 m, p in bar (gauge):

    A(z)    = A0 + LAMBDA (z - z0) + CURVATURE (z - z0)^2             (the effective area at 3 bar)
    V(z)    = V0 + A0 (z - z0) + LAMBDA/2 (z - z0)^2 + CURVATURE/3 (z - z0)^3   (dV/dz = A)
    A(z, p) = A(z) (1 + AREA_PER_BAR (p - 3))        V(z, p) = V(z) (1 + VOLUME_PER_BAR (p - 3))

with A0 = 117.7 cm^2, LAMBDA = -0.134 m^2/m, V0 = 0.875 L (the nieto2008 preset) and a slight
curvature. The area test records the force F = p A(z, p) of a sweep, every 5 mm, at a measured
pressure that scatters about the set value; the volume test the water volume at 10 heights.
Gaussian noise on force, volume and pressure comes from a fixed seed, so the files are the same
on every run:

    python make_synthetic.py            # writes area_test.csv and volume_test.csv next to it
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

Z0 = 0.130  # [m]
A0 = 117.7e-4  # [m^2]
LAMBDA = -0.134  # [m^2/m]
CURVATURE = 0.10  # [m^2/m^2]
V0 = 0.875e-3  # [m^3]
AREA_PER_BAR = 0.005  # relative change of A_s per bar [1/bar]
VOLUME_PER_BAR = 0.003  # relative change of V_s per bar [1/bar]
PRESSURES = (2.0, 3.0, 4.0)  # set gauge pressures [bar]
AREA_HEIGHTS = np.arange(90.0, 175.0 + 1e-9, 5.0)  # [mm]
VOLUME_HEIGHTS = np.array([90.0, 100.0, 110.0, 120.0, 130.0, 140.0, 150.0, 160.0, 170.0, 175.0])  # [mm]
FORCE_NOISE = 5.0  # standard deviation of the load cell [N]
VOLUME_NOISE = 2e-3  # standard deviation of the weighed water [L]
PRESSURE_NOISE = 0.005  # standard deviation of the controlled pressure [bar]
SEED = 20080101

HEADER = ("# SYNTHETIC DATA, NOT MEASUREMENTS: made by make_synthetic.py (seed {seed}) to exercise\n"
          "# airspring.characterization; shaped like the tests of Nieto et al. (2008), section 2.1.\n"
          "# {what}\n")


def area(z, p_bar):
    """Effective area [m^2] of the made-up spring at height z [m] and gauge pressure [bar]."""
    t = z - Z0
    return (A0 + LAMBDA * t + CURVATURE * t**2) * (1 + AREA_PER_BAR * (p_bar - 3.0))


def volume(z, p_bar):
    """Volume [m^3] of the made-up spring at height z [m] and gauge pressure [bar]."""
    t = z - Z0
    return (V0 + A0 * t + LAMBDA / 2 * t**2 + CURVATURE / 3 * t**3) * (1 + VOLUME_PER_BAR * (p_bar - 3.0))


def main(folder: Path = Path(__file__).parent) -> None:
    rng = np.random.default_rng(SEED)
    lines = [HEADER.format(seed=SEED, what="Area test: force at constant gauge pressure, A_s = force / pressure."),
             "height [mm],pressure [bar],force [N]\n"]
    for p in PRESSURES:
        for h in AREA_HEIGHTS:
            pm = p + rng.normal(0.0, PRESSURE_NOISE)
            force = pm * 1e5 * area(h * 1e-3, pm) + rng.normal(0.0, FORCE_NOISE)
            lines.append(f"{h:.1f},{pm:.3f},{force:.1f}\n")
    (folder / "area_test.csv").write_text("".join(lines))

    lines = [HEADER.format(seed=SEED, what="Volume test: water volume at constant gauge pressure."),
             "height [mm],pressure [bar],volume [L]\n"]
    for p in PRESSURES:
        for h in VOLUME_HEIGHTS:
            pm = p + rng.normal(0.0, PRESSURE_NOISE)
            v = volume(h * 1e-3, pm) * 1e3 + rng.normal(0.0, VOLUME_NOISE)
            lines.append(f"{h:.1f},{pm:.3f},{v:.4f}\n")
    (folder / "volume_test.csv").write_text("".join(lines))


if __name__ == "__main__":
    main()
