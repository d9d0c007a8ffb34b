"""airspring.comfort: the ISO 2631-1 frequency weightings against the standard's own table.

Outside truth:

- ISO 2631-1:1997 Table 3, the Wk and Wd weighting factors (x 1000) in one-third-octave bands
  0.1-400 Hz, printed to three significant figures. The Annex A filter must reproduce every entry
  within the table's rounding (half a unit of the last printed digit) plus 0.1 % for the
  standard's own arithmetic: the largest deviation is 0.55 units at 1.25 Hz (484.55 for 484),
  0.024 dB anywhere. (ISO 8041 sets instrument tolerances far wider than this; the table is the
  sharper check.) One printed Wd entry (10 Hz) is off the filter by 5 % and is checked as such.
- The asymptotes of the filter definition: 12 dB/octave below the 0.4 Hz high pass, times the
  upward step's low-frequency gain (f5/f6)^2; 18 dB/octave above 100 Hz.
- A sine of amplitude A at f has r.m.s. A/sqrt(2); weighted, A/sqrt(2) |W(f)|.
- Parseval: white noise of variance s^2 sampled at fs has a_w^2 = s^2 (2/fs) int_0^{fs/2} |W|^2 df.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, signal

from airspring.signals.comfort import (ISO2631_WD_TABLE, ISO2631_WK_TABLE, WEIGHTINGS, weighted_acceleration,
                               weighted_rms, weighting_filter, weighting_response, wk_filter, wk_response)
from airspring.errors import InputError


def _printed_unit(value: float) -> float:
    """Unit of the last digit printed in Table 3: three significant figures, four digits from
    1000 up, two decimals at most (0.64, 0.31)."""
    if value >= 1000:
        return 1.0
    return max(10.0 ** (math.floor(math.log10(value)) - 2), 0.01)


def _check_table(table, weighting, skip=()):
    worst_db = 0.0
    for f, printed in table:
        if f in skip:
            continue
        computed = 1000.0 * abs(weighting_response(f, weighting))
        allowed = 0.5 * _printed_unit(printed) + 1e-3 * printed
        assert abs(computed - printed) <= allowed, (f, printed, computed)
        worst_db = max(worst_db, abs(20 * math.log10(computed / printed)))
    return worst_db


def test_wk_reproduces_iso2631_table3():
    assert len(ISO2631_WK_TABLE) == 37
    assert ISO2631_WK_TABLE[0][0] == 0.1 and ISO2631_WK_TABLE[-1][0] == 400.0
    worst_db = _check_table(ISO2631_WK_TABLE, "k")
    assert worst_db < 0.03


def test_wd_reproduces_iso2631_table3_except_its_10hz_misprint():
    worst_db = _check_table(ISO2631_WD_TABLE, "d", skip=(10.0,))
    assert worst_db < 0.06
    # printed 212; the filter and its neighbours (253 at 8 Hz, 161 at 12.5 Hz, 1/f slope) give 201.7
    at10 = 1000 * abs(weighting_response(10.0, "d"))
    assert at10 == pytest.approx(201.7, abs=0.1)
    assert dict(ISO2631_WD_TABLE)[10.0] / at10 - 1 > 0.04


def test_wk_response_is_vectorised_and_wk_is_the_default():
    f = np.array([[1.0, 2.0], [4.0, 8.0]])
    h = wk_response(f)
    assert h.shape == f.shape and np.iscomplexobj(h)
    assert np.array_equal(h, weighting_response(f))
    assert isinstance(wk_response(4.0), complex)
    assert wk_response(0.0) == 0


def test_wk_low_and_high_frequency_asymptotes():
    k = WEIGHTINGS["k"]
    # f -> 0: high pass s^2/w1^2 times the upward step's gain (f5/f6)^2, the other sections -> 1
    f = 1e-3
    assert abs(wk_response(f)) == pytest.approx((f / k.f1) ** 2 * (k.f5 / k.f6) ** 2, rel=1e-2)
    # f -> inf: low pass (f2/f)^2 times the a-v transition (f4^2/f3)/f, high pass and step -> 1
    f = 1e5
    assert abs(wk_response(f)) == pytest.approx((k.f2 / f) ** 2 * (k.f4 ** 2 / k.f3) / f, rel=1e-2)
    # octave slopes: +12 dB/octave at the bottom, -18 dB/octave at the top
    assert abs(wk_response(2e-3) / wk_response(1e-3)) == pytest.approx(4.0, rel=1e-2)
    assert abs(wk_response(2e4) / wk_response(1e4)) == pytest.approx(1 / 8, rel=1e-2)
    # decays monotonically away from the 4-10 Hz plateau
    lo = np.abs(wk_response(np.geomspace(1e-3, 0.8, 200)))
    hi = np.abs(wk_response(np.geomspace(12.5, 1e4, 200)))
    assert np.all(np.diff(lo) > 0) and np.all(np.diff(hi) < 0)


@pytest.mark.parametrize("weighting", ["k", "d"])
@pytest.mark.parametrize("fs", [50.0, 200.0, 1000.0, 5000.0])
def test_digital_filter_matches_analog_up_to_a_quarter_of_fs(fs, weighting):
    sos = weighting_filter(fs, weighting)
    f = np.geomspace(0.01, fs / 4, 2000)
    _, h = signal.sosfreqz(sos, worN=f, fs=fs)
    err_db = 20 * np.log10(np.abs(h) / np.abs(weighting_response(f, weighting)))
    assert np.max(np.abs(err_db)) < 0.1  # the module promises 0.09 dB; the issue asked 0.5 dB


def test_wk_filter_at_1khz_and_its_sections():
    sos = wk_filter(1000.0)
    assert sos.shape == (4, 6)
    assert np.array_equal(sos, weighting_filter(1000.0, "k"))
    poles = np.concatenate([np.roots(s[3:]) for s in sos])
    assert np.all(np.abs(poles) < 1)           # stable
    f = np.geomspace(0.05, 250.0, 1500)
    _, h = signal.sosfreqz(sos, worN=f, fs=1000.0)
    err_db = 20 * np.log10(np.abs(h) / np.abs(wk_response(f)))
    assert np.max(np.abs(err_db)) < 0.5 and np.max(np.abs(err_db[f <= 100])) < 0.03


@pytest.mark.parametrize("f", [0.5, 1.0, 2.0, 4.0, 6.3, 8.0, 16.0, 31.5, 63.0, 80.0])
def test_weighted_rms_of_a_sine(f):
    fs, amplitude = 1000.0, 1.7
    t = np.arange(0.0, 40.0, 1 / fs)
    a = amplitude * np.sin(2 * np.pi * f * t + 0.3)
    expected = amplitude / math.sqrt(2) * abs(wk_response(f))
    assert weighted_rms(a, fs, discard=10.0) == pytest.approx(expected, rel=1e-2)


def test_weighted_rms_horizontal_and_the_start_transient():
    fs = 500.0
    t = np.arange(0.0, 30.0, 1 / fs)
    a = np.sin(2 * np.pi * 1.0 * t)
    assert weighted_rms(a, fs, "d", discard=10.0) == pytest.approx(abs(weighting_response(1.0, "d")) / math.sqrt(2),
                                                                   rel=1e-2)
    # the series is filtered from rest: at 0.5 Hz the first seconds differ, discarding removes it
    a = np.sin(2 * np.pi * 0.5 * t)
    exact = abs(wk_response(0.5)) / math.sqrt(2)
    assert abs(weighted_rms(a, fs, discard=10.0) / exact - 1) < 3e-3
    aw = weighted_acceleration(a, fs)
    assert aw.shape == a.shape
    assert weighted_rms(a, fs, discard=10.0) == pytest.approx(np.sqrt(np.mean(aw[int(10 * fs):] ** 2)), rel=1e-12)
    assert abs(weighted_rms(a, fs) / exact - 1) > 3e-3


def test_weighted_rms_of_white_noise_obeys_parseval():
    fs, sigma = 400.0, 0.8
    a = np.random.default_rng(7).normal(0.0, sigma, size=int(200 * fs))
    band, _ = integrate.quad(lambda f: abs(wk_response(f)) ** 2, 0.0, fs / 2, limit=200, points=[0.4, 12.5, 100])
    expected = sigma * math.sqrt(2 / fs * band)
    assert weighted_rms(a, fs, discard=10.0) == pytest.approx(expected, rel=0.05)


@pytest.mark.parametrize("call, message", [
    (lambda: wk_filter(5.0), "fs = 5 Hz: must be >= 10 Hz"),
    (lambda: wk_filter(float("nan")), "fs = nan Hz: must be finite"),
    (lambda: weighting_filter(1000.0, "x"), "weighting = 'x': must be one of 'k', 'd'"),
    (lambda: weighting_response(1.0, "Wk"), "weighting = 'Wk': must be one of 'k', 'd'"),
    (lambda: wk_response([1.0, -2.0]), "frequencies must be finite and >= 0 Hz"),
    (lambda: weighted_rms(np.ones((3, 3)), 1000.0), "must be a 1-D series of at least 2 samples, got shape (3, 3)"),
    (lambda: weighted_rms([1.0, np.nan, 2.0], 1000.0), "acceleration: contains non-finite values"),
    (lambda: weighted_rms(np.ones(1000), 1000.0, discard=1.0), "discard = 1 s: must be shorter than the series"),
    (lambda: weighted_rms(np.ones(1000), 1000.0, discard=-1.0), "discard = -1 s: must be >= 0"),
])
def test_bad_inputs_say_what_is_wrong(call, message):
    with pytest.raises(InputError) as err:
        call()
    assert message in str(err.value)
