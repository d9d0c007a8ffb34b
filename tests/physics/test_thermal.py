"""Chamber thermodynamics (issue 9, item 2): ``[gas] thermal`` = isothermal, polytropic,
adiabatic, heat_transfer, against outside truth:

* the closed spring's dynamic stiffness with heat transfer against the thermal relaxation
  formula ``K(jw) = K_AS + K_VS n(jw)``, ``n(jw) = (1 + j gamma w tau) / (1 + j w tau)``
  (derived below from the ideal gas and Newton's law of cooling, not from the code);
* its limits: tau -> 0 the isothermal law, tau -> infinity the adiabatic one;
* ``adiabatic`` = ``polytropic`` with n = gamma; the isentropic jump of a sudden step;
* mass and energy conserved through a 10 mm step: ``U(t) - U(0) = W + Q`` with
  ``U = sum m c_v T``, ``W = -int P_s dV_s``, ``Q = int Qdot`` by quadrature of a tight run;
* harmonic balance against time marching, a batch against single runs, the config keys.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pytest

import airspring as air
from airspring.config import parse_config, preset_text
from airspring.config.toml_writer import suspension_to_toml
from airspring.physics.chambers import HeatTransfer, default_wall_area
from airspring.solvers.steady import steady_states

GAMMA = 1.4


def _suspension(thermal="heat_transfer", tau_s=0.5, tau_r=2.0, closed=False, pipe=1, **gas):
    """The paper's rig (one pipe, or closed) with the chamber law ``thermal``."""
    base = air.load_config("nieto2008")
    g = air.Gas(thermal=thermal, **gas)
    ht = thermal == "heat_transfer"
    sp = dataclasses.replace(base.spring, thermal={"thermal_time_constant": tau_s} if ht else {})
    if closed:
        return base.replace(gas=g, spring=sp, reservoir=None, pipes=())
    res = dataclasses.replace(base.reservoir, thermal={"thermal_time_constant": tau_r} if ht else {})
    return base.replace(gas=g, spring=sp, reservoir=res, pipes=base.pipes[pipe:pipe + 1])


# --- the linear law: thermal relaxation ---------------------------------------------------------
def _relaxation_stiffness(s, f, tau):
    """The closed spring on the stiffness rig, by hand.

    Closed chamber of mass m, V = V0 + kappa z, A = A0 + lambda z. Ideal gas, entropy
    ``sigma = ln(P/P0) - gamma ln(rho/rho0)``: ``dP/P0 = -gamma dV/V0 + dsigma``,
    ``dT/T0 = -(gamma - 1) dV/V0 + dsigma``. Newton cooling ``m c_v T dsigma/dt = h A (T0 - T)``,
    ``tau = m c_v / (h A)``: ``s dsigma = -(dT/T0)/tau``, so ``dsigma = (gamma - 1)(dV/V0)/(1 + s tau)``
    and ``dP = -P0 (dV/V0) (1 + gamma s tau)/(1 + s tau)``. ``F = (P - p_atm) A``:
    ``-dF/dz = P0 A0 kappa n(s) / V0 - p_g lambda``.
    """
    sp = s.spring
    P0, pg = s.static_pressure, s.gauge_pressure
    jw = 2j * np.pi * np.asarray(f)
    n = (1 + GAMMA * jw * tau) / (1 + jw * tau)
    return P0 * sp.area * sp.volume_slope / sp.volume * n - pg * sp.area_slope


@pytest.mark.parametrize("tau", [0.05, 0.5, 5.0])
def test_closed_spring_dynamic_stiffness_is_the_thermal_relaxation(tau):
    s = _suspension(tau_s=tau, closed=True).without_mass()
    f = np.geomspace(1e-3, 30.0, 40)
    k = air.linearize(s, rig="stiffness").frequency_response(f)
    assert np.allclose(k, _relaxation_stiffness(s, f, tau), rtol=1e-9, atol=0)


