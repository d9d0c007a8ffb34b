"""The linear model for every combination of laws (issue 9, item 3): a flow law with an
inertance-like state (a pipe's air column) and a chamber law with a state, defined here, through
the general linear model, harmonic balance, the equivalent conductance and every command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import airspring as air
from airspring.model.linear import LinearModel


class Column(air.FlowLaw):
    """A pipe's air column: ``(l/A) dmdot/dt = P_up - P_down - mdot / G``; mass flow = the state."""

    parameters = {"conductance": air.Param("kg/(s*Pa)", doc="G"), "length": air.Param("length", doc="l"),
                  "area": air.Param("m^2", doc="A_p")}
    state_names = ("mdot",)

    def __init__(self, conductance, length, area):
        self.conductance, self.inductance = conductance, length / area

    def mass_flow(self, p_up, p_down, q=()):
        return q[0], 0.0 * p_up, 0.0 * p_up, (1.0 + 0.0 * p_up,)

    def state_rates(self, p_up, p_down, q):
        L, G = self.inductance, self.conductance
        r = ((p_up - p_down) - q[0] / G) / L
        return (r,), (1.0 / L + 0.0 * p_up,), (-1.0 / L + 0.0 * p_up,), ((-1.0 / (G * L) + 0.0 * p_up,),)

    def state_scales(self, p_up):
        return (1e3 * self.conductance * np.ones(np.shape(p_up)))[..., None]


class Saturating(air.FlowLaw):
    """A smooth nonlinear law: ``mdot = G dp / sqrt(1 + (dp/p_c)^2)``, dp = P_up - P_down."""

    parameters = {"conductance": air.Param("kg/(s*Pa)", doc="G"), "knee": air.Param("Pa", doc="p_c")}

    def __init__(self, conductance, knee):
        self.conductance, self.knee = conductance, knee

    def mass_flow(self, p_up, p_down, q=()):
        G, c = self.conductance, self.knee
        dp = p_up - p_down
        w = 1.0 / np.sqrt(1.0 + (dp / c) ** 2)
        d = G * w**3
        return G * dp * w, d, -d, ()


class Frozen(air.ChamberLaw):
    """Isothermal with a state that the dynamics keep: ``P = q m R T / V``, q = 1."""

    parameters = {}
    state_names = ("q",)

    def __init__(self, RT):
        self.RT = RT

    @classmethod
    def from_gas(cls, gas, static_pressure):
        return cls(gas.RT)

    def pressure(self, m, V, q=()):
        P = q[0] * m * self.RT / V
        return P, q[0] * self.RT / V, -P / V, (m * self.RT / V,)

    def mass(self, P, V):
        return P * V / self.RT

    def initial_state(self, P, V):
        return np.ones(np.shape(P) + (1,))

    def state_rates(self, m, V, q, power):
        z = 0.0 * m
        return (z,), (z,), (z,), ((z,),), (z,)


@pytest.fixture(scope="module", autouse=True)
def registered():
    air.register_flow_law("test-column", Column)
    air.register_flow_law("test-saturating", Saturating)
    air.register_chamber_law("test-frozen", Frozen)
    yield
    for name in ("test-column", "test-saturating"):
        air.FLOW_LAWS.unregister(name)
    air.CHAMBER_LAWS.unregister("test-frozen")


G8, L8 = 4e-5, 1e4   # about an 8 mm x 0.5 m pipe: Poiseuille G = C_r P / RT, l / A_p
G3, L3 = 4e-6, 4e4


def column(G=G8, L=L8, name="col"):
    return air.Pipe(name, law="test-column", parameters={"conductance": G, "length": 0.5, "area": 0.5 / L})


@pytest.fixture(scope="module")
def paper():
    return air.load_config("nieto2008")


