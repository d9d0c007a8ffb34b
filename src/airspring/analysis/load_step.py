"""The levelling run: a step of the sprung mass (passengers, cargo) and the levelling valve
restoring the ride height (``airspring level``).

The run: the suspension rests at its static state (ride height z0, static pressure, the valve's
sensor at rest, its counters at 0); at t = 0 the sprung mass steps from M to ``M + load``; the
body sinks (or rises), the sensor sees it through its delay, the valve fills from the supply (or
exhausts to the atmosphere) until the sensed height is back inside the dead band
(:mod:`airspring.model.levelling_valve`). The rig is the mass rig with its base at rest (a quarter car
with ``[wheel]`` stands on its wheel on a road at rest: the quarter-car rig, the tyre at its
static deflection under the old load, so the wheel sinks with the body). The chamber laws keep
their static state before the step (the polytropic reference); only the rig carries the new mass.

What it measures (every one per pipe):

* ``relevel_time_s`` -- the time after which the spring height stays inside the dead band,
  ``|z - z0| <= dead_band``, to the end of the run: the last exit from the band, linearly
  interpolated between output points (0 when it never left; None when it is outside at the end:
  not re-levelled, and the run says so);
* ``overshoot_m`` -- the largest excursion past z0 on the other side after the first excursion
  out of the dead band (>= 0: a sag re-levelled to above z0, or a rise to below it);
* ``final_height_error_m`` -- ``z - z0`` at the end;
* ``air_in_kg``, ``air_out_kg`` -- air through the fill and the exhaust valve (the counters);
* ``air_balance_error`` -- ``(air_in - air_out - change of the chambers' air) / max(air_in,
  air_out)`` (the issue's ``/ air_in`` whenever air came in; a load decrease only exhausts); with
  a network's boundary nodes (a leak to the atmosphere, a supply line) the air they gave through
  their connections counts in too (``nodes_air_given_kg``);
* ``final_pressure_pa`` -- the spring's gauge pressure at the end;
* ``air_used_nl`` (and ``air_exhausted_nl``) -- the supply's air in normal litres at the ISO 8778
  standard reference atmosphere (20 degC, 100 kPa, 65 % relative humidity: 1.185 kg/m^3, the
  reference of ISO 6358's sonic conductance), ``air_in / 1.185 kg/m^3``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from ..errors import InputError, SimulationError, ValidityWarning
from ..model.core import Model
from ..model.levelling_valve import levelling_chamber, supply_gauge_pressure
from ..model.rigs import rig_class
from ..diagnostics.validity import (flow_numbers, notes_to_dicts, regime as flow_regime, response_thermal_notes,
                              validity_notes)
from ..physics.orifice import ISO_REFERENCE_DENSITY
from ..signals.excitation import Step
from .common import response_frequency

__all__ = ["LevelRun", "LevelResult", "level", "DEFAULT_DURATION", "normal_litres"]

#: Default length of a level run [s].
DEFAULT_DURATION = 60.0
#: Output points per second of a level run (at least 2001, at most 100001 in all).
POINTS_PER_SECOND = 100


def normal_litres(mass: float) -> float:
    """Air mass [kg] as normal litres [l] at the ISO 8778 reference atmosphere (1.185 kg/m^3)."""
    return mass / ISO_REFERENCE_DENSITY * 1e3


@dataclass(frozen=True)
class _Rest(Step):
    """The base at rest: y(t) = 0, an ideal step of size 0 at t = 0 (a step's own check refuses
    size 0). As a :class:`Step` it is a constant input between breakpoints to the marching engines
    (:func:`airspring.solvers.compiled_march.scalar_input`): the compiled engine evaluates it in
    the kernel, with no Python call for the input."""

    size: float = 0.0

    def __post_init__(self) -> None:
        pass


@dataclass
class LevelRun:
    """One pipe's level run: time histories (arrays over ``t``) and the measures (module docstring).

    Attributes
    ----------
    t : ndarray
        Time [s].
    z, sensed_height : ndarray
        Spring height [m]; the sensor's delayed height error [m].
    ps, pr : ndarray
        Absolute pressures [Pa] (pr NaN for a closed spring).
    fill_opening, exhaust_opening : ndarray
        Valve openings [-], 0 closed, 1 fully open.
    fill_flow, exhaust_flow : ndarray
        Mass flows [kg/s] into and out of the chamber.
    air_in, air_out, air_mass : ndarray
        The counters and the chambers' air mass [kg].
    validity : list of ValidityNote
        Where the run left the model's validity (:mod:`airspring.diagnostics.validity`): the stroke (or
        a stop hit, with its largest force and when), laminar flow, the chambers' heat exchange
        at the loaded body's own frequency; their messages lead ``notes``.
    """

    pipe: str
    load: float
    mass: float
    ride_height: float
    dead_band: float
    atmospheric_pressure: float
    t: np.ndarray
    z: np.ndarray
    ps: np.ndarray
    pr: np.ndarray
    sensed_height: np.ndarray
    fill_opening: np.ndarray
    exhaust_opening: np.ndarray
    fill_flow: np.ndarray
    exhaust_flow: np.ndarray
    air_in: np.ndarray
    air_out: np.ndarray
    air_mass: np.ndarray
    static_pressure: float
    notes: list[str] = field(default_factory=list)
    validity: list = field(default_factory=list)
    node_air: np.ndarray | None = None  # the air the network's boundary nodes gave [kg] (None: no nodes)

    @property
    def height_error(self) -> np.ndarray:
        """``z - z0`` [m]."""
        return self.z - self.ride_height

    @property
    def relevelled(self) -> bool:
        return bool(abs(self.height_error[-1]) <= self.dead_band)

    @property
    def relevel_time(self) -> float | None:
        """[s], or None if outside the dead band at the end (module docstring)."""
        excess = np.abs(self.height_error) - self.dead_band
        out = np.flatnonzero(excess > 0)
        if excess[-1] > 0:
            return None
        if out.size == 0:
            return 0.0
        i = int(out[-1])
        a, b = excess[i], excess[i + 1]
        return float(self.t[i] + (self.t[i + 1] - self.t[i]) * a / (a - b))

    @property
    def overshoot(self) -> float:
        """[m] >= 0 (module docstring)."""
        err = self.height_error
        out = np.flatnonzero(np.abs(err) > self.dead_band)
        if out.size == 0:
            return 0.0
        i = int(out[0])
        return float(max(0.0, np.max(-np.sign(err[i]) * err[i:])))

    @property
    def air_balance_error(self) -> float:
        """``(in - out - change of the chambers' air) / max(in, out)`` [-] (0 with no flow)."""
        a_in, a_out = float(self.air_in[-1]), float(self.air_out[-1])
        scale = max(a_in, a_out)
        if scale == 0.0:
            return 0.0
        given = 0.0 if self.node_air is None else float(self.node_air[-1]) - float(self.node_air[0])
        return (a_in - a_out + given - (float(self.air_mass[-1]) - float(self.air_mass[0]))) / scale

    def to_dict(self) -> dict:
        """The measures: the issue's keys (``relevel_time_s`` ... ``final_pressure_pa``), then the
        normal litres, the static pressure the new mass needs at z0 and the notes."""
        return {"pipe": self.pipe, "relevel_time_s": self.relevel_time, "overshoot_m": self.overshoot,
                "final_height_error_m": float(self.height_error[-1]), "air_in_kg": float(self.air_in[-1]),
                "air_out_kg": float(self.air_out[-1]), "air_balance_error": self.air_balance_error,
                "final_pressure_pa": float(self.ps[-1] - self.atmospheric_pressure),
                "air_used_nl": normal_litres(float(self.air_in[-1])),
                "air_exhausted_nl": normal_litres(float(self.air_out[-1])),
                "load_kg": self.load, "mass_kg": self.mass, "static_pressure_pa": self.static_pressure,
                "duration_s": float(self.t[-1]), "relevelled": self.relevelled, "notes": list(self.notes),
                "validity": notes_to_dicts(self.validity),
                **({} if self.node_air is None else {"nodes_air_given_kg": float(self.node_air[-1])})}


@dataclass
class LevelResult:
    """The level runs of every pipe (:func:`level`)."""

    runs: list[LevelRun]
    name: str = ""

    @property
    def pipes(self) -> list[str]:
        return [r.pipe for r in self.runs]

    @property
    def notes(self) -> list[str]:
        return [n for r in self.runs for n in r.notes]

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): per pipe the measures of
        :meth:`LevelRun.to_dict` (``relevel_time_s`` ... ``static_pressure_pa``, its ``notes``);
        ``load_kg``, ``mass_kg``, ``duration_s`` and every run's ``validity`` notes at the top."""
        from ..io.results import result_dict

        shared = ("pipe", "load_kg", "mass_kg", "duration_s", "validity")
        pipes = {r.pipe: {k: v for k, v in r.to_dict().items() if k not in shared} for r in self.runs}
        first = self.runs[0].to_dict() if self.runs else {}
        return result_dict("level", pipes, **{k: first.get(k) for k in ("load_kg", "mass_kg", "duration_s")},
                           notes=self.notes, validity=[n for r in self.runs for n in r.to_dict()["validity"]])

    def table(self) -> str:
        """The measures as a text table, one column per pipe (:meth:`report`)."""
        return self.report()

    def to_csv(self, path) -> None:
        """Write ``pipe, time_s, z_m, height_error_m, sensed_height_m, ps_pa, pr_pa, fill_opening,
        exhaust_opening, fill_flow_kg_per_s, exhaust_flow_kg_per_s, air_in_kg, air_out_kg, air_mass_kg``
        (pressures absolute), the runs one after the other, atomically."""
        from ..io.results import write_table

        cat = lambda f: np.concatenate([np.broadcast_to(f(r), r.t.shape) for r in self.runs])  # noqa: E731
        write_table(path, {"pipe": [r.pipe for r in self.runs for _ in r.t], "time_s": cat(lambda r: r.t),
                           "z_m": cat(lambda r: r.z), "height_error_m": cat(lambda r: r.height_error),
                           "sensed_height_m": cat(lambda r: r.sensed_height), "ps_pa": cat(lambda r: r.ps),
                           "pr_pa": cat(lambda r: r.pr), "fill_opening": cat(lambda r: r.fill_opening),
                           "exhaust_opening": cat(lambda r: r.exhaust_opening),
                           "fill_flow_kg_per_s": cat(lambda r: r.fill_flow),
                           "exhaust_flow_kg_per_s": cat(lambda r: r.exhaust_flow), "air_in_kg": cat(lambda r: r.air_in),
                           "air_out_kg": cat(lambda r: r.air_out), "air_mass_kg": cat(lambda r: r.air_mass)})

    def plot(self, path=None, *, title: str | None = None):
        """Height error, gauge pressures and valve openings against time; returns the figure and
        saves it to ``path`` if given."""
        from ..plotting.load_step import plot_load_step

        return plot_load_step(self, path=path, title=title)

    def report(self) -> str:
        """The measures as a text table, one column per pipe."""
        from ..io.tables import text_table

        rows = [r.to_dict() for r in self.runs]
        keys = [("relevel_time_s", "relevel time [s]", 1.0), ("overshoot_m", "overshoot [mm]", 1e3),
                ("final_height_error_m", "final height error [mm]", 1e3), ("air_in_kg", "air in [g]", 1e3),
                ("air_out_kg", "air out [g]", 1e3), ("air_used_nl", "air used [Nl]", 1.0),
                ("air_balance_error", "air balance error [-]", 1.0),
                ("final_pressure_pa", "final pressure [bar, gauge]", 1e-5),
                ("static_pressure_pa", "static pressure at z0 [bar, gauge]", 1e-5)]
        table = [[label] + ["-" if r[k] is None else float(r[k]) * scale for r in rows] for k, label, scale in keys]
        return text_table(table, ["quantity"] + self.pipes)