def test_the_heat_transfer_coefficient_and_wall_area_give_tau():
    s = _suspension(closed=True).without_mass()
    sp = s.spring
    h, area = 12.0, 0.05
    s2 = s.replace(spring=dataclasses.replace(sp, thermal={"heat_transfer_coefficient": h, "wall_area": area}))
    m = s.static_pressure * sp.volume / s.gas.RT
    tau = m * s.gas.gas_constant / (GAMMA - 1) / (h * area)
    f = np.geomspace(1e-3, 10.0, 12)
    k = air.linearize(s2, rig="stiffness").frequency_response(f)
    assert np.allclose(k, _relaxation_stiffness(s2, f, tau), rtol=1e-9, atol=0)
    # the default wall: a cylinder of the spring's cross-section holding its volume
    A = sp.area
    assert default_wall_area("spring", sp.volume, A) == pytest.approx(
        2 * A + math.pi * math.sqrt(4 * A / math.pi) * sp.volume / A, rel=1e-14)
    d = (4 * 2e-3 / math.pi) ** (1 / 3)
    assert default_wall_area("reservoir", 2e-3) == pytest.approx(2 * math.pi * d * d / 4 + math.pi * d * d, rel=1e-14)


@pytest.mark.parametrize("rig", ["stiffness", "mass"])
@pytest.mark.parametrize("closed", [True, False])
def test_limits_are_the_isothermal_and_adiabatic_laws(rig, closed):
    f = np.geomspace(0.05, 25.0, 20)

    def response(s):
        return air.linearize(s if rig == "mass" else s.without_mass(), rig=rig).frequency_response(f)

    iso = response(_suspension("isothermal", closed=closed))
    adi = response(_suspension("adiabatic", closed=closed))
    fast = response(_suspension(tau_s=1e-9, tau_r=1e-9, closed=closed))
    slow = response(_suspension(tau_s=1e9, tau_r=1e9, closed=closed))
    # the deviation is (gamma - 1) w tau (fast) or (gamma - 1)/(gamma w tau) (slow): <= 1e-7, 1e-9
    assert np.allclose(fast, iso, rtol=2e-6, atol=0)
    assert np.allclose(slow, adi, rtol=2e-6, atol=0)
    assert not np.allclose(iso, adi, rtol=1e-2)


def test_adiabatic_is_polytropic_with_gamma():
    adi, pol = _suspension("adiabatic"), _suspension("polytropic", polytropic_index=GAMMA)
    ca, cp = air.Model(adi), air.Model(pol)
    u = ca.equilibrium()
    u[0, :] *= [1, 1, 1.01, 0.995]
    u[0, 1] = 0.05
    ea, ep = ca.evaluate(u, np.array([2e-3]), jacobian=True), cp.evaluate(u, np.array([2e-3]), jacobian=True)
    assert np.array_equal(ea.rates, ep.rates) and np.array_equal(ea.jacobian, ep.jacobian)
    # the isentrope by hand: P = P0 (rho/rho0)^gamma (at e = 0 the volumes are the static ones)
    P0 = adi.static_pressure
    assert ca.evaluate(u, np.zeros(1)).signals["ps"][0] == pytest.approx(P0 * 1.01 ** GAMMA, rel=1e-14)
    assert ca.evaluate(u, np.zeros(1)).signals["pr"][0] == pytest.approx(P0 * 0.995 ** GAMMA, rel=1e-14)
    with pytest.raises(air.InputError, match="adiabatic"):
        air.Gas(thermal="adiabatic", polytropic_index=1.2)
    with pytest.raises(air.InputError, match=r"polytropic_index = 1.2.*heat_transfer"):
        air.Gas(thermal="heat_transfer", polytropic_index=1.2)


def test_a_sudden_step_is_isentropic():
    """At t = 0+ of an ideal step the spring's air has been compressed isentropically:
    ``P = P0 (V0/V1)^gamma``, ``T = T0 (V0/V1)^(gamma - 1)``, its entropy state unchanged."""
    s = _suspension()
    core = air.Model(s)
    u = core.equilibrium()
    y = 10e-3
    ev = core.evaluate(u, np.array([y]))
    V0 = s.spring.volume
    V1 = V0 + s.spring.volume_slope * (-y)  # z = z0 + x - y
    assert ev.signals["ps"][0] == pytest.approx(s.static_pressure * (V0 / V1) ** GAMMA, rel=1e-13)
    assert ev.signals["ts"][0] == pytest.approx(s.gas.temperature * (V0 / V1) ** (GAMMA - 1), rel=1e-13)
    assert ev.signals["tr"][0] == pytest.approx(s.gas.temperature, rel=1e-14)


