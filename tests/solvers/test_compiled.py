"""The compiled engine (issue 18, item 2): the compiled right-hand side and Jacobian against the
Python core (the reference) for every built-in flow and chamber law, and the CVODE engine against
scipy's on the same runs."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from numba import njit

import airspring as air
from airspring.errors import InputError, SimulationError
from airspring.config import load_config, parse_config
from airspring.model.compiled import CompiledModel, unsupported
from airspring.model.core import Model
from airspring.model.vehicle import Damper
from airspring.physics import kernels
from airspring.physics.flow import PipeFlow
from airspring.physics.force import FORCE_LAWS, BergFriction, register_force_law
from airspring.physics.force_law import ForceEval, ForceLaw, ForceStateEval
from airspring.physics.registry import Compiled
from airspring.signals.excitation import Sine, Step
from airspring.solvers.simulate import SolverOptions, engine_for, simulate

BASE = """
[spring]
height = "250 mm"
volume = "6 L"
area = "400 cm^2"
area_slope = "-0.05 m^2/m"
min_height = "200 mm"
max_height = "300 mm"
[load]
mass = "2039 kg"
pressure = "5 bar"
"""
TANK = '[reservoir]\nvolume = "20 L"\n'
PIPES = {
    "nieto2008": TANK + '[pipe]\nlaw = "nieto2008"\nrestriction = "1e-7 m^3/(Pa*s)"\n',
    "nieto2008-geometry": TANK + '[pipe]\nlaw = "nieto2008"\ndiameter = "3 mm"\nlength = "1 m"\n',
    "laminar": TANK + '[pipe]\nlaw = "laminar"\ndiameter = "3 mm"\nlength = "1 m"\n',
    "laminar-inertance": TANK + '[pipe]\nlaw = "laminar"\ndiameter = "3 mm"\nlength = "1 m"\ninertance = true\n',
    "pipe": TANK + '[pipe]\ndiameter = "10 mm"\nlength = "1.5 m"\ninertance = false\n',
    "pipe-inertance": TANK + '[pipe]\ndiameter = "10 mm"\nlength = "1.5 m"\n',
    "orifice": TANK + '[pipe]\nlaw = "orifice"\nsonic_conductance = "2.5 dm^3/(s*bar)"\ncritical_pressure_ratio = 0.3\n',
    "closed": "",
}
GASES = {
    "isothermal": "",
    "polytropic": '[gas]\nthermal = "polytropic"\npolytropic_index = 1.3\n',
    "adiabatic": '[gas]\nthermal = "adiabatic"\n',
    "heat_transfer": '[gas]\nthermal = "heat_transfer"\n',
}
TABLE = Damper(velocity=(-1.0, -0.2, 0.0, 0.1, 0.5), force=(-8000.0, -2000.0, 0.0, 2500.0, 9000.0))


def suspension(pipe: str, gas: str, damper=None, stops: bool = False):
    text = BASE + PIPES[pipe] + GASES[gas]
    if gas == "heat_transfer":  # each chamber with its own time constant
        text = text.replace('max_height = "300 mm"', 'max_height = "300 mm"\nthermal_time_constant = "2 s"')
        text = text.replace('[reservoir]\nvolume = "20 L"', '[reservoir]\nvolume = "20 L"\nthermal_time_constant = "5 s"')
    if stops:
        text += "[stops]\n"
    s = parse_config(tomllib.loads(text))
    if damper == "linear":
        s = s.replace(damper=Damper(coefficient=3000.0))
    elif damper == "table":
        s = s.replace(damper=TABLE)
    return s


def _reference(model, u, e, ed):
    ev = model.evaluate(u[None], np.array([e]), edot=np.array([ed]), jacobian=True, want_signals=False)
    rate = ev.input_rate_jacobian[0] if ev.input_rate_jacobian is not None else np.zeros(model.n)
    return ev.rates[0], np.column_stack([ev.jacobian[0], ev.input_jacobian[0], rate])


@pytest.mark.parametrize("gas", list(GASES))
@pytest.mark.parametrize("pipe", list(PIPES))
def test_compiled_rhs_and_jacobian_match_the_core(pipe, gas):
    """Rates and d(rates)/d(u, e, edot) to 1e-12 relative (per entry) on random states: both rigs,
    without and with a linear or tabulated damper and the stops; states include chamber pressures
    0.3 of the other's, so the pipe law chokes."""
    rng = np.random.default_rng(abs(hash((pipe, gas))) % 2**32)
    for rig in ("mass", "stiffness"):
        for damper, stops in ((None, False), ("linear", True), ("table", True)):
            model = Model([suspension(pipe, gas, damper, stops)], rig)
            assert unsupported(model) is None
            cm = CompiledModel(model)
            u0, sc = model.equilibrium()[0], model.scales()[0]
            cm_idx = model.layout.chamber_mass
            for k in range(5):
                u = u0 + sc * rng.normal(size=u0.size) * (0.05 if k else 0.0)
                if rig == "mass":
                    u[0] = 0.02 * rng.normal()
                if k >= 3 and len(cm_idx) > 1:
                    u[cm_idx[k - 3]] *= 0.3
                e, ed = 0.01 * rng.normal(), 0.3 * rng.normal()
                r_ref, J_ref = _reference(model, u, e, ed)
                r, J = cm.evaluate(u, e, ed, jacobian=True)
                tiny = 1e-300 + 1e-14 * np.abs(r_ref).max()
                assert np.all(np.abs(r - r_ref) <= 1e-12 * np.abs(r_ref) + tiny), (rig, damper, k)
                row = 1e-13 * np.abs(J_ref).max(axis=1, keepdims=True) + 1e-300
                assert np.all(np.abs(J - J_ref) <= 1e-12 * np.abs(J_ref) + row), (rig, damper, k)


