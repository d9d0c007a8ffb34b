"""The analyses (airspring.analysis): Carding loops, step responses, frequency responses, their
tables, plots and error messages, and atomic file writing.

Outside truth: the energy of an elliptic loop pi a^2 |k| sin(phi) with the linear model's k; an
exactly known damped sinusoid for the logarithmic decrement (Rao; docs/theory.md section 8); the fixed point
of eq. (33) at the transition frequency (docs/theory.md section 9); the static equilibrium after a step.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from matplotlib.figure import Figure

from airspring import analysis
from airspring.analysis import log_decrement, static_equilibrium
from airspring.analysis.carding import loop_energy
from airspring.config import load_config
from airspring.errors import InputError
from airspring.signals.excitation import Sampled, Step
from airspring.io.files import atomic_write
from airspring.physics.gas import Gas
from airspring.model.linear import LinearModel
from airspring.solvers.simulate import simulate

MASS_RIG = load_config("nieto2008")
STIFF_RIG = load_config("nieto2008-rig")
PIPES = [p.name for p in MASS_RIG.pipes]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _read_csv(path):
    lines = path.read_text().splitlines()
    return lines[0].split(","), [ln.split(",") for ln in lines[1:]]


@pytest.fixture(scope="module")
def card():
    """Carding loops of all four pipes at 1 mm, 1 and 10 Hz (small amplitude: near-elliptic)."""
    return analysis.carding(STIFF_RIG, [1.0, 10.0], amplitude=1e-3, show_progress=False)


@pytest.fixture(scope="module")
def steps():
    """Nonlinear and linear 2.5 mm step responses of all four pipes (paper Fig. 11's small step)."""
    return (analysis.step_response(MASS_RIG, 2.5e-3, 4.0, n_points=4001),
            analysis.step_response(MASS_RIG, 2.5e-3, 4.0, n_points=4001, model="linear"))


# --- Carding ------------------------------------------------------------------------------------
def test_loop_energy_of_an_ellipse():
    # z = z0 + a sin(th), F = F0 - |k| a sin(th + phi): -closed integral F dz = pi a^2 |k| sin(phi).
    # loop_energy is the shoelace (trapezoid) sum over the sampled polygon; a polygon of N points
    # equally spaced in th on an ellipse has exactly sin(2 pi/N) / (2 pi/N) of its area.
    a, kabs, phi, N = 5e-3, 3.0e4, math.radians(12.0), 256
    th = 2 * np.pi * np.arange(N) / N
    z = 0.13 + a * np.sin(th)
    F = 3531.6 - kabs * a * np.sin(th + phi)
    exact = math.pi * a**2 * kabs * math.sin(phi)
    polygon = exact * math.sin(2 * math.pi / N) / (2 * math.pi / N)
    assert loop_energy(z, F) == pytest.approx(polygon, rel=1e-11)  # rounding of a 256-term sum
    assert loop_energy(z, F) == pytest.approx(exact, rel=2e-4)  # the polygon's deficit, 1e-4
    assert loop_energy(z, 3531.6 - kabs * a * np.sin(th)) == pytest.approx(0.0, abs=1e-9 * exact)  # no loss
    assert loop_energy(z, 3531.6 - kabs * a * np.sin(th - phi)) < 0  # a loop run the other way


def test_carding_energy_matches_linear_model(card):
    a = card.amplitude
    for i, p in enumerate(card.pipes):
        k = LinearModel.from_suspension(STIFF_RIG.with_pipe(p).without_mass()).stiffness(card.frequency)
        expect = math.pi * a**2 * np.abs(k) * np.sin(np.angle(k))
        # at 1 mm the loop is an ellipse up to (a/74 mm)^2 ~ 2e-4, the polygon costs 1e-4: 1 %
        assert np.allclose(card.energy[i], expect, rtol=1e-2, atol=0), (p, card.energy[i], expect)
        assert np.all(card.energy[i] > 0)  # the air dissipates, it never gives energy back
        assert np.allclose(card.linear_stiffness[i], k, rtol=1e-12)


def test_carding_loss_angle_is_stiffness_phase(card):
    ds = analysis.dynamic_stiffness(STIFF_RIG, card.frequency, amplitude=card.amplitude, show_progress=False)
    # the same periodic runs reduced the same way: equal to rounding
    assert np.allclose(card.loss_angle, ds.phase_deg, rtol=0, atol=1e-9)
    assert np.allclose(card.stiffness, ds.magnitude, rtol=1e-12)
    # and close to eq. (24)'s phase: (a/L)^2 ~ 2e-4 of angles below 30 deg is < 0.01 deg
    assert np.allclose(card.loss_angle, np.degrees(np.angle(card.linear_stiffness)), rtol=0, atol=0.02)
    # loss angle and loop energy are one statement: E = pi a^2 |k| sin(phi) for the nonlinear k too
    e = math.pi * card.amplitude**2 * card.stiffness * np.sin(np.radians(card.loss_angle))
    assert np.allclose(card.energy, e, rtol=1e-3)  # polygon 1e-4 + non-elliptic 2e-4


def test_carding_loop_spans_the_amplitude(card):
    z0 = STIFF_RIG.spring.height
    assert card.height.shape == card.force.shape == (4, 2, 256)
    assert np.allclose(card.height.max(axis=2) - z0, 1e-3, rtol=1e-3)  # 256 samples of a sine
    assert np.allclose(card.height.min(axis=2) - z0, -1e-3, rtol=1e-3)


def test_carding_csv_and_dict(tmp_path):
    one = analysis.carding(STIFF_RIG.with_pipe("cr1e-6"), [2.0], amplitude=1e-3, show_progress=False)
    path = tmp_path / "card.csv"
    one.to_csv(path)
    header, rows = _read_csv(path)
    assert header == ["pipe", "height_m", "force_n"]  # one frequency: no frequency column
    assert len(rows) == 256 and all(r[0] == "cr1e-6" for r in rows)
    z = np.array([float(r[1]) for r in rows])
    assert np.array_equal(z, one.height[0, 0])  # repr() round-trips floats exactly
    d = one.to_dict()
    assert list(d["pipes"]) == ["cr1e-6"] and d["result"] == "carding"
    assert set(d["pipes"]["cr1e-6"]) == {"energy_per_cycle_j", "stiffness_n_per_m", "loss_angle_deg"}
    assert d["frequency_hz"] == [2.0] and d["pipes"]["cr1e-6"]["energy_per_cycle_j"] == [float(one.energy[0, 0])]


def test_carding_csv_several_frequencies(card, tmp_path):
    path = tmp_path / "card2.csv"
    card.to_csv(path)
    header, rows = _read_csv(path)
    assert header == ["pipe", "frequency_hz", "height_m", "force_n"]
    assert len(rows) == 4 * 2 * 256


# --- step response ------------------------------------------------------------------------------
@pytest.mark.parametrize("f_n, xi", [(2.5, 0.1), (3.054, 0.075), (2.26, 0.3)])
def test_log_decrement_on_exact_damped_sinusoid(f_n, xi):
    wn = 2 * math.pi * f_n
    wd = wn * math.sqrt(1 - xi**2)
    t = np.linspace(0.0, 3.0, 6001)
    x_f = 0.01
    x = x_f - 0.01 * np.exp(-xi * wn * t) * np.cos(wd * t)
    # successive maxima of A e^(-sigma t) cos(wd t) are exactly one damped period apart, their
    # ratio exactly e^(sigma T_d): delta and the formulas of docs/theory.md section 8 are exact; only the
    # parabolic peak refinement on 0.5 ms samples errs (measured <= 5e-7). The brief's 1e-4.
    f, z, peaks = log_decrement(t, x, x_f)
    assert f == pytest.approx(f_n, rel=1e-4)
    assert z == pytest.approx(xi, rel=1e-4)
    (t1, r1), (t2, r2) = peaks
    assert t2 - t1 == pytest.approx(2 * math.pi / wd, rel=1e-4)
    assert r1 > r2 > 0


def test_nonlinear_small_step_matches_linear_log_decrement(steps):
    nl, li = steps
    assert nl.pipes == li.pipes == PIPES
    # 2.5 mm is 3 % of V_s/kappa = 74 mm: near linear. Both estimated the same way (first two
    # peaks); measured deviations <= 0.04 % (f_n) and 1.1 % (xi). The brief's 2 %.
    assert np.allclose(nl.f_n, li.f_n, rtol=0.02)
    assert np.allclose(nl.damping_ratio, li.damping_ratio, rtol=0.02)
    # the linear model's log decrement approximates its complex pole pair (third pole aside):
    # Table 1's identified values, f_n 3.054 / 2.26 Hz, xi 0.075 / 0.102 for cr1e-8 / cr1e-5
    assert nl.linear_f_n[[0, 3]] == pytest.approx([3.054, 2.26], rel=1e-6)
    assert nl.linear_damping_ratio[[0, 3]] == pytest.approx([0.075, 0.102], rel=1e-6)
    assert np.allclose(li.f_n, li.linear_f_n, rtol=0.01)
    assert np.all(nl.air_mass_error < 1e-9)


def test_step_x_final_is_static_equilibrium_not_last_sample():
    # 1.2 s: two peaks to measure, but the oscillation has not died out yet
    res = analysis.step_response(MASS_RIG, 10e-3, 1.2, n_points=2401)
    for i, p in enumerate(res.pipes):
        assert res.x_final[i] == static_equilibrium(MASS_RIG.with_pipe(p), 10e-3)
        assert res.x_final[i] == pytest.approx(10e-3, abs=1e-12)  # conserved air: z returns to z0
    # the last samples are still away from it by > 1 um (the cr1e-7 pipe is the best damped)
    assert np.all(np.abs(res.x[:, -1] - res.x_final) > 1e-6)
    assert np.all(np.isfinite(res.f_n))


def test_step_x_final_closed_spring_polytropic():
    # a closed spring with n = 1.4: x_final from static_equilibrium (closed: any n), no reservoir
    sus = MASS_RIG.replace(reservoir=None, pipes=(), gas=Gas(polytropic_index=1.4))
    res = analysis.step_response(sus, 2.5e-3, 1.5, n_points=1501)
    assert res.x_final[0] == static_equilibrium(sus, 2.5e-3)
    # undamped: the decrement is ~0 (not exactly: nonlinear peak asymmetry, sampling)
    lm = LinearModel.from_suspension(sus)
    assert res.f_n[0] == pytest.approx(math.sqrt(lm.K_S / sus.mass) / (2 * math.pi), rel=1e-3)
    assert abs(res.damping_ratio[0]) < 1e-3


def test_step_csv_and_dict(steps, tmp_path):
    nl, _ = steps
    path = tmp_path / "step.csv"
    nl.to_csv(path)
    header, rows = _read_csv(path)
    assert header == ["pipe", "time_s", "x_m", "ps_pa", "pr_pa"]
    assert len(rows) == len(PIPES) * nl.t.size  # one row per pipe and time
    assert [r[0] for r in rows[:: nl.t.size]] == PIPES
    # absolute pressures: ~2 bar abs at t = 0 on the mass rig
    assert float(rows[0][3]) == pytest.approx(MASS_RIG.static_pressure, rel=0.2)
    d = nl.to_dict()
    assert [set(e) for e in d["pipes"].values()] == [{"f_n_hz", "damping_ratio", "x_final_m", "linear_f_n_hz",
                                                      "linear_damping_ratio", "air_mass_error", "regime"}] * 4
    assert list(d["pipes"]) == PIPES and d["mode"] == "mass-rig body mode"


# --- frequency responses ------------------------------------------------------------------------
@pytest.mark.parametrize("kind, mag", [("stiffness", "magnitude_n_per_m"), ("transmissibility", "magnitude")])
def test_frequency_response_csv(kind, mag, tmp_path):
    f = [0.5, 1.0, 2.0]
    fn = analysis.dynamic_stiffness if kind == "stiffness" else analysis.transmissibility
    res = fn(MASS_RIG, f, model="linear")
    path = tmp_path / f"{kind}.csv"
    res.to_csv(path)
    header, rows = _read_csv(path)
    assert header == ["pipe", "frequency_hz", mag, "phase_deg"]
    assert len(rows) == len(PIPES) * len(f)
    assert [(r[0], float(r[1])) for r in rows] == [(p, x) for p in PIPES for x in f]
    assert float(rows[0][2]) == float(res.magnitude[0, 0])
    d = res.to_dict()
    assert d["kind"] == kind and list(d["pipes"]) == PIPES


def test_linear_transmissibility_passes_through_transition_point():
    lm0 = LinearModel.from_suspension(MASS_RIG.with_pipe(PIPES[0]))
    # docs/theory.md section 9, from the definitions: w_tr = w_s sqrt(2 / (theta^2 + 1)), |X/Y| = (th^2+1)/(th^2-1)
    theta2 = lm0.K_S / lm0.K
    f_tr = math.sqrt(lm0.K_S / MASS_RIG.mass) * math.sqrt(2 / (theta2 + 1)) / (2 * math.pi)
    T_tr = (theta2 + 1) / (theta2 - 1)
    res = analysis.transmissibility(MASS_RIG, [f_tr], model="linear")
    assert res.f_transition == pytest.approx([f_tr] * 4, rel=1e-12)
    # every pipe's eq. (30) passes through the same point, whatever C_r (rounding only)
    assert np.allclose(res.magnitude[:, 0], T_tr, rtol=1e-10)
    for p in PIPES:
        assert LinearModel.from_suspension(MASS_RIG.with_pipe(p)).transmissibility_at_transition == pytest.approx(
            T_tr, rel=1e-12)
    # ... and it is a crossing: below it the smallest C_r transmits least, above it the largest
    lo = analysis.transmissibility(MASS_RIG, [0.9 * f_tr], model="linear").magnitude[:, 0]
    hi = analysis.transmissibility(MASS_RIG, [1.1 * f_tr], model="linear").magnitude[:, 0]
    assert np.argmin(lo) == 0 and np.argmin(hi) == 3


# --- plots --------------------------------------------------------------------------------------
def _check_png(path, out):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 2000  # a real, non-empty image
    fig, axes = out
    assert isinstance(fig, Figure)
    assert axes is not None
    assert [p.name for p in path.parent.iterdir() if p.name.startswith(".")] == []  # no temp files


def test_plots_write_png(card, steps, tmp_path):
    fr = analysis.transmissibility(MASS_RIG, np.geomspace(0.5, 7, 20), model="linear")
    _check_png(tmp_path / "tr.png", fr.plot(tmp_path / "tr.png"))
    _check_png(tmp_path / "tr_grid.png", fr.plot(tmp_path / "tr_grid.png", layout="grid"))
    ds = analysis.dynamic_stiffness(STIFF_RIG, np.geomspace(0.1, 25, 20), model="linear")
    _check_png(tmp_path / "k.png", ds.plot(tmp_path / "k.png"))
    _check_png(tmp_path / "card.png", card.plot(tmp_path / "card.png"))
    _check_png(tmp_path / "step.png", steps[0].plot(tmp_path / "step.png"))
    _check_png(tmp_path / "stepn.png", steps[0].plot(tmp_path / "stepn.png", normalized=True))


def test_simulation_result_plot_writes_png(tmp_path):
    # (was a bug: SimulationResult.plot took no path and silently wrote nothing)
    res = simulate(MASS_RIG.with_pipe("cr1e-6"), Step(2.5e-3), 1.0, n_points=201)
    out = res.plot(tmp_path / "sim.png")
    _check_png(tmp_path / "sim.png", out)


def test_simulation_plot_gauge_pressure_uses_configured_atmosphere():
    # (was a bug: the plot subtracted a hard-coded 101325 Pa)
    sus = MASS_RIG.with_pipe("cr1e-6").replace(gas=Gas(atmospheric_pressure=90000.0))
    res = simulate(sus, Sampled((0.0, 0.5), (0.0, 0.0)), 0.5, n_points=51)  # at rest
    fig, (a1, a2) = res.plot()
    # the first line of the pressure panel is P_s - p_atm in bar: the 1 bar gauge of the load
    # (the bug draws (P_s - 101325 Pa) = 0.887 bar); rounding only
    assert np.allclose(a2.lines[0].get_ydata(), sus.gauge_pressure / 1e5, rtol=1e-12)


# --- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize("call, match", [
    (lambda: analysis.dynamic_stiffness(STIFF_RIG, [1.0], amplitude=-1e-3), r"amplitude = -0\.001 m: must be > 0"),
    (lambda: analysis.transmissibility(MASS_RIG, [1.0], amplitude=-1e-3), r"amplitude = -0\.001 m"),
    (lambda: analysis.carding(STIFF_RIG, [1.0], amplitude=-1e-3), r"amplitude = -0\.001 m"),
    (lambda: analysis.dynamic_stiffness(STIFF_RIG, [1.0, 0.0]), r"^frequency = 0(\.0)? Hz: must be > 0$"),
    (lambda: analysis.transmissibility(MASS_RIG, [-2.0], model="linear"), r"^frequency = -2(\.0)? Hz: must be > 0$"),
    (lambda: analysis.carding(STIFF_RIG, [0.0]), r"^frequency = 0(\.0)? Hz: must be > 0$"),
    (lambda: analysis.dynamic_stiffness(STIFF_RIG, [1.0], model="foo"), r"model = 'foo'.*'linear' or 'nonlinear'"),
    (lambda: analysis.step_response(MASS_RIG, model="foo"), r"model = 'foo'"),
    (lambda: analysis.transmissibility(STIFF_RIG, [1.0]), r"transmissibility needs a sprung mass.*load\.mass"),
    (lambda: analysis.transmissibility(STIFF_RIG, [1.0], model="linear"), r"load\.mass"),
    (lambda: analysis.step_response(STIFF_RIG), r"step response needs a sprung mass.*load\.mass"),
    (lambda: analysis.step_response(MASS_RIG, 0.0), r"size = 0 m"),
    (lambda: static_equilibrium(STIFF_RIG.with_pipe("cr1e-6")), r"load\.mass"),
], ids=["amp-stiff", "amp-trans", "amp-card", "f0-stiff", "fneg-trans", "f0-card", "model-stiff",
        "model-step", "nomass-trans", "nomass-trans-linear", "nomass-step", "size0-step", "nomass-equilibrium"])
