"""Two parallel tracks of an ISO 8608 road, correlated as the tracks of an isotropic surface, and
the base excitations of a vehicle's wheels driving over them.

Each track is a profile of :func:`airspring.signals.road.road_profile` (harmonic superposition on
the same spatial-frequency grid ``n_k``, amplitudes ``a_k = sqrt(2 G_d(n_k) dn)``). Two
independent sets of phases give the complex amplitudes ``A_k = a_k e^{i phi_k}`` and
``B_k = a_k e^{i psi_k}``; the tracks are

.. math:: L_k = A_k, \\qquad R_k = \\rho(n_k)\\,A_k + \\sqrt{1 - \\rho(n_k)^2}\\;B_k,

so that, over the random phases, ``E|R_k|^2 = a_k^2`` (each track has the class's PSD) and
``E[L_k R_k^*] = rho(n_k) a_k^2``: the cross-spectral density is ``rho(n) G_d(n)``, real (zero
phase, as for an isotropic surface: its cross-correlation is even in the distance), and the
squared coherence is ``rho^2`` (what :func:`scipy.signal.coherence` estimates). ``rho`` is the
isotropic surface's coherence function at the track width B
(:func:`~airspring.signals.road.isotropic_coherence`, Dodds and Robson 1973), the function the
linear vehicle's road run uses (:mod:`airspring.analysis.vehicle_road`); ``coherence = "none"``
gives rho = 0 (independent tracks) and ``"full"`` rho = 1 (identical tracks).

The left track is exactly ``road_profile(road_class, length, seed=seed, ...)``: its phases are the
first draws of ``numpy.random.default_rng(seed)``, the right track's extra phases the next ones.
The left track keeps road_profile's fixed amplitudes; the right one's amplitudes are random
(a sum of two phasors) with the same mean square, so each realisation of the right track is a
Gaussian-like one of the same PSD.

The wheels of one track drive over the same profile: the rear one ``wheelbase`` behind the
front one, i.e. its input is the front's delayed by ``wheelbase / v``
(:class:`~airspring.signals.road.RoadExcitation` with ``offset``; :func:`corner_roads`).

References
----------
C. J. Dodds, J. D. Robson, The description of road surface roughness, J. Sound Vib. 31 (1973)
175-183. ISO 8608:2016.
"""

from __future__ import annotations

import numpy as np

from .. import checks
from ..errors import InputError
from .road import N_MAX, N_MIN, WAVINESS, RoadExcitation, RoadHarmonics, RoadProfile, isotropic_coherence

__all__ = ["COHERENCES", "track_coherence", "two_track_profile", "corner_roads"]

#: How the left and right tracks are correlated: the isotropic surface's coherence at the track
#: width, none (independent tracks) or full (identical tracks).
COHERENCES = ("isotropic", "none", "full")


def _coherence_kind(coherence) -> str:
    if coherence not in COHERENCES:
        raise InputError(f"coherence = {coherence!r}: must be one of {', '.join(map(repr, COHERENCES))} "
                         "(isotropic: the ISO 8608 surface's left/right coherence at the track width)")
    return coherence


def track_coherence(n, track_width: float, coherence: str = "isotropic", waviness: float = WAVINESS):
    """The real cross-spectral density of the left and right tracks over a track's PSD, rho(n) [-]:
    :func:`~airspring.signals.road.isotropic_coherence` at ``track_width`` B [m] for
    ``"isotropic"``, 0 for ``"none"``, 1 for ``"full"`` (the squared coherence is rho^2).

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m], >= 0.
    track_width : float
        Distance between the tracks [m], >= 0.
    coherence : {"isotropic", "none", "full"}
    waviness : float
        w [-] of the isotropic surface, > 0 (2, ISO 8608's fit).

    Returns
    -------
    numpy.ndarray or float
        rho, shaped like ``n``.
    """
    kind = _coherence_kind(coherence)
    rho = isotropic_coherence(n, track_width, waviness)  # also checks n, track_width and waviness
    if kind != "isotropic":
        rho = np.full_like(np.asarray(rho, float), 0.0 if kind == "none" else 1.0)
        rho = rho if rho.ndim else float(rho)
    return rho


