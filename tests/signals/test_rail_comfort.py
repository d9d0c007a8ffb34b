"""EN 12299 / ISO 2631-4 comfort from a spectrum (airspring.signals.comfort), against outside truth.

- Wb against the design-goal factors of ISO 8041-1:2017 Annex B, Table B.1 (0.1 Hz to 400 Hz,
  four significant figures): within 0.1 % (the largest deviation is 0.05 %, at 6.3 Hz).
- The Gaussian 95th percentile of 5 s r.m.s. values against a simulated Gaussian signal of the same
  PSD cut into 5 s windows (2000 windows: the sample percentile's spread is ~1 %).
- The VDV of a Gaussian signal: (3 T)^(1/4) a_w, against the same simulation.
- psd_weighted_rms against the time-domain weighted r.m.s. (Parseval).
- Of a sampled run: the VDV of a sine (its closed form), the 5 s windows' percentile by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airspring.errors import InputError
from airspring.signals.comfort import (ISO8041_WB_TABLE, gaussian_percentile_rms, gaussian_vdv, mean_comfort,
                                       psd_weighted_rms, weighting_response)


def test_wb_against_iso8041_annex_b():
    n = np.array([k for k, _ in ISO8041_WB_TABLE])
    printed = np.array([v for _, v in ISO8041_WB_TABLE])
    got = np.abs(weighting_response(10.0 ** (n / 10.0), "b"))
    assert np.max(np.abs(got / printed - 1.0)) < 1e-3


def test_wb_is_named_in_errors():
    with pytest.raises(InputError, match=r"must be one of 'k', 'd', 'b'"):
        weighting_response(1.0, "Wb")


def _band_noise(fs, n, f1, f2, rng):
    """Gaussian noise, flat one-sided PSD 1 (m/s^2)^2/Hz in [f1, f2], by random-phase FFT."""
    f = np.fft.rfftfreq(n, 1 / fs)
    amp = np.where((f >= f1) & (f <= f2), np.sqrt(1.0 * fs * n / 2.0), 0.0)
    spec = amp * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) / math.sqrt(2)
    return np.fft.irfft(spec, n)


def test_gaussian_percentile_and_vdv_against_a_simulation():
    fs, T, windows = 100.0, 5.0, 2000
    n = int(fs * T * windows)
    x = _band_noise(fs, n, 0.5, 8.0, np.random.default_rng(1))
    w = x.reshape(windows, -1)
    sim_p95 = np.percentile(np.sqrt(np.mean(w ** 2, axis=1)), 95)
    f = np.linspace(0.5, 8.0, 2001)
    psd = np.ones_like(f)
    assert math.sqrt(np.mean(x ** 2)) == pytest.approx(math.sqrt(7.5), rel=0.01)
    assert gaussian_percentile_rms(f, psd, window=T) == pytest.approx(sim_p95, rel=0.02)
    vdv_sim = np.sum(w[:60].ravel() ** 4 / fs) ** 0.25  # 300 s
    assert gaussian_vdv(math.sqrt(7.5), 300.0) == pytest.approx(vdv_sim, rel=0.03)


def test_psd_weighted_rms_is_parseval():
    f = np.geomspace(0.1, 100.0, 4000)
    psd = 1e-2 * np.ones_like(f)
    for w in ("k", "d", "b"):
        want = math.sqrt(np.trapezoid(1e-2 * np.abs(weighting_response(f, w)) ** 2, f))
        assert psd_weighted_rms(f, psd, w) == pytest.approx(want, rel=1e-12)


def test_mean_comfort_formula():
    assert mean_comfort(0.1, 0.2, 0.2) == pytest.approx(6 * 0.3)


# -- of a sampled run: the nonlinear vehicle's march (airspring.analysis.vehicle_march_result) --------
def test_vdv_of_a_sine_is_its_closed_form():
    """VDV = (int a^4 dt)^(1/4); a sine of amplitude A over whole periods: (3 T / 8)^(1/4) A."""
    from airspring.signals.comfort import vdv

    fs, T, A = 1000.0, 10.0, 0.7
    t = np.arange(int(T * fs)) / fs
    assert vdv(A * np.sin(2 * np.pi * 2.0 * t), fs) == pytest.approx((3 * T / 8) ** 0.25 * A, rel=1e-9)


def test_window_percentile_rms_by_hand():
    """Four 5 s windows of r.m.s. 1, 2, 3, 4 (a trailing part window left out): the 95th percentile
    of numpy's linear rule, 3.85, and 4 windows."""
    from airspring.signals.comfort import window_percentile_rms

    fs = 20.0
    n = int(5 * fs)
    a = np.concatenate([k * np.where(np.arange(n) % 2, 1.0, -1.0) for k in (1, 2, 3, 4)] + [np.full(7, 99.0)])
    p, m = window_percentile_rms(a, fs)
    assert m == 4 and p == pytest.approx(3.85, rel=1e-12)
    with pytest.raises(InputError, match="window = 5 s: longer than the series"):
        window_percentile_rms(a[:50], fs)
