"""The network tables of a config: ``[chambers.NAME]`` and ``[connections.NAME]`` -> a
:class:`~airspring.model.network.Network` (:mod:`airspring.model.network`).

``[chambers.NAME]``: ``kind = "spring"`` with the spring's keys (those of ``[spring]``, which the
first such chamber replaces; further springs need ``area`` and may give ``pattern``, their
displacement per unit displacement of the first on the stiffness rig, default 1, and their own force
elements as sub-tables ``[chambers.NAME.damper]``, ``[chambers.NAME.stops]``,
``[chambers.NAME.friction]``, ``[chambers.NAME.rubber]``: the keys of ``[damper]``, ``[stops]``,
``[spring.friction]``, ``[spring.rubber]``), or a rigid volume, ``volume = "2 L"`` (``kind = "volume"``, the default) with the chamber
law's keys of a chamber (as ``[reservoir]``'s). Without a spring chamber, ``[spring]`` is the
spring and its chamber is called ``spring``. Boundary nodes (:class:`~airspring.model.network.Node`):
``kind = "supply"`` with ``pressure = "8 bar"`` (its gauge pressure, as ``levelling.supply_pressure``)
and ``kind = "atmosphere"`` (no keys: the gas's atmospheric pressure); connections may join them.

``[connections.NAME]``: ``from`` and ``to`` (chamber names), any flow law with its keys (as a
``[pipes.NAME]`` table: ``law``, ``diameter``, ``length``, ``restriction``...), and optionally
``valve = "open"`` (default), ``"closed"`` or a proportional valve's open factor in [0, 1]
(``valve = 0.3``: it scales the connection's mass flow). Units at the edge as everywhere (``"2 L"``, ``"6 mm"``).
"""

from __future__ import annotations

from ..errors import ConfigError
from .keys import build as _build, law_parameters, si_value, unknown_key

__all__ = ["NETWORK_TABLES", "spring_table", "read_network", "read_connections"]

#: The top-level tables of a network.
NETWORK_TABLES = ("chambers", "connections")
_CONNECTION_KEYS = ("from", "to", "valve")
#: A further spring's force elements: its sub-tables.
_ELEMENT_TABLES = ("damper", "stops", "friction", "rubber")


def _tables(data: dict, top: str) -> dict:
    tabs = data.get(top, {})
    if not isinstance(tabs, dict) or (top in data and not tabs):
        raise ConfigError(f"{top} must hold named tables [{top}.NAME], got {tabs!r}")
    for name, sec in tabs.items():
        if not isinstance(sec, dict):
            raise ConfigError(f"{top}.{name} = {sec!r}: must be a table [{top}.{name}]")
    return tabs


def _kind(name: str, sec: dict) -> str:
    kind = sec.get("kind", "volume")
    if kind not in ("spring", "volume", "supply", "atmosphere"):
        raise ConfigError(f"chambers.{name}.kind = {kind!r}: must be \"spring\" (its keys those of [spring]), "
                          "\"volume\" (a rigid chamber: volume = \"2 L\"), \"supply\" (a node of fixed pressure: "
                          "pressure = \"8 bar\", gauge) or \"atmosphere\" (a node at the gas's atmospheric pressure)")
    return kind


def _node(name: str, sec: dict, kind: str):
    """A boundary node (:class:`~airspring.model.network.Node`) of its table."""
    from ..model.network import Node

    valid = ("kind", "pressure") if kind == "supply" else ("kind",)
    for k in sec:
        if k not in valid:
            raise unknown_key(f"chambers.{name}.{k}", valid)
    p = sec.get("pressure")
    return _build(Node, name, kind, None if p is None else si_value(p, "pressure", f"chambers.{name}.pressure"))


def _springs(data: dict) -> list[str]:
    return [n for n, sec in _tables(data, "chambers").items() if _kind(n, sec) == "spring"]


def spring_table(data: dict) -> tuple[dict, str]:
    """``(data, spring's name)``: the config with its first ``kind = "spring"`` chamber's keys as
    its ``[spring]`` table (not with ``[spring]``)."""
    springs = _springs(data)
    if not springs:
        return data, "spring"
    name = springs[0]
    if data.get("spring"):  # an empty [spring] (a design's controls) is no second spring
        raise ConfigError(f"chambers.{name}.kind = \"spring\" and a [spring] table: give the spring's keys in one "
                          "of them")
    sec = {k: v for k, v in data["chambers"][name].items() if k not in ("kind", "pattern")}
    pattern = data["chambers"][name].get("pattern", 1)
    if pattern != 1:
        raise ConfigError(f"chambers.{name}.pattern = {pattern!r}: the first spring is the rig's own (pattern 1); "
                          "give the others' patterns relative to it")
    return {**data, "spring": sec}, name


def _elements(name: str, sec: dict, source: str, base_dir) -> dict:
    """A further spring's force elements (``damper``, ``stops``, ``forces``) of its sub-tables."""
    from .vehicle import parse_vehicle

    sub = {"spring": {k: sec[k] for k in ("friction", "rubber") if k in sec}}
    sub.update({k: sec[k] for k in ("damper", "stops") if k in sec})
    try:
        got = parse_vehicle(sub, source=source, base_dir=base_dir)
    except ConfigError as exc:
        msg = str(exc)
        for t in ("damper", "stops", "spring.friction", "spring.rubber"):
            msg = msg.replace(f"[{t}]", f"[chambers.{name}.{t.split('.')[-1]}]").replace(
                f"{t}.", f"chambers.{name}.{t.split('.')[-1]}.")
        raise ConfigError(msg) from None
    return {"damper": got["damper"], "stops": got["stops"], "forces": got["forces"]}


