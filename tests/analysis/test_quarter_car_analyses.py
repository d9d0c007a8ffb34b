"""The analyses on a suspension with [wheel]: the quarter car is chosen, its outputs given."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis import step_response, transmissibility
from airspring.analysis.quarter_car import analysis_rig, quarter_car_linear, road_run
from airspring.config import load_config

QC = load_config(Path(__file__).parents[2] / "examples" / "quarter_car.toml")


def test_transmissibility_is_body_over_road_with_the_quarter_car_outputs():
    f = np.array([1.0, 2.5, 6.0, 12.0])
    one = QC.with_pipe("cr1e-6")
    assert analysis_rig(one) == "quarter" and analysis_rig(one.replace(wheel=None)) == "mass"
    lin = transmissibility(one, f, model="linear")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nl = transmissibility(one, f, amplitude=1e-5, model="nonlinear")
    assert lin.rig == nl.rig == "quarter"
    q = quarter_car_linear(one, f)
    assert np.allclose(lin.response[0], q["x"], rtol=1e-12)
    # a small road amplitude: the nonlinear response is the linear one (to the nonlinearity's share)
    assert np.allclose(nl.response, lin.response, rtol=2e-4)
    for k in ("a", "travel", "tyre_force"):
        assert np.allclose(nl.outputs[k], lin.outputs[k], rtol=2e-4), k
    # a = -w^2 x; the tyre load at low frequency: the whole car moves with the road, F_t ~ (M + m_w) w^2 Y
    w = 2 * np.pi * f
    assert np.allclose(q["a"], -(w ** 2) * q["x"], rtol=1e-12)
    d = nl.to_dict()
    assert d["rig"] == "quarter" and "tyre_force_magnitude_n_per_m" in d["pipes"]["cr1e-6"]
    # a suspension without a wheel: the mass rig as before, no extra keys
    assert transmissibility(one.replace(wheel=None), f, model="linear").to_dict()["rig"] in (None, "mass")


def test_step_response_on_the_quarter_car():
    one = QC.with_pipe("cr1e-6")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nl = step_response(one, 5e-3, 3.0, n_points=1501)
    lin = step_response(one, 5e-3, 3.0, n_points=1501, model="linear")
    assert nl.x[0, -1] == pytest.approx(5e-3, rel=1e-3)
    assert nl.f_n[0] == pytest.approx(lin.f_n[0], rel=5e-3)
    assert np.max(np.abs(nl.x[0] - lin.x[0])) < 5e-2 * 5e-3  # an ideal 5 mm step: 2.4 % measured


@pytest.mark.acceptance
def test_road_run_reports_comfort_travel_and_road_holding():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = road_run(QC.with_pipe("cr1e-5"), "A", 10.0, 2.5, discard=0.5, fs=100.0)
    assert r.road_class == "A" and r.pipes == ["cr1e-5"]
    assert 0 < r.comfort[0] < 5 and 0 < r.travel_rms[0] < 0.02 and 0 < r.tyre_load_rms[0] < 1
    res = r.results[0]
    keep = res.t >= 0.5
    static = (QC.mass + QC.wheel.mass) * QC.load.gravity
    assert r.tyre_load_rms[0] == pytest.approx(np.sqrt(np.mean(res.signals["tyre_force"][keep] ** 2)) / static)
    assert r.to_dict()["pipes"][r.pipes[0]]["first_lift_s"] is None and r.lift_time[0] == 0.0
