"""Validity notes of time-domain runs (issue 17): the switching engine checks each open pipe's flow
against its own law; a step, a road run and a level run check their chambers' law at their own
frequency (issue 20: a step's measured oscillation, or an overdamped mode's time constant); a
level run checks the stroke (and says when it hit a stop)."""

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.analysis.load_step import level
from airspring.analysis.quarter_car import road_run
from airspring.control.controllers import FixedValve
from airspring.diagnostics.validity import thermal_time_constants
from airspring.errors import ValidityWarning
from airspring.config import parse_config
from airspring.model.linear import LinearModel
from airspring.model.linear_quarter_car import QuarterCarLinear
from airspring.model.vehicle import Damper
from airspring.signals.excitation import Sine
from airspring.solvers.switching import simulate_switching

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "quarter_car.toml"


def _bus(law: str):
    """The bus spring of examples/bus.toml with two pipes of ``law`` (10 and 15 mm x 1.5 m)."""
    return parse_config({"spring": {"height": "250 mm", "volume": "6 L", "area": "400 cm^2",
                                    "area_slope": "-0.05 m^2/m"},
                         "reservoir": {"volume": "20 L"},
                         "pipes": {"a": {"law": law, "diameter": "10 mm", "length": "1.5 m"},
                                   "b": {"law": law, "diameter": "15 mm", "length": "1.5 m"}},
                         "load": {"mass": "2039 kg", "pressure": "5 bar"}}, source="bus")


def _quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        return fn(*a, **k)


@pytest.mark.parametrize("law, warned", [("pipe", False), ("laminar", True)])
def test_switching_checks_the_open_pipe_against_its_own_law(law, warned):
    """Re ~ 3e5 through the open pipe: a note on the laminar law only (before: on both)."""
    sw = simulate_switching(_bus(law), Sine(10e-3, 1.5), 0.5, FixedValve("a"), warn=False)
    kinds = [n.kind for n in sw.validity]
    assert ("reynolds" in kinds) == warned
    if warned:
        (n,) = [n for n in sw.validity if n.kind == "reynolds"]
        assert n.value > 1e4 and "valve on pipe 'a'" in n.at and 'use law = "pipe"' in n.message


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_step_warns_isothermal_chambers_at_the_response_frequency(model):
    s = air.load_config("nieto2008").with_pipe("cr1e-8")  # isothermal, tau ~ 4 s, f_n 3.05 Hz
    with pytest.warns(ValidityWarning, match="the response's own frequency"):
        res = air.analysis.step_response(s, 2e-3, 0.5, model=model, n_points=201)
    (n,) = [n for n in res.validity if n.kind == "thermal"]
    f_n = LinearModel.from_suspension(s).natural_frequency
    assert n.band == (f_n, f_n) and n.value > 1.0 and f"{f_n:.3g} Hz" in n.message
    assert n.message in res.notes


def test_step_of_a_polytropic_spring_has_no_thermal_note():
    s = air.load_config("nieto2008").with_pipe("cr1e-8")
    s = s.replace(gas=dataclasses.replace(s.gas, thermal="polytropic", polytropic_index=1.3))
    res = _quiet(air.analysis.step_response, s, 2e-3, 0.5, model="linear", n_points=201)
    assert not [n for n in res.validity if n.kind == "thermal"]


def test_level_onto_the_bump_stop_says_so_with_the_worst_height_and_time():
    """examples/quarter_car.toml +300 kg: 13.5 mm past min_height onto the bump stop (before: no note)."""
    car = air.load_config(EXAMPLE).with_pipe("cr1e-6")
    with pytest.warns(ValidityWarning, match="the bump stop was hit"):
        r = level(car, 300.0, 1.0).runs[0]
    (stop,) = [n for n in r.validity if n.kind == "stop"]
    z_min = float(r.z.min())
    assert stop.span[0] == z_min and car.spring.min_height - z_min > 10e-3
    assert stop.at == f"t = {float(r.t[np.argmin(r.z)]):.4g} s" and stop.value > 0
    assert f"z from {z_min * 1e3:.2f} mm" in stop.message and stop.message in r.notes
    # and its chambers, isothermal, at the loaded body's frequency
    (th,) = [n for n in r.validity if n.kind == "thermal"]
    f_b = QuarterCarLinear.from_suspension(car.with_parameter("load.mass", 420.0)).body_frequency
    assert th.band == (f_b, f_b)
    assert {d["kind"] for d in r.to_dict()["validity"]} == {"stop", "thermal"}


