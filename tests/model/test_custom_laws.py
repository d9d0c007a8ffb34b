"""A flow law and a chamber law defined here, in the test alone, registered through the public
API and run by every engine: time marching (one run and a batch), harmonic balance and the
linearization, which must agree with each other (issue: one model core with pluggable laws).

The laws: a linear leak ``mdot = G (P_up - P_down)`` and a chamber polytropic in density with an
index of its own, ``P = P0 (rho / rho0)^k``. No package file knows them.
"""

from __future__ import annotations

import numpy as np
import pytest

import airspring as air


class Leak(air.FlowLaw):
    """Linear leak: ``mdot = G (P_up - P_down)`` [kg/s], G [kg/(s Pa)]."""

    parameters = {"conductance": air.Param("kg/(s*Pa)", doc="G")}

    def __init__(self, conductance):
        self.conductance = conductance

    def mass_flow(self, p_up, p_down, q=(), T=None):
        g = self.conductance
        return air.FlowEval(g * (p_up - p_down), g + 0.0 * p_up, -g + 0.0 * p_up, (), None)


class OwnIndex(air.ChamberLaw):
    """``P = P0 (m R T / (P0 V))^k`` with k from ``[gas] index``."""

    parameters = {"index": air.Param("dimensionless", doc="k")}

    def __init__(self, p_ref, RT, index):
        self.p_ref, self.RT, self.index = p_ref, RT, index

    @classmethod
    def from_gas(cls, gas, static_pressure):
        return cls(static_pressure, gas.RT, dict(gas.parameters)["index"])

    def pressure(self, m, V, q=()):
        k = self.index
        P = self.p_ref * (m * self.RT / (self.p_ref * V)) ** k
        return P, k * P / m, -k * P / V, ()

    def mass(self, P, V):
        return self.p_ref * V / self.RT * (P / self.p_ref) ** (1.0 / self.index)


@pytest.fixture(scope="module", autouse=True)
def registered():
    air.register_flow_law("test-leak", Leak)
    air.register_chamber_law("test-own-index", OwnIndex)
    yield
    air.FLOW_LAWS.unregister("test-leak")
    air.CHAMBER_LAWS.unregister("test-own-index")


K = 1.25          # the chamber's own index
G = 3.0e-7        # kg/(s Pa): about the paper's cr1e-6 pipe's linear conductance at 2 bar


def _suspension(conductance=G):
    base = air.load_config("nieto2008")
    gas = air.Gas(thermal="test-own-index", parameters={"index": K}, polytropic_index=1.0)
    pipe = air.Pipe("leak", law="test-leak", parameters={"conductance": conductance})
    return base.replace(gas=gas, pipes=(pipe,))


def test_the_laws_are_used():
    s = _suspension()
    core = air.Model(s)
    assert core.state_names == ("x", "v", "m_s", "m_r")
    u = core.equilibrium()
    u[0, 3] *= 0.99  # reservoir 1 % light: air flows spring -> reservoir
    ev = core.evaluate(u, np.zeros(1))
    P0 = s.static_pressure
    pr = P0 * 0.99 ** K  # the chamber law, by hand
    assert ev.signals["pr"][0] == pytest.approx(pr, rel=1e-13)
    assert ev.signals["mass_flow"][0] == pytest.approx(G * (P0 - pr), rel=1e-11)
    # the closed forms read n and W from the laws: K_VS carries k, W = (k P / m_r) G
    lm = air.LinearModel.from_suspension(s)
    sp = s.spring
    assert lm.K_VS == pytest.approx(K * P0 * sp.area * sp.volume_slope / sp.volume, rel=1e-12)
    m_r = P0 * s.reservoir.volume / s.gas.RT
    assert lm.W == pytest.approx(K * P0 / m_r * G, rel=1e-12)


def test_linearization_equals_closed_forms_for_these_laws():
    s = _suspension()
    ls = air.linearize(s)
    lm = air.LinearModel.from_suspension(s)
    f = np.geomspace(0.3, 10, 25)
    assert np.allclose(ls.frequency_response(f), lm.transmissibility(f), rtol=1e-9, atol=0)
    for p in lm.poles():
        assert np.min(np.abs(ls.poles() - p)) < 1e-9 * abs(p)


def test_harmonic_balance_agrees_with_marching():
    s = _suspension()
    f = np.array([1.0, 2.5, 5.0])
    hb = air.transmissibility(s, f, amplitude=1.5e-3, show_progress=False)
    march = air.transmissibility(s, f, amplitude=1.5e-3, show_progress=False,
                                 options=air.SteadyStateOptions(method="march", tolerance=1e-10,
                                                                solver=air.SolverOptions(rtol=1e-10, atol=1e-12)))
    assert set(hb.method.ravel()) == {"harmonic"}
    # harmonic balance is exact to rounding; marching at rtol 1e-10 and harmonics converged to
    # 1e-10: agreement to 1e-6 (the bound) leaves a wide margin
    assert np.allclose(hb.response, march.response, rtol=1e-6, atol=0)


