"""Harmonic balance for every built-in law (issue 18 item 1, the cases left after Newton-Krylov):
the `pipe` law without inertance, the quarter car with stops and tyre lift, the levelling valve
inside its dead band, and declining what it cannot represent.

Outside truth: time marching (Radau, rtol 1e-10, an independent method) from the
harmonic-balance state at t = 0 over one period: a periodic solution of the model stays on itself
and has the same first harmonic of the primary output (1e-6). For the levelling valve's sensor, the
first-order lag's closed-form gain ``1 / sqrt(1 + (w tau)^2)``.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.errors import SimulationError
from airspring.config import parse_config
from airspring.signals.excitation import Sine
from airspring.solvers import simulate
from airspring.solvers.dead_band import dead_band_excursion, sensed_height
from airspring.solvers.harmonic import HarmonicOptions, harmonic_balance
from airspring.solvers.simulate import NonlinearModel, SolverOptions, integrate
from airspring.solvers.steady import SteadyStateOptions, first_harmonic

EXAMPLES = Path(__file__).parents[2] / "examples"


def _bus_without_inertance():
    data = tomllib.loads((EXAMPLES / "bus.toml").read_text())
    data["pipe"]["inertance"] = False
    return parse_config(data, source="bus.toml, inertance = false")


def _quarter(pipe="cr1e-5", levelling=True):
    s = air.load_config(EXAMPLES / "quarter_car.toml").with_pipe(pipe)
    return s if levelling else s.replace(levelling=None)


def _marched(s, f, a, rig, sol, N=256):
    """One period marched from the harmonic-balance state: (first harmonic of the output by
    marching, by harmonic balance, the states' closing gap relative to their ranges)."""
    key = {"stiffness": "force", "mass": "x", "quarter": "x"}[rig]
    model, exc = NonlinearModel(s, rig), Sine(a, f)
    u0 = sol.states[0][:, 0]
    t, U, _, _, _ = integrate(model, exc, (0.0, 1.0 / f), u0, t_eval=np.arange(N + 1) / N / f,
                              options=SolverOptions(rtol=1e-10, atol=1e-12, engine="scipy"))
    h_m = first_harmonic(model.outputs(t[:N], U[:, :N], exc)[key])
    h_hb = first_harmonic((sol.force if key == "force" else sol.x)[0])
    gap = np.max(np.abs(U[:, N] - u0) / (np.ptp(sol.states[0], axis=1) + 1e-300))
    return h_m, h_hb, gap


# --- the `pipe` law without inertance ---------------------------------------------------------------
def test_pipe_law_without_inertance_by_harmonic_balance_against_marching():
    # the bus spring's 10 mm x 1.5 m pipe without the air column's inertance, stiffness rig,
    # 5 mm at 2.9 Hz: the flow follows sqrt(dp) through each reversal, so the first harmonics
    # change by 1.8e-5 from 384 to 768 harmonics (declined at the old cap of 768, then marched)
    # and by 4.6e-7 from 1536 to 3072: accepted at the defaults now
    s = _bus_without_inertance().variants()[0].without_mass()
    sol = harmonic_balance([s], [2.905], 5e-3, rig="stiffness", samples=256)
    assert sol.converged[0] and sol.harmonics[0] > 768, (sol.harmonics[0], sol.error[0])
    h_m, h_hb, gap = _marched(s, 2.905, 5e-3, "stiffness", sol)
    assert abs(h_hb - h_m) <= 1e-6 * abs(h_m)
    assert gap <= 2e-5


# --- the quarter car: tyre lift and stops -------------------------------------------------------------
def test_quarter_car_with_tyre_lift_by_harmonic_balance_against_marching():
    # 10 mm road at 14.3 Hz (the wheel hop): the tyre leaves the road once a period (its force's
    # kink max(0, .)): 1e-6 needs more than 768 harmonics (declined there before, marched)
    s = _quarter(levelling=False).variants()[0]
    f, a = 14.3, 10e-3
    sol = harmonic_balance([s], [f], a, rig="quarter", samples=256)
    assert sol.converged[0] and sol.harmonics[0] > 768, (sol.harmonics[0], sol.error[0])
    ft0 = (s.mass + s.wheel.mass) * s.load.gravity
    assert np.min(sol.signals["tyre_force"][0]) <= -ft0 * (1 - 1e-12)  # the tyre is off the road
    h_m, h_hb, gap = _marched(s, f, a, "quarter", sol)
    assert abs(h_hb - h_m) <= 1e-6 * abs(h_m)
    assert gap <= 2e-5


def test_quarter_car_on_its_stops_by_harmonic_balance_against_marching():
    # 30 mm road at 4.68 Hz: the spring reaches a stop every period (contact smoothed to C1 over
    # the first mm, model.force_elements)
    s = _quarter("cr1e-8", levelling=False).variants()[0]
    f, a = 4.68, 30e-3
    sol = harmonic_balance([s], [f], a, rig="quarter", samples=256)
    assert sol.converged[0], (sol.harmonics[0], sol.error[0])
    assert np.max(np.abs(sol.signals["stop_force"][0])) > 0.0
    h_m, h_hb, gap = _marched(s, f, a, "quarter", sol)
    assert abs(h_hb - h_m) <= 1e-6 * abs(h_m)
    assert gap <= 2e-5


def test_tyre_lift_beyond_the_harmonics_allowed_is_declined():
    # with at most 96 harmonics the tyre's lift is not resolved to 1e-6: harmonic balance declines
    # (it never returns the under-resolved period); the quarter car marches on the compiled engine
    s = _quarter(levelling=False).variants()[0]
    sol = harmonic_balance([s], [14.3], 10e-3, rig="quarter", options=HarmonicOptions(max_harmonics=96))
    assert not sol.converged[0] and sol.error[0] > 1e-6
    pytest.importorskip("numba")
    pytest.importorskip("sksundae")
    assert simulate.engine_for(NonlinearModel(s, "quarter").core, SolverOptions(), np.arange(3.0)) == "compiled"


def test_a_declined_point_is_marched_on_the_compiled_engine(monkeypatch):
    pytest.importorskip("numba")
    pytest.importorskip("sksundae")
    seen = []
    real = simulate.engine_for
    monkeypatch.setattr(simulate, "engine_for", lambda *a, **k: seen.append(real(*a, **k)) or seen[-1])
    capped = SteadyStateOptions(harmonic=HarmonicOptions(max_harmonics=96))
    r = air.dynamic_stiffness(_bus_without_inertance(), [11.825], amplitude=5e-3, show_progress=False, options=capped)
    assert r.method[0, 0] == "march" and seen and set(seen) == {"compiled"}


# --- the levelling valve --------------------------------------------------------------------------------
def test_sensed_height_is_the_lag_of_the_height():
    lv = _quarter().levelling  # a lag of 0.5 s, dead band 3 mm
    f, a, N = 0.3, 4e-3, 64
    z = 0.13 + 1e-3 + a * np.sin(2 * np.pi * np.arange(N) / N)
    h = sensed_height(lv, z, 0.13, f)
    wt = 2 * np.pi * f * lv.delay
    # the lag's periodic response: the mean passes, the sine is scaled by 1 / (1 + j w tau)
    assert h.size == 4 * N and np.isclose(np.mean(h), 1e-3, rtol=1e-12)
    assert np.isclose(first_harmonic(h), -1j * a / (1 + 1j * wt), rtol=1e-12)
    dead = dataclasses.replace(lv, delay_kind="dead_time")  # six lags of delay / 6
    assert np.isclose(first_harmonic(sensed_height(dead, z, 0.13, f)), -1j * a / (1 + 1j * wt / 6) ** 6, rtol=1e-12)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_inside_the_dead_band_harmonic_balance_is_the_closed_valve():
    # 2 mm on the stiffness rig: the sensed height stays inside the 3 mm dead band, the valve is
    # exactly shut, and the response is the spring's without the valve, by harmonic balance
    f = [0.2, 2.0]
    with_valve = air.dynamic_stiffness(_quarter(), f, amplitude=2e-3, show_progress=False)
    without = air.dynamic_stiffness(_quarter(levelling=False), f, amplitude=2e-3, show_progress=False)
    assert np.all(with_valve.method == "harmonic") and not with_valve.failures
    assert np.array_equal(with_valve.response, without.response)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_a_solution_leaving_the_dead_band_is_declined_not_returned():
    # 5 mm at 0.1 Hz: the lag passes 95 % (4.8 mm > 3 mm): the valve would open each period, so
    # the closed-valve solution (harmonic balance's, and the march's) is not the suspension's
    s = _quarter()
    r = air.dynamic_stiffness(s, [0.1, 3.0], amplitude=5e-3, show_progress=False)
    assert np.isnan(r.response[0, 0]) and r.method[0, 0] == ""
    assert r.method[0, 1] == "harmonic" and np.isfinite(r.response[0, 1])
    assert len(r.failures) == 1 and "levelling valve would open" in r.failures[0].reason
    assert "4.77 mm" in r.failures[0].reason and "dead band of 3 mm" in r.failures[0].reason
    with pytest.raises(SimulationError, match="levelling valve would open"):
        air.dynamic_stiffness(s, [0.1], amplitude=5e-3, show_progress=False, on_failure="raise")
    # the march fallback is checked as well (it also holds the valve shut)
    march = air.dynamic_stiffness(s, [0.1, 3.0], amplitude=5e-3, show_progress=False,
                                  options=SteadyStateOptions(method="march"))
    assert np.isnan(march.response[0, 0]) and "levelling valve would open" in march.failures[0].reason


def test_dead_band_excursion_without_a_valve_or_with_nan():
    s = _quarter()
    assert dead_band_excursion(s.replace(levelling=None), np.full(8, 0.2), 1.0) == -np.inf
    assert np.isnan(dead_band_excursion(s, np.full(8, np.nan), 1.0))
