"""What Nieto et al. (2008) publish, and the paper's rig identified from it (MODEL_NOTES 6, 7).

The paper's measured A_s(z), V_s(z) (its Fig. 1) are lost, and its pipe labels "C_r ~ 1e-8 ...
1e-5" cannot reproduce its own Table 1 (MODEL_NOTES 7). What the text fixes: M = 120 kg at
p_g = 1 bar gauge, A_s(z0) from equilibrium, V_r = 2 L, z0 = 130 mm, isothermal, kappa = A_s(z0),
and Table 1's linear-model modes of the two extreme pipes. :func:`identify_rig` solves those four
equations for the four unknowns V_s(z0), lambda and the two pipes' C_r; :func:`preset_toml` writes
the presets ``nieto2008`` (mass rig) and ``nieto2008-rig`` (stiffness rig, 3 bar, no mass) from the
result, with the two middle pipes spaced logarithmically between the identified extremes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.components import AirSpring, Load, Pipe, Reservoir
from ..identification.identify import IdentificationResult, ModalTarget, Unknown, identify
from ..model.suspension import Suspension

__all__ = ["TABLE1", "Table1Row", "PIPE_LABELS", "identify_rig", "preset_toml", "RIG"]


@dataclass(frozen=True)
class Table1Row:
    """A row pair of the paper's Table 1: linear model and experiment for one pipe."""

    label: str  # preset pipe name
    model_fn: float  # [Hz]
    model_xi: float  # [-]
    experiment_fn: float  # [Hz]
    experiment_xi: float  # [-]


#: Table 1 of the paper (largest and smallest C_r).
TABLE1 = (
    Table1Row("cr1e-5", 2.26, 0.102, 2.32, 0.110),
    Table1Row("cr1e-8", 3.054, 0.075, 3.088, 0.085),
)

#: The paper's pipe labels, smallest C_r first.
PIPE_LABELS = ("cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5")

#: What the text fixes about the rigs (SI).
RIG = {
    "height": 0.130,  # z0 [m]
    "min_height": 0.090,  # characterized stroke [m]
    "max_height": 0.175,
    "mass": 120.0,  # sprung mass [kg]
    "mass_rig_pressure": 1e5,  # gauge [Pa]
    "stiffness_rig_pressure": 3e5,  # gauge [Pa]
    "gravity": 9.81,  # [m/s^2]
    "reservoir_volume": 2e-3,  # "21 capacity steel tank" = 2 L [m^3]
    "stiffness_amplitude": 5e-3,  # [m]
    "stiffness_band": (0.1, 25.0),  # [Hz]
    "transmissibility_amplitude": 1.5e-3,  # [m]
    "transmissibility_band": (0.5, 7.0),  # [Hz]
    "steps": (10e-3, 2.5e-3),  # [m]
    "carding_frequencies": (0.1, 1.0, 5.0, 25.0),  # [Hz] (the paper does not give them)
}


def _unidentified_suspension() -> Suspension:
    area = RIG["mass"] * RIG["gravity"] / RIG["mass_rig_pressure"]
    spring = AirSpring(height=RIG["height"], area=area, area_slope=0.0, volume=1e-3,
                       min_height=None, max_height=None)
    pipes = tuple(Pipe(name=r.label, restriction=1e-7) for r in TABLE1)
    return Suspension(spring=spring, load=Load(mass=RIG["mass"], pressure=RIG["mass_rig_pressure"],
                                               gravity=RIG["gravity"]),
                      reservoir=Reservoir(RIG["reservoir_volume"]), pipes=pipes)


def identify_rig() -> IdentificationResult:
    """Identify V_s(z0), lambda and the extreme pipes' C_r from Table 1's linear-model values."""
    targets = [ModalTarget(r.label, r.model_fn, r.model_xi) for r in TABLE1]
    unknowns = [
        Unknown("spring.volume", (0.5e-3, 2e-3)),
        Unknown("spring.area_slope", (-0.2, 0.05), positive=False),
        Unknown("pipes.cr1e-5.restriction", (1e-8, 1e-6)),
        Unknown("pipes.cr1e-8.restriction", (1e-10, 1e-8)),
    ]
    return identify(_unidentified_suspension(), targets, unknowns)


def pipe_restrictions(result: IdentificationResult) -> dict[str, float]:
    """The four preset pipes: the identified extremes and two log-spaced between them [m^3/(Pa s)]."""
    lo = result.values["pipes.cr1e-8.restriction"]
    hi = result.values["pipes.cr1e-5.restriction"]
    c = np.geomspace(lo, hi, 4)
    return dict(zip(PIPE_LABELS, map(float, c)))


