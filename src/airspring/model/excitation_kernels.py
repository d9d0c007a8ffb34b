"""The compiled excitations: a packed input's displacement and rate at a time (numba code).

Part of the compiled model (:mod:`airspring.model.assembly` imports these): the equations of
:mod:`airspring.signals.excitation` and :class:`airspring.signals.road.RoadExcitation`, packed by
:func:`pack_signal` and :func:`airspring.solvers.compiled_march.pack_input`.
"""

import math

import numpy as np
from numba import njit

_jit = njit(cache=True, error_model="numpy")


#: Kinds of a packed excitation X (:func:`airspring.solvers.compiled_march.pack_input`).
INPUT_CONSTANT, INPUT_RAMP, INPUT_SINE, INPUT_SPLINE = 0, 1, 2, 3
#: The frequency sweeps and the bump of :mod:`airspring.signals.excitation` (:func:`pack_signal`).
INPUT_STEPPED, INPUT_CHIRP, INPUT_RUNUPDOWN, INPUT_BUMP = 4, 5, 6, 7


def pack_signal(ex, uses_rate: bool = True):
    """A :class:`~airspring.signals.excitation.SteppedSine`, ``Chirp``, ``RunUpDown`` or ``Bump``
    (exact classes) packed for :func:`excitation`, or None for any other excitation. Layout after
    ``[kind, lo, hi, uses_rate]``: stepped ``[a, dwell, n, f_1..f_n, phase0_1..phase0_n]``;
    chirp ``[a, f0, f1, T, linear, phi]``; run-up-down ``[a, f_min, f_max, ramp, hold]``; bump
    ``[h, t0, L/V]``."""
    from airspring.signals.excitation import Bump, Chirp, RunUpDown, SteppedSine

    head = [-math.inf, math.inf, 1.0 if uses_rate else 0.0]
    if type(ex) is Bump:
        return np.array([INPUT_BUMP] + head + [float(ex.height), float(ex.time), float(ex.duration)])
    if type(ex) is SteppedSine:
        f = np.asarray(ex.frequencies, float)
        body = [float(ex.amplitude), float(ex.dwell), float(f.size), *f, *np.asarray(ex._phase0, float)[:f.size]]
        return np.array([INPUT_STEPPED] + head + body, float)
    if type(ex) is Chirp:
        return np.array([INPUT_CHIRP] + head + [float(ex.amplitude), float(ex.f0), float(ex.f1), float(ex.duration),
                                                1.0 if ex.method == "linear" else 0.0, float(np.deg2rad(-90))])
    if type(ex) is RunUpDown:
        return np.array([INPUT_RUNUPDOWN] + head + [float(ex.amplitude), float(ex.f_min), float(ex.f_max),
                                                    float(ex.ramp), float(ex.hold)])
    return None


@_jit
def _sweep(t, X):
    """The displacement [m] of a packed sweep (kinds 4-6) at t [s]: the equations of
    ``SteppedSine.__call__``, ``Chirp.__call__`` (scipy's ``chirp`` with ``phi = -90``, the
    frequency held at f1 after the sweep) and ``RunUpDown.__call__``."""
    kind = int(X[0])
    a = X[4]
    if kind == INPUT_STEPPED:
        dwell, nf = X[5], int(X[6])
        k = min(max(int(math.floor(t / dwell)), 0), nf - 1)
        f = X[7 + k]
        return a * math.sin(X[7 + nf + k] + 2 * math.pi * f * (t - k * dwell))
    if kind == INPUT_CHIRP:
        f0, f1, T, lin, phi = X[5], X[6], X[7], X[8] > 0.0, X[9]
        tc = min(max(t, 0.0), T)
        if lin:
            beta = (f1 - f0) / T
            ph = 2 * math.pi * (f0 * tc + 0.5 * beta * tc * tc)
            ph_T = 2 * math.pi * (f0 * T + 0.5 * (f1 - f0) * T)
        elif f0 == f1:
            ph = 2 * math.pi * f0 * tc
            ph_T = 2 * math.pi * f0 * T
        else:
            beta = T / math.log(f1 / f0)
            ph = 2 * math.pi * beta * f0 * ((f1 / f0) ** (tc / T) - 1.0)
            ph_T = 2 * math.pi * beta * f0 * ((f1 / f0) - 1.0)
        if t > T:
            return a * math.sin(ph_T + 2 * math.pi * f1 * (t - T))
        return a * math.cos(ph + phi)
    fmin, fmax, r, h = X[5], X[6], X[7], X[8]
    tt = max(t, 0.0)
    df = fmax - fmin
    t1 = min(tt, r)
    ph = fmin * t1 + 0.5 * df * t1**2 / r
    ph = ph + fmax * min(max(tt - r, 0.0), h)
    t3 = min(max(tt - r - h, 0.0), r)
    ph = ph + fmax * t3 - 0.5 * df * t3**2 / r
    ph = ph + fmin * max(tt - 2 * r - h, 0.0)
    return a * math.sin(2 * math.pi * ph)