def test_linearization_agrees_with_small_amplitude_harmonic_balance():
    s = _suspension()
    f = np.geomspace(0.5, 8, 9)
    hb = air.transmissibility(s, f, amplitude=1e-5, show_progress=False)
    lin = air.linearize(s).frequency_response(f)
    # the nonlinear deviation scales as (a / (V_s / kappa))^2 ~ (1e-5 / 0.07)^2 ~ 2e-8
    assert np.allclose(hb.response[0], lin, rtol=1e-4, atol=0)


def test_batch_and_single_runs_agree_and_conserve_air():
    s1, s2 = _suspension(), _suspension(conductance=3 * G)
    step = air.Step(2.5e-3)
    batch = air.simulate_batch([s1, s2], step, 2.0, n_points=401)
    for s, rb in zip((s1, s2), batch):
        r1 = air.simulate(s, step, 2.0, n_points=401)
        assert np.allclose(rb.x, r1.x, rtol=0, atol=1e-7 * 2.5e-3 * 100)
        assert np.ptp(rb.air_mass) <= 1e-12 * rb.air_mass[0]


def test_step_response_tends_to_the_linear_one_and_the_static_state():
    from scipy import signal

    s = _suspension()
    step = air.step_response(s, size=0.1e-3, duration=4.0)
    ls = air.linearize(s)
    t = step.t
    _, y_lin = signal.step(ls.to_lti(), T=t)
    # 0.1 mm: the nonlinear correction is ~ (a / 70 mm) ~ 1e-3 of the response
    assert np.max(np.abs(step.x[0] - 0.1e-3 * y_lin)) < 2e-3 * 0.1e-3
    assert step.x_final[0] == pytest.approx(air.static_equilibrium(s, 0.1e-3), rel=1e-12)


def test_a_config_names_only_registered_laws():
    s = _suspension()
    with pytest.raises(air.InputError, match="not registered"):
        air.Pipe("p", law="os.system", parameters={})
    with pytest.raises(air.InputError, match="conductance"):
        air.Pipe("p", law="test-leak")  # its parameter is missing
    with pytest.raises(air.InputError, match="not a key of flow law"):
        air.Pipe("p", law="test-leak", parameters={"conductance": G, "diameter2": 1.0})
    assert s.pipe.law == "test-leak"


def _config_text():
    from airspring.config import preset_text

    import re

    text = re.sub(r"\[pipes\.[^\]]+\]\n(?:[^\[\n].*\n|\n)*", "", preset_text("nieto2008"))  # the paper's pipes out
    return text.replace("[gas]", '[gas]\nthermal = "test-own-index"\nindex = 1.25') + (
        '\n[pipes.leak]\nlaw = "test-leak"\nconductance = "3e-7 kg/(s*Pa)"\n')


def test_a_config_names_the_laws_and_gives_their_keys_with_units():
    import tomllib

    from airspring.config import parse_config
    from airspring.config.toml_writer import suspension_to_toml

    s = parse_config(tomllib.loads(_config_text()))
    assert s.gas.thermal == "test-own-index" and dict(s.gas.parameters) == {"index": K}
    assert s.pipe.law == "test-leak" and dict(s.pipe.parameters) == {"conductance": pytest.approx(G)}
    # the one TOML writer is the reader's exact inverse for laws and their keys too
    assert parse_config(tomllib.loads(suspension_to_toml(s))) == s
    assert air.linearize(s).natural_frequency == pytest.approx(air.linearize(_suspension()).natural_frequency,
                                                               rel=1e-12)


@pytest.mark.parametrize("change, message", [
    (('conductance = "3e-7 kg/(s*Pa)"', 'conductance = "3e-7 kg/(s*Pa)"\nwidth = "1 mm"'),
     "unknown key 'pipes.leak.width'.*flow law 'test-leak' adds: conductance"),
    (('conductance = "3e-7 kg/(s*Pa)"', 'conductance = "3 mm"'), "pipes.leak.conductance = '3 mm': wrong units"),
    (('conductance = "3e-7 kg/(s*Pa)"\n', ''), "flow law 'test-leak' needs pipes.leak.conductance"),
    (('law = "test-leak"', 'law = "__import__(\'os\')"'), "not registered"),
    (('thermal = "test-own-index"', 'thermal = 1'), "gas.thermal = 1: must be the name of a registered law"),
    (('index = 1.25', 'exponent = 1.25'), "unknown key 'gas.exponent'.*chamber law 'test-own-index' adds: index"),
])
def test_config_errors_name_the_law_and_its_keys(change, message):
    import tomllib

    from airspring.config import parse_config

    text = _config_text().replace(*change)
    with pytest.raises(air.ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_config(tomllib.loads(text))
