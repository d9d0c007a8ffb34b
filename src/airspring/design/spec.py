"""The design spec: reading and validating its TOML (units read here only; inside, all is SI).

A design is described by a TOML *spec*::

    base = "nieto2008"                # preset, or a config path relative to the spec
    [mass]
    range = ["80 kg", "200 kg"]       # or values = ["80 kg", "120 kg"]
    points = 9
    [limits]
    spring_volume = ["0.5 L", "1.2 L"]
    reservoir_volume = ["0.5 L", "4 L"]
    pressure = ["0.5 bar", "6 bar"]           # optional: gauge pressure at every mass
    transition_frequency = ["1 Hz", "4 Hz"]   # optional: f_tr at every mass
    [[pipes]]                          # the catalogue (default: the base's pipes), >= 2
    name = "d3-l1m"
    diameter = "3 mm"
    length = "1 m"                     # or restriction = "1e-7 m^3/(Pa*s)"; the pipes are of the
                                       # base's flow law (its first pipe's; with its keys, e.g. the
                                       # `pipe` law's roughness, minor_loss, inertance, unless given
                                       # here), or of law = "..." (an orifice: sonic_conductance)
    [objective]
    kind = "transition"                # or "road" with road_class = "C", speed = "20 m/s"
    band = ["0.5 Hz", "7 Hz"]          # band of the envelope RMS (tie-break, pair choice)
    points = 200
    [search]
    grid = 25                          # points per volume axis
    spacing = "log"                    # or "linear"
    refine = true

A base with ``[wheel]`` (a quarter car) may add the comfort / road-holding / travel trade-off
(:mod:`airspring.design.tradeoff`); a spec without these keys behaves exactly as before::

    [objectives]
    comfort = true                     # Wk-weighted RMS body acceleration [m/s^2]
    road_holding = true                # RMS dynamic tyre load / static tyre load [-]
    travel = true                      # RMS suspension travel [m]; at least two of the three
    grid = 7                           # points per volume axis of the trade-off's grid
    damper_points = 5                  # with limits.damper_coefficient
    max_travel = "15 mm"               # optional: choose the front's best design with travel <= this
    weights = { comfort = 1, road_holding = 1 }   # optional: the weighted rule (default 1 each)
    [road]
    class = "C"                        # ISO 8608
    speed = "20 m/s"
    points = 2000                      # frequencies of the RMS integrals
    [limits]
    damper_coefficient = ["0 N*s/m", "1500 N*s/m"]   # optional: a design variable (else the base's)

The objectives and the search are described in :mod:`airspring.design`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError, InputError
from ..config.keys import law_parameters
from ..config.spec import check_keys, choice, count, load_spec_file, quantity, read_spec
from ..model.components import AirSpring, Pipe, Reservoir
from ..model.suspension import Suspension

__all__ = ["DesignSpec", "ObjectiveOptions", "TradeoffOptions", "InfeasibleDesignError", "load_design_spec",
           "parse_design_spec", "OBJECTIVES", "SPACINGS", "TRADEOFF_OBJECTIVES"]

#: Objective kinds of ``[objective] kind``.
OBJECTIVES = ("transition", "road")
#: Grid spacings of ``[search] spacing``.
SPACINGS = ("log", "linear")
#: The quarter car's trade-off objectives of ``[objectives]``.
TRADEOFF_OBJECTIVES = ("comfort", "road_holding", "travel")
_TOP_KEYS = ("base", "title", "description", "mass", "limits", "pipes", "objective", "search", "objectives", "road",
             "valves", "cases")  # the last two: a network's (:mod:`.network_spec`)
_MASS_KEYS = ("range", "points", "values")
_LIMIT_KEYS = ("spring_volume", "reservoir_volume", "pressure", "transition_frequency", "damper_coefficient")
_OBJECTIVES_KEYS = TRADEOFF_OBJECTIVES + ("grid", "damper_points", "max_travel", "weights")
_ROAD_KEYS = ("class", "speed", "points")
_PIPE_KEYS = ("name",) + tuple(Pipe.KEYS)  # a pipe's geometry keys, as the flow laws declare them
_OBJECTIVE_KEYS = {"transition": ("kind", "band", "points"),
                   "road": ("kind", "band", "points", "road_class", "speed", "road_points")}
_SEARCH_KEYS = ("grid", "spacing", "refine")


class InfeasibleDesignError(ConfigError):
    """No design of the spec satisfies its limits (the message says which limit and why)."""


@dataclass(frozen=True)
class ObjectiveOptions:
    """What :func:`airspring.design.design` minimises.

    Attributes
    ----------
    kind : {"transition", "road"}
    band : tuple of float
        (fmin, fmax) [Hz] of the ideal-switching envelope RMS (tie-break and pair choice).
    points : int
        Log-spaced frequencies of the envelope.
    road_class : str or None
        ISO 8608 class ``"A"``-``"H"`` (road only).
    speed : float or None
        Vehicle speed [m/s] (road only).
    road_points : int
        Frequencies of the a_w integral (road only): a quarter log-spaced over the road's band,
        the rest log-spaced over the band of the resonances (where the light damping of extreme
        pipes needs them). With the default 2000 the trapezoidal rule is within 1e-4 of an
        adaptive quadrature for damping ratios above 0.005 (1e-5 typical); a nearly undamped pipe
        (damping ratio 1e-4, a peak narrower than the spacing) is underestimated by up to ~30 %,
        but its a_w is then ~20 times that of a well-damped pipe, so the ranking does not change.
    """

    kind: str = "transition"
    band: tuple[float, float] = (0.5, 7.0)
    points: int = 200
    road_class: str | None = None
    speed: float | None = None
    road_points: int = 2000

    @property
    def envelope_frequency(self) -> np.ndarray:
        """Frequencies of the envelope [Hz], log-spaced over ``band``."""
        return np.geomspace(self.band[0], self.band[1], self.points)


@dataclass(frozen=True)
class TradeoffOptions:
    """The quarter car's trade-off (``[objectives]``, ``[road]``, ``limits.damper_coefficient``).

    Attributes
    ----------
    objectives : tuple of str
        The objectives of the Pareto front, 2 or 3 of :data:`TRADEOFF_OBJECTIVES`.
    road_class : str
        ISO 8608 class ``"A"``-``"H"``.
    speed : float
        Vehicle speed [m/s].
    points : int
        Log-spaced frequencies of the RMS integrals over the road's band.
    grid : int
        Points per volume axis.
    damper : tuple of float or None
        (low, high) of the damper coefficient [N s/m]; None: the base's damper.
    damper_points : int
        Damper coefficients, linearly spaced over ``damper``.
    max_travel : float or None
        Choose among front designs with RMS travel <= this [m].
    weights : dict or None
        Weights of the weighted rule (objective name -> weight >= 0); None: 1 for each objective
        when ``max_travel`` is given, no choice otherwise.
    """

    objectives: tuple[str, ...]
    road_class: str
    speed: float
    points: int = 2000
    grid: int = 7
    damper: tuple[float, float] | None = None
    damper_points: int = 5
    max_travel: float | None = None
    weights: dict | None = None

    @property
    def chooses(self) -> bool:
        """Whether the spec picks one design of the front."""
        return self.max_travel is not None or self.weights is not None


@dataclass(frozen=True)
class DesignSpec:
    """A parsed, validated design spec (see the module docstring for the TOML format).

    Build it with :func:`load_design_spec` or :func:`parse_design_spec`.

    Attributes
    ----------
    base : Suspension
        The base suspension; its spring (area, lambda, kappa, z0, stroke; linear laws at z0) and
        gas are kept, its volumes and pipes are the design's.
    base_source : str
        ``base`` as written.
    masses : tuple of float
        Sprung masses [kg].
    spring_volume, reservoir_volume : tuple of float
        (low, high) limits of V_s, V_r [m^3].
    pressure : tuple of float or None
        (low, high) limits of the static gauge pressure [Pa].
    transition_frequency : tuple of float or None
        (low, high) limits of f_tr [Hz].
    pipes : tuple of Pipe
        The catalogue, sorted by the steady conductance at the base's static pressure (by C_r
        within one law), ascending.
    restrictions : tuple of float
        Their C_r [m^3/(Pa s)] with the base's gas.
    objective : ObjectiveOptions
    grid : int
        Grid points per volume axis.
    spacing : {"log", "linear"}
    refine : bool
    title, source, text : str
    tradeoff : TradeoffOptions or None
        The quarter car's comfort / road-holding / travel trade-off (None: no ``[objectives]``).
    """

    base: Suspension
    base_source: str
    masses: tuple[float, ...]
    spring_volume: tuple[float, float]
    reservoir_volume: tuple[float, float]
    pressure: tuple[float, float] | None
    transition_frequency: tuple[float, float] | None
    pipes: tuple[Pipe, ...]
    restrictions: tuple[float, ...]
    objective: ObjectiveOptions
    grid: int = 25
    spacing: str = "log"
    refine: bool = True
    title: str = ""
    source: str = "spec"
    text: str = ""
    tradeoff: TradeoffOptions | None = None

    @property
    def pairs(self) -> list[tuple[int, int]]:
        """Pipe pairs (i, j), i < j, as indices into :attr:`pipes` (i: the smaller C_r)."""
        n = len(self.pipes)
        return [(i, j) for i in range(n) for j in range(i + 1, n)]

    def axis(self, which: str, points: int | None = None) -> np.ndarray:
        """Grid values [m^3] of ``"spring_volume"`` or ``"reservoir_volume"``."""
        lo, hi = getattr(self, which)
        n = self.grid if points is None else points
        return np.geomspace(lo, hi, n) if self.spacing == "log" else np.linspace(lo, hi, n)

    @property
    def spring_volume_floor(self) -> float | None:
        """``kappa (z0 - min_height)`` [m^3]: a spring volume V_s at z0 at or below it vanishes inside
        the stroke (None: the base spring has no min_height)."""
        sp = self.base.spring
        return None if sp.min_height is None else sp.volume_slope * (sp.height - sp.min_height)

    def gauge_pressures(self) -> np.ndarray:
        """Static gauge pressure ``p_g = M g / A_s(z0)`` [Pa] at every mass."""
        return np.asarray(self.masses) * self.base.load.gravity / self.base.spring.area

    def suspension(self, spring_volume: float, reservoir_volume: float, mass: float,
                   pipes=None) -> Suspension:
        """The base with volumes V_s, V_r [m^3], sprung mass [kg] (pressure ``M g / A_s``) and
        ``pipes`` (default: the catalogue)."""
        spring = dataclasses.replace(self.base.spring, volume=float(spring_volume))
        s = self.base.replace(spring=spring, reservoir=Reservoir(float(reservoir_volume)),
                              pipes=tuple(self.pipes if pipes is None else pipes))
        return s.with_parameter("load.mass", float(mass))


def _table(data: dict, key: str, example: str) -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ConfigError(f"{key} = {value!r}: must be a table [{key}], e.g. {example}")
    return value


def _interval(value, kind: str, key: str, example: str, *, positive: bool = True) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ConfigError(f"{key} = {value!r}: must be [low, high], e.g. {example}")
    lo, hi = (quantity(v, kind, f"{key}[{i}]") for i, v in enumerate(value))
    if positive and not lo > 0:
        raise ConfigError(f"{key} = {value!r}: the low end must be > 0")
    if not lo < hi:
        raise ConfigError(f"{key} = {value!r}: need low < high")
    return lo, hi


def _linear_spring(spring: AirSpring) -> AirSpring:
    """The spring with its linear laws at z0 (a measured table replaced by its tangents there)."""
    if spring.table is None:
        return spring
    return AirSpring(height=spring.height, area=spring.area, area_slope=spring.area_slope,
                     volume=spring.volume, volume_slope=spring.volume_slope,
                     min_height=spring.min_height, max_height=spring.max_height)


def _masses(sec: dict) -> tuple[float, ...]:
    check_keys(sec, "mass", _MASS_KEYS)
    if "values" in sec:
        if "range" in sec or "points" in sec:
            raise ConfigError("mass: give values = [...] or range = [low, high] with points = N, not both")
        raw = sec["values"]
        if not isinstance(raw, list) or not raw:
            raise ConfigError(f"mass.values = {raw!r}: must be a non-empty list such as [\"80 kg\", \"200 kg\"]")
        values = [quantity(v, "mass", f"mass.values[{i}]") for i, v in enumerate(raw)]
        for i, v in enumerate(values):
            if not v > 0:
                raise ConfigError(f"mass.values[{i}] = {raw[i]!r}: must be > 0")
        if len(set(values)) != len(values):
            raise ConfigError(f"mass.values = {raw!r}: holds the same mass twice")
        return tuple(sorted(values))
    if "range" not in sec:
        raise ConfigError("mass: [mass] needs range = [low, high] (e.g. [\"80 kg\", \"200 kg\"]) "
                          "and points = N, or values = [...]")
    lo, hi = _interval(sec["range"], "mass", "mass.range", "[\"80 kg\", \"200 kg\"]")
    points = count(sec.get("points", 9), "mass.points", 2)
    return tuple(float(m) for m in np.linspace(lo, hi, points))


def _catalogue_law(entry: dict, key: str, base: Suspension):
    """(law name, law class, keys inherited) of a catalogue entry: its own ``law``, else the law of
    the base's first pipe (with that pipe's law keys as defaults), else the default law of a
    config's pipe (``pipe`` by diameter and length, ``laminar`` by restriction)."""
    from ..physics.flow import default_flow_law, flow_law

    template = base.pipes[0] if base.pipes else None
    name = entry.get("law")
    if name is not None and (not isinstance(name, str) or not name):
        raise ConfigError(f"{key}.law = {name!r}: must be the name of a registered flow law")
    if name is None:
        name = template.law if template is not None else default_flow_law("restriction" in entry)
    try:
        law = flow_law(name)
    except InputError as exc:
        raise ConfigError(f"{key}.law = {name!r}: {exc}") from None
    inherited = template.law_keys if template is not None and flow_law(template.law) is law else {}
    return name, law, inherited


