"""Batched time-domain simulation against the one-design integrator (same model, same states)."""

import numpy as np
import pytest

import airspring as air
from airspring.solvers.simulate import simulate_batch
from airspring.model.components import SpringTable
from airspring.errors import InputError, SimulationError

MASS = air.load_config("nieto2008")
RIG = air.load_config("nieto2008-rig")


def test_batch_equals_single_runs_for_every_pipe_and_two_steps():
    variants = MASS.variants()
    cases = [(v, air.Step(size)) for size in (10e-3, 2.5e-3) for v in variants]
    t = np.linspace(0.0, 2.0, 801)
    batch = simulate_batch([c[0] for c in cases], [c[1] for c in cases], 2.0, t_eval=t)
    for (v, e), rb in zip(cases, batch):
        rs = air.simulate(v, e, 2.0, t_eval=t)
        # both at rtol 1e-8 (the batch scales its tolerances by 1/sqrt(B)): the two integrations
        # differ by their own errors, ~1e-10 m seen; 1e-8 m is 1e-6 of the 10 mm step
        assert np.max(np.abs(rb.x - rs.x)) < 1e-8
        assert np.max(np.abs(rb.ps / rs.ps - 1)) < 1e-8
        # the air mass is conserved in the batch too
        assert np.max(np.abs(rb.air_mass / rb.air_mass[0] - 1)) < 1e-12
        assert rb.name == v.name


def test_batch_stiffness_rig_and_closed_spring():
    closed = MASS.replace(reservoir=None, pipes=())
    t = np.linspace(0.0, 1.0, 201)
    r = simulate_batch([MASS.with_pipe("cr1e-6"), closed], air.Sine(2e-3, 3.0), 1.0, t_eval=t)
    ref_closed = air.simulate(closed, air.Sine(2e-3, 3.0), 1.0, t_eval=t)
    assert np.max(np.abs(r[1].x - ref_closed.x)) < 1e-9
    assert np.all(np.isnan(r[1].pr))
    rig = [v.without_mass() for v in RIG.variants()]
    rr = simulate_batch(rig, air.Sine(5e-3, 2.0), 1.0, rig="stiffness", t_eval=t)
    for v, res in zip(rig, rr):
        ref = air.simulate(v, air.Sine(5e-3, 2.0), 1.0, rig="stiffness", t_eval=t)
        assert np.max(np.abs(res.force - ref.force)) < 1e-6 * np.ptp(ref.force)


def test_tabulated_spring_goes_through_the_single_integrator():
    sp = MASS.spring
    z = np.linspace(0.09, 0.175, 12)
    table = SpringTable(tuple(z), tuple(sp.area_at(z)), tuple(sp.volume_at(z)))
    tab = MASS.with_pipe("cr1e-5").replace(spring=air.AirSpring(height=0.13, table=table))
    t = np.linspace(0.0, 1.0, 101)
    r = simulate_batch([tab, MASS.with_pipe("cr1e-5")], air.Step(5e-3), 1.0, t_eval=t)
    # the table samples linear laws: PCHIP reproduces them exactly, so both designs agree
    assert np.max(np.abs(r[0].x - r[1].x)) < 1e-8


def test_batch_errors():
    with pytest.raises(InputError, match="2 excitations for 3 suspensions"):
        simulate_batch([MASS.with_pipe("cr1e-5")] * 3, [air.Step(1e-3)] * 2, 1.0)
    with pytest.raises(InputError, match="duration"):
        simulate_batch([MASS.with_pipe("cr1e-5")], air.Step(1e-3), -1.0)
    with pytest.raises(SimulationError, match="spring height z = .* left the physical range"):
        simulate_batch([MASS.with_pipe("cr1e-5"), MASS.with_pipe("cr1e-8")],
                       [air.Step(1e-3), air.Step(100e-3)], 0.5)
    assert simulate_batch([], air.Step(1e-3), 1.0) == []
