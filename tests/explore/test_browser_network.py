"""The explorer on a network config in headless Chromium (issue 21, item 4): the three-chamber
spring on the mass rig loads with its chambers and connections as controls, a valve's toggle and a
chamber volume move the stiffness and transmissibility views to what the core's linearization of
that state gives, and the summary's valve-state table follows; nothing is loaded from outside."""

import html
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from airspring.config import load_config
from airspring.explore.app import css_class
from airspring.model.linearize import linearize

from conftest import start_explorer, stop

pytestmark = pytest.mark.acceptance  # long: run by `make acceptance` (and CI), not `make test`

THREE = Path(__file__).resolve().parents[2] / "examples" / "three_chamber_mass.toml"


def _model(name):
    return f"Bokeh.documents[0].get_model_by_name({name!r})"


def _first(page, view):
    """(f, y) of the first curve's first point of a view (the network's)."""
    return page.evaluate(f"() => [{_model('lines:' + view)}.data.xs[0][0], {_model('lines:' + view)}.data.ys[0][0]]")


def _state(page):
    text = html.unescape(page.evaluate(f"() => {_model('summary')}.text"))
    m = re.search(r"<tr data-state='([^']+)' class='this-state'>", text)
    return m.group(1) if m else None


@pytest.fixture(scope="module")
def served():
    base = 8200 + os.getpid() % 300  # clear of the other explorer tests' ports and Chromium's unsafe ones
    proc, url = start_explorer(str(THREE), "--port", str(base))
    yield url
    stop(proc)


def test_a_network_loads_and_its_valves_and_volumes_move_the_views(page, served):
    page.goto(served)
    page.wait_for_selector(".design-ok")
    for key in ("chambers.small.volume", "chambers.large.volume", "connections.valve_small.diameter",
                "connections.valve_large.valve"):
        assert page.locator(f".{css_class(key)} input").count() == 1, key
    assert _state(page) == "valve_small"
    s = load_config(THREE)
    air = s.replace(damper=None)  # the stiffness view is the air spring's (the damper's force apart)
    f0, k0 = _first(page, "stiffness")
    assert k0 == pytest.approx(abs(linearize(air, "stiffness").frequency_response(np.array([f0])).ravel()[0]), rel=1e-6)

    # the large valve's toggle: open -> the state with both volumes, its stiffness and |T|
    page.locator(f".{css_class('toggle.connections.valve_large.valve')} button", has_text="open").click()
    page.wait_for_function(f"() => {_model('lines:stiffness')}.data.ys[0][0] !== {k0!r}")
    assert page.locator(f".{css_class('connections.valve_large.valve')} input").input_value() == "open"
    both = s.replace(network=s.network.with_valve("valve_large", "open"))
    f0, k1 = _first(page, "stiffness")
    assert k1 == pytest.approx(abs(linearize(both.replace(damper=None), "stiffness").frequency_response(np.array([f0])).ravel()[0]), rel=1e-6)
    assert k1 < k0
    page.wait_for_function(f"() => {_model('summary')}.text.includes(\"valve_small+valve_large' class='this-state'\")")
    ft, t1 = _first(page, "transmissibility")
    assert t1 == pytest.approx(abs(linearize(both, "mass").frequency_response(np.array([ft])).ravel()[0]), rel=1e-6)

    # a chamber volume typed in its box: the summary's K of that state is the closed form
    box = page.locator(f".{css_class('chambers.small.volume')} input")
    box.fill("3 L")
    box.press("Enter")
    page.wait_for_function(f"() => {_model('lines:stiffness')}.data.ys[0][0] !== {k1!r}")
    text = html.unescape(page.evaluate(f"() => {_model('summary')}.text"))
    K = float(re.search(r"<tr data-state='valve_small'>.*?<td class='K'>([^<]+)</td>", text).group(1))
    sp, pg = s.spring, s.load.pressure
    closed_form = -pg * sp.area_slope + (pg + s.gas.atmospheric_pressure) * sp.area * sp.volume_slope / (9e-3)
    assert K == pytest.approx(closed_form, rel=1e-5) and math.isfinite(K)
    assert page.outside == []