def test_height_kernel():
    model = Model([suspension("pipe", "isothermal")], "mass")
    cm = CompiledModel(model)
    u = model.equilibrium()[0]
    u[0] = 3e-3
    assert cm.height(u, 1e-3) == pytest.approx(float(model.height(u[None], np.array([1e-3]))[0]), rel=1e-15)


@pytest.mark.parametrize("pipe,gas", [("pipe-inertance", "isothermal"), ("orifice", "heat_transfer"),
                                      pytest.param("pipe", "polytropic", marks=pytest.mark.acceptance),
                                      ("laminar", "adiabatic")])
def test_compiled_engine_agrees_with_scipy(pipe, gas):
    """A 10 mm step over 0.4 s at rtol 1e-8: the compiled engine within 1e-5 of the motion's size of
    a tight scipy reference (rtol 1e-10), as the scipy engine is; the same result fields."""
    s = suspension(pipe, gas, "linear", True)
    t = np.linspace(0.0, 0.4, 81)
    a = simulate(s, Step(0.01), 0.4, t_eval=t, options=SolverOptions(engine="compiled"), warn=False)
    ref = simulate(s, Step(0.01), 0.4, t_eval=t, options=SolverOptions(engine="scipy", rtol=1e-10, atol=1e-12),
                   warn=False)
    assert a.nfev > 0 and a.state_names == ref.state_names and a.rig == ref.rig == "mass"
    assert np.max(np.abs(a.x - ref.x)) < 1e-5 * np.max(np.abs(ref.x))
    assert np.max(np.abs(a.ps - ref.ps)) < 1e-5 * np.ptp(ref.ps)
    assert (a.ts is None) == (ref.ts is None)
    # the exact air balance: the air mass is a sum of states
    assert np.max(np.abs(a.air_mass / a.air_mass[0] - 1.0)) < 1e-12


def test_compiled_engine_on_the_stiffness_rig_and_a_closed_spring():
    for pipe in ("closed", "laminar-inertance"):
        s = suspension(pipe, "isothermal", "table", True)
        ex = Sine(amplitude=0.02, frequency=1.5)
        t = np.linspace(0.0, 1.0, 201)
        a, b = (simulate(s, ex, 1.0, rig="stiffness", t_eval=t, options=SolverOptions(engine=eng), warn=False)
                for eng in ("compiled", "scipy"))
        assert np.max(np.abs(a.force - b.force)) < 1e-6 * np.ptp(b.force)


def test_stroke_limit_stops_both_engines_alike():
    """A sine on the stiffness rig past V_s(z) = 0 (z = 100 mm): both engines stop at the crossing
    with the same error, naming the height and the time."""
    s = suspension("nieto2008", "isothermal")
    ex = Sine(amplitude=0.2, frequency=1.0)
    times = {}
    for eng in ("compiled", "scipy"):
        with pytest.raises(SimulationError, match="left the physical range") as err:
            simulate(s, ex, 1.0, rig="stiffness", options=SolverOptions(engine=eng), warn=False)
        times[eng] = err.value.outside["time"]
    t_cross = 0.5 + np.arcsin((0.15 - 1e-6) / 0.2) / (2 * np.pi)  # z0 - V0/kappa = 100 mm
    assert times["compiled"] == pytest.approx(t_cross, abs=1e-6)
    assert times["compiled"] == pytest.approx(times["scipy"], abs=1e-6)


def test_validity_checks_see_the_solver_steps():
    """The 4 mm pipe's flow peaks between 0.1 s output samples after a step (tests/solvers/
    test_nonlinear.py): the compiled engine's steps show it too."""
    s = load_config("nieto2008").replace(pipes=(air.Pipe(name="mid", diameter=4e-3, length=1.0, law="nieto2008"),))
    with pytest.warns(air.ValidityWarning, match=r"Reynolds number up to \d+ \(> 2300\)"):
        res = simulate(s, Step(3e-4, time=0.55), 1.0, n_points=11, options=SolverOptions(engine="compiled"))
    assert res.reynolds.max() < 2300  # the samples alone would not show it


def test_engine_option_and_fallbacks():
    with pytest.raises(InputError, match="engine = 'fast'"):
        SolverOptions(engine="fast")
    rig = load_config("nieto2008").with_pipe("cr1e-6")
    mass = Model([rig], "mass")
    assert engine_for(mass, SolverOptions()) == "compiled"
    assert engine_for(mass, SolverOptions(engine="scipy")) == "scipy"
    assert engine_for(Model([rig], "stiffness"), SolverOptions()) == "compiled"
    batch = Model([rig] * 2, "mass")
    assert engine_for(batch, SolverOptions()) == "scipy"  # a batch without output times
    assert engine_for(batch, SolverOptions(), t_eval=np.linspace(0, 1, 3)) == "compiled"


QUARTER = Path(__file__).parents[2] / "examples" / "quarter_car.toml"


