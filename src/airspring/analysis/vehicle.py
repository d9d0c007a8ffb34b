"""The ``vehicle`` analysis: a half car or full car's modes and its linear road run, as one result
(:class:`VehicleReport`, built by :func:`vehicle_report`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.tables import text_table

__all__ = ["VehicleReport", "vehicle_report", "link_dict"]


def vehicle_report(vehicle, road_class: str = "C", speed: float = 20.0, duration: float = 300.0, *,
                   coherence: str = "isotropic", equivalent: int = 0) -> "VehicleReport":
    """The linear vehicle of ``vehicle`` (:class:`~airspring.model.vehicle_linear.VehicleLinear`),
    its modes and its road run (:func:`~airspring.analysis.vehicle_road.vehicle_road`, with the
    tracks' ``coherence``). ``equivalent`` > 0: that many times, each amplitude-dependent corner's
    pipe replaced by its equivalent laminar pipe at the last run's travel
    (:func:`~airspring.analysis.vehicle_equivalent.equivalent_vehicle`), the report that of the
    last vehicle (its rows in :attr:`VehicleReport.equivalent`)."""
    from ..model.vehicle_linear import VehicleLinear
    from .vehicle_road import vehicle_road

    from ..diagnostics.linear_notes import air_column_notes, small_amplitude_notes

    linear = VehicleLinear.from_vehicle(vehicle)
    notes, seen = [], set()
    for c in vehicle.corners:  # each corner's zero-amplitude limits, once per distinct spring unit
        for n in small_amplitude_notes(c.suspension, advice="for a real amplitude march the nonlinear vehicle "
                                                            "(airspring vehicle CONFIG --march)"):
            if (n.kind, n.detail) not in seen:
                seen.add((n.kind, n.detail))
                notes.append(n)
    modes = linear.modes()
    run = vehicle_road(linear, road_class, speed, duration, coherence=coherence)
    if not (isinstance(equivalent, int) and 0 <= equivalent <= 10):
        raise InputError(f"equivalent = {equivalent!r}: must be an integer from 0 to 10 (iterations)")
    if not equivalent:
        # air columns in the comfort band damped by an amplitude-dependent law: the linear run overstates them
        return VehicleReport(linear=linear, modes=modes, run=run, validity=notes + air_column_notes(run, modes))
    from .vehicle_equivalent import equivalent_vehicle

    rows = []
    for _ in range(equivalent):
        eq, rows = equivalent_vehicle(vehicle, run, modes)
        linear = VehicleLinear.from_vehicle(eq)
        modes = linear.modes()
        run = vehicle_road(linear, road_class, speed, duration, coherence=coherence)
    # the flow laws are no longer at their zero-amplitude limit: only the force laws' tangent notes stay
    notes = [n for n in notes if n.kind != "small_amplitude_limit"]
    return VehicleReport(linear=linear, modes=modes, run=run, validity=notes, equivalent=rows)


def link_dict(link) -> dict:
    """One ``[vehicle.links.NAME]`` (a :class:`~airspring.model.network.Connection`) as JSON: its
    name, ends, valve (``"open"``, ``"closed"`` or ``"proportional"``) and open factor [-], its
    pipe's name, flow law, geometry [m, m^3/(Pa*s)] and the law's other keys [SI]."""
    from ..model.network import VALVE_STATES

    p, valve = link.pipe, link.valve
    geometry = {f"{k}{s}": getattr(p, k) for k, s in (("diameter", "_m"), ("length", "_m"),
                                                      ("restriction", "_m3_per_pa_s")) if getattr(p, k) is not None}
    return {"link": link.name, "from": link.source, "to": link.target,
            "valve": valve if isinstance(valve, str) else "proportional",
            "open_factor": float(VALVE_STATES[valve] if isinstance(valve, str) else valve),
            "pipe": p.name, "law": p.law, **geometry, "parameters": dict(p.law_keys)}


@dataclass
class VehicleReport:
    """A vehicle's modes and road run.

    Attributes
    ----------
    linear : VehicleLinear
    modes : list of Mode
    run : VehicleRun
    validity : list of ValidityNote
        What qualifies the linear results: a corner's flow law at its zero-amplitude limit, a force
        law at its tangent (:func:`~airspring.diagnostics.linear_notes.small_amplitude_notes`), air
        columns in the comfort band damped by such a law
        (:func:`~airspring.diagnostics.linear_notes.air_column_notes`).
    equivalent : list of dict
        With ``vehicle_report(..., equivalent=N)``: per corner whose pipe was replaced by its
        equivalent laminar pipe, its row (:func:`~airspring.analysis.vehicle_equivalent.equivalent_vehicle`);
        empty for the plain linear vehicle.
    """

    linear: object = field(repr=False)
    modes: list
    run: object = field(repr=False)
    validity: list = field(default_factory=list)
    equivalent: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): ``pipes`` the corners
        (``pipe``, ``corner_x_m``, ``corner_y_m``, ``track``, ``travel_rms_m``, ``tyre_load_rms_n``,
        ``tyre_load_rms``), then ``kind``, ``vehicle``, ``modes`` (``mode``, ``pole_per_s``,
        ``mode_f_hz``, ``mode_damping_ratio``, ``mode_time_constant_s``, ``participation`` by group,
        ``shape`` at the corners), the road (``road_class``, ``speed_m_per_s``, ``duration_s``,
        ``coherence`` of the left/right tracks), ``links`` (per ``[vehicle.links.NAME]``: ``link``,
        ``from``, ``to``, ``valve`` and ``open_factor``, ``pipe``, ``law``, its geometry
        ``diameter_m``, ``length_m``, ``restriction_m3_per_pa_s`` where given and its law's other
        keys in ``parameters`` [SI]), ``body`` and ``seats`` (:meth:`VehicleRun.measures`)."""
        from ..io.results import result_dict

        v = self.linear.vehicle
        body, seats, corners = self.run.measures()
        pipes = {c.name: {"pipe": c.suspension.name, "corner_x_m": c.x, "corner_y_m": c.y, "track": c.track,
                          **corners[c.name]} for c in v.corners}
        modes = [m.to_dict() for m in self.modes]
        from ..diagnostics.validity import notes_to_dicts

        return result_dict("vehicle", pipes, kind=v.kind, vehicle=v.name, modes=modes, road_class=self.run.road_class,
                           speed_m_per_s=float(self.run.speed), duration_s=float(self.run.duration),
                           coherence=self.run.coherence, links=[link_dict(k) for k in v.links], body=body,
                           seats=seats, validity=notes_to_dicts(self.validity),
                           **({"equivalent": [{"corner": r["corner"], "frequency_hz": r["frequency"],
                                               "travel_rms_m": r["travel_rms"], "amplitude_m": r["amplitude"],
                                               "resistance_ratio": r["resistance_ratio"],
                                               "conductance_ratio": r["conductance_ratio"]} for r in self.equivalent]}
                              if self.equivalent else {}))

    def to_csv(self, path) -> None:
        """The road run's measures, one row per seat and corner (:meth:`VehicleRun.write_measures`),
        atomically; :meth:`to_folder` writes the modes and the PSDs too."""
        self.run.write_measures(path)

    def to_folder(self, folder) -> None:
        """Write ``modes.csv``, ``psd.csv`` and ``measures.csv`` into ``folder`` (created), each
        atomically (``airspring vehicle --csv DIR``)."""
        from ..io.results import write_table

        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        ms = self.modes
        write_table(folder / "modes.csv", {
            "mode": np.array([m.name for m in ms], dtype=object),
            "pole_real_per_s": np.array([m.pole.real for m in ms]), "pole_imag_per_s": np.array([m.pole.imag for m in ms]),
            "mode_f_hz": np.array([math.nan if m.frequency is None else m.frequency for m in ms]),
            "mode_damping_ratio": np.array([math.nan if m.damping_ratio is None else m.damping_ratio for m in ms]),
            "mode_time_constant_s": np.array([math.nan if m.time_constant is None else m.time_constant for m in ms])})
        self.run.write_csv(folder)

    def table(self) -> str:
        """The modes, then the road run: body, seats, corners."""
        v = self.linear.vehicle
        rows = []
        for m in self.modes:
            fam = {"body": 0.0, "wheels": 0.0, "springs": 0.0}
            for g, w in m.participation.items():
                fam["wheels" if g.startswith("wheel ") else "springs" if g.startswith("spring ") else "body"] += w
            main = max(fam, key=fam.get)
            rows.append([m.name, "-" if m.frequency is None else m.frequency,
                         "-" if m.damping_ratio is None else m.damping_ratio,
                         "-" if m.time_constant is None else m.time_constant,
                         f"{main} {fam[main]:.2f}"])
        out = [f"{v.kind} {v.name!r}: {len(v.corners)} corners "
               + ", ".join(f"{c.name} ({c.x:+.3g}, {c.y:+.3g}) m, pipe {c.suspension.name}" for c in v.corners)
               + "".join(f"; link {k.name} {k.source} - {k.target} ({k.valve})" for k in v.links),
               *([""] + ["equivalent linearization: corner " + ", ".join(
                   f"{r['corner']} pipe at {r['amplitude'] * 1e3:.3g} mm, {r['frequency']:.3g} Hz: resistance x "
                   f"{r['resistance_ratio']:.3g}" for r in self.equivalent)
                   + " (a laminar pipe of the same inertance; --equivalent)"] if self.equivalent else []),
               "", "modes (linear, at the static state; by participation):",
               text_table(rows, ["mode", "f [Hz]", "damping ratio [-]", "time constant [s]", "participation (largest)"])]
        r = self.run
        tracks = "one track" if v.kind != "full_car" else {
            "isotropic": "two tracks, isotropic coherence at the track width", "none": "two independent tracks",
            "full": "two identical tracks"}.get(r.coherence, r.coherence)
        out += ["", f"road: ISO 8608 class {r.road_class} at {r.speed:g} m/s, {tracks}, wheelbase delay; linear, "
                    f"frequency domain, {r.f[0]:.3g}-{r.f[-1]:.3g} Hz"]
        body = r.body()
        out.append("body r.m.s.: heave {:.4g} mm".format(body["heave"] * 1e3)
                   + "".join(f", {d} {math.degrees(body[d]):.4g} deg" for d in v.dofs[1:]))
        seats = r.seats()
        if seats:
            full = v.kind == "full_car"  # a half car has no lateral motion
            srows = [[n, d["a_wz"], d["a_wx"], d["a_wy"] if full else "-", d["a_v"], d["vdv_z"], d["a_zb"], d["n_mv"]]
                     for n, d in seats.items()]
            out += ["", "comfort at the seats (ISO 2631-1 Wk/Wd; EN 12299 N_MV from Wb/Wd, Gaussian 5 s windows; "
                        f"VDV Gaussian over {r.duration:g} s):",
                    text_table(srows, ["seat", "a_wz Wk [m/s^2]", "a_wx Wd [m/s^2]", "a_wy Wd [m/s^2]", "a_v [m/s^2]",
                                       "VDV_z [m/s^1.75]", "a_wz Wb [m/s^2]", "N_MV [-]"])]
        crows = [[n, d["travel_rms"] * 1e3, "-" if d["stop_probability"] is None else d["stop_probability"],
                  d["tyre_load_rms"], d["tyre_load_ratio"],
                  d["lift_probability"]] for n, d in r.corners().items()]
        out += ["", "corners (probabilities for a Gaussian response):",
                text_table(crows, ["corner", "travel r.m.s. [mm]", "P(stop) [-]", "dynamic tyre load r.m.s. [N]",
                                   "over static [-]", "P(tyre lift) [-]"])]
        if self.validity:
            from ..diagnostics.validity import warning_lines

            out += [""] + warning_lines(self.validity)
        return "\n".join(out)

    def plot(self, path=None, *, title=None):
        """The mode shapes and the road run's PSDs (:func:`airspring.plotting.vehicle.plot_vehicle`)."""
        from ..plotting.vehicle import plot_vehicle

        return plot_vehicle(self, path=path, title=title)
