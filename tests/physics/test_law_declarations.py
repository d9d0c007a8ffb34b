"""Laws own what is theirs (issue 19, item 2): one evaluation record for every flow law, the
diagnostics and the design read the laws' declarations instead of their names.

A flow law defined here, in the test alone, gets its diagnostics (its own Reynolds limit and
advice, its Helmholtz advice) through its declarations and can be a design pipe (the vectorised
fast path when it declares a linear conductance, the general path when it does not). A law
written to the old tuple contract still works, with a DeprecationWarning naming it and the new
contract. And no module outside the law classes compares a law's name with a string.
"""

from __future__ import annotations

import dataclasses
import re
import textwrap
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.design import parse_design_spec
from airspring.design.evaluate import Evaluator
from airspring.diagnostics import validity
from airspring.physics.flow import DIAMETER, FlowEval, LaminarFlow, PipeFlow, StateEval

SRC = Path(__file__).resolve().parents[2] / "src" / "airspring"
#: The law classes themselves: the only place a law's name may be spelled in a comparison.
LAW_FILES = {"physics/flow.py", "physics/orifice.py", "physics/chambers.py", "physics/registry.py"}


class Capillary(air.FlowLaw):
    """A linear leak ``mdot = G (P_up - P_down)`` that declares its own regime: laminar below
    Re = 1000 (its own limit), no Mach assumption, and its own advice."""

    parameters = {"conductance": air.Param("kg/(s*Pa)", doc="G"), "diameter": DIAMETER}  # D: its Reynolds number
    assumptions = {"reynolds": 1000.0}
    amplitude_dependent = False

    def __init__(self, conductance, diameter=None):
        self.conductance = conductance

    @classmethod
    def advice(cls, kind, value, gamma=1.4):
        return f"capillary beyond Re 1000 ({kind} {value:.0f}); use a wider capillary"

    @classmethod
    def helmholtz_advice(cls):
        return "the capillary has no air column"

    def mass_flow(self, p_up, p_down, q=(), T=None):
        g = self.conductance
        return FlowEval(g * (p_up - p_down), g + 0.0 * p_up, -g + 0.0 * p_up, (), None)


class NonlinearCapillary(Capillary):
    """The same law, declaring that its linearization is not a conductance (so the design takes
    the general path)."""

    linear_conductance = False


class OldLeak(air.FlowLaw):
    """The same leak written to the old contract: a 4-tuple, ``None`` for d/dq, no ``T``."""

    parameters = {"conductance": air.Param("kg/(s*Pa)", doc="G")}

    def __init__(self, conductance):
        self.conductance = conductance

    def mass_flow(self, p_up, p_down, q=()):
        g = self.conductance
        return g * (p_up - p_down), g + 0.0 * p_up, -g + 0.0 * p_up, None


@pytest.fixture(scope="module", autouse=True)
def registered():
    for name, cls in (("test-capillary", Capillary), ("test-nl-capillary", NonlinearCapillary),
                      ("test-old-leak", OldLeak)):
        air.register_flow_law(name, cls)
    yield
    for name in ("test-capillary", "test-nl-capillary", "test-old-leak"):
        air.FLOW_LAWS.unregister(name)


G = 3.0e-7  # kg/(s Pa)


def _suspension(law="test-capillary", diameter=None):
    base = air.load_config("nieto2008")
    pipe = air.Pipe("cap", diameter=diameter, law=law, parameters={"conductance": G})
    return base.replace(pipes=(pipe,))


