"""The explorer page's behaviour, on its Python side (fast; the browser tests drive the same in
Chromium): a quarter car's views are the quarter car's, every table survives controls -> TOML, a
link changes only its keys, the TOML download refuses an invalid design, tables are added and
removed, a law change brings the new law's keys, the load range follows the design's mass and is
computed once, legends sit beside the plots, pins are labelled, sweeps show litres on log axes."""

import base64
import tomllib
from pathlib import Path
from urllib.parse import parse_qs

import numpy as np
import pytest

import airspring as air
from airspring.explore import design as designs
from airspring.explore import views
from airspring.explore.views import VIEWS, Settings, compute_all, default_fmax, mass_range
from airspring.config.toml_writer import suspension_to_toml
from airspring.model.linear_quarter_car import QuarterCarLinear

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
QUARTER = EXAMPLES / "quarter_car.toml"
BUS = EXAMPLES / "bus.toml"


def _explorer(config, arguments=None):
    pytest.importorskip("bokeh")
    from airspring.explore.app import Explorer

    return Explorer(air.load_config(config), arguments)


def _args(query: str) -> dict:
    """A query string as Tornado hands it to the page (blank values kept)."""
    return {k: [x.encode() for x in v] for k, v in parse_qs(query, keep_blank_values=True).items()}


# -- 1. the quarter car's views are the quarter car's ----------------------------------------------
def test_quarter_car_views_are_the_quarter_cars():
    s = air.load_config(QUARTER)
    st = Settings(fmax=default_fmax(s))
    cars = {v.name: QuarterCarLinear.from_suspension(v) for v in s.variants()}
    f_wheel = max(q.wheel_frequency for q in cars.values())
    assert f_wheel == pytest.approx(15.79, abs=0.01)
    assert st.fmax > 1.5 * f_wheel  # the wheel-hop mode is in the default band
    assert default_fmax(air.load_config("nieto2008")) == 10.0
    d = compute_all(s, st)
    for c in d["transmissibility"].curves:  # X/Y of the body from the road, not the mass rig's
        np.testing.assert_allclose(c.y, np.abs(cars[c.label].transmissibility(st.frequencies)), rtol=1e-12)
    assert "quarter car" in d["transmissibility"].title
    wheel_marks = [m for m in d["transmissibility"].marks if "wheel hop" in m.label]
    assert len(wheel_marks) == 4
    poles = sorted((m.x, m.y) for m in d["poles"].marks if m.group == "cr1e-8")
    want = sorted((p.real, p.imag) for p in cars["cr1e-8"].poles())
    np.testing.assert_allclose(poles, want, rtol=1e-12)  # the whole quarter car's poles
    r = d["load_range"]
    masses = np.linspace(0.6 * 120.0, 1.6 * 120.0, 9)
    body = [QuarterCarLinear.from_suspension(s.with_pipe("cr1e-8").at_mass(M)).body_frequency for M in masses]
    np.testing.assert_allclose(r.curves[0].x, masses, rtol=1e-12)
    np.testing.assert_allclose(r.curves[0].y, body, rtol=1e-12)
    assert "quarter car" in r.title and "quarter car" in d["load_band"].title
    assert "quarter car" in d["step"].title
    for name in ("stiffness", "phase", "carding"):  # inherently the spring alone: the title says so
        assert "air spring alone" in VIEWS[name].title


def test_quarter_car_summary_is_the_body_and_wheel_hop_modes():
    from airspring.explore.app import summary_html

    s = air.load_config(QUARTER)
    q = QuarterCarLinear.from_suspension(s.with_pipe("cr1e-8"))
    text = summary_html(s)
    assert f"<td class='f_body'>{q.body_frequency:.5g}</td>" in text  # 2.6929, not the mass rig's 3.054
    assert f"<td class='f_wheel'>{q.wheel_frequency:.5g}</td>" in text
    assert "3.054" not in text and "air spring alone" in text


# -- 2. every table survives controls -> TOML ------------------------------------------------------
@pytest.mark.parametrize("config", sorted(p.name for p in EXAMPLES.glob("*.toml") if "[vehicle]" not in p.read_text())
                         + ["nieto2008"])  # a vehicle config is not a suspension