def two_track_profile(road_class: str, length: float, track_width: float, *, dx: float = 0.05, seed: int = 0,
                      waviness: float = WAVINESS, coherence: str = "isotropic", n_min: float = N_MIN,
                      n_max: float = N_MAX) -> tuple[RoadProfile, RoadProfile]:
    """The left and right tracks of an ISO 8608 road, ``track_width`` apart (module docstring).

    Parameters
    ----------
    road_class : str
        ``"A"`` to ``"H"`` (case-insensitive); both tracks have its PSD.
    length : float
        Length of road [m], > 0 (samples from 0 to at least ``length``, as :func:`road_profile`).
    track_width : float
        Distance between the tracks B [m], >= 0 (0: identical tracks).
    dx : float
        Sample spacing [m], < 1/(2 n_max).
    seed : int
        Seed of :func:`numpy.random.default_rng` for the phases, >= 0; the left track is
        ``road_profile(road_class, length, dx=dx, seed=seed, n_min=n_min, n_max=n_max)``.
    waviness : float
        w [-] of the isotropic surface's coherence (:func:`isotropic_coherence`), > 0; 2 is
        the surface whose tracks have ISO 8608's PSD (the tracks' PSD is ISO 8608's, w = 2,
        whatever this is).
    coherence : {"isotropic", "none", "full"}
        The left/right correlation (:func:`track_coherence`).
    n_min, n_max : float
        Spatial frequency band [cycles/m], 0 < n_min < n_max.

    Returns
    -------
    (RoadProfile, RoadProfile)
        The left and right tracks, on the same x grid, with the class, seed and band.
    """
    lines = RoadHarmonics(road_class, length, dx=dx, n_min=n_min, n_max=n_max)
    track_width = checks.non_negative("track_width", track_width, "length")
    rho = np.asarray(track_coherence(lines.n, track_width, coherence, waviness), float)
    a, b = lines.coefficients(seed, 2)  # a: road_profile's
    seed, letter = int(seed), lines.letter
    where = f"B = {track_width:g} m, {coherence} coherence"
    left = lines.profile(a, seed=seed, source=f"ISO 8608 class {letter}, seed {seed}, left track")
    right = lines.profile(rho * a + np.sqrt(np.clip(1.0 - rho * rho, 0.0, 1.0)) * b, seed=seed,
                          source=f"ISO 8608 class {letter}, seed {seed}, right track ({where})")
    return left, right


def corner_roads(vehicle, road_class: str, speed: float, duration: float, *, seed: int = 0, dx: float = 0.05,
                 coherence: str = "isotropic", interpolation: str = "quintic") -> dict:
    """The base excitation of each corner of a half or full car
    (:class:`~airspring.model.vehicle_linear.Vehicle`) driving at ``speed`` [m/s] for
    ``duration`` [s] over the two tracks of :func:`two_track_profile` (one track, the left one,
    for a half car's ``"centre"`` corners).

    Corner i, at ``x_i`` ahead of the centre of gravity, drives over its track from
    ``offset = x_i - min_j x_j``: the rear wheels see the front's profile ``wheelbase / speed``
    later, as the linear road run's ``y_i(t) = h(V t + x_i)`` (:mod:`airspring.analysis.vehicle_road`).
    The track width is the mean left corners' y minus the mean right corners' y.

    Returns
    -------
    dict
        Corner name -> :class:`~airspring.signals.road.RoadExcitation` (each with y(0) = 0).
    """
    speed = checks.positive("speed", speed, "velocity")
    duration = checks.positive("duration", duration, "time")
    corners = vehicle.corners
    x = np.array([c.x for c in corners], float)
    left = [c.y for c in corners if c.track == "left"]
    right = [c.y for c in corners if c.track == "right"]
    width = float(np.mean(left) - np.mean(right)) if left and right else 0.0
    span = float(x.max() - x.min())
    length = span + speed * duration
    tracks = dict(zip(("left", "right"), two_track_profile(road_class, length, max(width, 0.0), dx=dx, seed=seed,
                                                           coherence=coherence)))
    tracks["centre"] = tracks["left"]
    out = {}
    for c, xi in zip(corners, x):
        if c.track not in tracks:
            raise InputError(f"corner {c.name}: track = {c.track!r}: must be one of left, right, centre")
        out[c.name] = RoadExcitation(None, speed, duration, measured=tracks[c.track], offset=float(xi - x.min()),
                                     interpolation=interpolation)
    return out
