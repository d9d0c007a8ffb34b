"""The operating strategy (Nieto et al. 2008, section 5): the switching suspension against its
oracle and every passive pipe, on the nonlinear model.

The acceptance test runs the full stepped sine of the paper's transmissibility test (0.5-7 Hz,
1.5 mm, the defaults: 15 log-spaced dwells plus the transition frequency, 4 s each) with the
known-frequency controller, and checks the two promises of section 5: the switching envelope
peaks at |X/Y|_tr of eq. (40), and it transmits less over the band than any single pipe. Its
evaluation (six 64 s runs, the bulk of this file's time) is shared by the tests that read it.

Other runs are short (chirps of 12 s over 1.5-4 Hz, a 10 s road). Tolerances: the per-dwell fit
of a 4 s dwell agrees with the periodic steady state within 1.4 % (the lightest-damped pipe,
at resonance), so 2 % is used where dwells are compared with it; a passive run must equal
``airspring.simulate`` to the solver's tolerance (same integrator, same steps).
"""

from __future__ import annotations

import argparse
import csv
import inspect
import json
import math
import warnings

import numpy as np
import pytest

from airspring import SolverOptions, simulate
from airspring.analysis import transmissibility
from airspring.errors import InputError, ValidityWarning
from airspring.signals.excitation import SteppedSine
from airspring.model.linear import LinearModel
from airspring.signals.road import RoadExcitation, road_profile
from airspring.analysis.strategy import (METRICS, StrategyOptions, StrategyResult, TruePSDRule, crossing_delays,
                                         dwell_transmissibility, evaluate_strategy, sine_fit, stepped_frequencies)
from airspring.cli.strategy import add_cli
from airspring.control.controllers import Measurement, PSDRule, psd_score, psd_weight
from airspring.solvers.switching import valve_positions

RUN_KEYS = {"rms_transmissibility", "peak_transmissibility", "comfort_m_per_s2", "rms_rattle_m", "max_rattle_m",
            "switches"}
TOP_KEYS = {"result", "units", "pipes", "f_transition_hz", "transmissibility_at_transition", "below", "above"}


@pytest.fixture(scope="module")
def rig(mass_rig):
    return mass_rig


