"""The vehicle tables of a config: ``[wheel]``, ``[damper]``, ``[stops]``, ``[levelling]``
(components in :mod:`airspring.model.vehicle`).

Read by :func:`airspring.config.reader.parse_config`; units and messages as for every other table.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..errors import ConfigError, InputError
from ..model.parameters import COMPONENTS, Derived
from ..physics.registry import key_fields
from ..io.files import read_csv_columns
from .keys import build as _build, law_parameters, required_of, schema_of, si_value, unknown_key

__all__ = ["VEHICLE_SCHEMA", "VEHICLE_REQUIRED", "parse_vehicle"]

#: The vehicle tables (their classes: :data:`airspring.model.parameters.COMPONENTS`; each dataclass
#: declares its table's keys once, and what follows is derived from them).
VEHICLE_TABLES = ("wheel", "damper", "stops", "levelling")
#: Every key of the vehicle tables: table -> key -> (kind of quantity, default as written; None: required
#: unless said otherwise in the component).
VEHICLE_SCHEMA: Mapping[str, dict[str, tuple[str, object]]] = Derived(
    lambda: {t: schema_of(COMPONENTS[t]) for t in VEHICLE_TABLES})
#: What each required key is, with an example, for the message when it is missing.
VEHICLE_REQUIRED: Mapping[str, tuple[str, str]] = Derived(
    lambda: {k: v for t in VEHICLE_TABLES for k, v in required_of(COMPONENTS[t]).items()})

def _table(data: dict, name: str, source: str) -> dict:
    sec = data[name]
    if not isinstance(sec, dict):
        raise ConfigError(f"{source}: {name} must be a table [{name}], got {sec!r}")
    valid = VEHICLE_SCHEMA[name]
    for k in sec:
        if k not in valid:
            raise unknown_key(f"{name}.{k}", sorted(valid))
    missing = [f"{name}.{k}" for k in valid if f"{name}.{k}" in VEHICLE_REQUIRED and k not in sec]
    if missing:
        raise ConfigError("; ".join(f"{k} is missing: give {VEHICLE_REQUIRED[k][0]}, e.g. \"{VEHICLE_REQUIRED[k][1]}\""
                                    for k in missing))
    return sec


def vehicle_value(sec: dict, table: str, key: str):
    """The SI value of ``[vehicle.TABLE] key`` (its kind and default from :data:`VEHICLE_SCHEMA`), None if
    not given and without a default."""
    kind, default = VEHICLE_SCHEMA[table][key]
    raw = sec.get(key, default)
    if raw is None:
        return None
    return si_value(raw, kind, f"{table}.{key}")


def _fields(table: str, sec: dict) -> dict:
    """The keys the component of ``table`` declares, read from its table, by field name (absent:
    the default as written)."""
    return {f: vehicle_value(sec, table, k) for k, f in key_fields(COMPONENTS[table]).items()}


def _damper(sec: dict, base_dir: Path | None):
    if "table" not in sec:
        return _build(COMPONENTS["damper"], **{k: v for k, v in _fields("damper", sec).items() if k != "velocity"})
    path = sec["table"]
    if not isinstance(path, str):
        raise ConfigError(f"damper.table = {path!r}: must be a CSV file name")
    if "coefficient" in sec:
        raise ConfigError(f"damper.table = {path!r} and damper.coefficient both given: give one")
    p = Path(path)
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    try:
        v, f = read_csv_columns(p, ("velocity", "force"), names=("velocity", "force"))
    except InputError as exc:
        raise ConfigError(f"damper.table: {exc}") from None
    return _build(COMPONENTS["damper"], velocity=tuple(map(float, v)), force=tuple(map(float, f)), source=str(path))


def parse_vehicle(data: dict, *, source: str = "config", base_dir: Path | None = None) -> dict:
    """The vehicle components a config gives: ``{"wheel": Wheel | None, "damper": ..., "stops": ...,
    "levelling": ...}`` (absent tables are None)."""
    out: dict = {k: None for k in VEHICLE_TABLES}
    if "wheel" in data:
        sec = _table(data, "wheel", source)
        out["wheel"] = _build(COMPONENTS["wheel"], **_fields("wheel", sec))
    if "damper" in data:
        sec = _table(data, "damper", source)
        if not sec:
            raise ConfigError("[damper] is empty: give damper.coefficient (e.g. \"1500 N*s/m\") or damper.table "
                              "(a CSV of velocity and force)")
        out["damper"] = _damper(sec, base_dir)
    if "stops" in data:
        sec = _table(data, "stops", source)
        out["stops"] = _build(COMPONENTS["stops"], **_fields("stops", sec))
    if "levelling" in data:
        sec = _table(data, "levelling", source)
        out["levelling"] = _build(COMPONENTS["levelling"], **_fields("levelling", sec))
    out["forces"] = _forces(data.get("spring", {}), source)
    return out


def _forces(spring: dict, source: str) -> tuple:
    """The force elements of ``[spring.friction]`` and ``[spring.rubber]`` (each names its force
    law with ``law`` and gives the law's keys in their units) and ``[spring.emergency]`` (its own
    law, :mod:`airspring.physics.emergency`: ``stiffness`` and ``damping``, no ``law`` key)."""
    from ..model.vehicle import FORCE_SLOTS, ForceElement
    from ..physics.emergency import EMERGENCY_LAW
    from ..physics.force import FORCE_LAWS

    out = []
    for slot in FORCE_SLOTS:
        sec = spring.get(slot) if isinstance(spring, dict) else None
        if sec is None:
            continue
        table = f"spring.{slot}"
        if not isinstance(sec, dict):
            raise ConfigError(f"{source}: {table} must be a table [{table}], got {sec!r}")
        name = sec.get("law", EMERGENCY_LAW if slot == "emergency" else None)  # [spring.emergency]: its own law
        if (slot == "emergency") != (name == EMERGENCY_LAW):
            raise ConfigError(f"{table}.law = {name!r}: " + (
                "the emergency spring has its own law: give its stiffness and damping, no law key"
                if slot == "emergency" else f"{EMERGENCY_LAW!r} is the law of [spring.emergency] only"))
        if not isinstance(name, str):
            raise ConfigError(f"{table}.law = {name!r}: name a force law: {', '.join(FORCE_LAWS.names())}")
        try:
            cls = FORCE_LAWS.get(name)
        except InputError as exc:
            raise ConfigError(f"{table}.law = {name!r}: {exc}") from None
        for k in sec:
            if k != "law" and k not in cls.parameters:
                raise ConfigError(f"{unknown_key(f'{table}.{k}', sorted(['law', *cls.parameters]))} "
                                  f"(force law {name!r})")
        try:
            out.append(_build(ForceElement, slot=slot, law=name, parameters=law_parameters(sec, table, cls)))
        except InputError as exc:
            raise ConfigError(str(exc)) from None
    return tuple(out)
