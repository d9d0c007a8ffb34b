"""Config files and presets: every bad input is a ConfigError naming key, value and what is allowed.

Configs are written to tmp_path and loaded through load_config, as a user would.
"""

from __future__ import annotations

import math
import textwrap
import tomllib

import pytest

from airspring.config import list_presets, load_config, parse_config, preset_text
from airspring.errors import ConfigError, InputError

G = 9.81


def write(tmp_path, text: str, name: str = "susp.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


#: The paper's spring (the values once used as defaults), given explicitly by :func:`paper` to the
#: configs of tests about something else: a config has no default spring.
PAPER_SPRING = {"height": "130 mm", "area_slope": "-0.134 m^2/m", "volume": "0.875 L",
                "min_height": "90 mm", "max_height": "175 mm"}
#: The paper's static load without a mass: 1 bar on 117.7 cm^2.
PAPER_PRESSURE, PAPER_AREA = "1 bar", "117.7 cm^2"


def _insert(lines: list[str], section: str, keys: dict) -> list[str]:
    if not keys:
        return lines
    new = [f'{k} = "{v}"' for k, v in keys.items()]
    if f"[{section}]" in (line.strip() for line in lines):
        i = [line.strip() for line in lines].index(f"[{section}]")
        return lines[:i + 1] + new + lines[i + 1:]
    return lines + [f"[{section}]"] + new


def paper(text: str) -> str:
    """``text`` with every spring and load value it does not give filled in with the paper's:
    the spring of :data:`PAPER_SPRING` and, without a mass, 1 bar on 117.7 cm^2 (with a mass
    alone, 1 bar)."""
    text = textwrap.dedent(text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return text
    spring, load_ = data.get("spring", {}), data.get("load", {})
    if not isinstance(spring, dict) or not isinstance(load_, dict):
        return text
    keys = ("height",) if "characterization" in spring else tuple(PAPER_SPRING)
    add_spring = {k: PAPER_SPRING[k] for k in keys if k not in spring}
    add_load = {}
    has_area = "area" in spring or "characterization" in spring
    if "mass" not in load_:
        if "pressure" not in load_:
            add_load["pressure"] = PAPER_PRESSURE
        if not has_area:
            add_spring["area"] = PAPER_AREA
    elif "pressure" not in load_ and not has_area:
        add_load["pressure"] = PAPER_PRESSURE
    lines = _insert(_insert(text.splitlines(), "spring", add_spring), "load", add_load)
    return "\n".join(lines) + "\n"


def load(tmp_path, text: str, *, fill: bool = True):
    """Load ``text`` as a config file; ``fill``: with the paper's spring and load where it gives none."""
    return load_config(write(tmp_path, paper(text) if fill else text))


def fails(tmp_path, text: str, *, fill: bool = True) -> str:
    with pytest.raises(ConfigError) as info:
        load(tmp_path, text, fill=fill)
    return str(info.value)


PIPE = """
[reservoir]
volume = "2 L"
[pipe]
restriction = "1e-7 m^3/(Pa*s)"
"""


def test_config_error_is_a_value_error():
    assert issubclass(ConfigError, ValueError) and issubclass(ConfigError, InputError)


# --- unknown names --------------------------------------------------------------------------
def test_unknown_key_suggests_the_right_one(tmp_path):
    msg = fails(tmp_path, '[spring]\nhieght = "130 mm"\n')
    assert "spring.hieght" in msg and "did you mean 'height'" in msg
    assert "valid keys" in msg and "min_height" in msg


def test_unknown_key_in_named_pipe(tmp_path):
    msg = fails(tmp_path, '[reservoir]\nvolume = "2 L"\n[pipes.a]\ndiamter = "3 mm"\nlength = "1 m"\n')
    assert "pipes.a.diamter" in msg and "did you mean 'diameter'" in msg


def test_unknown_section(tmp_path):
    msg = fails(tmp_path, '[sprng]\nheight = "130 mm"\n')
    assert "'sprng'" in msg and "did you mean 'spring'" in msg


# --- units ----------------------------------------------------------------------------------
def test_wrong_units(tmp_path):
    msg = fails(tmp_path, PIPE.replace('"2 L"', '"2 kg"'))
    assert "reservoir.volume" in msg and "'2 kg'" in msg and "m^3" in msg


def test_bare_number_for_dimensional_value(tmp_path):
    msg = fails(tmp_path, "[spring]\nvolume = 2\n")
    assert "spring.volume = 2" in msg and "give units" in msg and '"2 L"' in msg and "m^3" in msg


def test_unreadable_quantity(tmp_path):
    msg = fails(tmp_path, '[spring]\nvolume = "two litres"\n')
    # names the key, the value, and what is expected (a volume, e.g. in L or m^3)
    assert "spring.volume" in msg and "two litres" in msg and "volume" in msg.split("two litres")[-1]
    assert "m^3" in msg or '"1 L"' in msg


# --- non-physical values --------------------------------------------------------------------
def test_negative_volume(tmp_path):
    msg = fails(tmp_path, '[spring]\nvolume = "-1 L"\n')
    assert "spring.volume = -0.001 m^3" in msg and "must be > 0" in msg
    msg = fails(tmp_path, PIPE.replace('"2 L"', '"-2 L"'))
    assert "reservoir.volume = -0.002 m^3" in msg and "must be > 0" in msg


@pytest.mark.parametrize("diameter, shown", [("0 mm", "0 m"), ("-3 mm", "-0.003 m")])
def test_nonpositive_pipe_diameter(tmp_path, diameter, shown):
    msg = fails(tmp_path, f'[reservoir]\nvolume = "2 L"\n[pipe]\ndiameter = "{diameter}"\nlength = "1 m"\n')
    assert f"pipe.diameter = {shown}" in msg and "must be > 0" in msg
    msg = fails(tmp_path, f'[reservoir]\nvolume = "2 L"\n[pipes.thin]\ndiameter = "{diameter}"\nlength = "1 m"\n')
    assert f"pipes.thin.diameter = {shown}" in msg


@pytest.mark.parametrize("height, word, limit", [("200 mm", "above", "spring.max_height = 0.175 m"),
                                                 ("80 mm", "below", "spring.min_height = 0.09 m")])
def test_height_outside_stroke(tmp_path, height, word, limit):
    msg = fails(tmp_path, f'[spring]\nheight = "{height}"\n')
    assert "spring.height" in msg and word in msg and limit in msg


def test_height_inside_custom_stroke_accepted(tmp_path):
    s = load(tmp_path, '[spring]\nheight = "200 mm"\nmin_height = "150 mm"\nmax_height = "210 mm"\n')
    assert s.spring.height == pytest.approx(0.2, rel=1e-12)


@pytest.mark.parametrize("gas, shown", [("polytropic_index = 0.9", "0.9: must be in [1, 1.4]"),
                                        ("polytropic_index = 1.5", "1.5: must be in [1, 1.4]"),
                                        # the upper bound is gamma, not a fixed 1.4
                                        ("gamma = 1.3\npolytropic_index = 1.35", "1.35: must be in [1, 1.3]")])
def test_polytropic_index_outside_1_gamma(tmp_path, gas, shown):
    msg = fails(tmp_path, f"[gas]\n{gas}\n")
    assert f"gas.polytropic_index = {shown}" in msg


@pytest.mark.parametrize("n", [1.0, 1.2, 1.4])
def test_polytropic_index_inside_accepted(tmp_path, n):
    assert load(tmp_path, f"[gas]\npolytropic_index = {n}\n").gas.polytropic_index == n


@pytest.mark.parametrize("text, key", [('[spring]\nheight = "nan mm"\n', "spring.height"),
                                       ('[load]\ngravity = "inf m/s^2"\n', "load.gravity"),
                                       ('[gas]\nviscosity = "nan Pa*s"\n', "gas.viscosity")])
def test_non_finite_values(tmp_path, text, key):
    msg = fails(tmp_path, text)
    assert key in msg and "finite" in msg


def test_spring_laws_nonphysical_within_stroke(tmp_path):
    # V_s(90 mm) = 0.1 L - 117.7 cm^2 * 40 mm < 0
    msg = fails(tmp_path, '[spring]\nvolume = "0.1 L"\n')
    assert "spring.min_height = 0.09 m" in msg and "V_s = -0.0003708 m^3" in msg and "> 0" in msg
    assert "physical heights" in msg
    # A_s(175 mm) = 117.7 cm^2 - 0.4 m^2/m * 45 mm < 0
    msg = fails(tmp_path, '[spring]\narea_slope = "-0.4 m^2/m"\n')
    assert "spring.max_height = 0.175 m" in msg and "A_s = -0.00623 m^2" in msg


# --- equilibrium p_g A_s = M g ----------------------------------------------------------------
def _three(area_cm2: float) -> str:
    return f'[load]\nmass = "120 kg"\npressure = "1 bar"\n[spring]\narea = "{area_cm2} cm^2"\n'


def test_mass_pressure_area_disagreeing(tmp_path):
    # 118.43 cm^2 * 1 bar = 1184.3 N vs 120 kg * 9.81 = 1177.2 N: 0.60 % off
    msg = fails(tmp_path, _three(118.43))
    assert "load.mass = '120 kg'" in msg and "load.pressure = '1 bar'" in msg
    assert "spring.area = '118.43 cm^2'" in msg and "0.5%" in msg
    msg = fails(tmp_path, _three(117.01))  # 0.60 % low
    assert "disagree" in msg


@pytest.mark.parametrize("area_cm2", [117.72, 117.7, 118.2, 117.25])  # 0, -0.02, +0.41, -0.40 %
def test_mass_pressure_area_agreeing_within_half_percent(tmp_path, area_cm2):
    s = load(tmp_path, _three(area_cm2))
    assert s.spring.area == pytest.approx(area_cm2 * 1e-4, rel=1e-12)
    assert s.load.pressure == pytest.approx(1e5, rel=1e-12) and s.mass == 120.0


def test_mass_and_pressure_fix_area(tmp_path):
    s = load(tmp_path, '[load]\nmass = "150 kg"\npressure = "2 bar"\n')
    assert s.spring.area == pytest.approx(150 * G / 2e5, rel=1e-12)


def test_mass_and_area_fix_pressure(tmp_path):
    s = load(tmp_path, '[load]\nmass = "150 kg"\n[spring]\narea = "100 cm^2"\n')
    assert s.load.pressure == pytest.approx(150 * G / 1e-2, rel=1e-12)


def test_pressure_and_area_without_mass_is_the_stiffness_rig(tmp_path):
    # The third of the triple, the mass, is deliberately not invented: without load.mass the
    # suspension is the stiffness rig (as the nieto2008-rig preset, which gives area and 3 bar).
    s = load(tmp_path, '[load]\npressure = "2 bar"\n[spring]\narea = "100 cm^2"\n')
    assert s.mass is None
    assert s.load.pressure == pytest.approx(2e5, rel=1e-12)
    assert s.spring.area == pytest.approx(1e-2, rel=1e-12)


def test_mass_alone_is_an_error_naming_pressure_and_area(tmp_path):
    # there is no default pressure: 1 bar was the paper's
    spring = '[spring]\nheight = "130 mm"\nvolume = "0.875 L"\narea_slope = "-0.134 m^2/m"\n'
    msg = fails(tmp_path, spring + '[load]\nmass = "100 kg"\n', fill=False)
    assert "load.mass = '100 kg' alone" in msg and "load.pressure" in msg and "spring.area" in msg
    s = load(tmp_path, spring + '[load]\nmass = "100 kg"\npressure = "1 bar"\n', fill=False)
    assert s.spring.area == pytest.approx(100 * G / 1e5, rel=1e-12)


@pytest.mark.parametrize("text, key", [
    ('[load]\nmass = "120 kg"\npressure = "0 bar"\n', "load.pressure"),
    ('[load]\nmass = "120 kg"\n[spring]\narea = "0 cm^2"\n', "spring.area"),
    ('[load]\nmass = "0 kg"\npressure = "1 bar"\n[spring]\narea = "117.7 cm^2"\n', "load.mass"),
])
def test_zero_load_value_is_a_config_error(tmp_path, text, key):
    msg = fails(tmp_path, text)
    assert key in msg and "must be > 0" in msg


@pytest.mark.parametrize("text, key", [
    ('[load]\nmass = "-120 kg"\npressure = "1 bar"\n', "load.mass"),
    ('[load]\nmass = "120 kg"\npressure = "-1 bar"\n', "load.pressure"),
])
def test_negative_load_value_names_its_key(tmp_path, text, key):
    msg = fails(tmp_path, text)
    assert key in msg and "must be > 0" in msg


# --- pipes and reservoir ------------------------------------------------------------------------
def test_pipe_without_reservoir(tmp_path):
    msg = fails(tmp_path, '[pipe]\nrestriction = "1e-7 m^3/(Pa*s)"\n')
    assert "pipe 'pipe'" in msg and "no reservoir" in msg


def test_reservoir_without_pipe(tmp_path):
    msg = fails(tmp_path, '[reservoir]\nvolume = "2 L"\n')
    assert "reservoir" in msg and "0.002 m^3" in msg and "no pipe" in msg


def test_restriction_with_length(tmp_path):
    msg = fails(tmp_path, PIPE + 'length = "1 m"\n')
    assert "restriction" in msg and "length = 1 m" in msg and "not both" in msg


def test_restriction_with_diameter_accepted(tmp_path):
    # the diameter then only serves the Reynolds and Mach numbers
    s = load(tmp_path, PIPE + 'diameter = "4 mm"\n')
    assert s.restriction == pytest.approx(1e-7, rel=1e-12)
    assert s.pipe.diameter == pytest.approx(4e-3, rel=1e-12)


def test_pipe_needs_diameter_and_length(tmp_path):
    msg = fails(tmp_path, '[reservoir]\nvolume = "2 L"\n[pipe]\ndiameter = "3 mm"\n')
    assert "needs diameter and length, or restriction" in msg


def test_pipe_and_pipes_together(tmp_path):
    msg = fails(tmp_path, PIPE + '[pipes.a]\nrestriction = "1e-8 m^3/(Pa*s)"\n')
    assert "[pipe]" in msg and "not both" in msg


def test_named_pipes_keep_file_order(tmp_path):
    s = load(tmp_path, """
        [reservoir]
        volume = "2 L"
        [pipes.zeta]
        restriction = "3e-8 m^3/(Pa*s)"
        [pipes.alpha]
        restriction = "1e-7 m^3/(Pa*s)"
        [pipes.mid]
        diameter = "4 mm"
        length = "1 m"
    """)
    assert [p.name for p in s.pipes] == ["zeta", "alpha", "mid"]
    assert s.with_pipe("zeta").restriction == pytest.approx(3e-8, rel=1e-12)
    assert s.with_pipe("alpha").restriction == pytest.approx(1e-7, rel=1e-12)


# --- sources ------------------------------------------------------------------------------------
def test_nonexistent_path(tmp_path):
    path = tmp_path / "nope.toml"
    with pytest.raises(ConfigError, match="no such file") as info:
        load_config(path)
    assert str(path) in str(info.value)


def test_nonexistent_preset():
    with pytest.raises(ConfigError, match="no such file or preset") as info:
        load_config("nieto2009")
    assert "'nieto2009'" in str(info.value) and "nieto2008" in str(info.value)
    with pytest.raises(ConfigError, match="does not exist"):
        preset_text("nieto2009")


def test_invalid_toml(tmp_path):
    path = write(tmp_path, '[spring\nheight = "130 mm"\n')
    with pytest.raises(ConfigError, match="not valid TOML") as info:
        load_config(path)
    assert str(path) in str(info.value)


# --- defaults and conversions -------------------------------------------------------------------
def test_defaults_as_in_schema(tmp_path):
    s = load(tmp_path, "")
    gas, sp, ld = s.gas, s.spring, s.load
    assert gas.temperature == pytest.approx(293.15, rel=1e-12)  # "20 degC"
    assert gas.gamma == 1.4 and gas.polytropic_index == 1.0
    assert gas.gas_constant == pytest.approx(287.05, rel=1e-12)
    assert gas.atmospheric_pressure == pytest.approx(101325.0, rel=1e-12)
    assert gas.viscosity is None
    # Sutherland at 20 C (docs/theory.md section 4): 1.81e-5 Pa s to the 3 digits quoted there
    assert gas.mu == pytest.approx(1.458e-6 * 293.15**1.5 / (293.15 + 110.4), rel=1e-12)
    assert gas.mu == pytest.approx(1.81e-5, abs=0.005e-5)
    assert ld.pressure == pytest.approx(1e5, rel=1e-12) and ld.gravity == pytest.approx(9.81, rel=1e-12)
    assert ld.mass is None
    assert sp.height == pytest.approx(0.130, rel=1e-12)
    assert sp.area == pytest.approx(117.7e-4, rel=1e-12)
    assert sp.area_slope == pytest.approx(-0.134, rel=1e-12)
    assert sp.volume == pytest.approx(0.875e-3, rel=1e-12)
    assert sp.volume_slope == sp.area  # kappa = A_s(z0) by default (docs/theory.md section 7)
    assert sp.min_height == pytest.approx(0.090, rel=1e-12)
    assert sp.max_height == pytest.approx(0.175, rel=1e-12)
    assert s.is_closed and s.pipes == ()


def test_quantities_convert(tmp_path):
    s = load(tmp_path, """
        [reservoir]
        volume = "2 L"
        [pipes.poiseuille]
        diameter = "5mm"
        length = "1.5 m"
        [pipes.given]
        restriction = "1.4e-7 m^3/(Pa*s)"
        [gas]
        temperature = "20 degC"
        [load]
        pressure = "3 bar"
    """)
    assert s.reservoir.volume == pytest.approx(2e-3, rel=1e-12)
    assert s.gas.temperature == pytest.approx(293.15, rel=1e-12)
    assert s.load.pressure == pytest.approx(3e5, rel=1e-12)
    assert s.pipes[0].diameter == pytest.approx(5e-3, rel=1e-12)
    assert s.pipes[0].length == pytest.approx(1.5, rel=1e-12)
    mu = 1.458e-6 * 293.15**1.5 / (293.15 + 110.4)
    # eq. (14): C_r = pi D^4 / (128 mu l)
    assert s.with_pipe("poiseuille").restriction == pytest.approx(math.pi * 5e-3**4 / (128 * mu * 1.5), rel=1e-12)
    assert s.with_pipe("given").restriction == pytest.approx(1.4e-7, rel=1e-12)


def test_other_unit_systems(tmp_path):
    s = load(tmp_path, '[spring]\nheight = "5.1 inch"\n[gas]\ntemperature = "68 degF"\n'
                       '[load]\npressure = "14.5 psi"\n')
    assert s.spring.height == pytest.approx(5.1 * 0.0254, rel=1e-12)
    assert s.gas.temperature == pytest.approx(293.15, rel=1e-12)
    assert s.load.pressure == pytest.approx(14.5 * 6894.757293168361, rel=1e-12)


# --- presets --------------------------------------------------------------------------------------
def test_presets_listed():
    names = list_presets()
    assert "nieto2008" in names and "nieto2008-rig" in names


def test_rig_preset_has_no_mass_and_3_bar():
    rig = load_config("nieto2008-rig")
    assert rig.mass is None
    assert rig.load.pressure == pytest.approx(3e5, rel=1e-12)
    mass = load_config("nieto2008")
    assert mass.mass == 120.0 and mass.load.pressure == pytest.approx(1e5, rel=1e-12)
    # the two rigs are the same spring: area fixed by 120 kg at 1 bar on both
    assert rig.spring == mass.spring
    assert [p.name for p in rig.pipes] == [p.name for p in mass.pipes] == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]


def test_parse_config_direct_and_bad_table_type():
    assert parse_config(tomllib.loads(paper(""))).is_closed
    with pytest.raises(ConfigError, match="spring must be a table"):
        parse_config({"spring": "big"})
    with pytest.raises(ConfigError, match="pipes.a"):
        parse_config({**tomllib.loads(paper("")), "reservoir": {"volume": "2 L"}, "pipes": {"a": "thin"}})
