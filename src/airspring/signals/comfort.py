"""Ride comfort: the ISO 2631-1:1997 frequency weightings and the weighted r.m.s. acceleration.

ISO 2631-1 rates whole-body vibration by the r.m.s. of the frequency-weighted acceleration,
eq. (1) of the standard,

.. math:: a_w = \\left[\\frac{1}{T}\\int_0^T a_w^2(t)\\,dt\\right]^{1/2},

where :math:`a_w(t)` is the acceleration passed through a weighting filter: :math:`W_k` for vertical
(z) vibration of seated and standing persons, :math:`W_d` for horizontal (x, y) vibration.

The weightings (Annex A of ISO 2631-1; the same parameters in ISO 8041, Table of frequency
weighting parameters) are a cascade of four analog sections in :math:`s = j 2 \\pi f`:

- band-limiting high pass  :math:`H_h = s^2 / (s^2 + \\omega_1 s / Q_1 + \\omega_1^2)`,
- band-limiting low pass   :math:`H_l = \\omega_2^2 / (s^2 + \\omega_2 s / Q_2 + \\omega_2^2)`,
- acceleration-velocity transition
  :math:`H_t = (1 + s/\\omega_3) / (1 + s/(Q_4\\omega_4) + s^2/\\omega_4^2)`,
- upward step
  :math:`H_s = (s^2 + \\omega_5 s / Q_5 + \\omega_5^2) / (s^2 + \\omega_6 s / Q_6 + \\omega_6^2)`
  (gain :math:`(f_5/f_6)^2` at low frequency, 1 at high frequency),

:math:`W = K H_h H_l H_t H_s`, with :math:`\\omega_i = 2 \\pi f_i`. Parameters used (ISO 8041 Table,
as reproduced in the Larson Davis HVM200 Reference Manual, Table 3.1, "source: ISO 8041"):

======  =======  =========  =======  =======  =======  ====  =======  ====  =======  ====
weight  f1 [Hz]  Q1 = Q2    f2 [Hz]  f3 [Hz]  f4 [Hz]  Q4    f5 [Hz]  Q5    f6 [Hz]  Q6
======  =======  =========  =======  =======  =======  ====  =======  ====  =======  ====
Wk      0.4      1/sqrt(2)  100      12.5     12.5     0.63  2.37     0.91  3.35     0.91
Wd      0.4      1/sqrt(2)  100      2.0      2.0      0.63  --       --    --       --
Wb      0.4      1/sqrt(2)  100      16.0     16.0     0.55  2.5      0.9   4.0      0.95
======  =======  =========  =======  =======  =======  ====  =======  ====  =======  ====

(gain K = 1 for Wk and Wd, K = 1.024 for Wb). Wb is the vertical weighting of rail passengers
(ISO 2631-4:2001, EN 12299:2009; the parameters of ISO 8041): it reproduces
the design-goal factors of ISO 8041-1:2017 Annex B, Table B.1 (:data:`ISO8041_WB_TABLE`, 0.1 Hz
to 400 Hz) within 0.05 %, their four-figure rounding. With these values :func:`weighting_response` reproduces every entry of the
standard's Table 3 (:data:`ISO2631_WK_TABLE`, 0.1 Hz to 400 Hz) within 0.025 dB (0.28 % at most,
at 80 Hz), the size of the table's own rounding to three significant figures.

Digital filters (:func:`weighting_filter`) keep the analog poles exactly (:math:`z = e^{sT}`,
impulse invariance of the poles); sections whose zeros are all finite (high pass, upward step) map
their zeros the same way (matched z-transform), and sections with zeros at infinity (low pass,
a-v transition), where the bilinear transform fails near Nyquist, get the second-order numerator
whose magnitude best matches the analog one over :math:`(0, f_s/2)` in the least-squares sense,
with the DC gain exact, in the spirit of Vicanek (2016). For :math:`f_s` from 10 Hz to 100 kHz
the result is within 0.09 dB of the analog weighting up to :math:`f_s/4` and within 1.2 dB up to
:math:`0.45 f_s` (at :math:`f_s` = 1 kHz: 0.02 dB up to 100 Hz, 0.08 dB up to 250 Hz), where the
bilinear transform, even prewarped, is off by 6 dB at :math:`f_s/4`.

References
----------
ISO 2631-1:1997, Mechanical vibration and shock - Evaluation of human exposure to whole-body
vibration - Part 1: General requirements. Annex A (frequency weightings), Table 3.

ISO 8041:2005, Human response to vibration - Measuring instrumentation (weighting parameters);
ISO 8041-1:2017, Annex B (design-goal weighting factors).

ISO 2631-4:2001, Guidelines for the evaluation of the effects of vibration and rotational motion
on passenger and crew comfort in fixed-guideway transport systems (Wb).

EN 12299:2009, Railway applications - Ride comfort for passengers - Measurement and evaluation
(the mean comfort N_MV, :func:`mean_comfort`).

J. S. Bendat, A. G. Piersol, Random Data, 4th ed., Wiley 2010, sections 8.2 and 8.5 (the
chi-square distribution of a mean-square estimate, its effective bandwidth).

M. Vicanek, Matched Second Order Digital Filters, 2016.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .. import checks
from ..errors import InputError

__all__ = [
    "Weighting",
    "WEIGHTINGS",
    "ISO2631_WK_TABLE",
    "ISO2631_WD_TABLE",
    "weighting_response",
    "weighting_filter",
    "wk_response",
    "wk_filter",
    "weighted_acceleration",
    "weighted_rms",
    "ISO8041_WB_TABLE",
    "psd_weighted_rms",
    "gaussian_percentile_rms",
    "gaussian_vdv",
    "mean_comfort",
    "vdv",
    "window_percentile_rms",
]

#: Lowest sampling rate accepted by :func:`weighting_filter` [Hz]. Below it the weightings'
#: 4-8 Hz peak cannot be represented and the 100 Hz band-limit poles underflow to z = 0.
MIN_SAMPLING_RATE = 10.0


@dataclass(frozen=True)
class Weighting:
    """Parameters of one ISO 2631-1 / ISO 8041 frequency weighting (see the module docstring).

    Parameters
    ----------
    name : str
        ``"k"`` for Wk, ``"d"`` for Wd.
    f1, f2 : float
        Band-limiting high-pass and low-pass corner frequencies [Hz].
    q1, q2 : float
        Their quality factors [-].
    f3, f4 : float
        Acceleration-velocity transition frequencies [Hz]; ``math.inf`` for none.
    q4 : float
        Its quality factor [-].
    f5, f6 : float
        Upward-step frequencies [Hz]; ``math.inf`` for none.
    q5, q6 : float
        Their quality factors [-].
    gain : float
        Overall gain K [-].
    description : str
        What the weighting is for.
    """

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float = math.inf
    q5: float = 1.0
    f6: float = math.inf
    q6: float = 1.0
    q1: float = 1.0 / math.sqrt(2.0)
    q2: float = 1.0 / math.sqrt(2.0)
    gain: float = 1.0
    description: str = ""

    def sections(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """The analog sections as (numerator, denominator) polynomials in s, highest power first
        (coefficients in SI: s in [rad/s])."""
        w = {k: 2.0 * math.pi * getattr(self, k) for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
        w1, w2 = w["f1"], w["f2"]
        out = [
            (np.array([self.gain, 0.0, 0.0]), np.array([1.0, w1 / self.q1, w1 * w1])),   # high pass
            (np.array([w2 * w2]), np.array([1.0, w2 / self.q2, w2 * w2])),                # low pass
        ]
        if math.isfinite(self.f4):                                                        # a-v transition
            w3, w4 = w["f3"], w["f4"]
            num = np.array([w4 * w4 / w3, w4 * w4]) if math.isfinite(self.f3) else np.array([w4 * w4])
            out.append((num, np.array([1.0, w4 / self.q4, w4 * w4])))
        if math.isfinite(self.f5) and math.isfinite(self.f6):                             # upward step
            w5, w6 = w["f5"], w["f6"]
            out.append((np.array([1.0, w5 / self.q5, w5 * w5]), np.array([1.0, w6 / self.q6, w6 * w6])))
        return out


#: The weightings by name: ``"k"`` (Wk, vertical, seated/standing) and ``"d"`` (Wd, horizontal).
WEIGHTINGS: MappingProxyType = MappingProxyType({
    "k": Weighting("k", f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35, q6=0.91,
                   description="Wk: z-axis (vertical) whole-body vibration, seated or standing"),
    "d": Weighting("d", f1=0.4, f2=100.0, f3=2.0, f4=2.0, q4=0.63,
                   description="Wd: x- and y-axis (horizontal) whole-body vibration"),
    "b": Weighting("b", f1=0.4, f2=100.0, f3=16.0, f4=16.0, q4=0.55, f5=2.5, q5=0.9, f6=4.0, q6=0.95, gain=1.024,
                   description="Wb: z-axis (vertical) vibration of rail passengers (ISO 2631-4, EN 12299)"),
})

#: ISO 8041-1:2017 Annex B, Table B.1: the Wb design-goal weighting factor [-] per one-third-octave
#: band n at its exact centre 10^(n/10) Hz, as printed (four significant figures; transcribed in
#: public implementations of the standard).
ISO8041_WB_TABLE: tuple[tuple[int, float], ...] = (
    (-10, 0.02494), (-9, 0.03941), (-8, 0.06198), (-7, 0.09645), (-6, 0.1464), (-5, 0.2113), (-4, 0.28),
    (-3, 0.3347), (-2, 0.3666), (-1, 0.3808), (0, 0.3853), (1, 0.3864), (2, 0.3916), (3, 0.4168), (4, 0.496),
    (5, 0.6653), (6, 0.885), (7, 1.026), (8, 1.054), (9, 1.026), (10, 0.9745), (11, 0.9042), (12, 0.8144),
    (13, 0.7088), (14, 0.5973), (15, 0.4906), (16, 0.395), (17, 0.3118), (18, 0.2389), (19, 0.1734),
    (20, 0.1154), (21, 0.06929), (22, 0.03818), (23, 0.01999), (24, 0.0102), (25, 0.005154), (26, 0.002591),
)

#: ISO 2631-1:1997 Table 3: nominal one-third-octave band frequency [Hz] and the Wk weighting
#: factor x 1000 [-], as printed (three significant figures). Transcribed from two public
#: transcriptions that agree (0.1-400 Hz, and 0.5-80 Hz); the Annex A filter reproduces it.
ISO2631_WK_TABLE: tuple[tuple[float, float], ...] = (
    (0.1, 31.2), (0.125, 48.6), (0.16, 79.0), (0.2, 121.0), (0.25, 182.0), (0.315, 263.0),
    (0.4, 352.0), (0.5, 418.0), (0.63, 459.0), (0.8, 477.0), (1.0, 482.0), (1.25, 484.0),
    (1.6, 494.0), (2.0, 531.0), (2.5, 631.0), (3.15, 804.0), (4.0, 967.0), (5.0, 1039.0),
    (6.3, 1054.0), (8.0, 1036.0), (10.0, 988.0), (12.5, 902.0), (16.0, 768.0), (20.0, 636.0),
    (25.0, 513.0), (31.5, 405.0), (40.0, 314.0), (50.0, 246.0), (63.0, 186.0), (80.0, 132.0),
    (100.0, 88.7), (125.0, 54.0), (160.0, 28.5), (200.0, 15.2), (250.0, 7.90), (315.0, 3.98),
    (400.0, 1.95),
)

#: ISO 2631-1:1997 Table 3, Wd column, as printed (factor x 1000). The 10 Hz entry, 212, is off
#: the Annex A filter (201.7) by 5 % while every other entry agrees within the rounding; both
#: transcriptions found carry it, so it is kept as printed and taken for a misprint.
ISO2631_WD_TABLE: tuple[tuple[float, float], ...] = (
    (0.1, 62.4), (0.125, 97.3), (0.16, 158.0), (0.2, 243.0), (0.25, 365.0), (0.315, 530.0),
    (0.4, 713.0), (0.5, 853.0), (0.63, 944.0), (0.8, 992.0), (1.0, 1011.0), (1.25, 1008.0),
    (1.6, 968.0), (2.0, 890.0), (2.5, 776.0), (3.15, 642.0), (4.0, 512.0), (5.0, 409.0),
    (6.3, 323.0), (8.0, 253.0), (10.0, 212.0), (12.5, 161.0), (16.0, 125.0), (20.0, 100.0),
    (25.0, 80.0), (31.5, 63.2), (40.0, 49.4), (50.0, 38.8), (63.0, 29.5), (80.0, 21.1),
    (100.0, 14.1), (125.0, 8.63), (160.0, 4.55), (200.0, 2.43), (250.0, 1.26), (315.0, 0.64),
    (400.0, 0.31),
)


def _weighting(weighting) -> Weighting:
    if isinstance(weighting, Weighting):
        return weighting
    try:
        return WEIGHTINGS[weighting]
    except (KeyError, TypeError):
        raise InputError(f"weighting = {weighting!r}: must be one of "
                         + ", ".join(repr(k) for k in WEIGHTINGS)
                         + " (Wk vertical, Wd horizontal, Wb rail vertical)") from None


def weighting_response(f, weighting="k"):
    """Complex analog frequency weighting :math:`W(j 2 \\pi f)` of ISO 2631-1 Annex A.

    Parameters
    ----------
    f : array_like
        Frequency [Hz], >= 0.
    weighting : {"k", "d"} or Weighting
        Wk (vertical) or Wd (horizontal).

    Returns
    -------
    numpy.ndarray or complex
        The weighting [-] (complex; ``abs`` is the weighting factor of Table 3), shaped like ``f``.
    """
    w = _weighting(weighting)
    f = np.asarray(f, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise InputError("f: frequencies must be finite and >= 0 Hz")
    s = 2j * np.pi * f
    h = np.ones_like(s)
    for num, den in w.sections():
        h = h * np.polyval(num, s) / np.polyval(den, s)
    return h if h.ndim else complex(h)


def wk_response(f):
    """Complex analog Wk weighting :math:`W_k(j 2 \\pi f)` [-] at frequencies f [Hz]
    (:func:`weighting_response` with ``weighting="k"``)."""
    return weighting_response(f, "k")


def _matched_section(num, den, fs):
    """Matched z-transform of a section whose zeros are all finite: poles and zeros mapped by
    z = exp(s/fs), gain fitted on the log magnitude over (0, fs/4]."""
    zd = np.real(np.poly(np.exp(np.roots(num) / fs))) if len(num) > 1 else np.array([1.0])
    pd = np.real(np.poly(np.exp(np.roots(den) / fs)))
    fc = np.abs(np.roots(den)).min() / (2 * np.pi)
    f = np.geomspace(fc / 100.0, fs / 4.0, 200)
    s = 2j * np.pi * f
    z = np.exp(s / fs)
    ha = np.abs(np.polyval(num, s) / np.polyval(den, s))
    hd = np.abs(np.polyval(zd, z) / np.polyval(pd, z))
    gain = math.exp(float(np.mean(np.log(ha) - np.log(hd))))
    return gain * zd, pd


def _magnitude_matched_section(num, den, fs):
    """Section with zeros at infinity: poles by z = exp(s/fs); numerator b0 + b1/z + b2/z^2 whose
    |B|^2 = r0 + 2 r1 cos(theta) + 2 r2 cos(2 theta) fits |H_a|^2 |A_d|^2 in relative least squares
    over (0, pi], DC exact; B from the minimum-phase spectral factor of that polynomial."""
    pd = np.real(np.poly(np.exp(np.roots(den) / fs)))
    fc = np.abs(np.roots(den)).min() / (2 * np.pi)
    theta = np.geomspace(min(2 * np.pi * fc / 100.0 / fs, 1e-3), np.pi, 400)
    s = 1j * theta * fs
    z = np.exp(1j * theta)
    target = np.abs(np.polyval(num, s) / np.polyval(den, s)) ** 2 * np.abs(np.polyval(pd, z)) ** 2
    t0 = (num[-1] / den[-1]) ** 2 * np.polyval(pd, 1.0) ** 2          # DC: |H_a(0)|^2 |A_d(1)|^2
    # r0 = t0 - 2 r1 - 2 r2 keeps the DC gain exact; fit r1, r2. Above fs/4 the fit is given a
    # tenth of the weight: 0.09 dB up to fs/4 instead of 0.2 dB, 1.2 dB above instead of 0.6 dB.
    weight = np.where(theta <= np.pi / 2, 1.0, 0.1) / target
    design = np.stack([2 * np.cos(theta) - 2, 2 * np.cos(2 * theta) - 2], axis=1) * weight[:, None]
    (r1, r2), *_ = np.linalg.lstsq(design, (target - t0) * weight, rcond=None)
    r0 = t0 - 2 * r1 - 2 * r2
    roots = np.roots([r2, r1, r0, r1, r2])            # reciprocal pairs (z, 1/z)
    inner = roots[np.argsort(np.abs(roots))][:2]
    bd = np.real(np.poly(inner))
    bd *= math.sqrt(t0) / abs(np.polyval(bd, 1.0))
    return bd, pd


def weighting_filter(fs: float, weighting="k") -> np.ndarray:
    """Digital ISO 2631-1 weighting filter for sampling rate ``fs``, as second-order sections.

    Poles are mapped exactly (z = exp(s/fs)); the high pass and the upward step by the matched
    z-transform, the low pass and the a-v transition with magnitude-matched numerators (see the
    module docstring). Within 0.09 dB of :func:`weighting_response` up to fs/4 and 1.2 dB up to
    0.45 fs (for 10 Hz <= fs <= 100 kHz).

    Parameters
    ----------
    fs : float
        Sampling rate [Hz], >= 10 Hz.
    weighting : {"k", "d"} or Weighting

    Returns
    -------
    numpy.ndarray
        Second-order sections, shape (n_sections, 6), for :func:`scipy.signal.sosfilt`.
    """
    w = _weighting(weighting)
    fs = checks.finite("fs", fs, "frequency")
    if fs < MIN_SAMPLING_RATE:
        raise InputError(f"{checks.describe('fs', fs, 'frequency')}: must be >= {MIN_SAMPLING_RATE:g} Hz "
                         f"(the weighting spans {w.f1:g}-{w.f2:g} Hz)")
    sos = []
    for num, den in w.sections():
        if len(num) < len(den):
            b, a = _magnitude_matched_section(num, den, fs)
        else:
            b, a = _matched_section(num, den, fs)
        sos.append(np.concatenate([b, a]) / a[0])
    return np.vstack(sos)


def wk_filter(fs: float) -> np.ndarray:
    """Digital Wk filter for sampling rate ``fs`` [Hz] as second-order sections
    (:func:`weighting_filter` with ``weighting="k"``)."""
    return weighting_filter(fs, "k")


def _series(acceleration):
    a = np.asarray(acceleration, dtype=float)
    if a.ndim != 1 or a.size < 2:
        raise InputError(f"acceleration: must be a 1-D series of at least 2 samples, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError("acceleration: contains non-finite values")
    return a


def weighted_acceleration(acceleration, fs: float, weighting="k") -> np.ndarray:
    """Frequency-weighted acceleration :math:`a_w(t)` [m/s^2]: the series through
    :func:`weighting_filter`, starting from rest.

    Parameters
    ----------
    acceleration : array_like
        Acceleration samples [m/s^2], uniformly spaced, 1-D.
    fs : float
        Sampling rate [Hz], >= 10 Hz.
    weighting : {"k", "d"} or Weighting

    Returns
    -------
    numpy.ndarray
        Weighted acceleration [m/s^2], same length.
    """
    sos = weighting_filter(fs, weighting)
    from scipy.signal import sosfilt  # here: loading scipy.signal costs start-up

    return sosfilt(sos, _series(acceleration))


def weighted_rms(acceleration, fs: float, weighting="k", *, discard: float = 0.0) -> float:
    """Frequency-weighted r.m.s. acceleration :math:`a_w` of ISO 2631-1, eq. (1) [m/s^2].

    Parameters
    ----------
    acceleration : array_like
        Acceleration samples [m/s^2], uniformly spaced, 1-D.
    fs : float
        Sampling rate [Hz], >= 10 Hz.
    weighting : {"k", "d"} or Weighting
        Wk (vertical) or Wd (horizontal).
    discard : float
        Initial stretch left out of the mean [s], >= 0: the filter starts from rest and its
        0.4 Hz high pass settles in a few seconds (the envelope decays as exp(-1.78 t/s)).

    Returns
    -------
    float
        :math:`a_w` [m/s^2].
    """
    aw = weighted_acceleration(acceleration, fs, weighting)
    discard = checks.non_negative("discard", discard, "time")
    start = int(round(discard * fs))
    if start > aw.size - 2:
        raise InputError(f"{checks.describe('discard', discard, 'time')}: must be shorter than the series "
                         f"({aw.size} samples = {aw.size / fs:.6g} s at fs = {fs:g} Hz)")
    return float(np.sqrt(np.mean(aw[start:] ** 2)))


# --- from a power spectral density (linear models: the frequency domain) ----------------------

def psd_weighted_rms(f, psd, weighting="k") -> float:
    """The weighted r.m.s. a_w [m/s^2] of a stationary acceleration of one-sided PSD ``psd``
    [(m/s^2)^2/Hz] at frequencies f [Hz] (ascending): ``a_w^2 = int |W(f)|^2 G(f) df``
    (trapezoidal rule), the frequency-domain form of eq. (1) of ISO 2631-1."""
    f = np.asarray(f, float)
    g = np.asarray(psd, float) * np.abs(weighting_response(f, weighting)) ** 2
    return float(np.sqrt(max(np.trapezoid(g, f), 0.0)))


def gaussian_percentile_rms(f, psd, *, window: float = 5.0, percentile: float = 95.0) -> float:
    """The ``percentile`` of the r.m.s. values over windows of ``window`` [s] of a stationary
    Gaussian signal of one-sided PSD ``psd`` at frequencies f [Hz] (EN 12299's a_P95 over 5 s
    windows, from a spectrum).

    Assumption: the signal is Gaussian and stationary; a window's mean square is then a quadratic
    form whose distribution is taken as a scaled chi-square with the same mean and variance
    (Bendat and Piersol, Random Data, 8.2/8.5): mean ``m = int G df``, variance
    ``int G^2 df / T``, so ``nu = 2 T B_e`` degrees of freedom with the effective bandwidth
    ``B_e = (int G df)^2 / int G^2 df`` [Hz], and the percentile of the r.m.s. is
    ``sqrt(m chi2_nu^-1(q) / nu)``. Valid for ``B_e T`` well above 1 (as EN 12299's windows are
    for a car body's 1-2 Hz modes and above); it ignores the windows' overlap (none in EN 12299).
    """
    from scipy.special import chdtri  # the chi-square's inverse survival function (scipy.stats: 3 s to import)

    f = np.asarray(f, float)
    g = np.asarray(psd, float)
    m = float(np.trapezoid(g, f))
    if not m > 0:
        return 0.0
    be = m * m / float(np.trapezoid(g * g, f))
    nu = 2.0 * checks.positive("window", window, "time") * be
    return float(math.sqrt(m * chdtri(nu, 1.0 - percentile / 100.0) / nu))


def gaussian_vdv(rms: float, duration: float) -> float:
    """The vibration dose value [m/s^1.75] of ISO 2631-1 (eq. 7, ``(int a_w^4 dt)^(1/4)``) of a
    stationary Gaussian weighted acceleration of r.m.s. ``rms`` [m/s^2] over ``duration`` [s]:
    ``E[a^4] = 3 a_w^4``, so ``VDV = (3 T)^(1/4) a_w`` (crest factor of a Gaussian signal; a rough
    road's shocks raise it)."""
    return float((3.0 * checks.positive("duration", duration, "time")) ** 0.25 * rms)


def mean_comfort(ax_p95: float, ay_p95: float, az_p95: float) -> float:
    """EN 12299's mean comfort, standard method, ``N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2)``
    [-] of the 95th percentiles of the 5 s r.m.s. of the floor's accelerations [m/s^2]: x and y
    Wd-weighted, z Wb-weighted (EN 12299:2009, eq. 1; N_MV < 1 very comfortable, 1-2
    comfortable, 2-4 medium, 4-5 uncomfortable, > 5 very uncomfortable)."""
    return float(6.0 * math.sqrt(ax_p95 ** 2 + ay_p95 ** 2 + az_p95 ** 2))


# --- of a sampled run (the time domain) ------------------------------------------------------

def vdv(weighted, fs: float) -> float:
    """The vibration dose value [m/s^1.75] of a weighted acceleration sampled at ``fs`` [Hz]:
    ``VDV = (int a_w^4 dt)^(1/4)`` (ISO 2631-1, eq. 7; the rectangle rule over the samples)."""
    a = _series(weighted)
    fs = checks.positive("fs", fs, "frequency")
    return float((np.sum(a ** 4) / fs) ** 0.25)


def window_percentile_rms(weighted, fs: float, *, window: float = 5.0, percentile: float = 95.0) -> tuple:
    """``(percentile [m/s^2], windows)``: the ``percentile`` of the r.m.s. values of a weighted
    acceleration sampled at ``fs`` [Hz] over consecutive windows of ``window`` [s] (EN 12299:2009,
    the a_P95 of its standard method: 5 s windows, 95th percentile; a trailing part window is left
    out; :func:`numpy.percentile`, linear between the order statistics), and the number of windows."""
    a = _series(weighted)
    fs = checks.positive("fs", fs, "frequency")
    n = int(round(checks.positive("window", window, "time") * fs))
    m = a.size // n
    if m < 1:
        raise InputError(f"{checks.describe('window', window, 'time')}: longer than the series ({a.size / fs:.6g} s)")
    rms = np.sqrt(np.mean(a[:m * n].reshape(m, n) ** 2, axis=1))
    return float(np.percentile(rms, percentile)), m
