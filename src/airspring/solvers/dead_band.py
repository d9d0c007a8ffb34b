"""Whether a periodic steady state stays inside the levelling valve's dead band.

The periodic-steady-state engines (harmonic balance, and the time marching they fall back to)
leave the levelling valve out (:mod:`airspring.model.levelling_valve`): that is the valve closed, which
is exact while the sensed height stays inside the dead band, where both valves are exactly shut.
A periodic solution whose sensed height leaves the dead band would open a valve at some instant
of every period; the closed-valve solution is then not the suspension's, and is declined (never
returned as a result).

The sensed height of a periodic height error ``e_h(t) = z(t) - z0`` is itself periodic: the
sensor is ``n`` equal first-order lags of time constant ``tau = delay / n`` (n = 1 for
``delay_kind = "lag"``, :data:`~airspring.model.levelling_valve.DEAD_TIME_STAGES` for ``"dead_time"``),
so its k-th harmonic is ``h_k = e_k / (1 + j k w tau)^n`` (source: the sensor's equation,
``dh/dt = (e_h - h) / tau`` per stage, :mod:`airspring.model.levelling_valve`). The valve stays shut iff
``max_t |h(t)| <= dead_band``; the maximum is taken on the samples trigonometrically interpolated
to :data:`OVERSAMPLE` times as many points.
"""

from __future__ import annotations

import numpy as np

from ..model.levelling_valve import DEAD_TIME_STAGES
from .collocation import trig_interpolate

__all__ = ["OVERSAMPLE", "sensed_height", "dead_band_excursion", "dead_band_reason"]

#: Interpolation factor of the period's samples before the maximum of the sensed height is taken.
OVERSAMPLE = 4


def sensed_height(levelling, z, z0: float, frequency: float) -> np.ndarray:
    """The sensed height error h [m] over one period, from the height z [m] sampled at ``t_k = k T
    / N`` (last axis; N points, endpoint excluded), ride height ``z0`` [m], frequency [Hz];
    returned at :data:`OVERSAMPLE` N points of the period."""
    e = np.asarray(z, float) - z0
    N = e.shape[-1]
    stages = 1 if levelling.delay_kind == "lag" else DEAD_TIME_STAGES
    tau = levelling.delay / stages
    c = np.fft.rfft(e, axis=-1)
    k = np.arange(c.shape[-1])
    c = c / (1.0 + 1j * k * (2 * np.pi * frequency) * tau) ** stages
    h = np.fft.irfft(c, n=N, axis=-1)
    return trig_interpolate(h, OVERSAMPLE * N)


def dead_band_excursion(suspension, z, frequency: float) -> float:
    """``max_t |h(t)| - dead_band`` [m] of ``suspension``'s levelling valve over the period of
    heights ``z`` (:func:`sensed_height`): > 0 where the valve would open; -inf without a valve
    (and NaN where z is not finite)."""
    lv = suspension.levelling
    if lv is None:
        return -np.inf
    z = np.asarray(z, float)
    if not np.all(np.isfinite(z)):
        return np.nan
    h = sensed_height(lv, z, suspension.spring.height, frequency)
    return float(np.max(np.abs(h)) - lv.dead_band)


def dead_band_reason(suspension, z, frequency: float, amplitude: float) -> str | None:
    """Why the periodic solution with heights ``z`` cannot be returned (the levelling valve would
    open, :func:`dead_band_excursion` > 0), or None (no valve, or it stays shut)."""
    ex = dead_band_excursion(suspension, z, frequency)
    if not ex > 0:
        return None
    lv = suspension.levelling
    return (f"the levelling valve would open: its sensed height reaches {(ex + lv.dead_band) * 1e3:.4g} mm from the "
            f"ride height, beyond its dead band of {lv.dead_band * 1e3:.4g} mm, at amplitude {amplitude * 1e3:.4g} mm "
            f"and {frequency:.4g} Hz; the periodic steady state is computed with the valve shut, exact only inside "
            "the dead band: reduce the amplitude, or study the valve with `airspring level`")