# --- the nonlinear model: conservation -------------------------------------------------------------
def _energy_terms(s, res):
    """U(t), W(t) = -int P_s dV_s, Q(t) = int Qdot from a run's states, by Simpson's rule."""
    from scipy.integrate import cumulative_simpson

    core = air.Model(s)
    L = core.layout
    U_states = res.states
    t = res.t
    n_t = t.size
    m = core.take(np.zeros(n_t, int))
    e = np.full(n_t, res.y[-1])
    ev = m.evaluate(U_states.T, e)
    cv = s.gas.gas_constant / (GAMMA - 1)
    ms, mr = U_states[L.index("m_s")], U_states[L.index("m_r")]
    Ts, Tr = ev.signals["ts"], ev.signals["tr"]
    U = cv * (ms * Ts + mr * Tr)
    dV = s.spring.volume_slope * U_states[L.index("v")]  # dV_s/dt = kappa dz/dt, dz/dt = v after the step
    power = -ev.signals["ps"] * dV
    lw = core.chamber_laws
    qdot = lw[0].hA[0] * (lw[0].T_wall[0] - Ts) + lw[1].hA[0] * (lw[1].T_wall[0] - Tr)
    W = cumulative_simpson(power, x=t, initial=0.0)
    Q = cumulative_simpson(qdot, x=t, initial=0.0)
    return U, W, Q


def test_mass_and_energy_are_conserved_through_a_10_mm_step():
    s = _suspension(tau_s=0.3, tau_r=1.0, pipe=2)
    opts = air.SolverOptions(rtol=1e-12, atol=1e-14)
    res = air.simulate(s, air.Step(10e-3), 1.0, n_points=20001, options=opts)
    assert np.max(np.abs(res.air_mass / res.air_mass[0] - 1)) < 1e-12
    U, W, Q = _energy_terms(s, res)
    err = (U - U[0]) - (W + Q)
    print(f"energy: max |error| {np.max(np.abs(err)):.3g} J = {np.max(np.abs(err)) / U[0]:.3g} U = "
          f"{np.max(np.abs(err)) / np.max(np.abs(W)):.3g} max|W|; U = {U[0]:.6g} J, max|W| = "
          f"{np.max(np.abs(W)):.4g} J, max|Q| = {np.max(np.abs(Q)):.4g} J")
    # relative to the internal energy (1e-9, the bound) and to the energy exchanged
    assert np.max(np.abs(err)) < 1e-9 * U[0]
    assert np.max(np.abs(err)) < 1e-9 * np.max(np.abs(W))
    assert np.max(np.abs(Q)) > 1e-2 * np.max(np.abs(W))  # heat is exchanged: the test is not adiabatic
    # and the temperatures relax to the wall's
    longer = air.simulate(s, air.Step(10e-3), 30.0, n_points=301)
    assert longer.ts[0] > s.gas.temperature + 1.0  # the step compressed the spring's air
    assert longer.ts[-1] == pytest.approx(s.gas.temperature, rel=1e-6)
    assert longer.tr[-1] == pytest.approx(s.gas.temperature, rel=1e-6)
    assert longer.x[-1] == pytest.approx(air.static_equilibrium(s, 10e-3), rel=1e-5)


def test_a_closed_spring_with_a_warm_wall_settles_at_the_wall_temperature():
    base = _suspension(closed=True)
    s = base.replace(gas=air.Gas(thermal="heat_transfer", parameters={"wall_temperature": 303.15}))
    core = air.Model(s)
    u = core.equilibrium()
    ev = core.evaluate(u, np.zeros(1))
    assert ev.signals["ts"][0] == pytest.approx(303.15, rel=1e-14)
    assert ev.signals["ps"][0] == pytest.approx(s.static_pressure, rel=1e-14)
    assert np.max(np.abs(ev.rates)) < 1e-9


