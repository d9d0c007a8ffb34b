"""The explorer page's behaviour in headless Chromium (issue 17): on a quarter car every view is
the quarter car's, a one-key link changes one key, tables are added and removed, the TOML
download is refused with its reason while the design is invalid, a law change shows the new
law's keys, and at 1366 x 768 every settings control is on the screen."""

import html
import os
from pathlib import Path

import pytest

from airspring.explore.app import css_class
from airspring.explore.design import from_suspension
from airspring.config import load_config
from airspring.model.linear_quarter_car import QuarterCarLinear

from conftest import start_explorer, stop

pytestmark = pytest.mark.acceptance  # long: run by `make acceptance` (and CI), not `make test`

QUARTER = Path(__file__).resolve().parents[2] / "examples" / "quarter_car.toml"
BUS = Path(__file__).resolve().parents[2] / "examples" / "bus.toml"


def _model(name):
    return f"Bokeh.documents[0].get_model_by_name({name!r})"


def _text(page, name):
    return html.unescape(page.evaluate(f"() => {_model(name)}.text")).strip()


def _set(page, key, text):
    box = page.locator(f".{css_class(key)} input")
    box.fill(text)
    box.press("Enter")


def _load(page, url):
    page.goto(url)
    page.wait_for_selector(".design-ok, .design-error")


@pytest.fixture(scope="module")
def served():
    """The explorer on the quarter car and on the bus (two servers)."""
    # 7100-7499 and 7600-7999: clear of the other explorer tests' ports and of the ports Chromium
    # refuses (ERR_UNSAFE_PORT: 6000, 6566, 6665-6669, 6697...; the old 5950-6049 held 6000)
    base = 7100 + os.getpid() % 400
    procs = [start_explorer(str(QUARTER), "--port", str(base)), start_explorer(str(BUS), "--port", str(base + 500))]
    yield {"quarter": procs[0][1], "bus": procs[1][1]}
    for p, _ in procs:
        stop(p)


def test_quarter_cars_views_are_all_on_the_quarter_car(page, served):
    _load(page, served["quarter"])
    s = load_config(QUARTER)
    q = QuarterCarLinear.from_suspension(s.with_pipe("cr1e-8"))
    summary = _text(page, "summary")
    assert f"{q.body_frequency:.5g}" in summary and f"{q.wheel_frequency:.5g}" in summary
    assert "3.054" not in summary  # the mass rig's f_n is not shown as the quarter car's
    titles = page.evaluate("() => Object.fromEntries(['transmissibility', 'poles', 'load_range', 'step', "
                           "'stiffness', 'carding'].map(n => [n, Bokeh.documents[0].get_model_by_name('fig:' + n)"
                           ".title.text]))")
    for name in ("transmissibility", "poles", "load_range", "step"):
        assert "quarter car" in titles[name], titles[name]
    for name in ("stiffness", "carding"):
        assert "air spring alone" in titles[name], titles[name]
    marks = page.evaluate(f"() => {_model('marks:transmissibility')}.data.label")
    assert sum("wheel hop" in m for m in marks) == 4  # 15.8 Hz is in the default band
    assert page.locator(f".{css_class('set.fmax')} input").input_value() == "30 Hz"
    ys = page.evaluate(f"() => {_model('lines:transmissibility')}.data.ys[0]")
    fs = page.evaluate(f"() => {_model('lines:transmissibility')}.data.xs[0]")
    import numpy as np

    np.testing.assert_allclose(ys, np.abs(q.transmissibility(np.asarray(fs))), rtol=1e-9)


def test_quarter_cars_stops_survive_the_toml_download(page, served, tmp_path):
    _load(page, served["quarter"])
    with page.expect_download() as dl:
        page.locator(".btn-toml button").click()
    path = tmp_path / "got.toml"
    dl.value.save_as(path)
    text = path.read_text()
    for table in ("[stops]", "[damper]", "[wheel]", "[levelling]", "[reservoir]"):
        assert table in text
    assert load_config(path) == load_config(QUARTER)


def test_one_key_link_changes_one_key(page, served):
    _load(page, served["bus"] + "?reservoir.volume=4+L")
    base = from_suspension(load_config(BUS))
    assert page.locator(f".{css_class('reservoir.volume')} input").input_value() == "4 L"
    for key in ("spring.height", "spring.volume", "pipe.diameter", "pipe.length", "load.mass"):
        assert page.locator(f".{css_class(key)} input").input_value() == base[key] != "", key
    assert page.locator(".design-ok").count() == 1


def test_tables_added_and_removed(page, served):
    page.set_default_timeout(180_000)  # the server's first quarter car compiles its rig (tens of s on a busy machine)
    _load(page, served["bus"])
    boxes = page.locator(".tables input[type=checkbox]")
    assert boxes.count() == 5
    boxes.nth(1).check()  # [wheel]
    page.wait_for_selector(f".{css_class('wheel.mass')} input")
    page.wait_for_selector(".design-error")
    assert "wheel.mass is missing" in _text(page, "status")
    _set(page, "wheel.mass", "250 kg")
    _set(page, "wheel.tyre_stiffness", "1800 kN/m")
    page.wait_for_selector(".design-ok")
    assert "quarter car" in page.evaluate(f"() => {_model('fig:transmissibility')}.title.text")
    boxes.nth(0).uncheck()  # [reservoir] + [pipe]: a closed spring
    page.locator(f".{css_class('reservoir.volume')}").wait_for(state="detached")
    page.wait_for_selector(".design-ok")
    assert page.locator(f".{css_class('pipe.diameter')}").count() == 0
    assert "remove=reservoir" in page.url


def test_toml_download_refused_with_its_reason_after_an_invalid_edit(page, served):
    _load(page, served["bus"])
    _set(page, "spring.height", "-3 mm")
    page.wait_for_selector(".design-error")
    assert page.locator(".btn-toml button").is_disabled()
    assert "spring.height" in _text(page, "toml-reason")
    _set(page, "spring.height", "240 mm")
    page.wait_for_selector(".design-ok")
    page.wait_for_function(f"() => !{_model('toml-reason')}.visible")
    assert page.locator(".btn-toml button").is_enabled()


def test_pipe_law_change_shows_the_new_laws_keys(page, served):
    _load(page, served["bus"])
    assert page.locator(f".{css_class('pipe.roughness')} input").count() == 1
    _set(page, "pipe.law", "orifice")
    page.locator(f".{css_class('pipe.roughness')}").wait_for(state="detached")
    assert page.locator(f".{css_class('pipe.inertance')}").count() == 0


def test_every_settings_control_on_a_1366_by_768_screen(browser, served, tmp_path):
    pg = browser.new_page(viewport={"width": 1366, "height": 768})
    pg.set_default_timeout(30_000)
    try:
        _load(pg, served["quarter"])
        pg.screenshot(path=str(tmp_path / "explore-1366.png"))
        for name in ("fmin", "fmax", "points", "amplitude", "base_amplitude", "carding_frequency", "step_size",
                     "step_duration", "mass_low", "mass_high", "overlay_points"):
            box = pg.locator(f".{css_class('set.' + name)} input").bounding_box()
            assert box is not None, name
            assert box["x"] >= 0 and box["x"] + box["width"] <= 1366, (name, box)
            assert box["y"] >= 0 and box["y"] + box["height"] <= 768, (name, box)
    finally:
        pg.close()