def test_every_table_survives_controls_to_toml(config):
    path = EXAMPLES / config if config.endswith(".toml") else config
    s = air.load_config(path)
    d = designs.from_suspension(s)
    back, msg, _ = designs.build(d)
    assert msg is None and back == s
    written = tomllib.loads(suspension_to_toml(back))
    original = tomllib.loads(suspension_to_toml(s))
    assert set(written) == set(original)
    if config == "quarter_car.toml":
        assert {"wheel", "damper", "stops", "levelling"} <= set(written)
        assert designs.tables(d) == {"reservoir", "wheel", "damper", "stops", "levelling"}


# -- 3. a link's keys change only those keys -------------------------------------------------------
def test_a_link_with_one_key_changes_only_that_key():
    base = designs.from_suspension(air.load_config("nieto2008"))
    got, msg = designs.apply_link(base, _args("reservoir.volume=4+L"))
    assert msg is None
    assert got == {**base, "reservoir.volume": "4 L"}
    ex = _explorer("nieto2008", _args("reservoir.volume=4+L"))
    assert ex.inputs["reservoir.volume"].value == "4 L"
    assert ex.inputs["spring.height"].value == base["spring.height"] != ""
    assert ex.url.data["q"] == ["reservoir.volume=4+L"]  # the page's own link: what it changed


def test_a_link_round_trips_changes_emptied_keys_laws_and_tables():
    base = designs.from_suspension(air.load_config(BUS))
    d = designs.change(base, "pipe.law", "nieto2008")
    d = designs.change(d, "pipe.restriction", "1e-8 m^3/(Pa*s)")
    d = designs.change(d, "load.gravity", "")
    d = designs.add_table(d, "stops")
    q = designs.to_query(d, base)
    back, msg = designs.apply_link(base, _args(q))
    assert msg is None and back == d
    closed = designs.remove_table(base, "reservoir")
    q = designs.to_query(closed, base)
    assert q == "remove=reservoir"
    back, _ = designs.apply_link(base, _args(q))
    assert back == closed and designs.build(back)[0].reservoir is None
    _, msg = designs.apply_link(base, _args("remove=spring"))
    assert "remove='spring'" in msg and "ignored" in msg


# -- 4. Download TOML after an invalid edit --------------------------------------------------------
def test_toml_download_is_refused_while_the_design_is_invalid_then_gives_the_edit():
    ex = _explorer(BUS)
    button = ex.buttons["btn-toml"]
    assert not button.disabled and not ex.toml_reason.visible
    ex.set_key("spring.height", "-3 mm")
    assert button.disabled and ex.toml_reason.visible
    assert "spring.height" in ex.toml_reason.text and "off until the design is valid" in ex.toml_reason.text
    ex.send_toml()
    assert ex.download.data["name"] == []  # nothing sent: not the starting design silently
    ex.set_key("spring.height", "240 mm")
    assert not button.disabled
    ex.send_toml()
    text = base64.b64decode(ex.download.data["b64"][0]).decode()
    assert tomllib.loads(text)["spring"]["height"] == "240 mm"


# -- 5. tables added and removed -------------------------------------------------------------------
def test_tables_are_added_and_removed_from_the_page():
    ex = _explorer("nieto2008")
    names = list(designs.OPTIONAL_TABLES)
    assert ex.tables.active == [names.index("reservoir")]
    ex.tables.active = [names.index("reservoir"), names.index("wheel")]
    assert "wheel.mass" in ex.inputs and ex.inputs["wheel.mass"].placeholder == "required"
    assert "wheel.mass is missing" in ex.status.text
    ex.set_key("wheel.mass", "20 kg")
    ex.set_key("wheel.tyre_stiffness", "150 kN/m")
    assert "design-ok" in ex.status.text and ex.suspension.is_quarter_car
    ex.tables.active = [names.index("wheel")]  # no reservoir: the closed spring on the wheel
    assert not any(k.startswith(("reservoir.", "pipes.")) for k in ex.inputs)
    assert ex.suspension.reservoir is None and ex.suspension.pipes == ()
    ex.tables.active = [names.index("reservoir"), names.index("stops")]
    assert {"reservoir.volume", "pipe.restriction", "stops.stiffness"} <= set(ex.inputs)
    assert "reservoir.volume is missing" in ex.status.text  # its message, beside a box that can untick it


