"""The HTML design report (issue 22, item 4) without a browser: the page the command writes of a
hostile config shows its values as text, never markup; every section is there (and says why where
it does not apply); the page asks for nothing outside itself; the three-element equivalent and the
static curves agree with the linear model. The browser test: test_report_browser.py."""

import math
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from airspring.cli import main
from airspring.config import load_config
from airspring.io.glossary import GLOSSARY
from airspring.model.linear import LinearModel
from airspring.model.three_element import three_element
from airspring.analysis.static import static_characteristic
from airspring.report import SECTIONS

ROOT = Path(__file__).resolve().parents[2]
TITLE = "<script>alert('title')</script>"
PIPE = "<img src=x onerror=alert(1)>"
COMMENT = "# </pre><script>alert(2)</script> & <b>bold</b>"
HOSTILE = f'''{COMMENT}
title = "{TITLE}"
[spring]
height = "130 mm"
area = "117.72 cm^2"
area_slope = "-0.1338933806 m^2/m"
volume = "0.8750184091 L"
volume_slope = "117.72 cm^2"
[reservoir]
volume = "2 L"
[pipes."{PIPE}"]
law = "nieto2008"
restriction = "1.30221763e-08 m^3/(Pa*s)"
[load]
mass = "120 kg"
pressure = "1 bar"
'''
#: The page's own tags: nothing else may appear (a tag from the config would be a new one).
OWN_TAGS = {"html", "head", "meta", "title", "style", "body", "header", "h1", "h2", "h3", "p", "nav", "ul", "li", "a",
            "main", "section", "details", "summary", "pre", "table", "thead", "tbody", "tr", "th", "td", "img"}


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.ids = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if "id" in dict(attrs):
            self.ids.append(dict(attrs)["id"])


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    """The report of the hostile config, written by the command (linear model: fast)."""
    d = tmp_path_factory.mktemp("report")
    (d / "hostile.toml").write_text(HOSTILE)
    out = d / "hostile.html"
    assert main(["report", str(d / "hostile.toml"), str(out), "--model", "linear", "--points", "20",
                 "--duration", "2s"]) == 0
    page = out.read_text(encoding="utf-8")
    parsed = _Tags()
    parsed.feed(page)
    return page, parsed


def test_hostile_config_values_are_text_never_markup(hostile):
    page, parsed = hostile
    assert {t for t, _ in parsed.tags} <= OWN_TAGS  # no <script>, no <img> but the figures, no <b>
    assert "<script" not in page.lower() and "<b>" not in page
    for tag, attrs in parsed.tags:
        assert not any(a.startswith("on") for a in attrs), (tag, attrs)  # no event handler anywhere
        if tag == "img":
            assert attrs["src"].startswith("data:image/png;base64,")
    # ... and the config's text and values are all shown, escaped
    assert "&lt;script&gt;alert(&#x27;title&#x27;)&lt;/script&gt;" in page  # the title, as the page's heading
    assert "&lt;img src=x onerror=alert(1)&gt;" in page  # the pipe's name
    assert "# &lt;/pre&gt;&lt;script&gt;alert(2)&lt;/script&gt; &amp; &lt;b&gt;bold&lt;/b&gt;" in page  # as given


def _section(page, key):
    return page.split(f"<section id='{key}'>")[1].split("</section>")[0]


def test_every_section_is_there_and_says_why_where_it_does_not_apply(hostile):
    page, parsed = hostile
    assert parsed.ids == list(SECTIONS)
    assert "not computed: the config has no [wheel]" in _section(page, "quarter_car")
    assert "not computed: the config has no [levelling]" in _section(page, "levelling")
    for key in ("linear", "static", "stiffness", "transmissibility", "step"):
        assert "not computed" not in _section(page, key), key
    assert "3.054" in _section(page, "linear")  # f_n of the identified pipe cr1e-8 (Table 1: 3.054 Hz)    assert sum(1 for t, _ in parsed.tags if t == "img") == 4  # static, stiffness, transmissibility, step
    assert "area_slope" in page and "-0.1338933806 m^2/m" in page  # a resolved value with its unit
    assert "polytropic_index" in page  # ... and a default filled in
    # the linear model's zero-amplitude note is not there (a laminar law); the chambers' thermal one is
    assert "heat exchange" in page