def _catalogue(raw, base: Suspension) -> tuple[Pipe, ...]:
    if raw is None:
        pipes = base.pipes
        if len(pipes) < 2:
            raise ConfigError(f"pipes: no [[pipes]] catalogue and the base has {len(pipes)} pipe(s); "
                              "give at least 2 [[pipes]] entries { name, diameter, length } or { name, restriction }")
        return tuple(pipes)
    if not isinstance(raw, list) or not all(isinstance(p, dict) for p in raw):
        raise ConfigError(f"pipes = {raw!r}: must be an array of tables [[pipes]] with name = \"...\", "
                          "diameter = \"3 mm\", length = \"1 m\" (or restriction = \"1e-7 m^3/(Pa*s)\")")
    if len(raw) < 2:
        raise ConfigError(f"pipes: the catalogue has {len(raw)} pipe; the switching strategy needs at least 2")
    out, names = [], set()
    for i, entry in enumerate(raw):
        key = f"pipes[{i}]"
        law_name, law, inherited = _catalogue_law(entry, key, base)
        check_keys(entry, key, _PIPE_KEYS + ("law",) + tuple(law.parameters))
        name = entry.get("name")
        if not isinstance(name, str) or not name.strip():
            raise ConfigError(f"{key}.name = {name!r}: must be a non-empty string such as \"d3-l1m\"")
        if name in names:
            raise ConfigError(f"{key}.name = {name!r}: pipe names must be unique")
        names.add(name)
        vals = {k: quantity(entry[k], p.unit, f"{key}.{k}") for k, p in Pipe.KEYS.items() if k in entry}
        params = {**inherited, **law_parameters(entry, key, law)}
        try:
            out.append(Pipe(name=name, law=law_name, parameters=params, **vals))
        except InputError as exc:
            whose = "the base's" if "law" not in entry and base.pipes else "given" if "law" in entry else "the default"
            raise ConfigError(f"{key} ({name}): {exc} (flow law {law_name!r}, {whose}; its own keys: "
                              f"{', '.join(sorted(law.parameters)) or 'none'})") from None
    return tuple(out)


