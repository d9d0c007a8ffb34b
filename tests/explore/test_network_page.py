"""The explorer on a network (issue 21, item 4): the page lists the network's keys as controls
with their units, a control's change is the design's (a chamber volume, a proportional valve),
and the design builds back to the suspension."""

from pathlib import Path

import pytest

import airspring as air
from airspring.explore import design as designs

THREE = Path(__file__).resolve().parents[2] / "examples" / "three_chamber.toml"


def test_the_page_lists_the_networks_keys_and_a_change_moves_the_design():
    pytest.importorskip("bokeh")
    from airspring.explore.app import Explorer

    s = air.load_config(THREE)
    ex = Explorer(s)
    for key in ("chambers.small.volume", "chambers.large.volume", "chambers.bellows.area",
                "connections.valve_small.diameter", "connections.valve_small.length",
                "connections.valve_small.minor_loss", "connections.valve_large.valve",
                "connections.valve_large.from", "connections.valve_large.to"):
        assert key in ex.inputs, key
    assert ex.inputs["chambers.small.volume"].title == "volume [m^3]"
    assert ex.inputs["connections.valve_small.diameter"].title == "diameter [m]"
    assert ex.inputs["connections.valve_large.valve"].value == "closed"
    back, msg, _ = designs.build(designs.from_suspension(s))
    assert msg is None and back == s
    ex.set_key("chambers.small.volume", "3 L")
    ex.set_key("connections.valve_large.valve", "0.25")
    assert ex.suspension.parameter("chambers.small.volume") == pytest.approx(3e-3)
    assert ex.suspension.parameter("connections.valve_large.open") == 0.25


def test_a_valves_toggle_switches_the_state_and_the_summary_lists_every_state():
    """The open/closed toggle of a connection's valve writes its box and moves the design; the
    summary's valve-state table gives each state's K = K_AS + n P A kappa / V_open (closed form)
    and marks the design's own; an open factor leaves no button active."""
    pytest.importorskip("bokeh")
    from airspring.explore.app import Explorer

    s = air.load_config(THREE.with_name("three_chamber_mass.toml"))
    ex = Explorer(s)
    tog = ex.toggles["connections.valve_large.valve"]
    assert list(tog.labels) == ["open", "closed"] and tog.active == 1
    assert ex.toggles["connections.valve_small.valve"].active == 0

    def closed_form(open_volume):
        sp, pg = s.spring, s.load.pressure
        return -pg * sp.area_slope + s.gas.polytropic_index * (pg + s.gas.atmospheric_pressure) * sp.area \
            * sp.volume_slope / open_volume

    import re

    def states(text):
        return {m.group(1): (float(m.group(3)), bool(m.group(2)))
                for m in re.finditer(r"<tr data-state='([^']+)'( class='this-state')?><td>[^<]*</td>"
                                     r"<td class='K'>([^<]+)</td>", text)}

    got = states(ex.summary.text)
    assert set(got) == {"closed", "valve_small", "valve_large", "valve_small+valve_large"}
    for name, extra in (("closed", 0.0), ("valve_small", 2e-3), ("valve_large", 5e-3),
                        ("valve_small+valve_large", 7e-3)):
        assert got[name][0] == pytest.approx(closed_form(6e-3 + extra), rel=1e-5), name
    assert [n for n, (_, mine) in got.items() if mine] == ["valve_small"]
    tog.active = 0  # open the large valve: the box says so and the design follows
    assert ex.inputs["connections.valve_large.valve"].value == "open"
    assert ex.suspension.parameter("connections.valve_large.open") == 1.0
    assert [n for n, (_, mine) in states(ex.summary.text).items() if mine] == ["valve_small+valve_large"]
    ex.set_key("connections.valve_large.valve", "0.4")  # a proportional valve: no button
    assert tog.active is None and ex.suspension.parameter("connections.valve_large.open") == 0.4
    ex.set_key("connections.valve_large.valve", "closed")
    assert tog.active == 1


def test_a_linked_pairs_pattern_is_a_control_and_the_valve_table_is_escaped():
    pytest.importorskip("bokeh")
    from airspring.explore.app import Explorer
    from airspring.explore.network import valve_states_html

    s = air.load_config(THREE.with_name("linked_pair.toml"))
    ex = Explorer(s)
    assert float(ex.inputs["chambers.right.pattern"].value) == -1
    sp, pg = s.spring, s.load.pressure
    K_AS = -pg * sp.area_slope
    K_S = K_AS + s.gas.polytropic_index * (pg + s.gas.atmospheric_pressure) * sp.area * sp.volume_slope / sp.volume

    def K(state):
        import re

        m = re.search(rf"<tr data-state='{state}'[^>]*><td>[^<]*</td><td class='K'>([^<]+)</td>", ex.summary.text)
        return float(m.group(1))
    # roll (pattern -1): closed 2 K_S, the link open and slow 2 K_AS (the springs trade air)
    assert K("closed") == pytest.approx(2 * K_S, rel=1e-5) and K("link") == pytest.approx(2 * K_AS, rel=1e-5)
    ex.set_key("chambers.right.pattern", "1")  # heave: the link carries no air, 2 K_S open or closed
    assert ex.suspension.network.springs[0].pattern == 1
    assert K("link") == pytest.approx(2 * K_S, rel=1e-5)
    net = s.network
    link = net.connections[0]
    import dataclasses

    evil = s.replace(network=dataclasses.replace(net, connections=(dataclasses.replace(link, name="<b>x</b>"),)))
    text = valve_states_html(evil)
    assert "<b>x</b>" not in text and "&lt;b&gt;x&lt;/b&gt;" in text
