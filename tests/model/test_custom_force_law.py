"""A force law defined here, in the test alone, registered through the public API, named in a
config's ``[spring.friction] law = "test-mine"`` and run by every engine: time marching (the step
analysis), harmonic balance (against marching), the linearization (at the law's tangent), and the
parameter space (a fit frees ``spring.friction.stiffness``); bad keys in its table are clear
config errors (issue 20, "a plug-in force law defined in a test file alone runs through every
engine").

The law: a Maxwell branch whose spring saturates, its force a state,
``dF/dt = k v (1 - (F / F_m)^2) - F / tau``, ``F_e = -F``: non-linear, smooth (harmonic balance
converges quickly), with a state and a rate; the relaxation fixes the periodic state's mean (a
purely elastic rate law would leave it free: a family of periodic solutions, which no Newton
method converges on). At small amplitude it is a Maxwell branch ``(k, k tau)``, which the plug-in
names as its :meth:`~airspring.physics.force_law.ForceLaw.tangent_element`.
No package file knows it.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.errors import ConfigError
from airspring.config import parse_config
from airspring.model.vehicle import ForceElement
from airspring.physics.force import FORCE_LAWS, register_force_law
from airspring.physics.force_law import ForceEval, ForceLaw, ForceStateEval
from airspring.physics.registry import Param

EXAMPLES = Path(__file__).parents[2] / "examples"
FM, K, TAU = 100.0, 5e4, 0.02  # N, N/m, s


class Mine(ForceLaw):
    """``dF/dt = k v (1 - (F/F_m)^2) - F / tau``, ``F_e = -F``."""

    signal = "friction_force"
    state_names = ("F",)
    parameters = {"max_force": Param("force", None, "the saturation force F_m", limit="friction_force"),
                  "stiffness": Param("stiffness", None, "the rest stiffness k", limit="stiffness"),
                  "relaxation_time": Param("time", 0.02, "the relaxation time tau")}

    def force(self, z, zd, q=()):
        return ForceEval(-q[0], 0.0 * zd, 0.0 * zd, (-1.0 + 0.0 * zd,))

    def state_rates(self, z, zd, q):
        k, Fm, tau = self.stiffness, self.max_force, self.relaxation_time
        u = 1.0 - (q[0] / Fm) ** 2
        return ForceStateEval((k * zd * u - q[0] / tau,), (0.0 * zd,), (k * u,),
                              ((-2.0 * k * zd * q[0] / Fm**2 - 1.0 / tau,),))

    def state_scales(self, shape=()):
        return np.ones(tuple(shape) + (1,)) * np.asarray(self.max_force, float)[..., None] \
            if np.ndim(self.max_force) else np.full(tuple(shape) + (1,), float(self.max_force))

    def tangent(self):
        return 0.0, 0.0  # no static stiffness, and no parallel damper: all of it is the branch

    def tangent_element(self):
        k, tau = float(np.ravel(self.stiffness)[0]), float(np.ravel(self.relaxation_time)[0])
        return "maxwell", {"branch_stiffness": k, "branch_damping": k * tau}


@pytest.fixture(scope="module", autouse=True)
def registered():
    register_force_law("test-mine", Mine)
    yield
    FORCE_LAWS.unregister("test-mine")


TABLE = {"law": "test-mine", "max_force": "100 N", "stiffness": "50 kN/m", "relaxation_time": "20 ms"}


def _bus(table=TABLE, **pipe):
    data = tomllib.loads((EXAMPLES / "bus.toml").read_text())
    data["spring"]["friction"] = dict(table)
    data["pipe"].update(pipe)
    return parse_config(data, source="bus.toml + [spring.friction]")


def _tangent(s):
    """``s`` with its friction replaced by the plug-in's small-amplitude limit, a Maxwell branch."""
    return s.replace(forces=(ForceElement("friction", "maxwell", (("branch_stiffness", K),
                                                                 ("branch_damping", K * TAU))),))


def test_the_config_names_the_plug_in_and_the_core_holds_its_state():
    s = _bus()
    (f,) = s.forces
    assert f.law == "test-mine" and dict(f.parameters) == {"max_force": FM, "stiffness": K, "relaxation_time": TAU}
    core = air.Model(s)
    assert core.state_names[-1] == "friction.F"
    # the writer is the reader's inverse for the plug-in's table too
    from airspring.config.toml_writer import suspension_to_toml

    assert parse_config(tomllib.loads(suspension_to_toml(s))) == s


