"""The nonlinear half car and full car: a rigid body on corners that each carry their nonlinear spring unit.

The vehicle and its geometry are :class:`airspring.model.vehicle_linear.Vehicle`'s (corner positions,
ISO 8855 axes, ``z_p = z - x theta + y phi`` at a body point (x, y): :meth:`Vehicle.corner_row`, the
row ``T_k``). Where the linear vehicle linearizes each corner's spring unit, this one keeps it whole:
each **corner group** is a model core :class:`~airspring.model.core.Model` of its suspension (the air
network: spring, reservoir, pipes or chambers; the damper, stops and friction; optionally the
levelling valve) on the ports rig (:class:`~airspring.model.rigs.PortsRig`), whose first states are
the springs' deflections ``d_s = z_s - z0_s`` [m] and rates ``w_s`` [m/s] with rates ``(w_s, F_s)``:
row ``2 s + 1`` of its rates is spring s's unit force ``F_s`` [N] and of its Jacobian that force's
exact gradient, with respect to ``d_s`` (column ``2 s``), ``w_s`` (``2 s + 1``) and the group's own
states (air masses, flows, element states). A group is one corner (:func:`spring_unit_model`), or
the S corners that ``[vehicle.links.*]`` join, one network
(:func:`airspring.model.corner_group.corner_group`: states ``d_0, w_0, d_1, w_1, ...``).

States of the composite (N of them): the body's ``q = (z, theta[, phi])`` [m, rad] and ``dq/dt``,
each wheel's ``x_w`` [m] and ``v_w`` [m/s] (absolute, from the static state), then each group's own
states (its model's states after the 2 S spring ports). Equations, for corner k (spring s of its
group), with the road y_k under its tyre:

    d_k = T_k q - x_wk,  w_k = T_k dq/dt - v_wk                              (the spring's ports)
    F_k = rates_g[2 s + 1](d, w, group states)                               (its spring unit)
    F_tk = max(0, F_t0k + k_tk (y_k - x_wk) + c_tk (dy_k/dt - v_wk)),  F_t0k = (m_k + m_wk) g
    M_b d2q/dt2 = sum_k T_k^T (F_k - m_k g)                                  (M_b = diag(M, I_y, I_x))
    m_wk dv_wk/dt = F_tk - F_k - m_wk g

(the one-sided tyre of :class:`airspring.model.rigs.QuarterCarRig`: in flight where the bracket is
negative). The body's weight is applied as the corners' static loads ``m_k g`` (``load.mass``, the
share each carries) at the corners: the static state is then exact (every spring at its static
pressure carries its share, the body and the wheels at rest). :class:`Vehicle` has checked that the
shares make the body's mass and centre of gravity within 1 %: that is all a config can leave between
``M g`` at the centre of gravity and the corners' loads (the inertia is the body's ``M``, ``I_y``, ``I_x``).

Jacobian: exact by the chain rule. The ports are linear in the composite's states, ``u_g = E_g X``
with a constant ``E_g``, so a group's rows are ``J_g E_g``; the body's rows ``M_b^-1 sum T_k^T dF_k``,
the wheels' ``(dF_t - dF_k)/m_w`` (tests/model/test_vehicle_nonlinear.py checks it against finite
differences). The groups' right-hand sides and Jacobians are their compiled kernels
(:class:`~airspring.model.compiled.CompiledModel`), else the Python core's :meth:`Model.evaluate`
(the same numbers, slower); the whole composite as one compiled call is
:class:`airspring.model.vehicle_kernel.VehicleKernel` (the marching engine's).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .core import Model

__all__ = ["CornerGroup", "VehicleNonlinear", "spring_unit_model", "corner_groups"]


def spring_unit_model(suspension, *, levelling: bool = False) -> Model:
    """The model core of one corner's spring unit on the ports rig (:class:`~airspring.model.rigs.PortsRig`:
    states ``d, w`` first, ``dd/dt = w``, ``dw/dt = F``; the mass rig with a unit mass and no gravity).
    Its static pressure is the one its ``load.mass`` holds, ``M g / A_s(z0)``
    (:attr:`Suspension.gauge_pressure`), as on the quarter car; ``levelling`` includes its
    ``[levelling]`` valve."""
    if levelling and suspension.levelling is None:
        raise InputError(f"pipe {suspension.name!r}: levelling = True but its config has no [levelling]")
    return Model([_held(suspension)], "ports", levelling=levelling)


def _held(s):
    """``s`` with the static pressure its load.mass holds (:func:`~airspring.model.vehicle_units.held_load`)."""
    from .vehicle_units import held_load

    return s.replace(load=held_load(s))


def corner_groups(vehicle, *, levelling: bool = False) -> list:
    """The vehicle's corner groups: an unlinked corner's spring unit alone
    (:func:`spring_unit_model`; with ``levelling`` its levelling valve where it has one), each group
    of corners joined by ``vehicle.links`` one network on the ports rig
    (:func:`airspring.model.corner_group.corner_group`, which drops the corners' own valves); with
    ``levelling``, a group under an axle valve (``vehicle.levelling``,
    :mod:`airspring.model.axle_levelling`) has that valve (sensor: the mean deflection of the axle's
    springs)."""
    from .axle_levelling import axle_valve, check_axles
    from .corner_group import corner_group, link_groups

    names = [c.name for c in vehicle.corners]
    axles = tuple(getattr(vehicle, "levelling", ()) or ()) if levelling else ()
    where = check_axles(vehicle, axles)
    by_group = {tuple(g): a for a in axles for g in [where[a.name]]}
    out = []
    for g in link_groups(names, vehicle.links):
        idx = tuple(names.index(c) for c in g)
        axle = by_group.get(tuple(g))
        if len(g) == 1 and axle is None:
            s = vehicle.corners[idx[0]].suspension
            out.append(CornerGroup(idx, spring_unit_model(s, levelling=levelling and s.levelling is not None),
                                   valve=g[0] if levelling and s.levelling is not None else ""))
            continue
        mine = [k for k in vehicle.links if k.source.split(".", 1)[0] in g]
        held = {c: _held(vehicle.corners[i].suspension) for c, i in zip(g, idx)}
        sus = corner_group(list(held.items()), mine)
        if axle is None:
            out.append(CornerGroup(idx, Model([sus], "ports")))
            continue
        sus = axle_valve(axle, sus, held)
        out.append(CornerGroup(idx, Model([sus], "ports", levelling=True), valve=axle.name))
    return out


@dataclass
class CornerGroup:
    """Corners whose springs are one model core (one corner, or springs linked in one network).

    Attributes
    ----------
    corners : tuple of int
        The vehicle's corner indices, in the order of the model's springs (spring s is corner
        ``corners[s]``).
    model : Model
        Its spring unit(s): the first ``2 S`` states are the ports ``d_s, w_s``.
    valve : str
        Its levelling valve's name: the axle's (``[vehicle.levelling.NAME]``) or the corner's own;
        empty without one.
    """

    corners: tuple
    model: Model
    kernel: object = field(default=None, repr=False)
    engine: str = "python"
    valve: str = ""  # the name of its levelling valve (an axle's, or the corner's own), "" without one

    @property
    def springs(self) -> int:
        return len(self.corners)

    def compile(self, engine: str = "compiled") -> None:
        """Use the compiled kernel where the model has one (``engine="compiled"``), else the Python core."""
        self.kernel, self.engine = None, "python"
        if engine == "compiled":
            from .compiled import CompiledModel, unsupported

            if unsupported(self.model) is None:
                self.kernel, self.engine = CompiledModel(self.model), "compiled"
        n = self.model.n
        self._r, self._J = np.zeros(n), np.zeros((n, n + 2))

    def evaluate(self, u, jacobian: bool):
        """``(rates (n,), J (n, n) or None)`` of the group's model at its states u (input 0)."""
        if self.kernel is not None:
            self._r[:] = 0.0
            if jacobian:
                self._J[:] = 0.0
            self.kernel.evaluate_kernel(u, 0.0, 0.0, self.kernel.P, self._r, self._J, jacobian)
            return self._r, (self._J[:, :u.size] if jacobian else None)
        ev = self.model.evaluate(u[None], np.zeros(1), jacobian=jacobian, want_signals=False)
        return ev.rates[0], (ev.jacobian[0] if jacobian else None)

    def spring_limits(self) -> list:
        """Per spring ``(z0, lo, hi)`` [m]: its static height and the range of its laws."""
        m = self.model
        geos = [m.geometry] + list(getattr(m, "spring_geometries", []))[:self.springs - 1]
        return [(float(g.z0[0]), float(g.lo[0]), float(g.hi[0])) for g in geos]


class VehicleNonlinear:
    """The nonlinear vehicle's right-hand side and exact Jacobian (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
        Its corners' suspensions are the spring units (each with its [wheel] and load.mass).
    groups : list of CornerGroup, optional
        The corner groups (each corner in exactly one); default :func:`corner_groups` (one per
        unlinked corner, one per group of linked corners).
    levelling : bool
        With the default groups: include each unlinked corner's levelling valve ([levelling]) and
        each axle valve ([vehicle.levelling.NAME], on its linked group).
    engine : {"compiled", "python"}
        The groups' kernels.
    """

    def __init__(self, vehicle, groups=None, *, levelling: bool = False, engine: str = "compiled") -> None:
        if engine not in ("compiled", "python"):
            raise InputError(f"engine = {engine!r}: must be 'compiled' or 'python'")
        self.vehicle = vehicle
        corners = vehicle.corners
        nc, nq = len(corners), len(vehicle.dofs)
        self.nc, self.nq = nc, nq
        if groups is None:
            groups = corner_groups(vehicle, levelling=levelling)
        seen = sorted(k for g in groups for k in g.corners)
        if seen != list(range(nc)):
            raise InputError(f"vehicle {vehicle.name!r}: the corner groups must hold each corner once, got "
                             + ", ".join("+".join(corners[k].name for k in g.corners) for g in groups))
        self.groups = list(groups)
        self.T = np.array([vehicle.corner_row(c.x, c.y) for c in corners])  # (nc, nq)
        s = [c.suspension for c in corners]
        g0 = float(vehicle.gravity)
        self.g = g0
        self.m = np.array([x.mass for x in s], float)
        self.mw = np.array([x.wheel.mass for x in s], float)
        self.kt = np.array([x.wheel.tyre_stiffness for x in s], float)
        self.ct = np.array([x.wheel.tyre_damping for x in s], float)
        self.Ft0 = (self.m + self.mw) * g0
        b = vehicle.body
        self.Mb = np.array([b.mass, b.pitch_inertia, b.roll_inertia or 0.0][:nq], float)
        self.weight = self.T.T @ (self.m * g0)  # the corners' static loads as generalized forces
        # the layout
        self.iq, self.iqd, self.ixw, self.ivw = 0, nq, 2 * nq, 2 * nq + nc
        off = 2 * nq + 2 * nc
        names = [f"body.{d}" for d in vehicle.dofs] + [f"body.v_{d}" for d in vehicle.dofs]
        names += [f"{c.name}.x_w" for c in corners] + [f"{c.name}.v_w" for c in corners]
        self.slices = []
        for g in self.groups:
            S, n = g.springs, g.model.n
            if n < 2 * S:
                raise InputError(f"corner group {'+'.join(corners[k].name for k in g.corners)}: its model has "
                                 f"{n} states, fewer than the 2 per spring of its ports")
            self.slices.append(slice(off, off + n - 2 * S))
            tag = "+".join(corners[k].name for k in g.corners)
            names += [f"{tag}.{x}" for x in g.model.state_names[2 * S:]]
            off += n - 2 * S
        self.N = off
        self.state_names = tuple(names)
        for g, sl in zip(self.groups, self.slices):
            E = np.zeros((g.model.n, self.N))  # u_g = E_g X
            for si, k in enumerate(g.corners):
                E[2 * si, self.iq:self.iq + nq] = self.T[k]
                E[2 * si, self.ixw + k] = -1.0
                E[2 * si + 1, self.iqd:self.iqd + nq] = self.T[k]
                E[2 * si + 1, self.ivw + k] = -1.0
            E[2 * g.springs:, sl] = np.eye(sl.stop - sl.start)
            g.E = E
            g.port = np.array(g.corners, int)
            g.compile(engine)
            g.u = np.zeros(g.model.n)
        self._check_static()

    # -- states ---------------------------------------------------------------------------------
    @property
    def engines(self) -> tuple:
        """Each group's kernel: ``"compiled"`` or ``"python"``."""
        return tuple(g.engine for g in self.groups)

    def equilibrium(self) -> np.ndarray:
        """The static state (N,): body and wheels at rest, every group at its model's equilibrium."""
        X = np.zeros(self.N)
        for g, sl in zip(self.groups, self.slices):
            X[sl] = g.model.equilibrium()[0, 2 * g.springs:]
        return X

    def scales(self) -> np.ndarray:
        """Typical magnitude of each state (N,), for the absolute tolerances: 1 mm and a body
        rotation of 1 mm at the corners, their rates at the body and wheel modes' frequencies,
        the groups' own states at their models' scales."""
        X = np.ones(self.N)
        nq, nc = self.nq, self.nc
        lever = np.maximum(np.max(np.abs(self.T[:, 1:]), axis=0), 0.1) if nq > 1 else np.array([])
        X[self.iq] = 1e-3
        X[self.iq + 1:self.iq + nq] = 1e-3 / lever
        k_body = max(float(np.sum(self.m)) * self.g / 0.05, 1.0)  # a body mode near 2 Hz: 5 cm static sag
        w_body = np.sqrt(k_body / self.Mb[0])
        X[self.iqd:self.iqd + nq] = X[self.iq:self.iq + nq] * w_body
        X[self.ixw:self.ixw + nc] = 1e-3
        X[self.ivw:self.ivw + nc] = 1e-3 * np.sqrt(self.kt / self.mw)
        for g, sl in zip(self.groups, self.slices):
            X[sl] = g.model.scales()[0, 2 * g.springs:]
        return X

    def invariants(self) -> list:
        """Per group, its model's linear invariants (air mass of each joined set of chambers, with
        a levelling valve's counters) as rows over the composite's states ``(group index, c (N,))``."""
        out = []
        for i, (g, sl) in enumerate(zip(self.groups, self.slices)):
            for c in g.model.invariants():
                row = np.zeros(self.N)
                row[sl] = c[2 * g.springs:]
                if np.any(c[:2 * g.springs]):  # pragma: no cover - air never depends on the ports
                    raise InputError("a group's invariant involves its ports")
                out.append((i, row))
        return out

    def ports(self, X):
        """``(d (nc,), w (nc,))``: each corner's spring deflection [m] and its rate [m/s]."""
        X = np.asarray(X, float)
        q, qd = X[self.iq:self.iq + self.nq], X[self.iqd:self.iqd + self.nq]
        return self.T @ q - X[self.ixw:self.ixw + self.nc], self.T @ qd - X[self.ivw:self.ivw + self.nc]

    def spring_limits(self) -> list:
        """Per corner ``(z0, lo, hi)`` [m] of its spring."""
        out = [None] * self.nc
        for g in self.groups:
            for k, lim in zip(g.corners, g.spring_limits()):
                out[k] = lim
        return out

    def tyre(self, X, y, ydot):
        """The tyres' contact forces F_t [N] (nc,) and whether each touches the road (bool)."""
        xw, vw = X[self.ixw:self.ixw + self.nc], X[self.ivw:self.ivw + self.nc]
        raw = self.Ft0 + self.kt * (np.asarray(y, float) - xw) + self.ct * (np.asarray(ydot, float) - vw)
        on = raw > 0.0
        return raw * on, on

    # -- the right-hand side ----------------------------------------------------------------------
    def evaluate(self, X, y, ydot, *, jacobian: bool = False):
        """``(dX/dt (N,), J (N, N) or None, F (nc,))`` at states X with the roads y [m] (nc,) and
        their rates dy/dt [m/s] (nc,) under the tyres; F the corners' spring unit forces [N]."""
        X = np.asarray(X, float)
        nq, nc = self.nq, self.nc
        iqd, ixw, ivw = self.iqd, self.ixw, self.ivw
        d, w = self.ports(X)
        out = np.empty(self.N)
        F = np.empty(nc)
        J = dF = None
        if jacobian:
            J = np.zeros((self.N, self.N))
            dF = np.empty((nc, self.N))
            J[:nq, iqd:iqd + nq] = np.eye(nq)
            J[ixw:ixw + nc, ivw:ivw + nc] = np.eye(nc)
        out[:nq] = X[iqd:iqd + nq]
        out[ixw:ixw + nc] = X[ivw:ivw + nc]
        for g, sl in zip(self.groups, self.slices):
            S2 = 2 * g.springs
            u = g.u
            u[0:S2:2] = d[g.port]
            u[1:S2:2] = w[g.port]
            u[S2:] = X[sl]
            r, Jg = g.evaluate(u, jacobian)
            F[g.port] = r[1:S2:2]
            out[sl] = r[S2:]
            if jacobian:
                JE = Jg @ g.E
                dF[g.port] = JE[1:S2:2]
                J[sl] = JE[S2:]
        Ft, on = self.tyre(X, y, ydot)
        out[iqd:iqd + nq] = (self.T.T @ F - self.weight) / self.Mb
        out[ivw:ivw + nc] = (Ft - F) / self.mw - self.g
        if jacobian:
            J[iqd:iqd + nq] = (self.T.T @ dF) / self.Mb[:, None]
            Jw = -dF / self.mw[:, None]
            k = np.arange(nc)
            Jw[k, ixw + k] -= on * self.kt / self.mw
            Jw[k, ivw + k] -= on * self.ct / self.mw
            J[ivw:ivw + nc] = Jw
        return out, J, F

    def _check_static(self) -> None:
        """Each corner's spring unit must carry its load at the static state (its model's force
        ``m_k g``): else the run would start with a jolt (a config whose static pressure is not the
        one its load needs)."""
        X0 = self.equilibrium()
        _, _, F = self.evaluate(X0, np.zeros(self.nc), np.zeros(self.nc))
        want = self.m * self.g
        bad = np.abs(F - want) > 1e-6 * np.maximum(want, 1.0)
        if np.any(bad):
            k = int(np.argmax(bad))
            c = self.vehicle.corners[k]
            raise InputError(f"vehicle.corners.{c.name}: its spring unit carries {F[k]:.6g} N at the static state, "
                             f"its load.mass {self.m[k]:.6g} kg needs {want[k]:.6g} N (g = {self.g:g} m/s^2)")