def preset_toml(result: IdentificationResult, rig: str) -> str:
    """The TOML text of preset ``nieto2008`` (rig="mass") or ``nieto2008-rig`` (rig="stiffness")."""
    v = result.values
    cr = pipe_restrictions(result)
    area = RIG["mass"] * RIG["gravity"] / RIG["mass_rig_pressure"]
    head = [
        "# Nieto et al. (2008), J. Sound Vib. 313, 290-307: the paper's rig.",
        "# IDENTIFIED, NOT MEASURED. The paper's measured A_s(z), V_s(z) are lost and its C_r labels",
        "# (1e-8 ... 1e-5) cannot reproduce its Table 1 (see MODEL_NOTES 7 and the README). Fixed by the",
        "# text: M = 120 kg at 1 bar gauge (A_s(z0) = M g / p_g), V_r = 2 L, z0 = 130 mm, isothermal,",
        "# volume_slope = A_s(z0). Identified by airspring.paper.identify_rig() so that the linear model",
        "# gives Table 1: f_n = 2.26 Hz, xi = 0.102 (pipe cr1e-5) and f_n = 3.054 Hz, xi = 0.075 (cr1e-8):",
        "# spring.volume, spring.area_slope and the restriction of those two pipes. cr1e-7 and cr1e-6",
        "# are NOT from the paper: log-spaced between the two identified pipes, for its four-pipe figures.",
        "# Pipe names are the paper's labels, not their C_r values. Regenerate: python -m airspring.paper",
    ]
    if rig == "mass":
        head.insert(0, "# preset nieto2008: mass rig (Fig. 7b), 120 kg at 1 bar gauge.")
    else:
        head.insert(0, "# preset nieto2008-rig: stiffness rig (Fig. 7a), no mass, 3 bar gauge.")
    lines = head + ["", 'title = "Nieto et al. (2008) ' + ("mass rig" if rig == "mass" else "stiffness rig") + '"', "",
                    "[spring]",
                    f'height = "{RIG["height"] * 1e3:g} mm"']
    if rig == "stiffness":
        lines.append(f'area = "{area * 1e4:.10g} cm^2"              # A_s(z0) from 120 kg at 1 bar')
    lines += [
        f'area_slope = "{v["spring.area_slope"]:.10g} m^2/m"   # identified',
        f'volume = "{v["spring.volume"] * 1e3:.10g} L"             # identified',
        f'volume_slope = "{area * 1e4:.10g} cm^2"      # = A_s(z0)',
        f'min_height = "{RIG["min_height"] * 1e3:g} mm"',
        f'max_height = "{RIG["max_height"] * 1e3:g} mm"',
        "",
        "[reservoir]",
        f'volume = "{RIG["reservoir_volume"] * 1e3:g} L"',
        "",
    ]
    for label in PIPE_LABELS:
        note = "identified" if label in ("cr1e-8", "cr1e-5") else "log-spaced between the identified pipes"
        lines += [f"[pipes.{label}]", f'restriction = "{cr[label]:.10g} m^3/(Pa*s)"   # {note}', ""]
    lines += ["[gas]", 'temperature = "20 degC"', "gamma = 1.4", "polytropic_index = 1.0", "",
              "[load]"]
    if rig == "mass":
        lines += [f'mass = "{RIG["mass"]:g} kg"', f'pressure = "{RIG["mass_rig_pressure"] / 1e5:g} bar"']
    else:
        lines += [f'pressure = "{RIG["stiffness_rig_pressure"] / 1e5:g} bar"']
    lines += [f'gravity = "{RIG["gravity"]:g} m/s^2"', ""]
    return "\n".join(lines)


def main() -> None:  # pragma: no cover - maintenance script
    """Re-identify and rewrite the two preset files."""
    from importlib import resources

    res = identify_rig()
    print(res.report())
    if not res.success:
        raise SystemExit("identification failed; presets not written")
    base = resources.files("airspring.io.presets")
    from ..io.files import atomic_write

    for name, rig in (("nieto2008", "mass"), ("nieto2008-rig", "stiffness")):
        with atomic_write(str(base.joinpath(f"{name}.toml"))) as fh:
            fh.write(preset_toml(res, rig))
        print(f"wrote {name}.toml")


if __name__ == "__main__":  # pragma: no cover
    main()
