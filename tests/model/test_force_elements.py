"""The damper, the stops and the quarter car rig in the model core."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from airspring.config import load_config
from airspring.model.core import Model, group_by_structure, structure_key
from airspring.model.force_elements import STOP_SMOOTHING, ForceElements, damper_force, stop_force
from airspring.model.linearize import linearize
from airspring.model.vehicle import Damper, Wheel
from airspring.signals.excitation import Step
from airspring.solvers.simulate import simulate

QC = load_config(Path(__file__).parents[2] / "examples" / "quarter_car.toml").with_pipe("cr1e-6")
TABLE = Damper(velocity=(-1.0, -0.2, 0.0, 0.1, 0.5), force=(-800.0, -200.0, 0.0, 250.0, 900.0))


def test_linear_damper_closed_form():
    el = ForceElements([QC])
    v = np.linspace(-2, 2, 9)
    ev = el.laws[0].force(0.1 + 0 * v, v)  # the "damper" force law: F_e = -c v
    assert el.slots == ["damper", "stops"]
    assert np.allclose(-ev.force, 300.0 * v, rtol=1e-15) and np.allclose(-ev.d_zd, 300.0)


def test_table_damper_pchip_with_linear_extension():
    el = ForceElements([QC.replace(damper=TABLE)]).laws[0]
    v = np.linspace(-0.99, 0.49, 301)
    F, dF = damper_force(el.tables[0], v)
    ref = PchipInterpolator(TABLE.velocity, TABLE.force)
    assert np.allclose(F, ref(v), rtol=1e-12, atol=1e-9)
    assert np.allclose(dF, ref.derivative()(v), rtol=1e-10, atol=1e-7)
    # through the points, and beyond them along the end slopes (C1 at the ends)
    assert np.allclose(damper_force(el.tables[0], np.array(TABLE.velocity))[0], TABLE.force, atol=1e-9)
    d_end = ref.derivative()(0.5)
    Fo, dFo = damper_force(el.tables[0], np.array([0.5, 1.5]))
    assert Fo[1] == pytest.approx(900.0 + d_end * 1.0, rel=1e-12) and dFo[1] == pytest.approx(d_end, rel=1e-12)
    lo, hi = damper_force(el.tables[0], np.array([0.5 - 1e-9, 0.5 + 1e-9]))
    assert abs(hi[1] - hi[0]) < 1e-6 * abs(d_end)  # the slope is continuous
    # the scalar path (one design) and the batch path give the same
    two = ForceElements([QC.replace(damper=TABLE), QC.replace(damper=TABLE)]).laws[0]
    assert np.allclose(-two.force(np.zeros(2), np.array([0.3, -0.7])).force, ref([0.3, -0.7]), rtol=1e-12)
    assert damper_force(el.tables[0], 0.3) == pytest.approx((float(ref(0.3)), float(ref.derivative()(0.3))))


def test_stop_force_law_and_smoothness():
    lo, hi, k, d = 0.09, 0.175, 2e5, STOP_SMOOTHING
    z = np.array([0.08, lo - 0.5 * d, lo, 0.13, hi, hi + 0.5 * d, hi + 3 * d])
    F, dF = stop_force(z, lo, hi, k)
    exp = np.array([k * (0.01 - d / 2), k * (0.5 * d) ** 2 / (2 * d), 0.0, 0.0, 0.0, -k * (0.5 * d) ** 2 / (2 * d),
                    -k * 2.5 * d])
    assert np.allclose(F, exp, rtol=1e-12, atol=1e-12)
    # the derivative against central differences, and continuity of the slope where the law changes
    h = 1e-9
    zz = np.linspace(0.07, 0.2, 2001)
    fd = (stop_force(zz + h, lo, hi, k)[0] - stop_force(zz - h, lo, hi, k)[0]) / (2 * h)
    assert np.allclose(stop_force(zz, lo, hi, k)[1], fd, rtol=1e-5, atol=1e-3 * k * h / d + 1e-6 * k)
    for zc in (lo, lo - d, hi, hi + d):
        a, b = stop_force(np.array([zc - 1e-12, zc + 1e-12]), lo, hi, k)[1]
        assert abs(a - b) < 1e-6 * k
    # scalars as arrays
    for zi in z:
        assert stop_force(float(zi), lo, hi, k) == pytest.approx(tuple(v[list(z).index(zi)] for v in (F, dF)))


def test_structure_key_separates_parts():
    plain = QC.replace(damper=None, stops=None, wheel=None)
    variants = [plain, QC.replace(wheel=None), QC.replace(wheel=None, damper=TABLE),
                QC.replace(wheel=None, stops=None), QC]
    keys = {structure_key(s, "mass") for s in variants}
    assert len(keys) == len(variants)
    assert len(group_by_structure(variants + [QC.replace(damper=Damper(coefficient=900.0))], "mass")) == 5


def test_stop_hit_replaces_the_stroke_warning():
    """A 60 mm road bump at once: the bump stop is hit; the run says so with the largest stop
    force instead of leaving the stroke."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = simulate(QC, Step(0.06, time=0.02, rise_time=0.02), 0.5, rig="quarter", n_points=1001)
    kinds = {n.kind for n in res.validity}
    assert "stop" in kinds and "stroke" not in kinds
    note = next(n for n in res.validity if n.kind == "stop")
    assert note.value == pytest.approx(np.max(np.abs(res.signals["stop_force"])), rel=1e-12) and note.value > 0
    assert "bump stop was hit" in note.message
    # the same run without stops leaves the stroke
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res2 = simulate(QC.replace(stops=None), Step(0.06, time=0.02, rise_time=0.02), 0.5, rig="quarter",
                        n_points=1001)
    assert "stroke" in {n.kind for n in res2.validity}
    assert np.min(res.z) > np.min(res2.z)  # the stop holds the spring open


