"""The force laws (physics/force.py) against outside truth (issue 20, first bullet of "Done when").

* Berg (Berg 1998, eqs. 5-6): the regularized law's loop against Berg's closed-form branches
  (:func:`berg_branch`; the symmetric loop's tip force solves ``F_X = branch(X; -X, -F_X)``), its
  first harmonic and energy per cycle against the closed-form loop's (quadrature), the error
  shrinking as ``regularization`` -> 0, the virgin curve through ``F_max / 2`` at ``x_2``, and
  rate independence.
* Dahl (Dahl 1968): the Coulomb limit ``c_eq -> 4 F_c / (pi w X)`` (the describing function of
  dry friction) and the spring ``sigma_0`` at small amplitude.
* LuGre (Canudas de Wit et al. 1995): the steady sliding force ``g(v) + sigma_2 v``.
* Maxwell: the complex stiffness in closed form against the law's first harmonic.
* Fractional (Bagley and Torvik 1985): the Maxwell chain's complex stiffness within 1 % of
  ``k + k_f (i w / w_ref)^alpha`` inside its band; its energy per cycle against the closed form.
* Every law: analytic derivatives of its force and state rates against central differences,
  and the batch (arrays (B,)) path against the scalar path.

Tolerances are the errors measured at the default settings with a margin (see the comments).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from airspring.model.vehicle import ForceElement
from airspring.physics.force import berg_branch
from airspring.physics.force_law import first_harmonic_equivalent

Z0 = 0.25  # the rest height [m]
FM, X2 = 150.0, 0.5e-3  # a bus bellows' friction: 150 N, x_2 = 0.5 mm


def law(name, slot="friction", **params):
    """The law of a ``[spring.<slot>]`` element (``law = name``) at rest height Z0."""
    e = ForceElement(slot, name, tuple(params.items()))
    return e.law_class().from_element(e, SimpleNamespace(spring=SimpleNamespace(height=Z0)))


def berg(**kw):
    return law("berg", max_force=FM, half_displacement=X2, **kw)


# --- Berg: closed form ----------------------------------------------------------------------------------
def berg_tip(X, Fm=FM, x2=X2):
    """The symmetric loop's tip force: ``F_X = branch(X; -X, -F_X)``."""
    return brentq(lambda F: F - float(berg_branch(X, -X, -F, Fm, x2)), 0.0, Fm * (1 - 1e-14), xtol=1e-14)


def berg_exact(X, Fm=FM, x2=X2):
    """The closed-form symmetric loop: (k_eq, c_eq w, area) from quadrature of Berg's branches."""
    FX = berg_tip(X, Fm, x2)

    def up(x):
        return float(berg_branch(x, -X, -FX, Fm, x2))

    def Fr(th):  # the resisting force under x = X sin(th): up while extending
        x = X * math.sin(th)
        return up(x) if math.cos(th) >= 0.0 else -up(-x)

    pts = [-math.pi / 2, math.pi / 2]
    a1 = quad(lambda th: Fr(th) * math.sin(th), -math.pi, math.pi, points=pts, limit=200)[0] / math.pi
    b1 = quad(lambda th: Fr(th) * math.cos(th), -math.pi, math.pi, points=pts, limit=200)[0] / math.pi
    area = quad(lambda x: up(x) + up(-x), -X, X, epsrel=1e-12)[0]  # up(x) - down(x), down(x) = -up(-x)
    return a1 / X, b1 / X, area


def march(lw, path, q0, t_end, **kw):
    """The law's states along the imposed motion ``path(t) -> (z, zd)``."""
    def rhs(t, q):
        z, zd = path(t)
        return np.array(lw.state_rates(z, zd, tuple(q)).rate, float)

    return solve_ivp(rhs, (0.0, t_end), np.asarray(q0, float), method="LSODA", rtol=1e-10, atol=1e-10, **kw)


def test_berg_closed_form_loop_is_consistent():
    # the tip solves the fixed point; the area equals pi b_1 X (the first harmonic's work)
    X = 2 * X2
    FX = berg_tip(X)
    assert abs(FX - float(berg_branch(X, -X, -FX, FM, X2))) < 1e-10
    k, cw, area = berg_exact(X)
    assert math.isclose(area, math.pi * cw * X * X, rel_tol=1e-9)
    assert 0.0 < FX < FM and 0.0 < k < FM / X2