# --- the engines ----------------------------------------------------------------------------
@pytest.mark.acceptance
@pytest.mark.parametrize("rig, amplitude", [("mass", 1.5e-3), ("stiffness", 5e-3)])
def test_harmonic_balance_agrees_with_marching(rig, amplitude):
    s = _suspension(tau_s=0.1, tau_r=0.2)
    v = [s if rig == "mass" else s.without_mass()]
    f = np.array([1.0, 4.0])
    hb = steady_states(v, f, amplitude, rig=rig)
    march = steady_states(v, f, amplitude, rig=rig, options=air.SteadyStateOptions(
        method="march", tolerance=1e-10, solver=air.SolverOptions(rtol=1e-10, atol=1e-12)))
    assert set(hb.method.ravel()) == {"harmonic"}
    k = "x" if rig == "mass" else "force"
    assert np.allclose(hb.harmonics[k], march.harmonics[k], rtol=1e-6, atol=0)


def test_small_amplitude_harmonic_balance_is_the_linearization():
    s = _suspension(tau_s=0.2, tau_r=0.5).without_mass()
    f = np.geomspace(0.05, 10, 7)
    hb = steady_states([s], f, 1e-5, rig="stiffness")
    k = -hb.harmonics["force"][0] / hb.harmonics["z"][0]
    assert np.allclose(k, air.linearize(s, rig="stiffness").frequency_response(f), rtol=1e-4, atol=0)


def test_a_batch_agrees_with_single_runs():
    designs = [_suspension(tau_s=0.2, tau_r=1.0), _suspension(tau_s=2.0, tau_r=0.3)]
    step = air.Step(5e-3)
    batch = air.simulate_batch(designs, step, 1.5, n_points=301)
    for s, rb in zip(designs, batch):
        r1 = air.simulate(s, step, 1.5, n_points=301)
        assert np.allclose(rb.x, r1.x, rtol=0, atol=1e-7 * 5e-3 * 100)
        assert np.ptp(rb.air_mass) <= 1e-12 * rb.air_mass[0]
    assert np.max(np.abs(batch[0].x - batch[1].x)) > 1e-5  # the time constants matter


def test_the_jacobian_is_exact():
    s = _suspension(tau_s=0.3, tau_r=0.7, parameters={"wall_temperature": 298.0})
    core = air.Model(s)
    u = core.equilibrium()
    u[0] *= [1, 1, 1.01, 1, 0.99, 1]
    u[0, 1], u[0, 3], u[0, 5] = 0.1, 0.004, -0.003
    e = np.array([1e-3])
    ev = core.evaluate(u, e, jacobian=True)
    sc = core.scales()[0]
    for j in range(core.n):
        h = 1e-6 * sc[j]
        up, um = u.copy(), u.copy()
        up[0, j] += h
        um[0, j] -= h
        fd = (core.rhs(up, e)[0] - core.rhs(um, e)[0]) / (2 * h)
        assert np.allclose(ev.jacobian[0, :, j], fd, rtol=1e-6, atol=1e-8 * np.max(np.abs(fd)) + 1e-300)
    # the batch path (arrays) equals the one-design path (floats)
    two = core.take(np.array([0, 0])).evaluate(np.vstack([u, u]), np.r_[e, e], jacobian=True)
    assert np.allclose(two.jacobian[0], ev.jacobian[0], rtol=1e-13, atol=0)
    assert np.allclose(two.rates[0], ev.rates[0], rtol=1e-13, atol=0)


# --- config -----------------------------------------------------------------------------------
def _text(gas="", spring="", reservoir=""):
    t = preset_text("nieto2008")
    t = t.replace("[gas]", "[gas]" + gas).replace('[reservoir]\nvolume = "2 L"', '[reservoir]\nvolume = "2 L"' + reservoir)
    return t.replace('min_height = "90 mm"', 'min_height = "90 mm"' + spring)


def test_config_keys_round_trip():
    text = _text('\nthermal = "heat_transfer"\nwall_temperature = "25 degC"', '\nthermal_time_constant = "3 s"',
                 '\nheat_transfer_coefficient = "15 W/(m^2*K)"\nwall_area = "900 cm^2"')
    s = parse_config(tomllib.loads(text))
    assert s.gas.thermal == "heat_transfer"
    assert dict(s.gas.parameters) == {"wall_temperature": pytest.approx(298.15)}
    assert dict(s.spring.thermal) == {"thermal_time_constant": 3.0}
    assert dict(s.reservoir.thermal) == {"heat_transfer_coefficient": 15.0, "wall_area": pytest.approx(0.09)}
    assert parse_config(tomllib.loads(suspension_to_toml(s))) == s
    law = air.Model(s.with_pipe("cr1e-8")).chamber_laws[1]
    assert isinstance(law, HeatTransfer) and law.hA[0] == pytest.approx(15.0 * 0.09)
    assert parse_config(tomllib.loads(_text('\nthermal = "adiabatic"'))).gas.thermal == "adiabatic"


