"""The explorer in a real headless browser (Debian's chromium through Playwright): the page loads,
a control moves the plotted transition point to what `airspring linear` gives, an invalid value
shows the config reader's message beside its control and keeps the last valid curves, the TOML
download reads back as the shown design, the URL reopens the design, a sweep file opens."""

import html
import json
import subprocess
import sys

import pytest

from airspring.explore.app import css_class
from airspring.explore.design import build, from_suspension
from airspring.config import load_config

from conftest import _env

pytestmark = pytest.mark.acceptance  # long: run by `make acceptance` (and CI), not `make test`

MARKS = "() => Bokeh.documents[0].get_model_by_name('marks:transmissibility').data.x"


def _linear_cli(path):
    out = subprocess.run([sys.executable, "-m", "airspring", "linear", str(path), "--json"], capture_output=True,
                         text=True, env=_env(), check=True)
    return [r["f_transition_hz"] for r in json.loads(out.stdout)["pipes"].values()]


def _set(page, key, text):
    box = page.locator(f".{css_class(key)} input")
    box.fill(text)
    box.press("Enter")


def _text(page, name):
    """The text a Div shows (Bokeh renders it in a shadow root)."""
    return html.unescape(page.evaluate(f"() => Bokeh.documents[0].get_model_by_name({name!r}).text")).strip()


def _load(page, url):
    page.goto(url)
    page.wait_for_selector(".design-ok")


def test_page_loads_with_every_view_and_nothing_from_outside(page, explorer_url):
    _load(page, explorer_url)
    for name in ("transmissibility", "stiffness", "step", "carding", "poles"):
        n = page.evaluate(f"() => Bokeh.documents[0].get_model_by_name('lines:{name}').data.xs.length "
                          f"+ Bokeh.documents[0].get_model_by_name('marks:{name}').data.x.length")
        assert n >= 4, name
    assert "damping ratio" in _text(page, "note:load_range")  # the load range of nieto2008 (80-200 kg)
    assert page.outside == []  # Bokeh's JavaScript comes from the explorer's server, no CDN


def test_control_moves_transition_point_to_what_linear_gives(page, explorer_url, tmp_path):
    _load(page, explorer_url)
    before = page.evaluate(MARKS)
    _set(page, "reservoir.volume", "4 L")
    page.wait_for_function(f"() => ({MARKS})()[0] !== {before[0]!r}")
    shown = page.evaluate(MARKS)
    cfg = tmp_path / "four.toml"
    cfg.write_text(open(_written(tmp_path, "4 L")).read())
    assert shown == pytest.approx(_linear_cli(cfg), rel=1e-12)
    assert "reservoir.volume=4+L" in page.url  # the link carries the design
    # ... and reopens it
    _load(page, page.url)
    assert page.evaluate(MARKS) == pytest.approx(shown, rel=1e-12)
    assert page.locator(f".{css_class('reservoir.volume')} input").input_value() == "4 L"


def _written(tmp_path, volume):
    from airspring.config.toml_writer import suspension_to_toml

    d = from_suspension(load_config("nieto2008"))
    d["reservoir.volume"] = volume
    s, msg, _ = build(d)
    assert msg is None
    p = tmp_path / "design.toml"
    p.write_text(suspension_to_toml(s))
    return p


def test_invalid_value_shows_the_readers_message_and_keeps_the_curves(page, explorer_url):
    _load(page, explorer_url)
    before = page.evaluate(MARKS)
    lines = page.evaluate("() => Bokeh.documents[0].get_model_by_name('lines:transmissibility').data.ys[0]")
    _set(page, "spring.height", "-3 mm")
    page.wait_for_selector(".design-error")
    d = from_suspension(load_config("nieto2008"))
    d["spring.height"] = "-3 mm"
    expected = build(d)[1]
    assert expected.startswith("spring.height")
    assert _text(page, "err:spring.height") == expected
    assert page.evaluate(MARKS) == before
    assert page.evaluate("() => Bokeh.documents[0].get_model_by_name('lines:transmissibility').data.ys[0]") == lines
    _set(page, "spring.height", "130 mm")  # valid again: the message goes
    page.wait_for_selector(".design-ok")
    assert _text(page, "err:spring.height") == ""


def test_toml_download_reads_back_as_the_shown_design(page, explorer_url, tmp_path):
    _load(page, explorer_url)
    _set(page, "pipes.cr1e-8.restriction", "2e-8 m^3/(Pa*s)")
    page.wait_for_function("() => document.querySelector('body') && "
                           "Bokeh.documents[0].get_model_by_name('url').data.q[0].includes('2e-8')")
    with page.expect_download() as dl:
        page.locator(".btn-toml button").click()
    path = tmp_path / "got.toml"
    dl.value.save_as(path)
    d = from_suspension(load_config("nieto2008"))
    d["pipes.cr1e-8.restriction"] = "2e-8 m^3/(Pa*s)"
    assert load_config(path) == build(d)[0]
    with page.expect_download() as dl:
        page.locator(".btn-csv button").click()
    assert open(dl.value.path()).readline().strip() == "view,curve,x,y"
    with page.expect_download() as dl:
        page.locator(".btn-png button").click()
    assert open(dl.value.path(), "rb").read(8) == b"\x89PNG\r\n\x1a\n"


def test_nonlinear_overlay_on_demand(page, explorer_url):
    _load(page, explorer_url)
    page.locator(".btn-overlay button").click()
    page.wait_for_selector(".overlay-done")
    n = page.evaluate("() => Bokeh.documents[0].get_model_by_name('overlay:transmissibility').data.xs.length")
    assert n == 4


def test_sweep_file_opens_and_a_point_loads_as_the_design(page, explorer_url, sweep_file):
    _load(page, explorer_url)
    page.get_by_text("Sweep", exact=True).click()
    page.locator(".sweep-file input").set_input_files(str(sweep_file))
    page.wait_for_selector(".sweep-ok")
    heat = "() => Bokeh.documents[0].get_model_by_name('sweep-heat')"
    assert page.evaluate(f"() => ({heat})().data.x.length") == 6
    assert page.evaluate("() => Bokeh.documents[0].get_model_by_name('sweep-lines').data.xs.length") == 6
    # pick the point of 3 L x 1.1 L, as a click on the heat map does
    idx = page.evaluate(f"() => {{ const d = ({heat})().data; for (let i = 0; i < d.x.length; i++) "
                        f"{{ if (Math.abs(d.x[i] - 3) < 1e-9 && Math.abs(d.y[i] - 1.1) < 1e-9) return i; }} return -1; }}")  # L
    assert idx >= 0
    page.evaluate(f"() => {{ ({heat})().selected.indices = [{idx}]; }}")
    page.wait_for_selector(".sweep-loaded")
    page.get_by_text("Design", exact=True).click()
    assert page.locator(f".{css_class('reservoir.volume')} input").input_value() == "3 L"
    assert page.locator(f".{css_class('spring.volume')} input").input_value() == "1.1 L"
