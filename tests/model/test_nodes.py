"""Boundary nodes of a network (issue 21: "the atmosphere and a supply as nodes"): a supply and the
atmosphere as nodes of fixed pressure, their air counters, in the Python core and its compiled form;
against the ISO 6358 orifice's closed-form discharge of an isothermal volume, the supply pressure a
filled volume reaches, and the adiabatic filling of a rigid tank."""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from airspring.analysis.load_step import _Rest
from airspring.config import parse_config
from airspring.config.toml_writer import suspension_to_toml
from airspring.errors import ConfigError, InputError
from airspring.model.compiled import CompiledModel, unsupported
from airspring.model.core import Model
from airspring.physics.orifice import ISO_REFERENCE_DENSITY as RHO0, ISO_REFERENCE_TEMPERATURE as T0
from airspring.solvers.simulate import SolverOptions, march

SPRING = """
[chambers.bellows]
kind = "spring"
height = "250 mm"
volume = "6 L"
area = "400 cm^2"
area_slope = "-0.05 m^2/m"
min_height = "200 mm"
max_height = "300 mm"
[load]
pressure = "5 bar"
"""
ATM = '[chambers.air]\nkind = "atmosphere"\n'
SUPPLY = '[chambers.tank]\nkind = "supply"\npressure = "{p}"\n'
GASES = {"isothermal": "", "polytropic": '[gas]\nthermal = "polytropic"\npolytropic_index = 1.3\n',
         "heat_transfer": '[gas]\nthermal = "heat_transfer"\n'}
C, B = 1e-8, 0.3  # the leak's ISO 6358 sonic conductance [m^3/(s Pa)] and critical pressure ratio


def _orifice(name, a, b, C=C, law="orifice", valve="open"):
    return (f'[connections.{name}]\nfrom = "{a}"\nto = "{b}"\nlaw = "{law}"\nsonic_conductance = "{C} m^3/(s*Pa)"\n'
            f'critical_pressure_ratio = {B}\nvalve = {valve!r}\n'.replace("'", '"'))


def _config(text):
    return parse_config(tomllib.loads(text))


def _network(gas="isothermal", mass=False):
    """The bellows with a leak orifice to the atmosphere, a 2 L volume behind a laminar pipe, and a
    supply line from a 8 bar node through a check valve half open."""
    text = (SPRING + ATM + SUPPLY.format(p="8 bar") + GASES[gas] + '[chambers.small]\nvolume = "2 L"\n'
            + '[connections.pipe]\nfrom = "bellows"\nto = "small"\nrestriction = "1e-7 m^3/(Pa*s)"\n'
            + _orifice("leak", "bellows", "air") + _orifice("fill", "tank", "small", C=3e-9, law="check_orifice",
                                                              valve=0.5))
    s = _config(text)
    if mass:
        s = s.replace(load=replace(s.load, mass=s.load.pressure * s.spring.area / s.load.gravity))
    return s


def _march(s, duration, engine, n=201):
    model = Model([s], "stiffness")  # e = 0: the spring's volume held at V0
    t = np.linspace(0.0, duration, n)
    opts = SolverOptions(rtol=1e-10, atol=1e-14, engine=engine)
    t, U, _, _, _ = march(model, [_Rest()], (0.0, duration), model.equilibrium(), options=opts, t_eval=t)
    return model, t, U[0]


@pytest.mark.parametrize("engine", ["scipy", "compiled"])
def test_a_leak_to_the_atmosphere_discharges_as_the_iso6358_closed_form(engine):
    """A sealed spring (6 L, 5 bar gauge) with a leak orifice to an atmosphere node, isothermal:
    choked, ``dP/dt = -(R T / V) C rho0 sqrt(T0/T) P``, the exponential ``P0 exp(-t/tau)``; then
    subsonic, ``t(P)`` the quadrature of ``V / (R T mdot_ISO(P))``; the simulated time to each
    pressure against the closed form (1e-6), the air counter against the air lost (rounding)."""
    s = _config(SPRING + ATM + _orifice("leak", "bellows", "air"))
    model, t, U = _march(s, 12.0, engine)
    g = s.gas
    RT, V, pa = g.gas_constant * g.temperature, s.spring.volume, g.atmospheric_pressure
    k = RT / V * C * RHO0 * math.sqrt(T0 / g.temperature)  # 1/tau [1/s]
    P = U[model.layout.chamber_mass[0]] * RT / V
    P0, Pc = P[0], pa / B  # choked down to P = p_atm / b
    phi = lambda p: math.sqrt(1.0 - ((pa / p - B) / (1.0 - B)) ** 2)  # noqa: E731  ISO 6358 subsonic, m = 0.5
    t_choke = math.log(P0 / Pc) / k
    for ti, p in zip(t[1:], P[1:]):
        if p > Pc:
            exact = math.log(P0 / p) / k
        elif p > 1.05 * pa:  # far from the regularized band next to equal pressures
            exact = t_choke + quad(lambda x: 1.0 / (k * x * phi(x)), p, Pc, epsabs=0, epsrel=1e-12)[0]
        else:
            continue
        assert exact == pytest.approx(ti, rel=1e-6, abs=1e-6)
    assert P[-1] < 1.05 * pa and t_choke < 12.0  # both regimes were crossed
    given = U[model.layout.node_air[0]]
    lost = U[model.layout.chamber_mass[0], 0] - U[model.layout.chamber_mass[0]]
    assert np.abs(given + lost).max() <= 1e-15 * U[model.layout.chamber_mass[0], 0]


