"""The linear half car and full car: a rigid body on two or four of today's suspensions.

The body (mass M, pitch inertia I_y, roll inertia I_x about its centre of gravity) moves in heave
z [m], pitch theta [rad] and roll phi [rad] (the half car: heave and pitch), small perturbations of
the static state. Axes as ISO 8855: x forward, y left, z up, from the centre of gravity; a positive
pitch is nose down, a positive roll lifts the left side. A point (x, y) of the body moves up by

    z_p = z - x theta + y phi                                    (T_i q, the corner's row T_i)

Each corner i is one suspension of today's configs (any laws the core knows): its **spring unit**
(the air spring with its chambers and pipe, the damper, the stops and force laws at their tangent,
a levelling valve) is the core's linearization on the stiffness rig
(:func:`airspring.model.linearize.linearize` with ``rig="stiffness"``): input the deflection
``e_i = T_i q - x_wi`` [m] and its rate, output ``-F_i`` [N], with its own states ``w_i``:

    dw_i/dt = A_i w_i + B_i e_i + B1_i de_i/dt,      F_i = -(C_i w_i + D_i e_i + D1_i de_i/dt)

(F_i the unit's force up on the body, down on the wheel). The wheel (m_wi) stands on its tyre
(k_ti, c_ti; it stays on the road: a linear model cannot lift it) driven by the road y_i:

    M_b d2q/dt2      = sum_i T_i^T F_i                            (M_b = diag(M, I_y, I_x))
    m_wi dv_wi/dt    = -F_i + k_ti (y_i - x_wi) + c_ti (dy_i/dt - v_wi)

These are assembled analytically (the interconnection of python-control's ``interconnect``
written out: the corners' deflections are rows of the body and wheel states), no finite
differences. States ``q, dq/dt, x_w, v_w, w_1 ... w_n``; inputs the roads y_i and their rates:
``dX/dt = A X + B0 y + B1 dy/dt``, outputs ``C X + D0 y + D1 dy/dt`` (:data:`OUTPUT_KINDS`).

The static state of each corner is its own config's (its ``load.mass`` is the body's share on it);
:class:`Vehicle` checks that the shares carry the body: ``sum m_i = M``, ``sum m_i x_i = 0`` and
``sum m_i y_i = 0`` (the centre of gravity, 1 %).

Modes (:meth:`VehicleLinear.modes`) are picked by participation factors
(:func:`airspring.model.linearize.participation_weights`, as the quarter car's): heave, pitch,
roll by the body's states, the wheel hops by the wheels', and the pneumatic (and other spring
unit) modes by the corners' own states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .linearize import damp, mode_pole, participation_weights
from .suspension import Suspension
from .vehicle_units import corner_spring_linear  # noqa: F401  (public here too)

__all__ = ["Corner", "Body", "Seat", "Vehicle", "VehicleLinear", "Mode", "VEHICLE_KINDS", "CORNER_NAMES",
           "BODY_DOFS", "corner_spring_linear"]

#: The vehicles, with their corners (in this order) and their body's degrees of freedom.
VEHICLE_KINDS = {"half_car": ("F", "R"), "full_car": ("FL", "FR", "RL", "RR")}
CORNER_NAMES = VEHICLE_KINDS
#: The body's degrees of freedom per kind (heave [m], pitch [rad], roll [rad]).
BODY_DOFS = {"half_car": ("heave", "pitch"), "full_car": ("heave", "pitch", "roll")}
#: Loads carried by the corners must match the body to this [-] (mass and moments, as a share of M g
#: and of M g times the wheelbase).
LOAD_TOLERANCE = 0.01


@dataclass(frozen=True)
class Body:
    """The rigid body: mass M [kg], pitch inertia I_y [kg m^2] about the lateral axis through the
    centre of gravity, roll inertia I_x [kg m^2] (the full car only; None for a half car)."""

    mass: float
    pitch_inertia: float
    roll_inertia: float | None = None

    def __post_init__(self) -> None:
        for k in ("mass", "pitch_inertia") + (("roll_inertia",) if self.roll_inertia is not None else ()):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"vehicle.body.{k} = {v!r}: must be a finite number > 0")


@dataclass(frozen=True)
class Corner:
    """One corner: a single-pipe (or closed) suspension with ``[wheel]`` at (x, y) [m] from the
    centre of gravity (x forward, y left), on the road track ``track`` (``"left"``, ``"right"``,
    or ``"centre"`` for a half car's single track)."""

    name: str
    x: float
    y: float
    suspension: Suspension = field(repr=False)
    track: str = "centre"

    def __post_init__(self) -> None:
        s = self.suspension
        if s.wheel is None:
            raise InputError(f"vehicle.corners.{self.name}: its config has no [wheel] (mass, tyre_stiffness): "
                             "a corner needs its unsprung mass and tyre")
        if s.mass is None:
            raise InputError(f"vehicle.corners.{self.name}: its config has no load.mass: give the body's share "
                             "carried by this corner")
        if len(s.pipes) > 1:
            raise InputError(f"vehicle.corners.{self.name}: its spring has {len(s.pipes)} pipes "
                             f"({', '.join(p.name for p in s.pipes)}): choose one with pipe = \"NAME\"")


@dataclass(frozen=True)
class Seat:
    """A point of the body where comfort is judged: (x, y, z) [m] from the centre of gravity
    (z up: its height above it, the lever of pitch and roll for the horizontal accelerations)."""

    name: str
    x: float
    y: float
    z: float


@dataclass(frozen=True)
class Vehicle:
    """A half car (two corners ``F``, ``R``) or a full car (``FL``, ``FR``, ``RL``, ``RR``) with its
    seats; see the module docstring for the equations."""

    kind: str
    body: Body
    corners: tuple
    seats: tuple = ()
    gravity: float = 9.81
    name: str = "vehicle"
    links: tuple = ()
    levelling: tuple = ()  # axle valves (airspring.model.axle_levelling.AxleLevelling), nonlinear march only

    def __post_init__(self) -> None:
        if self.kind not in VEHICLE_KINDS:
            raise InputError(f"vehicle.kind = {self.kind!r}: must be one of {', '.join(map(repr, VEHICLE_KINDS))}")
        want = VEHICLE_KINDS[self.kind]
        got = tuple(c.name for c in self.corners)
        if sorted(got) != sorted(want):
            raise InputError(f"vehicle.corners: a {self.kind} has the corners {', '.join(want)}, got "
                             f"{', '.join(got) or 'none'}")
        if self.kind == "full_car" and self.body.roll_inertia is None:
            raise InputError("vehicle.body.roll_inertia is missing: a full_car rolls (e.g. \"400 kg*m^2\")")
        order = {n: i for i, n in enumerate(want)}
        object.__setattr__(self, "corners", tuple(sorted(self.corners, key=lambda c: order[c.name])))
        object.__setattr__(self, "links", tuple(self.links))
        self._check_loads()
        if self.links:  # the links' ends and the linked corners' shared pressure, gas (a clear error now)
            from .corner_group import corner_group, link_groups

            by = {c.name: c.suspension for c in self.corners}
            for g in link_groups(list(by), self.links):
                if len(g) > 1:
                    corner_group([(c, by[c]) for c in g], [k for k in self.links if k.source.split(".", 1)[0] in g])
        object.__setattr__(self, "levelling", tuple(self.levelling))
        if self.levelling:  # each axle valve's corners in one linked group (a clear error now)
            from .axle_levelling import check_axles

            check_axles(self, self.levelling)

    @property
    def dofs(self) -> tuple:
        """The body's degrees of freedom: ``("heave", "pitch")`` or ``("heave", "pitch", "roll")``."""
        return BODY_DOFS[self.kind]

    def corner_row(self, x: float, y: float) -> np.ndarray:
        """``T`` of a body point (x, y) [m]: its upward displacement per unit of each degree of
        freedom, ``z_p = z - x theta + y phi`` [m/m, m/rad]."""
        return np.array([1.0, -x, y][:len(self.dofs)])

    def _check_loads(self) -> None:
        m = np.array([c.suspension.mass for c in self.corners])
        x = np.array([c.x for c in self.corners])
        y = np.array([c.y for c in self.corners])
        M = self.body.mass
        span = max(float(np.ptp(x)), float(np.ptp(y)), 1e-3)
        if abs(m.sum() - M) > LOAD_TOLERANCE * M:
            raise InputError(f"vehicle.body.mass = {M:.6g} kg: the corners carry {m.sum():.6g} kg (their load.mass: "
                             + ", ".join(f"{c.name} {c.suspension.mass:.6g}" for c in self.corners)
                             + "); they must carry the body within 1 %")
        for what, lever in (("x (fore-aft)", x), ("y (lateral)", y)):
            moment = float(m @ lever)
            if abs(moment) > LOAD_TOLERANCE * M * span:
                raise InputError(f"vehicle: the corners' loads (load.mass) put the centre of gravity at {what} = "
                                 f"{moment / m.sum():.6g} m from the one the corner positions assume (0): make "
                                 "load.mass * position balance (e.g. front share = M * rear distance / wheelbase)")


#: The output kinds and their units: body displacements (heave [m], pitch, roll [rad]), a seat's
#: accelerations (vertical, longitudinal and lateral specific force in the body's axes
#: [m/s^2]), a corner's travel ``e_i`` [m] and dynamic tyre load [N].
OUTPUT_KINDS = {"heave": "m", "pitch": "rad", "roll": "rad", "a_z": "m/s^2", "a_x": "m/s^2", "a_y": "m/s^2",
                "travel": "m", "tyre_force": "N"}


@dataclass(frozen=True)
class Mode:
    """One mode: its name, pole [rad/s] (imaginary part >= 0), f_n [Hz] and zeta [-] (None where it
    is a real pole: overdamped or a relaxation; then ``time_constant`` [s]), its participation
    shares by group (``heave``, ``pitch``, ``roll``, ``wheel FL``..., ``spring FL``...: sum 1) and
    its shape (complex amplitudes of the body's degrees of freedom and the wheels' x_w, the
    largest body-point or wheel displacement 1)."""

    name: str
    pole: complex
    frequency: float | None
    damping_ratio: float | None
    time_constant: float | None
    participation: dict
    shape: dict

    def to_dict(self) -> dict:
        """By glossary keys: ``mode``, ``pole_per_s`` ([re, im]), ``mode_f_hz``, ``mode_damping_ratio``,
        ``mode_time_constant_s``, ``participation`` (``group``, ``participation``) and ``shape`` at
        the corners (``at``: ``body@FL``, ``wheel@FL``...; ``shape``: [re, im])."""
        return {"mode": self.name, "pole_per_s": [float(self.pole.real), float(self.pole.imag)],
                "mode_f_hz": self.frequency, "mode_damping_ratio": self.damping_ratio,
                "mode_time_constant_s": self.time_constant,
                "participation": [{"group": g, "participation": float(w)} for g, w in self.participation.items()],
                "shape": [{"at": k, "shape": [float(z.real), float(z.imag)]} for k, z in self.shape.items() if "@" in k]}


@dataclass(frozen=True)
class VehicleLinear:
    """The linear vehicle's state space (see the module docstring). Build with :meth:`from_vehicle`.

    Attributes
    ----------
    vehicle : Vehicle
    A : ndarray (n, n)
    B0, B1 : ndarray (n, n_c)
        Gains of the roads y_i [m] and their rates [m/s], one column per corner.
    C, D0, D1 : ndarray (p, n), (p, n_c), (p, n_c)
        Output rows (:attr:`outputs`).
    outputs : tuple of (kind, where)
        Per row: a kind of :data:`OUTPUT_KINDS` and its place (``"body"``, a seat's or a corner's name).
    state_names : tuple of str
        ``body.heave, body.pitch(, body.roll)``, their rates ``body.v_heave``..., ``FL.x_w``...,
        ``FL.v_w``..., then each corner's spring unit states ``FL.spring.m_s``... (before the
        corners' reduction).
    basis, scales : ndarray
        ``X_phys - X0 = diag(scales) basis X`` (the corners' reduced, scaled spring coordinates).
    springs : list of SpringUnit
        The spring units (:mod:`airspring.model.vehicle_units`): one per unlinked corner (from the
        stiffness rig), one per group of linked corners (from their network on the ports rig).
    """

    vehicle: Vehicle
    A: np.ndarray
    B0: np.ndarray
    B1: np.ndarray
    C: np.ndarray
    D0: np.ndarray
    D1: np.ndarray
    outputs: tuple
    state_names: tuple
    basis: np.ndarray = field(repr=False)
    scales: np.ndarray = field(repr=False)
    springs: list = field(repr=False, compare=False)

    @classmethod
    def from_vehicle(cls, vehicle: Vehicle) -> "VehicleLinear":
        """Assemble the vehicle's state space from its corners' linear spring units."""
        from .vehicle_units import spring_units

        corners = vehicle.corners
        nc, nq = len(corners), len(vehicle.dofs)
        springs = spring_units(corners, vehicle.links)
        nw = [u.A.shape[0] for u in springs]
        n = 2 * nq + 2 * nc + sum(nw)
        iq, iqd, ixw, ivw = 0, nq, 2 * nq, 2 * nq + nc
        off = np.cumsum([2 * nq + 2 * nc] + nw)[:-1]
        Mb = np.array([vehicle.body.mass, vehicle.body.pitch_inertia, vehicle.body.roll_inertia or 0.0][:nq])
        A = np.zeros((n, n))
        B0 = np.zeros((n, nc))
        B1 = np.zeros((n, nc))
        A[iq:iq + nq, iqd:iqd + nq] = np.eye(nq)
        A[ixw:ixw + nc, ivw:ivw + nc] = np.eye(nc)
        E, Ed = np.zeros((nc, n)), np.zeros((nc, n))
        for i, c in enumerate(corners):
            T = vehicle.corner_row(c.x, c.y)
            E[i, iq:iq + nq], E[i, ixw + i] = T, -1.0     # e_i = T q - x_wi
            Ed[i, iqd:iqd + nq], Ed[i, ivw + i] = T, -1.0  # de_i/dt = T dq/dt - v_wi
        F = np.zeros((nc, n))  # the units' forces F_i = C w + D0 e + D1 de/dt, rows over X
        for u, o, k in zip(springs, off, nw):
            idx = list(u.corners)
            Fw = np.zeros((len(idx), n))
            Fw[:, o:o + k] = u.C
            F[idx] = Fw + u.D0 @ E[idx] + u.D1 @ Ed[idx]
            A[o:o + k] += u.A @ _select(n, o, k) + u.Bd @ E[idx] + u.Bv @ Ed[idx]  # the unit's states
        force_rows, defl_rows = [], []
        for i, c in enumerate(corners):
            T = vehicle.corner_row(c.x, c.y)
            A[iqd:iqd + nq] += (T / Mb)[:, None] * F[i][None]  # body: M_b d2q/dt2 += T^T F_i
            # wheel: m_w dv_w/dt = -F + k_t (y - x_w) + c_t (dy/dt - v_w)
            w = c.suspension.wheel
            mw, kt, ct = float(w.mass), float(w.tyre_stiffness), float(w.tyre_damping)
            A[ivw + i] += -F[i] / mw
            A[ivw + i, ixw + i] -= kt / mw
            A[ivw + i, ivw + i] -= ct / mw
            B0[ivw + i, i], B1[ivw + i, i] = kt / mw, ct / mw
            force_rows.append((kt, ct))
            defl_rows.append(E[i])
        C, D0, D1, outputs = _outputs(vehicle, A, B0, B1, defl_rows, force_rows, nq, nc, ixw, ivw)
        names = [f"body.{d}" for d in vehicle.dofs] + [f"body.v_{d}" for d in vehicle.dofs]
        names += [f"{c.name}.x_w" for c in corners] + [f"{c.name}.v_w" for c in corners]
        basis_blocks, scale_parts = [np.eye(2 * nq + 2 * nc)], [np.ones(2 * nq + 2 * nc)]
        for u in springs:
            names += [f"{u.label}.spring.{s}" for s in u.state_names]
            basis_blocks.append(u.basis)
            scale_parts.append(u.scales)
        basis = _block_diag(basis_blocks)
        if not np.all(np.isfinite(A)):
            raise InputError(f"{vehicle.name}: the linear vehicle is not finite at the static state")
        return cls(vehicle=vehicle, A=A, B0=B0, B1=B1, C=C, D0=D0, D1=D1, outputs=tuple(outputs),
                   state_names=tuple(names), basis=basis, scales=np.concatenate(scale_parts), springs=springs)

    # -- transfer functions -------------------------------------------------------------------
    def output_index(self, kind: str, where: str = "body") -> int:
        """The row of output ``kind`` at ``where`` (``"body"``, a seat, a corner)."""
        try:
            return self.outputs.index((kind, where))
        except ValueError:
            raise InputError(f"output {kind!r} at {where!r}: none; the vehicle's outputs are "
                             + ", ".join(f"{k}@{w}" for k, w in self.outputs)) from None

    def frequency_response(self, frequency) -> np.ndarray:
        """The transfer matrix from the roads y_i to every output at f [Hz] (1-d):
        ``H(s) = C (sI - A)^-1 (B0 + s B1) + D0 + s D1``, complex (n_f, p, n_c)."""
        f = np.asarray(frequency, float).ravel()
        s = 2j * np.pi * f
        n = self.A.shape[0]
        M = s[:, None, None] * np.eye(n)[None] - self.A[None]
        rhs = self.B0[None] + s[:, None, None] * self.B1[None]
        X = np.linalg.solve(M, rhs)
        return self.C[None] @ X + self.D0[None] + s[:, None, None] * self.D1[None]

    # -- poles and modes ------------------------------------------------------------------------
    def poles(self) -> np.ndarray:
        """The eigenvalues of A [rad/s]."""
        return np.linalg.eigvals(self.A)

    def groups(self) -> dict:
        """The participation groups: ``heave``, ``pitch``, ``roll`` (the body's states), ``wheel C``
        (corner C's x_w, v_w) and ``spring C`` (corner C's spring unit states)."""
        g = {d: (f"body.{d}", f"body.v_{d}") for d in self.vehicle.dofs}
        for c in self.vehicle.corners:
            g[f"wheel {c.name}"] = (f"{c.name}.x_w", f"{c.name}.v_w")
        for u in self.springs:
            if u.A.shape[0]:
                g[f"spring {u.label}"] = (f"{u.label}.spring.",)
        return g

    def modes(self) -> list:
        """The modes, by participation: ``heave``, ``pitch``, ``roll`` (the pole their body states
        take the largest part in), ``wheel hop 1..n`` (the n poles of largest wheel participation,
        slowest first) and every other pole with imaginary part >= 0 (``pneumatic ...``: the
        corners' spring units, named by the corners that take part)."""
        groups = self.groups()
        W = {}
        lam = None
        for name, px in groups.items():
            lam, W[name] = participation_weights(self.A, self.state_names, px, self.basis, self.scales)
        _, R = np.linalg.eig(self.A)
        picked, out = [], []
        for d in self.vehicle.dofs:
            p = mode_pole(lam, W[d], picked)
            if p is not None:
                picked.append(p)
                out.append((d, p))
        wheel = sum(W[g] for g in groups if g.startswith("wheel "))
        hops = []
        for _ in self.vehicle.corners:
            p = mode_pole(lam, wheel, picked)
            if p is None:
                break
            picked.append(p)
            hops.append(p)
        out += [(f"wheel hop {k + 1}", p) for k, p in enumerate(sorted(hops, key=abs))]
        rest = []
        for i, l in enumerate(lam):
            if l.imag < -1e-12 * max(abs(l), 1e-300) or any(_same(l, p) for p in picked):
                continue
            springs = {g: W[g][i] for g in groups if g.startswith("spring ")}
            tot = sum(springs.values())
            who = [g.split(" ", 1)[1] for g, v in springs.items() if tot > 0 and v >= 0.2 * tot]
            rest.append((("pneumatic " + "+".join(who)) if who else "other", complex(l)))
        out += sorted(rest, key=lambda t: abs(t[1]))
        return [self._mode(name, p, lam, R, W) for name, p in out]

    def _mode(self, name, pole, lam, R, W) -> Mode:
        i = int(np.argmin(np.abs(lam - pole)))
        f, z = damp(pole)
        osc = abs(pole.imag) > 1e-12 * max(abs(pole), 1e-300)
        phys = self.basis @ R[:, i] * self.scales
        shape = self._shape(phys)
        return Mode(name=name, pole=complex(pole), frequency=float(f) if osc else None,
                    damping_ratio=float(z) if osc else None,
                    time_constant=None if osc else (float(1.0 / abs(pole)) if abs(pole) > 0 else math.inf),
                    participation={g: float(W[g][i]) for g in W}, shape=shape)

    def _shape(self, phys) -> dict:
        """A mode's shape: the body's degrees of freedom and the wheels' x_w (and the body's
        displacement at each corner, ``body@C``), scaled so the largest displacement at a corner
        (body or wheel) is 1 with zero phase."""
        v = self.vehicle
        nq, nc = len(v.dofs), len(v.corners)
        q = phys[:nq]
        xw = phys[2 * nq:2 * nq + nc]
        at = np.array([v.corner_row(c.x, c.y) @ q for c in v.corners])
        both = np.concatenate([at, xw])
        ref = both[int(np.argmax(np.abs(both)))] if np.any(both) else 1.0
        out = {d: q[k] / ref for k, d in enumerate(v.dofs)}
        out.update({f"body@{c.name}": at[k] / ref for k, c in enumerate(v.corners)})
        out.update({f"wheel@{c.name}": xw[k] / ref for k, c in enumerate(v.corners)})
        return out


def _same(a, b) -> bool:
    tol = 1e-9 * max(abs(b), 1e-300)
    return abs(a - b) <= tol or abs(a - np.conj(b)) <= tol


def _select(n: int, start: int, size: int) -> np.ndarray:
    S = np.zeros((size, n))
    S[:, start:start + size] = np.eye(size)
    return S


def _block_diag(blocks) -> np.ndarray:
    rows = sum(b.shape[0] for b in blocks)
    cols = sum(b.shape[1] for b in blocks)
    out = np.zeros((rows, cols))
    r = c = 0
    for b in blocks:
        out[r:r + b.shape[0], c:c + b.shape[1]] = b
        r, c = r + b.shape[0], c + b.shape[1]
    return out


def _outputs(vehicle, A, B0, B1, defl_rows, force_rows, nq, nc, ixw, ivw):
    """The output rows (C, D0, D1, names): the body's displacements; per seat the vertical
    acceleration ``a_z = d2z/dt2 - x d2theta/dt2 + y d2phi/dt2`` and the horizontal specific force
    a body-fixed accelerometer at height z reads, ``a_x = z d2theta/dt2 - g theta``,
    ``a_y = -z d2phi/dt2 + g phi`` (the small rotation's ``omega x r`` and the tilt of gravity into
    the seat's axes); per corner the travel ``e_i`` and the dynamic tyre load
    ``k_t (y_i - x_wi) + c_t (dy_i/dt - v_wi)``."""
    n = A.shape[0]
    iqd = nq
    acc = A[iqd:iqd + nq]  # d2q/dt2 = acc X (no direct input: the body sees the road through the corners)
    g = vehicle.gravity
    rows, d0, d1, names = [], [], [], []

    def add(row, name, a=None, b=None):
        rows.append(row)
        d0.append(np.zeros(nc) if a is None else a)
        d1.append(np.zeros(nc) if b is None else b)
        names.append(name)

    for k, d in enumerate(vehicle.dofs):
        r = np.zeros(n)
        r[k] = 1.0
        add(r, (d, "body"))
    for seat in vehicle.seats:
        T = vehicle.corner_row(seat.x, seat.y)
        add(T @ acc, ("a_z", seat.name))
        r = seat.z * acc[1]
        r[1] -= g
        add(r, ("a_x", seat.name))
        if nq == 3:
            r = -seat.z * acc[2]
            r[2] += g
            add(r, ("a_y", seat.name))
    for i, c in enumerate(vehicle.corners):
        add(defl_rows[i], ("travel", c.name))
        kt, ct = force_rows[i]
        r = np.zeros(n)
        r[ixw + i], r[ivw + i] = -kt, -ct
        a, b = np.zeros(nc), np.zeros(nc)
        a[i], b[i] = kt, ct
        add(r, ("tyre_force", c.name), a, b)
    return np.array(rows), np.array(d0), np.array(d1), names
