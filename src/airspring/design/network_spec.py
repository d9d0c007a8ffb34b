"""The design spec of a network (a base config with ``[chambers.*]``/``[connections.*]``): its
design variables, the valves its schedule switches and its operating cases (units read here only;
inside, all is SI).

::

    base = "../three_chamber_mass.toml"
    title = "..."
    [limits]                                   # the design variables: any named parameter of the
    "chambers.small.volume" = ["0.5 L", "4 L"] # network (chamber volumes, connection sizes, a
    "connections.valve_small.diameter" = ["3 mm", "12 mm"]   # flow law's key, a spring's key)
    [valves]
    switch = ["valve_small", "valve_large"]    # the valves of the schedule (default: every connection)
    [[cases]]                                  # the operating cases, one valve state each
    name = "swell"
    frequency = "0.8 Hz"                       # |T| = |X/Y| on the mass rig at f
    [[cases]]
    name = "rough"
    band = ["2 Hz", "8 Hz"]                    # RMS |T| over the band (log-spaced, objective.points)
    [[cases]]
    name = "comfort"
    mass = "1800 kg"                           # any case: its sprung mass (default the base's load)
    natural_frequency = "1.2 Hz"               # |f_n / target - 1|, f_n = sqrt(K / M) / (2 pi)
    # stiffness = "130 kN/m"                   # |K / target - 1|, K the static stiffness
    [objective]
    combine = "max"                            # the worst case over the cases, or "sum"
    points = 60                                # frequencies of a band's RMS
    band = ["0.3 Hz", "10 Hz"]                 # where the report finds each state's band (lower envelope)
    [search]
    grid = 5                                   # start grid: points per variable (log or linear: the parameter's scale)
    refine = true                              # Nelder-Mead from the grid's best
    max_evaluations = 600

The search is :func:`airspring.design.network_search.network_design`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, InputError
from ..config.spec import check_keys, choice, count, quantity
from ..model.suspension import Suspension

__all__ = ["NetworkDesignSpec", "Variable", "Case", "parse_network_spec", "NETWORK_KEYS", "CASE_KINDS", "COMBINE"]

#: The top-level keys of a network design spec.
NETWORK_KEYS = ("base", "title", "description", "limits", "valves", "cases", "objective", "search")
#: What a case asks: ``|T|`` at a frequency, its RMS over a band, a target natural frequency or stiffness.
CASE_KINDS = ("frequency", "band", "natural_frequency", "stiffness")
#: How the cases' objectives combine into the search's objective.
COMBINE = ("max", "sum")
_CASE_KEYS = ("name", "mass") + CASE_KINDS
_OBJECTIVE_KEYS = ("combine", "points", "band")
_SEARCH_KEYS = ("grid", "refine", "max_evaluations")
#: The most start-grid points (the grid per variable shrinks to stay under it).
MAX_GRID = 729


@dataclass(frozen=True)
class Variable:
    """A continuous design variable: a named parameter (:meth:`Suspension.parameters`) and its
    search range.

    Attributes
    ----------
    name : str
        Its parameter name (``chambers.small.volume``).
    unit : str
        Its kind of quantity.
    low, high : float
        The range [SI].
    log : bool
        Searched on a log scale (the parameter's scale, with ``low > 0``).
    """

    name: str
    unit: str
    low: float
    high: float
    log: bool

    def value(self, u: float) -> float:
        """The value [SI] at the normalised coordinate ``u`` in [0, 1]."""
        u = min(max(float(u), 0.0), 1.0)
        if self.log:
            return float(math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low))))
        return float(self.low + u * (self.high - self.low))


@dataclass(frozen=True)
class Case:
    """An operating case of the design, for which the schedule picks one valve state.

    Attributes
    ----------
    name : str
    kind : {"frequency", "band", "natural_frequency", "stiffness"}
    mass : float or None
        Sprung mass [kg] (the static pressure ``M g / A_s``); None: the base's load as given (a
        stiffness case on a base with ``load.pressure`` only).
    frequency : float or None
        [Hz] (kind "frequency").
    band : tuple of float or None
        (low, high) [Hz] (kind "band").
    target : float or None
        The target natural frequency [Hz] or static stiffness [N/m].
    """

    name: str
    kind: str
    mass: float | None
    frequency: float | None = None
    band: tuple[float, float] | None = None
    target: float | None = None

    @property
    def transmits(self) -> bool:
        """Whether the case is a transmissibility (mass rig) case."""
        return self.kind in ("frequency", "band")

    def describe(self) -> str:
        """``"|T| at 0.8 Hz"``, ``"RMS |T| over 2-8 Hz"``, ``"f_n = 1.2 Hz"``, ``"K = 130 kN/m"``."""
        if self.kind == "frequency":
            return f"|T| at {self.frequency:.4g} Hz"
        if self.kind == "band":
            return f"RMS |T| over {self.band[0]:.4g}-{self.band[1]:.4g} Hz"
        if self.kind == "natural_frequency":
            return f"f_n = {self.target:.4g} Hz"
        return f"K = {self.target / 1e3:.5g} kN/m"


@dataclass(frozen=True)
class NetworkDesignSpec:
    """A parsed, validated network design spec (the module docstring has the TOML format).

    Attributes
    ----------
    base : Suspension
        The base (a network).
    base_source : str
    variables : tuple of Variable
    valves : tuple of str
        The connections the schedule switches open or closed (empty: the config's valves, one state).
    cases : tuple of Case
    combine : {"max", "sum"}
    points : int
        Log-spaced frequencies of a band case's RMS.
    band : tuple of float
        (low, high) [Hz] of the report's lower envelope and crossings.
    grid : int
        Start-grid points per variable.
    refine : bool
    max_evaluations : int
        Of the Nelder-Mead refinement.
    title, source, text : str
    """

    base: Suspension
    base_source: str
    variables: tuple[Variable, ...]
    valves: tuple[str, ...]
    cases: tuple[Case, ...]
    combine: str = "max"
    points: int = 60
    band: tuple[float, float] = (0.3, 10.0)
    grid: int = 5
    refine: bool = True
    max_evaluations: int = 600
    title: str = ""
    source: str = "spec"
    text: str = ""

    @property
    def positions(self) -> dict:
        """The valve states ``{name: {connection: open factor}}``
        (:func:`airspring.solvers.switching.network_positions` of :attr:`valves`; ``{"as given": {}}``
        without any: the config's valves)."""
        from ..solvers.switching import network_positions

        if not self.valves:
            return {"as given": {}}
        return network_positions(self.base, list(self.valves))

    @property
    def masses(self) -> tuple:
        """The cases' different masses [kg], ascending (None, the base's load by its pressure, first)."""
        return tuple(sorted({c.mass for c in self.cases}, key=lambda m: (m is not None, m or 0.0)))

    def suspension(self, values: dict, mass: float | None = None) -> Suspension:
        """The base with the variables' ``values`` ``{name: SI}`` and sprung mass [kg] (default the
        base's; another mass sets the static pressure ``M g / A_s``)."""
        s = self.base
        for name, v in values.items():
            s = s.with_parameter(name, float(v))
        return s if mass is None or mass == s.load.mass else s.with_parameter("load.mass", float(mass))

    def values(self, u) -> dict:
        """``{name: SI}`` at normalised coordinates ``u`` (one per variable, in [0, 1])."""
        return {v.name: v.value(x) for v, x in zip(self.variables, np.atleast_1d(u))}


def _flatten(table: dict, prefix: str = "") -> dict:
    """``{"chambers": {"small": {"volume": [...]}}}`` -> ``{"chambers.small.volume": [...]}``."""
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _interval(raw, kind: str, key: str, example: str) -> tuple[float, float]:
    if not isinstance(raw, list) or len(raw) != 2:
        raise ConfigError(f"{key} = {raw!r}: must be [low, high], e.g. {example}")
    lo, hi = (quantity(v, kind, f"{key}[{i}]") for i, v in enumerate(raw))
    if not lo < hi:
        raise ConfigError(f"{key} = {raw!r}: need low < high")
    return lo, hi


def _variable(name: str, raw, base: Suspension, valves) -> Variable:
    key = f"limits.{name}"
    if name.split(".")[0] == "load":
        raise ConfigError(f"{key}: the load is not a design variable; give each case's mass in [[cases]] mass = ...")
    try:
        p = base.parameters()[name]
    except InputError as exc:
        raise ConfigError(f"{key}: {exc}") from None
    parts = name.split(".")
    if parts[0] == "connections" and parts[-1] == "open" and parts[1] in valves:
        raise ConfigError(f"{key}: valve {parts[1]!r} is switched by the schedule (valves.switch); a proportional "
                          "valve as a design variable must be left out of valves.switch")
    lo, hi = _interval(raw, p.unit, key, "[\"0.5 L\", \"4 L\"]")
    lim = p.limit
    if lim is not None:
        below = lo <= lim.lo if lim.lo_open else lo < lim.lo
        if below or hi > lim.hi:
            raise ConfigError(f"{key} = {raw!r}: outside the limits of {name}, {lim.text()} ({lim.what})")
    for v in (lo, hi):
        try:
            base.with_parameter(name, v)
        except InputError as exc:
            raise ConfigError(f"{key} = {raw!r}: {exc}") from None
    return Variable(name, p.unit, lo, hi, bool(p.log and lo > 0))


def _case(i: int, entry, base: Suspension) -> Case:
    key = f"cases[{i}]"
    if not isinstance(entry, dict):
        raise ConfigError(f"{key} = {entry!r}: must be a table with name = \"...\" and one of "
                          f"{', '.join(CASE_KINDS)}")
    check_keys(entry, key, _CASE_KEYS)
    name = entry.get("name", f"case{i + 1}")
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"{key}.name = {name!r}: must be a non-empty string")
    kinds = [k for k in CASE_KINDS if k in entry]
    if len(kinds) != 1:
        raise ConfigError(f"{key} ({name}): give exactly one of {', '.join(CASE_KINDS)}"
                          + (f" (found {', '.join(kinds)})" if kinds else ""))
    kind = kinds[0]
    mass = None if base.load.mass is None else float(base.load.mass)
    if "mass" in entry:
        mass = quantity(entry["mass"], "mass", f"{key}.mass")
        if not mass > 0:
            raise ConfigError(f"{key}.mass = {entry['mass']!r}: must be > 0")
    if mass is None and kind != "stiffness":
        raise ConfigError(f"{key} ({name}): {kind} needs a sprung mass, and the base gives load.pressure only: "
                          "give the case's mass = \"...\" (or load.mass in the base)")
    raw = entry[kind]
    if kind == "band":
        band = _interval(raw, "frequency", f"{key}.band", "[\"2 Hz\", \"8 Hz\"]")
        if not band[0] > 0:
            raise ConfigError(f"{key}.band = {raw!r}: the low end must be > 0")
        return Case(name, kind, mass, band=band)
    unit = {"frequency": "frequency", "natural_frequency": "frequency", "stiffness": "stiffness"}[kind]
    v = quantity(raw, unit, f"{key}.{kind}")
    if not (math.isfinite(v) and v > 0):
        raise ConfigError(f"{key}.{kind} = {raw!r}: must be > 0")
    if kind == "frequency":
        return Case(name, kind, mass, frequency=v)
    return Case(name, kind, mass, target=v)


def _check_rigs(cases, base: Suspension) -> None:
    """Each case's rig linearizes on the base (the mass rig for |T|, the stiffness rig for K), or
    a :class:`ConfigError` naming the case (a network of several springs has the stiffness rig only)."""
    from ..model.linearize import linearize

    done = set()
    for i, c in enumerate(cases):
        rig = "mass" if c.transmits else "stiffness"
        if (c.mass, rig) in done:
            continue
        done.add((c.mass, rig))
        s = base if c.mass is None or c.mass == base.load.mass else base.with_parameter("load.mass", c.mass)
        try:
            linearize(s, rig)
        except (InputError, ValueError, np.linalg.LinAlgError) as exc:
            raise ConfigError(f"cases[{i}] ({c.name}): {c.describe()} needs the {rig} rig of the base: {exc}") from None


def _valves(sec: dict, base: Suspension) -> tuple[str, ...]:
    check_keys(sec, "valves", ("switch",))
    names = [c.name for c in base.network.connections]
    raw = sec.get("switch", names)
    if not isinstance(raw, list) or not all(isinstance(v, str) for v in raw):
        raise ConfigError(f"valves.switch = {raw!r}: must be a list of connection names, e.g. {names!r}")
    for v in raw:
        if v not in names:
            raise ConfigError(f"valves.switch: {v!r}: no such connection; connections: {', '.join(names) or 'none'}")
    if len(set(raw)) != len(raw):
        raise ConfigError(f"valves.switch = {raw!r}: names a connection twice")
    if len(raw) > 6:
        raise ConfigError(f"valves.switch = {raw!r}: {len(raw)} valves are {2 ** len(raw)} states; at most 6 valves")
    return tuple(raw)


def _table(data: dict, key: str) -> dict:
    v = data.get(key, {})
    if not isinstance(v, dict):
        raise ConfigError(f"{key} = {v!r}: must be a table [{key}]")
    return v


def parse_network_spec(data: dict, base: Suspension, *, source: str = "spec", text: str = "") -> NetworkDesignSpec:
    """A network design spec from its TOML data (already read, its ``base`` resolved to ``base``).

    Raises
    ------
    ConfigError
        On any error, naming the key, the value and what is allowed (an unknown chamber or
        connection, a range outside the parameter's limits, a case without its target...).
    """
    for key in ("mass", "pipes", "objectives", "road"):
        if key in data and base.network is not None:
            raise ConfigError(f"{source}: [{key}] belongs to the two-volume design (a base without a network); a "
                              "network's design gives each case its mass ([[cases]] mass = \"1800 kg\") and sizes its "
                              "connections in [limits] (\"connections.NAME.diameter\" = [...])")
    check_keys(data, "", NETWORK_KEYS)
    if base.network is None:
        raise ConfigError(f"{source}: base = {data.get('base')!r} has no network ([chambers.*], [connections.*]); "
                          "[valves] and [[cases]] design a network")
    valves = _valves(_table(data, "valves"), base)
    limits = _flatten(_table(data, "limits"))
    if not limits:
        raise ConfigError(f"{source}: [limits] names no design variable; give e.g. "
                          "\"chambers.small.volume\" = [\"0.5 L\", \"4 L\"]")
    variables = tuple(_variable(name, raw, base, valves) for name, raw in limits.items())
    raw_cases = data.get("cases")
    if not isinstance(raw_cases, list) or not raw_cases:
        raise ConfigError(f"{source}: [[cases]] is missing: give at least one case, e.g. [[cases]] name = \"swell\", "
                          "frequency = \"0.8 Hz\" (or band = [...], natural_frequency = ..., stiffness = ...)")
    cases = tuple(_case(i, e, base) for i, e in enumerate(raw_cases))
    seen = set()
    for i, c in enumerate(cases):
        if c.name in seen:
            raise ConfigError(f"cases[{i}].name = {c.name!r}: case names must be unique")
        seen.add(c.name)
    _check_rigs(cases, base)
    obj = _table(data, "objective")
    check_keys(obj, "objective", _OBJECTIVE_KEYS)
    combine = choice(obj.get("combine", "max"), "objective.combine", COMBINE)
    points = count(obj.get("points", 60), "objective.points", 4)
    band = (0.3, 10.0)
    if "band" in obj:
        band = _interval(obj["band"], "frequency", "objective.band", "[\"0.3 Hz\", \"10 Hz\"]")
        if not band[0] > 0:
            raise ConfigError(f"objective.band = {obj['band']!r}: the low end must be > 0")
    search = _table(data, "search")
    check_keys(search, "search", _SEARCH_KEYS)
    grid = count(search.get("grid", 5), "search.grid", 2)
    refine = search.get("refine", True)
    if not isinstance(refine, bool):
        raise ConfigError(f"search.refine = {refine!r}: must be true or false")
    max_evaluations = count(search.get("max_evaluations", 600), "search.max_evaluations", 10)
    return NetworkDesignSpec(base=base, base_source=data["base"], variables=variables, valves=valves, cases=cases,
                             combine=combine, points=points, band=band, grid=grid, refine=refine,
                             max_evaluations=max_evaluations, title=data.get("title", ""), source=source, text=text)