def _check_load(suspension, load: float) -> float:
    """The sprung mass after the step [kg]; InputError naming what is wrong."""
    if suspension.levelling is None:
        raise InputError("the config has no [levelling] table: the level run needs a "
                         "levelling valve (supply_pressure, fill_conductance, exhaust_conductance, "
                         "critical_pressure_ratio, dead_band, delay)")
    if suspension.mass is None:
        raise InputError("load.mass is not set: the level run steps the sprung mass (give load.mass, e.g. "
                         "\"400 kg\")")
    if not (isinstance(load, (int, float)) and math.isfinite(load)):
        raise InputError(f"load = {load!r}: must be a finite mass in kg (+ adds, - takes away)")
    new = suspension.mass + float(load)
    if new <= 0.0:
        raise InputError(f"load = {load:+.6g} kg: the sprung mass would be {suspension.mass:.6g} kg {load:+.6g} kg "
                         f"= {new:.6g} kg; it must stay > 0 (take away less than {suspension.mass:.6g} kg)")
    checks.within(f"load.mass + load = {new:.6g} kg", new, "mass")
    lv = suspension.levelling
    need = new * suspension.load.gravity / suspension.spring.area
    net = suspension.network
    into = levelling_chamber(suspension)
    if net is not None and into not in net.joined(0):
        raise InputError(f"levelling.into = {lv.into!r}: the chamber is not joined to the spring {net.spring!r} by "
                         "connections with open valves; the valve could never re-level it (fill a chamber the spring's "
                         f"open valves join: {', '.join(net.chamber_names[i] for i in sorted(net.joined(0)))})")
    supply = supply_gauge_pressure(suspension)
    where = (f"chambers.{net.node('supply').name}.pressure" if net is not None and net.node("supply") is not None
             else "levelling.supply_pressure")
    if supply <= need:
        raise InputError(f"{where} = {supply / 1e5:.6g} bar (gauge) is not above the "
                         f"static pressure {need / 1e5:.6g} bar (gauge) that {new:.6g} kg needs at the ride height "
                         f"(M g / A_s(z0) = {new:.6g} kg * {suspension.load.gravity:.6g} m/s^2 / "
                         f"{suspension.spring.area:.6g} m^2): the valve can never re-level; raise the supply "
                         "pressure or lower the load")
    return new


