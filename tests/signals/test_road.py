"""airspring.road: ISO 8608 road profiles and the excitation of a vehicle driving over them.

Outside truth:

- ISO 8608:2016 Table 1: geometric-mean G_d(n0) of the classes A-H at n0 = 0.1 cycles/m,
  16e-6 m^3 for A and a factor 4 per class; waviness w = 2.
- The generated profile's Welch PSD must match the class PSD over 0.02-2 cycles/m. Tolerances:
  the log-averaged ratio within 15 % over the band and within 15 % in each decade (measured: within
  1 % for 4 km of road, Welch segments of 410 m, about 18 averages), 90 % of the bins within
  [0.7, 1.4] (measured: [0.82, 1.16]); a random-phase estimate per bin scatters, its log-average
  does not.
- The profile variance is the integral of the PSD over the band,
  G_d(n0) n0^2 (1/n_min - 1/n_max) for w = 2.
- A vehicle at speed v sees G(f) = G_d(f/v)/v; linear interpolation between the samples scales
  the PSD by sinc^4(n dx) (the triangle kernel's transfer function sinc^2, squared).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from airspring.errors import InputError
from airspring.signals.excitation import Excitation
from airspring.signals.road import (N0, N_MAX, N_MIN, ROAD_CLASSES, WAVINESS, RoadExcitation, RoadProfile, road_profile,
                            road_psd)

ISO8608_GD_N0 = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
                 "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6}
DX = 0.05
LENGTH = 4000.0
NPERSEG = 8192
BAND = (0.02, 2.0)


def _welch_ratio(height, road_class, fs=1 / DX, nperseg=NPERSEG, band=BAND, scale=1.0):
    n, g = signal.welch(height, fs=fs, nperseg=nperseg)
    m = (n >= band[0]) & (n <= band[1])
    return n[m], g[m] / (road_psd(n[m], road_class) * scale)


def test_class_table_is_iso8608():
    assert dict(ROAD_CLASSES) == pytest.approx(ISO8608_GD_N0, rel=1e-15)
    assert list(ROAD_CLASSES) == list("ABCDEFGH")
    assert (N0, WAVINESS, N_MIN, N_MAX) == (0.1, 2.0, 0.011, 2.83)


def test_road_psd_law():
    assert road_psd(0.1, "C") == pytest.approx(256e-6, rel=1e-15)
    assert road_psd(0.2, "C") == pytest.approx(64e-6, rel=1e-15)      # (n/n0)^-2
    assert road_psd(0.01, "c") == pytest.approx(25600e-6, rel=1e-15)  # case-insensitive
    n = np.geomspace(0.011, 2.83, 7).reshape(7, 1)
    g = road_psd(n, "E")
    assert g.shape == n.shape
    assert np.allclose(g, 4096e-6 * (n / 0.1) ** -2, rtol=1e-14)
    ratios = [road_psd(0.5, b) / road_psd(0.5, a) for a, b in zip("ABCDEFG", "BCDEFGH")]
    assert ratios == pytest.approx([4.0] * 7, rel=1e-14)


@pytest.mark.parametrize("road_class", list("ABCDEFGH"))
def test_profile_psd_matches_its_class(road_class):
    p = road_profile(road_class, LENGTH, dx=DX, seed=3)
    n, ratio = _welch_ratio(p.height, road_class)
    log_ratio = np.log(ratio)
    assert abs(np.mean(log_ratio)) < math.log(1.15)
    for lo, hi in ((0.02, 0.2), (0.2, 2.0)):
        decade = (n >= lo) & (n < hi)
        assert abs(np.mean(log_ratio[decade])) < math.log(1.15), (lo, hi)
    p5, p95 = np.exp(np.percentile(log_ratio, [5, 95]))
    assert 0.7 < p5 and p95 < 1.4


def test_classes_differ_by_a_factor_4_in_psd():
    base = road_profile("A", LENGTH, dx=DX, seed=11)
    _, g_a = signal.welch(base.height, fs=1 / DX, nperseg=NPERSEG)
    for k, letter in enumerate("BCDEFGH", start=1):
        _, g = signal.welch(road_profile(letter, LENGTH, dx=DX, seed=11).height, fs=1 / DX, nperseg=NPERSEG)
        assert np.allclose(g[1:], 4.0 ** k * g_a[1:], rtol=1e-9)


def test_profile_variance_is_the_integral_of_the_psd():
    p = road_profile("C", LENGTH, dx=DX, seed=5)
    expected = 256e-6 * N0 ** 2 * (1 / N_MIN - 1 / N_MAX)
    assert np.mean(p.height ** 2) == pytest.approx(expected, rel=0.03)
    # a narrower band holds less: only the long waves carry most of the variance
    q = road_profile("C", LENGTH, dx=DX, seed=5, n_min=0.1, n_max=1.0)
    assert np.mean(q.height ** 2) == pytest.approx(256e-6 * N0 ** 2 * (1 / 0.1 - 1 / 1.0), rel=0.05)


def test_profile_grid_and_reproducibility():
    p = road_profile("D", 123.4, dx=0.02, seed=42)
    assert p.x[0] == 0.0 and p.x[-1] >= 123.4 and p.x[-1] - 123.4 < 0.02
    assert np.allclose(np.diff(p.x), 0.02)
    assert (p.road_class, p.seed, p.n_min, p.n_max) == ("D", 42, N_MIN, N_MAX)
    again = road_profile("D", 123.4, dx=0.02, seed=42)
    assert np.array_equal(p.height, again.height)
    other = road_profile("D", 123.4, dx=0.02, seed=43)
    assert not np.allclose(p.height, other.height)
    long1 = road_profile("D", LENGTH, seed=42).height
    long2 = road_profile("D", LENGTH, seed=43).height
    assert abs(np.corrcoef(long1, long2)[0, 1]) < 0.2
    with pytest.raises(ValueError):
        p.height[0] = 1.0  # read-only


def test_road_excitation_follows_the_profile():
    e = RoadExcitation("c", speed=15.0, duration=20.0, seed=2)
    assert isinstance(e, Excitation) and e.road_class == "C"
    assert e.profile.length >= 15.0 * 20.0
    assert e(0.0) == 0.0
    t = np.array([0.37, 1.0, 7.77, 19.99])
    assert np.allclose(e(t), np.interp(15.0 * t, e.profile.x, e.profile.height) - e.profile.height[0], rtol=0,
                       atol=1e-15)
    assert e(25.0) == e(20.0)                       # held after the duration
    assert e.max_step() == pytest.approx(0.05 / 15.0)
    assert e == RoadExcitation("C", 15.0, 20.0, seed=2)
    assert np.array_equal(e(t), RoadExcitation("C", 15.0, 20.0, seed=2)(t))


def test_psd_time_is_the_spatial_psd_seen_at_speed():
    e = RoadExcitation("B", speed=25.0, duration=10.0)
    f = np.array([0.0, 0.2, 0.5, 5.0, 70.0, 80.0])
    g = e.psd_time(f)
    inside = (f / 25.0 >= N_MIN) & (f / 25.0 <= N_MAX)
    assert np.array_equal(g[~inside], np.zeros(np.count_nonzero(~inside)))
    assert g[inside] == pytest.approx(road_psd(f[inside] / 25.0, "B") / 25.0, rel=1e-14)
    assert e.psd_time(5.0) == pytest.approx(64e-6 * (0.2 / 0.1) ** -2 / 25.0, rel=1e-14)


def test_temporal_welch_psd_matches_psd_time():
    v, fs = 20.0, 256.0                           # 0.078 m per sample: between the profile's samples
    e = RoadExcitation("D", speed=v, duration=200.0, seed=1)
    t = np.arange(0.0, 200.0, 1 / fs)
    f, g = signal.welch(e(t), fs=fs, nperseg=8192)
    m = (f >= BAND[0] * v) & (f <= BAND[1] * v)
    ratio = g[m] / e.psd_time(f[m])
    interp = np.sinc(f[m] * e.dx / v) ** 4      # linear interpolation, 0.94 at 2 cycles/m
    assert abs(np.mean(np.log(ratio))) < math.log(1.15)
    assert abs(np.mean(np.log(ratio / interp))) < math.log(1.15)
    top = f[m] > 20.0
    assert abs(np.mean(np.log(ratio[top] / interp[top]))) < math.log(1.10)


def test_measured_profile_from_csv(tmp_path):
    path = tmp_path / "road.csv"
    path.write_text("# a bump\ndistance [m],height [mm]\n0,0\n1,5\n2,-5\n4,0\n")
    e = RoadExcitation.from_csv(path, speed=10.0)
    assert e.road_class is None and e.duration == pytest.approx(0.4)
    assert e(np.array([0.0, 0.1, 0.15, 0.2, 0.3])) == pytest.approx([0.0, 5e-3, 0.0, -5e-3, -2.5e-3])
    assert e.max_step() == pytest.approx(1.0 / 10.0)
    with pytest.raises(InputError, match="measured profile with no ISO 8608 class"):
        e.psd_time(1.0)
    with pytest.raises(InputError, match=r"covers 4 m, 0.4 s at 10 m/s; duration must be <= that"):
        RoadExcitation.from_csv(path, speed=10.0, duration=1.0)


def test_generated_profile_round_trips_through_csv(tmp_path):
    p = road_profile("E", 50.0, dx=0.05, seed=9)
    p.to_csv(tmp_path / "p.csv")
    header = (tmp_path / "p.csv").read_text().splitlines()[0]
    assert header == "distance [m],height [mm]"
    q = RoadProfile.from_csv(tmp_path / "p.csv")
    assert np.allclose(q.x, p.x, rtol=1e-15) and np.allclose(q.height, p.height, rtol=1e-13, atol=1e-18)
    e = RoadExcitation(None, 5.0, 10.0, measured=q)
    assert e(2.0) == pytest.approx(p(10.0) - p.height[0], rel=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda: road_psd(0.1, "Z"), "road_class = 'Z': must be one of A, B, C, D, E, F, G, H"),
    (lambda: road_psd(0.1, 3), "road_class = 3: must be one of A, B, C, D, E, F, G, H"),
    (lambda: road_psd([0.1, 0.0], "A"), "spatial frequencies must be finite and > 0 cycles/m"),
    (lambda: road_profile("A", 0.0), "length = 0 m: must be > 0"),
    (lambda: road_profile("A", -5.0), "length = -5 m: must be > 0"),
    (lambda: road_profile("A", 100.0, dx=0.2),
     "dx = 0.2 m: too coarse for n_max = 2.83 cycles/m; must be < 1/(2 n_max) = 0.176678 m"),
    (lambda: road_profile("A", 100.0, dx=0.0), "dx = 0 m: must be > 0"),
    (lambda: road_profile("A", 100.0, seed=-1), "seed = -1: must be an integer >= 0"),
    (lambda: road_profile("A", 100.0, seed=1.5), "seed = 1.5: must be an integer >= 0"),
    (lambda: road_profile("A", 100.0, n_min=3.0), "must satisfy 0 < n_min < n_max"),
    (lambda: RoadExcitation("A", -3.0, 10.0), "speed = -3 m/s: must be > 0"),
    (lambda: RoadExcitation("A", 0.0, 10.0), "speed = 0 m/s: must be > 0"),
    (lambda: RoadExcitation("A", 10.0, 0.0), "duration = 0 s: must be > 0"),
    (lambda: RoadExcitation("Q", 10.0, 1.0), "road_class = 'Q': must be one of A, B, C, D, E, F, G, H"),
    (lambda: RoadExcitation("A", 10.0, 1.0, dx=0.5), "dx = 0.5 m: too coarse for n_max = 2.83 cycles/m"),
    (lambda: RoadExcitation("A", 10.0, 1.0, measured=RoadProfile([0, 100], [0, 0])),
     "road_class = 'A' with a measured profile: give one of them"),
    (lambda: RoadProfile([0.0, 1.0, 1.0], [0.0, 0.0, 0.0]), "distance must increase strictly; sample 3"),
    (lambda: RoadExcitation("A", 10.0, 1.0).psd_time(-1.0), "frequencies must be finite and >= 0 Hz"),
])
def test_bad_inputs_say_what_is_wrong(call, message):
    with pytest.raises(InputError) as err:
        call()
    assert message in str(err.value)