@pytest.mark.parametrize("damper", ["linear", "table"])
def test_compiled_quarter_car_matches_the_core(damper):
    """The quarter car (body, wheel, one-sided tyre with damping, damper, stops): rates and
    Jacobian to 1e-12, the tyre on the road and lifted off it."""
    qc = load_config(QUARTER).with_pipe("cr1e-6")
    if damper == "table":
        qc = qc.replace(damper=TABLE)
    for s in (qc, qc.replace(pipes=(air.Pipe("pipe", diameter=4e-3, length=1.0),))):
        model = Model([s], "quarter")
        assert unsupported(model) is None
        cm = CompiledModel(model)
        rng = np.random.default_rng(7)
        u0, sc = model.equilibrium()[0], model.scales()[0]
        for k in range(6):
            u = u0 + sc * rng.normal(size=u0.size) * 0.05
            u[:4] = 0.01 * rng.normal(size=4)
            u[2] = 0.05 if k % 2 else u[2]  # the wheel 50 mm up: the tyre off the road
            e, ed = 0.01 * rng.normal(), 0.3 * rng.normal()
            r_ref, J_ref = _reference(model, u, e, ed)
            r, J = cm.evaluate(u, e, ed, jacobian=True)
            assert np.all(np.abs(r - r_ref) <= 1e-12 * np.abs(r_ref) + 1e-14 * np.abs(r_ref).max()), k
            row = 1e-13 * np.abs(J_ref).max(axis=1, keepdims=True) + 1e-300
            assert np.all(np.abs(J - J_ref) <= 1e-12 * np.abs(J_ref) + row), k
        assert cm.height(u, e) == pytest.approx(float(model.height(u[None], np.array([e]))[0]), rel=1e-15)


#: One force element of each built-in force law (issue 20), in its config table.
FORCES = {
    "berg": '[spring.friction]\nlaw = "berg"\nmax_force = "150 N"\nhalf_displacement = "0.5 mm"\n',
    "berg-viscous": '[spring.friction]\nlaw = "berg"\nmax_force = "150 N"\nhalf_displacement = "0.5 mm"\n'
                    'regularization = "2 um"\nviscous_stiffness = "50 kN/m"\nviscous_damping = "500 N*s/m"\n'
                    'elastic_stiffness = "10 kN/m"\n',
    "dahl": '[spring.friction]\nlaw = "dahl"\ncoulomb_force = "20 N"\nstiffness = "20 kN/m"\nexponent = 1.5\n',
    "lugre": '[spring.friction]\nlaw = "lugre"\ncoulomb_force = "20 N"\nstatic_force = "30 N"\nstiffness = "100 kN/m"\n'
             'bristle_damping = "30 N*s/m"\nviscous_damping = "10 N*s/m"\n',
    "maxwell": '[spring.rubber]\nlaw = "maxwell"\nstiffness = "5 kN/m"\nbranch_stiffness = "50 kN/m"\n'
               'branch_damping = "500 N*s/m"\n',
    "maxwell-3": '[spring.rubber]\nlaw = "maxwell"\nbranch_stiffness = "50 kN/m"\nbranch_damping = "500 N*s/m"\n'
                 'branch_stiffness_2 = "20 kN/m"\nbranch_damping_2 = "50 N*s/m"\nbranch_stiffness_3 = "5 kN/m"\n'
                 'branch_damping_3 = "5 N*s/m"\n',
    "fractional": '[spring.rubber]\nlaw = "fractional"\nstiffness = "5 kN/m"\nfractional_stiffness = "20 kN/m"\n'
                  'order = 0.3\n',
    "kelvin_voigt": '[spring.rubber]\nlaw = "kelvin_voigt"\nstiffness = "5 kN/m"\ndamping = "300 N*s/m"\n',
}


def _forced(*names, damper=None, pipe="pipe-inertance"):
    """The test suspension with the stops and the force elements ``names`` of :data:`FORCES`."""
    s = parse_config(tomllib.loads(BASE + PIPES[pipe] + "[stops]\n" + "".join(FORCES[n] for n in names)))
    return s.replace(damper=TABLE) if damper == "table" else s


def _force_states(model, rng, k):
    """Random states about equilibrium with the force laws' states spread over their range: Berg's
    direction sigma at +-1 (and its force past F_max, the pull-back branch) for some k."""
    u = model.equilibrium()[0] + model.scales()[0] * rng.normal(size=model.n) * 0.3
    for name, i in zip(model.state_names, range(model.n)):
        if name.endswith(".sigma") and k in (1, 2):
            u[i] = (-1.0) ** k
        if name == "friction.F" and k == 2:
            u[i] = 1.2 * 150.0
    return u


@pytest.mark.parametrize("law", list(FORCES))
def test_compiled_force_laws_match_the_core(law):
    """Each built-in force law (friction, rubber; issue 20) in the compiled assembly: rates and
    d(rates)/d(u, e, edot) to 1e-12 of the Python core on the three rigs, its states after all
    others, at rest (dz/dt = 0: the laws' sgn(v) = 0) and moving both ways."""
    rng = np.random.default_rng(sum(map(ord, law)))
    s = _forced(law)
    qc = load_config(QUARTER).with_pipe("cr1e-6").replace(forces=s.forces)
    for rig, sus in (("mass", s), ("stiffness", s), ("quarter", qc)):
        model = Model([sus], rig)
        assert unsupported(model) is None, rig
        sl = model.elements.states[-1]
        assert sl.stop == model.n and all(q.startswith(s.forces[0].slot + ".") for q in model.state_names[sl])
        for k in range(6):
            u = _force_states(model, rng, k)
            e, ed = 0.01 * rng.normal(), 0.3 * rng.normal()
            if rig == "quarter":
                u[:4] = 0.01 * rng.normal(size=4)
            if k == 0:  # at rest: dz/dt = 0 exactly
                ed = 0.0
                if rig != "stiffness":
                    u[1] = u[3] if rig == "quarter" else 0.0
            _check_kernel(model, u, e, ed)


