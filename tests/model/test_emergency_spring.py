"""The emergency spring in series with the bellows (issue 21; :mod:`airspring.physics.emergency`):
the linearization against the series closed forms, the compiled assembly and the analytic Jacobian
against the Python core, a very stiff emergency spring against the suspension without it, and the
config's checks."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.config import parse_config
from airspring.errors import InputError
from airspring.model.compiled import CompiledModel, unsupported
from airspring.model.core import Model
from airspring.model.linearize import linearize
from airspring.model.vehicle import Damper, ForceElement

KE, CE = 2e6, 5e3  # a rail emergency spring: 2 MN/m, 5 kN*s/m
QUARTER = Path(__file__).resolve().parents[2] / "examples" / "quarter_car.toml"
F = np.geomspace(0.05, 50.0, 40)


def _emergency(s, ke=KE, ce=CE):
    return s.replace(forces=s.forces + (ForceElement("emergency", "emergency_spring",
                                                     (("stiffness", ke), ("damping", ce))),))


def _rig():
    return air.load_config("nieto2008-rig").with_pipe("cr1e-6")


@pytest.mark.parametrize("pipe", ["cr1e-7", "cr1e-6"])
def test_static_stiffness_is_the_series_one(pipe):
    """On the stiffness rig, K_e = K k_e / (K + k_e) to 1e-9, K the suspension's without it."""
    s = air.load_config("nieto2008-rig").with_pipe(pipe)
    K = linearize(s, "stiffness").dc_gain()
    Ke = linearize(_emergency(s), "stiffness").dc_gain()
    assert Ke == pytest.approx(K * KE / (K + KE), rel=1e-9)
    assert Ke < K


def test_dynamic_stiffness_of_a_closed_spring_is_the_series_kelvin_voigt():
    """k(jw) = K_S k_e(w) / (K_S + k_e(w)), k_e(w) = k_e + j w c_e, to 1e-9 over 0.05-50 Hz."""
    s = _rig().replace(reservoir=None, pipes=())
    ks = linearize(s, "stiffness").frequency_response(F)
    kw = KE + 2j * np.pi * F * CE
    got = linearize(_emergency(s), "stiffness").frequency_response(F)
    assert np.allclose(got, ks * kw / (ks + kw), rtol=1e-9, atol=0)


def _states(model, rng):
    u = model.equilibrium()[0] + model.scales()[0] * rng.normal(size=model.n) * 0.05
    u[model.layout.index("emergency.d")] = 2e-3 * rng.normal()
    return u


@pytest.mark.parametrize("rig", ["mass", "stiffness", "quarter", "ports"])
def test_compiled_assembly_and_jacobian_match_the_core(rig):
    """Rates and d(rates)/d(u, e, edot) of the compiled assembly to 1e-12 of the Python core, and
    the core's analytic Jacobian against central differences, with a damper (the quarter car: its
    own damper and stops)."""
    name = {"mass": "nieto2008", "stiffness": "nieto2008-rig", "quarter": str(QUARTER), "ports": "nieto2008"}[rig]
    s = air.load_config(name).with_pipe("cr1e-6")
    if rig == "ports":  # the vehicle's rig: the spring's ends as states, no mass of its own
        s = s.without_mass()
    s = _emergency(s.replace(damper=Damper(coefficient=3000.0)) if rig != "quarter" else s)
    model = Model([s], rig)
    assert model.state_names[-1] == "emergency.d"
    assert unsupported(model) is None
    cm = CompiledModel(model)
    rng = np.random.default_rng(21)
    for _ in range(4):
        u = _states(model, rng)
        if rig == "quarter":
            u[:4] = 0.01 * rng.normal(size=4)
        elif rig in ("mass", "ports"):
            u[0] = 0.01 * rng.normal()
        e, ed = 0.01 * rng.normal(), 0.3 * rng.normal()
        ev = model.evaluate(u[None], np.array([e]), edot=np.array([ed]), jacobian=True, want_signals=False)
        rate = ev.input_rate_jacobian[0] if ev.input_rate_jacobian is not None else np.zeros(model.n)
        J_ref = np.column_stack([ev.jacobian[0], ev.input_jacobian[0], rate])
        r, J = cm.evaluate(u, e, ed, jacobian=True)
        r_ref = ev.rates[0]
        assert np.all(np.abs(r - r_ref) <= 1e-12 * np.abs(r_ref) + 1e-14 * np.abs(r_ref).max())
        row = 1e-13 * np.abs(J_ref).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs(J - J_ref) <= 1e-12 * np.abs(J_ref) + row)
        sc = model.scales()[0]
        fd = np.empty((model.n, model.n))
        for j in range(model.n):
            h = 1e-6 * sc[j]
            up, um = u.copy(), u.copy()
            up[j] += h
            um[j] -= h
            fd[:, j] = (model.rhs(up[None], np.array([e]))[0] - model.rhs(um[None], np.array([e]))[0]) / (2 * h)
        Jq = model.evaluate(u[None], np.array([e]), jacobian=True, want_signals=False).jacobian[0]
        tol = 1e-6 * np.abs(Jq).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs(fd - Jq) <= 1e-5 * np.abs(Jq) + tol)


