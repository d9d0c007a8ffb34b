"""The harmonic balance's batched bookkeeping (issue 7, case 2's speed): one core per distinct
design, every problem started from its coarser solution in one FFT, the H/2 comparison in one
array operation. The results must not depend on how the problems are batched."""

import numpy as np

import airspring as air
from airspring.solvers.harmonic import HarmonicOptions, _changes, harmonic_balance


def _problems():
    s = air.load_config("nieto2008")
    f = np.array([0.8, 1.7, 3.0, 6.5])
    vs = list(s.variants())[:2]
    return vs, f


def test_repeated_design_objects_equal_distinct_copies():
    # a frequency response passes each design object once per frequency: the core is built once
    # per distinct object and repeated; copies (distinct objects) build it per problem
    vs, f = _problems()
    shared = [v for v in vs for _ in f]
    copies = [v.replace() for v in vs for _ in f]
    assert len({id(v) for v in copies}) == len(copies)
    F = np.tile(f, len(vs))
    a = harmonic_balance(shared, F, 1.5e-3, rig="mass")
    b = harmonic_balance(copies, F, 1.5e-3, rig="mass")
    assert a.converged.all() and b.converged.all()
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-13)


def test_batch_equals_one_by_one():
    # problems leaving at different levels (one needs more harmonics) give what they give alone
    vs, f = _problems()
    V, F = [v for v in vs for _ in f], np.tile(f, len(vs))
    opts = HarmonicOptions(first_harmonic_tol=1e-12)  # several problems need a second doubling
    batch = harmonic_balance(V, F, 5e-3, rig="mass", options=opts)
    for b in range(len(V)):
        one = harmonic_balance([V[b]], [F[b]], 5e-3, rig="mass", options=opts)
        assert one.converged[0] == batch.converged[b]
        assert one.harmonics[0] == batch.harmonics[b]
        if one.converged[0]:
            np.testing.assert_allclose(one.force[0], batch.force[b], rtol=1e-9)
            assert abs(one.error[0] - batch.error[b]) <= 1e-9 + 1e-3 * one.error[0]


def test_changes_without_a_coarser_solution_or_not_finite_are_infinite():
    c = np.array([[1.0 + 1j, 2.0], [1.0, 2.0], [np.nan, 1.0]])
    mag = np.ones((3, 2))
    prev = np.array([[1.0 + 1j, 2.001], [0.0, 0.0], [1.0, 1.0]])
    err = _changes(c, mag, prev, np.array([True, False, True]))
    assert np.isclose(err[0], 1e-3) and np.isinf(err[1]) and np.isinf(err[2])
    assert np.all(np.isinf(_changes(c, mag, None, np.zeros(3, bool))))
