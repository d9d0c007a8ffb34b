"""A network's keys as named parameters of the one parameter space (:mod:`.parameters`).

Names are the config's keys: ``chambers.NAME.volume`` (a rigid volume) and its chamber-law keys
(``chambers.NAME.thermal_time_constant``), a further spring's keys (``chambers.NAME.area``...;
the first spring's are ``spring.*``, and ``chambers.FIRST.KEY`` is another name of them), a
connection's geometry and flow-law keys (``connections.NAME.diameter``, ``.length``,
``.restriction``, ``.minor_loss``, ``.sonic_conductance``...) and its valve's open factor
``connections.NAME.open`` [-] in [0, 1] (:attr:`~airspring.model.network.Connection.open_factor`:
it scales the connection's mass flow, ``o mdot``), and a supply node's gauge pressure
``chambers.NAME.pressure``. :class:`~airspring.model.suspension.Suspension`
reads and sets them here (:meth:`~airspring.model.suspension.Suspension.with_parameter`), so that
sweeps, fits and the explorer vary them as any other key.
"""

from __future__ import annotations

import dataclasses

from ..errors import InputError
from ..physics.registry import Param, declared_keys, parameter_keys

__all__ = ["TABLES", "OPEN", "names", "param", "value", "with_value"]

#: The first part of a network parameter's name.
TABLES = ("chambers", "connections")
#: The valve's open factor as a parameter (``connections.NAME.open``).
OPEN = Param("dimensionless", 1.0, "the valve's open factor o (1 open, 0 closed, between: a proportional valve; "
             "it scales the connection's mass flow)", limit="open_factor", log=False)
#: A supply node's gauge pressure as a parameter (``chambers.NAME.pressure``).
SUPPLY = Param("pressure", None, "a supply node's gauge pressure", limit="pressure")


def _claw(s):
    from ..physics.chambers import chamber_law

    return chamber_law(s.gas.thermal)


def _net(s, name: str):
    if s.network is None:
        raise InputError(f"parameter {name!r}: the suspension has no network ([chambers.*]/[connections.*])")
    return s.network


def _part(s, name: str):
    """``(kind, item, key)`` of a network name: kind "volume", "spring" (a further spring),
    "first" (the first spring: ``spring.KEY``) or "connection"."""
    parts = name.split(".")
    net = _net(s, name)
    if len(parts) != 3:
        raise InputError(f"parameter {name!r}: a network parameter is {parts[0]}.NAME.KEY")
    table, item, key = parts
    if table == "chambers":
        if item == net.spring:
            return "first", None, key
        for v in net.volumes:
            if v.name == item:
                return "volume", v, key
        for k in net.springs:
            if k.name == item:
                return "spring", k, key
        for b in net.nodes:
            if b.name == item:
                return "node", b, key
        raise InputError(f"parameter {name!r}: no such chamber; chambers: {', '.join(net.names)}")
    for c in net.connections:
        if c.name == item:
            return "connection", c, key
    raise InputError(f"parameter {name!r}: no such connection; connections: "
                     f"{', '.join(c.name for c in net.connections) or 'none'}")


def _connection_keys(c) -> dict:
    """A connection's parameter keys -> Param: its geometry, its flow law's numeric keys, ``open``."""
    from ..physics.flow import flow_law
    from .components import Pipe

    p, geo = c.pipe, declared_keys(Pipe)
    out = {k: geo[k] for k in parameter_keys(Pipe) if getattr(p, k) is not None or k == "restriction"}
    out.update({k: q for k, q in flow_law(p.law).parameters.items() if k not in out and k not in geo
                and q.unit != "bool"})
    out["open"] = OPEN
    return out


def _keys(s, kind: str, item) -> dict:
    from .components import AirSpring, Reservoir

    claw = _claw(s)
    if kind == "volume":
        return {"volume": declared_keys(Reservoir)["volume"], **claw.chamber_parameters}
    if kind == "spring":
        return {**{k: declared_keys(AirSpring)[k] for k in parameter_keys(AirSpring)}, **claw.chamber_parameters}
    if kind == "node":
        return {"pressure": SUPPLY} if item.kind == "supply" else {}
    return _connection_keys(item)