def test_the_bellows_height_carries_the_volume_and_the_dampers_the_units():
    """z_a = z + delta_e: the spring's volume is V(z + delta_e); the signal z stays the unit's."""
    s = _emergency(_rig().replace(damper=Damper(coefficient=3000.0)))
    model = Model([s], "stiffness")
    u = model.equilibrium()
    u[0, model.layout.index("emergency.d")] = 4e-3
    sig = model.evaluate(u, np.array([0.0])).signals
    z0 = s.spring.height
    assert sig["z"][0] == pytest.approx(z0, abs=1e-15)
    assert sig["volume"][0] == pytest.approx(s.spring.volume + s.spring.volume_slope * 4e-3, rel=1e-14)
    assert sig["emergency_deflection"][0] == 4e-3


def test_a_very_stiff_emergency_spring_recovers_the_suspension_without_it():
    """k_e = 1e12 N/m: the dynamic stiffness within 1e-6 of today's (the series correction K/k_e ~ 6e-8),
    and a marched 10 mm step's displacement within 1e-5 of its peak."""
    s = _rig()
    a = linearize(s, "stiffness").frequency_response(F)
    b = linearize(_emergency(s, ke=1e12, ce=1e3), "stiffness").frequency_response(F)
    assert np.allclose(b, a, rtol=1e-6, atol=0)
    m = air.load_config("nieto2008").with_pipe("cr1e-6")
    ex = air.Step(size=0.01, rise_time=0.02)
    r0 = air.simulate(m, ex, 1.0, rig="mass")
    r1 = air.simulate(_emergency(m, ke=1e12, ce=1e3), ex, 1.0, rig="mass")
    assert np.max(np.abs(r1.x - r0.x)) <= 1e-5 * np.max(np.abs(r0.x))


def test_config_reads_the_table_and_names_bad_keys():
    text = """
[spring]
height = "250 mm"
volume = "6 L"
area = "400 cm^2"
area_slope = "-0.05 m^2/m"
[load]
mass = "2039 kg"
pressure = "5 bar"
[spring.emergency]
stiffness = "2 MN/m"
damping = "5 kN*s/m"
"""
    s = parse_config(tomllib.loads(text))
    (f,) = s.forces
    assert f.slot == "emergency" and dict(f.parameters) == {"stiffness": 2e6, "damping": 5e3}
    with pytest.raises(InputError, match=r"spring\.emergency\.damping = 0.*> 0.*ODE"):
        parse_config(tomllib.loads(text.replace('damping = "5 kN*s/m"', 'damping = "0 N*s/m"')))
    with pytest.raises(InputError, match=r"spring\.emergency\.damping"):
        parse_config(tomllib.loads(text.replace('damping = "5 kN*s/m"', "")))
    with pytest.raises(InputError, match=r"spring\.emergency\.stiffnes"):
        parse_config(tomllib.loads(text.replace("stiffness =", "stiffnes =")))
    with pytest.raises(InputError, match=r"spring\.emergency\.law = 'maxwell'.*its own law"):
        parse_config(tomllib.loads(text.replace("[spring.emergency]", '[spring.emergency]\nlaw = "maxwell"')))
    with pytest.raises(InputError, match=r"spring\.rubber\.law = 'emergency_spring'"):
        parse_config(tomllib.loads(text.replace("[spring.emergency]", '[spring.rubber]\nlaw = "emergency_spring"')))