def test_compiled_force_elements_together_match_the_core():
    """A table damper, the stops, Berg's friction with its viscous branch and a fractional rubber
    element at once: each element's states at their own offsets, the forces summed."""
    rng = np.random.default_rng(20)
    model = Model([_forced("berg-viscous", "fractional", damper="table")], "mass")
    assert model.elements.slots == ["damper", "stops", "friction", "rubber"]
    assert unsupported(model) is None
    for k in range(4):
        _check_kernel(model, _force_states(model, rng, k), 0.01 * rng.normal(), 0.3 * rng.normal())


@pytest.mark.parametrize("law", ["berg", "maxwell", *(pytest.param(x, marks=pytest.mark.acceptance)
                                                    for x in ("berg-viscous", "dahl", "lugre", "fractional"))])
def test_compiled_engine_with_a_force_law_agrees_with_scipy(law):
    """A 10 mm step with friction or rubber (issue 20): the compiled engine (no longer the Python
    core) within 1e-5 of the motion's size of a tight scipy reference (rtol 1e-10)."""
    s = _forced(law)
    assert engine_for(Model([s], "mass"), SolverOptions()) == "compiled"
    t = np.linspace(0.0, 0.2, 41)
    a = simulate(s, Step(0.01), 0.2, t_eval=t, options=SolverOptions(engine="compiled"), warn=False)
    ref = simulate(s, Step(0.01), 0.2, t_eval=t, options=SolverOptions(engine="scipy", rtol=1e-10, atol=1e-12),
                   warn=False)
    assert a.state_names == ref.state_names
    assert np.max(np.abs(a.x - ref.x)) < 1e-5 * np.max(np.abs(ref.x))
    assert np.max(np.abs(a.ps - ref.ps)) < 1e-5 * np.ptp(ref.ps)


@pytest.mark.acceptance  # the scipy reference takes ~30 s
def test_compiled_engine_through_berg_reversals_agrees_with_scipy():
    """A 3 mm, 5 Hz sine through Berg's friction: reversals every 0.1 s, each a fast transient of
    its direction state over a travel delta = x_2/1000; the compiled engine within 1e-5 of the
    motion's size of a tight scipy reference."""
    s = _forced("berg")
    t = np.linspace(0.0, 0.3, 61)
    a, ref = (simulate(s, Sine(0.003, 5.0), 0.3, t_eval=t, options=o, warn=False)
              for o in (SolverOptions(engine="compiled"), SolverOptions(engine="scipy", rtol=1e-10, atol=1e-12)))
    assert np.max(np.abs(a.x - ref.x)) < 1e-5 * np.max(np.abs(ref.x))
    assert np.max(np.abs(a.ps - ref.ps)) < 1e-5 * np.ptp(ref.ps)


class Hardening(ForceLaw):
    """A plug-in force law with a state: a cubic spring and a relaxing branch,
    ``F_e = -(k x + k_3 x^3 + f)``, ``df/dt = c v - f / tau``."""

    signal = "element_force"
    state_names = ("f",)
    parameters = {"stiffness": air.Param("stiffness", 1e4, "k"), "cubic": air.Param("N/m^3", 1e9, "k_3"),
                  "damping": air.Param("damping", 200.0, "c"), "time": air.Param("time", 0.05, "tau")}

    def force(self, z, zd, q=()):
        x = z - self.rest_height
        return ForceEval(-(self.stiffness * x + self.cubic * x**3 + q[0]),
                         -(self.stiffness + 3.0 * self.cubic * x**2) + 0.0 * zd, 0.0 * zd, (-1.0 + 0.0 * zd,))

    def state_rates(self, z, zd, q):
        zero = 0.0 * zd
        return ForceStateEval((self.damping * zd - q[0] / self.time,), (zero,), (self.damping + zero,),
                              ((-1.0 / self.time + zero,),))


@njit(cache=True)
def hardening_force(z, zd, q, par, out):
    """The compiled form of :class:`Hardening`; par = [k, k_3, c, tau, rest]."""
    x = z - par[4]
    out[0] = -(par[0] * x + par[1] * x**3 + q[0])
    out[1] = -(par[0] + 3.0 * par[1] * x**2)
    out[2] = 0.0
    out[3] = -1.0


@njit(cache=True)
def hardening_state_rates(z, zd, q, par, out):
    out[0, 0] = par[2] * zd - q[0] / par[3]
    out[0, 1] = 0.0
    out[0, 2] = par[2]
    out[0, 3] = -1.0 / par[3]


class FastHardening(Hardening):
    def compiled(self):
        return Compiled({"force": hardening_force, "state_rates": hardening_state_rates},
                        self._floats("stiffness", "cubic", "damping", "time", "rest_height"))


class SlowBerg(BergFriction):
    """A plug-in subclass of Berg's law that changes its rates: the inherited compiled form must not
    be used."""

    def state_rates(self, z, zd, q):
        ev = super().state_rates(z, zd, q)
        return ForceStateEval(tuple(0.5 * r for r in ev.rate), ev.d_z, ev.d_zd, ev.d_q)


def _with_force(slot, law, **params):
    from airspring.model.vehicle import ForceElement

    return _forced().replace(forces=(ForceElement(slot, law, tuple(params.items())),))


