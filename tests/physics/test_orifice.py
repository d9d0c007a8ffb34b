"""The ISO 6358 orifice flow law (``law = "orifice"``): against ISO 6358-1's formula, written out
here from the standard (not from the code), choked and subsonic, both directions; analytic
derivatives against finite differences; smooth through equal pressures; the config keys and their
errors; harmonic balance against time marching on the paper's suspension with an orifice."""

from __future__ import annotations

import math

import numpy as np
import pytest

import airspring as air
from airspring.physics.flow import flow_law
from airspring.physics.orifice import LAMINAR_BAND, OrificeFlow

T0, RHO0 = 293.15, 1.185  # ISO 6358 / ISO 8778 standard reference atmosphere
C = 2.5e-8               # 2.5 dm^3/(s bar) [m^3/(s Pa)]
B = 0.3


def iso6358(C, b, m, p1, p2, T1):
    """ISO 6358-1:2013: q_m = C rho0 p1 sqrt(T0/T1) (choked, p2/p1 <= b), times
    [1 - ((p2/p1 - b)/(1 - b))^2]^m when subsonic."""
    r = p2 / p1
    q = C * RHO0 * p1 * math.sqrt(T0 / T1)
    return q if r <= b else q * (1.0 - ((r - b) / (1.0 - b)) ** 2) ** m


def _law(b=B, m=0.5, T=293.15):
    return OrificeFlow(C, b, m, T)


def test_registered_under_its_name():
    assert flow_law("orifice") is OrificeFlow
    assert "orifice" in air.FLOW_LAWS.names()


@pytest.mark.parametrize("r", [0.05, 0.2, 0.3, 0.31, 0.45, 0.6, 0.8, 0.95, 0.99, 0.998])
@pytest.mark.parametrize("b, m", [(0.3, 0.5), (0.0, 0.5), (0.45, 0.65), (0.2, 1.0)])
def test_equals_iso_6358_outside_the_laminar_band(r, b, m):
    p1, T1 = 6.0e5, 313.15
    law = _law(b, m, 293.15)
    want = iso6358(C, b, m, p1, r * p1, T1)
    mdot = law.mass_flow(p1, r * p1, (), T=T1)[0]
    assert mdot == pytest.approx(want, rel=1e-13)
    # the other direction: the same flow, negative; the law's own temperature when T is not given
    assert law.mass_flow(r * p1, p1)[0] == pytest.approx(-iso6358(C, b, m, p1, r * p1, 293.15), rel=1e-13)


def test_choked_flow_is_the_sonic_conductance_at_the_reference_state():
    # 2.5 dm^3/(s bar) at 6 bar, choked, at the reference temperature: 2.5e-8 * 1.185 * 6e5 kg/s
    mdot, d_up, d_dn, _, _ = _law().mass_flow(6.0e5, 1.0e5)
    assert mdot == pytest.approx(0.017775, rel=1e-12)
    assert d_dn == 0.0 and d_up == pytest.approx(C * RHO0, rel=1e-12)


def _fd(fun, x, h):
    return (fun(x + h) - fun(x - h)) / (2 * h)


@pytest.mark.parametrize("r", [0.1, 0.5, 0.9, 0.99, 0.9995, 0.99999, 1.0 - 0.5 * LAMINAR_BAND])
@pytest.mark.parametrize("sign", [1, -1])
def test_derivatives_by_finite_differences(r, sign):
    law, T = _law(), 330.0
    p_hi, p_lo = 5.0e5, r * 5.0e5
    pu, pd = (p_hi, p_lo) if sign > 0 else (p_lo, p_hi)
    mdot, d_up, d_dn, d_q, d_T = law.mass_flow(pu, pd, (), T=T)
    h = 1e-3 * (p_hi - p_lo) if r < 1 else 1.0
    h = min(h, 0.05)
    scale = abs(C * RHO0) * 4  # a slope's natural size [kg/(s Pa)]
    assert d_up == pytest.approx(_fd(lambda x: law.mass_flow(x, pd, (), T=T)[0], pu, h), rel=1e-6, abs=1e-9 * scale)
    assert d_dn == pytest.approx(_fd(lambda x: law.mass_flow(pu, x, (), T=T)[0], pd, h), rel=1e-6, abs=1e-9 * scale)
    assert d_T == pytest.approx(_fd(lambda x: law.mass_flow(pu, pd, (), T=x)[0], T, 1e-3), rel=1e-7)
    assert d_q == ()