def test_berg_virgin_curve_passes_half_the_maximum_force_at_x2():
    # Berg's definition of x_2: from a reversal at zero force, F_f(x_2) = F_max / 2
    assert math.isclose(float(berg_branch(X2, 0.0, 0.0, FM, X2)), FM / 2, rel_tol=1e-14)
    b = berg()
    v = 1e-3  # extending at 1 mm/s from rest
    sol = march(b, lambda t: (Z0 + v * t, v), b.initial_state(), X2 / v, dense_output=True)
    F = sol.y[0, -1]
    assert abs(F / (FM / 2) - 1) < 3e-3, F  # measured 2.0e-3 at delta = x_2 / 1000
    assert -b.force(Z0 + X2, v, tuple(sol.y[:, -1])).force == pytest.approx(F, rel=1e-14)


@pytest.mark.parametrize("X", [X2 / 5, X2, 10 * X2])
def test_berg_loop_follows_the_closed_form_branches(X):
    # start at the bottom tip of the symmetric loop, just reversed (sigma = -1, F_s = F = -F_X),
    # and extend to the top tip: F_f follows Berg's branch from (-X, -F_X) within about
    # F_max delta / x_2 (measured 1.0, 1.3, 1.3 F_max delta / x_2 at X = x_2/5, x_2, 10 x_2), and
    # ten times closer at a tenth of delta
    FX = berg_tip(X)
    v = 1e-3
    t_end = 2 * X / v
    ts = np.linspace(0.0, t_end, 401)
    errs = []
    for delta in (X2 / 1000, X2 / 10000):
        sol = march(berg(regularization=delta), lambda t: (Z0 - X + v * t, v), [-FX, -FX, -1.0], t_end, t_eval=ts)
        exact = berg_branch(-X + v * ts, -X, -FX, FM, X2)
        errs.append(np.max(np.abs(sol.y[0] - exact)) / FM / (delta / X2))
        assert abs(sol.y[0, -1] - FX) / FM < 1.5 * delta / X2  # it closes the loop at the top tip
    assert errs[0] < 1.5 and errs[1] < 1.5, errs
    assert errs[1] == pytest.approx(errs[0], rel=0.05)  # the error is linear in delta


# measured at the default delta = x_2 / 1000 (first_harmonic_equivalent, 6 cycles from rest;
# at X = x_2/5 with 60 cycles: the part of the error that is the regularization's)
BERG_ERRORS = {  # X / x_2: (cycles, |k_eq error|, |energy error|) measured
    0.2: (60, 3.7e-3, 5.2e-3),
    1.0: (6, 2.6e-3, 3.9e-3),
    10.0: (6, 1.9e-4, 1.2e-3),
}


@pytest.mark.parametrize("ratio", sorted(BERG_ERRORS))
def test_berg_equivalent_and_energy_per_cycle_against_the_closed_form_loop(ratio):
    X = ratio * X2
    cycles, ek, eE = BERG_ERRORS[ratio]
    k_x, cw_x, area = berg_exact(X)
    k, c = first_harmonic_equivalent(berg(), X, 1.0, cycles=cycles)
    energy = math.pi * c * 2 * math.pi * X * X
    assert abs(k / k_x - 1) < 1.5 * ek, k / k_x - 1
    assert abs(energy / area - 1) < 1.5 * eE, energy / area - 1


def test_berg_error_shrinks_with_the_regularization():
    # at X = 10 x_2 (the loop is periodic after one cycle): energy errors 9.7e-3, 1.2e-3, 3.3e-4
    # for delta = x_2/100, x_2/1000, x_2/10000 (k_eq: 1.2e-3, 1.9e-4, 6.8e-5)
    X = 10 * X2
    k_x, _, area = berg_exact(X)
    errs = []
    for d in (X2 / 100, X2 / 1000, X2 / 10000):
        k, c = first_harmonic_equivalent(berg(regularization=d), X, 1.0)
        errs.append((abs(k / k_x - 1), abs(math.pi * c * 2 * math.pi * X * X / area - 1)))
    (k1, e1), (k2, e2), (k3, e3) = errs
    assert k1 > k2 > k3 and e1 > e2 > e3, errs
    assert e1 > 5 * e2 and e3 < 5e-4, errs


def test_berg_is_rate_independent():
    # the same loop at 0.1 Hz and 10 Hz: the law depends on the path only
    b = berg()
    k1, c1 = first_harmonic_equivalent(b, X2, 0.1)
    k2, c2 = first_harmonic_equivalent(b, X2, 10.0)
    assert k1 == pytest.approx(k2, rel=1e-6)
    assert c1 * 0.1 == pytest.approx(c2 * 10.0, rel=1e-6)  # c_eq w: the loop's area, not c_eq


