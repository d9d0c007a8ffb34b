"""The levelling valve in a network (issue 21): into any chamber by name, filling from the network's
supply node and exhausting to its atmosphere; its sensor reading the mean deflection of several
springs (a valve per axle)."""

from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.load_step import level
from airspring.config import load_config, parse_config
from airspring.config.toml_writer import suspension_to_toml
from airspring.errors import InputError
from airspring.model.compiled import CompiledModel
from airspring.model.core import Model

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
LEVELLED = EXAMPLES / "three_chamber_levelled.toml"
LEVELLING = """
[levelling]
fill_conductance = "0.5 dm^3/(s*bar)"
exhaust_conductance = "0.5 dm^3/(s*bar)"
critical_pressure_ratio = 0.3
dead_band = "5 mm"
delay = "0.5 s"
"""


def _with(s, **changes):
    return s.replace(levelling=replace(s.levelling, **changes))


@pytest.mark.filterwarnings("ignore::airspring.errors.ValidityWarning")
def test_levelling_into_a_named_chamber_from_a_supply_node_restores_the_ride_height():
    """examples/three_chamber_levelled.toml: +400 kg on 2039 kg; the valve fills the small volume
    (behind the open valve) from the 10 bar supply node and re-levels the bellows to its dead band,
    the leak shut and open; the air balance (valve counters and the leak's node counter) holds to
    rounding."""
    s = load_config(LEVELLED)
    model = Model([s], "mass", levelling=True)
    assert model.levelling.chamber == s.network.index("small") == 1
    assert model.levelling.p_supply[0] == 10e5 + s.gas.atmospheric_pressure
    for leak in ("closed", "open"):
        v = s.replace(network=s.network.with_valve("leak", leak))
        run = level(v, 400.0, 30.0).runs[0]
        assert run.relevelled and run.relevel_time is not None and run.relevel_time < 10.0
        assert abs(run.height_error[-1]) <= s.levelling.dead_band
        assert run.air_in[-1] > 1e-3 and run.air_out[-1] == 0.0
        assert abs(run.air_balance_error) < 1e-9
        assert "nodes_air_given_kg" in run.to_dict()
        if leak == "open":  # the leak took air: the atmosphere gave < 0
            assert run.node_air[-1] < -1e-5
        else:
            assert run.node_air[-1] == 0.0


def test_levelling_keys_in_a_network_name_what_is_wrong():
    s = load_config(LEVELLED)
    with pytest.raises(InputError, match=r"levelling\.into = 'tiny': no such chamber; chambers: bellows, small, large"):
        s.replace(levelling=replace(s.levelling, into="tiny"))
    with pytest.raises(InputError, match=r"levelling\.into = 'tank': a boundary node"):
        s.replace(levelling=replace(s.levelling, into="tank"))
    with pytest.raises(InputError, match=r"levelling\.supply_pressure = 8 bar and the supply node chambers\.tank"):
        s.replace(levelling=replace(s.levelling, supply_pressure=8e5))
    with pytest.raises(InputError, match=r"levelling\.sensor = \['small'\]: 'small' is no spring chamber; "
                                         r"springs: bellows"):
        s.replace(levelling=replace(s.levelling, sensor=("small",)))
    with pytest.raises(InputError, match=r"levelling\.into = 'large': the chamber is not joined to the spring"):
        level(_with(s, into="large"), 100.0, 5.0, warn=False)
    no_supply = s.replace(network=replace(s.network, nodes=s.network.nodes[1:]), levelling=None)
    with pytest.raises(InputError, match=r"levelling\.supply_pressure is missing"):
        no_supply.replace(levelling=s.levelling)
    assert Model([no_supply.replace(levelling=replace(s.levelling, supply_pressure=9e5))], "mass",
                 levelling=True).levelling.p_supply[0] == 9e5 + s.gas.atmospheric_pressure
    # into "spring": the first spring of a network, as before networks
    assert Model([_with(s, into="spring")], "mass", levelling=True).levelling.chamber == 0


