"""A pneumatic network: the spring and rigid volumes as named chambers, named connections between them.

Every suspension is a network (:meth:`airspring.model.suspension.Suspension.topology`): today's
``[spring]``, ``[reservoir]``, ``[pipe]`` is the network of two chambers (``spring``,
``reservoir``) and one connection (``pipe``, spring -> reservoir); a closed spring is the network of
its one chamber. A config's ``[chambers.NAME]`` and ``[connections.NAME]`` tables
(:func:`airspring.config.reader.read_network`) give any other: several volumes behind valves (a
three-chamber spring), volumes linked to each other, a chamber with no connection at all.

The core (:class:`airspring.model.core.Model` and its compiled form) holds one state of air mass
per chamber (and the chamber law's own), the states of each connection's flow law (an air column's
mass flow), and for each connection ``dm_from/dt -= o mdot``, ``dm_to/dt += o mdot`` with the
connection's open factor ``o`` (its valve: 1 open, 0 closed; a proportional valve is the same factor
between), ``mdot`` the flow law's (:mod:`airspring.physics.flow`, positive from ``from`` to ``to``).
Air is conserved in each group of chambers that connections join, whatever the valves (an invariant
of the linearization, :meth:`~airspring.model.core.Model.invariants`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import checks
from ..errors import InputError
from .components import Pipe

__all__ = ["Volume", "SpringChamber", "Node", "Connection", "Network", "VALVE_STATES", "NODE_KINDS", "core_parts"]

#: The states of a connection's valve, and their open factor.
VALVE_STATES = {"open": 1.0, "closed": 0.0}
#: The kinds of a boundary node (:class:`Node`).
NODE_KINDS = ("supply", "atmosphere")


@dataclass(frozen=True)
class Volume:
    """A rigid chamber of the network (``[chambers.NAME] volume = "2 L"``).

    Parameters
    ----------
    name : str
    volume : float
        Its volume [m^3], > 0.
    thermal : tuple of (str, float)
        The chamber law's keys of this chamber [SI] (as ``[reservoir]``'s).
    """

    name: str
    volume: float
    thermal: tuple = ()

    def __post_init__(self) -> None:
        checks.within(f"chambers.{self.name}.volume", self.volume, "volume")
        object.__setattr__(self, "thermal", tuple(sorted(dict(self.thermal).items())))


@dataclass(frozen=True)
class SpringChamber:
    """A further air spring of the network (``[chambers.NAME] kind = "spring"``, after the first).

    The stiffness rig moves it with the first spring: its height is ``z_k = z0_k + pattern (z - z0)``,
    z the rig's height of the first spring (heave: all +1; roll: +1 and -1), and the rig's force is the
    generalized force ``F = F_1 + sum_k pattern_k F_k`` (virtual work), ``F_k = (P_k - p_atm) A_k(z_k)``
    plus the force elements attached to this spring at ``z_k``, ``dz_k/dt``. The ports rig
    (:class:`~airspring.model.rigs.PortsRig`) drives it through its own states instead.

    Parameters
    ----------
    name : str
    spring : AirSpring
        Its geometry (linear laws) and chamber-law keys; at the network's static pressure.
    pattern : float
        Its displacement per unit displacement of the first spring [-].
    damper, stops, forces
        Its own force elements (a :class:`~airspring.model.vehicle.Damper`, ``Stops``, a tuple of
        ``ForceElement``), as a suspension's (:mod:`airspring.model.force_elements`); the first
        spring's are the suspension's.
    """

    name: str
    spring: object
    pattern: float = 1.0
    damper: object = None
    stops: object = None
    forces: tuple = ()

    def elements_of(self, suspension):
        """The suspension of this spring's force elements (for their laws,
        :func:`airspring.model.force_elements.element_laws`): ``suspension``'s gas, this spring
        at the network's static gauge pressure, no mass, no air beyond it, its elements."""
        from .components import Load

        load = Load(pressure=suspension.gauge_pressure, gravity=suspension.load.gravity)
        return suspension.replace(spring=self.spring, load=load, reservoir=None, pipes=(), wheel=None,
                                  levelling=None, network=None, damper=self.damper, stops=self.stops,
                                  forces=tuple(self.forces))

    def __post_init__(self) -> None:
        object.__setattr__(self, "forces", tuple(self.forces))
        if self.stops is not None:
            missing = [k for k in ("min_height", "max_height") if getattr(self.spring, k, None) is None]
            if missing:
                raise InputError(f"[chambers.{self.name}.stops] given but chambers.{self.name}."
                                 f"{' and '.join(missing)} not set: the stops sit at the stroke limits")
        if not (isinstance(self.pattern, (int, float)) and abs(float(self.pattern)) < float("inf")):
            raise InputError(f"chambers.{self.name}.pattern = {self.pattern!r}: must be a finite number "
                             "(its displacement per unit displacement of the first spring)")
        object.__setattr__(self, "pattern", float(self.pattern))