# --- one record ------------------------------------------------------------------------------
@pytest.mark.parametrize("law", ["nieto2008", "laminar", "pipe", "orifice"])
def test_every_builtin_law_returns_the_one_record(law):
    keys = {"orifice": {"parameters": {"sonic_conductance": 1e-8, "critical_pressure_ratio": 0.3}},
            "nieto2008": {"restriction": 1e-7}}.get(law, {"diameter": 4e-3, "length": 1.0})
    pipe = air.Pipe("p", law=law, **keys)
    gas = air.Gas()
    f = pipe.flow_law_class().from_pipe(pipe, gas)
    q = tuple(np.ravel(f.initial_state(4e5, 3e5)))
    for T in (None, 300.0):
        ev = f.mass_flow(4e5, 3e5, q, T)
        assert type(ev) is FlowEval and isinstance(ev.d_q, tuple)
        assert (ev.d_T is None) == (T is None)
        if f.state_names:
            st = f.state_rates(4e5, 3e5, q, T)
            assert type(st) is StateEval and (st.d_T is None) == (T is None)


def test_an_old_tuple_law_works_with_a_deprecation_warning_naming_it():
    old, new = _suspension("test-old-leak"), _suspension("test-capillary")
    with pytest.warns(DeprecationWarning, match=r"'test-old-leak'.*FlowEval\(mdot, d_up, d_down, d_q, d_T\)"):
        ev_old = air.Model(old).evaluate(_light(old), np.zeros(1))
    ev_new = air.Model(new).evaluate(_light(new), np.zeros(1))
    assert ev_old.signals["mass_flow"][0] == ev_new.signals["mass_flow"][0]
    # through the linearization and harmonic balance too, equal to the law written to the new contract
    f = np.array([0.7, 2.0])
    assert np.array_equal(air.linearize(old).frequency_response(f), air.linearize(new).frequency_response(f))
    hb = [air.transmissibility(s, f, amplitude=1e-3, show_progress=False).response for s in (old, new)]
    assert np.allclose(hb[0], hb[1], rtol=1e-12, atol=0)
    law = OldLeak(G)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once per law, then silent
        out = law.mass_flow(4e5, 3e5, (), 300.0)
    assert out == FlowEval(G * 1e5, G, -G, (), None)


def _light(s):
    u = air.Model(s).equilibrium()
    u[0, 3] *= 0.99
    return u


# --- diagnostics through the law's declarations ----------------------------------------------------
def test_a_plug_in_law_gets_its_own_diagnostics():
    s = _suspension(diameter=4e-3)
    mdot = np.array([0.0, 4e-3])  # Re = 4 mdot / (pi D mu) ~ 7e4: beyond its own 1000
    P = np.full(2, s.static_pressure)
    reg = validity.regime(s, mdot, P, P)
    assert reg.law == "test-capillary" and not reg.inertance
    re_, ma = validity.flow_numbers(s, mdot, P, P)
    notes = validity.validity_notes("cap", s.spring, [s.spring.height], re_, ma, regime=reg)
    assert [n.kind for n in notes] == ["reynolds"]  # no Mach assumption declared: no Mach note
    assert notes[0].limit == 1000.0 and notes[0].advice.startswith("capillary beyond Re 1000")
    # the Helmholtz advice is the law's own
    reg = dataclasses.replace(reg, helmholtz=50.0, band=(1.0, 100.0))
    assert validity.helmholtz_notes(reg)[0].advice == "the capillary has no air column"
    from airspring.diagnostics.linear_notes import small_amplitude_notes

    assert small_amplitude_notes(s) == []  # it declares amplitude_dependent = False


def test_builtin_declarations_give_the_notes_they_gave_by_name():
    assert validity.validity_notes("p", air.load_config("nieto2008").spring, [0.15], [5e3], [0.9],
                                   regime=validity.Regime("p", "pipe")) == []  # `pipe` models both
    notes = validity.validity_notes("p", air.load_config("nieto2008").spring, [0.15], [5e3], [0.9],
                                    regime=validity.Regime("p", "nieto2008"))
    assert [(n.kind, n.advice) for n in notes] == [
        ("reynolds", 'turbulent; use law = "pipe"'),
        ("mach", 'the pipe chokes (Ma >= 1/sqrt(gamma) = 0.845, isothermal); use law = "pipe"')]
    assert validity.helmholtz_notes(validity.Regime("p", "laminar", helmholtz=5.0, band=(1.0, 9.0)))[0].advice \
        == "set inertance = true"
    assert "law 'orifice' has no inertance" in validity.helmholtz_notes(
        validity.Regime("p", "orifice", helmholtz=5.0, band=(1.0, 9.0)))[0].advice


