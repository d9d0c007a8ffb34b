"""The linear model of any combination of laws, from the core's analytic Jacobian.

At the static equilibrium ``u0`` the core (:class:`airspring.model.core.Model`) gives
``A = df/du``, ``B = df/de`` and the force's gradient; the state space of the rig's input to its
output follows. The model's invariants (the air mass of chambers joined by pipes) are modes at
s = 0 that the input neither excites nor shows (``c A = 0``, ``c B = 0``); they are projected out,
so that the poles are those of the paper's eq. (30) and of its generalizations. For the paper's
laws this system equals the closed forms of :mod:`airspring.model.linear` (eqs. 21-40), tested
to 1e-9.

Input rate: a damper (mass and stiffness rigs) or the tyre's damping (quarter car) makes the
rates depend on the input's derivative, ``dw/dt = A w + B e + B1 de/dt`` (and on the stiffness rig
the force, ``D1``); the transfer function gains ``s B1`` and ``s D1``:
``H(s) = C (sI - A)^-1 (B + s B1) + D + s D1``.

Outputs: on the mass rig and the quarter car, the (body) mass's displacement x (so the transfer function is the
transmissibility X/Y, eq. 30); on the stiffness rig, ``-F`` (so it is the dynamic stiffness
k(s) = -F/Z, eq. 24).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .core import Model
from .suspension import Suspension

__all__ = ["LinearSystem", "linearize"]


@dataclass(frozen=True)
class LinearSystem:
    """A linearized suspension: ``dw/dt = A w + B e + B1 de/dt``, output ``C w + D e + D1 de/dt``.

    Attributes
    ----------
    name : str
        The pipe's name.
    rig : str
    A, B, C, D : ndarray
        The state space in the reduced, scaled coordinates ``w`` (invariants removed).
    state_names : tuple of str
        The core's states (before reduction).
    basis : ndarray, (n, n_w)
        ``u - u0 = diag(scales) basis w``.
    scales : ndarray, (n,)
    input, output : str
        What e and the output are, with units.
    B1 : ndarray (n_w, 1) or None
        The input rate's gain (None: no part uses it).
    D1 : float
        The output's direct gain of the input rate [N s/m] (a damper on the stiffness rig).
    """

    name: str
    rig: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple
    basis: np.ndarray
    scales: np.ndarray
    input: str
    output: str
    B1: np.ndarray | None = None
    D1: float = 0.0

    def frequency_response(self, frequency):
        """The complex transfer function at frequencies f [Hz]: X/Y [-] (mass rig) or k [N/m]
        (stiffness rig)."""
        f = np.asarray(frequency, float)
        s = 2j * np.pi * f.ravel()
        n = self.A.shape[0]
        if n == 0:
            return (self.D[0, 0] + s * self.D1 + 0j).reshape(f.shape)
        M = s[:, None, None] * np.eye(n)[None] - self.A[None]
        b = np.broadcast_to(self.B, (s.size, n, 1))
        if self.B1 is not None:
            b = b + s[:, None, None] * self.B1[None]
        X = np.linalg.solve(M, b)
        H = (self.C[None] @ X)[:, 0, 0] + self.D[0, 0] + s * self.D1
        return H.reshape(f.shape)

    def poles(self) -> np.ndarray:
        """Poles [rad/s], complex pairs first (largest imaginary part first)."""
        if self.A.shape[0] == 0:
            return np.zeros(0, complex)
        r = np.linalg.eigvals(self.A)
        return r[np.argsort(-r.imag)]

    def _pair(self):
        r = self.poles()
        if not r.size:
            return None
        c = r[np.argmax(r.imag)]
        return complex(c) if c.imag > 0 else None

    @property
    def natural_frequency(self) -> float | None:
        """|s| / (2 pi) of the complex pair with the largest imaginary part [Hz]; None if none."""
        c = self._pair()
        return None if c is None else abs(c) / (2 * math.pi)

    @property
    def damping_ratio(self) -> float | None:
        """-Re(s) / |s| of that pair [-]; None if none."""
        c = self._pair()
        return None if c is None else -c.real / abs(c) + 0.0

    def to_lti(self):
        """The system as a :class:`scipy.signal.StateSpace` (with an input rate: in the states
        ``w - B1 e``, which need none; an output's own input rate, ``D1``, has no proper form)."""
        from scipy import signal

        if self.D1:
            raise InputError(f"pipe {self.name!r}: the output depends on the input's rate (a damper on the "
                             "stiffness rig): no proper state space; use frequency_response")
        if self.B1 is None:
            return signal.StateSpace(self.A, self.B, self.C, self.D)
        return signal.StateSpace(self.A, self.A @ self.B1 + self.B, self.C, self.C @ self.B1 + self.D)


def linearize(suspension: Suspension, rig: str = "mass") -> LinearSystem:
    """Linearize a single-pipe suspension (or closed spring) about its static equilibrium.

    Parameters
    ----------
    suspension : Suspension
        Any laws the core knows.
    rig : {"mass", "stiffness"}
        The mass rig needs ``load.mass``; on the stiffness rig any mass is ignored.

    Returns
    -------
    LinearSystem
    """
    if rig == "stiffness" and suspension.mass is not None:
        suspension = suspension.without_mass()
    core = Model([suspension], rig)
    u0 = core.equilibrium()
    ev = core.evaluate(u0, np.zeros(1), jacobian=True)
    s = core.scales()[0]
    A = ev.jacobian[0] * s[None, :] / s[:, None]
    Bv = (ev.input_jacobian[0] / s)[:, None]
    B1 = None if ev.input_rate_jacobian is None else (ev.input_rate_jacobian[0] / s)[:, None]
    if core.rig.primary_output == "x":
        C = np.zeros((1, core.n))
        C[0, core.layout.index("x")] = s[core.layout.index("x")]
        D = np.zeros((1, 1))
        output = "x [m]"
        D1 = 0.0
    else:
        g = ev.force_gradient[0]
        C = -(g[:-1] * s)[None, :]
        D = np.array([[-g[-1]]])
        D1 = -float(ev.force_rate_gradient[0])
        output = "-F [N]"
    inv = [c * s for c in core.invariants()]
    # a law's state whose rate is identically zero (a state the dynamics keep constant) is an
    # invariant too: a mode at s = 0 the input never excites
    frozen = np.flatnonzero(~np.any(A, axis=1) & (Bv[:, 0] == 0) & ((B1 is None) or (B1[:, 0] == 0)))
    inv += [np.eye(core.n)[i] for i in frozen]
    if inv:
        # an orthonormal basis of the states orthogonal to every invariant (a frozen state may be
        # one of the core's invariants already: the rank, not the count)
        Cm = np.array(inv)
        _, sv, vt = np.linalg.svd(Cm)
        rank = int(np.sum(sv > 1e-12 * sv[0]))
        Q = vt[rank:].T
    else:
        Q = np.eye(core.n)
    if np.any(~np.isfinite(A)):
        raise InputError(f"pipe {suspension.name!r}: the linearization is not finite at the static state")
    return LinearSystem(name=suspension.name, rig=core.rig.name, A=Q.T @ A @ Q, B=Q.T @ Bv, C=C @ Q, D=D,
                        state_names=core.state_names, basis=Q, scales=s,
                        input="z - z0 [m]" if core.rig.name == "stiffness" else "y [m]", output=output,
                        B1=None if B1 is None else Q.T @ B1, D1=D1)