@pytest.mark.parametrize("pipe", ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"])
def test_general_model_equals_the_closed_forms(paper, pipe):
    s = paper.with_pipe(pipe)
    lm, gm = air.LinearModel.from_suspension(s), LinearModel.general(s)
    assert isinstance(lm, air.LinearModel)
    f = np.geomspace(0.05, 30, 40)
    assert np.allclose(gm.transmissibility(f), lm.transmissibility(f), rtol=1e-9, atol=0)
    assert np.allclose(gm.stiffness(f), lm.stiffness(f), rtol=1e-9, atol=0)
    for key in ("K", "K_S", "theta", "natural_frequency", "damping_ratio", "transition_frequency",
                "transmissibility_at_transition", "omega_s", "omega"):
        assert getattr(gm, key) == pytest.approx(getattr(lm, key), rel=1e-9), key
    assert np.allclose(np.sort_complex(gm.poles()), np.sort_complex(lm.poles()), rtol=1e-9)
    assert gm.helmholtz_frequency is None


def test_a_frozen_chamber_state_is_projected_out(paper):
    s = paper.with_pipe("cr1e-6")
    lm = air.LinearModel.from_suspension(s)
    gm = air.LinearModel.from_suspension(s.replace(gas=air.Gas(thermal="test-frozen", polytropic_index=1.0)))
    assert not gm.is_closed_form
    assert gm.poles().size == 3  # x, v and the pressure: the frozen q is no mode
    assert gm.K == pytest.approx(lm.K, rel=1e-9) and gm.natural_frequency == pytest.approx(lm.natural_frequency,
                                                                                           rel=1e-9)


def test_helmholtz_mode_against_its_closed_form(paper):
    # stiffness rig: the height is held, the air column between the two volumes is a mass on two
    # isothermal gas springs: L q'' + q'/G + RT (1/V_s + 1/V_r) q = 0
    s = paper.replace(pipes=(column(),)).without_mass()
    gm = air.LinearModel.from_suspension(s)
    RT, Vs, Vr = s.gas.RT, s.spring.volume, s.reservoir.volume
    w = math.sqrt(RT * (1 / Vs + 1 / Vr) / L8)
    xi = 1.0 / (2 * G8 * L8 * w)
    assert gm.helmholtz_frequency == pytest.approx(w * math.sqrt(1 - xi**2) / (2 * math.pi) / math.sqrt(1 - xi**2),
                                                   rel=1e-9)
    assert gm.helmholtz_damping_ratio == pytest.approx(xi, rel=1e-9)
    assert gm.natural_frequency is None
    d = gm.quantities()
    assert d["helmholtz_frequency"] == pytest.approx(w / (2 * math.pi), rel=1e-9) and d["W"] is None
    # the mass rig: body mode near the paper's and the Helmholtz mode ~19 Hz (the 19-22 Hz)
    m = air.LinearModel.from_suspension(paper.replace(pipes=(column(),)))
    assert 1.5 < m.natural_frequency < 3.5 and 15 < m.helmholtz_frequency < 25
    json.dumps(m.to_dict())


@pytest.mark.parametrize("G, L", [(G8, L8), (G3, L3)])
def test_linear_agrees_with_small_amplitude_harmonic_balance(paper, G, L):
    s = paper.replace(pipes=(column(G, L),))
    lm = air.LinearModel.from_suspension(s)
    # off the body mode's peak: with the wide column it is damped by 0.1 %, so at resonance
    # even 1e-5 m of base motion is millimetres of stroke (the nonlinear regime)
    f = np.array([0.7, 1.5, 5.0, 12.0, lm.helmholtz_frequency, 30.0])
    hb = air.transmissibility(s, f, amplitude=1e-5, show_progress=False)
    assert np.allclose(hb.response[0], lm.transmissibility(f), rtol=1e-4, atol=0)
    k = air.dynamic_stiffness(s, f, amplitude=1e-5, show_progress=False)
    assert np.allclose(k.response[0], lm.stiffness(f), rtol=1e-4, atol=0)


def test_equivalent_conductance_tends_to_the_small_signal_one(paper):
    from airspring.analysis.conductance import equivalent_conductance

    s = paper.replace(pipes=(air.Pipe("sat", law="test-saturating", parameters={"conductance": 2e-7, "knee": 3e3}),))
    tiny = equivalent_conductance(s, 1e-6)[0]
    assert tiny["ratio"] == pytest.approx(1.0, abs=1e-4)
    assert tiny["linear_conductance"] == pytest.approx(2e-7, rel=1e-6)  # the law's d mdot / d dp at rest
    big = equivalent_conductance(s, 3e-3)[0]
    assert big["ratio"] < 0.9  # the law saturates: less conductance at a large pressure swing
    # a law with states: the complex admittance 1 / (1/G + j w L) of the column, at tiny amplitude
    c = equivalent_conductance(paper.replace(pipes=(column(G3, L3),)), 1e-6, 3.0)[0]
    Y = 1.0 / (1 / G3 + 2j * math.pi * 3.0 * L3)
    assert c["ratio"] == pytest.approx(1.0, abs=1e-4)
    assert c["linear_conductance"] == pytest.approx(abs(Y), rel=1e-6)
    assert c["phase_deg"] == pytest.approx(math.degrees(np.angle(Y)), abs=1e-2)


def _config(tmp_path, paper_text):
    import re

    text = re.sub(r"\[pipes\.[^\]]+\]\n(?:[^\[\n].*\n|\n)*", "", paper_text)
    text += (f'\n[pipes.wide]\nlaw = "test-column"\nconductance = "{G8} kg/(s*Pa)"\nlength = "0.5 m"\narea = "{0.5 / L8} m^2"\n'
             f'\n[pipes.narrow]\nlaw = "test-column"\nconductance = "{G3} kg/(s*Pa)"\nlength = "0.5 m"\narea = "{0.5 / L3} m^2"\n')
    path = tmp_path / "column.toml"
    path.write_text(text)
    return path


@pytest.mark.acceptance
def test_every_command_accepts_a_law_with_states(tmp_path, capsys):
    from airspring.cli.commands import main
    from airspring.config import preset_text

    cfg = str(_config(tmp_path, preset_text("nieto2008")))

    def run(*argv):
        capsys.readouterr()
        code = main(list(argv))
        out = capsys.readouterr().out
        assert code == 0, argv
        return out

    rows = json.loads(run("linear", cfg, "--json", "--amplitude", "0.1 mm", "--frequency", "5"))["pipes"]
    assert list(rows) == ["wide", "narrow"]
    rows = list(rows.values())
    assert all(r["model"] == "general" and r["f_helmholtz_hz"] and r["f_n_hz"] for r in rows)
    assert all(abs(r["equivalent_linearization"]["conductance_ratio"] - 1) < 1e-3 for r in rows)  # a linear column law
    assert "air column (Helmholtz) mode [Hz]" in run("linear", cfg, "--amplitude", "0.1 mm", "--frequency", "5")
    for cmd in ("stiffness", "transmissibility"):
        for model in ("linear", "nonlinear"):
            res = json.loads(run(cmd, cfg, "--json", "--model", model, "--frequencies", "1,3"))
            assert res
    for model in ("linear", "nonlinear"):
        steps = json.loads(run("step", cfg, "--json", "--model", model, "--size", "2mm", "--duration", "2s"))
        assert all(st["f_n_hz"] > 0 for st in steps["pipes"].values())
    out = json.loads(run("strategy", cfg, "--json", "--workers", "1", "--excitation", "chirp",
                         "--duration", "8s"))
    assert out["f_transition_hz"] > 0
    spec = tmp_path / "design.toml"
    spec.write_text(f'base = "{cfg}"\n[mass]\nvalues = ["100 kg", "140 kg"]\n[limits]\n'
                    'spring_volume = ["0.6 L", "1 L"]\nreservoir_volume = ["1 L", "3 L"]\n'
                    '[objective]\nkind = "transition"\npoints = 20\n[search]\ngrid = 3\nrefine = false\n')
    design = json.loads(run("design", str(spec), "--json"))
    assert design
