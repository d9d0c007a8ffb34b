"""Identification of unknown parameters from modes (docs/theory.md section 7) and the shipped presets
(:mod:`airspring.fit.identification`).

The paper's rig is identified from Table 1's linear-model modes (f_n = 2.26 Hz, xi = 0.102 for the
largest C_r; 3.054 Hz, 0.075 for the smallest); the presets must hold exactly that result.
"""

from __future__ import annotations

import math
import tomllib
import warnings
from importlib import resources

import numpy as np
import pytest

from airspring.model.components import AirSpring, Load, Pipe, Reservoir
from airspring.errors import InputError
from airspring.fit.identification import Unknown, identify
from airspring.fit.records import ModalRecord
from airspring.model.linear import LinearModel
from airspring.paper.identified import TABLE1, identify_rig, preset_toml
from airspring.model.suspension import Suspension

_FACTORS = {"mm": 1e-3, "L": 1e-3, "cm^2": 1e-4, "m^2/m": 1.0, "m^3/(Pa*s)": 1.0}

# The presets print 10 significant digits: rounding <= 5e-10 relative, so 1e-8 is a safe bound
# that still catches any stale or hand-edited digit beyond the 8th.
PRESET_REL = 1e-8


def _num(text: str) -> float:
    value, unit = text.split(maxsplit=1)
    return float(value) * _FACTORS[unit]


def raw(name: str) -> dict:
    return tomllib.loads(resources.files("airspring.config.presets").joinpath(f"{name}.toml").read_text())


@pytest.fixture(scope="module")
def rig():
    # the search passes through parameter sets whose pole pair has xi <= 0: the fit's mode
    # residual must call them "no such mode" (the penalty), not take the log of a negative ratio
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        return identify_rig()


def test_rig_identification_converges_to_a_unique_solution(rig):
    assert rig.success, rig.report()
    assert rig.unique, rig.report()
    assert rig.n_converged >= 2  # "unique" means something only if several starts converged
    assert np.max(np.abs(rig.residuals)) < 1e-9  # the identification's own success tolerance
    for row, (f, xi) in zip(TABLE1, rig.achieved):
        assert f == pytest.approx(row.model_fn, rel=1e-9)
        assert xi == pytest.approx(row.model_xi, rel=1e-9)


def test_rig_identified_values(rig):
    v = rig.values
    # 0.875 L and -0.134 m^2/m are the values quoted to 3 digits (the spring defaults): half a unit
    # in the last digit is 0.0005 L and 0.0005 m^2/m.
    assert abs(v["spring.volume"] - 0.875e-3) < 0.0005e-3
    assert abs(v["spring.area_slope"] - -0.134) < 0.0005
    # docs/theory.md section 7: the labels' magnitudes cannot reproduce Table 1, so only their order is a
    # fact: the pipe labelled cr1e-5 has the larger C_r.
    assert v["pipes.cr1e-5.restriction"] > v["pipes.cr1e-8.restriction"] > 0


@pytest.mark.parametrize("name", ["nieto2008", "nieto2008-rig"])
def test_presets_hold_the_identification(rig, name):
    data = raw(name)
    v = rig.values
    sp = data["spring"]
    assert _num(sp["volume"]) == pytest.approx(v["spring.volume"], rel=PRESET_REL)
    assert _num(sp["area_slope"]) == pytest.approx(v["spring.area_slope"], rel=PRESET_REL)
    pipes = data["pipes"]
    assert _num(pipes["cr1e-5"]["restriction"]) == pytest.approx(v["pipes.cr1e-5.restriction"], rel=PRESET_REL)
    assert _num(pipes["cr1e-8"]["restriction"]) == pytest.approx(v["pipes.cr1e-8.restriction"], rel=PRESET_REL)
    # kappa = A_s(z0) = M g / p_g = 120 * 9.81 / 1e5 m^2 (docs/theory.md section 7), V_r = 2 L, z0 = 130 mm
    assert _num(sp["volume_slope"]) == pytest.approx(120 * 9.81 / 1e5, rel=1e-12)
    assert _num(data["reservoir"]["volume"]) == pytest.approx(2e-3, rel=1e-12)
    assert _num(sp["height"]) == pytest.approx(0.130, rel=1e-12)


@pytest.mark.parametrize("name, kind", [("nieto2008", "mass"), ("nieto2008-rig", "stiffness")])
def test_presets_are_the_generators_output(rig, name, kind):
    # `python -m airspring.paper` rewrites the files with exactly this text
    text = resources.files("airspring.config.presets").joinpath(f"{name}.toml").read_text()
    assert preset_toml(rig, kind) == text
    # the paper's values are explicit, stroke included
    sp = raw(name)["spring"]
    assert (sp["min_height"], sp["max_height"]) == ("90 mm", "175 mm")
    assert {"height", "area", "area_slope", "volume", "volume_slope"} <= set(sp)


