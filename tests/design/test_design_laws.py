"""The design search uses the base config's flow law and its keys (issue 17): a `pipe`-law base
designs pipes of the `pipe` law (its roughness, minor loss and inertance), an orifice base designs
orifices by their sonic conductance; every candidate is evaluated with that law.

Outside truth: the `airspring linear` command (the core's linearization, LinearModel.general for
the pipe's air column) on a config written by hand with the same volumes, pipe and mass. The
vectorised closed forms with the law's conductance G(s) agree with it to round-off (1e-12
measured; 1e-8 asserted: the core's linearization is analytic, its output rows central
differences of ~1e-10).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from airspring.cli.commands import main
from airspring.design import design, load_design_spec, parse_design_spec
from airspring.design.evaluate import Evaluator
from airspring.errors import ConfigError
from airspring.config import load_config
from airspring.model.linear import LinearModel

ROOT = Path(__file__).resolve().parents[2]
BUS = ROOT / "examples" / "bus.toml"
BUS_SPEC = ROOT / "examples" / "design" / "bus.toml"


def _bus_config(tmp_path, vs: str, vr: str, pipe: str, mass: str) -> Path:
    """examples/bus.toml with other volumes, pipe and mass (p_g = M g / A_s: no load.pressure)."""
    text = BUS.read_text()
    text = text.replace('volume = "6 L"', f'volume = "{vs}"').replace('volume = "20 L"', f'volume = "{vr}"')
    text = re.sub(r"\[pipe\]\n(.*\n)*?(?=\n\[)", f"[pipe]\n{pipe}\n", text)
    text = re.sub(r'mass = "2039 kg"\npressure = .*\n', f'mass = "{mass}"\n', text)
    path = tmp_path / "candidate.toml"
    path.write_text(text)
    return path


def _linear_json(path, capsys) -> dict:
    capsys.readouterr()
    assert main(["linear", str(path), "--json"]) == 0
    return next(iter(json.loads(capsys.readouterr().out)["pipes"].values()))


def test_pipe_law_base_designs_pipe_law_pipes(tmp_path, capsys):
    spec = load_design_spec(BUS_SPEC)
    assert [p.law for p in spec.pipes] == ["pipe"] * 3
    assert all(p.law_keys == {"inertance": 1.0, "minor_loss": 1.5, "roughness": 1.5e-6} for p in spec.pipes)
    ev = Evaluator(spec)
    assert not ev.general  # the closed forms with the law's conductance G(s), vectorised
    # one candidate: V_s = 5 L, V_r = 25 L, pipe d5-l3m, 2050 kg
    k = [p.name for p in spec.pipes].index("d5-l3m")
    i = spec.masses.index(2050.0)
    theta, f_tr, T_tr, K, K_S = (a[i, 0] for a in ev.transition(np.array([5e-3]), np.array([25e-3])))
    path = _bus_config(tmp_path, "5 L", "25 L", 'diameter = "5 mm"\nlength = "3 m"', "2050 kg")
    d = _linear_json(path, capsys)
    assert d["model"] == "general" and d["f_helmholtz_hz"] is not None  # the air column is in the model
    for name, value in (("K_n_per_m", K), ("K_S_n_per_m", K_S), ("theta", theta), ("f_transition_hz", f_tr),
                        ("transmissibility_at_transition", T_tr)):
        assert value == pytest.approx(d[name], rel=1e-9), name
    # the candidate's X/Y (the envelope's and the road's input) against the same linear model
    f = np.geomspace(0.1, 20.0, 300)
    T = ev._transmissibility([5e-3], [25e-3], f, [k])[i, 0, 0]
    direct = LinearModel.from_suspension(load_config(path))
    assert np.max(np.abs(T / direct.transmissibility(f) - 1)) < 1e-8
    # its peak is the body mode that `linear` reports (f_n, damping ratio 0.17: peak within 3 %)
    fine = np.linspace(0.3, 1.2, 4000)
    body = np.abs(ev._transmissibility([5e-3], [25e-3], fine, [k])[i, 0, 0])
    assert fine[np.argmax(body)] == pytest.approx(d["f_n_hz"] * np.sqrt(1 - 2 * d["damping_ratio"] ** 2), rel=3e-2)
    # the paper's law would be far off: its X/Y differs by more than 10 % somewhere in the band
    paper = load_config(_bus_config(tmp_path, "5 L", "25 L", 'law = "nieto2008"\ndiameter = "5 mm"\nlength = "3 m"',
                                    "2050 kg"))
    assert np.max(np.abs(T / LinearModel.from_suspension(paper).transmissibility(f) - 1)) > 0.1


def test_pipe_law_design_result_is_the_pipe_law(tmp_path, capsys):
    """The recommendation's pipes (its --out config, its report's modes) are the pipe law's."""
    res = design(load_design_spec(BUS_SPEC))
    out = tmp_path / "design.toml"
    out.write_text(res.to_toml())
    s = load_config(out)
    assert {p.law for p in s.pipes} == {"pipe"}
    lm_b, lm_a = res.linear_models()
    d = _linear_json(out, capsys)
    assert d["f_n_hz"] == pytest.approx(lm_b.natural_frequency, rel=1e-9)
    assert "air column resonates" in res.report()
    assert "zero-amplitude limit of the flow law pipe" in res.report()  # issue 17: said in every linear output
    d = res.to_dict()
    assert d["pipes"][d["pipe_below"]]["law"] == d["pipes"][d["pipe_above"]]["law"] == "pipe"