# --- design takes any registered law ---------------------------------------------------------------
def _spec(law: str):
    return parse_design_spec(textwrap.dedent(f"""
        base = "nieto2008"
        [mass]
        values = ["80 kg", "140 kg"]
        [limits]
        spring_volume = ["0.5 L", "1.2 L"]
        reservoir_volume = ["0.5 L", "4 L"]
        pressure = ["0.5 bar", "6 bar"]
        [[pipes]]
        name = "narrow"
        law = "{law}"
        conductance = "3e-8 kg/(s*Pa)"
        [[pipes]]
        name = "wide"
        law = "{law}"
        conductance = "3e-6 kg/(s*Pa)"
        [objective]
        kind = "transition"
        [search]
        grid = 3
        refine = false
        """))


def test_a_plug_in_law_is_a_design_pipe_on_the_fast_path():
    spec = _spec("test-capillary")
    assert [p.law for p in spec.pipes] == ["test-capillary"] * 2
    ev = Evaluator(spec)
    assert not ev.general  # it declares a linear conductance: the vectorised closed forms
    # W = n R T G / V_r with the law's G: the closed forms of one candidate equal the core's linearization
    vs, vr = 0.8e-3, 2e-3
    s = (spec.base.with_parameter("spring.volume", vs).with_parameter("reservoir.volume", vr)
         .with_parameter("load.mass", 80.0).replace(pipes=(spec.pipes[0],)))
    f = np.geomspace(0.3, 10, 7)
    T = ev._transmissibility([vs], [vr], f, [0])[0, 0, 0]
    assert np.allclose(T, air.linearize(s).frequency_response(f), rtol=1e-8, atol=0)


def test_a_law_without_a_linear_conductance_takes_the_general_path():
    assert Evaluator(_spec("test-nl-capillary")).general


# --- law_class keeps a plug-in subclass ---------------------------------------------------------------
@pytest.mark.parametrize("base, keys", [(PipeFlow, {"diameter": 4e-3, "length": 1.0}),
                                        (LaminarFlow, {"diameter": 4e-3, "length": 1.0})])
def test_law_class_of_a_plug_in_subclass_is_its_own(base, keys):
    sub = type("Sub" + base.__name__, (base,), {"__module__": __name__})
    air.register_flow_law("test-sub", sub)
    try:
        off = air.Pipe("p", law="test-sub", parameters={"inertance": 0.0}, **keys).flow_law_class()
        on = air.Pipe("p", law="test-sub", parameters={"inertance": 1.0}, **keys).flow_law_class()
    finally:
        air.FLOW_LAWS.unregister("test-sub")
    assert off is sub
    assert issubclass(on, sub) and on.state_names == ("mdot",)
    assert on.law_class(air.Pipe("p", law=base.name, parameters={"inertance": 0.0}, **keys)) is sub


# --- no law names outside the law classes ---------------------------------------------------------
#: A comparison whose left side is a law (or thermal) name, with string literals on the right.
_COMPARE = re.compile(r"""\b[\w.]*(?:law|thermal)[\w.]*(?:\[[^\]]*\]|\(\))?\s*(?:==|!=|\bnot in\b|\bin\b)\s*"""
                      r"""[(\[{]?\s*((?:(?:None|["'][\w-]+["'])\s*,?\s*)+)""", re.IGNORECASE)
_REVERSED = re.compile(r"""["']([\w-]+)["']\s*(?:==|!=)\s*[\w.]*(?:law|thermal)""", re.IGNORECASE)
_CONSTANT = re.compile(r"""^[A-Z_]+\s*=\s*[(\[{]\s*(?:None,\s*)?((?:["'][\w-]+["']\s*,?\s*)+)[)\]}]""", re.M)