def test_plug_in_force_laws_without_a_compiled_form_march_through_the_core():
    register_force_law("test-jit-hardening", Hardening)
    register_force_law("test-jit-slow-berg", SlowBerg)
    try:
        for s, name in ((_with_force("rubber", "test-jit-hardening"), "'test-jit-hardening' (Hardening)"),
                        (_with_force("friction", "test-jit-slow-berg", max_force=150.0, half_displacement=5e-4),
                         "'berg' (SlowBerg)")):
            model = Model([s], "mass")
            slot = s.forces[0].slot
            assert unsupported(model) == f"force law {name} of [spring.{slot}] has no compiled form"
            assert engine_for(model, SolverOptions()) == "scipy"
    finally:
        FORCE_LAWS.unregister("test-jit-hardening")
        FORCE_LAWS.unregister("test-jit-slow-berg")


@pytest.mark.acceptance  # compiles a new assembly and its callbacks for the plug-in's kernels (a minute)
def test_plug_in_force_law_with_a_compiled_form_takes_the_fast_path():
    """A plug-in force law with a compiled form, beside a built-in one (the stops, a table damper):
    its own assembly, its kernels dispatched by its code, to 1e-12 of the core; marching agrees
    with scipy."""
    register_force_law("test-jit-fast-hardening", FastHardening)
    try:
        s = _with_force("rubber", "test-jit-fast-hardening").replace(damper=TABLE)
        model = Model([s], "mass")
        assert unsupported(model) is None and engine_for(model, SolverOptions()) == "compiled"
        cm = CompiledModel(model)
        assert cm.module.__name__.startswith("airspring_assembly_")
        rng = np.random.default_rng(3)
        for k in range(4):
            u = model.equilibrium()[0] + model.scales()[0] * rng.normal(size=model.n) * 0.3
            _check_kernel(model, u, 0.01 * rng.normal(), 0.3 * rng.normal())
        t = np.linspace(0.0, 0.2, 41)
        a, b = (simulate(s, Step(0.01), 0.2, t_eval=t, options=o, warn=False)
                for o in (SolverOptions(engine="compiled"), SolverOptions(engine="scipy", rtol=1e-10, atol=1e-12)))
        assert np.max(np.abs(a.x - b.x)) < 1e-5 * np.max(np.abs(b.x))
    finally:
        FORCE_LAWS.unregister("test-jit-fast-hardening")


@pytest.mark.acceptance  # the scipy reference at rtol 1e-10 takes minutes
def test_compiled_road_run_agrees_with_scipy():
    """A 1.5 s class-C road run of the quarter car (tyre damping: the road's rate as input) on both
    engines, within 1e-5 of the travel's size of a tight scipy reference."""
    from airspring.signals.road import RoadExcitation

    qc = load_config(QUARTER).with_pipe("cr1e-6")
    ex = RoadExcitation("C", 20.0, 1.5, seed=3)
    t = np.linspace(0.0, 1.5, 301)
    a = simulate(qc, ex, 1.5, rig="quarter", t_eval=t, options=SolverOptions(engine="compiled"), warn=False)
    ref = simulate(qc, ex, 1.5, rig="quarter", t_eval=t,
                   options=SolverOptions(method="BDF", engine="scipy", rtol=1e-10, atol=1e-12), warn=False)
    travel = ref.signals["travel"]
    assert np.max(np.abs(a.signals["travel"] - travel)) < 1e-5 * np.max(np.abs(travel))
    assert np.max(np.abs(a.signals["tyre_force"] - ref.signals["tyre_force"])) < 1e-5 * np.ptp(ref.signals["tyre_force"])


def _tabulated(s):
    """``s`` with a curved characterization table of its spring (A_s with a quadratic term, V_s its
    integral), tabulated every 5 mm over +-40 mm about the ride height, which is a knot."""
    from airspring.model.components import AirSpring, SpringTable

    sp = s.spring
    z = np.round(sp.height + np.linspace(-0.04, 0.04, 17), 12)
    dz = z - sp.height
    area = sp.area + sp.area_slope * dz + 0.8 * dz**2
    vol = sp.volume + sp.area * dz + 0.5 * sp.area_slope * dz**2 + 0.8 * dz**3 / 3
    return s.replace(spring=AirSpring(height=sp.height, table=SpringTable(tuple(z), tuple(area), tuple(vol))))


def _levelling(s, **changes):
    import dataclasses

    return s.replace(levelling=dataclasses.replace(s.levelling, **changes))


def _check_kernel(model, u, e, ed):
    r_ref, J_ref = _reference(model, u, e, ed)
    r, J = CompiledModel(model).evaluate(u, e, ed, jacobian=True)
    assert np.all(np.abs(r - r_ref) <= 1e-12 * np.abs(r_ref) + 1e-14 * np.abs(r_ref).max())
    row = 1e-13 * np.abs(J_ref).max(axis=1, keepdims=True) + 1e-300
    assert np.all(np.abs(J - J_ref) <= 1e-12 * np.abs(J_ref) + row)


@pytest.mark.parametrize("rig", ["mass", "stiffness", "quarter"])
def test_compiled_spring_table_matches_the_core(rig):
    """A characterization table (PCHIP A_s(z), V_s(z)): rates and Jacobian to 1e-12 at heights on
    knots, between them and beyond the table (its end cubics extended)."""
    base = load_config(QUARTER).with_pipe("cr1e-6") if rig == "quarter" else suspension("pipe", "polytropic", "table", True)
    model = Model([_tabulated(base)], rig)
    assert not model.geometry.linear and unsupported(model) is None
    u0 = model.equilibrium()[0]
    rng = np.random.default_rng(3)
    for dz in (0.0, 0.005, -0.0123, 0.0371, 0.045, -0.047):
        u = u0 * (1.0 + 0.01 * rng.normal(size=u0.size))
        if rig != "stiffness":
            u[0] = dz + (u[2] if rig == "quarter" else 0.0)
        e = dz if rig == "stiffness" else 0.0
        _check_kernel(model, u, e, 0.2 * rng.normal())