ORIFICE_SPEC = """
base = "orifice_base.toml"
[mass]
values = ["1800 kg", "2400 kg"]
[limits]
spring_volume = ["4 L", "8 L"]
reservoir_volume = ["10 L", "30 L"]
[[pipes]]
name = "c0.2"
sonic_conductance = "0.2 dm^3/(s*bar)"
[[pipes]]
name = "c2"
sonic_conductance = "2 dm^3/(s*bar)"
[search]
grid = 3
"""


def test_orifice_base_designs_orifices_by_their_conductance(tmp_path):
    base = BUS.read_text().replace('diameter = "10 mm"\nlength = "1.5 m"',
                                   'law = "orifice"\nsonic_conductance = "1 dm^3/(s*bar)"\ncritical_pressure_ratio = 0.3')
    (tmp_path / "orifice_base.toml").write_text(base)
    spec = parse_design_spec(ORIFICE_SPEC, base_dir=tmp_path)
    assert [p.law for p in spec.pipes] == ["orifice", "orifice"]
    assert dict(spec.pipes[1].parameters)["critical_pressure_ratio"] == 0.3  # the base's key, inherited
    assert dict(spec.pipes[1].parameters)["sonic_conductance"] == pytest.approx(2e-3 / 1e5)
    ev = Evaluator(spec)
    assert not ev.general and ev.steady
    f = np.geomspace(0.1, 20.0, 50)
    T = ev._transmissibility([5e-3], [20e-3], f, [0, 1])
    for i, m in enumerate(spec.masses):
        for k in range(2):
            lm = LinearModel.closed_form(spec.suspension(5e-3, 20e-3, m, pipes=(spec.pipes[k],)))
            assert np.max(np.abs(T[i, 0, k] / lm.transmissibility(f) - 1)) < 1e-10
    assert design(spec).pipe_below.law == "orifice"


def test_catalogue_entry_that_does_not_fit_the_base_law_names_it(tmp_path):
    text = BUS_SPEC.read_text().replace('diameter = "3 mm"\nlength = "4 m"', 'restriction = "1e-8 m^3/(Pa*s)"')
    with pytest.raises(ConfigError, match=r"pipes\[0\] \(d3-l4m\): .*flow law 'pipe', the base's"):
        parse_design_spec(text, base_dir=BUS_SPEC.parent)
    # another law by name: the entry's own
    text = BUS_SPEC.read_text().replace('diameter = "3 mm"\nlength = "4 m"',
                                        'law = "laminar"\nrestriction = "1e-8 m^3/(Pa*s)"')
    spec = parse_design_spec(text, base_dir=BUS_SPEC.parent)
    assert spec.pipes[0].law == "laminar" and dict(spec.pipes[0].parameters).get("inertance", 0.0) == 0.0
    with pytest.raises(ConfigError, match=r"unknown key 'pipes\[0\]\.sonic_conductance'"):
        parse_design_spec(BUS_SPEC.read_text().replace('length = "4 m"', 'length = "4 m"\nsonic_conductance = 1'),
                          base_dir=BUS_SPEC.parent)


def test_conductance_response_of_the_air_column():
    """G(s) = 1 / (R + s l / A_p) for a pipe with inertance (R = 1 / G(0), the steady law's); the
    same pipe without inertance has the constant G(0); eq. (13)'s is gamma C_r P / (R T)."""
    from airspring.model.components import Pipe
    from airspring.model.linear import conductance_response

    s = load_config(BUS)
    P, gas = s.static_pressure, s.gas
    w = 2j * np.pi * np.array([0.0, 0.3, 3.0, 30.0])
    G = conductance_response(s.pipe, gas, P, w)
    L = 1.5 / (np.pi * 0.01**2 / 4)
    assert np.allclose(G, 1.0 / (1.0 / G[0].real + w * L), rtol=1e-12)
    steady = Pipe(name="x", diameter=0.01, length=1.5, parameters={"inertance": 0.0})
    assert np.allclose(conductance_response(steady, gas, P, w), G[0].real, rtol=1e-12)
    paper = Pipe(name="p", restriction=1e-7, law="nieto2008")
    assert conductance_response(paper, gas, P, 0.0).real == pytest.approx(gas.gamma * 1e-7 * P / gas.RT, rel=1e-12)


def test_heat_transfer_base_takes_the_general_path(tmp_path):
    """Chambers with states (heat transfer): one linear model per point, as before."""
    from airspring.config import preset_text

    text = preset_text("nieto2008").replace("[gas]", '[gas]\nthermal = "heat_transfer"')
    text = re.sub(r"polytropic_index = .*\n", "", text)
    (tmp_path / "ht.toml").write_text(text)
    spec = parse_design_spec(f'base = "ht.toml"\n[mass]\nvalues = ["120 kg"]\n[limits]\nspring_volume = ["0.6 L", "1 L"]\n'
                             f'reservoir_volume = ["1 L", "3 L"]\n[search]\ngrid = 2\nrefine = false\n'
                             f'[objective]\npoints = 20\n', base_dir=tmp_path)
    ev = Evaluator(spec)
    assert ev.general
    f = np.geomspace(0.5, 7.0, 20)
    T = ev._transmissibility([0.8e-3], [2e-3], f, [0])[0, 0, 0]
    lm = LinearModel.from_suspension(spec.suspension(0.8e-3, 2e-3, 120.0, pipes=(spec.pipes[0],)))
    assert np.allclose(T, lm.transmissibility(f), rtol=1e-12)
    assert "linear model of every design point" in design(spec).report()
