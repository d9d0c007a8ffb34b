"""Linked corners on the linear vehicle (issue 21): the left and right springs of each axle share
their air through a link (model.vehicle_units: the group's network on the ports rig).

Closed forms (as tests/model/test_linked_springs.py's for examples/linked_pair.toml, eqs. 25-29
of Nieto et al. 2008, :func:`airspring.model.closed_forms.stiffness_terms`):

- the links closed: the car is the unlinked car (every response, every mode) to 1e-9;
- open, quasi-static (s -> 0, the chamber law polytropic with n = 1: isothermal): in heave both
  springs of an axle compress together, the link passes no air, each corner keeps its own static
  stiffness (its spring and reservoir: ``K``); in roll the air one spring gives the other takes,
  the pressure stays and each spring's stiffness is its area term only, ``K_AS = -p_g lambda``;
- the roll mode of closed corners with a wide link: the rigid-body two-mass formula with
  ``K_AS`` in place of the closed spring's ``K_S`` (the link's relaxation is far faster than roll).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from airspring.config.reader import load_config
from airspring.config.vehicle_config import load_vehicle
from airspring.errors import ConfigError, InputError
from airspring.model.closed_forms import stiffness_terms
from airspring.model.components import Pipe
from airspring.model.network import Connection
from airspring.model.vehicle_linear import Body, Corner, Vehicle, VehicleLinear, corner_spring_linear

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
F = np.geomspace(0.05, 80.0, 60)
A_HALF, T_HALF = 1.3, 0.75


@pytest.fixture(scope="module")
def corner():
    return load_config(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-6")


def _closed(s):
    w = dataclasses.replace(s.wheel, tyre_damping=0.0)
    return s.replace(reservoir=None, pipes=(), levelling=None, damper=None, stops=None, wheel=w)


def _links(valve="open", law="pipe", diameter=6e-3, length=1.5):
    def one(name, a, b):
        return Connection(name, f"{a}.spring", f"{b}.spring", Pipe(name, diameter=diameter, length=length, law=law),
                          valve)
    return (one("front", "FL", "FR"), one("rear", "RL", "RR"))


def full_car(s, links=(), inertias=(700.0, 250.0)):
    cs = [Corner(n, x, y, s, "left" if y > 0 else "right")
          for n, x, y in (("FL", A_HALF, T_HALF), ("FR", A_HALF, -T_HALF), ("RL", -A_HALF, T_HALF),
                          ("RR", -A_HALF, -T_HALF))]
    return Vehicle("full_car", Body(4 * s.mass, *inertias), tuple(cs), links=tuple(links))


def _dc(unit):
    """The unit's static force per deflection [N/m], F = K e (s -> 0)."""
    return unit.D0 - unit.C @ np.linalg.solve(unit.A, unit.Bd)


def _terms(s):
    sp = s.spring
    V_r = s.reservoir.volume if s.reservoir is not None else 0.0
    return stiffness_terms(s.gauge_pressure, s.static_pressure, sp.area, sp.area_slope, sp.volume, sp.volume_slope,
                           V_r, 0.0)


@pytest.mark.parametrize("law,friction", [("pipe", False), ("laminar", False), ("pipe", True)])
def test_closed_links_give_the_unlinked_car(corner, law, friction):
    if friction:  # Berg's friction at its tangent, on every corner's spring (a further spring's in a group)
        from airspring.model.vehicle import ForceElement

        corner = corner.replace(forces=(ForceElement("friction", "berg", {"max_force": 60.0, "half_displacement": 1e-3,
                                                                          "viscous_damping": 200.0}),))
    free = VehicleLinear.from_vehicle(full_car(corner))
    shut = VehicleLinear.from_vehicle(full_car(corner, _links("closed", law)))
    assert [len(u.corners) for u in shut.springs] == [2, 2]
    h0, h1 = free.frequency_response(F), shut.frequency_response(F)
    scale = np.max(np.abs(h0), axis=0, keepdims=True) + 1e-300
    assert np.max(np.abs(h1 - h0) / scale) < 1e-9
    p1 = shut.poles()
    for p in free.poles():  # every mode of the unlinked car (a closed link may add its own air column's)
        assert np.min(np.abs(p1 - p)) <= 1e-9 * abs(p)
    for a, b in zip(free.modes()[:7], shut.modes()[:7]):
        assert a.name == b.name and a.frequency == pytest.approx(b.frequency, rel=1e-9)


def test_open_link_heave_unchanged_roll_the_shared_volume_closed_form(corner):
    lin = VehicleLinear.from_vehicle(full_car(corner, _links()))
    t = _terms(corner)
    k_alone = corner_spring_linear([corner])[0].dc_gain().real
    assert k_alone == pytest.approx(t["K"], rel=1e-9)
    for unit in lin.springs:
        K = _dc(unit)
        heave, roll = K @ [1.0, 1.0], K @ [1.0, -1.0]
        assert np.allclose(-heave, k_alone, rtol=1e-9, atol=0)  # no flow in heave
        assert np.allclose(-roll * [1, -1], t["K_AS"], rtol=1e-9, atol=0)  # the pressure stays in roll


