"""An overdamped body mode (issue 20, item 5): the linear model never reports another mode (a pipe's
air column, a wheel hop) as the suspension's f_n; it reports none, with a note giving the mode's
real poles and time constant. A damper beside the spring is in the linear model's body mode (the
closed forms of eqs. 21-40 have none: before, they dropped it)."""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import airspring as air
import airspring.analysis  # noqa: F401  (air.analysis)
from airspring.errors import ValidityWarning
from airspring.config import load_config, parse_config
from airspring.model.linear import LinearModel
from airspring.model.linear_quarter_car import QuarterCarLinear, linear_result
from airspring.model.vehicle import Damper
from airspring.diagnostics.validity import warning_lines

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _bus(damping: float, law: str = "pipe"):
    """examples/bus.toml's spring (2039 kg, 10 mm x 1.5 m pipe of ``law``) with a damper of
    ``damping`` [N s/m] beside it."""
    return parse_config({"spring": {"height": "250 mm", "volume": "6 L", "area": "400 cm^2",
                                    "area_slope": "-0.05 m^2/m"},
                         "reservoir": {"volume": "20 L"},
                         "pipe": {"law": law, "diameter": "10 mm", "length": "1.5 m"},
                         "load": {"mass": "2039 kg", "pressure": "5 bar"},
                         "damper": {"coefficient": f"{damping} N*s/m"}}, source="bus")


def _eq24_with_damper(s, c):
    """The poles and X/Y of the paper's mass rig with a damper c beside the spring, from eq. (24):
    ``M s^2 + c s + k(s) = 0``, ``k(s) = (K_S s + b) / (s + a)``, ``a = W K_VS / K_VSR``,
    ``b = W K_VS (1 + K_AS / K_VSR)``; ``X/Y = (c s + k(s)) / (M s^2 + c s + k(s))``."""
    lm = LinearModel.closed_form(s.replace(damper=None))
    M, K_S = s.mass, lm.K_AS + lm.K_VS
    a = lm.W * lm.K_VS / lm.K_VSR
    b = lm.W * lm.K_VS * (1.0 + lm.K_AS / lm.K_VSR)
    poles = np.roots([M, M * a + c, c * a + K_S, b])

    def xy(f):
        s_ = 2j * np.pi * np.asarray(f, float)
        k = (K_S * s_ + b) / (s_ + a)
        return (c * s_ + k) / (M * s_**2 + c * s_ + k)

    return poles, xy


@pytest.mark.parametrize("c", [300.0, 5e3])
def test_a_damper_is_in_the_closed_form_laws_linear_model(mass_rig, c):
    """The paper's laws with a damper: the poles and X/Y of eq. (24) with ``c s`` beside k(s)
    (before: the closed forms dropped the damper, f_n and X/Y those of the rig without it)."""
    s = mass_rig.with_pipe("cr1e-8").replace(damper=Damper(coefficient=c))
    lm = LinearModel.from_suspension(s)
    poles, xy = _eq24_with_damper(s, c)
    assert np.sort_complex(lm.poles()) == pytest.approx(np.sort_complex(poles), rel=1e-7)
    f = np.geomspace(0.3, 20.0, 25)
    assert lm.transmissibility(f) == pytest.approx(xy(f), rel=1e-7)
    body = poles[np.argmax(poles.imag)]
    assert lm.natural_frequency == pytest.approx(abs(body) / (2 * math.pi), rel=1e-7)
    assert lm.damping_ratio == pytest.approx(-body.real / abs(body), rel=1e-7)


def test_heavy_damper_on_the_paper_rig_reports_no_f_n_and_its_time_constant(mass_rig):
    """c = 100 kN s/m on 120 kg: every pole is real (eq. 24 with the damper). Before: f_n
    3.05 Hz, the rig without its damper."""
    c = 1e5
    s = mass_rig.with_pipe("cr1e-8").replace(damper=Damper(coefficient=c))
    lm = LinearModel.from_suspension(s)
    poles, _ = _eq24_with_damper(s, c)
    assert np.all(np.abs(poles.imag) < 1e-9 * np.abs(poles))  # overdamped: real poles only
    assert lm.natural_frequency is None and lm.damping_ratio is None
    slow = poles[np.argmin(np.abs(poles))].real
    assert lm.body_time_constant == pytest.approx(-1.0 / slow, rel=1e-7)
    res = linear_result(s)
    (note,) = [n for n in res.validity if n.kind == "overdamped"]
    assert note.run == "cr1e-8" and note.value == pytest.approx(lm.body_time_constant, rel=1e-12)
    assert res.rows[0]["f_n"] is None and f"time constant {lm.body_time_constant:.3g} s" in note.message
    assert np.isnan(res.to_dict()["pipes"]["cr1e-8"]["f_n_hz"] or np.nan)