def _road(sec: dict, where: str, class_key: str, needs: str) -> tuple[str, float]:
    """(ISO 8608 class letter, speed [m/s]) of ``sec[class_key]`` and ``sec["speed"]``."""
    from ..signals.road import ROAD_CLASSES

    if class_key not in sec:
        raise ConfigError(f"{where}.{class_key} is missing: {needs} needs an ISO 8608 class, "
                          f"one of {', '.join(ROAD_CLASSES)}")
    rc = sec[class_key]
    letter = rc.strip().upper() if isinstance(rc, str) else None
    if letter not in ROAD_CLASSES:
        raise ConfigError(f"{where}.{class_key} = {rc!r}: must be one of {', '.join(ROAD_CLASSES)} "
                          "(ISO 8608, A very good to H very poor)")
    if "speed" not in sec:
        raise ConfigError(f"{where}.speed is missing: {needs} needs the vehicle speed, e.g. \"20 m/s\"")
    speed = quantity(sec["speed"], "velocity", f"{where}.speed")
    if not speed > 0:
        raise ConfigError(f"{where}.speed = {sec['speed']!r}: must be > 0")
    return letter, speed


def _tradeoff(data: dict, limits: dict, base: Suspension) -> TradeoffOptions | None:
    """The trade-off options of ``[objectives]``, ``[road]`` and ``limits.damper_coefficient``."""
    example = "{ comfort = true, road_holding = true, travel = true }"
    if "objectives" not in data:
        for key, where in (("road", "[road]"), ("damper_coefficient", "limits.damper_coefficient")):
            if key in (data if key == "road" else limits):
                raise ConfigError(f"{where} is given without [objectives]: it belongs to the quarter car's "
                                  f"trade-off; add [objectives] {example} or remove it")
        return None
    sec = _table(data, "objectives", example)
    check_keys(sec, "objectives", _OBJECTIVES_KEYS)
    if base.wheel is None:
        raise ConfigError(f"[objectives]: the comfort / road-holding / travel trade-off needs a quarter car, but "
                          f"base = {data['base']!r} has no [wheel] (mass, tyre_stiffness); use a config with "
                          "[wheel], e.g. examples/quarter_car.toml")
    chosen = []
    for name in TRADEOFF_OBJECTIVES:
        v = sec.get(name, False)
        if not isinstance(v, bool):
            raise ConfigError(f"objectives.{name} = {v!r}: must be true or false")
        if v:
            chosen.append(name)
    if len(chosen) < 2:
        raise ConfigError(f"[objectives]: {len(chosen)} objective(s) set ({', '.join(chosen) or 'none'}); a trade-off "
                          f"needs 2 or 3 of {', '.join(TRADEOFF_OBJECTIVES)} = true")
    road = _table(data, "road", "{ class = \"C\", speed = \"20 m/s\" }")
    check_keys(road, "road", _ROAD_KEYS)
    letter, speed = _road(road, "road", "class", "[objectives]")
    points = count(road.get("points", 2000), "road.points", 16)
    grid = count(sec.get("grid", 7), "objectives.grid", 1)
    damper = None
    if "damper_coefficient" in limits:
        damper = _interval(limits["damper_coefficient"], "damping", "limits.damper_coefficient",
                           "[\"0 N*s/m\", \"1500 N*s/m\"]", positive=False)
        if damper[0] < 0:
            raise ConfigError(f"limits.damper_coefficient = {limits['damper_coefficient']!r}: must be >= 0")
    damper_points = count(sec.get("damper_points", 5), "objectives.damper_points", 1)
    max_travel = None
    if "max_travel" in sec:
        max_travel = quantity(sec["max_travel"], "length", "objectives.max_travel")
        if not max_travel > 0:
            raise ConfigError(f"objectives.max_travel = {sec['max_travel']!r}: must be > 0 (an RMS travel)")
    weights = None
    if "weights" in sec:
        raw = sec["weights"]
        if not isinstance(raw, dict) or not raw:
            raise ConfigError(f"objectives.weights = {raw!r}: must be a table such as {{ comfort = 1, road_holding = 1 }}")
        weights = {}
        for k, w in raw.items():
            if k not in chosen:
                raise ConfigError(f"objectives.weights.{k}: not an objective of the trade-off; allowed: "
                                  f"{', '.join(chosen)}")
            if isinstance(w, bool) or not isinstance(w, (int, float)) or not w >= 0 or not math.isfinite(w):
                raise ConfigError(f"objectives.weights.{k} = {w!r}: must be a number >= 0")
            weights[k] = float(w)
        if not any(weights.values()):
            raise ConfigError(f"objectives.weights = {raw!r}: at least one weight must be > 0")
    return TradeoffOptions(objectives=tuple(chosen), road_class=letter, speed=speed, points=points, grid=grid,
                           damper=damper, damper_points=damper_points, max_travel=max_travel, weights=weights)


