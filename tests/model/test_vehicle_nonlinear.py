"""The nonlinear vehicle's composite (airspring.model.vehicle_nonlinear): its exact Jacobian against
central differences, the static state at rest, the compiled kernels against the Python core, and
the refusals (groups that miss a corner, a spring unit that cannot carry its corner's load)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from airspring.config.vehicle_config import load_vehicle
from airspring.errors import InputError
from airspring.model.vehicle_nonlinear import CornerGroup, VehicleNonlinear, spring_unit_model

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def car():
    return load_vehicle(EXAMPLES / "full_car.toml")[0]


@pytest.fixture(scope="module")
def composite(car):
    return VehicleNonlinear(car, levelling=True)


def _jacobian_error(vn, X, y, yd):
    sc = vn.scales()
    _, J, _ = vn.evaluate(X, y, yd, jacobian=True)
    Jfd = np.zeros_like(J)
    for j in range(vn.N):
        h = 1e-6 * sc[j]
        Xp, Xm = X.copy(), X.copy()
        Xp[j] += h
        Xm[j] -= h
        Jfd[:, j] = (vn.evaluate(Xp, y, yd)[0] - vn.evaluate(Xm, y, yd)[0]) / (2 * h)
    scaled = np.abs(J - Jfd) * sc[None, :]
    return float(np.max(scaled / np.maximum(np.max(np.abs(J) * sc[None, :], axis=1, keepdims=True), 1e-300)))


def test_static_state_is_at_rest(composite):
    """Every spring carries its share at the static pressure: all rates 0 (to rounding)."""
    X0 = composite.equilibrium()
    r, _, F = composite.evaluate(X0, np.zeros(4), np.zeros(4))
    assert np.max(np.abs(r) / composite.scales()) < 1e-9
    assert np.allclose(F, composite.m * composite.g, rtol=1e-12)


def test_jacobian_against_finite_differences(composite):
    """The chain rule through the ports, the body's moments and the tyres, with every state off the
    static one (the levelling valves' states included), one tyre in flight: central differences agree
    to 1e-7 of each row's scale."""
    rng = np.random.default_rng(3)
    sc = composite.scales()
    X = composite.equilibrium() + 0.3 * sc * rng.normal(size=composite.N)
    y = 1e-3 * rng.normal(size=4)
    y[2] = -0.2  # the RL tyre far below its wheel: in flight
    yd = 1e-2 * rng.normal(size=4)
    assert not composite.tyre(X, y, yd)[1][2] and composite.tyre(X, y, yd)[1][0]
    assert _jacobian_error(composite, X, y, yd) < 1e-7


def test_compiled_kernels_agree_with_the_python_core(car):
    a = VehicleNonlinear(car)
    b = VehicleNonlinear(car, engine="python")
    assert a.engines == ("compiled",) * 4 and b.engines == ("python",) * 4
    rng = np.random.default_rng(5)
    X = a.equilibrium() + 0.2 * a.scales() * rng.normal(size=a.N)
    y, yd = 1e-3 * rng.normal(size=4), 1e-2 * rng.normal(size=4)
    ra, Ja, _ = a.evaluate(X, y, yd, jacobian=True)
    rb, Jb, _ = b.evaluate(X, y, yd, jacobian=True)
    assert np.allclose(ra, rb, rtol=1e-12, atol=1e-12 * np.max(np.abs(ra)))
    assert np.allclose(Ja, Jb, rtol=1e-12, atol=1e-12 * np.max(np.abs(Ja)))


def test_groups_must_hold_every_corner_once(car):
    groups = [CornerGroup((k,), spring_unit_model(c.suspension)) for k, c in enumerate(car.corners[:3])]
    with pytest.raises(InputError, match="each corner once"):
        VehicleNonlinear(car, groups)


def test_a_spring_unit_that_cannot_carry_its_load_is_refused(car):
    heavy = car.corners[1].suspension.at_mass(150.0)
    groups = [CornerGroup((k,), spring_unit_model(heavy if k == 1 else c.suspension))
              for k, c in enumerate(car.corners)]
    with pytest.raises(InputError, match=r"vehicle.corners.FR: its spring unit carries"):
        VehicleNonlinear(car, groups)


def test_linked_groups_jacobian_and_the_compiled_call():
    """examples/full_car_linked.toml: each axle one network of two springs on the ports rig. The
    composite's Jacobian against central differences, and the one compiled call
    (airspring.model.vehicle_kernel) against the Python composite, roads included, to 1e-12."""
    from airspring.model.vehicle_kernel import VehicleKernel
    from airspring.signals.tracks import corner_roads

    car = load_vehicle(EXAMPLES / "full_car_linked.toml")[0]
    vn = VehicleNonlinear(car)
    assert [g.springs for g in vn.groups] == [2, 2] and vn.engines == ("compiled", "compiled")
    rng = np.random.default_rng(7)
    X = vn.equilibrium() + 0.3 * vn.scales() * rng.normal(size=vn.N)
    roads = list(corner_roads(car, "C", 20.0, 1.0, seed=1).values())
    t = 0.37
    y = np.array([float(r(t)) for r in roads])
    yd = np.array([r.rate(t) for r in roads])
    assert _jacobian_error(vn, X, y, yd) < 1e-7
    K = VehicleKernel(vn, roads)
    assert K.why is None
    out, J = np.empty(vn.N), np.zeros((vn.N, vn.N))
    K.rhs(t, X, out)
    K.jac(t, X, J)
    r0, J0, _ = vn.evaluate(X, y, yd, jacobian=True)
    assert np.allclose(out, r0, rtol=1e-12, atol=1e-12 * np.max(np.abs(r0)))
    assert np.allclose(J, J0, rtol=1e-12, atol=1e-12 * np.max(np.abs(J0)))