@dataclass(frozen=True)
class Node:
    """A boundary node of the network (``[chambers.NAME] kind = "supply"`` or ``"atmosphere"``): a
    node of fixed pressure that connections may join, with no air mass of its own
    (:mod:`airspring.model.nodes`).

    Parameters
    ----------
    name : str
    kind : {"supply", "atmosphere"}
    pressure : float or None
        A supply's gauge pressure [Pa] (its absolute pressure is this plus the gas's atmospheric
        pressure), > 0; None for the atmosphere (the gas's atmospheric pressure).
    """

    name: str
    kind: str
    pressure: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in NODE_KINDS:
            raise InputError(f"chambers.{self.name}.kind = {self.kind!r}: a boundary node is one of "
                             f"{', '.join(repr(k) for k in NODE_KINDS)}")
        if self.kind == "atmosphere":
            if self.pressure is not None:
                raise InputError(f"chambers.{self.name}.pressure: an atmosphere node has the gas's atmospheric "
                                 "pressure (gas.atmospheric_pressure); give no pressure, or kind = \"supply\"")
            return
        if self.pressure is None:
            raise InputError(f"chambers.{self.name}.pressure is missing: a supply node needs its gauge pressure "
                             "(e.g. pressure = \"8 bar\")")
        checks.within(f"chambers.{self.name}.pressure", self.pressure, "pressure")
        object.__setattr__(self, "pressure", float(self.pressure))

    def absolute_pressure(self, gas) -> float:
        """Its absolute pressure [Pa] with the gas ``gas``: a supply's gauge pressure plus
        ``gas.atmospheric_pressure``, the atmosphere's that pressure."""
        return gas.atmospheric_pressure + (self.pressure or 0.0)


@dataclass(frozen=True)
class Connection:
    """A connection between two chambers (``[connections.NAME]``): its flow law and its valve.

    Parameters
    ----------
    name : str
    source, target : str
        The chambers it joins (``from``, ``to``); its mass flow is positive from ``source`` to ``target``.
    pipe : Pipe
        Its flow law and the law's keys (:class:`~airspring.model.components.Pipe`).
    valve : {"open", "closed"} or float
        The valve's state: its open factor 1 or 0 (:data:`VALVE_STATES`), or a proportional valve's
        open factor in [0, 1], which scales the connection's mass flow: ``o mdot`` (the flow law's
        states, an air column's mass flow, are the fully open connection's).
    """

    name: str
    source: str
    target: str
    pipe: Pipe
    valve: str = "open"

    def __post_init__(self) -> None:
        v = self.valve
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            if not 0.0 <= v <= 1.0:  # NaN fails too
                raise InputError(f"connections.{self.name}.valve = {v!r}: a proportional valve's open factor must "
                                 f"be in [0, 1] (or one of {', '.join(repr(k) for k in VALVE_STATES)})")
            object.__setattr__(self, "valve", float(v))
        elif v not in VALVE_STATES:
            raise InputError(f"connections.{self.name}.valve = {v!r}: must be one of "
                             f"{', '.join(repr(k) for k in VALVE_STATES)}, or an open factor in [0, 1]")
        if self.source == self.target:
            raise InputError(f"connections.{self.name}: from = to = {self.source!r}: a connection joins two "
                             "different chambers")

    @property
    def open_factor(self) -> float:
        """The valve's open factor [-] (1 open, 0 closed, between: a proportional valve)."""
        return self.valve if isinstance(self.valve, float) else VALVE_STATES[self.valve]


