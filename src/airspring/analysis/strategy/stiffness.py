"""Stiffness switching: the fixed-point reasoning of the strategy extended to a network's valve states.

Each valve state of a network (a three-chamber spring: none, the small, the large or both volumes
joined to the spring, :func:`airspring.solvers.switching.network_positions`) is a linear suspension
of its own stiffness ``k_i`` (``K = K_AS + n P A kappa / V_open``, eq. 29 with the open volume) and
transmissibility ``T_i(f) = X/Y`` (:func:`airspring.model.linearize.linearize` of that state on the
mass rig). Where the pipes' curves of the paper all cross at one transition point (eqs. 39, 40),
two stiffness states' curves cross at a frequency ``f_x`` between their resonances: for two
undamped single-dof springs ``|T_i| = 1 / |1 - (f/f_i)^2|`` and

    f_x^2 = 2 f_1^2 f_2^2 / (f_1^2 + f_2^2)                                    [Hz^2]

(``(f/f_1)^2 - 1 = 1 - (f/f_2)^2``, f_1 < f_x < f_2). Below ``f_x`` the stiffer state transmits
less, above it the softer one: a valve that follows the lower envelope of all the states' ``|T_i|``
(:func:`lower_envelope`) is the rule, the crossings (:func:`crossing_frequencies`, computed from the
linear models numerically, for damped states too) are where it switches. On broadband input the
rule compares, as the paper's PSD rule, the energy each state would transmit
(:class:`~airspring.control.controllers.EnvelopePSDRule`).
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import InputError

__all__ = ["valve_state_systems", "crossing_frequencies", "lower_envelope", "envelope_breaks", "undulating_road"]


def valve_state_systems(suspension, positions, rig: str = "mass") -> dict:
    """The linear system of each valve position ``{name: {connection: open factor}}`` (the
    network with those valves' open factors, :meth:`~airspring.model.network.Network.with_valve`),
    by name: ``{name: LinearSystem}``."""
    from ...model.linearize import linearize

    out = {}
    for name, factors in dict(positions).items():
        net = suspension.network
        for conn, o in dict(factors).items():
            net = net.with_valve(conn, float(o))
        out[str(name)] = linearize(suspension.replace(network=net), rig)
    return out


def _magnitudes(transmissibility: dict, f: np.ndarray) -> dict:
    """``{name: |T(f)|}`` of callables or linear systems (their ``frequency_response``)."""
    out = {}
    for name, T in transmissibility.items():
        h = T.frequency_response(f) if hasattr(T, "frequency_response") else T(f)
        out[name] = np.abs(np.asarray(h, complex).reshape(-1))
    return out


def crossing_frequencies(transmissibility: dict, band=(0.1, 20.0), points: int = 4000) -> list:
    """Where each pair of states' ``|T|`` curves cross in ``band`` [Hz].

    Parameters
    ----------
    transmissibility : dict
        ``{name: T}``, T a linear system (:meth:`frequency_response`) or a callable ``f -> T(f)``.
    band : (float, float)
        [Hz], 0 < f_min < f_max.
    points : int
        Log-spaced grid points of the search; each sign change of ``ln|T_a| - ln|T_b|`` is refined
        by bisection (:func:`scipy.optimize.brentq`, relative 1e-12).

    Returns
    -------
    list of (str, str, float)
        ``(a, b, f_x)`` for every crossing of every pair (a before b in ``transmissibility``),
        in increasing f_x.
    """
    from scipy.optimize import brentq

    lo, hi = (float(b) for b in band)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise InputError(f"band = ({lo:g} Hz, {hi:g} Hz): must satisfy 0 < f_min < f_max")
    if len(transmissibility) < 2:
        raise InputError(f"crossing frequencies need at least two states, got {len(transmissibility)}")
    f = np.geomspace(lo, hi, int(points))
    mag = _magnitudes(transmissibility, f)
    names = list(transmissibility)
    out = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = np.log(mag[a]) - np.log(mag[b])

            def diff(x, a=a, b=b):
                m = _magnitudes({a: transmissibility[a], b: transmissibility[b]}, np.array([x]))
                return float(np.log(m[a][0]) - np.log(m[b][0]))

            for j in np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0]:
                out.append((a, b, float(brentq(diff, f[j], f[j + 1], xtol=1e-14, rtol=1e-12))))
    return sorted(out, key=lambda c: c[2])


def lower_envelope(f, transmissibility: dict) -> tuple[np.ndarray, np.ndarray]:
    """The lower envelope of the states' ``|T(f)|`` at frequencies f [Hz]: ``(names, |T|)``, the
    state transmitting least at each frequency and its ``|T|`` (what the switching rule follows)."""
    f = np.atleast_1d(np.asarray(f, float))
    mag = _magnitudes(transmissibility, f)
    names = list(transmissibility)
    stack = np.vstack([mag[n] for n in names])
    best = np.argmin(stack, axis=0)
    return np.array(names, dtype=object)[best], stack[best, np.arange(f.size)]


def envelope_breaks(transmissibility: dict, band=(0.01, 100.0), points: int = 4000) -> list:
    """Where the lower envelope of the states' ``|T|`` (:func:`lower_envelope`) changes state in
    ``band`` [Hz]: ``[(f_b, left, right)]``, increasing f_b, ``left`` the least-transmitting state
    below f_b and ``right`` above (up to the next break). Each break is a crossing of the two
    states' curves (:func:`crossing_frequencies`), found on a ``points`` log grid and refined by
    bisection (relative 1e-12); an empty list when one state is least over the whole band."""
    from scipy.optimize import brentq

    lo, hi = (float(b) for b in band)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise InputError(f"band = ({lo:g} Hz, {hi:g} Hz): must satisfy 0 < f_min < f_max")
    f = np.geomspace(lo, hi, int(points))
    names, _ = lower_envelope(f, transmissibility)
    out = []
    for j in np.nonzero(names[1:] != names[:-1])[0]:
        a, b = str(names[j]), str(names[j + 1])

        def diff(x, a=a, b=b):
            m = _magnitudes({a: transmissibility[a], b: transmissibility[b]}, np.array([x]))
            return float(np.log(m[a][0]) - np.log(m[b][0]))

        fb = float(brentq(diff, f[j], f[j + 1], xtol=1e-14, rtol=1e-12)) if diff(f[j]) * diff(f[j + 1]) < 0 \
            else float(np.sqrt(f[j] * f[j + 1]))
        out.append((fb, a, b))
    return out


def undulating_road(speed: float, duration: float, *, wavelength: float = 20.0, amplitude: float = 0.01,
                    smooth_class: str = "A", rough_class: str = "C", seed: int = 0, dx: float = 0.05,
                    interpolation: str = "cubic"):
    """A road of two sections (a non-stationary road, :class:`~airspring.signals.road.RoadExcitation`
    over a :class:`~airspring.signals.road.RoadProfile`): the first half a smooth road (ISO 8608
    ``smooth_class``) with a long-wave undulation ``amplitude sin(2 pi x / wavelength)`` [m] (a
    motorway's swell; at ``speed`` its frequency is ``speed / wavelength`` Hz), the second half a
    rough road (``rough_class``), both from the same seed. On an ISO 8608 road alone every valve
    state's ranking is the same whatever the class and speed (their PSDs differ by a factor), so
    only a road whose content changes lets any switching beat the best fixed state. Between the
    samples the road is ``interpolation``'s (default the C2 cubic spline: no kink per sample for the
    solver to restart at)."""
    from ... import checks
    from ...signals.road import RoadExcitation, RoadProfile, road_profile

    speed = checks.positive("speed", speed, "velocity")
    duration = checks.positive("duration", duration, "time")
    wavelength = checks.positive("wavelength", wavelength, "length")
    amplitude = checks.positive("amplitude", amplitude, "length")
    length = speed * duration
    smooth = road_profile(smooth_class, length, dx=dx, seed=seed)
    rough = road_profile(rough_class, length, dx=dx, seed=seed + 1)
    x = smooth.x
    half = x <= length / 2
    swell = amplitude * np.sin(2 * np.pi * x / wavelength)
    h = np.where(half, smooth.height + swell, np.interp(x, rough.x, rough.height))
    # continuous at the joint: the rough section starts where the smooth one ends
    j = int(np.nonzero(half)[0][-1])
    h[j + 1:] += h[j] - h[j + 1] if j + 1 < h.size else 0.0
    prof = RoadProfile(x, h, source=f"two sections: class {smooth_class} with a {wavelength:g} m swell of "
                                    f"{amplitude * 1e3:g} mm, then class {rough_class}")
    return RoadExcitation(None, speed, duration, measured=prof, interpolation=interpolation)