def test_smooth_through_equal_pressures():
    law, P = _law(), 4.0e5
    dp = np.linspace(-3 * LAMINAR_BAND * P, 3 * LAMINAR_BAND * P, 2001)
    mdot, d_up, d_dn, _, _ = law.mass_flow(P + 0.5 * dp, P - 0.5 * dp)
    assert mdot[1000] == 0.0 and np.all(np.diff(mdot) > 0)           # zero, increasing
    assert np.allclose(mdot, -mdot[::-1], rtol=1e-12, atol=0)       # odd: both directions alike
    slope = 0.5 * (d_up - d_dn)                                      # d mdot / d dp
    assert np.all(np.isfinite(slope)) and np.all(slope > 0)
    # C1: the slope is continuous (no jump between neighbours beyond the grid's own change),
    # at zero, at the band's edges, and it is the cubic's a there
    jumps = np.abs(np.diff(slope)) / slope.max()
    assert jumps.max() < 5e-3
    K = C * RHO0
    assert slope[1000] == pytest.approx(K * law.cubic_a, rel=1e-12)
    # the exact ISO law's slope goes to infinity at equal pressures; the band caps it
    assert slope.max() == pytest.approx(slope[1000], rel=1e-12)
    # continuous at the band's edge: value and slope of the cubic equal the ISO law's there
    u = law.band
    lo = law.mass_flow(P, P * (1 - u * (1 - 1e-12)))
    hi = law.mass_flow(P, P * (1 - u * (1 + 1e-12)))
    assert lo[0] == pytest.approx(hi[0], rel=1e-9) and lo[1] == pytest.approx(hi[1], rel=1e-8)


def test_band_capped_for_a_critical_ratio_near_one():
    law = _law(b=0.9995)
    assert law.band == pytest.approx(0.5 * (1 - 0.9995))
    P = 3e5
    assert law.mass_flow(P, 0.999 * P)[0] == pytest.approx(iso6358(C, 0.9995, 0.5, P, 0.999 * P, 293.15), rel=1e-13)


def test_batch_arrays_and_floats_agree():
    laws = [OrificeFlow(C, b, 0.5, 293.15) for b in (0.2, 0.3, 0.5)]
    stacked = OrificeFlow.stack(laws)
    pu, pd = np.array([4e5, 2e5, 3e5]), np.array([3.9e5, 3e5, 3e5 * (1 - 1e-4)])
    out = stacked.mass_flow(pu, pd)
    for i, law in enumerate(laws):
        one = law.mass_flow(float(pu[i]), float(pd[i]))
        assert isinstance(one[0], float)
        for a, b in zip(out[:3], one[:3]):
            assert a[i] == pytest.approx(b, rel=1e-14)


# --- the config ------------------------------------------------------------------------------------
def _config(extra: str) -> str:
    import re

    from airspring.config import preset_text

    text = re.sub(r"\[pipes\.[^\]]+\]\n(?:[^\[\n].*\n|\n)*", "", preset_text("nieto2008"))
    return text + '\n[pipes.valve]\nlaw = "orifice"\n' + extra


@pytest.mark.parametrize("given", ['"2.5 dm^3/(s*bar)"', '"2.5 L/(s*bar)"', '"2.5e-8 m^3/(s*Pa)"'])
def test_config_reads_the_sonic_conductance(given):
    import tomllib

    from airspring.config import parse_config
    from airspring.config.toml_writer import suspension_to_toml

    s = parse_config(tomllib.loads(_config(f"sonic_conductance = {given}\ncritical_pressure_ratio = 0.3\n")))
    p = dict(s.pipe.parameters)
    assert p["sonic_conductance"] == pytest.approx(2.5e-8, rel=1e-12)
    assert p["critical_pressure_ratio"] == 0.3
    law = flow_law(s.pipe.law).from_pipe(s.pipe, s.gas)
    assert law.subsonic_index == 0.5
    assert parse_config(tomllib.loads(suspension_to_toml(s))) == s