def test_the_toml_writer_round_trips_the_emergency_spring():
    from airspring.config.toml_writer import suspension_to_toml

    s = _emergency(_rig())
    text = suspension_to_toml(s)
    assert "[spring.emergency]" in text and "emergency_spring" not in text
    assert parse_config(tomllib.loads(text)).forces == s.forces


def test_the_rail_example_puts_the_emergency_spring_in_series():
    """examples/rail_corner_emergency.toml: examples/rail_corner.toml plus [spring.emergency]; its
    unit's static stiffness on the stiffness rig is the series one, and the rail car uses it."""
    from airspring.config.vehicle_config import load_vehicle

    ex = QUARTER.parent
    plain, em = air.load_config(ex / "rail_corner.toml"), air.load_config(ex / "rail_corner_emergency.toml")
    assert em.replace(forces=()) == plain.replace(forces=())
    (f,) = em.forces
    ke = dict(f.parameters)["stiffness"]
    K = linearize(plain, "stiffness").dc_gain()
    assert linearize(em, "stiffness").dc_gain() == pytest.approx(K * ke / (K + ke), rel=1e-9)
    v, _ = load_vehicle(ex / "rail_car_emergency.toml")
    assert all(c.suspension.forces == em.forces for c in v.corners)


def test_harmonic_balance_at_small_amplitude_equals_the_linearization():
    """The closed-loop engines see the emergency spring too: harmonic balance's first-harmonic
    dynamic stiffness -F/Z at 0.1 mm, 2 Hz within 1e-6 of the linearization's."""
    from airspring.solvers.harmonic import harmonic_balance

    s = _emergency(_rig(), ke=2e5, ce=2e3)  # soft enough to matter: k_e of the order of K
    r = harmonic_balance([s], [2.0], [1e-4], rig="stiffness")
    assert r.converged[0]
    F, z = r.force[0], r.z[0]
    c = np.exp(-2j * np.pi * np.arange(F.size) / F.size)
    k = -np.sum(F * c) / np.sum((z - z.mean()) * c)
    ref = linearize(s, "stiffness").frequency_response([2.0])[0]
    assert abs(k - ref) <= 1e-6 * abs(ref)
    assert abs(ref - linearize(_rig(), "stiffness").frequency_response([2.0])[0]) > 0.1 * abs(ref)


def test_compiled_marching_agrees_with_scipy():
    """A 0.1 mm, 2 Hz sine on the stiffness rig, k_e of the order of K: the compiled engine's force
    within 1e-6 of scipy's swing (the emergency deflection's scale, 0.1 mm, sets its tolerance)."""
    from airspring.solvers.simulate import SolverOptions, simulate

    s = _emergency(_rig(), ke=2e5, ce=2e3)
    ex = air.Sine(amplitude=1e-4, frequency=2.0)
    a = simulate(s, ex, 1.0, rig="stiffness", options=SolverOptions(engine="compiled"))
    b = simulate(s, ex, 1.0, rig="stiffness", options=SolverOptions(engine="scipy"))
    swing = np.ptp(b.force)
    assert np.max(np.abs(a.force - b.force)) <= 1e-6 * swing


def test_a_run_exports_the_emergency_deflection():
    """The simulation's signals carry the emergency spring's deflection (its state ``emergency.d``),
    as the steady state's do (:data:`airspring.solvers.simulate.EXTRA_SIGNALS`)."""
    from airspring.solvers.harmonic import _EXTRA
    from airspring.solvers.simulate import EXTRA_SIGNALS

    m = _emergency(air.load_config("nieto2008").with_pipe("cr1e-6"))
    r = air.simulate(m, air.Step(size=0.005, rise_time=0.02), 0.1, rig="mass", n_points=11)
    d = r.signals["emergency_deflection"]
    assert d.shape == r.t.shape
    assert np.array_equal(d, r.states[r.state_names.index("emergency.d")])
    assert d[0] == pytest.approx(0.0, abs=1e-12) and np.abs(d).max() > 0
    assert "emergency_deflection" in EXTRA_SIGNALS and "emergency_deflection" in _EXTRA