def _objective(sec: dict) -> ObjectiveOptions:
    kind = choice(sec.get("kind", "transition"), "objective.kind", OBJECTIVES)
    check_keys(sec, "objective", _OBJECTIVE_KEYS[kind])
    band = (0.5, 7.0)
    if "band" in sec:
        band = _interval(sec["band"], "frequency", "objective.band", "[\"0.5 Hz\", \"7 Hz\"]")
    points = count(sec.get("points", 200), "objective.points", 2)
    if kind == "transition":
        return ObjectiveOptions(kind, band, points)
    letter, speed = _road(sec, "objective", "road_class", "kind = \"road\"")
    road_points = count(sec.get("road_points", 2000), "objective.road_points", 16)
    return ObjectiveOptions(kind, band, points, letter, speed, road_points)


def parse_design_spec(text: str, *, source: str = "spec", base_dir: str | Path | None = None):
    """Parse and validate the TOML text of a design spec.

    Parameters
    ----------
    text : str
        The TOML of the design spec: ``base``, ``[mass]``, ``[limits]``, ``[[pipes]]``, ``[objective]``,
        ``[search]`` (see the module docstring).
    source : str
        Name for messages (the file name).
    base_dir : str or Path, optional
        Folder against which a relative ``base`` path is resolved (:func:`load_design_spec`: the spec's).

    Raises
    ------
    ConfigError
        On any error, naming the key, the value and what is allowed.

    Returns
    -------
    DesignSpec, or NetworkDesignSpec for a base with a network ([chambers.*], [connections.*]:
    :func:`~airspring.design.network_spec.parse_network_spec`).
    """
    data, base, _ = read_spec(text, source, base_dir, _TOP_KEYS)
    if base.network is not None or "cases" in data or "valves" in data:
        from .network_spec import parse_network_spec

        return parse_network_spec(data, base, source=source, text=text)
    base = base.replace(spring=_linear_spring(base.spring))
    title = data.get("title", "")

    if "mass" not in data:
        raise ConfigError(f"{source}: [mass] is missing: give range = [\"80 kg\", \"200 kg\"] and points = 9")
    masses = _masses(_table(data, "mass", "{ range = [\"80 kg\", \"200 kg\"], points = 9 }"))

    limits = _table(data, "limits", "[limits] spring_volume = [\"0.5 L\", \"1.2 L\"]")
    check_keys(limits, "limits", _LIMIT_KEYS)
    for key, example in (("spring_volume", "[\"0.5 L\", \"1.2 L\"]"), ("reservoir_volume", "[\"0.5 L\", \"4 L\"]")):
        if key not in limits:
            raise ConfigError(f"limits.{key} is missing: give the search range, e.g. {key} = {example}")
    vs = _interval(limits["spring_volume"], "volume", "limits.spring_volume", "[\"0.5 L\", \"1.2 L\"]")
    vr = _interval(limits["reservoir_volume"], "volume", "limits.reservoir_volume", "[\"0.5 L\", \"4 L\"]")
    pressure = ftr = None
    if "pressure" in limits:
        pressure = _interval(limits["pressure"], "pressure", "limits.pressure", "[\"0.5 bar\", \"6 bar\"]")
    if "transition_frequency" in limits:
        ftr = _interval(limits["transition_frequency"], "frequency", "limits.transition_frequency",
                        "[\"1 Hz\", \"4 Hz\"]")

    pipes = _catalogue(data.get("pipes"), base)
    cr = [_restriction(p, base) for p in pipes]
    # by the steady conductance at the base's static pressure (C_r within one law; across laws
    # the flow each pipe passes); where a law gives none, the catalogue's order
    g = [_conductance(p, base) for p in pipes]
    order = np.argsort(g, kind="stable") if np.all(np.isfinite(g)) else np.arange(len(pipes))
    pipes = tuple(pipes[k] for k in order)
    cr = tuple(float(cr[k]) for k in order)

    objective = _objective(_table(data, "objective", "{ kind = \"transition\" }"))
    search = _table(data, "search", "{ grid = 25 }")
    check_keys(search, "search", _SEARCH_KEYS)
    grid = count(search.get("grid", 25), "search.grid", 2)
    spacing = choice(search.get("spacing", "log"), "search.spacing", SPACINGS)
    refine = search.get("refine", True)
    if not isinstance(refine, bool):
        raise ConfigError(f"search.refine = {refine!r}: must be true or false")
    tradeoff = _tradeoff(data, limits, base)
    return DesignSpec(base=base, base_source=data["base"], masses=masses, spring_volume=vs,
                      reservoir_volume=vr, pressure=pressure, transition_frequency=ftr, pipes=pipes,
                      restrictions=cr, objective=objective, grid=grid, spacing=spacing, refine=refine,
                      title=title, source=source, text=text, tradeoff=tradeoff)


def _restriction(pipe: Pipe, base: Suspension) -> float:
    """C_r of a catalogue pipe [m^3/(Pa s)] (restriction, eq. 14, or the equivalent one of its law)."""
    from ..model.linear import equivalent_restriction

    try:
        return equivalent_restriction(pipe, base)
    except InputError:
        return float("nan")


def _conductance(pipe: Pipe, base: Suspension) -> float:
    """The steady small-signal conductance G(0) [kg/(s Pa)] of a catalogue pipe at the base's
    static pressure (:func:`~airspring.model.linear.conductance_response`); NaN if it has none."""
    from ..model.linear import conductance_response

    try:
        return float(conductance_response(pipe, base.gas, base.static_pressure, 0.0, symmetric=False).real)
    except (InputError, ValueError, np.linalg.LinAlgError):
        return float("nan")


def load_design_spec(path: str | Path) -> DesignSpec:
    """Read a design spec file (TOML); a relative ``base`` path is taken from the spec's folder."""
    return load_spec_file(path, "design spec", parse_design_spec)