def test_berg_tangent_is_the_small_amplitude_limit():
    b = berg(elastic_stiffness=1e4)
    k0, c0 = b.tangent()
    assert k0 == pytest.approx(FM / X2 + 1e4, rel=1e-14) and c0 == 0.0
    k, _ = first_harmonic_equivalent(b, X2 / 1000, 1.0)  # delta-scale amplitude: within a few %
    assert abs(k / k0 - 1) < 0.05


def test_berg_viscous_branch_adds_the_maxwell_stiffness():
    # the viscous part is a Maxwell branch: at large X the friction's k_eq -> 0, the branch's
    # storage stiffness k_v (w tau)^2 / (1 + (w tau)^2) remains (plus the friction's share)
    kv, cv, f = 2e4, 2e3, 1.0
    wt = 2 * math.pi * f * cv / kv
    X = 10 * X2
    k_f, c_f = first_harmonic_equivalent(berg(), X, f)
    k, c = first_harmonic_equivalent(berg(viscous_stiffness=kv, viscous_damping=cv), X, f)
    assert k - k_f == pytest.approx(kv * wt**2 / (1 + wt**2), rel=1e-5)
    assert c - c_f == pytest.approx(kv * wt / (1 + wt**2) / (2 * math.pi * f), rel=1e-5)


# --- Dahl -------------------------------------------------------------------------------------------------
def test_dahl_coulomb_limit():
    # large sigma_0: the loop is a rectangle of height 2 F_c: c_eq -> 4 F_c / (pi w X), k_eq -> 0
    Fc, X, f = 20.0, 5e-3, 1.0
    w = 2 * math.pi * f
    k, c = first_harmonic_equivalent(law("dahl", coulomb_force=Fc, stiffness=1e8), X, f)
    assert c == pytest.approx(4 * Fc / (math.pi * w * X), rel=1e-3)
    assert abs(k) < 2e-2 * Fc / X  # measured 1.0e-2 F_c / X: the transitions over a few F_c / sigma_0


def test_dahl_small_amplitude_is_the_spring_sigma0():
    s0 = 2e4
    d = law("dahl", coulomb_force=20.0, stiffness=s0)
    assert d.tangent() == (s0, 0.0)
    k, c = first_harmonic_equivalent(d, 1e-7, 1.0)  # X sigma_0 = 2 mN << F_c
    assert k == pytest.approx(s0, rel=1e-4)
    assert c * 2 * math.pi < 1e-3 * s0


# --- LuGre ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("v", [1e-3, 0.01, -0.05, 0.3])
def test_lugre_steady_sliding_force(v):
    # at constant velocity the bristles settle at b = g(v) sgn(v) / sigma_0 and the friction is
    # g(v) sgn(v) + sigma_2 v, g(v) = F_c + (F_s - F_c) exp(-(v/v_s)^2) (Canudas de Wit 1995, eq. 7)
    Fc, Fs, vs, s0, s1, s2 = 20.0, 30.0, 0.01, 1e5, 300.0, 50.0
    lg = law("lugre", coulomb_force=Fc, static_force=Fs, stribeck_velocity=vs, stiffness=s0,
             bristle_damping=s1, viscous_damping=s2)
    g = Fc + (Fs - Fc) * math.exp(-(v / vs) ** 2)
    t_end = 50 * Fs / s0 / abs(v)  # 50 bristle lengths of travel
    sol = march(lg, lambda t: (Z0 + v * t, v), [0.0], t_end)
    F = -lg.force(Z0 + v * t_end, v, (sol.y[0, -1],)).force
    assert F == pytest.approx(math.copysign(g, v) + s2 * v, rel=1e-7)


# --- Maxwell ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("f", [0.1, 1.0, 10.0])
def test_maxwell_complex_stiffness_against_its_first_harmonic(f):
    # K*(w) = k_0 + sum k_j i w tau_j / (1 + i w tau_j): k_eq = Re K*, c_eq = Im K* / w
    k0, br = 1e4, [(5e4, 500.0), (2e4, 20.0)]
    m = law("maxwell", "rubber", stiffness=k0, branch_stiffness=br[0][0], branch_damping=br[0][1],
            branch_stiffness_2=br[1][0], branch_damping_2=br[1][1])
    w = 2 * math.pi * f
    K = k0 + sum(k * 1j * w * (c / k) / (1 + 1j * w * (c / k)) for k, c in br)
    assert m.complex_stiffness(f) == pytest.approx(K, rel=1e-14)
    # the slowest branch (tau = 10 ms) has decayed in 6 periods at 0.1 Hz... but 1 Hz's tau = 1e-2 s
    k, c = first_harmonic_equivalent(m, 1e-3, f, cycles=12)
    assert k == pytest.approx(K.real, rel=1e-6)
    assert c == pytest.approx(K.imag / w, rel=1e-6)