def test_quarter_car_static_state_and_signals():
    m = Model([QC], "quarter")
    u = m.equilibrium()
    ev = m.evaluate(u, np.zeros(1), edot=np.zeros(1))
    assert np.max(np.abs(ev.rates)) < 1e-9
    sig = ev.signals
    assert sig["force"][0] == pytest.approx(QC.mass * QC.load.gravity, rel=1e-12)
    assert sig["tyre_force"][0] == 0.0 and sig["contact"][0] and sig["travel"][0] == 0.0


@pytest.mark.parametrize("damper", [None, Damper(coefficient=300.0)])
def test_light_stiff_wheel_tends_to_the_mass_rig(damper):
    """With the wheel's mass going to 0 and the tyre stiff, the quarter car's body/road
    transmissibility tends to the mass rig's X/Y: the difference shrinks with m_w."""
    f = np.linspace(0.3, 15.0, 60)
    base = QC.replace(damper=damper, stops=None)
    H_mass = linearize(base.replace(wheel=None), "mass").frequency_response(f)
    errs = []
    for mw, kt in ((20.0, 1.5e5), (2.0, 1.5e6), (0.2, 1.5e7), (0.02, 1.5e8)):
        H_q = linearize(base.replace(wheel=Wheel(mass=mw, tyre_stiffness=kt)), "quarter").frequency_response(f)
        errs.append(float(np.max(np.abs(H_q - H_mass) / np.abs(H_mass))))
    assert all(b < 0.2 * a for a, b in zip(errs, errs[1:])), errs
    assert errs[-1] < 1e-3


def test_linearized_input_rate_matches_harmonic_balance():
    """The linear quarter car with tyre and damper rates (s B1) against harmonic balance at a
    small amplitude (the nonlinearity's share ~ the amplitude)."""
    from airspring.solvers.harmonic import harmonic_balance

    f = np.array([1.0, 3.0, 10.0])
    H = linearize(QC, "quarter").frequency_response(f)
    a = 1e-6
    sol = harmonic_balance([QC] * 3, f, a, rig="quarter", samples=33)
    c = np.fft.rfft(sol.x, axis=1)[:, 1] / 33
    Hhb = 2j * c / a  # x = Im(H a e^{iwt}): its e^{iwt} coefficient is H a / (2 i)
    assert np.allclose(Hhb, H, rtol=1e-4)