@pytest.mark.parametrize("rig", ["mass", "quarter"])
@pytest.mark.parametrize("kind, into", [("lag", "spring"), ("dead_time", "reservoir")])
def test_compiled_levelling_valve_matches_the_core(rig, kind, into):
    """The levelling valve (sensor lags, fill and exhaust valves closed, opening and fully open,
    air counters): rates and Jacobian to 1e-12; a supply below the chamber's pressure takes air
    back through the fill valve as in the core."""
    s = _levelling(load_config(QUARTER).with_pipe("cr1e-6"), delay_kind=kind, into=into)
    model = Model([s], rig, levelling=True)
    assert unsupported(model) is None and engine_for(model, SolverOptions()) == "compiled"
    lv = model.levelling
    u0 = model.equilibrium()[0]
    rng = np.random.default_rng(5)
    for sensed in (-3.15e-3, -3.2e-3, -4e-3, 0.0, 1e-3, 3.1e-3, 3.25e-3, 8e-3):
        u = u0 * (1.0 + 0.01 * rng.normal(size=u0.size))
        u[0] = 0.004 * rng.normal()
        u[lv.start:lv.start + lv.stages] = sensed * (1.0 + 0.02 * rng.normal(size=lv.stages))
        u[lv.air_in], u[lv.air_in + 1] = 1e-4, 2e-5
        _check_kernel(model, u, 1e-4, 0.1)
    low = Model([_levelling(s, supply_pressure=0.5e5)], rig, levelling=True)
    u = low.equilibrium()[0]
    u[low.levelling.start:low.levelling.start + low.levelling.stages] = -5e-3
    _check_kernel(low, u, 0.0, 0.0)


def test_compiled_level_run_agrees_with_scipy():
    """The documented level run (examples/quarter_car.toml, pipe cr1e-6, +30 kg, here 6 s) on both
    engines: the same heights to 1e-6 of the excursion, the same relevel time, the exact air
    balance on each."""
    from airspring.analysis.load_step import level

    car = load_config(QUARTER).with_pipe("cr1e-6")
    a, b = (level(car, 30.0, 6.0, n_points=601, options=SolverOptions(rtol=1e-7, engine=eng), warn=False).runs[0]
            for eng in ("compiled", "scipy"))
    assert np.max(np.abs(a.z - b.z)) < 1e-6 * np.ptp(b.z)
    assert a.relevel_time == pytest.approx(b.relevel_time, abs=2e-3)
    for r in (a, b):
        assert abs(r.to_dict()["air_balance_error"]) <= 1e-9
    # the base at rest is a constant input: evaluated in the kernel, no Python call per evaluation
    from airspring.analysis.load_step import _Rest
    from airspring.solvers.compiled_march import scalar_input

    assert scalar_input(_Rest())[2] and float(_Rest()(3.0)) == 0.0 and _Rest().breakpoints(0.0, 60.0) == []


def test_compiled_table_spring_step_agrees_with_scipy():
    s = _tabulated(suspension("pipe-inertance", "polytropic", "linear", True))
    t = np.linspace(0.0, 0.4, 81)
    a, b = (simulate(s, Step(0.01), 0.4, t_eval=t, options=SolverOptions(engine=eng, rtol=1e-8), warn=False)
            for eng in ("compiled", "scipy"))
    assert np.max(np.abs(a.x - b.x)) < 1e-5 * np.max(np.abs(b.x))
    assert np.max(np.abs(a.ps - b.ps)) < 1e-5 * np.ptp(b.ps)


class Leak(air.FlowLaw):
    """Linear leak ``mdot = G (P_up - P_down)``, no compiled form."""

    parameters = {"conductance": air.Param("kg/(s*Pa)", doc="G")}

    def __init__(self, conductance):
        self.conductance = conductance

    def mass_flow(self, p_up, p_down, q=()):
        g = self.conductance
        return g * (p_up - p_down), g + 0.0 * p_up, -g + 0.0 * p_up, None


class SlowPipe(PipeFlow):
    """A plug-in subclass of a built-in law that changes its flow: the inherited compiled form must
    not be used."""

    @classmethod
    def law_class(cls, pipe):
        return cls

    def mass_flow(self, p_up, p_down, q=(), T=None):
        out = super().mass_flow(p_up, p_down, q, T)
        return (0.5 * out[0], 0.5 * out[1], 0.5 * out[2]) + tuple(out[3:])


def test_plug_in_laws_without_a_compiled_form_march_through_the_core():
    air.register_flow_law("test-jit-leak", Leak)
    air.register_flow_law("test-jit-slow", SlowPipe)
    try:
        base = load_config("nieto2008")
        leak = base.replace(pipes=(air.Pipe("leak", law="test-jit-leak", parameters={"conductance": 3e-7}),))
        slow = base.replace(pipes=(air.Pipe("slow", law="test-jit-slow", diameter=4e-3, length=1.0,
                                            parameters={"inertance": 0.0}),))
        for s, name in ((leak, "Leak"), (slow, "SlowPipe")):
            model = Model([s], "mass")
            assert unsupported(model) == f"flow law {name} has no compiled form"
            assert engine_for(model, SolverOptions()) == "scipy"
            r = simulate(s, Step(1e-3), 0.2, n_points=21, warn=False)
            assert r.success
    finally:
        air.FLOW_LAWS.unregister("test-jit-leak")
        air.FLOW_LAWS.unregister("test-jit-slow")