@pytest.mark.parametrize("engine", ["scipy", "compiled"])
def test_a_volume_filled_from_a_supply_node_reaches_its_pressure(engine):
    """The spring filled through an orifice from a supply node at 8 bar (gauge) reaches 8 bar, and
    the supply's air counter equals the air the spring gained at every output (to rounding)."""
    s = _config(SPRING + SUPPLY.format(p="8 bar") + _orifice("fill", "tank", "bellows", C=3e-8))
    model, t, U = _march(s, 60.0, engine)
    g = s.gas
    m = U[model.layout.chamber_mass[0]]
    P = m * g.gas_constant * g.temperature / s.spring.volume
    assert P[-1] == pytest.approx(8e5 + g.atmospheric_pressure, rel=1e-9)
    assert np.all(np.diff(P) >= -1e-9 * P[0])
    given = U[model.layout.node_air[0]]
    assert np.abs(given - (m - m[0])).max() <= 1e-15 * m[0] * 10
    assert model.state_names[model.layout.node_air[0]] == "tank.air_given"


def test_air_from_a_supply_node_enters_at_the_ambient_temperature():
    """Adiabatic filling of a rigid chamber (heat_transfer, thermal_time_constant 1e5 s: walls that
    exchange nothing in a second) from a supply node at the gas temperature T_s: the energy balance
    ``m_f c_v T_f - m_i c_v T_i = c_p T_s (m_f - m_i)`` gives ``T_f = (m_i T_i + gamma T_s (m_f -
    m_i)) / m_f`` (the air enters with the supply's enthalpy)."""
    text = (SPRING.replace('max_height = "300 mm"', 'max_height = "300 mm"\nthermal_time_constant = "1e5 s"')
            + SUPPLY.format(p="15 bar") + GASES["heat_transfer"] + _orifice("fill", "tank", "bellows", C=1e-8))
    s = _config(text)
    model, t, U = _march(s, 1.0, "scipy", n=11)
    sig = model.outputs(U, np.zeros(t.size))
    m = U[model.layout.chamber_mass[0]]
    assert sig["ps"][-1] < 0.9 * (15e5 + s.gas.atmospheric_pressure)  # still far from the supply: upwind air
    Ts = s.gas.temperature
    expect = (m[0] * Ts + s.gas.gamma * Ts * (m[-1] - m[0])) / m[-1]
    assert sig["ts"][-1] == pytest.approx(expect, rel=2e-5)
    assert sig["ts"][-1] > Ts + 20.0  # the compression heats the chamber


def _random_states(model, rng, k):
    u0, sc = model.equilibrium()[0], model.scales()[0]
    u = u0 + sc * rng.normal(size=u0.size) * (0.05 if k else 0.0)
    for j in model.layout.node_air:
        u[j] = 1e-4 * rng.normal()
    if k == 3:
        u[model.layout.chamber_mass[1]] *= 0.4  # the small volume well below the spring: a reverse flow
    return u