@dataclass(frozen=True)
class Network:
    """The chambers and connections of one suspension's air.

    Parameters
    ----------
    volumes : tuple of Volume
        The rigid chambers (after the spring, chamber 0, named :attr:`spring`).
    connections : tuple of Connection
    spring : str
        The (first) spring chamber's name.
    springs : tuple of SpringChamber
        Further springs (chambers 1.., before the volumes), moved by the rig in their pattern.
    nodes : tuple of Node
        Boundary nodes (a supply, the atmosphere): after the chambers in :meth:`index`.
    """

    volumes: tuple[Volume, ...] = ()
    connections: tuple[Connection, ...] = ()
    spring: str = "spring"
    springs: tuple[SpringChamber, ...] = ()
    nodes: tuple[Node, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "springs", tuple(self.springs))
        object.__setattr__(self, "volumes", tuple(self.volumes))
        object.__setattr__(self, "connections", tuple(self.connections))
        object.__setattr__(self, "nodes", tuple(self.nodes))
        names = self.names
        seen = set()
        for n in names:
            if n in seen:
                raise InputError(f"chambers.{n}: two chambers of this name (chamber names must be unique)")
            seen.add(n)
        cnames = [c.name for c in self.connections]
        if len(set(cnames)) != len(cnames):
            raise InputError(f"connections: names must be unique, got {', '.join(cnames)}")
        for c in self.connections:
            for key, end in (("from", c.source), ("to", c.target)):
                if end not in seen:
                    raise InputError(f"connections.{c.name}.{key} = {end!r}: no such chamber; chambers: "
                                     f"{', '.join(names)}")
            if c.source in self.node_names and c.target in self.node_names:
                raise InputError(f"connections.{c.name}: from = {c.source!r} and to = {c.target!r} are both boundary "
                                 "nodes (supply, atmosphere); a connection joins a chamber to a chamber or a node")

    @property
    def chamber_names(self) -> tuple[str, ...]:
        """The chambers' names: the springs (the first spring first), then the volumes."""
        return (self.spring,) + tuple(k.name for k in self.springs) + tuple(v.name for v in self.volumes)

    @property
    def node_names(self) -> tuple[str, ...]:
        """The boundary nodes' names."""
        return tuple(b.name for b in self.nodes)

    @property
    def names(self) -> tuple[str, ...]:
        """The chambers' names, then the boundary nodes': the core's node index."""
        return self.chamber_names + self.node_names

    def index(self, chamber: str) -> int:
        """The position of ``chamber`` (a chamber or a boundary node) among :attr:`names` (the
        core's chamber index; boundary nodes after the chambers)."""
        try:
            return self.names.index(chamber)
        except ValueError:
            raise InputError(f"chamber {chamber!r}: no such chamber; chambers: "
                             f"{', '.join(self.names)}") from None

    def node(self, kind: str):
        """The boundary node of ``kind`` ("supply", "atmosphere"), or None; InputError when there are
        several supplies (which one would be ambiguous)."""
        found = [b for b in self.nodes if b.kind == kind]
        if kind == "supply" and len(found) > 1:
            raise InputError(f"chambers {', '.join(b.name for b in found)}: {len(found)} supply nodes; the levelling "
                             "valve fills from the network's supply node, so give one")
        return found[0] if found else None

    def ends(self) -> list[tuple[int, int]]:
        """Each connection's ``(from, to)`` chamber indices."""
        return [(self.index(c.source), self.index(c.target)) for c in self.connections]

    def with_pattern(self, pattern) -> "Network":
        """The network with the further springs' patterns ``{name: pattern}`` (others kept)."""
        pattern = dict(pattern)
        unknown = set(pattern) - {k.name for k in self.springs}
        if unknown:
            raise InputError(f"pattern of {', '.join(sorted(unknown))}: no such further spring; further springs: "
                             f"{', '.join(k.name for k in self.springs) or 'none'}")
        return replace(self, springs=tuple(replace(k, pattern=float(pattern.get(k.name, k.pattern)))
                                           for k in self.springs))

    def with_valve(self, connection: str, valve: str) -> "Network":
        """The network with the valve of ``connection`` set to ``valve`` ("open", "closed" or an
        open factor in [0, 1])."""
        if connection not in {c.name for c in self.connections}:
            raise InputError(f"connection {connection!r}: no such connection; connections: "
                             f"{', '.join(c.name for c in self.connections) or 'none'}")
        return replace(self, connections=tuple(replace(c, valve=valve) if c.name == connection else c
                                               for c in self.connections))

    def joined(self, chamber: int = 0) -> set:
        """The indices of the chambers joined to ``chamber`` (0: the first spring) through connections
        whose valves are open, it included; not through a boundary node (whose pressure is fixed)."""
        joined, grew = {chamber}, True
        ends = self.ends()
        nodes = set(range(len(self.chamber_names), len(self.names)))
        while grew:
            grew = False
            for c, (a, b) in zip(self.connections, ends):
                if c.open_factor > 0 and (a in joined) != (b in joined) and not {a, b} & nodes:
                    joined |= {a, b}
                    grew = True
        return joined

    def joined_volume(self) -> float:
        """The volume [m^3] of the rigid chambers joined to the spring through connections whose
        valves are open: what a slow compression of the spring compresses besides the spring
        (a boundary node joins nothing: :meth:`joined`)."""
        joined = self.joined(0)
        first = 1 + len(self.springs)
        return float(sum(v.volume for i, v in enumerate(self.volumes, first) if i in joined))

    def open_volume(self, spring_volume: float) -> float:
        """The spring's ``spring_volume`` [m^3] and :meth:`joined_volume`: the volume that a slow,
        isothermal compression of the spring compresses."""
        return spring_volume + self.joined_volume()


