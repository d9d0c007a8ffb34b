"""The quarter car's trade-off (airspring.design.tradeoff) against outside truth.

- The frequency-domain RMS against closed forms, on a wide band with a white road velocity of
  one-sided PSD G_v: the RMS travel of the two-mass model (closed spring, linear damper, tyre
  without damping) is sqrt(G_v (M + m_w) / (4 c)) (Gillespie, Fundamentals of Vehicle Dynamics,
  ch. 5; independent of both stiffnesses), and the body acceleration and the dynamic tyre load
  against the covariance of the Lyapunov equation of H(s)/s = C (sI - A)^-1 A^-1 B0.
- Against a time-domain run of the same linear quarter car (scipy lsim) on generated ISO 8608
  roads, with the Wk filter that ``weighted_rms`` applies to the series.
- The Pareto filter on a known set; the spec keys and their errors; the CLI's JSON and plot.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import linalg, signal

from airspring.cli import main
from airspring.design import design, load_design_spec, parse_design_spec
from airspring.design.tradeoff import pareto_mask, quarter_car_objectives, rms_responses
from airspring.errors import ConfigError
from airspring.config import load_config
from airspring.model.linear_quarter_car import QuarterCarLinear
from airspring.model.vehicle import Damper, Wheel
from airspring.signals.comfort import weighted_rms
from airspring.signals.road import RoadExcitation

ROOT = Path(__file__).resolve().parents[2]
QC = ROOT / "examples" / "quarter_car.toml"
EXAMPLE = ROOT / "examples" / "design" / "quarter_car.toml"


def closed_quarter_car(c=800.0):
    s = load_config(QC)
    s = s.replace(pipes=(), reservoir=None, wheel=Wheel(mass=20.0, tyre_stiffness=150e3, tyre_damping=0.0),
                  damper=Damper(coefficient=c))
    return QuarterCarLinear.from_suspension(s)


@pytest.mark.parametrize("c", [400.0, 1500.0])
def test_rms_against_closed_forms(c):
    q = closed_quarter_car(c)
    gv, fmax = 1e-3, 1e4                        # one-sided velocity PSD [m^2/s^2/Hz]
    f = np.geomspace(1e-3, fmax, 200_001)
    r = rms_responses([q], f, gv / (2 * np.pi * f) ** 2, weighting=False)
    # Gillespie: sigma_z^2 = G_v (M + m_w) / (4 c)
    assert r["travel"][0] == pytest.approx(math.sqrt(gv * (q.mass + q.wheel_mass) / (4 * c)), rel=1e-6)
    # Lyapunov (two-sided white intensity G_v / 2) of H(s)/s
    B = np.linalg.solve(q.A, q.B0)
    P = linalg.solve_continuous_lyapunov(q.A, -0.5 * gv * B @ B.T)
    for key, row in (("a", 1), ("tyre_force", 3)):
        exact = float(q.C[row] @ P @ q.C[row])
        if key == "tyre_force":   # beyond fmax F/v -> k_t / s: the tail k_t^2 G_v / (4 pi^2 fmax)
            exact -= q.tyre_stiffness**2 * gv / (4 * math.pi**2 * fmax)
        assert r[key][0] == pytest.approx(math.sqrt(exact), rel=1e-5)


def test_rms_against_time_domain_road_runs():
    """The linear quarter car of examples/quarter_car.toml (first pipe) on class C at 20 m/s: lsim
    on six generated roads (60 s, the first 5 s discarded). The road's samples are linearly
    interpolated (RoadExcitation, dx = 0.05 m), which scales a wave of spatial frequency n by
    sinc^2(n dx); that factor goes into the PSD here (it lowers the tyre load by ~1 %, a_w and
    travel by < 0.2 %). Statistical error of one 55 s window, measured over 12 seeds: 0.9 % (a_w),
    1.1 % (travel), 0.6 % (tyre load) standard deviation, with means within 0.4 % of the frequency
    domain; so each run is checked at ~3.5 sigma and the mean of six at ~3 sigma / sqrt(6)."""
    s = load_config(QC)
    q = QuarterCarLinear.from_suspension(s.variants()[0])
    v, fs, T, discard = 20.0, 200.0, 60.0, 5.0
    ex0 = RoadExcitation("C", v, 1.0)
    obj = quarter_car_objectives([q], "C", v, s.load.gravity)
    f = np.geomspace(0.011 * v * (1 + 1e-12), 2.83 * v * (1 - 1e-12), 4000)
    r = rms_responses([q], f, ex0.psd_time(f) * np.sinc(f / v * ex0.dx) ** 4)
    static = (q.mass + q.wheel_mass) * s.load.gravity
    assert r["a"][0] == pytest.approx(obj["comfort"][0], rel=0.003)
    assert r["travel"][0] == pytest.approx(obj["travel"][0], rel=0.003)
    assert r["tyre_force"][0] / static == pytest.approx(obj["road_holding"][0], rel=0.02)
    sys = signal.StateSpace(*q.state_space())
    t = np.arange(int(T * fs) + 1) / fs
    keep = t >= discard
    runs = []
    for seed in range(6):
        y = RoadExcitation("C", v, T, seed=seed)(t)
        _, out, _ = signal.lsim(sys, np.c_[y, np.gradient(y, t)], t)
        runs.append([weighted_rms(out[:, 1], fs, "k", discard=discard), math.sqrt(np.mean(out[keep, 2] ** 2)),
                     math.sqrt(np.mean(out[keep, 3] ** 2))])
    runs = np.array(runs)
    expected = np.array([r["a"][0], r["travel"][0], r["tyre_force"][0]])
    err = runs / expected - 1.0
    assert np.all(np.abs(err) <= [0.035, 0.04, 0.025])
    assert np.all(np.abs(err.mean(axis=0)) <= [0.012, 0.014, 0.008])


def test_pareto_mask_known_set():
    pts = np.array([[1, 5], [2, 3], [3, 4], [4, 1], [2, 3], [5, 5], [np.nan, 0], [1, 6]], float)
    assert pareto_mask(pts).tolist() == [True, True, False, True, True, False, False, False]
    three = np.array([[1, 1, 9], [1, 1, 8], [0, 2, 9], [2, 2, 2]], float)
    assert pareto_mask(three).tolist() == [False, True, True, True]


def spec_text(objectives="comfort = true\nroad_holding = true\ntravel = true", road='class = "C"\nspeed = "20 m/s"',
              limits="", base=str(QC)):
    return f"""