# --- fractional -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("alpha", [0.05, 0.3, 0.5, 0.7, 0.9, 0.95])
@pytest.mark.parametrize("band", [(0.1, 100.0), (0.01, 100.0), (1.0, 10.0)])
def test_fractional_chain_within_one_percent_inside_its_band(alpha, band):
    # pure fractional element (k = 0), the hardest case: measured worst 0.65 % (alpha 0.95),
    # 0.09 % at alpha 0.5 over 0.1-100 Hz (12 branches; 8 with a decade's widening gave 2.7 %
    # at alpha 0.9)
    fr = law("fractional", "rubber", fractional_stiffness=2e4, order=alpha, reference_frequency=2.0,
             band_low=band[0], band_high=band[1])
    f = np.geomspace(*band, 300)
    K, Kx = fr.complex_stiffness(f), fr.exact_complex_stiffness(f)
    assert np.max(np.abs(K - Kx) / np.abs(Kx)) < 0.01
    assert np.allclose(Kx, 2e4 * (1j * f / 2.0) ** alpha, rtol=1e-13)


def test_fractional_energy_per_cycle_against_the_closed_form():
    # a linear element: the loop is an ellipse of area pi X^2 Im K*(w); k_eq = Re K*
    fr = law("fractional", "rubber", stiffness=1e4, fractional_stiffness=2e4, order=0.4)
    X, f = 2e-3, 1.5
    Kx = complex(fr.exact_complex_stiffness(f))
    k, c = first_harmonic_equivalent(fr, X, f, cycles=40)  # the slowest branch: tau = 53 s
    energy = math.pi * c * 2 * math.pi * f * X * X
    assert energy == pytest.approx(math.pi * X * X * Kx.imag, rel=2e-3)
    assert k == pytest.approx(Kx.real, rel=2e-3)
    Kc = complex(fr.complex_stiffness(f))
    assert energy == pytest.approx(math.pi * X * X * Kc.imag, rel=5e-4)  # the chain's own (transient)


# --- derivatives and the batch path -----------------------------------------------------------------------
CASES = {
    "damper": ("damper", {"coefficient": 800.0}),
    "damper_table": ("damper_table", {"velocity": [-1.0, -0.1, 0.0, 0.2, 1.0], "force": [-900.0, -200.0, 0.0, 300.0,
                                                                                        1000.0]}),
    "stops": ("stops", {"lower": Z0 - 2e-3, "upper": Z0 + 2.5e-3, "stiffness": 1e5, "smoothing": 1e-3}),
    "kelvin_voigt": ("kelvin_voigt", {"stiffness": 1e4, "damping": 300.0}),
    "berg": ("berg", {"max_force": 150.0, "half_displacement": 5e-4, "elastic_stiffness": 3e3}),
    "berg_viscous": ("berg", {"max_force": 150.0, "half_displacement": 5e-4, "viscous_stiffness": 2e4,
                              "viscous_damping": 2e3}),
    "dahl": ("dahl", {"coulomb_force": 20.0, "stiffness": 2e4}),
    "dahl_i2": ("dahl", {"coulomb_force": 20.0, "stiffness": 2e4, "exponent": 2.0}),
    "lugre": ("lugre", {"coulomb_force": 20.0, "static_force": 30.0, "stiffness": 1e5, "bristle_damping": 300.0,
                        "viscous_damping": 50.0}),
    "maxwell": ("maxwell", {"stiffness": 1e4, "branch_stiffness": 5e4, "branch_damping": 500.0,
                            "branch_stiffness_2": 2e4, "branch_damping_2": 20.0}),
    "fractional": ("fractional", {"stiffness": 1e4, "fractional_stiffness": 2e4, "order": 0.4}),
}


def _random_point(lw, rng, B):
    """Heights, velocities (away from 0) and states inside the law's range."""
    z = Z0 + rng.uniform(-5e-3, 5e-3, B)
    zd = rng.choice([-1.0, 1.0], B) * rng.uniform(0.01, 0.2, B)
    n = len(lw.state_names)
    q = rng.uniform(-1.0, 1.0, (B, n)) * np.asarray(lw.state_scales((B,)), float)
    names = lw.state_names
    if "sigma" in names:  # Berg: |F|, |F_s| < F_max, |sigma| < 1
        q[:, 0] = rng.uniform(-0.9, 0.9, B) * lw.max_force
        q[:, 1] = rng.uniform(-0.9, 0.9, B) * lw.max_force
        q[:, 2] = rng.uniform(-0.9, 0.9, B)
    elif names == ("F",):  # Dahl: |F| < F_c
        q[:, 0] = rng.uniform(-0.9, 0.9, B) * lw.coulomb_force
    return z, zd, q


