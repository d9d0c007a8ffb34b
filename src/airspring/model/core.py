"""The one model core: a vectorised right-hand side with its analytic Jacobian, assembled from parts.

Every engine -- time marching (one run or a batch), harmonic balance, switching, steady states
and the linearization -- evaluates :meth:`Model.evaluate`; no engine keeps a copy of a law.

Parts (Nieto et al. 2008, eq. 20 as corrected in docs/theory.md sections 2, 4, 5):

* a **rig** (:mod:`airspring.model.rigs`) that owns its states and gives the spring height ``z``;
* **chambers**: the spring (volume ``V_s(z)``, area ``A_s(z)``) and, when present, the
  reservoir (volume ``V_r``); each holds its air mass ``m`` as a state (so air is conserved
  exactly through any input, steps included, docs/theory.md section 5) and has a chamber law
  (:mod:`airspring.physics.chambers`) giving its pressure ``P(m, V, q)``;
* **connections** between chambers, each with a flow law (:mod:`airspring.physics.flow`)
  giving the mass flow ``mdot(P_up, P_down, q)`` and the rates of any states it owns.

Equations: ``dm_up/dt = -mdot``, ``dm_down/dt = +mdot`` for every connection; the air spring's force
is ``F_air = (P_s - p_atm) A_s(z)`` (gauge pressure on the area, docs/theory.md section 1); the rig's states
move under the spring unit's force ``F = F_air - F_d(dz/dt) + F_stop(z)`` (a damper and stops
beside the spring, :mod:`airspring.model.force_elements`); a network's springs each have their height
and unit force (:mod:`airspring.model.spring_units`: the generalized force on the stiffness rig,
each spring's own on the ports rig).

Input rate: the damper (on the mass or stiffness rig) and the tyre's damping (quarter car) need the
input's time derivative; :meth:`Model.evaluate` takes it as ``edot`` (None: 0) and gives
``d(rates)/d(edot)`` as ``Evaluation.input_rate_jacobian`` (None where no part uses it,
:attr:`Model.uses_input_rate`). The state layout is built from the parts (:class:`StateLayout`) and known here only.

A :class:`Model` holds B designs of one structure (the same rig, laws and chambers), their
parameters as arrays of shape (B,); :meth:`evaluate` takes states (B, n) and inputs (B,) and
returns the rates, and on request the Jacobian (B, n, n) and the derivative with respect to the
input (B, n), assembled by the chain rule from the laws' partial derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import math

import numpy as np

from ..errors import InputError
from ..physics.chambers import UPWIND_BLEND, chamber_law
from .geometry import Geometry as _Geometry, scalar_copy as _floats
from .force_elements import ForceElements, element_key
from .levelling_valve import LevellingValve
from .network import core_parts
from .nodes import air_invariants
from .rigs import Rig, rig_class
from .spring_units import spring_units, unit_forces

__all__ = ["Model", "StateLayout", "Evaluation", "structure_key", "group_by_structure"]


@dataclass(frozen=True)
class StateLayout:
    """Names of the states, in order, and where each part's states sit.

    Attributes
    ----------
    names : tuple of str
        ``("x", "v", "m_s", "m_r", ...)``: rig states, then each chamber's air mass and own
        states, then each connection's states (prefixed by the part, e.g. ``"pipe.mdot"``).
    rig : slice
    chamber_mass : tuple of int
        Index of each chamber's air mass.
    chamber_states : tuple of slice
    connection_states : tuple of slice
    force_states : tuple of slice
        Each force element's states (:mod:`airspring.model.force_elements`), after every other
        state (``"friction.F"``...).
    node_air : tuple of int
        Each boundary node's air counter ``NAME.air_given`` (:mod:`airspring.model.nodes`), after
        the chambers' states.
    """

    names: tuple[str, ...]
    rig: slice
    chamber_mass: tuple[int, ...]
    chamber_states: tuple[slice, ...]
    connection_states: tuple[slice, ...]
    force_states: tuple[slice, ...] = ()
    node_air: tuple[int, ...] = ()

    @property
    def size(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of the state called ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise InputError(f"state {name!r}: no such state; states: {', '.join(self.names)}") from None


@dataclass
class Evaluation:
    """What :meth:`Model.evaluate` returns.

    Attributes
    ----------
    rates : ndarray, (B, n)
        du/dt.
    jacobian : ndarray, (B, n, n) or None
        d(du/dt)/du.
    input_jacobian : ndarray, (B, n) or None
        d(du/dt)/de (e: the rig's input).
    signals : dict of ndarray (B,)
        ``z``, ``area``, ``volume`` (spring), ``ps``, ``pr`` (NaN for a closed spring), ``force``,
        ``mass_flow`` (first connection; 0 if none), ``chamber_pressure_i`` [Pa] of every chamber i
        and ``connection_flow_k`` [kg/s] of every connection k (a network's, in their order), the
        rig's signals, and ``physical`` (bool: volumes, area, pressures and air masses all > 0).
    force_gradient : ndarray, (B, n + 1) or None
        dF/du and, in the last column, dF/de (for linearized outputs).
    input_rate_jacobian : ndarray, (B, n) or None
        d(du/dt)/d(edot) (None when :attr:`Model.uses_input_rate` is False).
    force_rate_gradient : ndarray, (B,) or None
        dF/d(edot) (a damper on the stiffness rig), with the Jacobian.
    """

    rates: np.ndarray
    jacobian: np.ndarray | None
    input_jacobian: np.ndarray | None
    signals: dict
    force_gradient: np.ndarray | None = None
    input_rate_jacobian: np.ndarray | None = None
    force_rate_gradient: np.ndarray | None = None


def structure_key(suspension, rig) -> tuple:
    """What must agree for designs to share one :class:`Model`: the rig, the laws, the network's
    chambers and connections (each one's ends and flow law), the force elements (damper kind,
    stops) and the wheel."""
    net = suspension.topology()
    links = tuple((a, b, c.pipe.flow_law_class(), c.open_factor == 0.0) for c, (a, b) in zip(net.connections, net.ends()))
    return (rig_class(rig), chamber_law(suspension.gas.thermal), len(net.springs), len(net.volumes), links,
            suspension.network is None, element_key(suspension), suspension.wheel is not None, len(net.nodes))


def group_by_structure(suspensions, rig) -> list[list[int]]:
    """Indices of ``suspensions`` grouped so that each group can share a :class:`Model`."""
    groups: dict[tuple, list[int]] = {}
    for i, s in enumerate(suspensions):
        groups.setdefault(structure_key(s, rig), []).append(i)
    return list(groups.values())


def _comb(*terms) -> dict:
    """``sum c g`` over pairs of a coefficient c and a sparse gradient g ``{column: value}``."""
    out: dict = {}
    for c, g in terms:
        for k, v in g.items():
            out[k] = out.get(k, 0.0) + c * v
    return out


def _add(g: dict, pairs) -> None:
    """Add ``(column, value)`` pairs into the sparse gradient g."""
    for k, v in pairs:
        g[k] = g.get(k, 0.0) + v


def _temperatures(chambers, cols, jacobian):
    """Each chamber's temperature [K] and its gradient, and zero enthalpy-flow powers [W] (with
    their gradients) for the connections to add to: ``(T, gT, power, gpower)``."""
    T, gT = [], []
    for law, im, qs, V, q, gV in chambers:
        t, t_m, t_V, t_q = law.temperature(cols[im], V, q)
        T.append(t)
        if jacobian:
            g = _comb((t_V, gV))
            _add(g, [(im, t_m)])
            _add(g, zip(qs, t_q or ()))
            gT.append(g)
    return T, gT, [0.0] * len(T), [{} for _ in T]


class _ScalarParts:
    """The parts of a one-design :class:`Model` with float parameters."""

    def __init__(self, model: "Model") -> None:
        self.rig, self.elements = _floats(model.rig), model.elements.scalar()
        self.geometry = model.geometry.scalar()
        self.chamber_laws = [_floats(law) for law in model.chamber_laws]
        self.fixed_volume = [None if v is None else float(v[0]) for v in model.fixed_volume]
        self.spring_geometries = [g.scalar() for g in model.spring_geometries]
        self.pattern = [float(p[0]) for p in model.pattern]
        self.connections = [(_floats(law), a, b) for law, a, b in model.connections]
        self.open = [float(o[0]) for o in model.open]
        self.p_atm = float(model.p_atm[0])
        self.thermal, self.blend = model.thermal, float(model.blend[0])
        self.levelling = None if model.levelling is None else model.levelling.scalar()
        self.nodes = None if model.nodes is None else model.nodes.scalar()


class Model:
    """The assembled nonlinear model of B single-pipe suspensions (or closed springs) of one
    structure on one rig.

    Parameters
    ----------
    suspensions : Suspension or sequence of Suspension
        Each with one pipe (or none: a closed spring); all with the same laws (see
        :func:`group_by_structure`).
    rig : {"mass", "stiffness", "quarter"} or Rig subclass
    levelling : bool
        Include the levelling valve of ``[levelling]`` (:mod:`airspring.model.levelling_valve`; only the
        level run does; every other engine leaves it out, as a closed valve).

    Attributes
    ----------
    layout : StateLayout
    B : int
        Number of designs.
    """

    def __init__(self, suspensions, rig: "str | type[Rig]" = "mass", *, levelling: bool = False) -> None:
        if not isinstance(suspensions, (list, tuple)):
            suspensions = [suspensions]
        if not suspensions:
            raise InputError("a model needs at least one suspension")
        self.suspensions = list(suspensions)
        keys = {structure_key(s, rig) for s in self.suspensions}
        if len(keys) > 1:
            raise InputError("a model's designs must share their structure (rig, laws, reservoir); "
                             "group them with group_by_structure")
        first = self.suspensions[0]
        self.B = len(self.suspensions)
        self.rig = rig_class(rig)(self.suspensions)
        self.elements = ForceElements(self.suspensions)
        self.geometry = _Geometry(s.spring for s in self.suspensions)
        col = lambda f: np.array([f(s) for s in self.suspensions], float)  # noqa: E731
        self.p_atm = col(lambda s: s.gas.atmospheric_pressure)
        self.P0 = col(lambda s: s.static_pressure)
        self.closed = first.is_closed
        # chambers: the spring, then the reservoir, each law built for its chamber
        claw = chamber_law(first.gas.thermal)
        chambers = [s.chambers() for s in self.suspensions]
        self.chamber_laws = [claw.stack([claw.from_chamber(s.gas, s.static_pressure, ch[i])
                                         for s, ch in zip(self.suspensions, chambers)])
                             for i in range(len(chambers[0]))]
        self.thermal = bool(claw.has_temperature)
        self.blend = UPWIND_BLEND * self.P0  # the width of the upwind blend [Pa]
        core_parts(self, rig_class(rig).name)
        self.levelling = LevellingValve(self.suspensions, self.thermal) if levelling else None
        self.layout = self._layout()
        self.name = first.name if self.B == 1 else "batch"
        self._one = None

    # -- structure --------------------------------------------------------------------------------
    def _layout(self) -> StateLayout:
        names = list(self.rig.state_names)
        rig = slice(0, len(names))
        cm, cs, ks = [], [], []
        labels = self.chamber_labels
        for i, law in enumerate(self.chamber_laws):
            cm.append(len(names))
            names.append(f"m_{labels[i]}")
            start = len(names)
            names += [f"{labels[i]}.{q}" for q in law.state_names]
            cs.append(slice(start, len(names)))
        na = tuple(range(len(names), len(names) + len(self.nodes.names))) if self.nodes is not None else ()
        names += [f"{b}.air_given" for b in (self.nodes.names if self.nodes is not None else ())]
        for (law, _, _), label in zip(self.connections, self.connection_labels):
            start = len(names)
            names += [f"{label}.{q}" for q in law.state_names]
            ks.append(slice(start, len(names)))
        if self.levelling is not None:
            self.levelling.start = len(names)
            names += [f"level.{q}" for q in self.levelling.state_names]
        fs = []
        for slot, law in zip(self.elements.slots, self.elements.laws):
            start = len(names)
            names += [f"{slot}.{q}" for q in law.state_names]
            fs.append(slice(start, len(names)))
        self.elements.states = fs
        return StateLayout(tuple(names), rig, tuple(cm), tuple(cs), tuple(ks), tuple(fs), na)

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.layout.names

    @property
    def n(self) -> int:
        return self.layout.size

    @property
    def uses_input_rate(self) -> bool:
        """True when the rates depend on the input's derivative ``edot`` (a damper on a rig whose
        height moves with the input; the tyre's damping)."""
        return self.rig.uses_input_rate or (self.elements.uses_rate and self.rig.lower_state is None
                                                    and not self.rig.per_spring)

    def take(self, index) -> "Model":
        """The designs ``index`` (an int array; repeats allowed: collocation points)."""
        index = np.asarray(index, int)
        new = object.__new__(Model)
        new.suspensions = [self.suspensions[i] for i in index]
        new.B = int(index.size)
        new.rig, new.elements = self.rig.take(index), self.elements.take(index)
        new.geometry = self.geometry.take(index)
        new.p_atm, new.P0, new.closed = self.p_atm[index], self.P0[index], self.closed
        new.thermal, new.blend = self.thermal, self.blend[index]
        new.chamber_laws = [law.take(index) for law in self.chamber_laws]
        new.fixed_volume = [None if v is None else v[index] for v in self.fixed_volume]
        new.spring_geometries = [g.take(index) for g in self.spring_geometries]
        new.pattern = [p[index] for p in self.pattern]
        new.connections = [(law.take(index), a, b) for law, a, b in self.connections]
        new.open = [o[index] for o in self.open]
        new.chamber_labels, new.connection_labels = self.chamber_labels, self.connection_labels
        new.levelling = None if self.levelling is None else self.levelling.take(index)
        new.nodes = None if self.nodes is None else self.nodes.take(index)
        new.layout = self.layout
        new.name = self.name
        new._one = None
        return new

    def with_open(self, connection: int, value) -> "Model":
        """A copy with the valve of ``connection`` open (1) or closed (0) for every design."""
        new = self.take(np.arange(self.B))
        new.open = list(self.open)
        new.open[connection] = np.broadcast_to(np.asarray(value, float), (self.B,)).copy()
        return new

    # -- states ---------------------------------------------------------------------------------
    def _volumes0(self):
        V0 = [self.geometry.V0] + [g.V0 for g in self.spring_geometries]
        return [V0[i] if v is None else v for i, v in enumerate(self.fixed_volume)]

    def equilibrium(self) -> np.ndarray:
        """The static equilibrium states (B, n): rig at rest, static pressure in every chamber."""
        u = np.zeros((self.B, self.n))
        L = self.layout
        for i, (law, V) in enumerate(zip(self.chamber_laws, self._volumes0())):
            u[:, L.chamber_mass[i]] = law.mass(self.P0, V)
            u[:, L.chamber_states[i]] = law.initial_state(self.P0, V)
        for k, (law, a, b) in enumerate(self.connections):
            ends = (self.P0, self.P0) if self.nodes is None else (self.nodes.end_pressure(a, self.P0),
                                                                  self.nodes.end_pressure(b, self.P0))
            u[:, L.connection_states[k]] = law.initial_state(*ends)
        for law, sl in zip(self.elements.laws, L.force_states):
            u[:, sl] = law.initial_state((self.B,))
        return u

    def scales(self) -> np.ndarray:
        """Typical magnitude of each state (B, n), for tolerances and Newton scaling."""
        s = np.ones((self.B, self.n))
        L = self.layout
        s[:, L.rig] = self.rig.state_scales()
        for i, (law, V) in enumerate(zip(self.chamber_laws, self._volumes0())):
            s[:, L.chamber_mass[i]] = law.mass(self.P0, V)
            s[:, L.chamber_states[i]] = law.state_scales(self.P0, V)
        for k, (law, _, _) in enumerate(self.connections):
            s[:, L.connection_states[k]] = law.state_scales(self.P0)
        if self.levelling is not None:
            s[:, self.levelling.states] = self.levelling.state_scales(sum(s[:, i] for i in L.chamber_mass))
        for j in L.node_air:  # a node's air counter: the chambers' static air
            s[:, j] = sum(s[:, i] for i in L.chamber_mass)
        for law, sl in zip(self.elements.laws, L.force_states):
            s[:, sl] = law.state_scales((self.B,))
        return s

    def invariants(self) -> list[np.ndarray]:
        """Linear invariants ``c . u = const`` (each c of shape (n,)): the air mass of each group
        of chambers joined by connections whose valves are not closed (a closed spring's own air
        mass), less the air counters of the boundary nodes in the group (the air they have given,
        :mod:`airspring.model.nodes`); with a levelling valve, its group's air mass less the air in
        plus the air out."""
        return air_invariants(self)

    def height(self, u, e):
        """Spring height [m] (B,) of states u (B, n) at inputs e (B,)."""
        u = np.asarray(u, float)
        ur = [u[:, j] for j in range(self.layout.rig.start, self.layout.rig.stop)]
        return np.broadcast_to(self.rig.height(ur, np.asarray(e, float))[0], (u.shape[0],))

    @property
    def height_limits(self):
        """(lo, hi) heights (B,) between which the spring laws are physical (with a 1 um margin)."""
        return self.geometry.lo, self.geometry.hi

    # -- the right-hand side --------------------------------------------------------------------
    def rhs(self, u, e):
        """du/dt (B, n) for states u (B, n) and inputs e (B,)."""
        return self.evaluate(u, e, want_signals=False).rates

    def evaluate(self, u, e, *, edot=None, jacobian: bool = False, want_signals: bool = True) -> Evaluation:
        """Rates, and with ``jacobian`` the Jacobians, at states u (B, n) and inputs e (B,).

        The input e is the rig's: base displacement y [m] (mass rig), height change z - z0 [m]
        (stiffness rig) or road height [m] (quarter car); ``edot`` (B,) its time derivative [m/s]
        (None: 0). ``want_signals=False`` skips the named outputs (the integrators' path).

        The assembly works on state components (each a (B,) array, or a Python float for a single
        design, where NumPy's per-call overhead would dominate) and sparse gradients
        ``{column: d/d(column)}``, column n being the input; the laws' partial derivatives are
        chained through them.
        """
        u = np.asarray(u, float)
        e = np.asarray(e, float)
        B, n = u.shape
        one = B == 1
        parts = self._scalar_parts() if one else self
        cols = u[0].tolist() if one else [u[:, j] for j in range(n)]
        ee = float(e[0]) if one else e
        ed = 0.0 if edot is None else (float(np.asarray(edot, float).reshape(-1)[0]) if one
                                       else np.asarray(edot, float))
        L = self.layout
        r0 = L.rig.start
        ur = cols[L.rig]
        units = spring_units(parts, ur, ee, r0, n, cols)  # (z_a, gz_a, A, dA, V, dV, z, gz): spring_units.py
        _, _, A, dA, Vs, dVs, z, gz = units[0]  # z the unit's height (z_a the bellows', on an emergency spring)
        springs = [(u[4], u[5], u[1]) for u in units]  # (V_k, dV_k/dz_k, gz_k)
        rates: list = [0.0] * n
        grads: list[dict] = [{} for _ in range(n)]
        # chambers: pressures (and temperatures) and their gradients
        P, gP, ch = [], [], []
        thermal = parts.thermal
        for i, law in enumerate(parts.chamber_laws):
            im, qs = L.chamber_mass[i], range(L.chamber_states[i].start, L.chamber_states[i].stop)
            V = springs[i][0] if parts.fixed_volume[i] is None else parts.fixed_volume[i]
            q = tuple(cols[j] for j in qs)
            p, dp_dm, dp_dV, dp_dq = law.pressure(cols[im], V, q)
            P.append(p)
            gV = {}
            if jacobian and parts.fixed_volume[i] is None:
                gV = _comb((springs[i][1], springs[i][2]))
            if jacobian:
                g = _comb((dp_dV, gV))
                g[im] = g.get(im, 0.0) + dp_dm
                _add(g, zip(qs, dp_dq or ()))
                gP.append(g)
            ch.append((law, im, qs, V, q, gV))
        T, gT, power, gpower = _temperatures(ch, cols, jacobian) if thermal else ((), (), (), ())
        nch, air = len(P), L.chamber_mass + L.node_air  # boundary nodes after the chambers (model/nodes.py)
        if parts.nodes is not None:
            parts.nodes.extend(P, gP, T, gT, power, gpower, jacobian)
        # connections: mass flows and their states (and the enthalpy they carry)
        gdm: list[dict] = [{} for _ in P]
        mdot0 = 0.0
        flows = []  # each connection's mass flow (its signal ``connection_flow_k``)
        for k, (law, a, b) in enumerate(parts.connections):
            ks = range(L.connection_states[k].start, L.connection_states[k].stop)
            q = tuple(cols[j] for j in ks)
            o = parts.open[k]
            hot = thermal and getattr(law, "uses_temperature", False)
            if thermal:  # the air in the connection: the upstream chamber's, smoothly blended
                th = (math.tanh if one else np.tanh)((P[a] - P[b]) / parts.blend)
                w, dw = 0.5 * (1.0 + th), 0.5 * (1.0 - th * th) / parts.blend
                Tc = w * T[a] + (1.0 - w) * T[b]
                if jacobian:
                    gw = _comb((dw, gP[a]), (-dw, gP[b]))
                    gTc = _comb((w, gT[a]), (1.0 - w, gT[b]), (T[a] - T[b], gw))
            flow = law.mass_flow(P[a], P[b], q, Tc if hot else None)  # a FlowEval
            mdot = o * flow.mdot
            if k == 0:
                mdot0 = mdot
            flows.append(mdot)
            rates[air[a]] = rates[air[a]] - mdot
            rates[air[b]] = rates[air[b]] + mdot
            if law.state_names:
                st = law.state_rates(P[a], P[b], q, Tc if hot else None)  # a StateEval
                st_hot = hot and st.d_T is not None
                for c, j in enumerate(ks):
                    rates[j] = st.rate[c]
                    if jacobian:
                        grads[j] = _comb((st.d_up[c], gP[a]), (st.d_down[c], gP[b]),
                                         *(((st.d_T[c], gTc),) if st_hot else ()))
                        _add(grads[j], zip(ks, st.d_q[c]))
            if jacobian:
                hot_T = hot and flow.d_T is not None
                gm = _comb((o * flow.d_up, gP[a]), (o * flow.d_down, gP[b]), *(((o * flow.d_T, gTc),) if hot_T else ()))
                _add(gm, ((j, o * c) for j, c in zip(ks, flow.d_q)))
                gdm[a] = _comb((1.0, gdm[a]), (-1.0, gm))
                gdm[b] = _comb((1.0, gdm[b]), (1.0, gm))
            if thermal:  # m T ds/dt: a gets mdot (h_a - h_c), b gets mdot (h_c - h_b), h = c_p T
                cp, dT = parts.chamber_laws[a if a < nch else b].cp, T[a] - T[b]
                power[a] = power[a] + cp * mdot * (1.0 - w) * dT
                power[b] = power[b] + cp * mdot * w * dT
                if jacobian:
                    gdT = _comb((1.0, gT[a]), (-1.0, gT[b]))
                    gpower[a] = _comb((1.0, gpower[a]), (cp * (1.0 - w) * dT, gm), (cp * mdot * (1.0 - w), gdT),
                                      (-cp * mdot * dT, gw))
                    gpower[b] = _comb((1.0, gpower[b]), (cp * w * dT, gm), (cp * mdot * w, gdT), (cp * mdot * dT, gw))
        if parts.nodes is not None:  # the nodes' counters: the air they have given
            parts.nodes.given(rates, gdm, L.node_air)
        level = None if parts.levelling is None else parts.levelling.add(  # each spring's (z_k, gz_k)
            cols, [(un[0], un[1]) for un in units], P, gP, rates, grads, gdm, L.chamber_mass, jacobian)
        for i in range(len(P)):
            grads[air[i]] = gdm[i]
        # the chambers' own states (with temperature: driven by the enthalpy flows)
        for i, (law, im, qs, V, q, gV) in enumerate(ch):
            if not law.state_names:
                continue
            E = power[i] if thermal else 0.0
            r, r_m, r_V, r_q, r_E = law.state_rates(cols[im], V, q, E)
            for c, j in enumerate(qs):
                rates[j] = r[c]
                if jacobian:
                    g = _comb((r_V[c], gV), *(((r_E[c], gpower[i]),) if thermal else ()))
                    _add(g, [(im, r_m[c])])
                    _add(g, zip(qs, r_q[c]))
                    grads[j] = g
        # the springs' unit forces (air, damper, stops...) and the rig: model/spring_units.py
        Ps = P[0]
        F, F_air, gF, esig = unit_forces(parts, units, P, gP, ur, cols, ee, ed, r0, n, jacobian, rates, grads)
        if want_signals:
            pr = P[1] if nch > 1 else np.nan
            signals = {"z": z, "area": A, "volume": Vs, "ps": Ps, "pr": pr, "force": F, "mass_flow": mdot0,
                       "air_force": F_air, "damper_force": 0.0, "stop_force": 0.0}
            # every chamber's (and node's) pressure and connection's flow (a network's notes per connection)
            signals.update({f"chamber_pressure_{i}": p for i, p in enumerate(P)})
            signals.update({f"connection_flow_{k}": q for k, q in enumerate(flows)})
            signals.update(esig)  # the elements' (none without), each spring's force on the ports rig
            if thermal:
                signals["ts"] = T[0]
                signals["tr"] = T[1] if nch > 1 else np.nan
            signals.update(parts.rig.signals(ur, ee, F, ed))
            signals.update(level or {})
            phys = (A > 0) & (Vs > 0)
            for u_k in units[1:]:
                phys = phys & (u_k[2] > 0) & (u_k[4] > 0)
            for p in P:
                phys = phys & (p > 0)
            for im in L.chamber_mass:
                phys = phys & (cols[im] > 0)
            signals["physical"] = phys
            signals = {k: (np.array([v]) if one else v if np.ndim(v) else np.full(B, v)) for k, v in signals.items()}
        else:
            signals = {}
        if one:
            out = np.array(rates, float)[None, :]
        else:
            out = np.empty((B, n))
            for j, r in enumerate(rates):
                out[:, j] = r
        if not jacobian:
            return Evaluation(out, None, None, signals)
        J = np.zeros((n + 2, n + 2) if one else (B, n + 2, n + 2))
        grad_F = np.zeros(n + 2 if one else (B, n + 2))
        if one:
            for i, g in enumerate(grads):
                for k, c in g.items():
                    J[i, k] += c
            for k, c in gF.items():
                grad_F[k] += c
            J, grad_F = J[None], grad_F[None]
        else:
            for i, g in enumerate(grads):
                for k, c in g.items():
                    J[:, i, k] += c
            for k, c in gF.items():
                grad_F[:, k] += c
        rate = J[:, :n, n + 1] if self.uses_input_rate else None
        return Evaluation(out, J[:, :n, :n], J[:, :n, n], signals, grad_F[:, :n + 1], rate, grad_F[:, n + 1])

    def _scalar_parts(self):
        """The parts of a one-design model with float parameters (cached): the fast path of
        :meth:`evaluate` for single runs."""
        if self._one is None:
            self._one = _ScalarParts(self)
        return self._one

    # -- trajectories ---------------------------------------------------------------------------
    def outputs(self, U, e, edot=None) -> dict:
        """Signals along a trajectory of design 0: U (n, n_t) states, e (n_t,) inputs (edot their
        rates, None: 0).

        Returns the :class:`Evaluation` signals as arrays (n_t,) plus ``air_mass`` (the total air
        mass [kg]).
        """
        U = np.asarray(U, float)
        e = np.asarray(e, float)
        m = self.take(np.zeros(U.shape[1], int))
        with np.errstate(all="ignore"):
            sig = m.evaluate(U.T, e, edot=edot).signals
        sig["air_mass"] = sum(U[i] for i in self.layout.chamber_mass)
        return sig