base = "{base}"
[mass]
values = ["120 kg"]
[limits]
spring_volume = ["0.6 L", "1.5 L"]
reservoir_volume = ["0.5 L", "4 L"]
{limits}
[objectives]
{objectives}
grid = 2
[road]
{road}
points = 400
"""


def test_spec_keys_and_errors():
    spec = parse_design_spec(spec_text(limits='damper_coefficient = ["0 N*s/m", "1 kN*s/m"]'))
    t = spec.tradeoff
    assert t.objectives == ("comfort", "road_holding", "travel") and t.road_class == "C" and t.speed == 20.0
    assert t.damper == (0.0, 1000.0) and not t.chooses
    # a spec without the keys behaves as before
    plain = spec_text().split("[objectives]")[0]
    assert parse_design_spec(plain).tradeoff is None
    cases = [
        (spec_text(base="nieto2008"), "no \\[wheel\\]"),
        (spec_text(objectives="comfort = true"), "needs 2 or 3"),
        (spec_text(objectives="comfort = 1\ntravel = true"), "objectives.comfort = 1: must be true or false"),
        (spec_text(objectives="comfort = true\ntravel = true\nspeed = 3"), "objectives.speed"),
        (spec_text(road='class = "Z"\nspeed = "20 m/s"'), "road.class = 'Z'"),
        (spec_text(road='class = "C"'), "road.speed is missing"),
        (spec_text(objectives="comfort = true\ntravel = true\nmax_travel = \"-1 mm\""), "max_travel"),
        (spec_text(objectives="comfort = true\ntravel = true\nweights = { road_holding = 1 }"),
         "weights.road_holding: not an objective"),
        (spec_text(limits='damper_coefficient = ["-1 N*s/m", "1 kN*s/m"]'), "must be >= 0"),
        (plain + '\n[road]\nclass = "C"\nspeed = "20 m/s"\n', "\\[road\\] is given without \\[objectives\\]"),
    ]
    for text, match in cases:
        with pytest.raises(ConfigError, match=match):
            parse_design_spec(text)


def test_tradeoff_choice_and_constraint():
    text = spec_text(objectives='comfort = true\nroad_holding = true\nmax_travel = "9.5 mm"',
                     limits='damper_coefficient = ["200 N*s/m", "1200 N*s/m"]')
    res = design(parse_design_spec(text))
    t = res.tradeoff
    v = t.values
    assert t.n_designs == 2 * 2 * 4 * 5 and t.objectives == ("comfort", "road_holding")
    # the front is non-dominated and everything else is dominated by it
    pts = np.stack([v["comfort"], v["road_holding"]], axis=1)
    assert set(t.front.tolist()) == set(np.flatnonzero(pareto_mask(pts)).tolist())
    c = t.chosen
    assert v["travel"][c] <= 9.5e-3
    ok = np.flatnonzero(v["travel"] <= 9.5e-3)
    score = v["comfort"][ok] / v["comfort"][t.front].min() + v["road_holding"][ok] / v["road_holding"][t.front].min()
    assert c == ok[np.argmin(score)]
    assert {m[0].split(":")[0] for m in t.marked} == {"base", "switching design (eq. 40)"}
    with pytest.raises(ConfigError, match="max_travel = 1 mm"):
        design(parse_design_spec(text.replace("9.5 mm", "1 mm")))


def test_cli_json_and_plot(tmp_path, capsys):
    png = tmp_path / "front.png"
    assert main(["design", str(EXAMPLE), "--json", "--plot", str(png)]) == 0
    d = json.loads(capsys.readouterr().out)
    tr = d["tradeoff"]
    assert tr["objectives"] == ["comfort", "road_holding", "travel"] and tr["road"]["road_class"] == "C"
    assert len(tr["front"]) >= 3 and tr["chosen"]["travel_rms_m"] <= 12e-3
    assert {"comfort_m_per_s2", "road_holding", "travel_rms_m", "stop_probability", "pipe"} <= set(tr["front"][0])
    assert {"label", "comfort_m_per_s2", "road_holding", "travel_rms_m"} <= set(tr["marked"][0])
    assert png.stat().st_size > 10_000
    assert main(["design", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert "## Quarter car trade-off" in out and "Chosen" in out and "Model: the paper's closed forms" in out
    assert load_design_spec(EXAMPLE).tradeoff.grid == 6


def test_report_names_the_model_beyond_the_closed_forms():
    base = load_config("nieto2008")
    from airspring.design.report import model_used
    spec = parse_design_spec('base = "nieto2008"\n[mass]\nvalues = ["120 kg"]\n[limits]\nspring_volume = ["0.6 L", "1.2 L"]\n'
                             'reservoir_volume = ["1 L", "4 L"]\n')
    assert "closed forms" in model_used(spec) and "K_VS = n P A_s kappa / V_s" in model_used(spec)
    laminar = spec.base.replace(pipes=tuple(p.__class__(name=p.name, diameter=p.diameter or 3e-3, length=p.length or 1.0,
                                                       law="laminar") for p in base.pipes))
    import dataclasses
    other = dataclasses.replace(spec, base=laminar, pipes=laminar.pipes)
    text = model_used(other)
    # a law without states has a linear closed form: the closed forms with its conductance (issue 17)
    assert "each pipe's own flow law (laminar)" in text and "W = n R T G / V_r" in text
    ht = dataclasses.replace(spec, base=laminar.replace(gas=dataclasses.replace(laminar.gas, thermal="heat_transfer")),
                             pipes=laminar.pipes)
    text = model_used(ht)
    assert "linear model of every design point" in text and "laminar" in text and "does not hold" in text