# -- 6. a law change brings the new law's keys -----------------------------------------------------
def test_a_pipe_law_change_shows_the_new_laws_keys_only():
    ex = _explorer(BUS)
    old = {k for k in ex.inputs if k.startswith("pipe.")}
    assert {"pipe.inertance", "pipe.roughness", "pipe.minor_loss"} <= old
    ex.set_key("pipe.law", "orifice")
    keys = {k for k in ex.inputs if k.startswith("pipe.")}
    from airspring.physics.flow import flow_law

    law = flow_law("orifice")
    assert {f"pipe.{k}" for k in law.parameters} <= keys
    assert not {"pipe.inertance", "pipe.roughness", "pipe.minor_loss"} & keys
    for k, p in law.parameters.items():
        assert ex.inputs[f"pipe.{k}"].placeholder == ("required" if p.default is None else f"default {p.default}")
    assert not any(k.startswith("pipe.inertance") for k in ex.design)
    d = designs.change(designs.from_suspension(air.load_config(BUS)), "pipe.law", "no-such-law")
    assert "pipe.inertance" in d  # an unknown law keeps the keys (its error is shown)


# -- 7. the load range around the design's mass ----------------------------------------------------
def test_load_range_defaults_around_the_designs_own_mass():
    s = air.load_config(BUS)
    assert mass_range(s, Settings()) == pytest.approx((0.6 * 2039.0, 1.6 * 2039.0))
    d = compute_all(s, Settings())
    np.testing.assert_allclose(d["load_range"].curves[0].x[[0, -1]], [0.6 * 2039.0, 1.6 * 2039.0])
    assert mass_range(s, Settings(mass_range=(1500.0, None))) == pytest.approx((1500.0, 1.6 * 2039.0))
    ex = _explorer(BUS)
    assert ex.setting_inputs["mass_low"].value == "" and "load.mass" in ex.setting_inputs["mass_low"].placeholder
    assert "1223 to 3262 kg" in ex.figures["sources"]["load_band"][2].text


# -- 8. plots ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("config", ["nieto2008", QUARTER])
def test_load_range_is_computed_once_per_change(monkeypatch, config):
    import importlib

    load = importlib.import_module("airspring.analysis.load_range")  # the module (the package's attribute is the function)
    from airspring.model import linear_quarter_car as lqc

    calls = []
    real_range, real_at = load.load_range, air.Suspension.at_mass
    monkeypatch.setattr(load, "load_range", lambda *a, **k: calls.append("load_range") or real_range(*a, **k))
    monkeypatch.setattr(air.Suspension, "at_mass", lambda self, *a, **k: calls.append("at_mass") or
                        real_at(self, *a, **k))
    s = air.load_config(config)
    d = compute_all(s, Settings())
    assert d["load_range"].curves and d["load_band"].curves
    if s.is_quarter_car:
        assert calls.count("at_mass") == 9 * len(s.pipes)  # each mass of each pipe once
    else:
        assert calls.count("load_range") == 1
    assert lqc is not None


def test_legends_beside_the_plots_and_pins_labelled():
    ex = _explorer("nieto2008")
    from bokeh.models import Legend

    for name, (fig, src, note) in ex.figures["sources"].items():
        assert not [r for r in fig.center if isinstance(r, Legend)], name  # none over the curves
        assert [r for r in fig.right if isinstance(r, Legend)], name
    legend = ex._legends["transmissibility"][0]
    assert [i.label.value for i in legend.items][:4] == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    ex.set_key("reservoir.volume", "4 L")
    ex.pin()
    ex.set_key("reservoir.volume", "1 L")
    ex.pin()
    labels = [i.label.value for i in legend.items]
    assert "pin 1: reservoir.volume = 4 L" in labels and "pin 2: reservoir.volume = 1 L" in labels
    dashes = ex.figures["sources"]["transmissibility"][1]["pinned"].data["dash"]
    assert len(set(dashes)) == 2  # each pin its own dash


