"""Corners that share one network (issue 21): model.corner_group builds the one suspension of linked
quarter-car corners; on the ports rig each corner's spring is driven through its own states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.errors import InputError
from airspring.model.compiled import CompiledModel, unsupported
from airspring.model.components import Pipe
from airspring.model.core import Model
from airspring.model.corner_group import corner_group, link_groups
from airspring.model.network import Connection

QUARTER = Path(__file__).parents[2] / "examples" / "quarter_car.toml"


def _corner(**load):
    s = air.load_config(QUARTER).with_pipe("cr1e-6")
    if load:
        s = s.replace(load=air.Load(**{"mass": s.load.mass, "pressure": s.load.pressure, **load}))
    return s


def _link(valve="open"):
    return Connection("axle", "FL.spring", "FR.spring", Pipe("axle", law="laminar", diameter=4e-3, length=1.5),
                      valve)


def test_the_group_names_chambers_by_corner_and_keeps_each_corners_elements():
    s = _corner()
    g = corner_group([("FL", s), ("FR", s)], [_link()])
    net = g.network
    assert net.chamber_names == ("FL.spring", "FR.spring", "FL.reservoir", "FR.reservoir")
    assert [c.name for c in net.connections] == ["FL.pipe", "FR.pipe", "axle"]
    assert g.damper == s.damper and net.springs[0].damper == s.damper and net.springs[0].stops == s.stops
    assert g.mass is None and g.wheel is None and g.levelling is None
    m = Model([g], "ports")
    assert m.state_names[:4] == ("FL.spring.d", "FL.spring.w", "FR.spring.d", "FR.spring.w")
    assert m.elements.slots == ["damper", "stops", "FR.spring.damper", "FR.spring.stops"]
    assert m.elements.springs == [0, 0, 1, 1]
    assert unsupported(m) is None
    assert g.static_pressure == pytest.approx(s.static_pressure, rel=1e-15)


def test_link_groups():
    links = [_link(), Connection("rear", "RL.spring", "RR.reservoir", Pipe("rear", law="laminar", diameter=4e-3,
                                                                         length=1.0))]
    assert link_groups(["FL", "FR", "RL", "RR"], links) == [["FL", "FR"], ["RL", "RR"]]
    assert link_groups(["FL", "FR", "RL", "RR"], links[:1]) == [["FL", "FR"], ["RL"], ["RR"]]
    with pytest.raises(InputError, match="link end 'XX.spring'"):
        link_groups(["FL", "FR"], [Connection("x", "FL.spring", "XX.spring", links[0].pipe)])


def test_closed_link_leaves_each_corner_as_alone():
    """The link closed: the group's Jacobian on the ports rig is each corner's own, block by block
    (the state names map one onto the other), and the link's column is zero."""
    s = _corner()
    g = Model([corner_group([("FL", s), ("FR", s)], [_link("closed")])], "ports")
    one = Model([corner_group([("FL", s)])], "ports")
    Jg = g.evaluate(g.equilibrium(), np.zeros(1), jacobian=True)
    J1 = one.evaluate(one.equilibrium(), np.zeros(1), jacobian=True)
    rename = {"FL.spring.d": "FR.spring.d", "FL.spring.w": "FR.spring.w", "m_s": "m_FR.spring",
              "m_FL.reservoir": "m_FR.reservoir", "FL.pipe.mdot": "FR.pipe.mdot"}
    for corner in ("FL", "FR"):
        names = [n if corner == "FL" else rename.get(n, n.replace("FL.", "FR.")) for n in one.state_names]
        idx = [g.layout.index(n) for n in names]
        assert np.allclose(Jg.jacobian[0][np.ix_(idx, idx)], J1.jacobian[0], rtol=1e-12, atol=0)
        assert np.allclose(Jg.rates[0][idx], J1.rates[0], rtol=1e-12, atol=0)


def test_compiled_group_matches_the_core():
    s = _corner()
    m = Model([corner_group([("FL", s), ("FR", s)], [_link()])], "ports")
    cm = CompiledModel(m)
    rng = np.random.default_rng(7)
    u0, sc = m.equilibrium()[0], m.scales()[0]
    for _ in range(3):
        u = u0 + 0.05 * sc * rng.normal(size=u0.size)
        ev = m.evaluate(u[None], np.zeros(1), jacobian=True)
        r, J = cm.evaluate(u, 0.0, 0.0, jacobian=True)
        assert np.allclose(r, ev.rates[0], rtol=1e-12, atol=1e-12 * np.abs(ev.rates[0]).max())
        assert np.allclose(J[:, :m.n], ev.jacobian[0], rtol=1e-12, atol=1e-12 * np.abs(ev.jacobian[0]).max())


def test_linked_corners_must_share_pressure_and_gas():
    s = _corner()
    heavy = _corner(mass=130.0, pressure=1.083e5)
    with pytest.raises(InputError, match=r"linked corners FL and FR have different static pressures \(201325 Pa and 209658\.333 Pa"):
        corner_group([("FL", s), ("FR", heavy)], [_link()])
    hot = s.replace(gas=air.Gas(temperature=320.0))
    with pytest.raises(InputError, match="linked corners FL and FR have different gas"):
        corner_group([("FL", s), ("FR", hot)], [_link()])
    with pytest.raises(InputError, match="corner names must be unique"):
        corner_group([("FL", s), ("FL", s)])
