"""The nonlinear vehicle's road run as a result (:class:`VehicleMarch`, from
:func:`airspring.analysis.vehicle_march.vehicle_march`): its time series and their measures.

Time series, at the run's samples: the body's heave [m], pitch and roll [rad]; at each seat the
vertical acceleration ``a_z = d2z/dt2 - x d2theta/dt2 + y d2phi/dt2`` and the horizontal specific force
a body-fixed accelerometer at the seat's height z reads, ``a_x = z d2theta/dt2 - g theta``,
``a_y = -z d2phi/dt2 + g phi`` [m/s^2] (the linear vehicle's outputs,
:mod:`airspring.model.vehicle_linear`: the body's rotations stay small); at each corner the travel
``d_k = z_k - z0_k`` [m], the dynamic tyre load ``F_t - F_t0`` [N], whether the tyre touches the road and
whether the spring is on a stop (its height outside ``[spring.min_height, spring.max_height]``, where
the stops act); the air mass of each corner group (its invariants); per levelling valve (an axle's,
:mod:`airspring.model.axle_levelling`, or a corner's own) its air in and out [kg] (its counters) and
its group's air [kg], so the balance ``air(t) - air(0) = air_in - air_out`` is read off the result.

Measures, from ``discard`` on: r.m.s. heave, pitch, roll; at each seat ISO 2631-1's Wk vertical and Wd
horizontal weighted r.m.s. (:func:`~airspring.signals.comfort.weighted_rms`), the vibration total value
(k = 1), the VDV (Wk, of the samples: :func:`~airspring.signals.comfort.vdv`), and EN 12299's Wb
vertical r.m.s., the 95th percentiles of the 5 s r.m.s. (Wd x and y, Wb z:
:func:`~airspring.signals.comfort.window_percentile_rms`) and the mean comfort ``N_MV``
(:func:`~airspring.signals.comfort.mean_comfort`; EN 12299 asks for 5 minutes, 60 windows: a shorter
run gives fewer, and says how many); per corner the r.m.s. travel and dynamic tyre load (and over
the static ``(m + m_w) g``), the fractions of time with the tyre off the road and on a stop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["VehicleMarch"]

_SEAT_KEYS = ("a_wz_wk_m_per_s2", "a_wx_wd_m_per_s2", "a_wy_wd_m_per_s2", "a_v_m_per_s2", "vdv_z_m_per_s1_75",
              "a_wz_wb_m_per_s2", "a_xp95_wd_m_per_s2", "a_yp95_wd_m_per_s2", "a_zp95_wb_m_per_s2", "n_mv")
_CORNER_KEYS = ("travel_rms_m", "tyre_load_rms_n", "tyre_load_rms", "tyre_lift_fraction", "lift_time_s",
                "first_lift_s", "stop_contact_fraction")


@dataclass
class VehicleMarch:
    """A nonlinear vehicle's road run (module docstring).

    Attributes
    ----------
    vehicle : Vehicle
    t : ndarray (n_t,)
        Sample times [s].
    states : ndarray (n_t, N)
        The composite's states (:attr:`VehicleNonlinear.state_names`).
    body : dict
        ``heave`` [m], ``pitch``, ``roll`` [rad] series (a half car has no roll).
    seats : dict
        Per seat ``{"a_z", "a_x", "a_y"}`` series [m/s^2].
    corners : dict
        Per corner ``{"travel" [m], "tyre_force" [N] (dynamic), "contact", "stop" (bool; None without
        stroke limits), "road" [m]}``.
    air : list of ndarray
        Per invariant of the corner groups, its air mass series [kg].
    road_class, speed, duration, seed, fs, discard, coherence, levelling
        The run's inputs ([m/s], [s], [Hz], [s]; ``coherence`` the tracks', ``"given"`` for roads given
        per corner).
    valves : dict
        Per levelling valve (its name: the axle's, or the corner's own) ``{"corners" (its sensed
        corners), "air_in", "air_out" [kg] (series), "air" [kg] (its group's chambers' air, series)}``.
    stats : dict
        The solver's work (``nfev``, ``njev``) and CPU time ``cpu_s`` [s]; ``engines`` the groups' kernels.
    notes : list of str
    validity : list of ValidityNote
        Where the run leaves what its laws assume (the chambers' thermal regime over the road's band).
    """

    vehicle: object = field(repr=False)
    t: np.ndarray = field(repr=False)
    states: np.ndarray = field(repr=False)
    body: dict = field(repr=False)
    seats: dict = field(repr=False)
    corners: dict = field(repr=False)
    air: list = field(repr=False)
    road_class: str = "C"
    speed: float = 20.0
    duration: float = 20.0
    seed: int = 0
    fs: float = 200.0
    discard: float = 2.0
    coherence: str = "isotropic"
    levelling: bool = False
    stats: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    static_tyre_load: dict = field(default_factory=dict, repr=False)
    validity: list = field(default_factory=list)
    valves: dict = field(default_factory=dict, repr=False)

    @classmethod
    def from_march(cls, vn, roads, t, X, stats, **inputs) -> "VehicleMarch":
        """The series of a march (:func:`~airspring.analysis.vehicle_march.march_vehicle`) of ``vn``
        over ``roads``."""
        v = vn.vehicle
        nq, g = vn.nq, vn.g
        y = np.column_stack([np.asarray(r(t), float) for r in roads])
        yd = np.column_stack([r.rates(t) if hasattr(r, "rates") else [r.rate(float(x)) for x in t] for r in roads])
        acc = np.empty((t.size, nq))
        for i in range(t.size):
            acc[i] = vn.evaluate(X[i], y[i], yd[i])[0][vn.iqd:vn.iqd + nq]
        q = X[:, vn.iq:vn.iq + nq]
        body = {d: q[:, k] for k, d in enumerate(v.dofs)}
        seats = {}
        for s in v.seats:
            T = v.corner_row(s.x, s.y)
            a = {"a_z": acc @ T, "a_x": s.z * acc[:, 1] - g * q[:, 1]}
            a["a_y"] = (-s.z * acc[:, 2] + g * q[:, 2]) if nq == 3 else np.zeros(t.size)
            seats[s.name] = a
        corners = {}
        lims = vn.spring_limits()
        for k, c in enumerate(v.corners):
            d = X[:, vn.iq:vn.iq + nq] @ vn.T[k] - X[:, vn.ixw + k]
            raw = vn.Ft0[k] + vn.kt[k] * (y[:, k] - X[:, vn.ixw + k]) + vn.ct[k] * (yd[:, k] - X[:, vn.ivw + k])
            Ft = np.maximum(raw, 0.0)
            sp = c.suspension.spring
            z = lims[k][0] + d
            stop = None
            if sp.min_height is not None or sp.max_height is not None:
                stop = np.zeros(t.size, bool)
                if sp.min_height is not None:
                    stop |= z < sp.min_height
                if sp.max_height is not None:
                    stop |= z > sp.max_height
            corners[c.name] = {"travel": d, "tyre_force": Ft - vn.Ft0[k], "contact": raw > 0.0, "stop": stop,
                               "road": y[:, k]}
        inv = vn.invariants()
        air = [X @ row for _, row in inv]
        valves = {}
        for gi, (grp, sl) in enumerate(zip(vn.groups, vn.slices)):
            lv = grp.model.levelling
            if lv is None:
                continue
            i = sl.start + lv.air_in - 2 * grp.springs  # level.air_in in the composite (air_out next)
            a_in, a_out = X[:, i], X[:, i + 1]
            total = sum(X @ row for j, row in inv if j == gi) + a_in - a_out  # the group's chambers' air
            names = [v.corners[k].name for k in grp.corners]
            sensed = [names[k] for k in lv.sensors]
            valves[grp.valve or "+".join(names)] = {"corners": sensed, "air_in": a_in, "air_out": a_out,
                                                    "air": total, "dead_band": float(np.ravel(lv.dead_band)[0])}
        stats = dict(stats, engines=vn.engines)
        return cls(vehicle=v, t=t, states=X, body=body, seats=seats, corners=corners, air=air, stats=stats,
                   valves=valves,
                   static_tyre_load={c.name: float(vn.Ft0[k]) for k, c in enumerate(v.corners)}, **inputs)

    # -- measures ---------------------------------------------------------------------------------
    @property
    def _keep(self) -> np.ndarray:
        return self.t >= self.discard - 1e-12

    def air_mass_drift(self) -> float:
        """The largest relative change of a corner group's air mass over the run [-] (0 to
        rounding: each group's chambers conserve their air, a levelling valve's counted)."""
        return max((float(np.max(np.abs(a - a[0])) / abs(a[0])) for a in self.air if a[0] != 0.0), default=0.0)

    def valve_measures(self) -> dict:
        """Per levelling valve: ``corners`` (the springs it senses), ``air_in_kg``, ``air_out_kg`` (over
        the run), ``air_change_kg`` (its group's air, end less start), ``air_balance_drift`` (``(air_change -
        air_in + air_out) / air(0)``, 0 to rounding), ``final_height_error_m`` (the sensed springs' mean
        deflection at the end) and ``dead_band_m``."""
        out = {}
        for n, d in self.valves.items():
            a_in, a_out, air = float(d["air_in"][-1] - d["air_in"][0]), float(d["air_out"][-1] - d["air_out"][0]), d["air"]
            change = float(air[-1] - air[0])
            mean = float(np.mean([self.corners[c]["travel"][-1] for c in d["corners"]]))
            out[n] = {"corners": list(d["corners"]), "air_in_kg": a_in, "air_out_kg": a_out, "air_change_kg": change,
                      "air_balance_drift": (change - a_in + a_out) / float(air[0]), "final_height_error_m": mean,
                      "dead_band_m": d["dead_band"]}
        return out

    def body_measures(self) -> dict:
        """``heave_rms_m``, ``pitch_rms_deg``, ``roll_rms_deg`` (about the static state)."""
        k = self._keep
        out = {}
        for d, s in self.body.items():
            r = float(np.sqrt(np.mean(s[k] ** 2)))
            out["heave_rms_m" if d == "heave" else f"{d}_rms_deg"] = r if d == "heave" else math.degrees(r)
        return out

    def seat_measures(self) -> dict:
        """Per seat, by glossary keys (module docstring); ``windows`` the number of 5 s windows."""
        from ..signals.comfort import (mean_comfort, vdv, weighted_acceleration, weighted_rms,
                                       window_percentile_rms)

        fs, k, full = self.fs, self._keep, self.vehicle.kind == "full_car"
        start = int(np.argmax(k))
        out = {}
        for name, a in self.seats.items():
            wz = weighted_rms(a["a_z"], fs, "k", discard=self.discard)
            wx = weighted_rms(a["a_x"], fs, "d", discard=self.discard)
            wy = weighted_rms(a["a_y"], fs, "d", discard=self.discard) if full else 0.0
            zk = weighted_acceleration(a["a_z"], fs, "k")[start:]
            zb = weighted_acceleration(a["a_z"], fs, "b")[start:]
            xd = weighted_acceleration(a["a_x"], fs, "d")[start:]
            yd = weighted_acceleration(a["a_y"], fs, "d")[start:] if full else np.zeros_like(xd)
            d = {"a_wz_wk_m_per_s2": wz, "a_wx_wd_m_per_s2": wx, "a_wy_wd_m_per_s2": wy,
                 "a_v_m_per_s2": math.sqrt(wx * wx + wy * wy + wz * wz), "vdv_z_m_per_s1_75": vdv(zk, fs),
                 "a_wz_wb_m_per_s2": float(np.sqrt(np.mean(zb ** 2)))}
            if zb.size >= int(round(5.0 * fs)):
                (px, m), (py, _), (pz, _) = (window_percentile_rms(s, fs) for s in (xd, yd, zb))
                d.update(a_xp95_wd_m_per_s2=px, a_yp95_wd_m_per_s2=py, a_zp95_wb_m_per_s2=pz,
                         n_mv=mean_comfort(px, py, pz), windows=m)
            else:  # shorter than one window: no EN 12299 percentile
                d.update(a_xp95_wd_m_per_s2=None, a_yp95_wd_m_per_s2=None, a_zp95_wb_m_per_s2=None, n_mv=None,
                         windows=0)
            out[name] = d
        return out

    def corner_measures(self) -> dict:
        """Per corner, by glossary keys: r.m.s. travel, dynamic tyre load [N] and over the static
        load, the tyre's time off the road (fraction, seconds, first) and on a stop (fraction; None
        without stroke limits)."""
        k = self._keep
        out = {}
        for name, c in self.corners.items():
            off = ~c["contact"][k]
            tk = self.t[k]
            rms_f = float(np.sqrt(np.mean(c["tyre_force"][k] ** 2)))
            out[name] = {"travel_rms_m": float(np.sqrt(np.mean(c["travel"][k] ** 2))), "tyre_load_rms_n": rms_f,
                         "tyre_load_rms": rms_f / self.static_tyre_load[name],
                         "tyre_lift_fraction": float(np.mean(off)), "lift_time_s": float(np.sum(off)) / self.fs,
                         "first_lift_s": float(tk[np.argmax(off)]) if np.any(off) else None,
                         "stop_contact_fraction": None if c["stop"] is None else float(np.mean(c["stop"][k]))}
        return out

    # -- the protocol -------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): ``pipes`` the corners
        (``pipe``, ``corner_x_m``, ``corner_y_m``, ``track``, then :meth:`corner_measures`), ``kind``,
        ``vehicle``, the road (``road_class``, ``speed_m_per_s``, ``duration_s``, ``seed``,
        ``coherence``), ``links`` (:func:`airspring.analysis.vehicle.link_dict`), ``levelling``, ``discard_s``, ``sampling_rate_hz``, ``body``
        (:meth:`body_measures`), ``seats`` (:meth:`seat_measures`), ``air_mass_drift``,
        ``levelling_valves`` (:meth:`valve_measures`),
        ``cpu_time_s``, ``notes``."""
        from ..diagnostics.validity import notes_to_dicts
        from ..io.results import number, result_dict
        from .vehicle import link_dict

        v = self.vehicle
        cm = self.corner_measures()
        pipes = {c.name: {"pipe": c.suspension.name, "corner_x_m": c.x, "corner_y_m": c.y, "track": c.track,
                          **{k: number(x) for k, x in cm[c.name].items()}} for c in v.corners}
        seats = {n: {k: number(x) for k, x in d.items()} for n, d in self.seat_measures().items()}
        return result_dict("vehicle_march", pipes, kind=v.kind, vehicle=v.name, road_class=self.road_class,
                           speed_m_per_s=float(self.speed), duration_s=float(self.duration), seed=int(self.seed),
                           coherence=self.coherence, links=[link_dict(k) for k in v.links],
                           levelling=bool(self.levelling),
                           discard_s=float(self.discard), sampling_rate_hz=float(self.fs),
                           body=self.body_measures(), seats=seats, air_mass_drift=self.air_mass_drift(),
                           levelling_valves=self.valve_measures(),
                           cpu_time_s=float(self.stats.get("cpu_s", math.nan)), notes=list(self.notes),
                           validity=notes_to_dicts(self.validity))

    def to_csv(self, path) -> None:
        """The measures, one row per seat and per corner (``kind``, ``name``, then the glossary keys;
        empty where a key is not the row's), atomically."""
        from ..io.results import write_table

        rows = ([("seat", n, d) for n, d in self.seat_measures().items()]
                + [("corner", n, d) for n, d in self.corner_measures().items()])
        cols = {"kind": np.array([r[0] for r in rows], dtype=object),
                "name": np.array([r[1] for r in rows], dtype=object)}
        for key in _SEAT_KEYS + _CORNER_KEYS:
            cols[key] = np.array([math.nan if r[2].get(key) is None else r[2][key] for r in rows], float)
        write_table(path, cols)

    def write_series(self, path) -> None:
        """The time series (``time_s``, ``heave_m``, ``pitch_deg``, ``roll_deg``, per seat
        ``a_z_SEAT_m_per_s2``..., per corner ``travel_C_m``, ``tyre_force_C_n``, ``contact_C``,
        ``road_C_m``), atomically."""
        from ..io.results import write_table

        cols = {"time_s": self.t}
        for d, s in self.body.items():
            cols["heave_m" if d == "heave" else f"{d}_deg"] = s if d == "heave" else np.degrees(s)
        for n, a in self.seats.items():
            for k in ("a_z", "a_x", "a_y"):
                cols[f"{k}_{n}_m_per_s2"] = a[k]
        for n, c in self.corners.items():
            cols[f"travel_{n}_m"] = c["travel"]
            cols[f"tyre_force_{n}_n"] = c["tyre_force"]
            cols[f"contact_{n}"] = c["contact"].astype(float)
            cols[f"road_{n}_m"] = c["road"]
        write_table(path, cols)

    def table(self) -> str:
        """The road, the body's r.m.s., comfort at the seats, the corners, the notes."""
        from ..io.tables import text_table

        v = self.vehicle
        tracks = {"isotropic": "two tracks, isotropic coherence at the track width", "none": "two independent tracks",
                  "full": "two identical tracks", "given": "the roads given per corner"}.get(self.coherence,
                                                                                             self.coherence)
        if v.kind == "half_car" and self.coherence != "given":
            tracks = "one track"
        st = self.stats
        lines = [f"{v.kind} {v.name!r}, nonlinear, marched: ISO 8608 class {self.road_class} at {self.speed:g} m/s for "
                 f"{self.duration:g} s (seed {self.seed}, {tracks}"
                 f"{', wheelbase delay' if self.coherence != 'given' else ''}"
                 f"{', levelling valves' if self.levelling else ''}); measures from {self.discard:g} s; "
                 f"CVODE {st.get('nfev', 0)} right-hand sides, {st.get('njev', 0)} Jacobians, "
                 f"{st.get('cpu_s', math.nan):.3g} s CPU"]
        b = self.body_measures()
        lines.append("body r.m.s.: heave {:.4g} mm".format(b["heave_rms_m"] * 1e3)
                     + "".join(f", {d} {b[f'{d}_rms_deg']:.4g} deg" for d in v.dofs[1:]))
        seats = self.seat_measures()
        if seats:
            full = v.kind == "full_car"  # a half car has no lateral motion
            rows = [[n, d["a_wz_wk_m_per_s2"], d["a_wx_wd_m_per_s2"], d["a_wy_wd_m_per_s2"] if full else "-",
                     d["a_v_m_per_s2"],
                     d["vdv_z_m_per_s1_75"], d["a_wz_wb_m_per_s2"], "-" if d["n_mv"] is None else d["n_mv"],
                     d["windows"]] for n, d in seats.items()]
            lines += ["", "comfort at the seats (ISO 2631-1 Wk/Wd, VDV of the run; EN 12299 N_MV from the 5 s "
                          "windows' 95th percentiles):",
                      text_table(rows, ["seat", "a_wz Wk [m/s^2]", "a_wx Wd [m/s^2]", "a_wy Wd [m/s^2]",
                                        "a_v [m/s^2]", "VDV_z [m/s^1.75]", "a_wz Wb [m/s^2]", "N_MV [-]",
                                        "windows"])]
        rows = [[n, d["travel_rms_m"] * 1e3, d["tyre_load_rms_n"], d["tyre_load_rms"], d["tyre_lift_fraction"],
                 "-" if d["first_lift_s"] is None else d["first_lift_s"],
                 "-" if d["stop_contact_fraction"] is None else d["stop_contact_fraction"]]
                for n, d in self.corner_measures().items()]
        lines += ["", "corners:", text_table(rows, ["corner", "travel r.m.s. [mm]", "dynamic tyre load r.m.s. [N]",
                                                     "over static [-]", "tyre off road [-]", "first lift [s]",
                                                     "on a stop [-]"])]
        lines.append(f"air mass of each corner group conserved to {self.air_mass_drift():.2g} (relative)")
        vm = self.valve_measures()
        if vm:
            rows = [[n, "+".join(d["corners"]), d["air_in_kg"] * 1e3, d["air_out_kg"] * 1e3, d["air_change_kg"] * 1e3,
                     d["air_balance_drift"], d["final_height_error_m"] * 1e3, d["dead_band_m"] * 1e3] for n, d in vm.items()]
            lines += ["", "levelling valves (air balance: group air change - air in + air out, over its start):",
                      text_table(rows, ["valve", "senses", "air in [g]", "air out [g]", "air change [g]",
                                        "balance [-]", "mean travel at end [mm]", "dead band [mm]"])]
        return "\n".join(lines + [f"note: {n}" for n in self.notes])

    def plot(self, path=None, *, title=None, span=None):
        """Body heave, pitch and roll; the seats' accelerations; per corner travel and dynamic tyre
        load against time, over ``span`` ``(t0, t1)`` [s] or the whole run
        (:func:`airspring.plotting.vehicle_march.plot_vehicle_march`)."""
        from ..plotting.vehicle_march import plot_vehicle_march

        return plot_vehicle_march(self, path=path, title=title, span=span)