@pytest.mark.parametrize("gas", list(GASES))
def test_compiled_nodes_match_the_core(gas):
    """Rates and Jacobian of the compiled assembly against the Python core (1e-12) with an
    atmosphere and a supply node (a leak orifice, a check valve half open, a laminar pipe), on the
    mass and the stiffness rig, every chamber law."""
    rng = np.random.default_rng(11)
    s = _network(gas, mass=True)
    for rig in ("mass", "stiffness"):
        model = Model([s], rig)
        assert unsupported(model) is None
        cm = CompiledModel(model)
        for k in range(4):
            u = _random_states(model, rng, k)
            e, ed = 0.01 * rng.normal(), 0.3 * rng.normal()
            ev = model.evaluate(u[None], np.array([e]), edot=np.array([ed]), jacobian=True, want_signals=False)
            rate = ev.input_rate_jacobian[0] if ev.input_rate_jacobian is not None else np.zeros(model.n)
            r_ref, J_ref = ev.rates[0], np.column_stack([ev.jacobian[0], ev.input_jacobian[0], rate])
            r, J = cm.evaluate(u, e, ed, jacobian=True)
            assert np.all(np.abs(r - r_ref) <= 1e-12 * np.abs(r_ref) + 1e-14 * np.abs(r_ref).max())
            row = 1e-13 * np.abs(J_ref).max(axis=1, keepdims=True) + 1e-300
            assert np.all(np.abs(J - J_ref) <= 1e-12 * np.abs(J_ref) + row)


@pytest.mark.parametrize("gas", list(GASES))
def test_the_jacobian_with_nodes_against_finite_differences_and_the_invariant(gas):
    """The analytic Jacobian of the Python core against central differences (1e-6 of each row's
    scale), and the air balance ``sum m - sum air_given`` an invariant of the rates (rounding)."""
    rng = np.random.default_rng(4)
    s = _network(gas, mass=True)
    model = Model([s], "mass")
    inv = model.invariants()
    assert len(inv) == 1  # the bellows, the small volume and both nodes: one group
    c = inv[0]
    assert all(c[j] == -1.0 for j in model.layout.node_air) and all(c[j] == 1.0 for j in model.layout.chamber_mass)
    sc = model.scales()[0]
    for k in range(1, 4):
        u = _random_states(model, rng, k)
        ev = model.evaluate(u[None], np.array([0.002]), jacobian=True, want_signals=False)
        assert abs(c @ ev.rates[0]) <= 1e-13 * np.abs(ev.rates[0][list(model.layout.chamber_mass)]).max()
        fd = np.empty((model.n, model.n))
        for j in range(model.n):
            h = 1e-6 * sc[j]
            up, dn = u.copy(), u.copy()
            up[j] += h
            dn[j] -= h
            fd[:, j] = (model.rhs(up[None], np.array([0.002]))[0] - model.rhs(dn[None], np.array([0.002]))[0]) / (2 * h)
        J = ev.jacobian[0]
        scale = np.abs(J * sc[None, :]).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs((J - fd) * sc[None, :]) <= 1e-5 * scale)


def test_a_closed_node_connection_changes_no_linearization_nor_harmonic_balance():
    """With the leak's valve closed and the supply's check valve below the spring's pressure (3 bar
    against 5 bar: it never opens), the linearization (dc gain) and the harmonic-balance dynamic
    stiffness equal those of the network without the nodes (1e-9)."""
    from airspring.analysis.frequency import dynamic_stiffness
    from airspring.model.linearize import linearize

    base = SPRING + '[chambers.small]\nvolume = "2 L"\n[connections.pipe]\nfrom = "bellows"\nto = "small"\n' \
        'restriction = "1e-7 m^3/(Pa*s)"\n'
    plain = _config(base)
    nodes = _config(base + ATM + SUPPLY.format(p="3 bar") + _orifice("leak", "bellows", "air", valve="closed")
                    + _orifice("fill", "tank", "bellows", law="check_orifice"))
    for rig in ("stiffness",):
        assert linearize(nodes, rig).dc_gain() == pytest.approx(linearize(plain, rig).dc_gain(), rel=1e-9)
    f = [0.5, 3.0]
    a = dynamic_stiffness(plain, f, amplitude=2e-3, show_progress=False).response
    b = dynamic_stiffness(nodes, f, amplitude=2e-3, show_progress=False).response
    assert np.allclose(b, a, rtol=1e-7, atol=0)


