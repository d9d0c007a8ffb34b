"""The spline road: it interpolates the samples, and its rate is its exact derivative."""

from __future__ import annotations

import numpy as np
import pytest

from airspring.errors import InputError
from airspring.signals.road import RoadExcitation, RoadProfile


@pytest.mark.parametrize("interpolation", ["cubic", "quintic"])
def test_spline_road_interpolates_and_its_rate_is_its_derivative(interpolation):
    e = RoadExcitation("C", 20.0, 3.0, seed=4, interpolation=interpolation)
    p = e.profile
    ts = p.x[:60] / 20.0
    assert np.allclose(e(ts), p.height[:60] - p.height[0], rtol=0, atol=1e-15)
    assert e(0.0) == 0.0 and e(4.0) == e(3.0)
    t = np.linspace(0.013, 2.987, 501)
    h = 1e-6
    fd = (e(t + h) - e(t - h)) / (2 * h)  # central difference of the vectorised path
    rate = np.array([e.rate(tt) for tt in t])  # the scalar path
    assert np.max(np.abs(rate - fd)) < 1e-6 * np.max(np.abs(rate))
    assert np.array([e(tt) for tt in t]) == pytest.approx(e(t), rel=0, abs=1e-15)
    assert e.rate(3.5) == 0.0  # held after the duration
    # smooth: the rate has no jumps at the samples (a linear road's jumps by the slope change)
    lin = RoadExcitation("C", 20.0, 3.0, seed=4)
    k = np.arange(5, 55)
    d = 1e-9
    jump = np.abs([e.rate(tk + d) - e.rate(tk - d) for tk in p.x[k] / 20.0])
    lin_jump = np.abs([lin.rate(tk + 1e-5) - lin.rate(tk - 1e-5) for tk in p.x[k] / 20.0])
    assert np.max(jump) < 1e-4 * np.median(lin_jump)


def test_spline_road_needs_enough_samples_and_a_known_interpolation():
    prof = RoadProfile([0.0, 1.0, 2.0, 4.0], [0.0, 5e-3, -5e-3, 0.0])
    with pytest.raises(InputError, match="at least 6 samples"):
        RoadExcitation(None, 10.0, 0.4, measured=prof, interpolation="quintic")
    with pytest.raises(InputError, match="interpolation = 'akima'"):
        RoadExcitation("C", 20.0, 1.0, interpolation="akima")
    assert RoadExcitation(None, 10.0, 0.4, measured=prof).interpolation == "linear"


@pytest.mark.parametrize("interpolation", ["linear", "quintic"])
def test_rates_are_the_scalar_rate_at_each_time(interpolation):
    """``rates(t)`` (the vectorised form the outputs use) gives exactly ``rate`` at each time,
    inside and outside the duration."""
    from airspring.signals.excitation import Sine

    ex = RoadExcitation("C", 20.0, 1.0, seed=4, interpolation=interpolation)
    t = np.concatenate([np.random.default_rng(1).uniform(-0.1, 1.1, 200), [0.0, 1.0]])
    assert np.array_equal(ex.rates(t), [ex.rate(float(tt)) for tt in t])
    sine = Sine(0.01, 2.0)
    assert np.array_equal(sine.rates(t), [sine.rate(float(tt)) for tt in t])
