"""The load range (issue 10, item 6): the suspension at each sprung mass as a levelling valve keeps
it (same height, p_g = M g / A_s(z0)), against the closed forms, with its trends and bad input."""

from __future__ import annotations

import csv
import dataclasses
import json
import math

import numpy as np
import pytest

import airspring as air
from airspring.analysis.load_range import mass_grid
from airspring.model import linear as lin


@pytest.fixture(scope="module")
def preset():
    return air.load_config("nieto2008")


@pytest.fixture(scope="module")
def result(preset):
    return air.load_range(preset, [80.0, 200.0])


def test_at_mass_keeps_the_height_and_carries_the_load(preset):
    s = preset.at_mass(200.0)
    assert s.spring == preset.spring and s.mass == 200.0
    assert s.gauge_pressure == pytest.approx(200.0 * 9.81 / preset.spring.area, rel=1e-14)
    assert s.load.pressure == pytest.approx(s.gauge_pressure, rel=1e-14)  # the equilibrium holds exactly
    # at its own mass it is the suspension itself
    assert preset.at_mass(120.0).gauge_pressure == pytest.approx(preset.gauge_pressure, rel=1e-14)


def test_closed_spring_f_n_is_sqrt_K_over_M_at_each_load(preset):
    closed = preset.replace(reservoir=None, pipes=())
    masses = [60.0, 95.0, 140.0, 250.0]
    r = air.load_range(closed, masses)
    sp, gas = closed.spring, closed.gas
    for j, M in enumerate(masses):
        pg = M * closed.load.gravity / sp.area
        t = lin.stiffness_terms(pg, pg + gas.atmospheric_pressure, sp.area, sp.area_slope, sp.volume,
                                sp.volume_slope, 0.0, 0.0, gas.polytropic_index, gas.gamma)
        assert r.gauge_pressure[j] == pytest.approx(pg, rel=1e-14)
        assert r.K_S[0, j] == pytest.approx(t["K_S"], rel=1e-12)
        assert r.f_n[0, j] == pytest.approx(math.sqrt(t["K_S"] / M) / (2 * math.pi), rel=1e-12)
        assert r.damping_ratio[0, j] == 0.0
        assert r.peak_transmissibility[0, j] == math.inf and r.peak_frequency[0, j] == r.f_n[0, j]
    assert np.all(np.isnan(r.f_transition))
    d = r.to_dict()
    assert d["pipes"]["closed"]["peak_transmissibility"] == [None] * 4  # JSON has no infinity


def test_peak_is_the_maximum_of_eq_30(result, preset):
    # the peak |X/Y| and its frequency against eq. (30) on a dense grid around the resonance
    for i, v in enumerate(preset.variants()):
        for j, M in enumerate(result.mass):
            s = v.at_mass(M)
            sp, gas = s.spring, s.gas
            pg = s.gauge_pressure
            P = pg + gas.atmospheric_pressure
            t = lin.stiffness_terms(pg, P, sp.area, sp.area_slope, sp.volume, sp.volume_slope,
                                    s.reservoir.volume, s.restriction, gas.polytropic_index, gas.gamma)
            f = np.linspace(0.5, 8.0, 200001)
            mag = np.abs(lin.transmissibility(2j * np.pi * f, M, t["K_AS"], t["K_VS"], t["K_VSR"], t["W"]))
            k = int(np.argmax(mag))
            assert result.peak_transmissibility[i, j] == pytest.approx(mag[k], rel=1e-8)
            assert result.peak_transmissibility[i, j] >= mag[k] * (1 - 1e-12)
            assert result.peak_frequency[i, j] == pytest.approx(f[k], abs=1e-4)
            assert result.peak_transmissibility[i, j] >= np.abs(result.transmissibility[i, j]).max() * (1 - 1e-12)


def test_at_the_presets_mass_it_is_the_linear_model(preset):
    r = air.load_range(preset, 120.0)
    for i, v in enumerate(preset.variants()):
        lm = air.LinearModel.from_suspension(v)
        assert r.f_n[i, 0] == pytest.approx(lm.natural_frequency, rel=1e-12)
        assert r.damping_ratio[i, 0] == pytest.approx(lm.damping_ratio, rel=1e-12)
        assert r.f_transition[i, 0] == pytest.approx(lm.transition_frequency, rel=1e-12)
        assert r.K[i, 0] == pytest.approx(lm.K, rel=1e-12)
        np.testing.assert_allclose(r.transmissibility[i, 0], lm.transmissibility(r.frequency), rtol=1e-12)
    # the paper's Table 1 for the identified pipes
    assert r.f_n[3, 0] == pytest.approx(2.26, rel=1e-6) and r.damping_ratio[3, 0] == pytest.approx(0.102, rel=1e-6)


def test_trends_against_load(result):
    m = result.mass
    assert m.size == 9 and m[0] == 80.0 and m[-1] == 200.0 and np.allclose(np.diff(m), 15.0)
    assert np.all(np.diff(result.gauge_pressure) > 0) and np.all(np.diff(result.air_mass) > 0)
    # heavier: lower frequencies (the absolute pressure grows slower than the load), a lower
    # transition frequency and a higher |X/Y| there (theta grows), a stiffer spring
    for q in (result.f_n, result.f_transition, result.peak_frequency):
        assert np.all(np.diff(q, axis=1) < 0)
    for q in (result.transmissibility_at_transition, result.K, result.K_S):
        assert np.all(np.diff(q, axis=1) > 0)
    # the most restrictive pipe gains damping with load, the most open one loses it
    assert np.all(np.diff(result.damping_ratio[0]) > 0) and np.all(np.diff(result.damping_ratio[3]) < 0)
    assert np.all(np.diff(result.peak_transmissibility[0]) < 0)
    assert np.all(np.diff(result.peak_transmissibility[3]) > 0)