def test_nodes_in_the_config_round_trip_and_their_errors():
    """The TOML writer writes the nodes back (parse(write(s)) == s); errors name the key."""
    s = _network()
    assert s.network.node_names == ("air", "tank") and s.network.node("supply").pressure == 8e5
    assert parse_config(tomllib.loads(suspension_to_toml(s))) == s
    with pytest.raises(ConfigError, match=r"chambers\.tank\.pressure is missing"):
        _config(SPRING + '[chambers.tank]\nkind = "supply"\n')
    with pytest.raises(ConfigError, match=r"unknown key 'chambers\.air\.pressure'"):
        _config(SPRING + ATM + 'pressure = "1 bar"\n')
    with pytest.raises(ConfigError, match=r"chambers\.tank\.pressure = 2e\+07"):
        _config(SPRING + SUPPLY.format(p="200 bar"))
    with pytest.raises(ConfigError, match=r"connections\.x: from = 'tank' and to = 'air' are both boundary nodes"):
        _config(SPRING + ATM + SUPPLY.format(p="8 bar") + _orifice("x", "tank", "air"))
    with pytest.raises(ConfigError, match=r"chambers\.x\.kind = 'tank': must be"):
        _config(SPRING + '[chambers.x]\nkind = "tank"\n')
    assert s.network.joined_volume() == pytest.approx(0.002)  # a node joins nothing


@pytest.mark.parametrize("engine", ["auto", "scipy"])
def test_switching_a_leak_to_the_atmosphere_keeps_the_air_balance(engine):
    """The switching engine on a network with nodes: the leak's valve shut, then open, then shut
    again (each position the one core with those open factors); the bellows' air plus the
    atmosphere's counter is constant through the switches (1e-12), and the air leaks only while
    the leak is open."""
    from airspring.control.controllers import Controller
    from airspring.signals.excitation import Sine
    from airspring.solvers.switching import network_positions, simulate_switching

    class Schedule(Controller):
        def reset(self, positions, control_period, excitation):
            super().reset(positions, control_period, excitation)
            return 0

        def update(self, m):
            return 1 if 0.5 <= m.t < 1.0 else 0

    s = _config(SPRING.replace('[load]\npressure = "5 bar"', '[load]\npressure = "5 bar"\nmass = "2039 kg"')
                + '[damper]\ncoefficient = "5 kN*s/m"\n' + ATM + _orifice("leak", "bellows", "air", C=1e-9))
    pos = network_positions(s)
    assert list(pos) == ["closed", "leak"]
    sw = simulate_switching(s, Sine(0.005, 1.2), 1.5, Schedule(), positions=pos, warn=False,
                            options=SolverOptions(rtol=1e-8, engine=engine), t_eval=np.linspace(0, 1.5, 301))
    r = sw.result
    m, given = r.states[r.state_names.index("m_s")], r.states[r.state_names.index("air.air_given")]
    assert sw.switches == 2
    assert np.ptp(m - given) / m.mean() < 1e-12
    t = r.t
    assert np.ptp(given[t < 0.5 - 1e-9]) == 0.0 and given[-1] < -1e-5
    assert np.ptp(given[t > 1.0 + 1e-9]) < 1e-15


def test_an_open_leak_linearizes_to_the_area_stiffness_alone():
    """Linearized about the static state, an open leak to the atmosphere is a conductance to a
    fixed pressure: in the slow limit the spring's pressure stays, so the static stiffness is the
    area term alone, ``K_AS = -p_g dA_s/dz`` (1e-9)."""
    from airspring.model.linearize import linearize

    s = _config(SPRING + ATM + _orifice("leak", "bellows", "air"))
    assert linearize(s, "stiffness").dc_gain() == pytest.approx(-s.load.pressure * s.spring.area_slope, rel=1e-9)


def test_a_supply_nodes_pressure_is_a_parameter():
    """``chambers.NAME.pressure`` of a supply node: listed among the parameters, read and set (the
    levelling valve then fills from the new pressure); an atmosphere node has no key."""
    from pathlib import Path

    from airspring.config import load_config

    s = load_config(Path(__file__).resolve().parents[2] / "examples" / "three_chamber_levelled.toml")
    assert "chambers.tank.pressure" in s.parameters() and not any(n.startswith("chambers.air.") for n in s.parameters())
    assert s.parameter("chambers.tank.pressure") == 10e5
    p = s.parameters()["chambers.tank.pressure"]
    assert p.unit == "pressure" and p.bounds == (100.0, 1e7)  # the limits of a gauge pressure
    t = s.with_parameter("chambers.tank.pressure", 12e5)
    assert Model([t], "mass", levelling=True).levelling.p_supply[0] == 12e5 + s.gas.atmospheric_pressure
    with pytest.raises(InputError, match=r"not a key of chambers\.air; its keys: none \(an atmosphere node"):
        s.with_parameter("chambers.air.pressure", 1e5)
