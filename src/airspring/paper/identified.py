"""What Nieto et al. (2008) publish, and the paper's rig identified from it (docs/theory.md sections 6, 7).

The paper's measured A_s(z), V_s(z) (its Fig. 1) are lost, and its pipe labels "C_r ~ 1e-8 ...
1e-5" cannot reproduce its own Table 1 (docs/theory.md section 7). What the text fixes: M = 120 kg at
p_g = 1 bar gauge, A_s(z0) from equilibrium, V_r = 2 L, z0 = 130 mm, isothermal, kappa = A_s(z0),
and Table 1's linear-model modes of the two extreme pipes. :func:`identify_rig` solves those four
equations for the four unknowns V_s(z0), lambda and the two pipes' C_r; :func:`preset_toml` writes
the presets ``nieto2008`` (mass rig) and ``nieto2008-rig`` (stiffness rig, 3 bar, no mass) from the
result, with the two middle pipes spaced logarithmically between the identified extremes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..fit.identification import IdentificationResult, Unknown, identify
from ..fit.records import ModalRecord
from ..config.toml_writer import suspension_to_toml
from ..model.components import AirSpring, Load, Pipe, Reservoir
from ..model.rigs import rig_class
from ..model.suspension import Suspension
from ..solvers.simulate import SolverOptions
from ..units import to_si

__all__ = ["TABLE1", "Table1Row", "PIPE_LABELS", "identify_rig", "RIG_UNKNOWNS", "preset_suspension", "preset_toml",
           "RIG"]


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

#: The tolerances of the paper's nonlinear step runs (``reproduce`` and its Beyond section): 100x
#: tighter than the engines' defaults, which costs little on the compiled engine and puts the steps
#: within 7e-11-9e-11 of the motion's range from an rtol-1e-12 Radau reference (3.7e-9-3.9e-9 at
#: the defaults; the code before issue 18 was 2.2e-9-2.7e-9 from it: benchmarks/results.md,
#: "The reproduction's step CSVs").
STEP_OPTIONS = SolverOptions(rtol=1e-10, atol=1e-12)


def _unidentified_suspension() -> Suspension:
    area = RIG["mass"] * RIG["gravity"] / RIG["mass_rig_pressure"]
    spring = AirSpring(height=RIG["height"], area=area, area_slope=0.0, volume=1e-3,
                       min_height=None, max_height=None)
    pipes = tuple(Pipe(name=r.label, restriction=1e-7, law="nieto2008") for r in TABLE1)
    return Suspension(spring=spring, load=Load(mass=RIG["mass"], pressure=RIG["mass_rig_pressure"],
                                               gravity=RIG["gravity"]),
                      reservoir=Reservoir(RIG["reservoir_volume"]), pipes=pipes)


#: The unknowns of :func:`identify_rig` and their starting values (all combinations are tried).
RIG_UNKNOWNS = {"spring.volume": (0.5e-3, 2e-3), "spring.area_slope": (-0.2, 0.05),
                "pipes.cr1e-5.restriction": (1e-8, 1e-6), "pipes.cr1e-8.restriction": (1e-10, 1e-8)}


def identify_rig(thermal: str = "isothermal", guesses: dict | None = None) -> IdentificationResult:
    """Identify V_s(z0), lambda and the extreme pipes' C_r from Table 1's linear-model values.

    Parameters
    ----------
    thermal : str
        The chambers' law (``[gas] thermal``) the identification assumes: the paper's
        ``"isothermal"`` (the presets), or another chamber law, for a spring re-identified under
        it against the same four equations (:mod:`airspring.paper.beyond`).
    guesses : dict or None
        Starting values by unknown (:data:`RIG_UNKNOWNS`' names); None: :data:`RIG_UNKNOWNS`.
    """
    import dataclasses

    targets = [ModalRecord(r.model_fn, r.model_xi, pipe=r.label) for r in TABLE1]
    starts = {**RIG_UNKNOWNS, **(guesses or {})}
    unknowns = [Unknown(name, tuple(g), positive=False if name == "spring.area_slope" else None)
                for name, g in starts.items()]
    susp = _unidentified_suspension()
    if thermal != susp.gas.thermal:
        susp = dataclasses.replace(susp, gas=dataclasses.replace(susp.gas, thermal=thermal))
    return identify(susp, targets, unknowns)


def pipe_restrictions(result: IdentificationResult) -> dict[str, float]:
    """The four preset pipes: the identified extremes and two log-spaced between them [m^3/(Pa s)]."""
    lo = result.values["pipes.cr1e-8.restriction"]
    hi = result.values["pipes.cr1e-5.restriction"]
    c = np.geomspace(lo, hi, 4)
    return dict(zip(PIPE_LABELS, map(float, c)))


def _written(value: float, unit: str, kind: str) -> float:
    """``value`` [SI] as the preset writes it: 10 significant digits in ``unit``, read back
    (``"2 L"`` is the float the reader makes of it, which the writer then writes as ``"2 L"``)."""
    return to_si(f"{value / to_si(f'1 {unit}', kind):.10g} {unit}", kind)


def preset_suspension(result: IdentificationResult, rig: str) -> Suspension:
    """The suspension of preset ``nieto2008`` (rig="mass") or ``nieto2008-rig`` (rig="stiffness"):
    the text's values and the identified ones, to 10 significant digits in readable units."""
    v = result.values
    cr = pipe_restrictions(result)
    mass, gravity = _written(RIG["mass"], "kg", "mass"), _written(RIG["gravity"], "m/s^2", "acceleration")
    mass_pressure = _written(RIG["mass_rig_pressure"], "bar", "pressure")
    area = mass * gravity / mass_pressure  # as the reader derives it on the mass rig
    spring = AirSpring(height=_written(RIG["height"], "mm", "length"), area=area,
                       area_slope=_written(v["spring.area_slope"], "m^2/m", "area_slope"),
                       volume=_written(v["spring.volume"], "L", "volume"), volume_slope=area,
                       min_height=_written(RIG["min_height"], "mm", "length"),
                       max_height=_written(RIG["max_height"], "mm", "length"))
    if rig_class(rig).requires_mass:
        load = Load(mass=mass, pressure=mass_pressure, gravity=gravity)
    else:
        load = Load(pressure=_written(RIG["stiffness_rig_pressure"], "bar", "pressure"), gravity=gravity)
    pipes = tuple(Pipe(name=label, restriction=_written(cr[label], "m^3/(Pa*s)", "restriction"), law="nieto2008")
                  for label in PIPE_LABELS)
    return Suspension(spring=spring, load=load, reservoir=Reservoir(_written(RIG["reservoir_volume"], "L", "volume")),
                      pipes=pipes)


_PRESET_HEAD = """\
Nieto et al. (2008), J. Sound Vib. 313, 290-307: the paper's rig.
IDENTIFIED, NOT MEASURED. The paper's measured A_s(z), V_s(z) are lost and its C_r labels
(1e-8 ... 1e-5) cannot reproduce its Table 1 (see docs/theory.md section 7 and docs/guide/reproduce.md). Fixed by the
text: M = 120 kg at 1 bar gauge (A_s(z0) = M g / p_g), V_r = 2 L, z0 = 130 mm, isothermal,
volume_slope = A_s(z0), the characterized stroke 90-175 mm. Identified by
airspring.paper.identify_rig() so that the linear model gives Table 1: f_n = 2.26 Hz, xi = 0.102
(pipe cr1e-5) and f_n = 3.054 Hz, xi = 0.075 (cr1e-8): spring.volume, spring.area_slope and the
restriction of those two pipes. cr1e-7 and cr1e-6 are NOT from the paper: log-spaced between the
two identified pipes, for its four-pipe figures. Pipe names are the paper's labels, not their C_r
values. Every value is written out: nothing comes from a default but the gas constants.
Regenerate: python -m airspring.paper"""


#: The first comment line and the title of each preset, by its rig.
_PRESET_FIRST = {"mass": ("preset nieto2008: mass rig (Fig. 7b), 120 kg at 1 bar gauge.", "mass rig"),
                 "stiffness": ("preset nieto2008-rig: stiffness rig (Fig. 7a), no mass, 3 bar gauge.", "stiffness rig")}


def preset_toml(result: IdentificationResult, rig: str) -> str:
    """The TOML text of preset ``nieto2008`` (rig="mass") or ``nieto2008-rig`` (rig="stiffness"),
    written by :func:`airspring.config.toml_writer.suspension_to_toml`."""
    first, title = _PRESET_FIRST[rig]
    notes = {"spring.area": "A_s(z0) from 120 kg at 1 bar", "spring.area_slope": "identified",
             "spring.volume": "identified", "spring.volume_slope": "= A_s(z0)",
             "spring.min_height": "the characterized stroke", "spring.max_height": "the characterized stroke"}
    for label in PIPE_LABELS:
        notes[f"pipes.{label}.restriction"] = ("identified" if label in ("cr1e-8", "cr1e-5")
                                               else "log-spaced between the identified pipes")
    return suspension_to_toml(preset_suspension(result, rig), comment=first + "\n" + _PRESET_HEAD,
                              title=f"Nieto et al. (2008) {title}", notes=notes)


def main() -> None:  # pragma: no cover - maintenance script
    """Re-identify and rewrite the two preset files."""
    from importlib import resources

    res = identify_rig()
    print(res.report())
    if not res.success:
        raise SystemExit("identification failed; presets not written")
    base = resources.files("airspring.config.presets")
    from ..io.files import atomic_write

    for name, rig in (("nieto2008", "mass"), ("nieto2008-rig", "stiffness")):
        with atomic_write(str(base.joinpath(f"{name}.toml"))) as fh:
            fh.write(preset_toml(res, rig))
        print(f"wrote {name}.toml")


if __name__ == "__main__":  # pragma: no cover
    main()