def test_air_mass_follows_from_the_pressure_and_the_volumes(result, preset):
    V = preset.spring.volume + preset.reservoir.volume
    want = (result.gauge_pressure + preset.gas.atmospheric_pressure) * V / preset.gas.RT  # isothermal
    np.testing.assert_allclose(result.air_mass, want, rtol=1e-12)


def test_general_laws_use_the_cores_linearization(preset):
    # a pipe's air column (a flow law with states): the general linear model at each mass
    s = preset.replace(pipes=(air.Pipe("column", diameter=4e-3, length=1.0, law="laminar",
                                       parameters={"inertance": 1.0}),))
    r = air.load_range(s, [80.0, 200.0], points=3)
    for j, M in enumerate(r.mass):
        lm = air.LinearModel.from_suspension(s.at_mass(M))
        assert lm.quantities()["model"] == "general"
        assert r.f_n[0, j] == pytest.approx(lm.natural_frequency, rel=1e-12)
        assert r.damping_ratio[0, j] == pytest.approx(lm.damping_ratio, rel=1e-12)


def test_mass_grid():
    assert mass_grid(100.0).tolist() == [100.0]
    assert mass_grid([80, 200], 5).tolist() == [80.0, 110.0, 140.0, 170.0, 200.0]
    assert mass_grid([200, 80], 3).tolist() == [200.0, 140.0, 80.0]
    assert mass_grid([90, 80, 150], 4).tolist() == [90.0, 80.0, 150.0]  # more than two: as given
    assert mass_grid([80, 200], 1).tolist() == [80.0]


@pytest.mark.parametrize("masses, match", [
    ([-80.0, 200.0], r"masses = -80 kg: must be > 0"),
    ([80.0, 2e4], r"masses = 20000 kg: the spring would need the static gauge pressure .* the mass must be "
                  r"in \[0\.12 kg, 12000 kg\]"),
    ([math.nan], r"masses = nan kg: must be finite"),
    ([80.0, 80.0], r"a range needs two different masses"),
    ([], r"give one mass, two"),
])
def test_bad_masses(preset, masses, match):
    with pytest.raises(air.InputError, match=match):
        air.load_range(preset, masses)


def test_a_load_the_spring_cannot_hold_stably_names_the_mass(preset):
    # dA_s/dz > 0: K_AS = -p_g lambda < 0 grows with the load until K <= 0
    s = preset.with_parameter("spring.area_slope", 0.1).with_parameter("load.mass", 50.0).with_pipe("cr1e-5")
    air.load_range(s, [50.0, 100.0])
    with pytest.raises(air.InputError, match=r"--mass = 125 kg \(static gauge pressure 104167 Pa\): (pipe '\S+': )?"
                                             r"static stiffness K .* must be > 0 .* cannot carry this load stably"):
        air.load_range(s, [50.0, 200.0], name="--mass")


def test_table_json_csv_plot(result, tmp_path):
    text = result.table()
    assert text.count("pipe ") == 4 and "pipe cr1e-5:" in text and "peak |X/Y|" in text
    assert len(result.table("cr1e-8").splitlines()) == 1 + 1 + 9
    with pytest.raises(air.InputError, match="no such pipe"):
        result.table("nope")
    d = json.loads(json.dumps(result.to_dict()))
    assert set(d) == {"result", "units", "mass_kg", "gauge_pressure_pa", "air_mass_kg", "pipes", "validity"}
    assert d["result"] == "load_range" and d["units"]["f_n_hz"] == "Hz"
    assert list(d["pipes"]) == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    keys = {"f_n_hz", "damping_ratio", "peak_transmissibility", "peak_frequency_hz", "f_transition_hz",
            "transmissibility_at_transition", "K_n_per_m", "K_S_n_per_m"}
    assert all(set(p) == keys and all(len(v) == 9 for v in p.values()) for p in d["pipes"].values())
    c = result.to_dict(curves=True)
    assert len(c["frequency_hz"]) == result.frequency.size
    assert np.array(c["pipes"]["cr1e-5"]["magnitude"]).shape == (9, result.frequency.size)
    path = tmp_path / "load.csv"
    result.to_csv(path)
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 36 and rows[0]["pipe"] == "cr1e-8" and float(rows[-1]["mass_kg"]) == 200.0
    assert float(rows[-1]["f_n_hz"]) == pytest.approx(result.f_n[3, -1], rel=1e-12)
    png = tmp_path / "load.png"
    fig, (top, bottom) = result.plot(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and len(top) == 3 and len(bottom) == 4
    assert [len(ax.get_lines()) for ax in top] == [4, 4, 4]
    assert all(len(ax.get_lines()) == 9 for ax in bottom)


def test_a_config_without_mass_keeps_its_gravity(preset):
    # the stiffness-rig config (no mass) gets one; the load's gravity is kept
    s = preset.without_mass()
    s = s.replace(load=dataclasses.replace(s.load, gravity=5.0))
    r = air.load_range(s, 100.0)
    assert r.gauge_pressure[0] == pytest.approx(100.0 * 5.0 / s.spring.area, rel=1e-14)


def test_the_module_does_not_hide_the_function():
    """The module is analysis/load_range.py, named as its function: importing the submodule must not
    replace the package's ``load_range`` (the function) by the module (issue 19 item 5)."""
    import importlib

    import airspring.analysis

    module = importlib.import_module("airspring.analysis.load_range")
    assert airspring.analysis.load_range is module.load_range and callable(airspring.analysis.load_range)
    assert air.load_range is module.load_range
    from airspring.analysis import load_range
    assert load_range is module.load_range