def test_bad_input_raises_input_error(call, match):
    with pytest.raises(InputError, match=match):
        call()


# --- atomic writes ------------------------------------------------------------------------------
def test_atomic_write_keeps_target_on_failure(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("old content\n")
    with pytest.raises(RuntimeError, match="disk full"):
        with atomic_write(target) as fh:
            fh.write("half a tab")
            assert target.read_text() == "old content\n"  # the target is not written in place
            raise RuntimeError("disk full")
    assert target.read_text() == "old content\n"
    assert sorted(os.listdir(tmp_path)) == ["out.csv"]  # no temporary file left
    with atomic_write(target) as fh:  # and a successful write replaces it whole
        fh.write("new\n")
    assert target.read_text() == "new\n"
    assert sorted(os.listdir(tmp_path)) == ["out.csv"]


class _FailingName:
    """A pipe name whose text fails on its n-th use: a write that breaks after some rows."""

    def __init__(self, name, fail_at):
        self.name, self.calls, self.fail_at = name, 0, fail_at

    def __str__(self):
        self.calls += 1
        if self.calls >= self.fail_at:
            raise OSError("simulated write failure")
        return self.name


def test_result_to_csv_is_atomic(steps, tmp_path):
    res = analysis.transmissibility(MASS_RIG, [0.5, 1.0, 2.0], model="linear")
    target = tmp_path / "tr.csv"
    res.to_csv(target)
    before = target.read_bytes()
    bomb = _FailingName("cr1e-8", fail_at=3)  # the header and two rows go out, then it fails
    res.pipes = [bomb] + res.pipes[1:]
    with pytest.raises(OSError, match="simulated write failure"):
        res.to_csv(target)
    assert bomb.calls == 3  # it did fail midway, after writing rows
    assert target.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["tr.csv"]
    # the same for a step result written to a new file: nothing appears
    nl, _ = steps
    nl.pipes = [_FailingName("cr1e-8", fail_at=100)] + list(nl.pipes[1:])
    try:
        with pytest.raises(OSError):
            nl.to_csv(tmp_path / "new.csv")
    finally:
        nl.pipes = PIPES  # the fixture is shared
    assert sorted(os.listdir(tmp_path)) == ["tr.csv"]