def _further_spring(name: str, sec: dict, claw, source, section, value, base_dir=None):
    """A further spring chamber (:class:`~airspring.model.network.SpringChamber`) of its table."""
    from ..model.components import AirSpring
    from ..model.network import SpringChamber

    elements = _elements(name, sec, source, base_dir)
    ssec = {k: v for k, v in sec.items() if k not in ("kind", "pattern") + _ELEMENT_TABLES}
    try:
        ssec = section({"spring": ssec}, "spring", source, claw, claw.chamber_parameters)
        if "characterization" in ssec:
            raise ConfigError("spring.characterization: a further spring has linear laws for now (give height, "
                              "area, area_slope, volume, volume_slope)")
        missing = [k for k in ("height", "volume", "area", "area_slope") if k not in ssec]
        if missing:
            raise ConfigError(f"spring.{missing[0]} is missing: a further spring needs height, volume, area and "
                              "area_slope")
        keys = {k: value(ssec, "spring", k) for k in ("height", "area", "area_slope", "volume", "volume_slope",
                                                      "min_height", "max_height") if k in ssec}
        spring = _build(AirSpring, **keys, thermal=law_parameters(ssec, "spring", claw, claw.chamber_parameters))
    except ConfigError as exc:
        raise _renamed(exc, "spring", f"chambers.{name}") from None
    return _build(SpringChamber, name, spring, sec.get("pattern", 1.0), **elements)


def _renamed(exc: Exception, old: str, new: str) -> ConfigError:
    """The error ``exc`` with the table ``old`` it names called ``new`` (the table a user wrote)."""
    return ConfigError(str(exc).replace(f"{old}.", f"{new}."))


def read_connections(tables: dict, *, top: str, example: str, source: str, pipe) -> list:
    """The :class:`~airspring.model.network.Connection` of each table ``[TOP.NAME]`` of ``tables``
    (``from``, ``to``, a flow law and its keys, ``valve``); ``top`` names them in messages
    (``"connections"``, ``"vehicle.links"``), ``example`` is a chamber's name for them."""
    from ..model.network import Connection

    links = []
    for name, sec in tables.items():
        if not isinstance(sec, dict):
            raise ConfigError(f"{top}.{name} = {sec!r}: must be a table [{top}.{name}]")
        missing = [k for k in ("from", "to") if k not in sec]
        if missing:
            raise ConfigError(f"{top}.{name}.{missing[0]} is missing: give the name of a chamber "
                              f"(e.g. {missing[0]} = \"{example}\")")
        ends = [sec[k] for k in ("from", "to")]
        if not all(isinstance(x, str) for x in ends):
            bad = next(k for k in ("from", "to") if not isinstance(sec[k], str))
            raise ConfigError(f"{top}.{name}.{bad} = {sec[bad]!r}: must be a name (a string)")
        psec = {k: v for k, v in sec.items() if k not in _CONNECTION_KEYS}
        try:
            p = pipe({"pipes": {name: psec}}, f"pipes.{name}", name, source)
        except ConfigError as exc:
            raise _renamed(exc, f"pipes.{name}", f"{top}.{name}") from None
        try:
            links.append(_build(Connection, name, sec["from"], sec["to"], p, sec.get("valve", "open")))
        except ConfigError as exc:
            raise _renamed(exc, f"connections.{name}", f"{top}.{name}") from None
    return links


def read_network(data: dict, spring: str, claw, *, source: str, section, value, pipe, base_dir=None):
    """The :class:`~airspring.model.network.Network` of a config's ``[chambers.*]`` and
    ``[connections.*]`` tables, or None when it has neither.

    Parameters
    ----------
    data : dict
        The TOML content.
    spring : str
        The spring chamber's name (:func:`spring_table`).
    claw : type
        The chamber law (its chamber keys are a volume's keys).
    source : str
    section, value, pipe : callable
        The reader's table check, value conversion and pipe builder
        (:mod:`airspring.config.reader`), reused so that keys, units and laws are read once.
    base_dir : Path or None
        Where relative paths (a further spring's damper table) start.
    """
    from ..model.network import Network, Volume

    if not any(t in data for t in NETWORK_TABLES):
        return None
    volumes, springs, nodes = [], [], []
    for name, sec in _tables(data, "chambers").items():
        if _kind(name, sec) in ("supply", "atmosphere"):
            nodes.append(_node(name, sec, _kind(name, sec)))
            continue
        if _kind(name, sec) == "spring":
            if name != spring:
                springs.append(_further_spring(name, sec, claw, source, section, value, base_dir))
            continue
        rsec = {k: v for k, v in sec.items() if k != "kind"}
        try:
            rsec = section({"reservoir": rsec}, "reservoir", source, claw, claw.chamber_parameters)
            vol = value(rsec, "reservoir", "volume")
            thermal = law_parameters(rsec, "reservoir", claw, claw.chamber_parameters)
        except ConfigError as exc:
            raise _renamed(exc, "reservoir", f"chambers.{name}") from None
        if vol is None:
            raise ConfigError(f"chambers.{name}.volume is missing: give it (e.g. \"2 L\"), or kind = \"spring\"")
        volumes.append(_build(Volume, name, vol, tuple(thermal.items())))
    links = read_connections(_tables(data, "connections"), top="connections", example=spring, source=source,
                             pipe=pipe)
    return _build(Network, tuple(volumes), tuple(links), spring, tuple(springs), tuple(nodes))