def test_road_run_warns_isothermal_chambers_over_the_road_band():
    car = air.load_config(EXAMPLE).with_pipe("cr1e-6")
    with pytest.warns(ValidityWarning, match="w tau up to"):
        res = road_run(car, "A", 20.0, 0.3, discard=0.0)
    (msg,) = [m for m in res.notes if "heat exchange" in m]
    assert "in the band [0.22 Hz, 56.6 Hz]" in msg


# --- issue 20, item 5: the step's own frequency, measured or (overdamped) its time constant -------
def _damped_bus(damping: float, thermal: str = "isothermal"):
    """The bus spring of examples/bus.toml (one 10 mm x 1.5 m `pipe`) with a damper [N s/m]."""
    s = _bus("pipe").with_pipe("a").replace(damper=Damper(coefficient=damping))
    return s.replace(gas=dataclasses.replace(s.gas, thermal=thermal))


@pytest.mark.parametrize("model", ["linear", "nonlinear"])
def test_step_checks_its_chambers_at_the_frequency_it_oscillates_at(model):
    """The paper's 10 mm step: the note's frequency is the step's own (log decrement), 3.0537 Hz
    linear and 3.0464 Hz nonlinear (before: the linear model's 3.054 Hz for both)."""
    s = air.load_config("nieto2008").with_pipe("cr1e-8")
    res = _quiet(air.analysis.step_response, s, 10e-3, 2.0, model=model, n_points=2001)
    (n,) = [n for n in res.validity if n.kind == "thermal"]
    assert n.band == (res.f_n[0], res.f_n[0]) and res.f_n[0] != res.linear_f_n[0]
    assert "the response's own frequency, the step's oscillation, by log decrement" in n.message
    tau = max(thermal_time_constants(s)[0].values())
    assert n.value == pytest.approx(2 * np.pi * res.f_n[0] * tau, rel=1e-12)


def test_overdamped_step_checks_its_chambers_at_its_time_constant():
    """The bus with a 100 kN s/m damper: no oscillation, the mass mode settles with tau_b = 1.59 s,
    and isothermal chambers of tau = 25 s see w tau = tau / tau_b = 16 (before: no note, the run
    had no frequency)."""
    s = _damped_bus(1e5)
    with pytest.warns(ValidityWarning, match="overdamped with time constant"):
        res = air.analysis.step_response(s, 10e-3, 3.0, model="linear", n_points=301)
    tau_b = LinearModel.from_suspension(s).body_time_constant
    (n,) = [n for n in res.validity if n.kind == "thermal"]
    f = 1.0 / (2 * np.pi * tau_b)
    assert n.band == pytest.approx((f, f), rel=1e-12) and np.isnan(res.f_n[0])
    tau = max(thermal_time_constants(s)[0].values())
    assert n.value == pytest.approx(tau / tau_b, rel=1e-9) and n.value > 10
    assert f"tau = {tau_b:.3g} s" in n.message and 'thermal = "adiabatic" or "heat_transfer"' in n.message


def test_slow_overdamped_step_on_adiabatic_chambers_warns():
    """Adiabatic chambers declare w tau > 1: a 5 MN s/m damper makes the bus settle over ~65 s,
    slower than the chambers' ~25 s relaxation (w tau ~ 0.25 < 1): heat exchange matters."""
    s = _damped_bus(5e6, "adiabatic")
    with pytest.warns(ValidityWarning, match="heat exchange"):
        res = air.analysis.step_response(s, 10e-3, 3.0, model="linear", n_points=301)
    (n,) = [n for n in res.validity if n.kind == "thermal"]
    assert n.value < 1.0 and n.limit == 1.0 and 'use thermal = "heat_transfer"' in n.message
