"""The strategy evaluation on a network (issue 21 item 2): ``evaluate_strategy`` and ``airspring
strategy`` switch a network's valve states (stiffness switching), the envelope's frequency rules
and oracle, per-connection validity notes and the air balance of the switching runs.

Short runs only: chirps of 6 s over 0.5-3 Hz. The road runs on the quarter car (60 s) are
acceptance tests."""

from __future__ import annotations

import argparse
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.analysis.strategy import TruePSDRule, evaluate_strategy, stepped_frequencies
from airspring.analysis.strategy.oracle import TrueEnvelopePSDRule
from airspring.analysis.strategy.stiffness import undulating_road, valve_state_systems
from airspring.cli.strategy import add_cli
from airspring.control.controllers import FixedValve, KnownFrequency, Measurement
from airspring.control.envelope import EnvelopeKnownFrequency, EnvelopeZeroCrossing, envelope_state
from airspring.errors import InputError, ValidityWarning
from airspring.io.results import check_result_dict
from airspring.model.linear import LinearModel
from airspring.signals.excitation import Sine, SteppedSine
from airspring.signals.road import RoadExcitation
from airspring.solvers.simulate import SolverOptions
from airspring.solvers.switching import network_positions, simulate_switching, strategy_pipes

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

#: The bellows and one volume behind a wide, short valve, no damper: both states undamped (the
#: wide valve's flow damping ratio ~4e-7), so their crossing is the closed form's.
TWO_STATES = """
title = "bellows and a 6 L volume behind a wide valve, no damper"
[chambers.bellows]
kind = "spring"
height = "250 mm"
volume = "6 L"
area = "400 cm^2"
area_slope = "-0.05 m^2/m"
min_height = "200 mm"
max_height = "300 mm"
[chambers.tank]
volume = "6 L"
[connections.valve]
from = "bellows"
to = "tank"
law = "LAW"
diameter = "DIAMETER"
length = "0.1 m"
valve = "open"
[load]
mass = "2039 kg"
pressure = "5 bar"
"""


def _config(tmp_path, law="pipe", diameter="40 mm", damper=None):
    p = tmp_path / f"two_{law}_{diameter.replace(' ', '')}_{damper is not None}.toml"
    text = TWO_STATES.replace("LAW", law).replace("DIAMETER", diameter)
    if damper is not None:
        text += f'[damper]\ncoefficient = "{damper}"\n'

    if law == "pipe":
        text = text.replace('valve = "open"', 'valve = "open"\ninertance = false')
    p.write_text(text)
    return air.load_config(p)