def test_linearization_is_at_the_plug_ins_tangent():
    s = _bus()
    ls, kv = air.linearize(s), air.linearize(_tangent(s))
    assert ls.natural_frequency == pytest.approx(kv.natural_frequency, rel=1e-12)
    f = np.geomspace(0.3, 10, 12)
    assert np.allclose(ls.frequency_response(f), kv.frequency_response(f), rtol=1e-12, atol=0)
    # the friction changes the linear model (it is not dropped)
    bare = air.linearize(s.replace(forces=()))
    assert abs(ls.natural_frequency / bare.natural_frequency - 1) > 1e-3


def test_marching_the_plug_in_tends_to_its_tangent():
    # fast: 0.2 s of a 0.05 mm base step, the plug-in and its Maxwell tangent on the same engine
    from airspring.signals.excitation import Step

    s = _bus()
    a, t = 0.05e-3, np.linspace(0.0, 0.2, 41)
    mine = air.simulate(s, Step(a), 0.2, t_eval=t, warn=False)
    lin = air.simulate(_tangent(s), Step(a), 0.2, t_eval=t, warn=False)
    assert mine.state_names[-1] == "friction.F"
    assert np.max(np.abs(mine.x - lin.x)) < 2e-3 * a
    assert np.max(np.abs(mine.signals["friction_force"])) > 0.1


@pytest.mark.acceptance
def test_step_analysis_marches_the_plug_in_and_tends_to_its_tangent():
    # the same engine on the plug-in and on its small-amplitude limit (the Maxwell branch):
    # 0.05 mm steps, k x / F_m < 0.05 at the element, so the two differ by the saturation only
    # (the bus pipe's own non-linearity is in both)
    s = _bus()
    a = 0.05e-3
    mine, lin = air.step_response(s, size=a, duration=0.5), air.step_response(_tangent(s), size=a, duration=0.5)
    assert np.max(np.abs(mine.x[0] - lin.x[0])) < 2e-3 * a
    assert air.linearize(s).natural_frequency == pytest.approx(air.linearize(_tangent(s)).natural_frequency, rel=1e-12)
    assert mine.x_final[0] == pytest.approx(air.static_equilibrium(s, a), rel=1e-9)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_harmonic_balance_at_small_amplitude_tends_to_the_tangent():
    s = _bus().variants()[0]
    f = np.array([1.0, 3.0])
    hb = air.transmissibility(s, f, amplitude=2e-5, show_progress=False)
    hb_lin = air.transmissibility(_tangent(s).variants()[0], f, amplitude=2e-5, show_progress=False)
    assert set(hb.method.ravel()) == set(hb_lin.method.ravel()) == {"harmonic"}
    assert np.allclose(hb.response, hb_lin.response, rtol=1e-3, atol=0)


@pytest.mark.acceptance
def test_harmonic_balance_against_marching():
    import sys

    sys.path.insert(0, str(Path(__file__).parents[1] / "solvers"))
    from test_hb_every_law import _marched

    from airspring.solvers.harmonic import harmonic_balance

    s = _bus().variants()[0].without_mass()
    f, a = 2.0, 5e-3  # k a / F_m = 2.5: well into the saturation
    sol = harmonic_balance([s], [f], a, rig="stiffness", samples=256)
    assert sol.converged[0], (sol.harmonics[0], sol.error[0])
    h_m, h_hb, gap = _marched(s, f, a, "stiffness", sol)
    assert abs(h_hb - h_m) <= 1e-6 * abs(h_m)
    assert gap <= 2e-5


