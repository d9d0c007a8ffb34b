"""The switching strategy on the quarter car (a config with [wheel]): the switching engine drives the
quarter car rig, a valve held on one pipe is that pipe's passive run, the strategy's runs carry the
road-holding measures, and ``airspring strategy QUARTERCAR`` works."""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from airspring import SolverOptions, simulate
from airspring.analysis.quarter_car import road_holding
from airspring.analysis.strategy import evaluate_strategy
from airspring.analysis.strategy.result import QUARTER_CAR_METRICS
from airspring.cli.strategy import add_cli
from airspring.control.controllers import FixedValve, KnownFrequency
from airspring.errors import ValidityWarning
from airspring.config import load_config
from airspring.signals.comfort import weighted_rms
from airspring.signals.excitation import Chirp
from airspring.signals.road import RoadExcitation
from airspring.solvers.switching import simulate_switching, strategy_pipes

QC = load_config(Path(__file__).parents[2] / "examples" / "quarter_car.toml")


def _quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        return fn(*a, **k)


def test_valve_held_on_one_pipe_is_that_pipes_passive_quarter_car():
    ex = RoadExcitation("C", 20.0, 1.5, seed=0, interpolation="quintic")
    t = np.arange(301) / 200.0
    opt = SolverOptions(method="BDF", rtol=1e-8)
    sw = _quiet(simulate_switching, QC, ex, 1.5, FixedValve("cr1e-6"), t_eval=t, options=opt)
    ref = _quiet(simulate, QC.with_pipe("cr1e-6"), ex, 1.5, rig="quarter", t_eval=t, options=opt)
    res = sw.result
    assert res.rig == "quarter" and sw.switches == 0 and res.state_names == ref.state_names
    scale = np.max(np.abs(ref.states), axis=1, keepdims=True)
    assert np.max(np.abs(res.states - ref.states) / scale) < 1e-5
    # its measures: the passive run's
    for k in ("a", "travel", "tyre_force"):
        assert np.allclose(res.signals[k], ref.signals[k], rtol=0, atol=1e-5 * np.max(np.abs(ref.signals[k]))), k
    assert np.array_equal(res.signals["contact"], ref.signals["contact"])
    assert weighted_rms(res.signals["a"], 200.0, "k") == pytest.approx(weighted_rms(ref.signals["a"], 200.0, "k"),
                                                                      rel=1e-5)
    assert road_holding(res, QC, 200.0)[0] == pytest.approx(road_holding(ref, QC, 200.0)[0], rel=1e-5)


def test_switching_on_the_quarter_car_switches_and_keeps_the_air():
    below, above = strategy_pipes(QC)
    ex = Chirp(2e-3, 1.5, 4.0, 3.0)
    ctrl = KnownFrequency(2.54, below, above, hysteresis=0.0, min_dwell=0.0)
    sw = _quiet(simulate_switching, QC, ex, 3.0, ctrl)
    res = sw.result
    assert res.rig == "quarter" and sw.switches == 1
    assert sw.positions[sw.valve[0]] == below and sw.positions[sw.valve[-1]] == above
    assert 1.0 < sw.switch_times[0] < 2.5
    assert np.max(np.abs(res.air_mass - res.air_mass[0])) < 1e-12 * res.air_mass[0]
    assert {"a", "travel", "tyre_force", "contact", "x_w"} <= set(res.signals)
    # the controller's relative displacement on the quarter car is the travel x - x_w
    assert np.allclose(res.signals["travel"], res.states[0] - res.states[2], rtol=0, atol=1e-15)


def test_strategy_on_the_quarter_car_road_has_road_holding(tmp_path):
    res = _quiet(evaluate_strategy, QC, "road", road_class="C", speed=20.0, duration=2.0, workers=1,
                 show_progress=False)
    assert res.metric_names[-2:] == QUARTER_CAR_METRICS
    assert res.excitation.interpolation == "quintic" and res.excitation_info["interpolation"] == "quintic"
    sw, below = res.run("switching"), res.run(res.below)
    for r in res.runs:
        assert r.success and r.run.result.rig == "quarter"
        assert 0 < r.tyre_load_rms < 1 and r.lift_time >= 0 and 0 < r.rms_rattle < 0.02
    # no switch in 2 s (the PSD rule's first window): the switching run is the smallest-C_r pipe's
    assert sw.switches == 0
    for m in ("wk_rms_acceleration", "rms_rattle", "tyre_load_rms"):
        assert getattr(sw, m) == getattr(below, m), m
    d = res.to_dict()
    assert {"tyre_load_rms", "lift_time_s", "first_lift_s"} <= set(d["pipes"]["switching"])
    assert "tyre_load_rms" in d["best_passive"]
    # the figure's travel panel is the spring's travel x - x_w (not the body over the road, x - y)
    fig, axes = res.plot(tmp_path / "s.png")
    run = sw.run.result
    (line,) = axes[1].get_lines()
    assert "z - z0" in axes[1].get_ylabel()
    assert np.allclose(line.get_ydata(), (run.states[0] - run.states[2]) * 1e3, rtol=0, atol=1e-12)
    assert "x_w (wheel)" in [x.get_label() for x in axes[0].get_lines()]


def test_cli_strategy_on_a_quarter_car(capsys):
    parser = argparse.ArgumentParser()
    add_cli(parser.add_subparsers())
    path = str(Path(__file__).parents[2] / "examples" / "quarter_car.toml")
    args = parser.parse_args(["strategy", path, "--excitation", "road", "--duration", "1 s", "--workers", "1",
                              "--json"])
    assert _quiet(args.func, args) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["excitation"]["kind"] == "road" and len(d["pipes"]) == 2 + len(QC.pipes)
    assert all(r["tyre_load_rms"] > 0 for r in d["pipes"].values())
