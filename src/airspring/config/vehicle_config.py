"""The vehicle config: a half car or full car whose corners are today's suspension configs
(:class:`airspring.model.vehicle_linear.Vehicle`).

::

    [vehicle]
    kind = "full_car"          # or "half_car" (corners F, R)
    wheelbase = "2.6 m"        # front axle to rear axle
    front_axle = "1.2 m"       # centre of gravity to the front axle (a; the rear one is wheelbase - a)
    track_width = "1.5 m"      # left to right wheel (full car)

    [vehicle.body]
    mass = "1000 kg"
    pitch_inertia = "1500 kg*m^2"
    roll_inertia = "450 kg*m^2"  # full car

    [vehicle.corners.FL]       # FL, FR, RL, RR (full car) or F, R (half car)
    config = "quarter_car.toml"  # a suspension config with [wheel] (relative to this file), or a preset
    pipe = "cr1e-6"            # which of its pipes (if it has several)
    # or the suspension inline: [vehicle.corners.FL.spring], [...load], [...wheel]...

    [vehicle.seats.driver]     # any number of named seats, from the centre of gravity
    x = "0.3 m"                # forward
    y = "0.35 m"               # left
    z = "0.45 m"               # up

    [vehicle.links.front]      # optional: a pipe between two corners' chambers (their air shared)
    from = "FL.spring"         # CORNER.CHAMBER: spring, reservoir, or a corner network's chamber
    to = "FR.spring"
    law = "pipe"               # any flow law and its keys, as [connections.NAME]
    diameter = "6 mm"
    length = "1.5 m"
    valve = "open"             # or "closed", or an open factor in [0, 1]

    [vehicle.levelling.rear]   # optional: one levelling valve per axle (the nonlinear march, --levelling)
    corners = ["RL", "RR"]     # linked corners ([vehicle.links.*]); sensor: their springs' mean deflection
    into = "RL.spring"         # the group's chamber it fills (default: the first corner's spring)
    dead_band = "5 mm"         # any [levelling] key; the others from the first corner's [levelling]

    [vehicle.road]             # the road run (defaults; the CLI's options override them)
    class = "C"
    speed = "20 m/s"
    duration = "300 s"         # exposure for VDV
    coherence = "isotropic"    # left/right tracks: "isotropic" (at the track width), "none", "full"

The corners are at ``x = a`` (front) and ``x = a - wheelbase`` (rear), ``y = +- track_width / 2``
(left positive), the left ones on the left track.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from ..errors import ConfigError, InputError
from .keys import si_value, unknown_key

__all__ = ["load_vehicle", "parse_vehicle_config", "VEHICLE_KEYS"]

#: The keys of each table of ``[vehicle]`` and their kind of quantity (None: required).
VEHICLE_KEYS = {
    "vehicle": {"kind": ("name", None), "wheelbase": ("length", None), "front_axle": ("length", None),
                "track_width": ("length", None), "title": ("name", "")},
    "vehicle.body": {"mass": ("mass", None), "pitch_inertia": ("kg*m^2", None), "roll_inertia": ("kg*m^2", None)},
    "vehicle.seats": {"x": ("length", None), "y": ("length", "0 m"), "z": ("length", "0 m")},
    "vehicle.road": {"class": ("name", "C"), "speed": ("velocity", "20 m/s"), "duration": ("time", "300 s"),
                     "coherence": ("name", "isotropic")},
}
_TABLES = ("body", "corners", "seats", "road", "links", "levelling")


def _table(data, key: str) -> dict:
    sec = data.get(key.rsplit(".", 1)[-1]) if isinstance(data, dict) else None
    if sec is None:
        return {}
    if not isinstance(sec, dict):
        raise ConfigError(f"{key} must be a table [{key}], got {sec!r}")
    return sec


def _value(sec: dict, table: str, key: str, what: str, *, required: bool = True):
    kind, default = VEHICLE_KEYS[table][key]
    raw = sec.get(key, default)
    if raw is None:
        if not required:
            return None
        example = {"mass": "1000 kg", "kg*m^2": "1500 kg*m^2", "length": "1.2 m"}.get(kind, "...")
        raise ConfigError(f"{what}.{key} is missing: give it with units, e.g. \"{example}\"")
    return si_value(raw, kind, f"{what}.{key}")


def _check_keys(sec: dict, table: str, what: str, extra=()) -> None:
    valid = list(VEHICLE_KEYS[table]) + list(extra)
    for k in sec:
        if k not in valid:
            raise unknown_key(f"{what}.{k}", valid)


def _corner_suspension(name: str, sec: dict, base_dir: Path | None):
    """The suspension of corner ``name``: ``config`` (a file, relative to the vehicle's, or a
    preset) or the inline tables; ``pipe`` chooses one of its pipes."""
    from .reader import load_config, parse_config

    what = f"vehicle.corners.{name}"
    if not isinstance(sec, dict):
        raise ConfigError(f"{what} must be a table [{what}] (config = \"FILE\" or the suspension's tables), got {sec!r}")
    pipe = sec.get("pipe")
    if pipe is not None and not isinstance(pipe, str):
        raise ConfigError(f"{what}.pipe = {pipe!r}: must be the name of one of its pipes")
    inline = {k: v for k, v in sec.items() if k not in ("config", "pipe")}
    if "config" in sec:
        src = sec["config"]
        if not isinstance(src, str):
            raise ConfigError(f"{what}.config = {src!r}: must be a file name or a preset")
        if inline:
            raise ConfigError(f"{what}: config = {src!r} and inline tables ({', '.join(inline)}) both given: give one")
        p = Path(src)
        if not p.is_absolute() and base_dir is not None and (base_dir / p).exists():
            p = base_dir / p
        try:
            s = load_config(p if p.exists() else src)
        except InputError as exc:
            raise ConfigError(f"{what}.config = {src!r}: {exc}") from None
    elif inline:
        try:
            s = parse_config(inline, source=what, base_dir=base_dir)
        except InputError as exc:
            raise ConfigError(f"{what}: {exc}") from None
    else:
        raise ConfigError(f"{what} is empty: give config = \"quarter_car.toml\" (a suspension with [wheel]) or "
                          "its tables inline")
    try:
        if pipe is not None:
            s = s.with_pipe(pipe)
        elif len(s.pipes) > 1:
            raise InputError(f"its spring has {len(s.pipes)} pipes ({', '.join(p.name for p in s.pipes)}): "
                             "choose one with pipe = \"NAME\"")
    except InputError as exc:
        raise ConfigError(f"{what}.pipe: {exc}" if pipe is not None else f"{what}: {exc}") from None
    return s


def parse_vehicle_config(data: dict, *, source: str = "config", base_dir: Path | None = None):
    """The :class:`~airspring.model.vehicle_linear.Vehicle` and its road defaults
    (``{"road_class", "speed", "duration", "coherence"}``) of a parsed TOML document with ``[vehicle]``."""
    from ..model.vehicle_linear import VEHICLE_KINDS, Body, Corner, Seat, Vehicle

    if "vehicle" not in data:
        raise ConfigError(f"{source}: no [vehicle] table: a vehicle config gives [vehicle] kind = \"full_car\" or "
                          "\"half_car\", [vehicle.body] and [vehicle.corners.NAME]")
    sec = _table(data, "vehicle")
    _check_keys(sec, "vehicle", "vehicle", _TABLES)
    kind = _value(sec, "vehicle", "kind", "vehicle")
    if kind not in VEHICLE_KINDS:
        raise ConfigError(f"vehicle.kind = {kind!r}: must be one of {', '.join(map(repr, VEHICLE_KINDS))}")
    full = kind == "full_car"
    L = _value(sec, "vehicle", "wheelbase", "vehicle")
    a = _value(sec, "vehicle", "front_axle", "vehicle")
    if not L > 0:
        raise ConfigError(f"vehicle.wheelbase = {L:.6g} m: must be > 0")
    if not 0 < a < L:
        raise ConfigError(f"vehicle.front_axle = {a:.6g} m: the centre of gravity must lie between the axles "
                          f"(0 < front_axle < wheelbase = {L:.6g} m)")
    t = _value(sec, "vehicle", "track_width", "vehicle", required=full)
    if full and not t > 0:
        raise ConfigError(f"vehicle.track_width = {t:.6g} m: must be > 0")
    if not full and t is not None:
        raise ConfigError("vehicle.track_width: a half_car has one track; leave it out (or kind = \"full_car\")")
    body = _table(sec, "vehicle.body")
    _check_keys(body, "vehicle.body", "vehicle.body")
    roll = _value(body, "vehicle.body", "roll_inertia", "vehicle.body", required=full)
    if not full and roll is not None:
        raise ConfigError("vehicle.body.roll_inertia: a half_car does not roll; leave it out (or kind = \"full_car\")")
    try:
        b = Body(_value(body, "vehicle.body", "mass", "vehicle.body"),
                 _value(body, "vehicle.body", "pitch_inertia", "vehicle.body"), roll)
    except InputError as exc:
        raise ConfigError(str(exc)) from None
    corners_sec = _table(sec, "vehicle.corners")
    names = VEHICLE_KINDS[kind]
    for k in corners_sec:
        if k not in names:
            raise unknown_key(f"vehicle.corners.{k}", names)
    missing = [n for n in names if n not in corners_sec]
    if missing:
        raise ConfigError(f"vehicle.corners: a {kind} needs [vehicle.corners.{'], [vehicle.corners.'.join(missing)}] "
                          "(config = \"quarter_car.toml\", each)")
    corners = []
    for n in names:
        s = _corner_suspension(n, corners_sec[n], base_dir)
        x = a if n.startswith("F") else a - L
        if full:
            y, track = (t / 2, "left") if n.endswith("L") else (-t / 2, "right")
        else:
            y, track = 0.0, "centre"
        try:
            corners.append(Corner(n, x, y, s, track))
        except InputError as exc:
            raise ConfigError(str(exc)) from None
    seats = []
    for n, ss in _table(sec, "vehicle.seats").items():
        what = f"vehicle.seats.{n}"
        if not isinstance(ss, dict):
            raise ConfigError(f"{what} must be a table [{what}] with x, y, z, got {ss!r}")
        _check_keys(ss, "vehicle.seats", what)
        seats.append(Seat(n, *(_value(ss, "vehicle.seats", k, what) for k in ("x", "y", "z"))))
    road = _table(sec, "vehicle.road")
    _check_keys(road, "vehicle.road", "vehicle.road")
    defaults = {"road_class": _value(road, "vehicle.road", "class", "vehicle.road"),
                "speed": _value(road, "vehicle.road", "speed", "vehicle.road"),
                "duration": _value(road, "vehicle.road", "duration", "vehicle.road"),
                "coherence": _value(road, "vehicle.road", "coherence", "vehicle.road")}
    from ..signals.tracks import COHERENCES

    if defaults["coherence"] not in COHERENCES:
        raise ConfigError(f"vehicle.road.coherence = {defaults['coherence']!r}: must be one of "
                          f"{', '.join(map(repr, COHERENCES))} (how the left and right tracks are correlated)")
    title = data.get("title", sec.get("title", source))
    links = _links(sec, source)
    axles = _axles(sec, {c.name: c.suspension for c in corners})
    try:
        v = Vehicle(kind, b, tuple(corners), tuple(seats), gravity=float(corners[0].suspension.load.gravity),
                    name=str(title), links=tuple(links), levelling=tuple(axles))
    except InputError as exc:
        raise ConfigError(str(exc)) from None
    return v, defaults


def _links(sec: dict, source: str) -> list:
    """The links of ``[vehicle.links.NAME]`` (:func:`airspring.config.network.read_connections`)."""
    from .network import read_connections
    from .reader import read_pipe

    tabs = sec.get("links", {})
    if not isinstance(tabs, dict) or ("links" in sec and not tabs):
        raise ConfigError(f"vehicle.links must hold named tables [vehicle.links.NAME] (from = \"FL.spring\", "
                          f"to = \"FR.spring\", a flow law and its keys), got {tabs!r}")
    return read_connections(tabs, top="vehicle.links", example="FL.spring", source=source, pipe=read_pipe)


def _axles(sec: dict, suspensions: dict) -> list:
    """The axle valves of ``[vehicle.levelling.NAME]`` (:class:`~airspring.model.axle_levelling.AxleLevelling`):
    ``corners``, ``into`` (default the first corner's spring), and any key of ``[levelling]`` over the
    first corner's ``[levelling]`` table (every required key when that corner has none)."""
    from dataclasses import replace

    from ..model.axle_levelling import AxleLevelling
    from ..model.parameters import COMPONENTS
    from ..physics.registry import key_fields
    from .vehicle import VEHICLE_REQUIRED, VEHICLE_SCHEMA, vehicle_value

    tabs = sec.get("levelling", {})
    if not isinstance(tabs, dict) or ("levelling" in sec and not tabs):
        raise ConfigError(f"vehicle.levelling must hold named tables [vehicle.levelling.NAME] (corners = [\"RL\", "
                          f"\"RR\"], into = \"RL.spring\", the valve's keys), got {tabs!r}")
    schema = VEHICLE_SCHEMA["levelling"]
    fields = key_fields(COMPONENTS["levelling"])
    out = []
    for name, t in tabs.items():
        what = f"vehicle.levelling.{name}"
        if not isinstance(t, dict):
            raise ConfigError(f"{what} must be a table [{what}] (corners = [\"RL\", \"RR\"] and the valve's keys), "
                              f"got {t!r}")
        valid = ["corners"] + [k for k in schema if k != "sensor"]
        for k in t:
            if k not in valid:
                raise unknown_key(f"{what}.{k}", valid)
        cs = t.get("corners")
        if not isinstance(cs, list) or not cs or not all(isinstance(c, str) for c in cs):
            raise ConfigError(f"{what}.corners = {cs!r}: give the axle's corners as a list, e.g. [\"RL\", \"RR\"]")
        for c in cs:
            if c not in suspensions:
                raise ConfigError(f"{what}.corners: {c!r} is no corner; corners: {', '.join(suspensions)}")
        base = suspensions[cs[0]].levelling
        keys = {k: v for k, v in t.items() if k not in ("corners", "into")}
        try:
            given = {fields[k]: vehicle_value(keys, "levelling", k) for k in keys}
            if base is None:
                missing = [k for k in schema if f"levelling.{k}" in VEHICLE_REQUIRED and k not in keys]
                if missing:
                    raise ConfigError(f"{what}: corner {cs[0]} has no [levelling] to take the valve from; give "
                                      + ", ".join(f"{k} (e.g. \"{VEHICLE_REQUIRED['levelling.' + k][1]}\")"
                                                  for k in missing))
                lv = COMPONENTS["levelling"](**given)
            else:
                lv = replace(base, **given)
            into = t.get("into", f"{cs[0]}.{suspensions[cs[0]].topology().spring}")
            if not isinstance(into, str):
                raise ConfigError(f"{what}.into = {into!r}: must be a chamber's name, \"CORNER.CHAMBER\"")
            out.append(AxleLevelling(str(name), tuple(cs), replace(lv, into=into, sensor=())))
        except InputError as exc:
            raise ConfigError(str(exc) if str(exc).startswith(what) else f"{what}: {exc}") from None
    return out


def load_vehicle(path):
    """The vehicle and its road defaults from a TOML file (:func:`parse_vehicle_config`)."""
    from ..io.files import read_text

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"vehicle config {str(path)!r}: no such file")
    try:
        data = tomllib.loads(read_text(str(p)))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from None
    return parse_vehicle_config(data, source=str(path), base_dir=p.parent)
