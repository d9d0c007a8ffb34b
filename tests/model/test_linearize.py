"""The general linearization of the model core against the paper's closed forms (eqs. 21-40).

For the paper's laws (eq. 13 and the isothermal or polytropic chamber) the state space built from
the core's analytic Jacobian must give the same dynamic stiffness k(s) (eq. 24), transmissibility
X/Y(s) (eq. 30) and poles as the closed forms of airspring.model.linear, to 1e-9 relative: both are
exact, so only rounding separates them.
"""

from __future__ import annotations

import numpy as np
import pytest

import airspring as air
from airspring.model.linearize import linearize

PIPES = ("cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5")
F = np.geomspace(0.05, 50.0, 40)


def _cases(base):
    out = [pytest.param(lambda p=p: base().with_pipe(p), id=p) for p in PIPES]
    out.append(pytest.param(lambda: base().with_pipe("cr1e-6").replace(gas=air.Gas(polytropic_index=1.3)), id="n1.3"))
    out.append(pytest.param(lambda: base().replace(reservoir=None, pipes=()), id="closed"))
    out.append(pytest.param(lambda: base().replace(reservoir=None, pipes=(), gas=air.Gas(polytropic_index=1.4)),
                            id="closed-n1.4"))
    return out


def _mass():
    return air.load_config("nieto2008")


def _rig():
    return air.load_config("nieto2008-rig")


@pytest.mark.parametrize("make", _cases(_mass))
def test_transmissibility_and_poles_equal_eq30(make):
    s = make()
    ls, lm = linearize(s, "mass"), air.LinearModel.from_suspension(s)
    assert np.allclose(ls.frequency_response(F), lm.transmissibility(F), rtol=1e-9, atol=0)
    poles, ref = ls.poles(), lm.poles()
    assert poles.size == ref.size  # the conserved air mass is projected out, not a pole
    for p in ref:
        assert np.min(np.abs(poles - p)) <= 1e-9 * abs(p)
    assert ls.natural_frequency == pytest.approx(lm.natural_frequency, rel=1e-9)
    assert ls.damping_ratio == pytest.approx(lm.damping_ratio, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("make", _cases(_rig))
def test_dynamic_stiffness_equals_eq24(make):
    s = make()
    ls, lm = linearize(s, "stiffness"), air.LinearModel.from_suspension(s)
    assert np.allclose(ls.frequency_response(F), lm.stiffness(F), rtol=1e-9, atol=0)
    # the limits of eqs. (34), (35): K at w -> 0, K_S at w -> infinity
    lo, hi = ls.frequency_response([1e-7, 1e7])
    assert lo.real == pytest.approx(lm.K, rel=1e-6)
    assert hi.real == pytest.approx(lm.K_S, rel=1e-6)


def test_table1_modes_from_the_core():
    # Table 1's linear model, by the core's linearization of the identified presets
    s = _mass()
    for pipe, (fn, xi) in {"cr1e-5": (2.26, 0.102), "cr1e-8": (3.054, 0.075)}.items():
        ls = linearize(s.with_pipe(pipe))
        assert ls.natural_frequency == pytest.approx(fn, rel=1e-8)
        assert ls.damping_ratio == pytest.approx(xi, rel=1e-6)


@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")  # tf conversion of the scaled system
def test_state_space_exports_to_scipy():
    ls = linearize(_mass().with_pipe("cr1e-6"))
    sys = ls.to_lti()
    w, h = sys.freqresp(2 * np.pi * F)
    assert np.allclose(h, ls.frequency_response(F), rtol=1e-10)
    assert ls.state_names == ("x", "v", "m_s", "m_r")
    assert ls.A.shape == (3, 3)  # four states less the conserved air mass
