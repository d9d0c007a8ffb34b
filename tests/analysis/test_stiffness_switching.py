"""Stiffness switching (issue 21): the crossing frequencies of valve states' transmissibilities
(the fixed-point reasoning extended), the envelope rule, and the three-chamber spring on a road."""

from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.analysis.strategy.stiffness import (crossing_frequencies, lower_envelope, undulating_road,
                                                    valve_state_systems)
from airspring.control.controllers import EnvelopePSDRule, FixedValve
from airspring.errors import InputError
from airspring.signals.comfort import weighted_rms
from airspring.signals.excitation import Sine
from airspring.solvers.simulate import SolverOptions
from airspring.solvers.switching import network_positions, simulate_switching

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "three_chamber_mass.toml"


def undamped(fi):
    return lambda f: 1.0 / (1.0 - (np.asarray(f, float) / fi) ** 2)


@pytest.fixture(scope="module")
def spring():
    return air.load_config(EXAMPLE)


@pytest.fixture(scope="module")
def states(spring):
    return valve_state_systems(spring, network_positions(spring))


def test_crossing_of_two_undamped_springs_is_the_closed_form():
    f1, f2 = 1.1, 1.5
    (a, b, fx), = crossing_frequencies({"soft": undamped(f1), "stiff": undamped(f2)}, (f1 * 1.0001, f2 * 0.9999))
    assert (a, b) == ("soft", "stiff")
    assert fx == pytest.approx(np.sqrt(2 * f1**2 * f2**2 / (f1**2 + f2**2)), rel=1e-10)
    # the envelope: the stiffer below f_x, the softer above
    names, env = lower_envelope([0.5 * fx, 0.99 * fx, 1.01 * fx, 3 * fx], {"soft": undamped(f1), "stiff": undamped(f2)})
    assert list(names) == ["stiff", "stiff", "soft", "soft"]
    assert env[0] == pytest.approx(abs(undamped(f2)(0.5 * fx)))


def test_crossing_bad_input():
    with pytest.raises(InputError, match="at least two states"):
        crossing_frequencies({"a": undamped(1.0)})
    with pytest.raises(InputError, match="band"):
        crossing_frequencies({"a": undamped(1.0), "b": undamped(2.0)}, (2.0, 1.0))


def test_three_chamber_states_cross_between_their_resonances(states):
    fn = {k: s.natural_frequency for k, s in states.items()}
    # stiffer with less volume open: 1.52, 1.34, 1.18, 1.11 Hz
    assert fn["closed"] > fn["valve_small"] > fn["valve_large"] > fn["valve_small+valve_large"]
    cross = {(a, b): f for a, b, f in crossing_frequencies(states, (0.2, 20.0))}
    assert len(cross) == 6  # one crossing per pair
    fx = cross[("closed", "valve_small+valve_large")]
    assert fn["valve_small+valve_large"] < fx < fn["closed"]
    # the damped crossing near the undamped closed form (within 10 %)
    f1, f2 = fn["valve_small+valve_large"], fn["closed"]
    assert fx == pytest.approx(np.sqrt(2 * f1**2 * f2**2 / (f1**2 + f2**2)), rel=0.1)
    names, _ = lower_envelope([0.8 * min(cross.values()), 1.2 * max(cross.values())], states)
    assert list(names) == ["closed", "valve_small+valve_large"]  # stiffest below, softest above


def test_envelope_rule_picks_the_stiff_state_below_and_the_soft_above(spring, states):
    pos = network_positions(spring)
    for f, want in ((0.8, "closed"), (3.0, "valve_small+valve_large")):
        sw = simulate_switching(spring, Sine(0.005, f), 6.0, EnvelopePSDRule(states, initial="valve_small"),
                                positions=pos, warn=False, options=SolverOptions(rtol=1e-6))
        assert sw.positions[sw.valve[-1]] == want


def _road_runs(spring, states, duration):
    pos = network_positions(spring)
    ex = undulating_road(20.0, duration)
    fs = 200.0
    t = np.arange(int(duration * fs) + 1) / fs
    out = {}
    for name, ctrl in [("switching", EnvelopePSDRule(states))] + [(n, FixedValve(n)) for n in pos]:
        sw = simulate_switching(spring, ex, duration, ctrl, positions=pos, t_eval=t, warn=False,
                                options=SolverOptions(rtol=1e-5, method="BDF"))
        r = sw.result
        a = r.force / spring.mass - spring.load.gravity
        out[name] = (weighted_rms(a, fs, "k"), float(np.sqrt(np.mean((r.x - r.y) ** 2))), sw.switches)
    return out


@pytest.mark.acceptance
def test_stiffness_switching_beats_the_best_fixed_volume_on_a_road(spring, states):
    """60 s at 20 m/s: 30 s of class A with a 20 m, 10 mm swell (1 Hz: below every crossing, the
    stiff state transmits least), then 30 s of class C (the soft state). Measured: switching
    a_w 0.5693 m/s^2, travel 9.34 mm r.m.s.; the best fixed state (both volumes open) 0.5710 m/s^2
    (-0.3 %), 11.52 mm (-19 %); no fixed state has less travel (the least 10.72 mm, valve_large)."""
    runs = _road_runs(spring, states, 60.0)
    fixed = {k: v for k, v in runs.items() if k != "switching"}
    best = min(fixed, key=lambda k: fixed[k][0])
    assert best == "valve_small+valve_large"
    aw, travel, switches = runs["switching"]
    assert switches >= 2
    assert aw < fixed[best][0]
    assert travel < min(v[1] for v in fixed.values())


def test_strategy_evaluation_of_a_network_names_the_network_not_a_closed_spring(spring):
    """A network has no [reservoir]: the evaluation switches its valve states (tests/analysis/
    test_network_strategy.py), and a wrong valve is named as the network's connection."""
    from airspring.analysis.strategy import evaluate_strategy

    with pytest.raises(InputError, match="valve 'pipe': no such connection; connections: valve_small") as err:
        evaluate_strategy(spring, "road", valves=["pipe"])
    assert "closed spring" not in str(err.value)