@pytest.mark.parametrize("extra, message", [
    ('sonic_conductance = "2.5 dm^3/(s*bar)"\n', "needs pipes.valve.critical_pressure_ratio"),
    ('critical_pressure_ratio = 0.3\n', "needs pipes.valve.sonic_conductance"),
    ('sonic_conductance = "2.5 dm^3/(s*bar)"\ncritical_pressure_ratio = 1.0\n', r"critical_pressure_ratio = 1.*\[0, 1\)"),
    ('sonic_conductance = "2.5 dm^3/(s*bar)"\ncritical_pressure_ratio = -0.1\n', "critical_pressure_ratio"),
    ('sonic_conductance = "2.5 dm^3/(s*bar)"\ncritical_pressure_ratio = 0.3\nsubsonic_index = 0\n',
     r"subsonic_index = 0.*\(0, 1\]"),
    ('sonic_conductance = "2.5 mm"\ncritical_pressure_ratio = 0.3\n', "wrong units"),
    ('sonic_conductance = "2.5 dm^3/(s*bar)"\ncritical_pressure_ratio = 0.3\nlength = "1 m"\n',
     "length: not a key of flow law 'orifice'.*critical_pressure_ratio, sonic_conductance, subsonic_index"),
    ('sonic_conductance = "2.5 dm^3/(s*bar)"\ncritical_pressure_ratio = 0.3\nrestriction = "1e-8 m^3/(Pa*s)"\n',
     "restriction: not a key of flow law 'orifice'"),
])
def test_config_errors(extra, message):
    import tomllib

    from airspring.config import parse_config

    with pytest.raises(air.InputError, match=message):
        parse_config(tomllib.loads(_config(extra)))


# --- the model with an orifice ------------------------------------------------------------------------
def _suspension(C=1e-9, b=B):
    base = air.load_config("nieto2008")
    pipe = air.Pipe("valve", law="orifice", parameters={"sonic_conductance": C, "critical_pressure_ratio": b})
    return base.replace(pipes=(pipe,))


def test_linear_model_uses_the_band_conductance():
    s = _suspension()
    lm = air.LinearModel.from_suspension(s)
    law = flow_law("orifice").from_pipe(s.pipe, s.gas)
    G = 1e-9 * RHO0 * law.cubic_a  # kg/(s Pa) at the gas's 293.15 K
    m_r = s.static_pressure * s.reservoir.volume / s.gas.RT
    assert lm.W == pytest.approx(s.static_pressure / m_r * G, rel=1e-12)


def test_harmonic_balance_agrees_with_marching():
    s = _suspension()
    f = np.array([1.0])
    # the orifice's flow has a sharp turn at each reversal (the laminar band is 1e-3 of the pressure):
    # the harmonics decay slowly, so many are kept (the default tail test stops at 48, 3e-5 off at
    # 2.5 Hz; 192 harmonics: 1e-7)
    hbo = air.SteadyStateOptions(method="harmonic", harmonic=air.HarmonicOptions(harmonics=192, max_harmonics=192))
    hb = air.transmissibility(s, f, amplitude=1.5e-3, show_progress=False, options=hbo)
    march = air.transmissibility(s, f, amplitude=1.5e-3, show_progress=False,
                                 options=air.SteadyStateOptions(method="march", tolerance=1e-9,
                                                                solver=air.SolverOptions(rtol=1e-10, atol=1e-12)))
    assert np.allclose(hb.response, march.response, rtol=1e-6, atol=0)


@pytest.mark.acceptance
def test_harmonic_balance_at_the_defaults_is_right_or_declines():
    # issue 9 (regression): at the defaults the tail test on the output alone accepted 48
    # harmonics at 2.5 Hz, 1.5 mm (output tail 8.7e-10), 3e-5 off time marching; the first harmonics
    # are now compared with the solution at half the harmonics, and the engine declines (the
    # callers march) where they do not agree to 1e-6. Issue 18: with up to 768 harmonics (Newton-
    # Krylov) it reaches 1e-6 here, and agrees with marching.
    from airspring.solvers.harmonic import HarmonicOptions, harmonic_balance

    s = _suspension()
    capped = harmonic_balance([s], [2.5], 1.5e-3, rig="mass", options=HarmonicOptions(max_harmonics=48))
    assert not capped.converged[0] and capped.error[0] > 1e-6
    sol = harmonic_balance([s], [2.5], 1.5e-3, rig="mass")
    assert sol.converged[0] and sol.error[0] <= 1e-6
    auto = air.transmissibility(s, np.array([2.5]), amplitude=1.5e-3, show_progress=False)
    assert auto.method[0, 0] == "harmonic"
    march = air.transmissibility(s, np.array([2.5]), amplitude=1.5e-3, show_progress=False,
                                 options=air.SteadyStateOptions(method="march", tolerance=1e-9,
                                                                solver=air.SolverOptions(rtol=1e-10, atol=1e-12)))
    assert np.allclose(auto.response, march.response, rtol=1e-6, atol=0)