def test_the_parameter_space_holds_the_plug_ins_keys_and_a_fit_frees_one():
    from airspring.fit import FitOptions, FrequencyRecord, fit

    s = _bus().without_mass()
    names = s.parameters()
    assert "spring.friction.stiffness" in names and "spring.friction.max_force" in names
    assert s.parameter("spring.friction.stiffness") == K
    moved = s.with_parameter("spring.friction.stiffness", 2 * K)
    assert dict(moved.forces[0].parameters)["stiffness"] == 2 * K
    assert air.linearize(moved, rig="stiffness").frequency_response(1.0) != \
        air.linearize(s, rig="stiffness").frequency_response(1.0)
    # a stiffness record of the hidden law's tangent: the fit recovers k from 2 k
    f = np.geomspace(0.2, 20, 20)
    rec = FrequencyRecord("stiffness", f, air.linearize(s, rig="stiffness").frequency_response(f))
    res = fit(moved, [rec], ["spring.friction.stiffness"], options=FitOptions(starts=2))
    assert abs(res.values["spring.friction.stiffness"] / K - 1) < 1e-6


def test_a_sweep_varies_the_plug_ins_key(tmp_path):
    pytest.importorskip("xarray")
    from airspring.sweep import run_sweep
    from airspring.sweep.spec import parse_spec

    cfg = tmp_path / "bus.toml"
    cfg.write_text((EXAMPLES / "bus.toml").read_text() + "\n[spring.friction]\nlaw = \"test-mine\"\n"
                   "max_force = \"100 N\"\nstiffness = \"50 kN/m\"\n")
    spec = parse_spec('base = "bus.toml"\n[vary]\n"spring.friction.stiffness" = { range = ["20 kN/m", "80 kN/m"], '
                      'points = 2 }\n[analyses]\nlinear = true\n', base_dir=tmp_path)
    ds = run_sweep(spec, serial=True, progress=False)
    fn = np.ravel(ds["f_n"].values)
    s = air.load_config(cfg)
    want = [air.linearize(s.with_parameter("spring.friction.stiffness", k)).natural_frequency for k in (2e4, 8e4)]
    assert np.allclose(fn, want, rtol=1e-9)


# --- config errors ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("change, message", [
    ({"width": "1 mm"}, "spring.friction.width"),
    ({"stiffness": None}, "spring.friction.stiffness"),
    ({"relaxation_time": "-5 ms"}, "spring.friction.relaxation_time = -0.005"),
    ({"max_force": "-3 N"}, "spring.friction.max_force"),
    ({"stiffness": "3 mm"}, "spring.friction.stiffness"),
    ({"law": "nope"}, "spring.friction.law = 'nope'"),
])
def test_bad_keys_in_the_table_are_config_errors_naming_them(change, message):
    table = {k: v for k, v in {**TABLE, **change}.items() if v is not None}
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(".", r"\.")):
        _bus(table)


@pytest.mark.parametrize("table, message", [
    ({"law": "berg", "max_force": "150 N"}, "spring.friction.half_displacement"),
    ({"law": "berg", "max_force": "150 N", "half_displacement": "0.5 mm", "regularization": "-1 mm"},
     "spring.friction.regularization"),
    ({"law": "berg", "max_force": "150 N", "half_displacement": "0.5 mm", "viscous_stiffness": "1 kN/m"},
     "spring.friction.viscous_damping"),
    ({"law": "dahl", "coulomb_force": "0 N", "stiffness": "1 kN/m"}, "spring.friction.coulomb_force"),
    ({"law": "fractional", "fractional_stiffness": "1 kN/m", "order": 1.5}, "spring.friction.order = 1.5"),
])
def test_built_in_laws_name_their_bad_keys(table, message):
    with pytest.raises(ConfigError, match=message.replace(".", r"\.")):
        _bus(table)


def test_equivalent_at_an_amplitude_is_the_first_harmonic():
    # at small amplitude the describing function is the Maxwell branch's complex stiffness
    # k i w tau / (1 + i w tau); at an amplitude past the saturation both parts fall
    law = Mine(max_force=FM, stiffness=K, relaxation_time=TAU)
    object.__setattr__(law, "rest_height", 0.25)
    f = 2.0
    wt = 2 * math.pi * f * TAU
    k, c = law.equivalent(1e-6, f)  # k X / F_m = 5e-4
    assert k == pytest.approx(K * wt**2 / (1 + wt**2), rel=1e-6)
    assert c == pytest.approx(K * TAU / (1 + wt**2), rel=1e-6)
    k5, c5 = law.equivalent(5e-3, f)
    assert 0.0 < k5 < 0.9 * k and 0.0 < c5 < 0.9 * c, (k5 / k, c5 / c)  # measured 0.73, 0.83