def test_roll_frequency_drops_to_the_shared_volume_formula(corner):
    s = _closed(corner)
    t = _terms(s)
    kt, mw, Ix = s.wheel.tyre_stiffness, s.wheel.mass, 250.0

    def two_mass(k):
        sx2 = 4 * T_HALF ** 2
        I, K, m, Kt = Ix, k * sx2, mw * sx2, kt * sx2
        w2 = np.roots([I * m, -(I * (K + Kt) + m * K), K * Kt]).real
        return np.sort(np.sqrt(w2))[0] / (2 * math.pi)

    closed = VehicleLinear.from_vehicle(full_car(s, _links("closed", "laminar")))
    roll_closed = next(m for m in closed.modes() if m.name == "roll").frequency
    assert roll_closed == pytest.approx(two_mass(t["K_S"]), rel=1e-9)
    wide = VehicleLinear.from_vehicle(full_car(s, _links("open", "laminar", diameter=20e-3, length=0.5)))
    roll = next(m for m in wide.modes() if m.name == "roll")
    assert roll.frequency == pytest.approx(two_mass(t["K_AS"]), rel=1e-6)
    assert roll.frequency < 0.8 * roll_closed
    heave = next(m for m in wide.modes() if m.name == "heave").frequency
    assert heave == pytest.approx(next(m for m in closed.modes() if m.name == "heave").frequency, rel=1e-9)
    assert any(m.name.startswith("pneumatic FL+FR") for m in wide.modes())


def test_the_linked_example(corner):
    v, _ = load_vehicle(EXAMPLES / "full_car_linked.toml")
    assert [k.name for k in v.links] == ["front", "rear"]
    assert (v.links[0].source, v.links[0].target) == ("FL.spring", "FR.spring")
    lin = VehicleLinear.from_vehicle(v)
    base = VehicleLinear.from_vehicle(load_vehicle(EXAMPLES / "full_car.toml")[0])
    f = {m.name: m.frequency for m in lin.modes()}
    f0 = {m.name: m.frequency for m in base.modes()}
    assert f["heave"] == pytest.approx(f0["heave"], rel=1e-9) and f["pitch"] == pytest.approx(f0["pitch"], rel=1e-9)
    assert f["roll"] < 0.7 * f0["roll"]


def test_link_errors(corner, tmp_path):
    sp = dataclasses.replace(corner.spring, area=1.05 * corner.spring.area)
    heavy = corner.replace(spring=sp, load=dataclasses.replace(corner.load, pressure=corner.load.pressure / 1.05))
    cs = [Corner("FL", A_HALF, T_HALF, corner, "left"), Corner("FR", A_HALF, -T_HALF, heavy, "right"),
          Corner("RL", -A_HALF, T_HALF, corner, "left"), Corner("RR", -A_HALF, -T_HALF, heavy, "right")]
    with pytest.raises(InputError, match="linked corners FL and FR have different static pressures"):
        Vehicle("full_car", Body(4 * corner.mass, 700.0, 250.0), tuple(cs), links=_links()[:1])
    text = (EXAMPLES / "full_car_linked.toml").read_text().replace("quarter_car.toml",
                                                                    str(EXAMPLES / "quarter_car.toml"))
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('to = "FR.spring"', 'to = "XX.spring"'))
    with pytest.raises(InputError, match="link end 'XX.spring'"):
        load_vehicle(bad)
    bad.write_text(text.replace('to = "FR.spring"', 'to = "FR.tank"'))
    with pytest.raises(InputError, match="FR.tank"):
        load_vehicle(bad)
    bad.write_text(text.replace('from = "FL.spring"\n', ''))
    with pytest.raises(ConfigError, match="vehicle.links.front.from is missing"):
        load_vehicle(bad)


def test_half_car_front_rear_link_lowers_pitch_keeps_bounce(corner):
    """Front and rear springs linked (the same corner at both axles, so one pressure): bounce is the
    unlinked car's (both compress together), pitch drops towards the shared-volume stiffness."""
    s = _closed(corner)
    link = Connection("pitch", "F.spring", "R.spring", Pipe("pitch", diameter=20e-3, length=0.5, law="laminar"))

    def half(links=()):
        return Vehicle("half_car", Body(2 * s.mass, 350.0), (Corner("F", A_HALF, 0.0, s), Corner("R", -A_HALF, 0.0, s)),
                       links=links)

    free, linked = VehicleLinear.from_vehicle(half()), VehicleLinear.from_vehicle(half((link,)))
    f0 = {m.name: m.frequency for m in free.modes()}
    f1 = {m.name: m.frequency for m in linked.modes()}
    assert f1["heave"] == pytest.approx(f0["heave"], rel=1e-9)
    t = _terms(s)
    sx2 = 2 * A_HALF ** 2
    I, K, m, Kt = 350.0, t["K_AS"] * sx2, s.wheel.mass * sx2, s.wheel.tyre_stiffness * sx2
    w2 = np.roots([I * m, -(I * (K + Kt) + m * K), K * Kt]).real
    assert f1["pitch"] == pytest.approx(np.sort(np.sqrt(w2))[0] / (2 * math.pi), rel=1e-6)
    assert f1["pitch"] < 0.8 * f0["pitch"]