@pytest.mark.parametrize("gas, spring, message", [
    ("", '\nthermal_time_constant = "3 s"',
     r"spring.thermal_time_constant.*chamber law 'isothermal' adds: none.*key of chamber law 'heat_transfer'"),
    ('\nwall_temperature = "25 degC"', "", r"gas.wall_temperature.*key of chamber law 'heat_transfer'"),
    ('\nthermal = "adiabatic"', '\nwall_area = "1 m^2"',
     r"chamber law 'adiabatic' adds: none.*key of chamber law 'heat_transfer'"),
    ('\nthermal = "heat_transfer"', '\nthermal_time_constant = "3 s"\nwall_area = "1 m^2"',
     "either the time constant or the wall's coefficient and area"),
    ('\nthermal = "heat_transfer"', '\nthermal_time_constant = "3 m"', "thermal_time_constant = '3 m'"),
    ('\nthermal = "heat_transfer"', '\nthermal_constant = "3 s"',
     r"chamber law 'heat_transfer' adds: heat_transfer_coefficient, thermal_time_constant, wall_area"),
])
def test_config_errors_name_the_law_and_its_keys(gas, spring, message):
    with pytest.raises(air.ConfigError, match=message):
        parse_config(tomllib.loads(_text(gas, spring)))


def test_python_api_refuses_keys_of_another_law():
    base = air.load_config("nieto2008")
    sp = dataclasses.replace(base.spring, thermal={"thermal_time_constant": 1.0})
    with pytest.raises(air.InputError, match=r"spring.thermal_time_constant: not a key of chamber law 'isothermal'"):
        base.replace(spring=sp)


def test_switching_with_a_fixed_valve_is_the_single_run():
    from airspring.control.controllers import FixedValve
    from airspring.solvers.switching import simulate_switching

    base = _suspension(tau_s=0.3, tau_r=1.0)
    s = base.replace(pipes=air.load_config("nieto2008").pipes)
    sw = simulate_switching(s, air.Sine(8e-3, 3.0), 2.0, FixedValve("cr1e-8"), warn=False).result
    r = air.simulate(s.with_pipe("cr1e-8"), air.Sine(8e-3, 3.0), 2.0, t_eval=sw.t,
                     options=air.SolverOptions(rtol=1e-9, atol=1e-12))
    assert np.max(np.abs(sw.x - r.x)) < 1e-7 * 8e-3 * 100
    assert np.allclose(sw.ts, r.ts, rtol=1e-6, atol=0)
    assert np.ptp(sw.air_mass) <= 1e-12 * sw.air_mass[0]


def test_the_closed_forms_read_the_index_of_the_law():
    """The design search's closed forms (eqs. 25-29) take n from the chamber law: gamma for
    adiabatic (gas.polytropic_index stays 1), and refuse heat_transfer (frequency-dependent)."""
    from airspring.physics.chambers import chamber_index

    P = 2.0e5
    assert chamber_index(air.Gas(), P) == pytest.approx(1.0, rel=1e-14)
    assert chamber_index(air.Gas(polytropic_index=1.2), P) == pytest.approx(1.2, rel=1e-14)
    assert chamber_index(air.Gas(thermal="adiabatic"), P) == pytest.approx(GAMMA, rel=1e-14)
    with pytest.raises(air.InputError, match="heat_transfer.*has states"):
        chamber_index(air.Gas(thermal="heat_transfer"), P)
    lm = air.LinearModel.from_suspension(_suspension("adiabatic"))
    sp, P0 = _suspension("adiabatic").spring, _suspension("adiabatic").static_pressure
    assert lm.K_VS == pytest.approx(GAMMA * P0 * sp.area * sp.volume_slope / sp.volume, rel=1e-12)
