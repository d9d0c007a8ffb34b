"""Configuration files and presets -> a validated :class:`~airspring.model.suspension.Suspension`.

The only place that reads config files. A config is TOML; every dimensional value is a string with
units (``"130 mm"``), converted to SI on load. Unknown keys, wrong units and non-physical values
raise :class:`~airspring.errors.ConfigError` naming the key, the value and what is allowed.

The spring is the user's hardware and has no default: ``spring.height``, ``spring.volume`` and
``spring.area_slope`` (or a ``spring.characterization`` CSV) must be given, and a spring without
``min_height``/``max_height`` has no stroke limits (a characterization: its measured range). The
paper's rig is the preset ``nieto2008`` (``airspring presets show nieto2008``), not a default.

Of ``load.mass``, ``load.pressure`` and ``spring.area`` any two fix the third through
``p_g A_s = M g``; three that disagree by more than 0.5 % are an error. Without ``load.mass`` (the
stiffness rig) both ``load.pressure`` and ``spring.area`` must be given. Only the physical
constants of the gas and gravity have defaults (:data:`SCHEMA`).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

from .. import checks
from ..model.components import AirSpring, SpringTable
from ..model.parameters import COMPONENTS, Derived
from ..errors import ConfigError, InputError
from ..io.files import MAX_CONFIG_BYTES, input_stat, read_csv_columns, read_text
from .keys import build as _build, law_parameters, required_of, schema_of, unknown_key
from . import toml_writer
from ..physics.chambers import chamber_law
from ..physics.flow import default_flow_law, flow_law
from ..physics.registry import key_fields
from ..model.suspension import EQUILIBRIUM_TOLERANCE, Suspension
from ..model.vehicle import FORCE_SLOTS
from ..units import to_si

__all__ = ["load_config", "parse_config", "list_presets", "preset_text", "config_text", "spring_to_toml", "SCHEMA"]

#: The component of each table; its dataclass declares the table's keys once
#: (:func:`~airspring.physics.registry.key`), and what follows is derived from them.
#: (:data:`airspring.model.parameters.COMPONENTS` holds every table's class.)
CONFIG_TABLES = ("spring", "reservoir", "pipe", "gas", "load")
#: Every accepted key: section -> key -> (kind of quantity, default as written in a config).
SCHEMA: Mapping[str, dict[str, tuple[str, object]]] = Derived(lambda: {t: schema_of(COMPONENTS[t])
                                                                       for t in CONFIG_TABLES})
#: What each required key is, with an example, for the message when it is missing.
REQUIRED: Mapping[str, tuple[str, str]] = Derived(lambda: {k: v for t in CONFIG_TABLES
                                                           for k, v in required_of(COMPONENTS[t]).items()})
#: What gives A_s(z) and V_s(z) instead of the linear laws.
_TABLE_HINT = ("or spring.characterization, a CSV of A_s(z) and V_s(z), or spring.chart, a catalogue's static chart "
               "(force and volume against height at several pressures)")
#: Keys of [spring] that name a file giving A_s(z) and V_s(z) instead of the linear laws.
_TABLE_KEYS = ("characterization", "chart")
TOP_LEVEL = {"spring", "reservoir", "pipe", "pipes", "gas", "load", "title", "description", "wheel", "damper", "stops",
             "levelling", "chambers", "connections"}
PRESET_PACKAGE = "airspring.config.presets"


def _unknown(key: str, valid) -> ConfigError:
    return unknown_key(key, sorted(valid))


def _section(data: dict, name: str, source: str, law=None, keys=None) -> dict:
    """The table ``name`` of ``data``, its keys checked against the schema and a law's own keys
    (``keys``: which of the law's, default its :attr:`parameters`)."""
    sec = data.get(name, {}) if "." not in name else data["pipes"][name.split(".", 1)[1]]
    if not isinstance(sec, dict):
        raise ConfigError(f"{source}: {name} must be a table [{name}], got {sec!r}")
    valid = set(SCHEMA["pipe" if name.startswith("pipes.") else name])
    own = {} if law is None else law.parameters if keys is None else keys
    valid |= set(own)
    if name == "spring":  # [spring.friction], [spring.rubber]: read by vehicle_config.parse_vehicle
        valid |= set(FORCE_SLOTS) | {"chart"}  # spring.chart: read by _chart_table
    for k in sec:
        if k not in valid:
            err = _unknown(f"{name}.{k}", valid)
            owners = _chamber_key_owners(name, k) if name in ("gas", "spring", "reservoir") else []
            if law is not None and law.kind == "flow law":
                adds = sorted(set(own) - set(SCHEMA["pipe"]))  # the geometry keys are the table's own
                err = ConfigError(f"{err} ({law.kind} {law.name!r} adds: "
                                  f"{', '.join(adds) or 'none'}{_other_laws(k, law)})")
            elif law is not None and (own or owners):
                err = ConfigError(f"{err} ({law.kind} {law.name!r} adds: {', '.join(sorted(own)) or 'none'})")
            if owners:
                err = ConfigError(f"{err}; {name}.{k} is a key of chamber law {' and '.join(map(repr, owners))}: "
                                  f"choose it with gas.thermal")
            raise err
    return sec


def _chamber_key_owners(table: str, key: str) -> list[str]:
    """The registered chamber laws that take ``key`` in ``table`` (gas, spring, reservoir)."""
    from ..physics.chambers import CHAMBER_LAWS

    out = []
    for nm in CHAMBER_LAWS.names():
        law = CHAMBER_LAWS.get(nm)
        if key in (law.parameters if table == "gas" else law.chamber_parameters):
            out.append(nm)
    return out


def _other_laws(key: str, law) -> str:
    """``"; 'key' is a key of flow law 'a', 'b'"`` when other registered flow laws take ``key``."""
    if law.kind != "flow law":
        return ""
    from ..physics.flow import FLOW_LAWS

    others = [n for n in FLOW_LAWS.names() if key in FLOW_LAWS.get(n).parameters]
    return f"; {key!r} is a key of flow law {', '.join(map(repr, others))}" if others else ""


def _law(data: dict, name: str, key: str, lookup):
    """The law class a table names with ``key`` (``[pipe] law``, ``[gas] thermal``); None: default."""
    sec = data.get(name, {}) if "." not in name else data["pipes"][name.split(".", 1)[1]]
    given = sec.get(key) if isinstance(sec, dict) else None
    if given is not None and not isinstance(given, str):
        raise ConfigError(f"{name}.{key} = {given!r}: must be the name of a registered law")
    try:
        return lookup(given)
    except InputError as exc:
        raise ConfigError(f"{name}.{key} = {given!r}: {exc}") from None


def _default_chamber_law(data: dict):
    """The chamber law a config without ``gas.thermal`` gets (by its ``gas.polytropic_index``)."""
    from ..physics.chambers import default_chamber_law

    gsec = data.get("gas", {})
    try:
        n = to_si(gsec.get("polytropic_index", 1.0), "dimensionless", name="gas.polytropic_index")
    except (InputError, AttributeError):
        return None
    return chamber_law(default_chamber_law(n))


def _value(sec: dict, section: str, key: str, *, default: bool = True):
    kind, dflt = SCHEMA["pipe" if section.startswith("pipes.") else section][key]
    raw = sec.get(key, dflt if default else None)
    if raw is None:
        return None
    try:
        return to_si(raw, kind, name=f"{section}.{key}")
    except InputError as exc:
        raise ConfigError(str(exc)) from None


def _values(table: str, sec: dict, section: str) -> dict:
    """The quantities the component of ``table`` declares, read from its table ``section``, in SI
    by field name (a key absent: its default as written, or None); names and paths (``law``,
    ``characterization``) are read by the caller."""
    fields = key_fields(COMPONENTS[table])
    return {fields.get(k, k): _value(sec, section, k) for k, (kind, _) in SCHEMA[table].items()
            if kind not in ("name", "path")}


def _missing(keys, note: str = "") -> ConfigError:
    """The error for required keys not given: each named, with what it is and an example."""
    parts = [f"{k} is missing: give {REQUIRED[k][0]}, e.g. \"{REQUIRED[k][1]}\"" for k in keys]
    return ConfigError("; ".join(parts) + (f" ({note})" if note else ""))


def parse_config(data: dict, *, source: str = "config", base_dir: Path | None = None) -> Suspension:
    """Build a suspension from a parsed TOML mapping.

    Parameters
    ----------
    data : dict
        The TOML content.
    source : str
        Name of the file or preset, for messages.
    base_dir : Path, optional
        Folder against which relative paths (``spring.characterization``) are resolved.

    Returns
    -------
    Suspension

    Raises
    ------
    ConfigError
    """
    for k in data:
        if k not in TOP_LEVEL:
            raise _unknown(k, TOP_LEVEL)
    if "pipe" in data and "pipes" in data:
        raise ConfigError(f"{source}: give either [pipe] or [pipes.NAME] tables, not both")
    from .network import read_network, spring_table

    data, spring_name = spring_table(data)

    named = isinstance(data.get("gas"), dict) and data["gas"].get("thermal") is not None
    claw = _law(data, "gas", "thermal", chamber_law) if named else None  # None: the default law, no keys of its own
    gsec = _section(data, "gas", source, claw if claw is not None else _default_chamber_law(data))
    gas = _build(COMPONENTS["gas"], thermal=gsec.get("thermal"),
                 parameters=law_parameters(gsec, "gas", claw) if claw else {}, **_values("gas", gsec, "gas"))

    claw = chamber_law(gas.thermal)
    ssec = _section(data, "spring", source, claw, claw.chamber_parameters)
    lsec = _section(data, "load", source)
    mass = _value(lsec, "load", "mass", default=False)
    pressure = _value(lsec, "load", "pressure", default=False)
    gravity = _value(lsec, "load", "gravity")
    height = _value(ssec, "spring", "height")
    tabled = [k for k in _TABLE_KEYS if k in ssec]
    if len(tabled) > 1:
        raise ConfigError("spring.characterization and spring.chart both give A_s(z) and V_s(z): give one")
    needed = ("height",) if tabled else ("height", "volume", "area_slope")
    missing = [f"spring.{k}" for k in needed if k not in ssec]
    if missing:
        raise _missing(missing, "" if tabled else _TABLE_HINT)

    sthermal = law_parameters(ssec, "spring", claw, claw.chamber_parameters)
    table = None
    if "chart" in ssec:
        table, pressure = _chart_table(ssec, height, mass, pressure, gravity, base_dir)
        area = float(table.area_at(height))
    elif "characterization" in ssec:
        path = ssec["characterization"]
        if not isinstance(path, str):
            raise ConfigError(f"spring.characterization = {path!r}: must be a CSV file name")
        clash = [k for k in ("area", "area_slope", "volume", "volume_slope") if k in ssec]
        if clash:
            raise ConfigError(f"spring.characterization = {path!r} gives A_s(z) and V_s(z): "
                              f"remove spring.{', spring.'.join(clash)}")
        p = Path(path)
        if not p.is_absolute() and base_dir is not None:
            p = base_dir / p
        try:
            z, a, v = read_csv_columns(p, ("length", "area", "volume"), names=("height", "area", "volume"))
            table = SpringTable(tuple(z), tuple(a), tuple(v), source=str(path))
        except InputError as exc:
            raise ConfigError(f"spring.characterization: {exc}") from None
        area = float(table.area_at(height))
    else:
        area = _value(ssec, "spring", "area", default=False)

    # any two of mass, pressure, area fix the third: each given one must be > 0 first
    for key, val, limit in (("load.mass", mass, "mass"), ("load.pressure", pressure, "pressure"),
                            ("spring.area", area, "area"), ("load.gravity", gravity, "gravity")):
        if val is not None:
            _build(checks.within, key, val, limit)
    given = sum(v is not None for v in (mass, pressure, area))
    if mass is None:
        missing = [k for k, v in (("load.pressure", pressure), ("spring.area", area)) if v is None]
        if missing:
            raise _missing(missing, "without load.mass, the stiffness rig, both load.pressure and spring.area are "
                           "needed; with load.mass any two of load.mass, load.pressure, spring.area fix the third")
    elif given == 1:
        raise ConfigError(
            f"load.mass = {lsec['mass']!r} alone does not fix the operating point: give load.pressure "
            f"({REQUIRED['load.pressure'][0]}, e.g. \"1 bar\") or spring.area ({REQUIRED['spring.area'][0]}, "
            f"e.g. \"{REQUIRED['spring.area'][1]}\"); p_g A_s = M g gives the other"
        )
    elif area is None:
        area = mass * gravity / pressure
    elif pressure is None:
        pressure = mass * gravity / area
    else:
        support, weight = pressure * area, mass * gravity
        if abs(support / weight - 1) > EQUILIBRIUM_TOLERANCE:
            raise ConfigError(
                f"load.mass = {lsec['mass']!r}, load.pressure = {lsec['pressure']!r} and spring.area = "
                f"{ssec.get('area', 'from characterization')!r} disagree: p_g A_s = {support:.6g} N but M g = "
                f"{weight:.6g} N; they must agree within {EQUILIBRIUM_TOLERANCE:.1%} (or give only two of them)"
            )

    # the table's other keys as declared (with a characterization, those it replaces are absent)
    spring = _build(COMPONENTS["spring"], **{**_values("spring", ssec, "spring"), "height": height,
                                  "area": None if table is not None else area}, table=table, thermal=sthermal)
    load = _build(COMPONENTS["load"], **{**_values("load", lsec, "load"), "mass": mass, "pressure": pressure,
                                         "gravity": gravity})

    reservoir = None
    if "reservoir" in data:
        rsec = _section(data, "reservoir", source, claw, claw.chamber_parameters)
        vol = _value(rsec, "reservoir", "volume")
        if vol is None:
            raise ConfigError("reservoir.volume is missing: give it (e.g. \"2 L\"), or remove [reservoir]")
        reservoir = _build(COMPONENTS["reservoir"], **{**_values("reservoir", rsec, "reservoir"), "volume": vol},
                           thermal=law_parameters(rsec, "reservoir", claw, claw.chamber_parameters))

    pipes = []
    if "pipe" in data:
        pipes.append(read_pipe(data, "pipe", "pipe", source))
    elif "pipes" in data:
        if not isinstance(data["pipes"], dict) or not data["pipes"]:
            raise ConfigError(f"{source}: pipes must hold named tables [pipes.NAME]")
        for name, psec in data["pipes"].items():
            if not isinstance(psec, dict):
                raise ConfigError(f"pipes.{name} = {psec!r}: must be a table [pipes.{name}]")
            pipes.append(read_pipe(data, f"pipes.{name}", name, source))

    from .vehicle import parse_vehicle

    vehicle = parse_vehicle(data, source=source, base_dir=base_dir)
    network = read_network(data, spring_name, claw, source=source, section=_section, value=_value, pipe=read_pipe,
                           base_dir=base_dir)
    return _build(Suspension, spring=spring, gas=gas, load=load, reservoir=reservoir, pipes=tuple(pipes),
                  network=network, **vehicle)


def _chart_table(ssec: dict, height: float, mass, pressure, gravity: float, base_dir):
    """``spring.chart``: the chart's A_s(z), V_s(z) at the operating pressure (``load.pressure``, or
    with ``load.mass`` alone the pressure that carries it), and that pressure [Pa]
    (:mod:`airspring.characterization.chart`)."""
    from ..characterization.chart import read_chart

    path = ssec["chart"]
    if not isinstance(path, str):
        raise ConfigError(f"spring.chart = {path!r}: must be a CSV file name")
    clash = [k for k in ("area", "area_slope", "volume", "volume_slope") if k in ssec]
    if clash:
        raise ConfigError(f"spring.chart = {path!r} gives A_s(z) and V_s(z): remove spring.{', spring.'.join(clash)}")
    if pressure is None and mass is None:
        raise _missing(["load.pressure"], "spring.chart gives the spring's curves at each pressure: give the gauge "
                       "pressure it works at, or load.mass and the pressure that carries it follows")
    p = Path(path)
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    try:
        chart = read_chart(p)
    except InputError as exc:
        raise ConfigError(f"spring.chart: {exc}") from None
    for key, val, limit in (("load.mass", mass, "mass"), ("load.pressure", pressure, "pressure"),
                            ("load.gravity", gravity, "gravity")):
        if val is not None:
            _build(checks.within, key, val, limit)
    try:
        if pressure is None:
            pressure = chart.pressure_for_load(height, mass * gravity)
        return chart.to_table(pressure, source=path), pressure
    except InputError as exc:
        raise ConfigError(f"spring.chart: {exc}") from None


def read_pipe(data: dict, section: str, name: str, source: str):
    """The :class:`~airspring.model.components.Pipe` of the config table ``section`` (``pipe``,
    ``pipes.NAME``, a connection's or a vehicle link's), named ``name``: its flow law (the
    default by whether a restriction is given) and the law's keys, checked."""
    sec = data.get(section, {}) if "." not in section else data["pipes"][name]
    given = isinstance(sec, dict) and "restriction" in sec
    law = _law(data, section, "law", lambda n: flow_law(default_flow_law(given) if n is None else n))
    sec = _section(data, section, source, law)
    return _build(COMPONENTS["pipe"], name=name, law=sec.get("law"), parameters=law_parameters(sec, section, law),
                  **_values("pipe", sec, section))


def list_presets() -> list[str]:
    """Names of the built-in presets."""
    files = resources.files(PRESET_PACKAGE).iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


def preset_text(name: str) -> str:
    """The TOML text of a preset."""
    if name not in list_presets():
        raise ConfigError(f"preset {name!r} does not exist; presets: {', '.join(list_presets())}")
    return resources.files(PRESET_PACKAGE).joinpath(f"{name}.toml").read_text()


def load_config(source: str | Path) -> Suspension:
    """Load a suspension from a TOML file path or a preset name.

    Parameters
    ----------
    source : str or Path
        A path to a ``.toml`` file, or the name of a preset (``"nieto2008"``).

    Raises
    ------
    ConfigError
        If neither a file nor a preset of that name exists, or the content is invalid.
    """
    text, base, label = _read_source(source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: not valid TOML ({exc})") from None
    if not data:
        raise ConfigError(f"{label} is empty: give at least [spring] height, volume and area_slope (or "
                          "characterization) and [load] mass or pressure; `airspring presets show nieto2008` "
                          "prints a complete config")
    return parse_config(data, source=label, base_dir=base)


def config_text(source: str | Path) -> tuple[str, str]:
    """The TOML text of a config file or preset and its label (the path, or ``preset NAME``), as
    :func:`load_config` reads it."""
    text, _, label = _read_source(source)
    return text, label


def _read_source(source):
    s = str(source)
    p = Path(s)
    try:
        if input_stat(s) is not None:
            return read_text(s, limit=MAX_CONFIG_BYTES), p.parent, s
    except InputError as exc:
        raise ConfigError(f"config {exc}") from None
    if s in list_presets():
        return preset_text(s), None, f"preset {s}"
    if p.suffix == ".toml" or "/" in s:
        raise ConfigError(f"config {s!r}: no such file")
    raise ConfigError(f"config {s!r}: no such file or preset; presets: {', '.join(list_presets())}")


def spring_to_toml(height: float, area: float, area_slope: float, volume: float, volume_slope: float,
                   min_height: float | None = None, max_height: float | None = None,
                   comment: str | None = None) -> str:
    """A ``[spring]`` section from SI values: the old signature of
    :func:`airspring.config.toml_writer.spring_to_toml`, kept for its callers (deprecated: build an
    :class:`AirSpring` and call that)."""
    spring = AirSpring(height=height, area=area, area_slope=area_slope, volume=volume, volume_slope=volume_slope,
                       min_height=min_height, max_height=max_height)
    return toml_writer.spring_to_toml(spring, comment=comment)