def _parts(lw, z, zd, q):
    ev = lw.force(z, zd, tuple(q))
    out = [("force", ev.force, ev.d_z, ev.d_zd, ev.d_q)]
    if lw.state_names:
        st = lw.state_rates(z, zd, tuple(q))
        for i in range(len(lw.state_names)):
            out.append((f"rate {lw.state_names[i]}", st.rate[i], st.d_z[i], st.d_zd[i], st.d_q[i]))
    return out


def _direct(name, params, scale=1.0):
    """The laws of [damper] and [stops], built directly (their tables are not [spring.*])."""
    from airspring.model.vehicle import Damper
    from airspring.physics.force import LinearDamper, Stops, TableDamper

    sus = SimpleNamespace(spring=SimpleNamespace(height=Z0))
    if name == "damper":
        lw = LinearDamper(coefficient=params["coefficient"] * scale)
    elif name == "stops":
        lw = Stops(**{**params, "stiffness": params["stiffness"] * scale})
    else:
        return TableDamper.from_element(Damper(velocity=params["velocity"],
                                               force=[f * scale for f in params["force"]]), sus)
    object.__setattr__(lw, "rest_height", Z0)
    return lw


DIRECT = ("damper", "damper_table", "stops")


@pytest.mark.parametrize("case", sorted(CASES))
def test_analytic_derivatives_against_central_differences(case):
    name, params = CASES[case]
    slot = "rubber" if name in ("maxwell", "fractional") else "friction"
    one = _direct(name, params) if name in DIRECT else law(name, slot, **params)
    rng = np.random.default_rng(20)
    for z, zd, q in zip(*_random_point(one, rng, 12)):
        z, zd, q = float(z), float(zd), [float(x) for x in q]
        for label, val, dz, dzd, dq in _parts(one, z, zd, q):
            def f(zz=z, vv=zd, qq=q, lab=label):
                return dict((p[0], p[1]) for p in _parts(one, zz, vv, qq))[lab]

            scale = abs(val) + abs(dz) * 1e-3 + abs(dzd) * 0.1 + sum(abs(d) * s for d, s in
                                                                    zip(dq, np.abs(q) + 1e-3)) + 1e-12
            hz, hv = 1e-7, 1e-7
            num_z = (f(zz=z + hz) - f(zz=z - hz)) / (2 * hz)
            num_v = (f(vv=zd + hv) - f(vv=zd - hv)) / (2 * hv)
            assert abs(num_z - dz) * 1e-3 <= 1e-6 * scale, (case, label, "z", num_z, dz)
            assert abs(num_v - dzd) * 0.1 <= 1e-6 * scale, (case, label, "zd", num_v, dzd)
            for j in range(len(q)):
                h = 1e-6 * (abs(q[j]) + 1e-3)
                qp, qm = list(q), list(q)
                qp[j] += h
                qm[j] -= h
                num = (f(qq=qp) - f(qq=qm)) / (2 * h)
                assert abs(num - dq[j]) * (abs(q[j]) + 1e-3) <= 1e-6 * scale, (case, label, j, num, dq[j])


@pytest.mark.parametrize("case", sorted(CASES))
def test_batch_and_scalar_paths_agree(case):
    name, params = CASES[case]
    slot = "rubber" if name in ("maxwell", "fractional") else "friction"
    if name in DIRECT:
        def make(s):
            return _direct(name, params, s)
    else:
        def make(s):
            return law(name, slot, **{k: (v * s if k not in ("order", "exponent") else v)
                                      for k, v in params.items()})
    B = 5
    laws = [make(1.0 + 0.1 * i) for i in range(B)]
    stacked = type(laws[0]).stack(laws)
    z, zd, q = _random_point(laws[0], np.random.default_rng(7), B)
    batch = _parts(stacked, z, zd, q.T)
    for b in range(B):
        single = _parts(laws[b], float(z[b]), float(zd[b]), [float(x) for x in q[b]])
        for (lab, *vb), (_, *vs) in zip(batch, single):
            flat_b = [vb[0], vb[1], vb[2], *vb[3]]
            flat_s = [vs[0], vs[1], vs[2], *vs[3]]
            for xb, xs in zip(flat_b, flat_s):
                assert np.broadcast_to(np.asarray(xb, float), (B,))[b] == pytest.approx(float(xs), rel=1e-12,
                                                                                         abs=1e-12), (case, lab)
