"""Tests of airspring.characterization: A_s(z), V_s(z) fitted to the tests of Nieto et al. (2008),
section 2.1. Exact data are built here from known polynomials; the example files are SYNTHETIC."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from airspring.characterization import (CharacterizationResult, characterize, effective_area,
                                        read_area_test)
from airspring.model.components import SpringTable
from airspring.config import parse_config
from airspring.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "characterization"
Z0 = 0.130
PRESSURES_BAR = (2.0, 3.0, 4.0)


def taylor(*c):
    """A polynomial in z [m] given by its coefficients in powers of (z - Z0)."""
    return Polynomial(c)(Polynomial([-Z0, 1.0]))


AREA_1 = taylor(117.7e-4, -0.134)
VOLUME_1 = taylor(0.875e-3, 117.7e-4)
AREA_2 = taylor(117.7e-4, -0.134, 0.25)
VOLUME_2 = taylor(0.875e-3, 117.7e-4, -0.067)


def write_tests(folder: Path, area: Polynomial, volume: Polynomial, *, area_per_bar: float = 0.0,
                volume_per_bar: float = 0.0, scatter: float = 1e-3, shuffle: bool = True):
    """Write exact (noise-free) long-format tests; returns the two paths.

    The area of each row is ``area(z) (1 + area_per_bar (p - 3 bar))`` and the force ``p A`` with
    the row's own pressure, which scatters by ``scatter`` (relative) about 2, 3, 4 bar.
    """
    rows_a, rows_v = [], []
    za = np.linspace(90.0, 175.0, 12)  # [mm]
    zv = np.array([90.0, 101.0, 117.0, 130.0, 142.0, 160.0, 175.0])
    i = 0
    for p_set in PRESSURES_BAR:
        for z in map(float, za):
            p = p_set * (1 + scatter * math.sin(i))
            i += 1
            a = float(area(z * 1e-3)) * (1 + area_per_bar * (p - 3.0))
            rows_a.append(f"{z!r},{p!r},{p * 1e5 * a!r}")
        for z in map(float, zv):
            p = p_set * (1 + scatter * math.cos(i))
            i += 1
            v = float(volume(z * 1e-3)) * (1 + volume_per_bar * (p - 3.0))
            rows_v.append(f"{z!r},{p!r},{v * 1e3!r}")
    if shuffle:  # the order of the rows must not matter
        rng = np.random.default_rng(1)
        rows_a = [rows_a[k] for k in rng.permutation(len(rows_a))]
        rows_v = [rows_v[k] for k in rng.permutation(len(rows_v))]
    pa, pv = folder / "area.csv", folder / "volume.csv"
    pa.write_text("# exact test data\nheight [mm],pressure [bar],force [N]\n" + "\n".join(rows_a) + "\n")
    pv.write_text("Height [mm], Pressure [bar], Volume [L]\n" + "\n".join(rows_v) + "\n")
    return pa, pv


# -- exact recovery -----------------------------------------------------------------------------
@pytest.mark.parametrize("degree, area, volume", [(1, AREA_1, VOLUME_1), (2, AREA_2, VOLUME_2)])
def test_recovers_known_polynomials(tmp_path, degree, area, volume):
    res = characterize(*write_tests(tmp_path, area, volume), degree=degree)
    assert isinstance(res, CharacterizationResult)
    assert res.degree == degree
    assert len(res.area_test.pressures) == 3 and len(res.volume_test.pressures) == 3
    np.testing.assert_allclose(np.array(res.area_test.pressures) / 1e5, PRESSURES_BAR, rtol=2e-3)
    np.testing.assert_allclose(res.area_coefficients, area.coef, rtol=1e-8)
    np.testing.assert_allclose(res.volume_coefficients, volume.coef, rtol=1e-8)
    for fits in (res.area_fits, res.volume_fits):  # per pressure: the same curve
        for f in fits.values():
            np.testing.assert_allclose(f.convert().coef, (area if fits is res.area_fits else volume).coef,
                                       rtol=1e-8)
    pt = res.at(Z0)
    assert pt.area == pytest.approx(117.7e-4, rel=1e-10)
    assert pt.area_slope == pytest.approx(-0.134, rel=1e-9)
    assert pt.volume == pytest.approx(0.875e-3, rel=1e-10)
    assert pt.volume_slope == pytest.approx(117.7e-4, rel=1e-9)
    z = 0.1
    assert res.at(z).area_slope == pytest.approx(area.deriv()(z), rel=1e-9)
    for r in (res.area_residuals, res.volume_residuals):
        assert r.rms_relative < 1e-12 and r.max_relative < 1e-12
    assert res.area_pressure_spread < 1e-12 and res.volume_pressure_spread < 1e-12
    assert res.height_range == pytest.approx((0.090, 0.175), rel=1e-12)


def test_degree_2_data_are_not_linear(tmp_path):
    """A line through quadratic data leaves residuals: the test above could not pass by accident."""
    res = characterize(*write_tests(tmp_path, AREA_2, VOLUME_2), degree=1)
    assert res.area_residuals.max_relative > 1e-3
    # on heights spaced evenly about zm, the least-squares line through c (z - zm)^2 has slope 0,
    # so the fitted slope is the quadratic's slope at the middle of the area test, zm = 132.5 mm
    zm = 0.1325
    assert res.area_slope_at(Z0) == pytest.approx(-0.134 + 2 * 0.25 * (zm - Z0), rel=1e-9)


def test_pressure_dependence_matches_constructed_effect(tmp_path):
    """A_s grows 1 %/bar and V_s 0.4 %/bar: the 2 and 4 bar curves differ by 2 % and 0.8 %, and
    the pooled fit is the 3 bar curve."""
    paths = write_tests(tmp_path, AREA_2, VOLUME_2, area_per_bar=0.01, volume_per_bar=0.004, scatter=0.0)
    res = characterize(*paths, degree=2)
    assert res.area_pressure_spread == pytest.approx(0.02, rel=1e-8)
    assert res.volume_pressure_spread == pytest.approx(0.008, rel=1e-8)
    np.testing.assert_allclose(res.area_coefficients, AREA_2.coef, rtol=1e-8)
    # residuals of the pooled fit are then +-1 % (2 and 4 bar) and 0 (3 bar)
    assert res.area_residuals.max_relative == pytest.approx(0.01, rel=1e-8)
    assert res.area_residuals.rms_relative == pytest.approx(0.01 * math.sqrt(2 / 3), rel=1e-8)
    assert res.volume_residuals.max_relative == pytest.approx(0.004, rel=1e-8)
    p2, p4 = sorted(res.area_fits)[0], sorted(res.area_fits)[-1]
    assert res.area_fits[p4](Z0) / res.area_fits[p2](Z0) == pytest.approx(1.01 / 0.99, rel=1e-9)


def test_effective_area_is_force_over_gauge_pressure():
    assert effective_area(3531.0, 3e5) == pytest.approx(117.7e-4)
    np.testing.assert_allclose(effective_area([2e3, 4e3], [2e5, 4e5]), [0.01, 0.01])


def test_area_column_may_replace_force(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text("height [mm],area [cm^2],pressure [kPa]\n90,150,200\n130,117.7,200\n175,60,200\n")
    m = read_area_test(p)
    np.testing.assert_allclose(m.value, [150e-4, 117.7e-4, 60e-4])
    assert m.pressures == pytest.approx((2e5,))


# -- the example --------------------------------------------------------------------------------
def test_example_files_are_labelled_synthetic():
    for name in ("area_test.csv", "volume_test.csv", "make_synthetic.py", "README.md"):
        text = (EXAMPLES / name).read_text()
        assert "SYNTHETIC" in text.splitlines()[0] or "SYNTHETIC" in text[:400], name
    assert (EXAMPLES / "area_test.csv").read_text().startswith("# SYNTHETIC")
    assert (EXAMPLES / "volume_test.csv").read_text().startswith("# SYNTHETIC")


def test_example_degree_1_area_as_in_the_preset():
    res = characterize(EXAMPLES / "area_test.csv", EXAMPLES / "volume_test.csv", degree=1)
    assert res.area_test.pressures == pytest.approx((2e5, 3e5, 4e5), rel=5e-3)
    assert res.height_range == pytest.approx((0.090, 0.175))
    pt = res.at(Z0)
    assert pt.area == pytest.approx(117.7e-4, rel=0.01)
    assert pt.area_slope == pytest.approx(-0.134, rel=0.02)
    # V_s is quadratic (dV/dz = A_s falls over the stroke): a line is a poor fit, as reported
    assert res.volume_residuals.max_relative > 0.1
    assert res.area_residuals.rms_relative < 0.01


def test_example_degree_2_matches_the_made_up_spring():
    res = characterize(EXAMPLES / "area_test.csv", EXAMPLES / "volume_test.csv", degree=2)
    pt = res.at(Z0)
    assert pt.area == pytest.approx(117.7e-4, rel=0.01)
    assert pt.area_slope == pytest.approx(-0.134, rel=0.02)
    assert pt.volume == pytest.approx(0.875e-3, rel=0.01)
    assert pt.volume_slope == pytest.approx(pt.area, rel=0.02)  # virtual work of a bellows
    assert res.area_residuals.rms_relative < 0.01 and res.volume_residuals.rms_relative < 0.01
    # made with 1 % (A_s) and 0.6 % (V_s) between 2 and 4 bar, plus noise
    assert 0.005 < res.area_pressure_spread < 0.03
    assert 0.002 < res.volume_pressure_spread < 0.03


# -- into the model -----------------------------------------------------------------------------
@pytest.fixture
def exact2(tmp_path) -> CharacterizationResult:
    return characterize(*write_tests(tmp_path, AREA_2, VOLUME_2, area_per_bar=0.01), degree=2)


def test_to_toml_parses_into_the_fitted_spring(exact2):
    text = exact2.to_toml()
    assert "[spring]" in text
    head = [line for line in text.splitlines() if line.startswith("#")]
    assert any("area.csv" in line for line in head) and any("volume.csv" in line for line in head)
    assert any("degree 2" in line for line in head)
    assert any("residuals A_s" in line for line in head) and any("residuals V_s" in line for line in head)
    susp = parse_config(tomllib.loads(text + '\n[load]\nmass = "120 kg"\n'))
    s, pt = susp.spring, exact2.at(Z0)
    assert s.height == pytest.approx(Z0)
    assert s.area == pytest.approx(pt.area, rel=1e-5)
    assert s.area_slope == pytest.approx(pt.area_slope, rel=1e-5)
    assert s.volume == pytest.approx(pt.volume, rel=1e-5)
    assert s.volume_slope == pytest.approx(pt.volume_slope, rel=1e-5)
    assert (s.min_height, s.max_height) == pytest.approx((0.090, 0.175))
    assert susp.load.pressure == pytest.approx(120 * 9.81 / pt.area, rel=1e-5)


def test_to_toml_at_another_height(exact2):
    susp = parse_config(tomllib.loads(exact2.to_toml(0.110) + '[load]\npressure = "1 bar"\n'))
    assert susp.spring.height == pytest.approx(0.110)
    pt = exact2.at(0.110)
    assert susp.spring.area == pytest.approx(pt.area, rel=1e-5)
    assert susp.spring.area_slope == pytest.approx(pt.area_slope, rel=1e-5)
    assert pt.area_slope == pytest.approx(float(AREA_2.deriv()(0.110)), rel=1e-3)
    with pytest.raises(InputError, match=r"height = 0\.2 m: outside the measured range"):
        exact2.to_toml(0.200)


def test_table_csv_is_usable_as_spring_characterization(exact2, tmp_path):
    out = tmp_path / "tables" / "spring_table.csv"
    exact2.write_table_csv(out, n=101)
    text = out.read_text()
    assert "height [m],area [m^2],volume [m^3]" in text.splitlines()[sum(1 for x in text.splitlines() if x.startswith("#"))]
    data = tomllib.loads('[spring]\nheight = "120 mm"\ncharacterization = "spring_table.csv"\n'
                        '[load]\npressure = "1 bar"\n')
    susp = parse_config(data, base_dir=out.parent)
    s = susp.spring
    assert s.table is not None and s.table.range == pytest.approx((0.090, 0.175))
    assert s.area == pytest.approx(float(exact2.area_at(0.120)), rel=1e-7)
    assert s.volume == pytest.approx(float(exact2.volume_at(0.120)), rel=1e-7)
    assert s.area_slope == pytest.approx(float(exact2.area_slope_at(0.120)), rel=1e-4)
    assert s.volume_slope == pytest.approx(float(exact2.volume_slope_at(0.120)), rel=1e-3)
    z = np.linspace(0.09, 0.175, 37)
    np.testing.assert_allclose(s.area_at(z), exact2.area_at(z), rtol=1e-6)


def test_to_table(exact2):
    t = exact2.to_table(n=11)
    assert isinstance(t, SpringTable) and len(t.height) == 11
    assert t.range == pytest.approx(exact2.height_range)
    with pytest.raises(InputError, match="n = 1"):
        exact2.to_table(n=1)


def test_report_and_plot(exact2, tmp_path):
    text = exact2.report()
    for s in ("degree 2", "area.csv", "volume.csv", "A_s = 117.7 cm^2", "residuals", "pressure dependence",
              "2 bar", "4 bar"):
        assert s in text, s
    fig, axes = exact2.plot(tmp_path / "fig1.png")
    assert len(axes) == 2
    assert (tmp_path / "fig1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(axes[0].lines) == 3 + 1  # three pressures and the pooled fit
    fig2, _ = exact2.plot()
    assert fig2 is not fig


# -- bad input ----------------------------------------------------------------------------------
def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


GOOD_VOLUME = "height [mm],pressure [bar],volume [L]\n" + "".join(
    f"{z},{p},{0.875 + 0.01177 * (z - 130)}\n" for p in (2, 3) for z in (90, 130, 175))


def test_missing_column(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],force [N]\n90,3000\n130,3500\n")
    v = write(tmp_path, "v.csv", GOOD_VOLUME)
    with pytest.raises(InputError) as e:
        characterize(a, v)
    msg = str(e.value)
    assert "a.csv" in msg and "no 'pressure' column" in msg and "pressure [bar]" in msg


def test_missing_force_column(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],pressure [bar],load [N]\n90,2,3000\n130,2,3500\n")
    with pytest.raises(InputError, match=r"a\.csv.*no 'force' column \(or 'area'\)"):
        characterize(a, write(tmp_path, "v.csv", GOOD_VOLUME))


def test_too_few_points_for_the_degree(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],pressure [bar],force [N]\n" + "".join(
        f"{z},{p},{p * 1e5 * 0.0117}\n" for p in (2, 3) for z in (90, 130, 175)))
    v = write(tmp_path, "v.csv", GOOD_VOLUME)
    characterize(a, v, degree=2)  # 3 heights per pressure: enough for degree 2
    with pytest.raises(InputError) as e:
        characterize(a, v, degree=3)
    msg = str(e.value)
    assert "a.csv" in msg and "2 bar" in msg and "3 distinct height" in msg
    assert "degree = 3" in msg and "at least 4" in msg


def test_repeated_heights_do_not_count(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],pressure [bar],force [N]\n90,2,3000\n90,2,3001\n")
    with pytest.raises(InputError, match=r"1 distinct height\(s\); a polynomial of degree = 1 needs at least 2"):
        characterize(a, write(tmp_path, "v.csv", GOOD_VOLUME))


@pytest.mark.parametrize("degree, text", [(-1, "degree = -1: must be an integer >= 0"),
                                          (1.5, "degree = 1.5: must be an integer >= 0"),
                                          (True, "degree = True")])
def test_bad_degree(tmp_path, degree, text):
    with pytest.raises(InputError, match=text.replace(".", r"\.")):
        characterize(tmp_path / "a.csv", tmp_path / "v.csv", degree=degree)


def test_wrong_unit_in_header(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],pressure [bar],force [m]\n90,2,3000\n130,2,3500\n")
    with pytest.raises(InputError) as e:
        characterize(a, write(tmp_path, "v.csv", GOOD_VOLUME))
    msg = str(e.value)
    assert "a.csv" in msg and "column 'force [m]'" in msg and "not a unit of force" in msg and "[N]" in msg


def test_wrong_unit_for_volume(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],pressure [bar],force [N]\n90,2,3000\n130,2,3500\n")
    v = write(tmp_path, "v.csv", GOOD_VOLUME.replace("volume [L]", "volume [cm^2]"))
    with pytest.raises(InputError, match=r"v\.csv.*column 'volume \[cm\^2\]'.*not a unit of volume"):
        characterize(a, v)


def test_non_positive_pressure(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],pressure [bar],force [N]\n90,2,3000\n130,0,3500\n")
    with pytest.raises(InputError) as e:
        characterize(a, write(tmp_path, "v.csv", GOOD_VOLUME))
    msg = str(e.value)
    assert "a.csv" in msg and "line 3" in msg and "'pressure [bar]' = 0" in msg and "must be > 0" in msg


def test_non_numeric_cell(tmp_path):
    a = write(tmp_path, "a.csv", "# c\nheight [mm],pressure [bar],force [N]\n90,2,3000\n130,2,n/a\n")
    with pytest.raises(InputError, match=r"a\.csv'?: line 4, column 'force \[N\]' = 'n/a': expected a number"):
        read_area_test(a)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="nothere.csv.*cannot read"):
        characterize(tmp_path / "nothere.csv", tmp_path / "v.csv")


def test_tests_must_share_heights(tmp_path):
    a = write(tmp_path, "a.csv", "height [mm],pressure [bar],force [N]\n10,2,3000\n20,2,3500\n")
    with pytest.raises(InputError, match="must share a height range"):
        characterize(a, write(tmp_path, "v.csv", GOOD_VOLUME))


def test_at_outside_the_range(exact2):
    with pytest.raises(InputError, match=r"height = 0\.05 m: outside the measured range \[0\.09 m, 0\.175 m\]"):
        exact2.at(0.05)