def test_overdamped_mass_mode_never_reports_the_air_columns_frequency():
    """The bus with a 100 kN s/m damper: the mass mode is overdamped (poles about -c/M and -K/c)
    while the pipe's air column rings at 5 Hz. f_n is none (never the column's), both real poles
    are named the body's (before: the slow one "pipe flow"), and the note says so with the
    column's frequency named as another mode's (before: no note)."""
    c = 1e5
    s = _bus(c)
    lm = LinearModel.from_suspension(s)
    assert not lm.is_closed_form
    assert lm.natural_frequency is None and lm.damping_ratio is None
    assert lm.helmholtz_frequency == pytest.approx(4.96, rel=0.01)  # still reported, as the column's
    real = lm.overdamped_poles
    assert real.size == 2 and np.all(real < 0)
    K, M = lm.K, s.mass
    assert real[0] == pytest.approx(-K / c, rel=0.05) and real[1] == pytest.approx(-c / M, rel=0.05)
    assert lm.body_time_constant == pytest.approx(-1.0 / real[0], rel=1e-12)
    modes = dict(zip(np.round(lm.poles(), 6), lm.pole_modes()))
    assert [modes[np.round(complex(p), 6)] for p in real] == ["body", "body"]
    (note,) = lm.mode_notes()
    assert note.kind == "overdamped" and note.poles == tuple(real)
    assert "4.965 Hz (air column (Helmholtz))" in note.message and "not the suspension's f_n" in note.message
    (line,) = [ln for ln in warning_lines(linear_result(s).validity) if "overdamped" in ln]
    assert line.startswith("NOTE: the mass mode of pipe 'pipe' is overdamped (real poles ")


def test_quarter_car_with_an_overdamped_body_notes_it():
    """examples/quarter_car.toml with a 30 kN s/m damper: the body mode is real (none reported,
    never the 5.2 Hz pair the wheel and body bounce in on the tyre); the linear result says so
    (before: no note)."""
    car = load_config(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-8").replace(damper=Damper(coefficient=3e4))
    q = QuarterCarLinear.from_suspension(car)
    assert q.body_frequency is None
    res = linear_result(car)
    (note,) = [n for n in res.validity if n.kind == "overdamped"]
    body = q.system.mode("body")
    assert note.value == pytest.approx(1.0 / abs(body.real), rel=1e-9)
    assert "quarter car's body mode" in note.message and "5.198 Hz" in note.message
    assert res.rows[0]["f_body"] is None


def test_linear_step_of_an_overdamped_rig_has_no_linear_f_n_and_says_why():
    """The paper's laws with a heavy damper (laminar pipe: closed forms before): the step's linear
    f_n is NaN with the overdamped note (before: the undamped rig's 0.878 Hz)."""
    s = _bus(1e5, law="laminar")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        res = air.analysis.step_response(s, 5e-3, 3.0, model="linear", n_points=301)
    assert np.isnan(res.linear_f_n[0]) and np.isnan(res.linear_damping_ratio[0])
    assert [n.kind for n in res.validity if n.kind == "overdamped"] == ["overdamped"]
    assert any("is overdamped" in m for m in res.notes)


def test_step_never_takes_the_air_columns_ripple_for_the_body():
    """The bus, adiabatic, with a 20 kN s/m damper: the body (0.95 Hz) is nearly critically damped,
    the air column rings at 5.8 Hz, and the log decrement's two peaks are the column's. Before:
    f_n 5.88 Hz reported as the body's; now none, with a note naming the column."""
    s = _bus(2e4)
    s = s.replace(gas=dataclasses.replace(s.gas, thermal="adiabatic"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        res = air.analysis.step_response(s, 10e-3, 3.0, model="linear", n_points=301)
    assert np.isnan(res.f_n[0]) and np.isnan(res.damping_ratio[0])
    (msg,) = [m for m in res.notes if "log decrement measured" in m]
    assert "air column (Helmholtz)" in msg and "not the body's" in msg
    assert res.linear_f_n[0] == pytest.approx(0.948, rel=0.01)  # the linear body mode is still reported
