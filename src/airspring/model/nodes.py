"""The boundary nodes of a network as a part of the model core: a supply and the atmosphere.

A boundary node (``[chambers.NAME] kind = "supply"`` / ``"atmosphere"``,
:class:`airspring.model.network.Node`) is a node of fixed absolute pressure that connections may
join with any flow law and valve (a leak orifice to the atmosphere, a supply line through a check
valve, a proportional valve):

* its pressure: a supply's ``pressure`` (gauge) plus the gas's atmospheric pressure, the
  atmosphere's ``gas.atmospheric_pressure``; its gradient is zero;
* its temperature (chamber laws with one, ``heat_transfer``): the gas's temperature
  ``gas.temperature``, the ambient one. Air a node gives enters a chamber at it: the core's
  upwind-blended enthalpy ``c_p T`` of the connection (docs/theory.md section 5) takes the node's
  temperature when the node is upstream; air a chamber gives to a node leaves at the chamber's;
* it has no air mass of its own. Instead its **air counter** ``NAME.air_given`` [kg] (a state,
  from 0) integrates the air it has given to the network, ``d(air_given)/dt = sum of o mdot out
  of the node``. So for each group of chambers that connections join, ``sum m_chamber - sum
  air_given = const`` (over the nodes in the group) is an exact linear invariant of the model
  (:meth:`airspring.model.core.Model.invariants`), which the integrators keep to rounding.

The core gives the nodes indices after its chambers (:meth:`airspring.model.network.Network.index`):
the connection loop reads their pressures (and temperatures) like a chamber's, and its air-mass
rate of a node is the node's inflow, which :meth:`Nodes.given` turns into its counter's rate (minus
it). A static analysis (:meth:`airspring.model.network.Network.joined_volume`) joins nothing
through a node.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Nodes", "nodes_part", "air_invariants"]


class Nodes:
    """The boundary nodes of B designs of one :class:`~airspring.model.core.Model`.

    Attributes
    ----------
    names : list of str
    first : int
        The core's index of the first node (the number of chambers).
    pressure, temperature : list of ndarray (B,) or float
        Each node's absolute pressure [Pa] and temperature [K].
    """

    def __init__(self, names, first: int, pressure, temperature) -> None:
        self.names, self.first = list(names), int(first)
        self.pressure, self.temperature = list(pressure), list(temperature)

    def take(self, index) -> "Nodes":
        return Nodes(self.names, self.first, [p[index] for p in self.pressure], [t[index] for t in self.temperature])

    def scalar(self) -> "Nodes":
        """This one-design part with float parameters (the core's fast path)."""
        return Nodes(self.names, self.first, [float(p[0]) for p in self.pressure],
                     [float(t[0]) for t in self.temperature])

    def end_pressure(self, i: int, chamber_pressure):
        """The pressure at end ``i`` of a connection at rest: a node's, else ``chamber_pressure``."""
        return self.pressure[i - self.first] if i >= self.first else chamber_pressure

    def extend(self, P: list, gP: list, T, gT, power, gpower, jacobian: bool) -> None:
        """Append the nodes' pressures (and, with a temperature, temperatures and zero powers) to
        the core's per-chamber lists, each with a zero gradient."""
        P += self.pressure
        if jacobian:
            gP += [{} for _ in self.names]
        if isinstance(T, list):
            T += self.temperature
            if jacobian:
                gT += [{} for _ in self.names]
            power += [0.0] * len(self.names)
            gpower += [{} for _ in self.names]

    def given(self, rates: list, gdm: list, counters) -> None:
        """Turn the nodes' air-mass rates (their inflow, as the connection loop adds it) into their
        counters' rates (the air given: minus the inflow), in place; ``counters`` their states."""
        for k, j in enumerate(counters):
            rates[j] = -rates[j]
            i = self.first + k
            gdm[i] = {c: -v for c, v in gdm[i].items()}


def nodes_part(model, nets, suspensions):
    """The :class:`Nodes` of a model's networks ``nets`` (one per design), or None without nodes."""
    net = nets[0]
    if not net.nodes:
        return None
    col = lambda f: np.array([f(n, s) for n, s in zip(nets, suspensions)], float)  # noqa: E731
    return Nodes(net.node_names, len(net.chamber_names),
                 [col(lambda n, s, k=k: n.nodes[k].absolute_pressure(s.gas)) for k in range(len(net.nodes))],
                 [col(lambda n, s: s.gas.temperature) for _ in net.nodes])


def air_invariants(model) -> list:
    """:meth:`airspring.model.core.Model.invariants` of ``model``: per group of chambers and nodes
    that connections whose valve is not closed in every design join, ``c`` (n,) with 1 at each
    chamber's air mass, -1 at each node's air counter (the air it has given), and, for the levelling
    valve's chamber's group, -1 at ``level.air_in`` and +1 at ``level.air_out``."""
    L = model.layout
    nch = len(model.chamber_laws)
    parent = list(range(nch + len(L.node_air)))

    def root(i):
        while parent[i] != i:
            i = parent[i]
        return i

    for (_, a, b), o in zip(model.connections, model.open):
        if np.any(o != 0.0):  # a valve closed in every design joins nothing
            parent[root(a)] = root(b)
    out = []
    for r in sorted({root(i) for i in range(len(parent))}):
        c = np.zeros(model.n)
        for i in range(len(parent)):
            if root(i) == r:
                if i < nch:
                    c[L.chamber_mass[i]] = 1.0
                else:
                    c[L.node_air[i - nch]] = -1.0
        if model.levelling is not None and root(model.levelling.chamber) == r:
            c[model.levelling.air_in], c[model.levelling.air_in + 1] = -1.0, 1.0
        out.append(c)
    return out
