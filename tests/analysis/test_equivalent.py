"""The equivalent linearization at an amplitude (describing function; issue 17): exact as the
amplitude tends to 0, working on the bus and truck springs where ``linear --amplitude`` failed,
falling back to time marching where harmonic balance does not converge."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.analysis.conductance import equivalent_conductance, equivalent_linearization
from airspring.config import load_config
from airspring.model.linear import LinearModel

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def bus():
    return load_config(EXAMPLES / "bus.toml")


def test_tends_to_the_linear_model_for_a_laminar_law(mass_rig):
    """Outside truth: at a tiny amplitude the describing function of the paper's laminar pipes is
    the linear model's k(j w), and the equivalent body mode its body pole."""
    for v, r in zip(mass_rig.variants(), equivalent_linearization(mass_rig, 1e-6)):
        lm = LinearModel.from_suspension(v)
        w = 2 * math.pi * r["frequency"]
        assert complex(r["K_eq"], w * r["C_eq"]) == pytest.approx(complex(lm.stiffness(r["frequency"])), rel=1e-8)
        assert r["f_n"] == pytest.approx(lm.natural_frequency, rel=1e-8)
        assert r["frequency"] == pytest.approx(lm.natural_frequency, rel=1e-3)  # the fixed point f = f_n
        assert r["damping_ratio"] == pytest.approx(lm.damping_ratio, rel=1e-8)
        assert r["ratio"] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("amplitude", [1e-3, 10e-3])
def test_bus_at_a_real_amplitude(bus, amplitude):
    """``linear --amplitude`` failed on the bus at 1 and 10 mm; the turbulent pipe damps far more
    than its zero-amplitude limit (xi 0.0048), more the larger the amplitude."""
    lin = LinearModel.from_suspension(bus)
    r, = equivalent_linearization(bus, amplitude)
    assert r["damping_ratio"] > 4 * lin.damping_ratio
    assert r["f_n"] == pytest.approx(lin.natural_frequency, rel=0.1)
    assert r["ratio"] < 0.9  # less conductance than at rest
    assert r["peak_transmissibility"] < 0.5 * abs(lin.transmissibility(lin.natural_frequency))
    if amplitude == 10e-3:
        assert 0.1 < r["damping_ratio"] < 0.25


def test_truck_at_5_mm():
    truck = load_config(EXAMPLES / "truck.toml")
    r, = equivalent_linearization(truck, 5e-3)
    assert r["damping_ratio"] > 10 * LinearModel.from_suspension(truck).damping_ratio


def test_falls_back_to_time_marching(single_pipe, monkeypatch):
    """Where harmonic balance does not converge, the marching steady state answers (the same)."""
    import airspring.solvers.harmonic as harmonic

    hb, = equivalent_linearization(single_pipe, 2e-3, 2.0)
    assert hb["method"] == "harmonic"
    real = harmonic.harmonic_balance

    def failing(*a, **k):
        sol = real(*a, **k)
        sol.converged[:] = False
        return sol

    monkeypatch.setattr(harmonic, "harmonic_balance", failing)
    march, = equivalent_linearization(single_pipe, 2e-3, 2.0)
    assert march["method"] == "march"
    for key in ("K_eq", "C_eq", "f_n", "damping_ratio", "conductance"):
        assert march[key] == pytest.approx(hb[key], rel=1e-4), key


def test_equivalent_conductance_is_its_pipe_part(single_pipe):
    full, = equivalent_linearization(single_pipe, 1e-3, 2.0)
    g, = equivalent_conductance(single_pipe, 1e-3, 2.0)
    assert g["rig"] == "stiffness" and g["conductance"] == full["conductance"] and g["ratio"] == full["ratio"]


def test_bad_amplitude_is_named(bus):
    with pytest.raises(air.InputError, match="amplitude"):
        equivalent_linearization(bus, -1e-3)
    with pytest.raises(air.InputError, match="amplitude = 500 mm"):
        equivalent_linearization(bus, 0.5)


@pytest.mark.acceptance
def test_bus_equivalent_damping_near_the_nonlinear_step(bus):
    """The equivalent linearization at the travel a 10 mm step's decay spans (about 5 mm) has the
    damping the nonlinear step shows by logarithmic decrement (0.091; the linear model: 0.0048)."""
    step = air.step_response(bus, 10e-3, 20.0)
    r, = equivalent_linearization(bus, 5e-3)
    assert r["damping_ratio"] == pytest.approx(step.damping_ratio[0], rel=0.2)
    assert r["f_n"] == pytest.approx(step.f_n[0], rel=0.03)


def test_a_law_harmonic_balance_cannot_resolve_marches_without_trying_it(single_pipe, monkeypatch):
    """Berg's law with its viscous branch declares harmonic_balance = False: the equivalent
    linearization marches at once (it tried harmonic balance first before), and refuses the
    explicit method "harmonic" with a message naming the law."""
    import airspring.solvers.harmonic as harmonic
    from airspring.errors import InputError
    from airspring.model.vehicle import ForceElement
    from airspring.solvers.steady import SteadyStateOptions

    s = single_pipe.replace(forces=(ForceElement("friction", "berg", (
        ("max_force", 20.0), ("half_displacement", 5e-4), ("viscous_stiffness", 2e4), ("viscous_damping", 2e3),
        ("elastic_stiffness", 5e3))),))

    def never(*a, **k):
        raise AssertionError("harmonic balance was tried")

    monkeypatch.setattr(harmonic, "harmonic_balance", never)
    r, = equivalent_linearization(s, 2e-3, 2.0)
    assert r["method"] == "march" and math.isfinite(r["K_eq"])
    with pytest.raises(InputError, match="BergViscousFriction"):
        equivalent_linearization(s, 2e-3, 2.0, options=SteadyStateOptions(method="harmonic"))
