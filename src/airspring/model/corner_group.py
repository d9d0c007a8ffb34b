"""Corners that share one network: the one suspension of several linked corners (issue 21).

A vehicle's corners are each one of today's quarter-car suspensions (a spring, optionally a
reservoir, pipes or a network of chambers, a damper, stops, friction). Links between any of their
chambers (a left-right pipe, a shared reservoir) join their air into one network;
:func:`corner_group` builds that network's :class:`~airspring.model.suspension.Suspension`:

* chambers named by their corner: ``"FL.spring"``, ``"FL.reservoir"``, ``"FR.<volume>"`` (a
  corner's own network keeps its chamber names after the prefix); the first corner's spring is the
  network's first spring, the other corners' springs are its further springs
  (:class:`~airspring.model.network.SpringChamber`), in the corners' order;
* each corner's force elements on its own spring (the first corner's as the suspension's
  ``damper``, ``stops``, ``forces``; the others' on their spring chambers);
* each corner's connections, named ``"FL.pipe"``..., and the links (any flow law, a valve), as
  given;
* no mass, no wheel, no levelling valve: the caller (the vehicle) drives the springs through the
  ports rig (:class:`~airspring.model.rigs.PortsRig`).

Linked corners share one air: they must share their static pressure (each chamber starts at it)
and their chamber law (one law for the network); :func:`corner_group` refuses them otherwise,
naming the corners and the values.
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import InputError
from .components import Load
from .network import Connection, Network, SpringChamber, Volume

__all__ = ["corner_group", "link_groups", "PRESSURE_TOLERANCE"]

#: Largest relative difference of linked corners' static pressures [-].
PRESSURE_TOLERANCE = 1e-9


def _corner_of(end: str, corners) -> str:
    head = end.split(".", 1)[0]
    if head not in corners or "." not in end:
        raise InputError(f"link end {end!r}: must be a corner's chamber, \"CORNER.CHAMBER\" (e.g. "
                         f"\"{next(iter(corners), 'FL')}.spring\"); corners: {', '.join(corners)}")
    return head


def link_groups(corners, links) -> list[list[str]]:
    """The corners joined by ``links`` (:class:`~airspring.model.network.Connection` between
    ``"CORNER.CHAMBER"`` ends), as groups in the corners' order; an unlinked corner is a group of
    its own."""
    corners = list(corners)
    parent = {c: c for c in corners}

    def root(c):
        while parent[c] != c:
            c = parent[c]
        return c

    for link in links:
        a, b = _corner_of(link.source, corners), _corner_of(link.target, corners)
        parent[root(a)] = root(b)
    groups: dict = {}
    for c in corners:
        groups.setdefault(root(c), []).append(c)
    return sorted(groups.values(), key=lambda g: corners.index(g[0]))


def _check_shared(named) -> None:
    """Linked corners share their static pressure and chamber law."""
    (c0, s0), rest = named[0], named[1:]
    for c, s in rest:
        if s.gas != s0.gas:
            raise InputError(f"linked corners {c0} and {c} have different gas or chamber law (gas.thermal = "
                             f"{s0.gas.thermal!r} and {s.gas.thermal!r}; {s0.gas!r} and {s.gas!r}): linked corners "
                             "share one air, give them the same [gas]")
        P0, P = s0.static_pressure, s.static_pressure
        if abs(P - P0) > PRESSURE_TOLERANCE * P0:
            raise InputError(f"linked corners {c0} and {c} have different static pressures ({P0:.9g} Pa and {P:.9g} "
                             f"Pa absolute; gauge {s0.gauge_pressure:.9g} Pa and {s.gauge_pressure:.9g} Pa, from "
                             "load.mass g / spring.area): linked springs share their air at one pressure; give the "
                             "corners loads and areas with the same pressure")


def corner_group(corners, links=()):
    """The one network suspension of ``corners`` joined by ``links``.

    Parameters
    ----------
    corners : sequence of (str, Suspension)
        Each corner's name (``"FL"``...) and its suspension (one pipe at most; a corner's own
        network may hold volumes and connections, not further springs).
    links : sequence of Connection
        Connections between chambers of different corners, their ends ``"CORNER.CHAMBER"``
        (``"FL.spring"``, ``"FR.spring"``), each with its flow law and valve.

    Returns
    -------
    Suspension
        Its network's springs the corners' springs in order (state names ``"FL.spring.d"``... on
        the ports rig), no mass.
    """
    named = [(str(c), s) for c, s in corners]
    if not named:
        raise InputError("a corner group needs at least one corner")
    names = [c for c, _ in named]
    if len(set(names)) != len(names):
        raise InputError(f"corner names must be unique, got {', '.join(names)}")
    for link in links:  # each end a corner's chamber
        for end in (link.source, link.target):
            _corner_of(end, names)
    _check_shared(named)
    springs, volumes, conns = [], [], []
    for i, (c, s) in enumerate(named):
        net = s.topology()
        if net.springs:
            raise InputError(f"corner {c}: its network has further springs ({', '.join(k.name for k in net.springs)}): "
                             "a corner carries one spring (link the corners' springs instead)")
        if i > 0:
            springs.append(SpringChamber(f"{c}.{net.spring}", s.spring, 1.0, s.damper, s.stops, s.forces))
        volumes += [Volume(f"{c}.{v.name}", v.volume, v.thermal) for v in net.volumes]
        conns += [replace(k, name=f"{c}.{k.name}", source=f"{c}.{k.source}", target=f"{c}.{k.target}")
                  for k in net.connections]
    conns += [k if isinstance(k, Connection) else Connection(*k) for k in links]
    c0, s0 = named[0]
    network = Network(tuple(volumes), tuple(conns), f"{c0}.{s0.topology().spring}", tuple(springs))
    load = Load(pressure=s0.gauge_pressure, gravity=s0.load.gravity)
    return s0.replace(load=load, reservoir=None, pipes=(), wheel=None, levelling=None, network=network)