def names(s) -> list[str]:
    """Every network parameter name of suspension ``s`` (none without a network); the first
    spring's are its ``spring.*`` names."""
    if s.network is None:
        return []
    net, out = s.network, []
    for v in net.springs:
        out += [f"chambers.{v.name}.{k}" for k in _keys(s, "spring", v)]
    for v in net.volumes:
        out += [f"chambers.{v.name}.{k}" for k in _keys(s, "volume", v)]
    for b in net.nodes:
        out += [f"chambers.{b.name}.{k}" for k in _keys(s, "node", b)]
    for c in net.connections:
        out += [f"connections.{c.name}.{k}" for k in _keys(s, "connection", c)]
    return out


def _first(name: str) -> str:
    return "spring." + name.split(".")[2]


def param(s, name: str) -> Param:
    """The :class:`~airspring.physics.registry.Param` (unit, limit, scale, doc) of a network name.

    Raises
    ------
    InputError
        Naming the parameter and the valid keys, for a chamber, connection or key it lacks.
    """
    kind, item, key = _part(s, name)
    if kind == "first":
        p = s.law_parameter(_first(name))
        if p is None:
            from .components import AirSpring

            s.parameter_kind(_first(name))  # an unknown spring key: the message listing the valid ones
            p = declared_keys(AirSpring)[key]
        return p
    keys = _keys(s, kind, item)
    if key not in keys:
        raise InputError(f"parameter {name!r}: not a key of {name.rsplit('.', 1)[0]}; its keys: "
                         f"{', '.join(keys) or 'none (an atmosphere node has gas.atmospheric_pressure)'}")
    return keys[key]


def value(s, name: str) -> float:
    """The value [SI] of a network name (a law's key not given: its default)."""
    kind, item, key = _part(s, name)
    if kind == "first":
        return s.parameter(_first(name))
    p = param(s, name)
    if kind == "connection":
        pipe = item.pipe
        if key == "open":
            return item.open_factor
        if key == "restriction":
            return float(pipe.restriction_coefficient(s.gas))
        if key in ("diameter", "length"):
            got = getattr(pipe, key)
        else:
            got = dict(pipe.parameters).get(key, p.default)
    elif kind == "node":
        got = item.pressure
    elif key == "volume" and kind == "volume":
        got = item.volume
    elif key in declared_keys(type(getattr(item, "spring", item))) and kind == "spring":
        got = getattr(item.spring, key)
    else:
        got = dict(getattr(item, "spring", item).thermal).get(key, p.default)
    if got is None:
        raise InputError(f"parameter {name!r}: not set (and the law has no default): give it in the config")
    return float(got)


def with_value(s, name: str, v: float):
    """Suspension ``s`` with the network name set to ``v`` [SI] (validated again)."""
    from .components import AirSpring, Pipe, restriction_law

    kind, item, key = _part(s, name)
    if kind == "first":
        return s.with_parameter(_first(name), v)
    param(s, name)  # an unknown key: the message listing the valid ones
    net = s.network
    if kind == "connection":
        pipe = item.pipe
        if key == "open":
            new = dataclasses.replace(item, valve=float(v))
        elif key == "restriction":
            keep = restriction_law({pipe.law})
            new = dataclasses.replace(item, pipe=Pipe(name=pipe.name, restriction=v, diameter=pipe.diameter, law=keep,
                                                      parameters=pipe.law_keys if keep == pipe.law else ()))
        elif key in ("diameter", "length"):
            if pipe.restriction is not None:
                raise InputError(f"parameter {name!r}: connection {item.name!r} is given by its restriction")
            new = dataclasses.replace(item, pipe=dataclasses.replace(pipe, **{key: v}))
        else:
            new = dataclasses.replace(item, pipe=dataclasses.replace(
                pipe, parameters={**dict(pipe.parameters), key: v}))
        net = dataclasses.replace(net, connections=tuple(new if c is item else c for c in net.connections))
    elif kind == "node":
        net = dataclasses.replace(net, nodes=tuple(dataclasses.replace(b, pressure=v) if b is item else b
                                                   for b in net.nodes))
    elif kind == "volume":
        new = (dataclasses.replace(item, volume=v) if key == "volume"
               else dataclasses.replace(item, thermal={**dict(item.thermal), key: v}))
        net = dataclasses.replace(net, volumes=tuple(new if c is item else c for c in net.volumes))
    else:
        sp = item.spring
        sp = (dataclasses.replace(sp, **{key: v}) if key in declared_keys(AirSpring)
              else dataclasses.replace(sp, thermal={**dict(sp.thermal), key: v}))
        new = dataclasses.replace(item, spring=sp)
        net = dataclasses.replace(net, springs=tuple(new if c is item else c for c in net.springs))
    return s.replace(network=net)