def test_sweep_axes_in_litres_on_a_log_scale(sweep_file):
    from airspring.explore.sweeps import display_axis, open_sweep

    t = open_sweep(sweep_file.read_bytes())
    a = display_axis(t, "reservoir.volume")
    assert (a.unit, a.factor, a.log) == ("L", 1e3, True)
    assert a.label == "reservoir.volume [L] (log scale)"
    ex = _explorer("nieto2008")
    ex.sweep.open(sweep_file.read_bytes(), "small.nc")
    assert ex.sweep.heat.x_scale.__class__.__name__ == "LogScale"
    assert sorted(set(ex.sweep.heat_source.data["x"])) == pytest.approx([1.0, 3.0])
    assert ex.sweep.heat.xaxis[0].axis_label == "reservoir.volume [L] (log scale)"


def test_quarter_car_flags_on_a_pipe_with_a_diameter():
    """The bus on a wheel: the quarter car's pipe flow (its mass flow through the core's signals
    on the quarter rig) is what the spring alone gives for the quarter car's travel."""
    from airspring.explore.views import _mass_flow

    d = designs.add_table(designs.from_suspension(air.load_config(BUS)), "wheel")
    d.update({"wheel.mass": "250 kg", "wheel.tyre_stiffness": "1800 kN/m"})
    s = designs.build(d)[0]
    v = VIEWS["transmissibility"].compute(s, Settings())
    assert "quarter car" in v.title
    f = np.array([0.3, 0.85, 2.0, 8.0])
    q = QuarterCarLinear.from_suspension(s)
    alone = _mass_flow(s.without_mass(), f, 1e-3, "stiffness") * np.abs(q.travel(f))
    np.testing.assert_allclose(_mass_flow(s, f, 1e-3, "quarter"), alone, rtol=0.01)


def test_png_download_titles_are_the_quarter_cars(monkeypatch):
    """The PNG's panels carry each view's own title (a quarter car's, not the mass rig's)."""
    pytest.importorskip("matplotlib")
    from matplotlib.axes import Axes

    from airspring.explore.export import curves_png

    titles = []
    real = Axes.set

    def spy(self, **kw):
        if "title" in kw:
            titles.append(kw["title"])
        return real(self, **kw)

    monkeypatch.setattr(Axes, "set", spy)
    s = air.load_config(QUARTER)
    curves_png(compute_all(s, Settings(fmax=30.0)))
    assert "Transmissibility |X/Y| of the body from the road (quarter car)" in titles
    assert not any("mass rig" in t for t in titles)


def test_summary_says_the_linear_numbers_are_the_zero_amplitude_limit():
    # issue 17: every linear output of a law whose conductance depends on the amplitude says so
    from pathlib import Path

    from airspring.explore.app import summary_html
    from airspring.config import load_config

    bus = load_config(str(Path(__file__).parents[2] / "examples" / "bus.toml"))
    html = summary_html(bus)
    assert "zero-amplitude limit" in html and "'pipe'" in html.replace("&#x27;", "'")
    assert "zero-amplitude limit" not in summary_html(load_config("nieto2008"))  # the paper's laminar law


def test_no_text_of_the_page_is_typeset_as_tex():
    # a design's text can hold "$$...$$": the page's Divs render it as text, never as TeX
    pytest.importorskip("bokeh")
    from bokeh.document import Document
    from bokeh.models import Markup

    from airspring.explore.app import make_document
    from airspring.config import load_config

    doc = Document()
    ex = make_document(doc, load_config("nieto2008"))
    marks = list(ex.layout.select({"type": Markup}))
    assert marks and all(m.disable_math for m in marks)


def test_a_further_springs_element_tables_survive_controls_to_toml(tmp_path):
    """``[chambers.right.damper]`` and ``[chambers.right.friction]`` (a further spring's own force
    elements) went into a chamber called ``right.damper`` through the explorer's controls (its key
    split); they come back as the same suspension."""
    text = (EXAMPLES / "linked_pair.toml").read_text().replace(
        "pattern = -1\n", 'pattern = -1\n[chambers.right.damper]\ncoefficient = "1500 N*s/m"\n'
        '[chambers.right.friction]\nlaw = "berg"\nmax_force = "80 N"\nhalf_displacement = "1 mm"\n')
    p = tmp_path / "pair.toml"
    p.write_text(text)
    s = air.load_config(p)
    d = designs.from_suspension(s)
    assert d["chambers.right.damper.coefficient"]  # the key of the table, not of a chamber "right.damper"
    back, msg, _ = designs.build(d)
    assert msg is None and back == s