def _validity(v, loaded, run: LevelRun, sig: dict) -> list:
    """The validity notes of a level run: the spring's stroke (a stop hit, with stops), laminar
    flow (:func:`~airspring.diagnostics.validity.validity_notes`), and the chambers' law at the loaded
    body's frequency (:func:`~airspring.diagnostics.validity.response_thermal_notes`)."""
    re, ma = flow_numbers(v, sig["mass_flow"], sig["ps"], sig["pr"])
    g = flow_regime(v, sig["mass_flow"], sig["ps"], sig["pr"], name=run.pipe)
    stop = np.broadcast_to(sig["stop_force"], run.t.shape) if v.stops else None
    notes = validity_notes(run.pipe, v.spring, run.z, re, ma, t=run.t, regime=g, gamma=v.gas.gamma,
                           stop_force=stop, contact=sig.get("contact"))
    f, what = response_frequency(loaded)
    return notes + response_thermal_notes(v, f, name=run.pipe, frequency_of=what + " at the new load" if what else "")


def level(suspension, load: float, duration: float = DEFAULT_DURATION, *, n_points: int | None = None,
          options=None, warn: bool = True) -> LevelResult:
    """A step of the sprung mass at t = 0 and the levelling valve re-levelling, for every pipe.

    Parameters
    ----------
    suspension : Suspension
        With ``[levelling]`` and a sprung mass.
    load : float
        The step of the sprung mass [kg]: > 0 adds (the body sinks, the valve fills), < 0 takes
        away (the body rises, the valve exhausts); the new mass must stay > 0.
    duration : float
        Simulated time [s] (default 60 s).
    n_points : int, optional
        Output points (default 100 a second, at least 2001, at most 100001).
    options : SolverOptions, optional
        The integrator's (default: rtol 1e-7 on the compiled engine, Radau on the scipy one; the
        air balance holds to rounding at any tolerance).
    warn : bool
        Issue a :class:`ValidityWarning` for a run that ends outside the dead band, leaves the
        stroke (or hits a stop), or whose chambers' law misses their heat exchange at its frequency.

    Returns
    -------
    LevelResult

    Raises
    ------
    InputError
        No ``[levelling]``, no sprung mass, a load making the mass <= 0, a supply pressure (the
        network's supply node's, else ``levelling.supply_pressure``) not above the static pressure
        the new mass needs, a ``levelling.into`` chamber the spring's open valves do not join, a
        duration outside the limits.
    SimulationError
        The run left the spring laws' physical range (a load too large for the stroke).
    """
    from ..solvers.simulate import SolverOptions, march

    checks.within("duration", duration, "duration")
    new = _check_load(suspension, load)
    lv = suspension.levelling
    if n_points is None:
        n_points = int(min(max(2001, POINTS_PER_SECOND * duration + 1), 100001))
    options = options or SolverOptions(rtol=1e-7)
    t_eval = np.linspace(0.0, float(duration), int(n_points))
    runs = []
    for v in suspension.variants():
        rig = "quarter" if v.is_quarter_car else "mass"
        model = Model([v], rig, levelling=True)
        u0 = model.equilibrium()
        loaded = v.with_parameter("load.mass", new)
        static_tyre = getattr(model.rig, "Ft0", None)
        model.rig = rig_class(rig)([loaded])  # the step: the rig carries the new mass, the chambers stay
        if static_tyre is not None:  # the tyre starts at its static deflection under the old load
            model.rig.Ft0 = static_tyre
        try:
            t, U, _, _, _ = march(model, [_Rest()], (0.0, float(duration)), u0, options=options, t_eval=t_eval)
        except SimulationError as exc:
            where = getattr(exc, "outside", None)
            if where is None:
                raise
            lo, hi = where["range"]
            raise SimulationError(
                f"pipe {where['pipe']!r}: the load step of {load:+.6g} kg (sprung mass {new:.6g} kg) drove the spring "
                f"height to {where['height'] * 1e3:.2f} mm at t = {where['time']:.4g} s, out of the spring laws' "
                f"physical range [{lo * 1e3:.2f} mm, {hi * 1e3:.2f} mm], before the valve could re-level; give a "
                "smaller load step") from None
        sig = model.outputs(U[0], np.zeros(t.size))
        i_in = model.levelling.air_in
        name = v.name if v.pipe is not None or v.network is not None else "closed"  # a network: its name
        run = LevelRun(pipe=name, load=float(load), mass=new,
                       ride_height=v.spring.height, dead_band=lv.dead_band,
                       atmospheric_pressure=v.gas.atmospheric_pressure, t=t, z=sig["z"], ps=sig["ps"], pr=sig["pr"],
                       sensed_height=sig["sensed_height"], fill_opening=sig["fill_opening"],
                       exhaust_opening=sig["exhaust_opening"], fill_flow=sig["fill_flow"],
                       exhaust_flow=sig["exhaust_flow"], air_in=U[0, i_in], air_out=U[0, i_in + 1],
                       air_mass=sig["air_mass"], static_pressure=loaded.gauge_pressure,
                       node_air=sum(U[0, j] for j in model.layout.node_air) if model.layout.node_air else None)
        run.validity = _validity(v, loaded, run, sig)
        run.notes += [n.message for n in run.validity]
        if not run.relevelled:
            run.notes.append(f"pipe {run.pipe!r}: not re-levelled by the end of the run (t = {duration:.6g} s): the "
                             f"height error is {run.height_error[-1] * 1e3:+.3f} mm, outside the dead band of "
                             f"+/-{lv.dead_band * 1e3:.3g} mm; give a longer duration")
        runs.append(run)
    res = LevelResult(runs)
    if warn:
        for n in res.notes:
            warnings.warn(n, ValidityWarning, stacklevel=2)
    return res