@pytest.mark.parametrize("pattern", [-1.0, 0.5])
def test_a_sensor_on_two_springs_reads_their_mean_deflection(pattern):
    """``sensor = ["left", "right"]`` on the stiffness rig with patterns: the sensed height's rate at
    h = 0 is ``(mean of the patterns) e / tau``; compiled = Python (1e-12); its Jacobian row against
    the input by a central difference."""
    text = (EXAMPLES / "linked_pair.toml").read_text().replace("pattern = -1", f"pattern = {pattern}")
    s = parse_config(tomllib.loads(text + LEVELLING + 'supply_pressure = "8 bar"\nsensor = ["left", "right"]\n'))
    assert s.levelling.sensor == ("left", "right")
    model = Model([s], "stiffness", levelling=True)
    lv = model.levelling
    assert lv.sensors == (0, 1)
    u = model.equilibrium()[0]
    e = 0.004
    ev = model.evaluate(u[None], np.array([e]), jacobian=True)
    tau = s.levelling.delay
    assert ev.rates[0, lv.start] == pytest.approx(0.5 * (1.0 + pattern) * e / tau, rel=1e-12)
    assert ev.input_jacobian[0, lv.start] == pytest.approx(0.5 * (1.0 + pattern) / tau, rel=1e-12)
    one = Model([_with(s, sensor=("right",))], "stiffness", levelling=True)
    assert one.evaluate(u[None], np.array([e])).rates[0, lv.start] == pytest.approx(pattern * e / tau, rel=1e-12)
    cm = CompiledModel(model)
    rng = np.random.default_rng(2)
    for k in range(3):
        uu = u * (1.0 + 0.01 * rng.normal(size=u.size))
        uu[lv.start] = (-8e-3, 0.0, 7e-3)[k]
        ev = model.evaluate(uu[None], np.array([e]), jacobian=True, want_signals=False)
        r, J = cm.evaluate(uu, e, 0.0, jacobian=True)
        assert np.allclose(r, ev.rates[0], rtol=1e-12, atol=1e-14 * np.abs(ev.rates[0]).max())
        ref = np.column_stack([ev.jacobian[0], ev.input_jacobian[0]])
        assert np.allclose(J[:, :-1], ref, rtol=1e-12, atol=1e-13 * np.abs(ref).max())
    written = parse_config(tomllib.loads(suspension_to_toml(s)))
    assert written.levelling.sensor == ("left", "right")
    from airspring.explore import design as designs

    back, msg, _ = designs.build(designs.from_suspension(s))  # the explorer's controls: "left, right"
    assert msg is None and back == s


def test_compiled_levelling_into_a_named_chamber_with_nodes_matches_the_core():
    """The valve into the small volume from the supply node, the leak open to the atmosphere node:
    rates and Jacobian of the compiled assembly against the Python core (1e-12), the fill and the
    exhaust valve open and closed; the air balance with both counters an invariant of the rates."""
    s = load_config(LEVELLED)
    s = s.replace(network=s.network.with_valve("leak", "open"))
    model = Model([s], "mass", levelling=True)
    lv = model.levelling
    cm = CompiledModel(model)
    rng = np.random.default_rng(8)
    c = next(v for v in model.invariants() if v[model.layout.chamber_mass[lv.chamber]] == 1.0)  # the large
    # volume behind its closed valve is a group of its own
    for sensed in (-8e-3, -5.2e-3, 0.0, 5.3e-3, 9e-3):
        u = model.equilibrium()[0] * (1.0 + 0.01 * rng.normal(size=model.n))
        u[lv.start:lv.start + lv.stages] = sensed
        u[lv.air_in], u[lv.air_in + 1], u[model.layout.node_air[1]] = 1e-4, 2e-5, -3e-6
        ev = model.evaluate(u[None], np.array([0.0]), jacobian=True, want_signals=False)
        r, J = cm.evaluate(u, 0.0, 0.0, jacobian=True)
        r_ref, J_ref = ev.rates[0], np.column_stack([ev.jacobian[0], ev.input_jacobian[0]])
        assert np.all(np.abs(r - r_ref) <= 1e-12 * np.abs(r_ref) + 1e-14 * np.abs(r_ref).max())
        row = 1e-13 * np.abs(J_ref).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs(J[:, :-1] - J_ref) <= 1e-12 * np.abs(J_ref) + row)
        assert abs(c @ r_ref) <= 1e-13 * np.abs(r_ref[list(model.layout.chamber_mass)]).max()
    assert c[lv.air_in] == -1.0 and c[lv.air_in + 1] == 1.0 and c[model.layout.node_air[1]] == -1.0