def _quiet(**kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        return evaluate_strategy(**kw)


@pytest.fixture(scope="module")
def stepped(rig):
    """The acceptance evaluation: defaults, full band, known frequency."""
    return _quiet(suspension=rig, excitation_kind="stepped", controller="known", workers=2)


@pytest.fixture(scope="module")
def chirp(rig):
    """A short chirp through the transition with the zero-crossing estimator."""
    return _quiet(suspension=rig, excitation_kind="chirp", controller="estimated", duration=12.0,
                  band=(1.5, 4.0), workers=2)


# --- acceptance -------------------------------------------------------------------------------
@pytest.mark.acceptance
def test_transition_point_from_linear_model(stepped, rig):
    lin = LinearModel.from_suspension(rig.with_pipe("cr1e-6"))  # any pipe: f_tr does not depend on C_r
    assert stepped.f_transition == pytest.approx(lin.transition_frequency, rel=1e-12)
    assert stepped.transmissibility_at_transition == pytest.approx((lin.theta**2 + 1) / (lin.theta**2 - 1),
                                                                    rel=1e-12)
    assert (stepped.below, stepped.above) == ("cr1e-8", "cr1e-5")
    assert stepped.f_transition in stepped.excitation.frequencies


@pytest.mark.acceptance
def test_acceptance_peak_at_transition(stepped):
    sw = stepped.run("switching")
    rel = sw.peak_transmissibility / stepped.transmissibility_at_transition - 1
    print(f"\npeak {sw.peak_transmissibility:.5f} vs |X/Y|_tr {stepped.transmissibility_at_transition:.5f} "
          f"({100 * rel:+.2f} %)")
    assert abs(rel) <= 0.05
    # and it is the dwell at f_tr that peaks
    k = int(np.argmax(np.abs(sw.transmissibility)))
    assert sw.frequency[k] == pytest.approx(stepped.f_transition)


@pytest.mark.acceptance
def test_acceptance_rms_below_best_passive(stepped):
    sw = stepped.run("switching")
    best = stepped.best_passive("rms_transmissibility")
    print(f"\nRMS switching {sw.rms_transmissibility:.4f}, best passive {best.name} "
          f"{best.rms_transmissibility:.4f}: {100 * stepped.improvement():.1f} % lower")
    assert sw.rms_transmissibility <= 0.9 * best.rms_transmissibility


@pytest.mark.acceptance
def test_switching_follows_the_lower_envelope(stepped):
    """Per dwell, the switching run transmits as the better of the two pipes (within the 2 % of
    the dwell fit); the oracle switches once, at the first dwell above f_tr."""
    sw = np.abs(stepped.run("switching").transmissibility)
    lo = np.abs(stepped.run(stepped.below).transmissibility)
    hi = np.abs(stepped.run(stepped.above).transmissibility)
    f = np.asarray(stepped.excitation.frequencies)
    expect = np.where(f <= stepped.f_transition, lo, hi)
    np.testing.assert_allclose(sw, expect, rtol=0.02)
    k = int(np.searchsorted(f, stepped.f_transition, side="right"))
    oracle = stepped.run("oracle").run
    np.testing.assert_allclose(oracle.switch_times, [k * stepped.excitation.dwell], atol=1e-9)
    assert stepped.run("switching").switches == 1


@pytest.mark.acceptance
def test_dwell_fit_matches_periodic_steady_state(stepped, rig):
    """The per-dwell measurement of a passive run against the nonlinear periodic steady state."""
    f = np.asarray(stepped.excitation.frequencies)
    ref = transmissibility(rig.with_pipe("cr1e-6"), f, amplitude=1.5e-3, model="nonlinear")
    np.testing.assert_allclose(np.abs(stepped.run("cr1e-6").transmissibility), np.abs(ref.response[0]),
                               rtol=0.02)


@pytest.mark.acceptance
def test_air_mass_conserved_through_switches(stepped, chirp):
    for res in (stepped, chirp):
        sw = res.run("switching").run
        assert sw.switches >= 1
        m = sw.result.air_mass
        assert np.max(np.abs(m / m[0] - 1)) <= 1e-9


def test_passive_run_equals_simulate(chirp, rig):
    run = chirp.run("cr1e-6").run
    ref = simulate(rig.with_pipe("cr1e-6"), chirp.excitation, chirp.duration, t_eval=run.result.t,
                   options=SolverOptions(rtol=1e-7), warn=False)
    scale = np.max(np.abs(ref.x))
    assert np.max(np.abs(run.result.x - ref.x)) <= 1e-6 * scale
    np.testing.assert_allclose(run.result.ps, ref.ps, rtol=1e-7)
    assert run.switches == 0 and np.all(run.valve == run.positions.index("cr1e-6"))


# --- the estimated controller on a chirp -------------------------------------------------------
def test_estimator_delay_and_penalty(chirp):
    sw = chirp.run("switching")
    ex = chirp.excitation
    t_cross = ex.duration * math.log(chirp.f_transition / ex.f0) / math.log(ex.f1 / ex.f0)
    # the oracle switches at the crossing itself (within one control period)
    t_oracle = chirp.run("oracle").run.switch_times[0]
    assert 0 <= t_oracle - t_cross <= 0.005 + 1e-9
    # the estimator lags: more than nothing, less than the 5 zero crossings it averages
    assert sw.delay is not None and 0 < sw.delay < 5 / chirp.f_transition
    assert sw.switch_delay is not None and sw.switch_delay >= sw.delay
    d = chirp.to_dict()
    pen = d["penalty_vs_oracle"]
    assert all(math.isfinite(pen[m]) for m in ("rms_transmissibility", "comfort_m_per_s2"))
    assert d["pipes"]["switching"]["delay_s"] == pytest.approx(sw.delay)
    print(f"\nchirp 1.5-4 Hz in 12 s: estimator delay {sw.delay:.3f} s, switch delay {sw.switch_delay:.3f} s; "
          f"penalty vs oracle: Wk {100 * pen['comfort_m_per_s2']:+.1f} %, "
          f"RMS |X/Y| {100 * pen['rms_transmissibility']:+.1f} %")


def test_crossing_delays_of_a_delayed_estimate():
    t = np.arange(0, 10, 0.005)
    f = 1.0 + 0.3 * t                       # crosses 2 Hz at t = 10/3 s
    f_est = 1.0 + 0.3 * (t - 0.4)           # the same, 0.4 s late
    assert crossing_delays(t, f, t, f_est, 2.0) == pytest.approx([0.4], abs=1e-9)
    down = f[::-1]                          # crosses 2 Hz downwards at t = t[-1] - 10/3 s
    late = np.where(t < 7.0, np.nan, down)  # no estimate before 7 s: known from then on
    assert crossing_delays(t, down, t, late, 2.0) == pytest.approx([7.0 - (t[-1] - 10 / 3)], abs=1e-9)
    assert crossing_delays(t, down, t, np.full_like(t, 2.5), 2.0) == []   # never follows


# --- roads and the PSD rule ----------------------------------------------------------------------
def test_psd_controller_on_iso_road(rig):
    res = _quiet(suspension=rig, excitation_kind="road", road_class="C", speed=20.0, duration=10.0, workers=2)
    assert res.controller == "psd"
    for r in res.runs:
        assert r.success, r.message
        assert all(math.isfinite(float(getattr(r, m))) for m in METRICS)
        assert r.wk_rms_acceleration > 0
    best = res.best_passive("wk_rms_acceleration")
    sw = res.run("switching")
    d = res.to_dict()
    assert d["best_passive"]["comfort_m_per_s2"] == best.name
    assert math.isfinite(d["improvement_vs_best_passive"]["comfort_m_per_s2"])
    assert "comfort_m_per_s2" in res.report()
    # the true-PSD oracle decides once for a stationary road and never switches
    assert res.run("oracle").switches == 0
    print(f"\nroad C, 20 m/s, 10 s: Wk switching {sw.wk_rms_acceleration:.3f} m/s^2, oracle "
          f"{res.run('oracle').wk_rms_acceleration:.3f}, best passive {best.name} {best.wk_rms_acceleration:.3f}")


def _oracle(rig):
    below, above = "cr1e-8", "cr1e-5"
    lb = LinearModel.from_suspension(rig.with_pipe(below))
    la = LinearModel.from_suspension(rig.with_pipe(above))
    return TruePSDRule(lb.transition_frequency, below, above, lb, la), valve_positions(rig)


def test_true_psd_oracle_is_class_invariant(rig):
    """Every ISO 8608 class has the same PSD shape (factor 4 apart): the same exact score."""
    scores = []
    for letter in "CD":
        rule, positions = _oracle(rig)
        rule.reset(positions, 0.005, RoadExcitation(letter, 20.0, 2.0))
        scores.append(rule.score_value)
    assert scores[0] == pytest.approx(scores[1], rel=1e-12)
    assert math.isfinite(scores[0]) and scores[0] > 0



def test_psd_score_of_rule_and_oracle(rig):
    """One score for PSDRule and its oracle: E_above / E_below of w S, inf with nothing saved below;
    with nothing saved at all the rule has no score (None) and the oracle says inf."""
    f = np.array([1.0, 2.0, 3.0, 4.0])
    assert psd_score(f, np.array([2.0, 1.0, -1.5, -3.0]), 2.5) == pytest.approx(1.5)
    assert psd_score(f, np.array([0.0, -1.0, -1.5, -3.0]), 2.5) == math.inf
    assert psd_score(f, np.zeros(4), 2.5) is None
    rule, _ = _oracle(rig)
    assert rule.true_score(f, np.zeros(4)) == math.inf
    w = psd_weight(f, rule.lin_b, rule.lin_a, comfort=False)
    assert np.all((w > 0) == (f < rule.f_tr))  # the 'below' pipe transmits less below f_tr
    s_a = np.ones_like(f)
    assert rule.true_score(f, s_a) == psd_score(f, psd_weight(f, rule.lin_b, rule.lin_a) * s_a, rule.f_tr)

def test_true_psd_oracle_on_measured_profile_uses_centred_window(rig):
    profile = road_profile("C", 200.0, seed=3)
    ex = RoadExcitation(None, 20.0, 10.0, measured=profile)
    rule, positions = _oracle(rig)
    rule.reset(positions, 0.005, ex)
    t = 5.0
    m = Measurement(t=t, base_displacement=float(ex(t)), mass_displacement=0.0, mass_velocity=0.0,
                    mass_acceleration=0.0, relative_displacement=0.0)
    rule.update(m)
    tt = np.arange(round((t - 2.0) / 0.005), round((t + 2.0) / 0.005) + 1) * 0.005
    y = ex(np.concatenate([[tt[0] - 0.005], tt, [tt[-1] + 0.005]]))
    a = (y[2:] - 2 * y[1:-1] + y[:-2]) / 0.005**2
    ref = PSDRule.score(rule, a)
    assert rule.log_estimate[-1] == pytest.approx(ref, rel=1e-9)


def test_road_csv(rig, tmp_path):
    path = tmp_path / "road.csv"
    road_profile("C", 60.0, seed=1).to_csv(path)
    res = _quiet(suspension=rig, excitation_kind="road", road_csv=path, speed=20.0, duration=2.5)
    assert res.excitation.road_class is None
    assert res.excitation_info["profile"] == str(path)
    assert all(r.success for r in res.runs)


# --- measurements ------------------------------------------------------------------------------
def test_sine_fit_exact():
    t = np.linspace(0, 2, 401)
    c = sine_fit(t, 0.7 * np.sin(2 * np.pi * 3 * t + 0.4) + 0.2, 3.0)
    assert abs(c) == pytest.approx(0.7, rel=1e-12)
    assert np.angle(c) == pytest.approx(0.4, abs=1e-12)


def test_dwell_transmissibility_of_known_signals():
    ex = SteppedSine(1.0, (1.0, 2.0, 4.0), 3.0)
    t = np.arange(0, 9.0, 0.005)
    y = ex(t)
    x = 2.5 * y + 0.01  # a pure gain and an offset
    np.testing.assert_allclose(dwell_transmissibility(t, x, y, ex), 2.5, rtol=1e-9)


def test_stepped_frequencies_include_transition():
    f = stepped_frequencies((0.5, 7.0), 15, 2.54)
    assert 2.54 in f and f.size == 16 and np.all(np.diff(f) > 0)
    g = stepped_frequencies((0.5, 7.0), 15, 0.5 * 1.2074)  # next to a grid point: replaces it
    assert g.size == 15 and 0.5 * 1.2074 in g
    assert stepped_frequencies((3.0, 7.0), 5, 2.54).size == 5  # outside the band: left out


# --- output ------------------------------------------------------------------------------------
def test_to_dict_keys(chirp):
    d = chirp.to_dict()
    assert TOP_KEYS <= set(d)
    assert list(d["pipes"]) == ["switching", "oracle", "cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    for r in d["pipes"].values():
        assert RUN_KEYS <= set(r)
        assert isinstance(r["switches"], int)
    json.dumps(d, allow_nan=False)


def test_csv_and_plot(chirp, tmp_path):
    chirp.to_csv(tmp_path / "m.csv")
    with open(tmp_path / "m.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["name"] for r in rows] == [r.name for r in chirp.runs]
    assert float(rows[0]["comfort_m_per_s2"]) == pytest.approx(chirp.runs[0].wk_rms_acceleration, rel=1e-12)
    fig, axes = chirp.plot(tmp_path / "s.png")
    assert len(axes) == 4 and (tmp_path / "s.png").stat().st_size > 10_000
    labels = [line.get_label() for line in axes[3].get_lines()]
    assert {"switching", "oracle", "cr1e-5"} <= set(labels)
    run = chirp.run("switching").run.result  # the mass rig: the travel z - z0 is x - y
    assert np.allclose(axes[1].get_lines()[0].get_ydata(), (run.x - run.y) * 1e3, rtol=0, atol=1e-12)
    assert "z - z0" in axes[1].get_ylabel()


def test_every_argument_is_documented():
    for fn in (evaluate_strategy, StrategyOptions, StrategyResult.plot):
        doc = inspect.getdoc(fn)
        for name in inspect.signature(fn).parameters:
            if name not in ("self", "args", "kwargs"):
                assert name in doc, f"{fn.__qualname__}: {name} undocumented"


# --- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("kw, words", [
    (dict(excitation_kind="sawtooth"), "excitation_kind = 'sawtooth'"),
    (dict(controller="fuzzy"), "controller = 'fuzzy'"),
    (dict(excitation_kind="road", speed=-20.0), "speed"),
    (dict(excitation_kind="road", controller="known"), "road"),
    (dict(excitation_kind="road", road_class="Z"), "road_class = 'Z'"),
    (dict(road_csv="x.csv"), "road_csv"),
    (dict(band=(7.0, 0.5)), "band"),
    (dict(duration=4.0), "dwell"),
    (dict(amplitude=0.0), "amplitude"),
    (dict(seed=-1), "seed = -1"),
    (dict(workers=0), "workers = 0"),
])
def test_bad_inputs(rig, kw, words):
    with pytest.raises(InputError) as info:
        evaluate_strategy(rig, **kw)
    assert words in str(info.value)


def test_one_pipe_is_refused(rig):
    with pytest.raises(InputError, match="at least two pipes"):
        evaluate_strategy(rig.with_pipe("cr1e-6"))
    with pytest.raises(InputError, match="load.mass"):
        evaluate_strategy(rig.without_mass())


def test_bad_options():
    with pytest.raises(InputError, match="points"):
        StrategyOptions(points=1)
    with pytest.raises(InputError, match="sample_rate"):
        StrategyOptions(sample_rate=5.0)


# --- command line ------------------------------------------------------------------------------
def _parser():
    ap = argparse.ArgumentParser(prog="airspring")
    sub = ap.add_subparsers(dest="command", required=True)
    add_cli(sub)
    return ap


def test_cli_json_csv_plot(tmp_path, capsys):
    args = _parser().parse_args(["strategy", "nieto2008", "--excitation", "chirp", "--controller", "estimated",
                                 "--duration", "4 s", "--fmin", "1.5", "--fmax", "4Hz", "--json",
                                 "--csv", str(tmp_path / "m.csv"), "--plot", str(tmp_path / "p.png")])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        assert args.func(args) == 0
    d = json.loads(capsys.readouterr().out)
    assert TOP_KEYS <= set(d) and d["controller"] == "estimated" and d["duration_s"] == 4.0
    assert (tmp_path / "m.csv").exists() and (tmp_path / "p.png").exists()


@pytest.mark.parametrize("argv", [
    ["--excitation", "sawtooth"], ["--controller", "fuzzy"], ["--speed", "20"], ["--speed", "20 kg"],
    ["--duration", "abc"], ["--seed", "-1"], ["--road-class", "Z"], ["--workers", "0"],
])
def test_cli_usage_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as info:
        _parser().parse_args(["strategy", "nieto2008", *argv])
    assert info.value.code == 2
    assert "error" in capsys.readouterr().err


@pytest.mark.parametrize("argv, words", [
    (["--excitation", "road", "--speed", "-5 m/s"], "speed"),
    (["--excitation", "road", "--road-class", "C", "--road-csv", "r.csv"], "one of them"),
    (["--road-class", "D"], "--excitation road"),
    (["--excitation", "road", "--controller", "known"], "road"),
])
def test_cli_bad_values_raise_input_error(argv, words):
    args = _parser().parse_args(["strategy", "nieto2008", *argv])
    with pytest.raises(InputError) as info:
        args.func(args)
    assert words in str(info.value)


def test_cli_one_pipe_config(tmp_path):
    cfg = tmp_path / "one.toml"
    cfg.write_text("\n".join([
        "[spring]", 'height = "130 mm"', 'area_slope = "-0.1338933806 m^2/m"', 'volume = "0.8750184091 L"',
        'volume_slope = "117.72 cm^2"', "[reservoir]", 'volume = "2 L"', "[pipe]",
        'restriction = "1.37202235e-07 m^3/(Pa*s)"', "[load]", 'mass = "120 kg"', 'pressure = "1 bar"', ""]))
    args = _parser().parse_args(["strategy", str(cfg)])
    with pytest.raises(InputError, match="at least two pipes"):
        args.func(args)
