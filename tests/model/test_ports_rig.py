"""The ports rig (issue 21): every spring of a network driven through its own states ``d_k, w_k``,
``dw_k/dt = F_k`` (its unit force: air and its own force elements), in the Python core and the
compiled assembly; force elements on a further spring (model.network.SpringChamber)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.model.compiled import CompiledModel, unsupported
from airspring.model.core import Model
from airspring.model.vehicle import Damper, ForceElement, Stops

EXAMPLE = Path(__file__).parents[2] / "examples" / "linked_pair.toml"


def _pair(valve="open", elements=True, pattern=-1.0):
    """The linked pair; with ``elements``: a damper and stops on the first spring, a damper, stops
    and Berg friction on the second."""
    s = air.load_config(EXAMPLE)
    net = s.network.with_valve("link", valve).with_pattern({"right": pattern})
    if elements:
        right = replace(net.springs[0], damper=Damper(coefficient=1500.0), stops=Stops(),
                        forces=(ForceElement("friction", "berg", {"max_force": 80.0, "half_displacement": 1e-3}),))
        net = replace(net, springs=(right,))
        s = s.replace(damper=Damper(coefficient=2500.0), stops=Stops())
    return s.replace(network=net)


def _states(model, rng, scale=0.05):
    u0, sc = model.equilibrium()[0], model.scales()[0]
    return u0 + sc * scale * rng.normal(size=u0.size)


def _check_compiled(model, rng, cases=3):
    assert unsupported(model) is None
    cm = CompiledModel(model)
    for _ in range(cases):
        u, e, ed = _states(model, rng), 0.004 * rng.normal(), 0.05 * rng.normal()
        ev = model.evaluate(u[None], np.array([e]), edot=np.array([ed]), jacobian=True)
        r, J = cm.evaluate(u, e, ed, jacobian=True)
        assert np.allclose(r, ev.rates[0], rtol=1e-12, atol=1e-12 * np.abs(ev.rates[0]).max())
        ref = np.column_stack([ev.jacobian[0], ev.input_jacobian[0]])
        assert np.allclose(J[:, :model.n + 1], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
        if ev.input_rate_jacobian is not None:
            ref = ev.input_rate_jacobian[0]
            assert np.allclose(J[:, model.n + 1], ref, rtol=1e-12, atol=1e-12 * (np.abs(ref).max() + 1e-300))


def test_state_layout_and_rates_of_the_ports():
    s = _pair()
    m = Model([s], "ports")
    assert m.state_names[:4] == ("left.d", "left.w", "right.d", "right.w")
    rng = np.random.default_rng(1)
    u = _states(m, rng)
    ev = m.evaluate(u[None], np.array([0.3]), edot=np.array([7.0]), jacobian=True)
    ev0 = m.evaluate(u[None], np.array([0.0]), jacobian=True)
    assert np.array_equal(ev.rates, ev0.rates)  # the input is unused
    assert np.all(ev.input_jacobian == 0.0)
    assert ev.rates[0, 0] == u[1] and ev.rates[0, 2] == u[3]
    # F_k: the air force of spring k and its own elements (the second spring's damper at w_1)
    geo = m.spring_geometries[0]
    A1 = geo.A0 + geo.lam * u[2]
    P1 = m.chamber_laws[1].pressure(u[m.layout.chamber_mass[1]], geo.V0 + geo.kap * u[2], ())[0]
    ev_no = Model([_pair(elements=False)], "ports").evaluate(u[None, :m.n - 1], np.array([0.0]))
    assert ev_no.rates[0, 3] == pytest.approx((P1 - s.gas.atmospheric_pressure) * A1, rel=1e-12)
    assert ev.rates[0, 3] != ev_no.rates[0, 3]


def test_one_spring_on_the_ports_equals_the_mass_rig_with_a_unit_mass_and_no_gravity():
    base = air.load_config(Path(__file__).parents[2] / "examples" / "bus.toml")
    sp = replace(base.spring, min_height=base.spring.height - 0.05, max_height=base.spring.height + 0.05)
    s = base.replace(spring=sp, damper=Damper(coefficient=3000.0), stops=Stops(),
                     forces=(ForceElement("friction", "berg", {"max_force": 100.0, "half_displacement": 1e-3}),))
    ports = Model([s.without_mass()], "ports")
    mass = Model([s], "mass")
    mass.rig.M[:] = 1.0
    mass.rig.g[:] = 0.0
    assert ports.n == mass.n
    rng = np.random.default_rng(2)
    cp, cm = CompiledModel(ports), CompiledModel(mass)
    for _ in range(4):
        u = _states(ports, rng)
        a = ports.evaluate(u[None], np.array([0.0]), jacobian=True)
        b = mass.evaluate(u[None], np.array([0.0]), jacobian=True)
        assert np.allclose(a.rates, b.rates, rtol=1e-12, atol=0)
        assert np.allclose(a.jacobian, b.jacobian, rtol=1e-12, atol=1e-12 * np.abs(b.jacobian).max())
        ra, Ja = cp.evaluate(u, 0.0, 0.0, jacobian=True)
        rb, Jb = cm.evaluate(u, 0.0, 0.0, jacobian=True)
        assert np.allclose(ra, rb, rtol=1e-12, atol=0)
        assert np.allclose(Ja[:, :ports.n], Jb[:, :ports.n], rtol=1e-12, atol=1e-12 * np.abs(Jb).max())


@pytest.mark.parametrize("valve", ["open", "closed"])
def test_compiled_ports_with_elements_on_both_springs_match_the_core(valve):
    _check_compiled(Model([_pair(valve)], "ports"), np.random.default_rng(4))


def test_compiled_stiffness_rig_with_elements_on_the_further_spring_matches_the_core():
    _check_compiled(Model([_pair()], "stiffness"), np.random.default_rng(5))


@pytest.mark.parametrize("rig", ["ports", "stiffness"])
def test_analytic_jacobian_against_finite_differences(rig):
    m = Model([_pair()], rig)
    rng = np.random.default_rng(6)
    u = _states(m, rng)
    e = 0.003
    ev = m.evaluate(u[None], np.array([e]), edot=np.array([0.02]), jacobian=True)
    sc = m.scales()[0]
    ev0 = m.evaluate(u[None], np.array([e]), jacobian=True)  # rhs has edot = 0: the columns at edot = 0
    for j in range(m.n):
        h = 1e-6 * sc[j]
        up, um = u.copy(), u.copy()
        up[j] += h
        um[j] -= h
        fd = (m.rhs(up[None], np.array([e]))[0] - m.rhs(um[None], np.array([e]))[0]) / (2 * h)
        col = ev0.jacobian[0, :, j]
        assert np.allclose(fd, col, rtol=1e-5, atol=1e-6 * (np.abs(col).max() + 1e-30) + 1e-9), (rig, j)
    assert ev.jacobian.shape == (1, m.n, m.n)


def test_stiffness_rig_with_patterns_unchanged_without_further_elements():
    """The pattern network without further elements: the force is the generalized one of the air
    forces, as before the per-spring elements (same rates through the compiled kernel)."""
    s = _pair(elements=False)
    m = Model([s], "stiffness")
    u = m.equilibrium()[0]
    ev = m.evaluate(u[None], np.array([0.002]))
    A0, lam = s.spring.area, s.spring.area_slope
    r = m.spring_geometries[0]
    z = 0.002
    P = [m.chamber_laws[i].pressure(u[m.layout.chamber_mass[i]], V, ())[0]
         for i, V in enumerate((s.spring.volume + s.spring.volume_slope * z, r.V0 - r.kap * z))]
    pa = s.gas.atmospheric_pressure
    ref = (P[0] - pa) * (A0 + lam * z) - (P[1] - pa) * (r.A0 - r.lam * z)
    assert ev.signals["force"][0] == pytest.approx(ref, rel=1e-12)


def test_marching_engines_agree_on_the_ports():
    """The compiled and the scipy engines march the ports rig alike (the input unused; from the
    static state the unit masses accelerate under the springs' static forces F_k)."""
    from airspring.signals.excitation import Sine
    from airspring.solvers.simulate import NonlinearModel, SolverOptions, integrate

    m = NonlinearModel(_pair(), "ports")
    u0 = np.asarray(m.equilibrium(), float).reshape(-1)
    out = {}
    for eng in ("compiled", "scipy"):
        _, U, *_ = integrate(m, Sine(1e-3, 1.0), (0.0, 2e-3), u0, t_eval=np.linspace(0, 2e-3, 3),
                             options=SolverOptions(rtol=1e-10, atol=1e-13, engine=eng))
        out[eng] = U[:, -1]
    assert np.allclose(out["compiled"], out["scipy"], rtol=1e-7, atol=1e-12)
    assert out["scipy"][0] > 0  # the unit mass moved under the static force


def test_further_springs_elements_from_the_config(tmp_path):
    text = EXAMPLE.read_text() + "\n"
    text = text.replace("pattern = -1\n", 'pattern = -1\n[chambers.right.damper]\ncoefficient = "1500 N*s/m"\n'
                        '[chambers.right.stops]\n[chambers.right.friction]\nlaw = "berg"\nmax_force = "80 N"\n'
                        'half_displacement = "1 mm"\n')
    p = tmp_path / "pair.toml"
    p.write_text(text)
    s = air.load_config(p)
    right = s.network.springs[0]
    assert right.damper == Damper(coefficient=1500.0) and right.stops == Stops()
    assert [f.law for f in right.forces] == ["berg"]
    assert Model([s], "ports").elements.slots == ["right.damper", "right.stops", "right.friction"]
    p.write_text(text.replace('coefficient = "1500 N*s/m"', "coeff = 3"))
    with pytest.raises(air.ConfigError, match=r"chambers\.right\.damper\.coeff"):
        air.load_config(p)


def test_linearize_refuses_the_ports():
    from airspring.errors import InputError
    from airspring.model.linearize import linearize

    with pytest.raises(InputError, match="vehicle_units.from_ports"):
        linearize(_pair(), "ports")


def test_each_springs_force_is_a_signal():
    m = Model([_pair()], "ports")
    u = _states(m, np.random.default_rng(8))
    ev = m.evaluate(u[None], np.zeros(1))
    assert ev.signals["F_0"][0] == ev.rates[0, 1] == ev.signals["force"][0]
    assert ev.signals["F_1"][0] == ev.rates[0, 3]


def test_hysteresis_operators_refuse_a_further_spring():
    """Berg's exact operator follows the first spring's height: on a further spring harmonic
    balance says so (marching takes its regularized states)."""
    from airspring.errors import InputError
    from airspring.solvers.harmonic import harmonic_balance

    with pytest.raises(InputError, match="force law 'berg' of right.friction: its hysteresis operator"):
        harmonic_balance([_pair()], [3.0], 2e-3, rig="stiffness", samples=64)


def test_further_springs_elements_round_trip_through_the_toml_writer():
    import tomllib

    from airspring.config.reader import parse_config
    from airspring.config.toml_writer import suspension_to_toml

    s = _pair()
    text = suspension_to_toml(s)
    assert "[chambers.right.damper]" in text and "[chambers.right.friction]" in text
    assert parse_config(tomllib.loads(text)) == s


@pytest.mark.parametrize("run", ["simulate", "simulate_batch", "periodic_steady_state", "steady_states",
                                 "harmonic_balance"])
def test_the_analyses_refuse_the_ports(run):
    """The ports rig is the vehicle composite's building block: an analysis a user names it in
    refuses it, naming the rig and what it is for (not a run of unit masses with an unused input)."""
    from airspring.signals.excitation import Sine
    from airspring.solvers.harmonic import harmonic_balance
    from airspring.solvers.simulate import simulate, simulate_batch
    from airspring.solvers.steady import periodic_steady_state, steady_states

    s = _pair(elements=False)
    calls = {"simulate": lambda: simulate(s, Sine(1e-3, 1.0), 0.01, rig="ports"),
             "simulate_batch": lambda: simulate_batch([s], Sine(1e-3, 1.0), 0.01, rig="ports"),
             "periodic_steady_state": lambda: periodic_steady_state(s, Sine(1e-3, 1.0), rig="ports"),
             "steady_states": lambda: steady_states([s], [1.0], 1e-3, rig="ports"),
             "harmonic_balance": lambda: harmonic_balance([s], [1.0], 1e-3, rig="ports")}
    with pytest.raises(air.InputError, match=r"rig = 'ports': .*vehicle.*'mass', 'stiffness', 'quarter'"):
        calls[run]()
    from airspring.model.rigs import PortsRig, RIGS
    assert not PortsRig.analysable and all(R.analysable for k, R in RIGS.items() if k != "ports")
