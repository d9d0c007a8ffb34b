"""The record kinds the main fit tests do not read: Carding loops, transmissibility time series
(stepped sine, per-dwell harmonic fit) and swept series (H1), each against airspring's own
models, and a fit from a transmissibility series."""

import subprocess
import sys

import numpy as np
import pytest

import airspring as air
from airspring.fit import fit
from airspring.fit.records import read_record


def test_carding_csv_is_a_stiffness_record(tmp_path):
    """``airspring carding --csv`` (1 Hz, 5 mm, one period) read as a ``carding`` record gives the
    dynamic stiffness of harmonic balance at 1 Hz and 5 mm (first harmonics of the loop)."""
    out = tmp_path / "loop.csv"
    subprocess.run([sys.executable, "-m", "airspring", "carding", "nieto2008-rig", "--pipe", "cr1e-6",
                    "--csv", str(out)], check=True, capture_output=True)
    (rec,) = read_record("carding", str(out))
    assert rec.kind == "stiffness" and rec.pipe == "cr1e-6"
    assert rec.frequency.tolist() == [1.0] and rec.amplitude == pytest.approx(5e-3, rel=1e-3)
    s = air.load_config("nieto2008-rig").with_pipe("cr1e-6")
    k = air.dynamic_stiffness(s, [1.0], amplitude=5e-3, show_progress=False).response[0, 0]
    assert abs(rec.response[0] / k - 1) < 1e-5


def _linear_T(s, f):
    return air.LinearModel.from_suspension(s).transmissibility(np.asarray(f))


def test_transmissibility_series_stepped_sine(tmp_path):
    """A stepped sine of the mass rig (base and mass displacements, a frequency column): the
    per-dwell harmonic fit returns X/Y exactly (1e-10), and a fit of the reservoir's volume from
    it recovers the truth to 1e-6."""
    s = air.load_config("nieto2008").with_pipe("cr1e-6")
    f = np.array([0.8, 1.5, 2.5, 3.5, 5.0])
    T = _linear_T(s, f)
    a = 1e-3
    lines = ["frequency [Hz],time [s],base [mm],mass [mm]"]
    t0 = 0.0
    for fj, Tj in zip(f, T):  # the dwells one after the other: 4 periods, 100 samples a period
        t = t0 + np.arange(400) / (100 * fj)
        w = 2 * np.pi * fj
        y, x = a * np.cos(w * t), a * abs(Tj) * np.cos(w * t + np.angle(Tj))
        lines += [f"{float(fj)!r},{float(tk)!r},{float(yk) * 1e3!r},{float(xk) * 1e3!r}" for tk, yk, xk in zip(t, y, x)]
        t0 = float(t[-1]) + 1 / (100 * fj)
    path = tmp_path / "series.csv"
    path.write_text("\n".join(lines) + "\n")
    (rec,) = read_record("transmissibility-series", str(path))
    assert rec.kind == "transmissibility"
    np.testing.assert_allclose(rec.frequency, f)
    assert np.max(np.abs(rec.response / T - 1)) < 1e-10
    truth = s.reservoir.volume
    res = fit(s.with_parameter("reservoir.volume", 1.6 * truth), [rec], ["reservoir.volume"])
    assert abs(res.values["reservoir.volume"] / truth - 1) < 1e-6


def test_swept_series_h1():
    """A swept series (broadband base motion, no frequency column) goes through the H1 estimate:
    X/Y within 3 % of the linear model between 1 and 6 Hz (a Welch estimate: leakage and
    variance, not an exact value)."""
    from airspring.fit.records import h1_estimate

    s = air.load_config("nieto2008").with_pipe("cr1e-6")
    rng = np.random.default_rng(3)
    fs, n = 100.0, 2**16
    y = rng.normal(size=n) * 1e-3
    Y = np.fft.rfft(y)
    fr = np.fft.rfftfreq(n, 1 / fs)
    H = np.ones_like(Y)
    H[1:] = _linear_T(s, fr[1:])
    x = np.fft.irfft(Y * H, n)  # the linear response (circular: a long record, periodic)
    t = np.arange(n) / fs
    F, U, Yh = h1_estimate(t, y, x)
    band = (F > 1.0) & (F < 6.0)
    assert band.sum() > 10
    err = np.abs(Yh[band] / U[band] / _linear_T(s, F[band]) - 1)
    assert np.max(err) < 0.03
