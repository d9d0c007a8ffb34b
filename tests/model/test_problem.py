"""The problem object: an analysis builds each model core once, and the engines take it."""

from __future__ import annotations

import numpy as np
import pytest

import airspring as air
from airspring.errors import InputError
from airspring.model import core
from airspring.model.problem import Problem, as_problem
from airspring.signals.excitation import Sine
from airspring.solvers.harmonic import harmonic_balance
from airspring.solvers.simulate import simulate
from airspring.solvers.steady import SteadyStateOptions, steady_states

pytestmark = pytest.mark.filterwarnings("ignore::airspring.errors.ValidityWarning")


@pytest.fixture
def builds(monkeypatch):
    """Count the model cores built."""
    n = [0]
    orig = core.Model.__init__

    def counted(self, *args, **kwargs):
        n[0] += 1
        orig(self, *args, **kwargs)

    monkeypatch.setattr(core.Model, "__init__", counted)
    return n


def test_transmissibility_builds_the_model_once_per_design(builds):
    s = air.load_config("nieto2008").with_pipe("cr1e-5")
    r = air.transmissibility(s, [1.0, 2.0, 4.0], options=SteadyStateOptions(method="march"))
    assert list(r.method[0]) == ["march"] * 3
    assert builds[0] == 1  # before: one per marched point, and one more per design and point


def test_one_build_for_every_pipe_of_one_structure(builds):
    s = air.load_config("nieto2008")
    air.transmissibility(s, [1.0, 3.0])
    assert builds[0] <= len(s.variants())
    assert builds[0] == 1  # the four pipes share their laws: one core of four designs


def test_the_engines_take_a_problem_and_agree_with_the_old_calls():
    s = air.load_config("nieto2008")
    vs = s.variants()[:2]
    f = [1.0, 3.0]
    p = Problem(vs, "mass")
    new = steady_states(p, f, 1e-3).harmonics
    old = steady_states(vs, f, 1e-3, rig="mass").harmonics
    assert np.array_equal(new["x"], old["x"])
    hb = harmonic_balance(p.select([0, 1]), [2.0, 2.0], 1e-3)
    hb_old = harmonic_balance(vs, [2.0, 2.0], 1e-3, rig="mass")
    assert np.array_equal(hb.z, hb_old.z)
    one = vs[0]
    ex = Sine(1e-3, 2.0)
    a = simulate(Problem(one, "mass"), ex, 0.5, n_points=11).x
    b = simulate(core.Model([one], "mass"), ex, 0.5, n_points=11).x
    c = simulate(one, ex, 0.5, n_points=11).x
    assert np.array_equal(a, c) and np.array_equal(b, c)


def test_a_part_shares_the_built_models(builds):
    vs = air.load_config("nieto2008").variants()
    p = Problem(vs, "stiffness")
    p.select([2, 0]).core()
    p.select([1]).core()
    assert builds[0] == 1 and p.builds == 1
    assert [s.name for s in p.select([2, 0]).core().suspensions] == [vs[2].name, vs[0].name]


def test_a_problem_names_what_is_wrong():
    vs = air.load_config("nieto2008").variants()
    with pytest.raises(InputError, match="one is needed"):
        Problem(vs, "mass").single()
    with pytest.raises(InputError, match="rig = None"):
        as_problem(vs, None)
    closed = vs[0].replace(pipes=(), reservoir=None)  # a closed spring: another structure
    with pytest.raises(InputError, match="structures"):
        Problem([vs[0], closed], "mass").core()


def test_a_batch_simulation_takes_a_problem_and_builds_once(builds):
    from airspring.solvers.simulate import simulate_batch

    vs = air.load_config("nieto2008").variants()[:2]
    ex = Sine(1e-3, 2.0)
    new = simulate_batch(Problem(vs, "mass"), ex, 0.3, n_points=7)
    assert builds[0] == 1  # before: the batch's core and one more per design
    old = simulate_batch(vs, ex, 0.3, n_points=7, rig="mass")
    assert all(np.array_equal(a.x, b.x) for a, b in zip(new, old))
