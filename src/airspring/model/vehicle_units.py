"""The linear vehicle's spring units: one per corner, or one for each group of linked corners.

A spring unit joins m corners (1 for an unlinked corner) and maps their deflections ``e`` [m]
(m,) and rates ``de/dt`` [m/s] to the forces ``F`` [N] (m,) it exerts on the body (up) and the
wheels (down), with its own states ``w``:

    dw/dt = A w + Bd e + Bv de/dt,      F = C w + D0 e + D1 de/dt

* an unlinked corner: the core's linearization on the stiffness rig (:func:`from_stiffness`,
  :func:`airspring.model.linearize.linearize`: input the deflection, output ``-F``), as before links;
* linked corners: their one network (:func:`airspring.model.corner_group.corner_group`) on the
  ports rig (:class:`~airspring.model.rigs.PortsRig`), linearized at its static state
  (:func:`from_ports`): its Jacobian's rows ``2k + 1`` are ``dF_k`` against the springs'
  deflections ``d_j`` (columns ``2j``), rates ``w_j`` (``2j + 1``) and the air's states; the air's
  rows give ``A``, ``Bd``, ``Bv``. The conserved air masses (one per group of joined chambers,
  :meth:`airspring.model.core.Model.invariants`) are projected out as in
  :func:`airspring.model.linearize.linearize`. A friction law is at its tangent (the small-amplitude
  limit, :func:`airspring.model.force_elements.linear_elements`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .linearize import linearize_many

__all__ = ["SpringUnit", "from_stiffness", "from_ports", "spring_units"]


@dataclass(frozen=True)
class SpringUnit:
    """A linear spring unit of the corners ``corners`` (see the module docstring).

    Attributes
    ----------
    corners : tuple of int
        The vehicle's corners it joins (their indices), in the order of ``e`` and ``F``.
    label : str
        ``"FL"``, or ``"FL+FR"`` for linked corners: its states are named ``"<label>.spring.<state>"``.
    A, Bd, Bv, C, D0, D1 : ndarray
        (n_w, n_w), (n_w, m), (n_w, m), (m, n_w), (m, m), (m, m), in the reduced, scaled states w.
    state_names : tuple of str
        The core's states (before reduction; the ports rig's own excluded).
    basis, scales : ndarray
        ``u - u0 = diag(scales) basis w`` over those states.
    """

    corners: tuple
    label: str
    A: np.ndarray
    Bd: np.ndarray
    Bv: np.ndarray
    C: np.ndarray
    D0: np.ndarray
    D1: np.ndarray
    state_names: tuple
    basis: np.ndarray = field(repr=False)
    scales: np.ndarray = field(repr=False)


def from_stiffness(index: int, label: str, sy) -> SpringUnit:
    """The unit of one corner from its stiffness-rig :class:`~airspring.model.linearize.LinearSystem`
    ``sy`` (output ``-F``: ``F = -(C w + D e + D1 de/dt)``)."""
    nw = sy.A.shape[0]
    b1 = np.zeros((nw, 1)) if sy.B1 is None else sy.B1
    d1 = float(np.ravel(sy.D1)[0]) if np.ndim(sy.D1) else float(sy.D1)
    return SpringUnit((index,), label, sy.A, sy.B, b1, -sy.C[:1], -sy.D[:1, :1], np.array([[-d1]]),
                      tuple(sy.state_names), sy.basis, sy.scales)


def _basis(A, s, inv_rows) -> np.ndarray:
    """An orthonormal basis of the (scaled) states orthogonal to the invariants ``inv_rows`` and
    to the frozen states (a zero row of A and of the inputs): as :func:`linearize`'s."""
    n = A.shape[0]
    inv = [c * s for c in inv_rows]
    if not inv:
        return np.eye(n)
    _, sv, vt = np.linalg.svd(np.array(inv))
    rank = int(np.sum(sv > 1e-12 * sv[0]))
    return vt[rank:].T


def from_ports(indices, label: str, group) -> SpringUnit:
    """The unit of linked corners (``indices``) from their group suspension ``group``
    (:func:`~airspring.model.corner_group.corner_group`) on the ports rig, at its static state."""
    from .core import Model
    from .force_elements import linear_elements

    group = linear_elements(group)[0]
    core = Model([group], "ports")
    u0 = core.equilibrium()
    ev = core.evaluate(u0, np.zeros(1), jacobian=True)
    J = ev.jacobian[0]
    m = core.rig.S
    if m != len(indices):
        raise InputError(f"spring unit {label}: {m} springs for {len(indices)} corners")
    d, w = np.arange(0, 2 * m, 2), np.arange(1, 2 * m, 2)
    air = np.arange(2 * m, core.n)
    s = core.scales()[0][air]
    Aa = J[np.ix_(air, air)] * s[None, :] / s[:, None]
    Bd = J[np.ix_(air, d)] / s[:, None]
    Bv = J[np.ix_(air, w)] / s[:, None]
    C = J[np.ix_(w, air)] * s[None, :]
    inv = [c[air] for c in core.invariants()]
    frozen = np.flatnonzero(~np.any(Aa, axis=1) & ~np.any(Bd, axis=1) & ~np.any(Bv, axis=1))
    inv += [np.eye(air.size)[i] / s[i] for i in frozen]
    Q = _basis(Aa, s, inv)
    if not (np.all(np.isfinite(J))):
        raise InputError(f"spring unit {label}: the linearization is not finite at the static state")
    return SpringUnit(tuple(indices), label, Q.T @ Aa @ Q, Q.T @ Bd, Q.T @ Bv, C @ Q, J[np.ix_(w, d)].copy(),
                      J[np.ix_(w, w)].copy(), tuple(core.state_names[i] for i in air), Q, s)


def corner_spring_linear(suspensions) -> list:
    """The spring units' linear models (:class:`~airspring.model.linearize.LinearSystem` on the
    stiffness rig: deflection in, ``-F`` out) of corner suspensions, at each one's static state:
    its static pressure is the one its load.mass holds (``M g / A_s``, as the quarter car's)."""
    return linearize_many([s.replace(load=_held(s)) for s in suspensions], "stiffness")


def spring_units(corners, links=()) -> list:
    """The spring units of a vehicle's ``corners`` (each with ``name`` and ``suspension``) joined
    by ``links`` (:class:`~airspring.model.network.Connection` between ``"CORNER.CHAMBER"``): an
    unlinked corner's from the stiffness rig (all of them in one batch), each linked group's from
    its network on the ports rig, in the order of their first corners."""
    from .corner_group import corner_group, link_groups

    names = [c.name for c in corners]
    groups = link_groups(names, links)
    single = [g[0] for g in groups if len(g) == 1]
    lone = dict(zip(single, corner_spring_linear([corners[names.index(c)].suspension for c in single])))
    out = []
    for g in groups:
        idx = [names.index(c) for c in g]
        label = "+".join(g)
        if len(g) == 1:
            out.append(from_stiffness(idx[0], label, lone[g[0]]))
            continue
        mine = [k for k in links if k.source.split(".", 1)[0] in g]
        sus = corner_group([(c, corners[i].suspension.replace(load=_held(corners[i].suspension))) for c, i in zip(g, idx)],
                           mine)
        out.append(from_ports(idx, label, sus))
    return out


def _held(s):
    """The corner's load with the static pressure its load.mass holds (``M g / A_s``, as the
    stiffness rig's units: :func:`corner_spring_linear`)."""
    from dataclasses import replace

    return replace(s.load, pressure=float(s.gauge_pressure))
