"""The vehicle tables of a config: ``[wheel]``, ``[damper]``, ``[stops]``, ``[levelling]``
(components in :mod:`airspring.model.vehicle`).

Read by :func:`airspring.io.config.parse_config`; units and messages as for every other table.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError, InputError
from ..model.vehicle import Damper, Levelling, Stops, Wheel
from ..units import to_si
from .files import read_csv_columns
from .keys import build as _build, unknown_key

__all__ = ["VEHICLE_SCHEMA", "VEHICLE_REQUIRED", "parse_vehicle"]

#: Every key of the vehicle tables: table -> key -> (kind of quantity, default as written; None: required
#: unless said otherwise in the component).
VEHICLE_SCHEMA: dict[str, dict[str, tuple[str, object]]] = {
    "wheel": {"mass": ("mass", None), "tyre_stiffness": ("stiffness", None), "tyre_damping": ("damping", "0 N*s/m")},
    "damper": {"coefficient": ("damping", None), "table": ("path", None)},
    "stops": {"stiffness": ("stiffness", None)},
    "levelling": {
        "supply_pressure": ("pressure", None),
        "fill_conductance": ("sonic_conductance", None),
        "exhaust_conductance": ("sonic_conductance", None),
        "critical_pressure_ratio": ("dimensionless", None),
        "dead_band": ("length", None),
        "delay": ("time", None),
        "delay_kind": ("name", "lag"),
        "into": ("name", "spring"),
    },
}
#: What each required key is, with an example, for the message when it is missing.
VEHICLE_REQUIRED = {
    "wheel.mass": ("the unsprung mass (wheel, hub, brake)", "40 kg"),
    "wheel.tyre_stiffness": ("the tyre's radial stiffness", "200 kN/m"),
    "levelling.supply_pressure": ("the supply's gauge pressure", "10 bar"),
    "levelling.fill_conductance": ("the fill valve's ISO 6358 sonic conductance", "0.1 dm^3/(s*bar)"),
    "levelling.exhaust_conductance": ("the exhaust valve's ISO 6358 sonic conductance", "0.1 dm^3/(s*bar)"),
    "levelling.critical_pressure_ratio": ("the valves' ISO 6358 critical pressure ratio b", "0.4"),
    "levelling.dead_band": ("the half-width of the height dead band", "5 mm"),
    "levelling.delay": ("the height sensor's delay", "0.5 s"),
}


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


def _si(sec: dict, table: str, key: str):
    kind, default = VEHICLE_SCHEMA[table][key]
    raw = sec.get(key, default)
    if raw is None:
        return None
    if kind == "name":
        if not isinstance(raw, str):
            raise ConfigError(f"{table}.{key} = {raw!r}: must be a string")
        return raw
    try:
        return to_si(raw, kind, name=f"{table}.{key}")
    except InputError as exc:
        raise ConfigError(str(exc)) from None


def _damper(sec: dict, base_dir: Path | None) -> Damper:
    if "table" not in sec:
        return _build(Damper, coefficient=_si(sec, "damper", "coefficient"))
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
    return _build(Damper, velocity=tuple(map(float, v)), force=tuple(map(float, f)), source=str(path))


def parse_vehicle(data: dict, *, source: str = "config", base_dir: Path | None = None) -> dict:
    """The vehicle components a config gives: ``{"wheel": Wheel | None, "damper": ..., "stops": ...,
    "levelling": ...}`` (absent tables are None)."""
    out: dict = {k: None for k in VEHICLE_SCHEMA}
    if "wheel" in data:
        sec = _table(data, "wheel", source)
        out["wheel"] = _build(Wheel, **{k: _si(sec, "wheel", k) for k in VEHICLE_SCHEMA["wheel"]})
    if "damper" in data:
        sec = _table(data, "damper", source)
        if not sec:
            raise ConfigError("[damper] is empty: give damper.coefficient (e.g. \"1500 N*s/m\") or damper.table "
                              "(a CSV of velocity and force)")
        out["damper"] = _damper(sec, base_dir)
    if "stops" in data:
        sec = _table(data, "stops", source)
        out["stops"] = _build(Stops, stiffness=_si(sec, "stops", "stiffness"))
    if "levelling" in data:
        sec = _table(data, "levelling", source)
        out["levelling"] = _build(Levelling, **{k: _si(sec, "levelling", k) for k in VEHICLE_SCHEMA["levelling"]})
    return out