def core_parts(model, rig: str) -> None:
    """Set the network's parts of a :class:`~airspring.model.core.Model` of B designs of one
    structure (``model.suspensions``, its rig's name ``rig``).

    Sets ``chamber_labels`` (in the state names: ``s`` the spring, ``r`` today's reservoir, else the
    chambers' names), ``spring_geometries`` and ``pattern`` (the further springs: chamber k,
    1 <= k <= their number, is further spring k - 1), ``fixed_volume`` (None for a spring),
    ``connections`` (``(law, from, to)``, each law stacked over the designs), ``connection_labels``
    (``pipe`` for today's pipe), ``open`` (each connection's open factor per design) and ``nodes``
    (the boundary nodes, :class:`~airspring.model.nodes.Nodes`, or None).
    """
    from .geometry import Geometry

    sus = model.suspensions
    nets = [s.topology() for s in sus]
    net = nets[0]
    model.chamber_labels = ["s"] + (["r"] if sus[0].network is None else list(net.chamber_names[1:]))
    model.spring_geometries = [Geometry(n.springs[k].spring for n in nets) for k in range(len(net.springs))]
    model.pattern = [np.array([n.springs[k].pattern for n in nets], float) for k in range(len(net.springs))]
    from .rigs import rig_class

    if net.springs and not (rig_class(rig).drives_height or rig_class(rig).per_spring):  # patterns of a driven height, or the ports
        raise InputError(f"a network of {1 + len(net.springs)} springs ({', '.join(net.chamber_names[:1 + len(net.springs)])}) "
                         f"runs on the stiffness rig only, or the ports rig (rig = {rig!r})")
    model.fixed_volume = [None] * (1 + len(net.springs)) + [np.array([n.volumes[i].volume for n in nets], float)
                                                            for i in range(len(net.volumes))]
    model.connections = []
    for k, (a, b) in enumerate(net.ends()):
        flaw = net.connections[k].pipe.flow_law_class()
        model.connections.append((flaw.stack([flaw.from_pipe(n.connections[k].pipe, s.gas)
                                              for n, s in zip(nets, sus)]), a, b))
    model.connection_labels = [c.name for c in net.connections]
    model.open = [np.array([n.connections[k].open_factor for n in nets], float) for k in range(len(net.connections))]
    from .nodes import nodes_part

    model.nodes = nodes_part(model, nets, sus)  # the boundary nodes (model/nodes.py), None without