def _law_names():
    return set(air.FLOW_LAWS.names()) | set(air.CHAMBER_LAWS.names())


def _comparisons(text: str) -> list[str]:
    names = _law_names()
    hits = []
    for rx in (_COMPARE, _REVERSED, _CONSTANT):
        for m in rx.finditer(text):
            quoted = set(re.findall(r"""["']([\w-]+)["']""", m.group(1) if rx is not _REVERSED else m.group(0)))
            # a constant is a list of laws when every string in it names one
            if (quoted <= names if rx is _CONSTANT else quoted & names) and quoted:
                hits.append(m.group(0).strip())
    return hits


def test_the_grep_catches_what_the_old_code_did():
    for line in ('if law == "orifice" and b is not None:', 'if regime.law in ("laminar", "pipe"):',
                 'if law.name == "isothermal" and n != 1.0:', 'gas.thermal in ("adiabatic", "heat_transfer")',
                 'LAMINAR_LAWS = (None, "nieto2008", "laminar")', 'INERTANCE_BY_DEFAULT = ("pipe",)',
                 'if regime.thermal not in ("isothermal", "adiabatic"):', 'estimated = gas.thermal != "heat_transfer"'):
        assert _comparisons(line), line
    for line in ('if law.kind == "flow law":', 'key = "pipe" if p.name == "pipe" else p.key'):
        assert not _comparisons(line), line


def test_no_law_name_comparisons_outside_the_law_classes():
    found = {}
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        if rel in LAW_FILES:
            continue
        hits = _comparisons(path.read_text())
        if hits:
            found[rel] = hits
    assert found == {}


# --- a sweep addresses a law's keys as a fit does ----------------------------------------------------
def test_a_sweep_can_vary_a_pipe_laws_key(tmp_path):
    pytest.importorskip("xarray")
    from airspring import sweep

    bus = Path(__file__).resolve().parents[2] / "examples" / "bus.toml"
    spec = sweep.parse_spec(textwrap.dedent(f"""
        base = "{bus.as_posix()}"
        [vary]
        "pipe.minor_loss" = {{ values = [0.5, 3.0] }}
        [analyses]
        linear = true
        """), base_dir=tmp_path)
    (axis,) = spec.axes
    assert axis.name == "pipe.minor_loss" and axis.kind == "dimensionless" and axis.values == (0.5, 3.0)
    assert spec.base.with_parameter("pipe.minor_loss", 3.0).parameter("pipe.minor_loss") == 3.0


# --- the geometry is the law's ----------------------------------------------------------------------
def test_pipe_geometry_is_the_laws_parameters():
    from airspring.config.toml_writer import suspension_to_toml

    assert {"diameter", "length", "restriction"} <= set(air.flow_law("nieto2008").parameters)
    assert {"diameter", "length"} <= set(air.flow_law("pipe").parameters)
    assert not {"diameter", "length", "restriction"} & set(air.flow_law("orifice").parameters)
    assert [f.name for f in dataclasses.fields(air.Pipe)] == ["name", "law", "parameters"]
    p = air.Pipe("p", diameter=4e-3, length=1.0)
    assert dict(p.parameters)["diameter"] == 4e-3 and p.diameter == 4e-3 and p.restriction is None
    assert p.law_keys == {"inertance": 1.0, "minor_loss": 1.5, "roughness": 1.5e-6}
    assert air.Pipe("p", law="pipe", parameters={"diameter": 4e-3, "length": 1.0}) == p
    with pytest.raises(air.InputError, match=r"pipe\.diameter = -0\.003 m: must be > 0"):
        air.Pipe(diameter=-3e-3, length=1.0)
    # configs keep their keys and meaning; the writer writes them as before
    bus = air.load_config(Path(__file__).resolve().parents[2] / "examples" / "bus.toml")
    text = suspension_to_toml(bus)
    assert air.parse_config(tomllib.loads(text)).pipes == bus.pipes
    assert text.index("roughness") < text.index('diameter = "10 mm"')  # law keys, then the geometry