@pytest.mark.parametrize("name", ["nieto2008", "nieto2008-rig"])
def test_preset_middle_pipes_are_log_spaced(name):
    c = {k: _num(p["restriction"]) for k, p in raw(name)["pipes"].items()}
    lo, hi = c["cr1e-8"], c["cr1e-5"]
    assert list(c) == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    assert lo < c["cr1e-7"] < c["cr1e-6"] < hi
    # geometric spacing: each middle pipe is the geometric mean of its neighbours
    assert c["cr1e-7"] == pytest.approx(math.sqrt(lo * c["cr1e-6"]), rel=PRESET_REL)
    assert c["cr1e-6"] == pytest.approx(math.sqrt(c["cr1e-7"] * hi), rel=PRESET_REL)
    assert c["cr1e-7"] == pytest.approx((lo**2 * hi) ** (1 / 3), rel=PRESET_REL)


# --- a synthetic round trip --------------------------------------------------------------------
TRUE = {"spring.volume": 1.2e-3, "spring.area_slope": -0.08,
        "pipes.big.restriction": 4e-7, "pipes.small.restriction": 3e-8}


def _synthetic(**override) -> Suspension:
    t = {**TRUE, **override}
    pg = 1.5e5
    spring = AirSpring(height=0.13, area=120 * 9.81 / pg, area_slope=t["spring.area_slope"],
                       volume=t["spring.volume"])
    pipes = (Pipe("big", restriction=t["pipes.big.restriction"]),
             Pipe("small", restriction=t["pipes.small.restriction"]))
    return Suspension(spring=spring, load=Load(mass=120.0, pressure=pg), reservoir=Reservoir(3e-3),
                      pipes=pipes)


UNKNOWNS = [Unknown("spring.volume", (0.5e-3, 2e-3)),
            Unknown("spring.area_slope", (-0.2, 0.05), positive=False),
            Unknown("pipes.big.restriction", (1e-8, 1e-6)),
            Unknown("pipes.small.restriction", (1e-10, 1e-8))]


def test_round_trip_recovers_known_parameters():
    truth = _synthetic()
    targets = []
    for pipe in ("big", "small"):
        lm = LinearModel.from_suspension(truth.with_pipe(pipe))
        targets.append(ModalRecord(lm.natural_frequency, lm.damping_ratio, pipe=pipe))
    # start from a suspension with wrong values: they must be ignored
    start = _synthetic(**{"spring.volume": 0.7e-3, "spring.area_slope": 0.0,
                          "pipes.big.restriction": 1e-7, "pipes.small.restriction": 1e-7})
    res = identify(start, targets, UNKNOWNS)
    assert res.success and res.unique, res.report()
    # residuals < 1e-9 in (f_n, xi); the Jacobian is well conditioned here, so the parameters are
    # recovered to ~1e-12 (observed); 1e-6 is the required accuracy
    for name, value in TRUE.items():
        assert res.values[name] == pytest.approx(value, rel=1e-6), name
    # the returned suspension carries them
    assert res.suspension.spring.volume == pytest.approx(TRUE["spring.volume"], rel=1e-6)


def test_too_many_unknowns_is_an_error():
    target = [ModalRecord(2.0, 0.1, pipe="big")]
    with pytest.raises(InputError, match="3 unknowns but only 2 equations"):
        identify(_synthetic(), target, UNKNOWNS[:3])
    with pytest.raises(InputError, match="5 unknowns but only 4 equations"):
        identify(_synthetic(), [ModalRecord(2.0, 0.1, pipe="big"), ModalRecord(2.1, 0.1, pipe="small")],
                 UNKNOWNS + [Unknown("reservoir.volume", (1e-3,))])


def test_identification_needs_the_mass_rig():
    with pytest.raises(InputError, match="load.mass"):
        identify(_synthetic().without_mass(), [ModalRecord(2.0, 0.1, pipe="big")], UNKNOWNS[:1])


@pytest.mark.parametrize("f, xi", [(0.0, 0.1), (-1.0, 0.1), (2.0, 0.0), (2.0, 1.0), (2.0, 1.5)])
def test_modal_record_rejects_nonphysical_modes(f, xi):
    with pytest.raises(InputError):
        ModalRecord(f, xi, pipe="big")


def test_unknown_takes_the_parameter_spaces_scale():
    # positive=None: the value itself where the one parameter space says so (a slope may be
    # negative), log coordinates where the physics keeps it positive (a volume)
    truth = _synthetic()
    lm = LinearModel.from_suspension(truth.with_pipe("big"))
    target = [ModalRecord(lm.natural_frequency, lm.damping_ratio, pipe="big")]
    res = identify(_synthetic(**{"spring.area_slope": 0.0}), target, [Unknown("spring.area_slope", (-0.01, 0.01))])
    assert res.success and res.values["spring.area_slope"] == pytest.approx(TRUE["spring.area_slope"], rel=1e-9)
    with pytest.raises(InputError, match="spring.volume: guesses"):
        identify(truth, target, [Unknown("spring.volume", (-1e-3,))])


def test_the_old_identification_module_is_a_deprecated_alias():
    import importlib
    import sys

    for name in [m for m in sys.modules if m.startswith("airspring.identification")]:
        del sys.modules[name]
    with pytest.warns(DeprecationWarning, match="airspring.fit.identify"):
        old = importlib.import_module("airspring.identification.identify")
    assert old.identify is identify
    t = old.ModalTarget("big", 2.0, 0.1)
    assert isinstance(t, ModalRecord) and (t.pipe, t.natural_frequency, t.damping_ratio) == ("big", 2.0, 0.1)
    chars = importlib.import_module("airspring.identification.characterization")
    from airspring.characterization import characterize

    assert chars.characterize is characterize