def test_the_page_asks_for_nothing_outside_itself(hostile):
    page, parsed = hostile
    assert "default-src 'none'" in page  # its Content-Security-Policy
    for tag, attrs in parsed.tags:
        for name in ("src", "href"):
            value = attrs.get(name)
            assert value is None or value.startswith(("data:", "#")), (tag, name, value)


def test_three_element_is_eq_24_for_the_closed_form_and_matches_the_limits_otherwise():
    f = np.geomspace(0.01, 100.0, 200)
    for v in load_config("nieto2008").variants():
        lm = LinearModel.from_suspension(v)
        t = three_element(lm)
        assert t.exact and t.K == lm.K and t.K_S == pytest.approx(lm.K_S, rel=1e-14)
        np.testing.assert_allclose(t.stiffness(f), lm.stiffness(f), rtol=1e-12)
        # the largest loss angle of a three-element spring: tan = (theta^2 - 1) / (2 theta) at a / theta
        phase = np.angle(lm.stiffness([t.peak_loss_frequency]))[0]
        assert math.tan(phase) == pytest.approx((lm.theta**2 - 1) / (2 * lm.theta), rel=1e-9)
    bus = LinearModel.from_suspension(load_config(ROOT / "examples" / "bus.toml"))  # the general model
    t = three_element(bus)
    assert not t.exact and t.K == pytest.approx(bus.K, rel=1e-12) and t.K_S == pytest.approx(bus.K_S, rel=1e-12)
    slow = np.array([1e-3, 1e-2])  # slow motion [Hz]: the same damping
    np.testing.assert_allclose(t.stiffness(slow).imag, bus.stiffness(slow).imag, rtol=1e-3)
    closed = three_element(LinearModel.from_suspension(load_config(ROOT / "examples" / "car_closed.toml")))
    assert closed.c_m is None and closed.K_m == 0.0


def test_static_curves_slopes_are_the_linear_models_K_and_K_S():
    s = load_config("nieto2008")
    res = static_characteristic(s)
    slow, closed = res.slopes()
    lm = LinearModel.from_suspension(s.with_pipe("cr1e-8"))
    assert slow == pytest.approx(lm.K, rel=1e-4) and closed == pytest.approx(lm.K_S, rel=1e-4)
    assert res.static_force == pytest.approx(120 * 9.81, rel=1e-9)  # p_g A_s(z0) = M g
    assert res.stroke == pytest.approx((0.090, 0.175))  # the characterized stroke


def test_glossary_names_K_and_K_S_as_the_linear_model_does():
    # they were swapped: K_S "static (low-frequency), K_AS + K_VSR"
    assert "K_AS + K_VS," in GLOSSARY["K_S_n_per_m"].meaning and "high-frequency" in GLOSSARY["K_S_n_per_m"].meaning
    assert "K_AS + K_VSR" in GLOSSARY["K_n_per_m"].meaning and "static" in GLOSSARY["K_n_per_m"].meaning
    assert "sqrt(K_S / K)" in GLOSSARY["theta"].meaning


def test_command_refuses_a_folder_as_its_page_before_computing(tmp_path, capsys):
    assert main(["report", "nieto2008", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("airspring: error:") and str(tmp_path) in err


def test_a_linear_peak_the_amplitude_damps_is_noted_with_both_values():
    """The bus's report showed a dashed air-column peak (4.7e6 N/m at 4.92 Hz) that the 5 mm steady
    state lacks; the page now says so, with both magnitudes, and says nothing where they agree."""
    from types import SimpleNamespace

    from airspring.report.html import linear_peak_notes

    f = np.array([1.0, 4.0, 5.0, 6.0])
    res = SimpleNamespace(frequency=f, pipes=["10 mm <b>"], amplitude=5e-3, model="nonlinear", kind="stiffness",
                          linear=[np.array([1e5, 2e5, 4.7e6, 3e5])], magnitude=[np.array([1e5, 2e5, 1e6, 3e5])])
    (note,) = linear_peak_notes(res)
    assert "4.7e+06 N/m" in note and "5 Hz" in note and "1e+06" in note and "at 5 mm" in note and "4.7 times" in note
    res.magnitude = [np.array([1e5, 2e5, 4.0e6, 3e5])]  # within the ratio: no note
    assert linear_peak_notes(res) == []
