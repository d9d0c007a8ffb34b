"""Two parallel ISO 8608 tracks (airspring.signals.tracks): each track's PSD is the class's, the
left/right coherence is the isotropic surface's, the limits of the track width, reproducibility,
bad input; the wheels of one track see the same road a wheelbase apart (RoadExcitation.offset)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from airspring.errors import InputError
from airspring.signals.road import RoadExcitation, isotropic_coherence, road_profile, road_psd
from airspring.signals.tracks import COHERENCES, corner_roads, track_coherence, two_track_profile

DX = 0.05
NPERSEG = 4096  # 204.8 m per Welch segment: 0.0049 cycles/m resolution, ~195 segments over 20 km


@pytest.fixture(scope="module")
def tracks():
    return two_track_profile("C", 20000.0, 1.5, seed=1)


def _octaves(f, lo, hi):
    """Bin masks of the octave bands between lo and hi [cycles/m]."""
    edges = lo * 2.0 ** np.arange(0, np.log2(hi / lo) + 1e-9)
    return [(f >= a) & (f < b) for a, b in zip(edges[:-1], edges[1:])]


def test_each_track_has_the_iso_8608_psd(tracks):
    """Welch PSD (Hann, 195 segments) over octave bands 0.05-1.6 cycles/m within 5 % of G_d(n);
    single bins within 20 % (the estimate's scatter: ~7 % standard deviation)."""
    for p in tracks:
        f, P = signal.welch(p.height, fs=1.0 / DX, nperseg=NPERSEG)
        ratio = P / np.where(f > 0, road_psd(np.where(f > 0, f, 1.0), "C"), 1.0)
        for band in _octaves(f, 0.05, 1.6 * 1.0001):
            assert np.mean(ratio[band]) == pytest.approx(1.0, abs=0.05)
        inside = (f > 0.05) & (f < 2.5)
        assert np.all(np.abs(ratio[inside] - 1.0) < 0.2)


def test_coherence_is_the_isotropic_one(tracks):
    """scipy.signal.coherence (magnitude squared) against rho^2 of isotropic_coherence at B = 1.5 m:
    octave-band means within 0.03 over 0.0125-1.6 cycles/m (rho^2 from 0.92 to 2e-6; the estimator's bias
    is ~1/195 = 0.005 where the coherence is low), and r.m.s. over the bins within 0.02."""
    left, right = tracks
    f, C = signal.coherence(left.height, right.height, fs=1.0 / DX, nperseg=NPERSEG)
    target = isotropic_coherence(f, 1.5) ** 2
    for band in _octaves(f, 0.0125, 1.6 * 1.0001):
        assert np.mean(C[band]) == pytest.approx(np.mean(target[band]), abs=0.03)
    inside = (f > 0.0125) & (f < 2.5)
    assert np.sqrt(np.mean((C[inside] - target[inside]) ** 2)) < 0.02
    # the cross-spectrum is real (zero phase): its imaginary part is small against its real part
    _, G = signal.csd(left.height, right.height, fs=1.0 / DX, nperseg=NPERSEG)
    low = (f > 0.0125) & (f < 0.1)
    assert np.abs(np.mean(G[low].imag)) < 0.05 * np.mean(G[low].real)


def test_left_track_is_road_profile_and_grids_agree(tracks):
    left, right = tracks
    np.testing.assert_array_equal(left.height, road_profile("C", 20000.0, seed=1).height)
    np.testing.assert_array_equal(left.x, right.x)
    assert (left.road_class, right.road_class, left.seed, right.n_max) == ("C", "C", 1, 2.83)


def test_track_width_limits():
    """B -> 0 gives identical tracks; a very wide track (B = 200 m) uncorrelated ones."""
    left, right = two_track_profile("D", 500.0, 0.0, seed=4)
    np.testing.assert_array_equal(left.height, right.height)
    left, right = two_track_profile("D", 500.0, 1.5, seed=4, coherence="full")
    np.testing.assert_array_equal(left.height, right.height)
    left, right = two_track_profile("C", 20000.0, 200.0, seed=2)
    f, C = signal.coherence(left.height, right.height, fs=1.0 / DX, nperseg=NPERSEG)
    inside = (f > 0.0125) & (f < 2.5)
    assert np.max(isotropic_coherence(f[inside], 200.0)) < 1e-3
    assert np.mean(C[inside]) < 0.015 and np.max(C[inside]) < 0.06  # the estimator's floor, ~1/195
    n_left, n_right = two_track_profile("C", 20000.0, 1.5, seed=2, coherence="none")
    f, C = signal.coherence(n_left.height, n_right.height, fs=1.0 / DX, nperseg=NPERSEG)
    assert np.mean(C[inside]) < 0.015


def test_seeds_reproduce():
    a = two_track_profile("B", 300.0, 1.6, seed=7)
    b = two_track_profile("b", 300.0, 1.6, seed=7)
    c = two_track_profile("B", 300.0, 1.6, seed=8)
    np.testing.assert_array_equal(a[1].height, b[1].height)
    assert not np.allclose(a[1].height, c[1].height)


@pytest.mark.parametrize("kwargs, match", [
    ({"track_width": -1.5}, "track_width"),
    ({"road_class": "Z"}, "road_class = 'Z'"),
    ({"length": 0.0}, "length"),
    ({"seed": -1}, "seed"),
    ({"coherence": "partial"}, "coherence = 'partial'"),
    ({"waviness": 0.0}, "waviness"),
    ({"dx": 0.5}, "dx"),
])
def test_bad_input(kwargs, match):
    args = {"road_class": "C", "length": 100.0, "track_width": 1.5} | kwargs
    with pytest.raises(InputError, match=match):
        two_track_profile(args.pop("road_class"), args.pop("length"), args.pop("track_width"), **args)


def test_track_coherence_kinds():
    n = np.array([0.0, 0.05, 0.5])
    np.testing.assert_array_equal(track_coherence(n, 1.5), isotropic_coherence(n, 1.5))
    np.testing.assert_array_equal(track_coherence(n, 1.5, "none"), 0.0)
    np.testing.assert_array_equal(track_coherence(n, 1.5, "full"), 1.0)
    assert track_coherence(0.1, 1.5, "full") == 1.0 and set(COHERENCES) == {"isotropic", "none", "full"}


@pytest.mark.parametrize("interpolation", ["linear", "quintic"])
def test_offset_delays_the_rear_wheel(interpolation):
    """The rear wheel (offset 0) sees the front wheel's road (offset = wheelbase) wheelbase/v later,
    up to the constant of each one's start; y(0) = 0 for both."""
    left, _ = two_track_profile("C", 200.0, 1.5, seed=3)
    v, T, L = 20.0, 4.0, 2.63
    rear = RoadExcitation(None, v, T, measured=left, interpolation=interpolation)
    front = RoadExcitation(None, v, T, measured=left, offset=L, interpolation=interpolation)
    assert front(0.0) == 0.0 and rear(0.0) == 0.0 and front.start == pytest.approx(L)
    t = np.linspace(0.0, T - L / v, 301)
    shifted = rear(t + L / v) - rear(L / v)
    np.testing.assert_allclose(shifted, front(t), rtol=0, atol=1e-12)
    if interpolation == "quintic":
        np.testing.assert_allclose(rear.rates(t + L / v), front.rates(t), rtol=0, atol=1e-12)
    # a generated profile passed in keeps its class for psd_time
    assert front.psd_time(10.0) == RoadExcitation("C", v, T).psd_time(10.0)


def test_offset_bad_input():
    left, _ = two_track_profile("C", 100.0, 1.5)
    with pytest.raises(InputError, match="offset"):
        RoadExcitation("C", 20.0, 1.0, offset=-1.0)
    with pytest.raises(InputError, match=r"from offset = 30 m"):
        RoadExcitation(None, 20.0, 4.0, measured=left, offset=30.0)  # 30 m + 80 m > 100 m
    gen = RoadExcitation("C", 20.0, 1.0, seed=5, offset=3.0)  # a generated road made offset + v T long
    assert gen.profile.length >= 23.0 and gen(0.0) == 0.0


def test_offset_zero_is_the_road_of_before():
    a = RoadExcitation("C", 20.0, 2.0, seed=6, interpolation="quintic")
    assert a.start_height == a.profile.height[0] and a.start == 0.0
    t = np.linspace(0, 2, 50)
    np.testing.assert_array_equal(a(t), a._spline(20.0 * t) - a.profile.height[0])


def test_corner_roads_of_a_full_car():
    """Each corner on its track from x_i - min x: the rear left sees the front left's road a wheelbase
    later; the right wheels the right track."""
    from types import SimpleNamespace as NS

    corners = [NS(name="FL", x=1.2, y=0.75, track="left"), NS(name="FR", x=1.2, y=-0.75, track="right"),
               NS(name="RL", x=-1.4, y=0.75, track="left"), NS(name="RR", x=-1.4, y=-0.75, track="right")]
    roads = corner_roads(NS(corners=corners), "C", 20.0, 3.0, seed=2, interpolation="linear")
    left, right = two_track_profile("C", 2.6 + 60.0, 1.5, seed=2)
    np.testing.assert_array_equal(roads["FL"].profile.height, left.height)
    np.testing.assert_array_equal(roads["RR"].profile.height, right.height)
    assert roads["FL"].offset == pytest.approx(2.6) and roads["RL"].offset == 0.0
    t = np.linspace(0.0, 3.0 - 2.6 / 20.0, 101)
    np.testing.assert_allclose(roads["RL"](t + 0.13) - roads["RL"](0.13), roads["FL"](t), atol=1e-12)
