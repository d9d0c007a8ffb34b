"""Flow laws laminar and pipe (issue 9) against outside truth: Moody/Colebrook friction factors,
textbook isothermal Hagen-Poiseuille flow, isothermal choking (Shapiro ch. 6), the Helmholtz
frequency of spring + pipe column + reservoir; derivatives against finite differences."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from scipy.optimize import brentq

import airspring as air
from airspring.config import parse_config
from airspring.config.toml_writer import suspension_to_toml
from airspring.model.linearize import linearize
from airspring.physics import flow
from airspring.physics.gas import sutherland_viscosity
from airspring.physics.pipe_flow import darcy_friction_factor

GAS = air.Gas()


@pytest.mark.parametrize("re, eps_d, f_ref", [
    (1e4, 0.0, 0.0309),    # Colebrook smooth (Moody chart)
    (1e5, 0.0, 0.0180),
    (1e6, 0.0, 0.0116),
    (1e5, 1e-3, 0.0222),
    (1e6, 1e-2, 0.0380),   # fully rough: von Karman 1/sqrt(f) = -2 log10(eps/3.7D)
])
def test_churchill_friction_against_colebrook(re, eps_d, f_ref):
    assert darcy_friction_factor(re, eps_d) == pytest.approx(f_ref, rel=0.02)


@pytest.mark.parametrize("re", [1.0, 10.0, 100.0, 1000.0])
def test_churchill_is_64_over_re_when_laminar(re):
    assert darcy_friction_factor(re, 1e-4) == pytest.approx(64.0 / re, rel=2e-3)


def _pipe(law="pipe", **params):
    return air.Pipe(diameter=8e-3, length=0.5, law=law, parameters=params)


def test_laminar_is_textbook_hagen_poiseuille():
    D, L, T, R = 2.7e-3, 2.0, 293.15, 287.05
    mu = float(sutherland_viscosity(T))
    law = flow.LaminarFlow.from_pipe(_pipe("laminar") if False else air.Pipe(diameter=D, length=L, law="laminar"), GAS)
    p1, p2 = 4e5, 3.9e5
    ref = math.pi * D**4 / (128 * mu * L) * (p1**2 - p2**2) / (2 * R * T)
    assert law.mass_flow(p1, p2)[0] == pytest.approx(ref, rel=1e-12)
    nieto = flow.Nieto2008Flow.from_pipe(air.Pipe(diameter=D, length=L, law="nieto2008"), GAS)
    assert nieto.mass_flow(p1, p2)[0] == pytest.approx(1.4 * ref, rel=1e-12)  # eq. 13's gamma


@pytest.mark.parametrize("minor_loss", [0.0, 1.5])
def test_pipe_equals_laminar_at_low_reynolds(minor_loss):
    p = _pipe(inertance=0.0, minor_loss=minor_loss)
    pipe = flow.PipeFlow.from_pipe(p, GAS)
    lam = flow.LaminarFlow.from_pipe(air.Pipe(diameter=8e-3, length=0.5, law="laminar"), GAS)
    p1 = 4e5
    # Re 1e-3: mdot = Re pi D mu / 4
    m_target = 1e-3 * math.pi * 8e-3 * GAS.mu / 4
    dp = m_target / (lam.coefficient * 2 * p1)
    for p2 in (p1 - dp, p1 + dp):
        m_pipe, m_lam = pipe.mass_flow(p1, p2)[0], lam.mass_flow(p1, p2)[0]
        assert m_pipe == pytest.approx(m_lam, rel=1e-9)


def test_choked_rate_equals_isothermal_choking_closed_form():
    D, L, K = 2.7e-3, 0.5, 1.5
    law = flow.PipeFlow.from_pipe(air.Pipe(diameter=D, length=L, parameters={"inertance": 0.0}), GAS)
    RT, mu, A = GAS.RT, GAS.mu, math.pi * D**2 / 4
    p1 = 4e5

    def residual(G):  # x^2 - 1 - 2 ln x = f L/D + K, x = P1 / (G sqrt(RT))  (Shapiro ch. 6)
        x = p1 / (G * math.sqrt(RT))
        return x * x - 1 - 2 * math.log(x) - (darcy_friction_factor(G * D / mu, 1.5e-6 / D) * L / D + K)

    G = brentq(residual, 1.0, p1 / math.sqrt(RT) * 0.999, xtol=1e-14, rtol=1e-14)
    m_star = G * A
    for p2 in (1.01e5, 0.5e5):
        m, d_up, d_dn, _, _ = law.mass_flow(p1, p2)
        assert m == pytest.approx(m_star, rel=1e-9)
        assert d_dn == 0.0
    p2_star = G * math.sqrt(RT)
    m_below = law.mass_flow(p1, p2_star * (1 + 1e-6))
    assert m_below[0] == pytest.approx(m_star, rel=1e-9) and abs(m_below[2]) < 1e-6 * abs(m_below[1])  # C1
    assert law.mass_flow(p2_star * 0.9, p1)[0] == pytest.approx(-m_star, rel=1e-9)  # either direction


def _fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


LAWS = {
    "nieto2008": lambda: flow.Nieto2008Flow.from_pipe(air.Pipe(diameter=4e-3, length=1.0, law="nieto2008"), GAS),
    "laminar": lambda: flow.LaminarFlow.from_pipe(air.Pipe(diameter=4e-3, length=1.0, law="laminar"), GAS),
    "pipe": lambda: flow.PipeFlow.from_pipe(air.Pipe(diameter=4e-3, length=1.0, parameters={"inertance": 0.0}), GAS),
}


@pytest.mark.parametrize("name", sorted(LAWS))
@pytest.mark.parametrize("p1, p2", [(4e5, 3.999e5), (4e5, 3.5e5), (3e5, 4e5), (4e5, 1.2e5), (2e5, 2e5)])
def test_mass_flow_derivatives(name, p1, p2):
    law, T = LAWS[name](), 310.0
    m, d1, d2, _, dT = law.mass_flow(p1, p2, (), T)
    assert m == pytest.approx(law.mass_flow(p1, p2, (), T)[0])
    scale = abs(d1) + abs(d2)
    # the step is small: pipe flow through 4 mm x 1 m is nonlinear at a few Pa (Re ~ 10 per Pa)
    assert d1 == pytest.approx(_fd(lambda x: law.mass_flow(x, p2, (), T)[0], p1, 1e-2), rel=1e-5, abs=1e-6 * scale)
    assert d2 == pytest.approx(_fd(lambda x: law.mass_flow(p1, x, (), T)[0], p2, 1e-2), rel=1e-5, abs=1e-6 * scale)
    assert dT == pytest.approx(_fd(lambda x: law.mass_flow(p1, p2, (), x)[0], T, 1e-3), rel=1e-5,
                               abs=1e-9 * abs(m) + 1e-20)
    assert law.mass_flow(p1, p2)[0] == pytest.approx(law.mass_flow(p1, p2, (), GAS.temperature)[0], rel=1e-12)


INERT = {
    "laminar": lambda: flow.LaminarInertanceFlow.from_pipe(
        air.Pipe(diameter=4e-3, length=1.0, law="laminar", parameters={"inertance": 1.0}), GAS),
    "pipe": lambda: flow.PipeInertanceFlow.from_pipe(air.Pipe(diameter=4e-3, length=1.0), GAS),
}


@pytest.mark.parametrize("name", sorted(INERT))
@pytest.mark.parametrize("p1, p2", [(4e5, 3.999e5), (4e5, 3.5e5), (3e5, 4e5), (4e5, 1.2e5)])
def test_inertance_rates_derivatives_and_steady_state(name, p1, p2):
    law, T = INERT[name](), 305.0
    m_ss = law.steady_flow(p1, p2, T)[0]
    r = law.state_rates(p1, p2, (m_ss,), T)
    assert abs(r[0][0]) <= 1e-9 * abs(p1 - p2) / law.inductance  # steady state = the law without inertance
    m = 0.7 * m_ss + 1e-4
    r, r1, r2, rq, rT = law.state_rates(p1, p2, (m,), T)
    f = lambda a, b, q, t: law.state_rates(a, b, (q,), t)[0][0]
    sc = abs(r1[0]) + abs(r2[0])
    assert r1[0] == pytest.approx(_fd(lambda x: f(x, p2, m, T), p1, 1e-2), rel=1e-5, abs=1e-6 * sc)
    assert r2[0] == pytest.approx(_fd(lambda x: f(p1, x, m, T), p2, 1e-2), rel=1e-5, abs=1e-6 * sc)
    assert rq[0][0] == pytest.approx(_fd(lambda x: f(p1, p2, x, T), m, 1e-7 * abs(m)), rel=1e-5)
    assert rT[0] == pytest.approx(_fd(lambda x: f(p1, p2, m, x), T, 1e-3), rel=1e-5, abs=1e-9 * abs(r[0]))
    assert law.mass_flow(p1, p2, (m,), T)[:2] == (m, 0.0)


def test_pipe_law_is_smooth_through_zero_flow():
    law = LAWS["pipe"]()
    dp = np.linspace(-50.0, 50.0, 201)
    m = np.array([law.mass_flow(4e5 + x, 4e5)[0] for x in dp])
    d = np.array([law.mass_flow(4e5 + x, 4e5)[1] for x in dp])
    assert np.all(np.diff(m) > 0)
    # the analytic derivative is the slope everywhere, continuous through zero flow
    assert np.allclose(d[1:-1], (m[2:] - m[:-2]) / (dp[2:] - dp[:-2]), rtol=2e-3)
    left, right = law.mass_flow(4e5 - 1e-3, 4e5)[1], law.mass_flow(4e5 + 1e-3, 4e5)[1]
    assert right == pytest.approx(left, rel=1e-6)


def test_helmholtz_frequency_against_closed_form():
    rig = air.load_config("nieto2008-rig")
    s = rig.replace(pipes=(air.Pipe(diameter=8e-3, length=0.5, parameters={"minor_loss": 0.0}),))
    poles = linearize(s, "stiffness").poles()
    A = math.pi * 8e-3**2 / 4
    w = math.sqrt(A / 0.5 * s.gas.RT * (1 / s.spring.volume + 1 / s.reservoir.volume))
    osc = poles[np.abs(poles.imag) > 0]
    assert np.max(np.abs(osc)) == pytest.approx(w, rel=1e-9)
    assert 15 < w / (2 * math.pi) < 30


def test_defaults_and_config_round_trip():
    assert air.Pipe(diameter=8e-3, length=0.5).law == "pipe"
    assert air.Pipe(restriction=1e-8).law == "laminar"
    assert air.Pipe(diameter=8e-3, length=0.5).flow_law_class() is flow.PipeInertanceFlow
    assert air.Pipe(restriction=1e-8).flow_law_class() is flow.LaminarFlow
    base = air.load_config("nieto2008-rig")
    for p in (air.Pipe(diameter=8e-3, length=0.5, parameters={"roughness": 1e-5, "minor_loss": 2.0}),
              air.Pipe(diameter=8e-3, length=0.5, law="laminar", parameters={"inertance": 1.0}),
              air.Pipe(restriction=1e-8), air.Pipe(restriction=1e-8, law="nieto2008")):
        s = base.replace(pipes=(p,))
        assert parse_config(tomllib.loads(suspension_to_toml(s))) == s


def test_a_key_not_of_the_law_names_the_law_and_its_keys():
    text = suspension_to_toml(air.load_config("nieto2008-rig"))
    bad = text.replace('law = "nieto2008"\n', 'law = "nieto2008"\ninertance = true\n', 1)
    with pytest.raises(air.ConfigError, match=r"flow law 'nieto2008' adds: none; 'inertance' is a key of flow law "
                                              r"'laminar', 'pipe'"):
        parse_config(tomllib.loads(bad))
    with pytest.raises(air.InputError, match="not a key of flow law 'laminar'"):
        air.Pipe(restriction=1e-8, law="laminar", parameters={"roughness": 1e-6})
    with pytest.raises(air.InputError, match="inertance = true: the air column needs"):
        air.Pipe(restriction=1e-8, law="laminar", parameters={"inertance": 1.0})


@pytest.mark.parametrize("law, params", [("laminar", {}), ("pipe", {"inertance": 0.0}), ("pipe", {})],
                         ids=["laminar", "pipe", "pipe+inertance"])
def test_harmonic_balance_equals_time_marching(law, params):
    # The paper's stiffness rig (3 bar) with a physical 4 mm x 1 m pipe, 5 mm at 3 Hz (Re ~ 4e4):
    # harmonic balance's period, marched one period by Radau (an independent method), has the
    # same first harmonic of every state to 1e-6 (the criterion). Turbulent friction
    # ~ G|G| is rounded only by the laminar window, so the harmonics decay algebraically: with
    # inertance the solution is accepted at 384 harmonics (first-harmonic change from 192: 4e-7);
    # without it the flow follows sqrt(dp) through each reversal (a sharp turn like the
    # orifice's) and the change is still 3e-6 at 768, so it is accepted here only at a looser
    # first_harmonic_tol. At the defaults (192 before issue 18, then 768) the engine declined
    # for both, then accepted the one with inertance; with up to 6144 (issue 18) both. The earlier
    # 2e-6..1e-5 were harmonic balance's own error (Churchill's
    # steep switch, accepted by the output's tail test), not the marching's.
    from airspring.solvers.harmonic import HarmonicOptions, harmonic_balance
    from airspring.solvers.simulate import NonlinearModel, SolverOptions, integrate
    from airspring.signals.excitation import Sine

    rig = air.load_config("nieto2008-rig")
    sus = rig.replace(pipes=(air.Pipe(diameter=4e-3, length=1.0, law=law, parameters=params),)).without_mass()
    f, a, N = 3.0, 5e-3, 1024
    sol = harmonic_balance([sus], [f], a, rig="stiffness", samples=N,
                           options=HarmonicOptions(max_harmonics=12 if law == "laminar" else 768,
                                                   first_harmonic_tol=1e-5 if params else 1e-6,
                                                   tail_tol=1e-8 if params else 1e-9))
    assert sol.converged[0]
    Y = sol.states[0]
    _, U, _, _, _ = integrate(NonlinearModel(sus, "stiffness"), Sine(a, f), (0.0, 1.0 / f), Y[:, 0],
                              t_eval=np.arange(N) / N / f, options=SolverOptions(rtol=1e-12, atol=1e-15))
    h_hb, h_tm = np.fft.rfft(Y, axis=1)[:, 1], np.fft.rfft(U, axis=1)[:, 1]
    assert np.all(np.abs(h_tm - h_hb) <= 1e-6 * np.abs(h_hb)), np.abs(h_tm - h_hb) / np.abs(h_hb)
    if law == "pipe":  # at the defaults (up to 6144 harmonics, Newton-Krylov: issue 18)
        d = harmonic_balance([sus], [f], a, rig="stiffness", samples=N)
        # with inertance accepted at 384; without, still 3e-6 apart at 768 (declined up to that cap),
        # accepted with more: as right as above either way
        assert d.converged[0] and (d.harmonics[0] > 768 if params else True)
        h_d = np.fft.rfft(d.states[0], axis=1)[:, 1]
        assert np.all(np.abs(h_tm - h_d) <= 1e-6 * np.abs(h_d)), np.abs(h_tm - h_d) / np.abs(h_d)
    assert np.max(np.abs(sol.mass_flow[0])) * 4 / (math.pi * 4e-3 * GAS.mu) > 3e3  # beyond laminar