def _quiet(*a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        return evaluate_strategy(*a, **k)


@pytest.fixture(scope="module")
def two(tmp_path_factory):
    return _config(tmp_path_factory.mktemp("net"))


@pytest.fixture(scope="module")
def two_chirp(two):
    return _quiet(two, "chirp", duration=6.0, amplitude=5e-4, band=(0.5, 3.0), workers=1, show_progress=False)


@pytest.fixture(scope="module")
def three_chirp():
    s = air.load_config(EXAMPLES / "three_chamber_mass.toml")
    return _quiet(s, "chirp", duration=6.0, band=(0.5, 3.0), workers=1, show_progress=False)


# --- the evaluation on a network ------------------------------------------------------------
def test_crossing_and_envelope_break_of_undamped_states_are_the_closed_form(two, two_chirp):
    res = two_chirp
    assert res.network and res.states == ("closed", "valve")
    lin = valve_state_systems(two, network_positions(two))
    assert max(abs(s.damping_ratio) for s in lin.values()) < 1e-5  # both undamped
    f1, f2 = lin["valve"].natural_frequency, lin["closed"].natural_frequency
    fx = math.sqrt(2 * f1**2 * f2**2 / (f1**2 + f2**2))
    (a, b, f), = res.crossings
    assert (a, b) == ("closed", "valve") and f == pytest.approx(fx, rel=1e-9)
    # the envelope: the stiff state below the crossing, the soft above; |T| there the closed form's
    # (f_x/f_2)^2 = 2 f_1^2/(f_1^2 + f_2^2): |T_x| = (f_1^2 + f_2^2)/(f_2^2 - f_1^2)
    assert res.breaks == [(pytest.approx(fx, rel=1e-9), "closed", "valve")]
    assert (res.below, res.above) == ("closed", "valve")
    assert res.f_transition == pytest.approx(fx, rel=1e-9)
    assert res.transmissibility_at_transition == pytest.approx((f1**2 + f2**2) / (f2**2 - f1**2), rel=1e-6)


def test_switching_run_switches_at_the_crossing_and_conserves_air(two_chirp, three_chirp):
    for res in (two_chirp, three_chirp):
        sw = res.run("switching")
        assert sw.switches >= 1
        assert sw.run.positions == res.states
        # the air through every switch: the valves only move it between chambers
        m = sw.run.result.air_mass
        assert np.max(np.abs(m - m[0])) / m[0] < 1e-12
        assert res.air_balance["switching"] < 1e-12 and not res.notes
    # on the chirp the known-frequency rule moves once, from the stiff state to the soft one
    sw = two_chirp.run("switching").run
    assert [sw.positions[v] for v in (sw.valve[0], sw.valve[-1])] == ["closed", "valve"]


def test_oracle_never_worse_than_the_rule_nor_the_best_fixed_state(three_chirp):
    """On the damped three-chamber spring. The oracle is the rule with perfect knowledge (as the
    pipes'), no proven bound: on the undamped pair's 6 s chirp (``two_chirp``, far from a steady
    state) switching exactly at the crossing leaves a larger free oscillation than the rule's
    late switch (RMS |X/Y| 2.589 against 2.425)."""
    for res in (three_chirp,):
        orc, rule = res.run("oracle"), res.run("switching")
        for m in ("rms_transmissibility", "wk_rms_acceleration"):
            best = res.best_passive(m)
            assert getattr(orc, m) <= getattr(rule, m) * (1 + 1e-9)
            assert getattr(orc, m) <= getattr(best, m) * (1 + 1e-9)
        assert res.improvement("rms_transmissibility", "oracle") > 0


def test_network_result_outputs(three_chirp, tmp_path):
    res = three_chirp
    assert [r.name for r in res.runs] == ["switching", "oracle", "closed", "valve_small", "valve_large",
                                          "valve_small+valve_large"]
    d = res.to_dict()
    assert check_result_dict(d) == []
    assert d["states"] == list(res.states) and len(d["crossings"]) == 6
    assert d["envelope_breaks"][0]["below"] == "closed"
    assert set(d["oracle_vs_best_passive"]) >= {"rms_transmissibility", "comfort_m_per_s2"}
    assert d["pipes"]["switching"]["air_mass_error"] < 1e-12
    text = res.report()
    assert "valve states: closed, valve_small, valve_large, valve_small+valve_large" in text
    assert "the oracle" in text and "best fixed state" in text
    res.to_csv(tmp_path / "m.csv")
    res.plot(tmp_path / "p.png")
    assert (tmp_path / "m.csv").read_text().count("\n") == 7 and (tmp_path / "p.png").stat().st_size > 0


def test_a_band_with_one_least_state_has_no_transition():
    """Above every crossing the softest state is least: no break in the band, f_transition NaN
    (null in the JSON), the report says so, and the known-frequency rule never switches."""
    s = air.load_config(EXAMPLES / "three_chamber_mass.toml")
    res = _quiet(s, "chirp", duration=4.0, band=(3.0, 7.0), valves=["valve_large"], workers=1, show_progress=False)
    assert res.breaks == [] and math.isnan(res.f_transition) and res.below == res.above == "valve_large"
    assert res.run("switching").switches == 0 and res.run("oracle").switches == 0
    assert "valve_large least over the whole band" in res.report()
    assert res.to_dict()["f_transition_hz"] is None


def test_stepped_frequencies_take_every_break():
    f = stepped_frequencies((0.5, 7.0), 15, [1.2135, 3.3])
    assert 1.2135 in f and 3.3 in f
    assert np.all(np.diff(f) > 0)
    # one frequency: the pipes' (unchanged)
    assert np.array_equal(stepped_frequencies((0.5, 7.0), 15, 1.2135), stepped_frequencies((0.5, 7.0), 15, [1.2135]))


# --- the envelope rules ------------------------------------------------------------------------
def _feed(ctrl, ex, positions, t):
    ctrl.reset(positions, 0.005, ex)
    out = []
    for tk in t:
        y = float(ex(tk))
        out.append(ctrl.update(Measurement(tk, y, 0.0, 0.0, 0.0, 0.0)))
    return out


def test_envelope_rule_with_one_break_is_the_known_frequency_rule():
    ex = SteppedSine(1e-3, (0.8, 1.22, 1.26, 1.5, 1.19, 1.1, 2.0), 0.6)
    t = np.arange(1, int(ex.duration / 0.005)) * 0.005
    pos = ("soft", "stiff")
    a = _feed(KnownFrequency(1.2, "stiff", "soft"), ex, pos, t)
    b = _feed(EnvelopeKnownFrequency([(1.2, "stiff", "soft")]), ex, pos, t)
    assert a == b and len(set(a)) == 2


def test_envelope_rule_on_several_breaks():
    breaks = [(1.0, "a", "b"), (2.0, "b", "c")]
    assert [envelope_state(breaks, f) for f in (0.5, 1.5, 3.0)] == ["a", "b", "c"]
    ex = SteppedSine(1e-3, (0.5, 1.5, 3.0, 1.99, 1.5), 1.0)
    t = np.arange(1, int(ex.duration / 0.005)) * 0.005
    states = _feed(EnvelopeKnownFrequency(breaks, hysteresis=0.03, min_dwell=0.0), ex, ("a", "b", "c"), t)
    # 1.99 Hz is inside the hysteresis of the 2 Hz break: the valve stays in c until 1.5 Hz
    at = {f: states[int((k + 0.5) / 0.005)] for k, f in enumerate(ex.frequencies[:-1])}
    assert at == {0.5: 0, 1.5: 1, 3.0: 2, 1.99: 2}
    assert states[-1] == 1
    with pytest.raises(InputError, match="must increase"):
        EnvelopeKnownFrequency([(2.0, "a", "b"), (1.0, "b", "c")])
    with pytest.raises(InputError, match="right state"):
        EnvelopeKnownFrequency([(1.0, "a", "b"), (2.0, "c", "d")])
    one = EnvelopeZeroCrossing([], state="a")
    assert one.state_at(5.0) == "a"


def test_true_envelope_oracle_on_two_pipes_decides_as_the_true_psd_rule():
    s = air.load_config("nieto2008")
    below, above = strategy_pipes(s)
    lb, la = LinearModel.from_suspension(s.with_pipe(below)), LinearModel.from_suspension(s.with_pipe(above))
    pos = tuple(p.name for p in s.pipes)
    for road_class, speed in (("A", 5.0), ("C", 20.0), ("E", 30.0)):
        ex = RoadExcitation(road_class, speed, 10.0, seed=1)
        old = TruePSDRule(lb.transition_frequency, below, above, lb, la)
        new = TrueEnvelopePSDRule({below: lb.transmissibility, above: la.transmissibility})
        assert pos[old.reset(pos, 0.005, ex)] == pos[new.reset(pos, 0.005, ex)]


def test_true_envelope_oracle_follows_a_road_of_two_sections():
    s = air.load_config(EXAMPLES / "three_chamber_mass.toml")
    pos = network_positions(s)
    orc = TrueEnvelopePSDRule(valve_state_systems(s, pos))
    ex = undulating_road(20.0, 20.0)
    names = tuple(pos)
    states = _feed(orc, ex, names, np.arange(1, 4000) * 0.005)
    # the swell (1 Hz, below every crossing): the stiff state; the class C half: the soft one
    assert names[states[int(5.0 / 0.005)]] == "closed"
    assert names[states[int(17.0 / 0.005)]] == "valve_small+valve_large"


# --- validity notes and errors -------------------------------------------------------------------
def test_validity_notes_of_a_network_switching_run_name_the_connection(tmp_path):
    s = _config(tmp_path, law="laminar", diameter="6 mm", damper="5 kN*s/m")
    pos = network_positions(s)
    sw = simulate_switching(s, Sine(0.02, 1.5), 2.0, FixedValve("valve"), positions=pos, warn=False,
                            options=SolverOptions(rtol=1e-6))
    re = [n for n in sw.validity if n.kind == "reynolds"]
    assert re and re[0].value > 2300 and "connection 'valve'" in re[0].at and "valve state 'valve'" in re[0].at
    # the closed valve carries no flow: no note
    sw = simulate_switching(s, Sine(0.02, 1.5), 2.0, FixedValve("closed"), positions=pos, warn=False,
                            options=SolverOptions(rtol=1e-6))
    assert not [n for n in sw.validity if n.kind in ("reynolds", "mach")]
    # through the evaluation: the notes in its validity and its JSON
    res = _quiet(s, "chirp", duration=8.0, amplitude=0.01, band=(0.8, 2.0), workers=1, show_progress=False)
    kinds = {(n.kind, n.run) for n in res.validity}
    assert {("reynolds", "valve"), ("mach", "valve"), ("reynolds", "switching")} <= kinds
    assert not {k for k in kinds if k[1] == "closed"}  # its valve shut: no flow, and within the stroke
    assert any("connection 'valve'" in v["at"] for v in res.to_dict()["validity"] if v["kind"] == "reynolds")
    with pytest.warns(ValidityWarning, match="connection 'valve'"):
        simulate_switching(s, Sine(0.02, 1.5), 1.0, FixedValve("valve"), positions=pos, options=SolverOptions(rtol=1e-6))


def test_bad_network_inputs(two):
    with pytest.raises(InputError, match="valve 'tiny': no such connection"):
        evaluate_strategy(two, "chirp", valves=["tiny"], duration=2.0)
    with pytest.raises(InputError, match="at least two valve states"):
        evaluate_strategy(two, "chirp", valves={"x": {"valve": 1.0}}, duration=2.0)
    with pytest.raises(InputError, match="only a network"):
        evaluate_strategy(air.load_config("nieto2008"), "chirp", valves=["valve"], duration=2.0)
    with pytest.raises(InputError, match="road = "):
        evaluate_strategy(two, "chirp", road=undulating_road(20.0, 10.0), duration=2.0)


# --- command line ----------------------------------------------------------------------------
def _parser():
    ap = argparse.ArgumentParser(prog="airspring")
    sub = ap.add_subparsers(dest="command", required=True)
    add_cli(sub)
    return ap


def test_cli_strategy_on_a_network(tmp_path, capsys):
    args = _parser().parse_args(["strategy", str(EXAMPLES / "three_chamber_mass.toml"), "--excitation", "chirp",
                                 "--duration", "4 s", "--fmin", "0.8", "--fmax", "2Hz", "--valves", "valve_large",
                                 "--json", "--workers", "1", "--plot", str(tmp_path / "p.png")])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        assert args.func(args) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["states"] == ["closed", "valve_large"] and set(d["pipes"]) == {"switching", "oracle", "closed",
                                                                             "valve_large"}
    assert check_result_dict(d) == [] and (tmp_path / "p.png").exists()


# --- acceptance: stiffness switching on the quarter car -------------------------------------
@pytest.mark.acceptance
def test_stiffness_switching_on_the_quarter_car_beats_the_best_fixed_state_on_a_changing_road():
    """examples/three_chamber_quarter.toml, 60 s at 20 m/s on the two-section road (class A with a
    20 m, 10 mm swell, then class C). Measured: switching a_w 0.6739 m/s^2, travel 10.06 mm r.m.s.,
    tyre load 0.1450 (r.m.s. over the static), 7 switches; the best fixed state (both volumes open)
    0.6770 (-0.5 %), 12.44 mm (-19 %), 0.1455 (-0.3 %); no fixed state has less travel (the least
    11.57 mm, valve_large). The oracle: 0.6662 (-1.6 %), 0.1436 (-1.3 %), but 10.97 mm of travel
    (it minimizes the Wk-weighted energy, not the travel). On the ISO class C road alone switching
    loses (+0.6 % a_w, benchmarks/results.md)."""
    s = air.load_config(EXAMPLES / "three_chamber_quarter.toml")
    res = _quiet(s, "road", duration=60.0, road=undulating_road(20.0, 60.0, interpolation="quintic"), workers=2,
                 show_progress=False)
    rule, orc = res.run("switching"), res.run("oracle")
    assert rule.switches >= 2 and res.air_balance["switching"] < 1e-12
    for m in ("wk_rms_acceleration", "tyre_load_rms"):
        best = res.best_passive(m)
        assert best.name == "valve_small+valve_large"
        assert getattr(rule, m) < getattr(best, m)
        assert getattr(orc, m) <= getattr(rule, m) and getattr(orc, m) <= getattr(best, m)
    assert rule.rms_rattle < min(r.rms_rattle for r in res.passive)
