"""A linear vehicle (:class:`~airspring.model.vehicle_linear.VehicleLinear`) over an ISO 8608 road,
in the frequency domain: response PSDs and r.m.s. values, comfort at the seats.

The road: each track has ISO 8608's PSD at speed V, ``G(f) = G_d(f/V)/V``
(:meth:`airspring.signals.road.RoadExcitation.psd_time`, the generated band
``[n_min V, n_max V]``). Corner i, at x_i ahead of the centre of gravity, sees its track
``y_i(t) = h(V t + x_i)``: the rear wheels the front's profile a wheelbase later,
``Y_i = H_track e^{j w x_i / V}``. The left and right tracks are correlated by the isotropic
surface's coherence function rho(n) at the track width (:func:`airspring.signals.road.isotropic_coherence`;
``coherence = "none"``: rho = 0, ``"full"``: rho = 1, :func:`airspring.signals.tracks.track_coherence`,
the same correlation as the time-domain tracks of :func:`~airspring.signals.tracks.two_track_profile`).
The inputs' cross-spectral matrix is

    S_y,ij(f) = G(f) rho_ij(f/V) e^{j 2 pi f (x_i - x_j)/V}        (rho_ij = 1 on the same track)

and every output's PSD is ``G_o(f) = H(f) S_y(f) H(f)^H`` (its diagonal), H the vehicle's
transfer matrix from the roads (:meth:`VehicleLinear.frequency_response`); r.m.s. values are
``sqrt(int G_o df)`` (trapezoidal rule on a logarithmic grid of :data:`N_FREQUENCIES` points).

Comfort at each seat (ISO 2631-1): the Wk-weighted vertical and Wd-weighted horizontal r.m.s.
accelerations, ``a_w^2 = int |W|^2 G_o df`` (:func:`~airspring.signals.comfort.psd_weighted_rms`),
the vibration total value ``a_v = sqrt(a_wx^2 + a_wy^2 + a_wz^2)`` (comfort, seat surface: k = 1 on
every axis, ISO 2631-1 8.2.3), the VDV of a Gaussian signal over the exposure, and EN 12299's mean
comfort N_MV (Wb vertical, Wd horizontal) from the 95th percentiles of the 5 s r.m.s. values
of a Gaussian signal (:func:`~airspring.signals.comfort.gaussian_percentile_rms`). The horizontal
accelerations are what an accelerometer fixed to the body reads: the rotation's motion at the
seat's height and the tilt of gravity (``a_x = z theta'' - g theta``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..signals.comfort import gaussian_percentile_rms, gaussian_vdv, mean_comfort, psd_weighted_rms
from ..signals.road import N_MAX, N_MIN, road_psd
from ..signals.tracks import track_coherence

__all__ = ["input_spectrum", "vehicle_road", "VehicleRun", "N_FREQUENCIES"]

#: Points of the logarithmic frequency grid of a road run.
N_FREQUENCIES = 2000


def _road_psd(f, road_class: str, speed: float) -> np.ndarray:
    """``G_d(f/V)/V`` [m^2/Hz] (:meth:`RoadExcitation.psd_time` inside its band, where the grid lies)."""
    return np.asarray(road_psd(np.asarray(f, float) / speed, road_class), float) / speed


def input_spectrum(vehicle, f, road_class: str, speed: float, coherence: str = "isotropic") -> np.ndarray:
    """The roads' cross-spectral matrix ``S_y(f)`` [m^2/Hz] at the corners of ``vehicle`` (see
    the module docstring), complex (n_f, n_c, n_c), Hermitian per frequency; ``coherence`` of
    the left and right tracks: ``"isotropic"``, ``"none"`` or ``"full"``."""
    f = np.asarray(f, float).ravel()
    G = _road_psd(f, road_class, speed)
    corners = vehicle.corners
    x = np.array([c.x for c in corners])
    left = [c for c in corners if c.track == "left"]
    right = [c for c in corners if c.track == "right"]
    B = (np.mean([c.y for c in left]) - np.mean([c.y for c in right])) if left and right else 0.0
    rho = track_coherence(f / speed, B, coherence)
    same = np.array([[ci.track == cj.track for cj in corners] for ci in corners])
    R = np.where(same[None], 1.0, rho[:, None, None])
    phase = np.exp(2j * np.pi * f[:, None, None] * (x[None, :, None] - x[None, None, :]) / speed)
    return G[:, None, None] * R * phase


def vehicle_road(linear, road_class: str = "C", speed: float = 20.0, duration: float = 300.0, *,
                 n_frequencies: int = N_FREQUENCIES, coherence: str = "isotropic") -> "VehicleRun":
    """The linear vehicle ``linear`` over an ISO 8608 road of class ``road_class`` at ``speed``
    [m/s]: PSDs and r.m.s. values of every output, comfort at every seat; ``duration`` [s] is the
    exposure of the VDV; ``coherence`` of the tracks (:func:`input_spectrum`)."""
    from .. import checks

    speed = checks.positive("speed", speed, "velocity")
    duration = checks.positive("duration", duration, "time")
    if int(n_frequencies) < 50:
        raise InputError(f"n_frequencies = {n_frequencies!r}: must be >= 50")
    f = np.geomspace(N_MIN * speed, N_MAX * speed, int(n_frequencies))
    S = input_spectrum(linear.vehicle, f, road_class, speed, coherence)
    H = linear.frequency_response(f)
    psd = np.einsum("fpi,fij,fpj->fp", H, S, H.conj()).real
    psd = np.maximum(psd, 0.0)
    rms = np.sqrt(np.trapezoid(psd, f, axis=0))
    return VehicleRun(linear=linear, road_class=road_class.upper(), speed=speed, duration=duration, f=f,
                      psd=psd, rms=rms, coherence=coherence)


@dataclass
class VehicleRun:
    """A linear vehicle's road run in the frequency domain (:func:`vehicle_road`).

    Attributes
    ----------
    linear : VehicleLinear
    road_class : str
    speed, duration : float
        [m/s], [s] (the VDV's exposure).
    f : ndarray
        Frequencies [Hz].
    psd : ndarray (n_f, p)
        One-sided PSD of each output (:attr:`VehicleLinear.outputs`, their units squared per Hz).
    rms : ndarray (p,)
        R.m.s. of each output.
    coherence : str
        Of the left and right tracks: ``"isotropic"``, ``"none"`` or ``"full"``.
    """

    linear: object = field(repr=False)
    road_class: str
    speed: float
    duration: float
    f: np.ndarray = field(repr=False)
    psd: np.ndarray = field(repr=False)
    rms: np.ndarray = field(repr=False)
    coherence: str = "isotropic"

    def _psd(self, kind, where="body"):
        return self.psd[:, self.linear.output_index(kind, where)]

    def seats(self) -> dict:
        """Per seat: ``a_wz`` (Wk), ``a_wx``, ``a_wy`` (Wd) [m/s^2], ``a_v`` (k = 1) [m/s^2],
        ``vdv_z`` [m/s^1.75] (Wk, Gaussian, over the duration), ``a_zb`` (Wb) [m/s^2], ``n_mv``
        (EN 12299, Gaussian 5 s windows) [-]."""
        out = {}
        full = self.linear.vehicle.kind == "full_car"
        for seat in self.linear.vehicle.seats:
            gz, gx = self._psd("a_z", seat.name), self._psd("a_x", seat.name)
            gy = self._psd("a_y", seat.name) if full else np.zeros_like(gz)
            wz, wx, wy = psd_weighted_rms(self.f, gz, "k"), psd_weighted_rms(self.f, gx, "d"), psd_weighted_rms(self.f, gy, "d")
            from ..signals.comfort import weighting_response

            p95 = [gaussian_percentile_rms(self.f, g * np.abs(weighting_response(self.f, w)) ** 2)
                   for g, w in ((gx, "d"), (gy, "d"), (gz, "b"))]
            out[seat.name] = {"a_wz": wz, "a_wx": wx, "a_wy": wy, "a_v": math.sqrt(wx * wx + wy * wy + wz * wz),
                              "vdv_z": gaussian_vdv(wz, self.duration), "a_zb": psd_weighted_rms(self.f, gz, "b"),
                              "a_xp95": p95[0], "a_yp95": p95[1], "a_zp95": p95[2], "n_mv": mean_comfort(*p95)}
        return out

    def corners(self) -> dict:
        """Per corner: r.m.s. travel [m], r.m.s. dynamic tyre load [N] and over the static one
        ``(m_i + m_w) g`` [-], and for a Gaussian response the probability of reaching a stop
        (``spring.max_height``/``min_height``: :func:`airspring.design.tradeoff.stop_probability`;
        None without them)
        and of the tyre leaving the road (its dynamic load below minus the static one: what the
        linear model, whose tyre never lifts, cannot show otherwise) [-]."""
        from ..design.tradeoff import stop_probability

        out = {}
        for c in self.linear.vehicle.corners:
            s = c.suspension
            i, j = self.linear.output_index("travel", c.name), self.linear.output_index("tyre_force", c.name)
            static = (s.mass + s.wheel.mass) * s.load.gravity
            sp = s.spring
            up = None if sp.max_height is None else sp.max_height - sp.height
            down = None if sp.min_height is None else sp.height - sp.min_height
            ratio = float(self.rms[j]) / static
            out[c.name] = {"travel_rms": float(self.rms[i]), "tyre_load_rms": float(self.rms[j]),
                           "tyre_load_ratio": ratio,
                           "stop_probability": None if up is None and down is None  # no stroke limits given
                           else float(stop_probability(float(self.rms[i]), up, down)),
                           "lift_probability": float(stop_probability(ratio, None, 1.0))}
        return out

    def body(self) -> dict:
        """R.m.s. heave [m], pitch and roll [rad] of the body."""
        return {d: float(self.rms[self.linear.output_index(d)]) for d in self.linear.vehicle.dofs}

    def measures(self) -> tuple[dict, dict, dict]:
        """(body, seats, corners) by their glossary keys: ``heave_rms_m``, ``pitch_rms_deg``,
        ``roll_rms_deg``; per seat ``a_wz_wk_m_per_s2``... ``n_mv``; per corner ``travel_rms_m``,
        ``tyre_load_rms_n``, ``tyre_load_rms`` (over the static load)."""
        body = {("heave_rms_m" if k == "heave" else f"{k}_rms_deg"): (v if k == "heave" else math.degrees(v))
                for k, v in self.body().items()}
        seats = {n: {_SEAT_KEYS[k]: v for k, v in d.items()} for n, d in self.seats().items()}
        corners = {n: {_CORNER_KEYS[k]: v for k, v in d.items()} for n, d in self.corners().items()}
        return body, seats, corners

    def write_csv(self, folder) -> list:
        """``psd.csv`` (frequency and every output's PSD) and ``measures.csv`` (one row per seat and
        corner) in ``folder``, atomically each; returns the paths."""
        from ..io.results import write_table

        folder = Path(folder)
        cols = {"frequency_hz": self.f}
        for k, (kind, where) in enumerate(self.linear.outputs):
            cols[f"{kind}_{where}_psd"] = self.psd[:, k]
        write_table(folder / "psd.csv", cols)
        self.write_measures(folder / "measures.csv")
        return [folder / "psd.csv", folder / "measures.csv"]

    def write_measures(self, path) -> None:
        """One row per seat and per corner (``kind``, ``name``, then the glossary keys of
        :meth:`measures`; empty where a key is not the row's), atomically."""
        from ..io.results import write_table

        _, seats, corners = self.measures()
        rows = [("seat", n, d) for n, d in seats.items()] + [("corner", n, d) for n, d in corners.items()]
        cols = {"kind": np.array([r[0] for r in rows], dtype=object), "name": np.array([r[1] for r in rows], dtype=object)}
        for k in list(_SEAT_KEYS.values()) + list(_CORNER_KEYS.values()):
            cols[k] = np.array([math.nan if r[2].get(k) is None else r[2][k] for r in rows], float)
        write_table(path, cols)


_SEAT_KEYS = {"a_wz": "a_wz_wk_m_per_s2", "a_wx": "a_wx_wd_m_per_s2", "a_wy": "a_wy_wd_m_per_s2",
              "a_v": "a_v_m_per_s2", "vdv_z": "vdv_z_m_per_s1_75", "a_zb": "a_wz_wb_m_per_s2",
              "a_xp95": "a_xp95_wd_m_per_s2", "a_yp95": "a_yp95_wd_m_per_s2", "a_zp95": "a_zp95_wb_m_per_s2",
              "n_mv": "n_mv"}
_CORNER_KEYS = {"travel_rms": "travel_rms_m", "tyre_load_rms": "tyre_load_rms_n", "tyre_load_ratio": "tyre_load_rms",
                "stop_probability": "stop_probability", "lift_probability": "tyre_lift_probability"}