@_jit
def _horner(X, o, i, d, deg):
    acc = 0.0
    base = o + i * (deg + 1)
    for j in range(deg + 1):
        acc = acc * d + X[base + j]
    return acc


@_jit
def excitation(t, X):
    """``(e [m], edot [m/s])`` of the packed excitation X at time t [s], clamped to the segment
    ``[X[1], X[2]]``; the rate is 0 when ``X[3] == 0`` (a model that does not use it).

    Layout ``[kind, lo, hi, uses_rate, ...]`` with, by kind (the equations of
    :mod:`airspring.signals.excitation` and :class:`airspring.signals.road.RoadExcitation`):

    * 0, constant: ``e = X[4]``, ``edot = 0``;
    * 1, ramped step (size s, start t0, rise r): ``e = s clip((t - t0)/r, 0, 1)``, ``edot = s/r``
      for ``t0 <= t < t0 + r``, else 0;
    * 2, sine (a, w = 2 pi f, phase): ``e = a sin(w t + phase)``, ``edot = a w cos(w t + phase)``;
    * 3, spline road (duration T, speed v, x0, h0, m intervals, degree k, then the m breaks, the
      m (k + 1) coefficients highest power first, the m k coefficients of the slope):
      ``e = h(x0 + v clip(t, 0, T)) - h0``, ``edot = v h'(x0 + v t)`` for ``0 <= t <= T``, else 0,
      h the piecewise polynomial on its interval (bisection, the end intervals extended);
    * 4-6, the sweeps (stepped sine, chirp, run-up-down): :func:`_sweep`, their rate a central
      difference (step ``1e-6 max(1, |t|)`` s, kept inside the segment) as ``Excitation.rate``;
    * 7, bump (height h, start t0, crossing time d = L/V): ``e = h/2 (1 - cos(2 pi u))``,
      ``edot = pi h / d sin(2 pi u)``, ``u = (t - t0)/d``, for ``0 <= u <= 1``, else 0.
    """
    tt = min(max(t, X[1]), X[2])
    kind = int(X[0])
    rate = X[3] > 0.0
    if kind == INPUT_BUMP:  # Bump: y = h/2 (1 - cos(2 pi u)), u = (t - t0) / (L/V) in [0, 1], else 0
        h, t0, d = X[4], X[5], X[6]
        u = (tt - t0) / d
        if not 0.0 <= u <= 1.0:
            return 0.0, 0.0
        ed = math.pi * h / d * math.sin(2 * math.pi * u) if rate else 0.0
        return 0.5 * h * (1.0 - math.cos(2 * math.pi * u)), ed
    if kind >= INPUT_STEPPED:  # a sweep; its rate as Excitation.rate: a central difference inside the segment
        e = _sweep(tt, X)
        if not rate:
            return e, 0.0
        h = 1e-6 * max(1.0, abs(tt))
        lo, hi = max(tt - h, X[1]), min(tt + h, X[2])
        return e, ((_sweep(hi, X) - _sweep(lo, X)) / (hi - lo) if hi > lo else 0.0)
    if kind == 0:
        return X[4], 0.0
    if kind == 1:
        s, t0, r = X[4], X[5], X[6]
        e = s * min(max((tt - t0) / r, 0.0), 1.0)
        return e, (s / r if rate and t0 <= tt < t0 + r else 0.0)
    if kind == 2:
        a, w, ph = X[4], X[5], X[6]
        e = a * math.sin(w * tt + ph)
        return e, (a * w * math.cos(w * tt + ph) if rate else 0.0)
    T, v, x0, h0 = X[4], X[5], X[6], X[7]
    m, k = int(X[8]), int(X[9])
    ob = 10
    oc = ob + m
    od = oc + m * (k + 1)
    x = x0 + v * min(max(tt, 0.0), T)
    lo, hi = 0, m  # the last break <= x: X[ob + lo] <= x < X[ob + hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if X[ob + mid] <= x:
            lo = mid
        else:
            hi = mid
    e = _horner(X, oc, lo, x - X[ob + lo], k) - h0
    if not rate or not 0.0 <= tt <= T:
        return e, 0.0
    return e, v * _horner(X, od, lo, x - X[ob + lo], k - 1)