@njit(cache=True)
def leak_mass_flow(p_up, p_down, q, T, par, out):
    """The compiled form of :class:`Leak`: ``out = [mdot, d_up, d_down, d_T]``, par = [G]."""
    g = par[0]
    out[0] = g * (p_up - p_down)
    out[1] = g
    out[2] = -g
    out[3] = 0.0


class FastLeak(Leak):
    """:class:`Leak` with a compiled form: the fast path of a plug-in law (README, "Adding a law")."""

    def compiled(self):
        return Compiled({"mass_flow": leak_mass_flow, "state_rates": kernels.no_state_rates},
                        self._floats("conductance"))


@pytest.mark.acceptance  # compiles a new assembly for the plug-in's kernel on a cold cache (~20 s)
def test_plug_in_law_with_a_compiled_form_takes_the_fast_path():
    air.register_flow_law("test-jit-fast-leak", FastLeak)
    try:
        s = load_config("nieto2008").replace(
            pipes=(air.Pipe("leak", law="test-jit-fast-leak", parameters={"conductance": 3e-7}),))
        model = Model([s], "mass")
        assert unsupported(model) is None and engine_for(model, SolverOptions()) == "compiled"
        cm = CompiledModel(model)
        assert cm.module.__name__.startswith("airspring_assembly_")  # its own assembly, not the built-in one
        u = model.equilibrium()[0]
        u[model.layout.chamber_mass[1]] *= 0.99
        r_ref, J_ref = _reference(model, u, 1e-3, 0.0)
        r, J = cm.evaluate(u, 1e-3, 0.0, jacobian=True)
        assert np.allclose(r, r_ref, rtol=1e-12, atol=1e-14 * np.abs(r_ref).max())
        assert np.allclose(J, J_ref, rtol=1e-12, atol=1e-14 * np.abs(J_ref).max())
        t = np.linspace(0, 0.5, 51)
        a, b = (simulate(s, Step(1e-3), 0.5, t_eval=t, options=SolverOptions(engine=eng), warn=False)
                for eng in ("compiled", "scipy"))
        assert np.max(np.abs(a.x - b.x)) < 1e-5 * np.max(np.abs(b.x))
    finally:
        air.FLOW_LAWS.unregister("test-jit-fast-leak")


def test_compiled_excitation_matches_python():
    """The kernel's excitation (a spline road, a sine, a ramped step, a bump) equals the Python one, input
    and rate, to 1e-12 at random times (inside and outside the road's duration); excitations
    without a compiled form stay in Python."""
    from airspring.model import assembly
    from airspring.signals.excitation import Bump, Square
    from airspring.signals.road import RoadExcitation
    from airspring.solvers.compiled_march import pack_input

    rng = np.random.default_rng(7)
    cases = [RoadExcitation("C", 20.0, 1.0, seed=2, interpolation="quintic"),
             RoadExcitation("D", 15.0, 0.8, seed=5, interpolation="cubic"),
             RoadExcitation("C", 20.0, 1.0, seed=2, interpolation="quintic", offset=2.63),  # a rear wheel's start
             Sine(0.01, 3.0, 0.4), Step(0.01, 0.1, 0.05), Bump(0.05, 0.5, 5.0, time=0.2)]
    for ex in cases:
        X = pack_input(ex)
        ts = np.concatenate([rng.uniform(-0.2, 1.2, 300), [0.0, 0.1, 0.15, 0.8, 1.0]])
        e = np.array([assembly.excitation(t, X) for t in ts])
        ref_e = np.array([float(ex(t)) for t in ts])
        ref_r = np.array([ex.rate(t) for t in ts])
        assert np.max(np.abs(e[:, 0] - ref_e)) <= 1e-12 * np.max(np.abs(ref_e)), ex
        assert np.max(np.abs(e[:, 1] - ref_r)) <= 1e-12 * np.max(np.abs(ref_r)), ex
        X[3] = 0.0  # a model that does not use the rate
        assert all(assembly.excitation(t, X)[1] == 0.0 for t in ts[:20])
    assert pack_input(RoadExcitation("C", 20.0, 1.0)) is None  # linear interpolation: Python
    assert pack_input(Square(0.01, 1.0)) is None
    assert pack_input(Step(0.01)) is None  # ideal: a constant per segment


def test_compiled_sweeps_match_python():
    """The stepped sine, the chirp (logarithmic, linear, held at f1 after the sweep) and the
    run-up-down in the kernel equal the Python ones to 1e-12, inside a segment (a stepped sine's
    dwell); their rate is the Python central difference to 1e-6 of its size."""
    from airspring.model import assembly
    from airspring.signals.excitation import Chirp, RunUpDown, SteppedSine
    from airspring.solvers.compiled_march import pack_input

    rng = np.random.default_rng(11)
    ss = SteppedSine(0.005, (0.5, 1.2, 3.0, 7.0), 1.5)
    cases = [(ss, (1.5, 3.0)), (ss, (4.5, 6.0)), (Chirp(0.005, 0.5, 7.0, 4.0), (0.0, 5.0)),
             (Chirp(0.002, 1.0, 3.0, 2.0, method="linear"), (0.0, 3.0)),
             (RunUpDown(0.004, 0.5, 6.0, 1.0, 0.5), (0.0, 3.0))]
    for ex, (lo, hi) in cases:
        X = pack_input(ex)
        d = 1e-10 * (hi - lo)
        X[1], X[2] = lo + d, hi - d
        ts = rng.uniform(lo + 1e-3, hi - 1e-3, 200)
        e = np.array([assembly.excitation(t, X) for t in ts])
        ref_e = np.array([float(ex(t)) for t in ts])
        ref_r = np.array([ex.rate(t, lo + d, hi - d) for t in ts])
        assert np.max(np.abs(e[:, 0] - ref_e)) <= 1e-12 * np.max(np.abs(ref_e)), ex
        assert np.max(np.abs(e[:, 1] - ref_r)) <= 1e-6 * np.max(np.abs(ref_r)), ex


def test_compiled_spline_road_input_in_the_kernel():
    """A quintic-spline road run of the quarter car: the input evaluated in the kernel gives the
    run of the Python input (same solver, same equations, to 1e-9) and agrees with the scipy engine
    at the solvers' tolerance."""
    import airspring.solvers.compiled_march as cmarch
    from airspring.signals.road import RoadExcitation

    qc = load_config(QUARTER).with_pipe("cr1e-6")
    ex = RoadExcitation("C", 20.0, 0.3, seed=3, interpolation="quintic")
    t = np.linspace(0.0, 0.3, 61)
    run = lambda engine: simulate(qc, ex, 0.3, rig="quarter", t_eval=t,  # noqa: E731
                                  options=SolverOptions(method="BDF", engine=engine), warn=False)
    a = run("compiled")
    pack = cmarch.pack_input
    try:
        cmarch.pack_input = lambda ex, uses_rate=True: None
        py = run("compiled")
    finally:
        cmarch.pack_input = pack
    ref = run("scipy")
    travel = ref.signals["travel"]
    assert np.max(np.abs(a.signals["travel"] - py.signals["travel"])) < 1e-9 * np.max(np.abs(travel))
    assert np.max(np.abs(a.signals["travel"] - travel)) < 1e-5 * np.max(np.abs(travel))
    assert np.max(np.abs(a.signals["tyre_force"] - ref.signals["tyre_force"])) < 1e-5 * np.ptp(ref.signals["tyre_force"])


def test_compiled_switching_run_agrees_with_scipy():
    """The switching suspension (nieto2008, a chirp through the transition, the known-frequency
    rule) on both engines: the same switch, the states to 1e-5 of their size, the exact air
    balance through the switch; a stepped sine (a restart at every dwell) too."""
    import warnings

    from airspring.control.controllers import KnownFrequency
    from airspring.signals.excitation import Chirp, SteppedSine
    from airspring.solvers.switching import _engine, simulate_switching, strategy_pipes

    s = load_config("nieto2008")
    below, above = strategy_pipes(s)
    for ex, T in ((Chirp(5e-3, 1.0, 5.0, 3.0), 3.0), (SteppedSine(5e-3, (1.5, 2.0, 3.5), 1.0), 3.0)):
        runs = {}
        for eng in ("compiled", "scipy"):
            ctrl = KnownFrequency(2.6, below, above, hysteresis=0.0, min_dwell=0.0)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                runs[eng] = simulate_switching(s, ex, T, ctrl, options=SolverOptions(rtol=1e-8, engine=eng))
        a, b = runs["compiled"], runs["scipy"]
        assert a.switches == b.switches == 1 and np.allclose(a.switch_times, b.switch_times, rtol=0, atol=1e-12)
        assert np.array_equal(a.valve, b.valve)
        scale = np.max(np.abs(b.result.states), axis=1, keepdims=True)
        assert np.max(np.abs(a.result.states - b.result.states) / scale) < 1e-5
        assert np.max(np.abs(a.result.air_mass / a.result.air_mass[0] - 1.0)) < 1e-12
    from airspring.solvers.simulate import NonlinearModel

    nm = NonlinearModel(s.with_pipe(below), "mass")
    assert _engine([nm], SolverOptions(), np.linspace(0, 1, 3)) == "compiled"
    assert _engine([nm], SolverOptions(engine="scipy"), np.linspace(0, 1, 3)) == "scipy"


def test_compiled_switching_run_out_of_the_stroke_says_so_as_scipy():
    """A 60 mm chirp drives the spring past its stroke: both engines stop with the same error at
    the same control instant."""
    from airspring.control.controllers import KnownFrequency
    from airspring.signals.excitation import Chirp
    from airspring.solvers.switching import simulate_switching, strategy_pipes

    s = load_config("nieto2008")
    below, above = strategy_pipes(s)
    times = []
    for eng in ("compiled", "scipy"):
        with pytest.raises(SimulationError, match=r"left the physical range") as err:
            simulate_switching(s, Chirp(0.06, 1.0, 4.0, 3.0), 3.0, KnownFrequency(2.6, below, above),
                               options=SolverOptions(engine=eng), warn=False)
        times.append(float(str(err.value).split(" at t = ")[1].split(" s")[0]))
    assert times[0] == pytest.approx(times[1], abs=0.01)


def test_compiled_switching_keeps_the_order_of_the_output_times():
    from airspring.control.controllers import FixedValve
    from airspring.solvers.switching import simulate_switching

    s = load_config("nieto2008")
    t = np.array([0.3, 0.1, 0.2, 0.0])
    a = simulate_switching(s, Sine(0.005, 2.0), 0.3, FixedValve(s.pipes[0].name), t_eval=t, warn=False)
    b = simulate_switching(s, Sine(0.005, 2.0), 0.3, FixedValve(s.pipes[0].name), t_eval=np.sort(t), warn=False)
    assert np.allclose(a.result.states[:, [3, 1, 2, 0]], b.result.states, rtol=1e-12, atol=0)
