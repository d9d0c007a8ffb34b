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

__all__ = ["LinearSystem", "linearize", "MODE_STATES", "participation_weights", "mode_pole", "mode_frequency",
           "mode_damping_ratio", "mode_names", "label_poles", "body_pole"]

#: The modes a linear suspension has, by what they are, and the states (name prefixes) whose
#: participation picks each: the body (the sprung mass), the wheel hop (a quarter car's wheel),
#: the air column (the pipe's air between the volumes, its Helmholtz resonance), the thermal
#: relaxation of chambers with heat transfer (their states ``s.*``, ``r.*``) and a levelling
#: valve's states. Poles no group takes most part in are the pipe's
#: (the reservoir's pressure relaxation).
MODE_STATES = {"body": ("x", "v"), "wheel hop": ("wheel.",), "air column (Helmholtz)": ("pipe.",),
               "thermal": ("s.", "r."), "levelling valve": ("level.",)}


def participation_weights(A, state_names, prefixes, basis=None, scales=None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A`` and, per eigenvalue, the participation factor of the states whose
    names start with one of ``prefixes`` (summed; the factors of one mode over all states sum to
    1): ``p_ki = |l_ki r_ki|`` with r_i, l_i the right and left eigenvectors (Perez-Arriaga,
    Verghese and Schweppe, IEEE Trans. PAS 101, 1982). ``basis``, ``scales``: the reduced, scaled
    coordinates of a :class:`LinearSystem` (``u - u0 = diag(scales) basis w``); default the states
    themselves."""
    A = np.asarray(A)
    A = A.astype(complex if np.iscomplexobj(A) else float)
    n = A.shape[0]
    basis = np.eye(n) if basis is None else basis
    scales = np.ones(basis.shape[0]) if scales is None else scales
    lam, R = np.linalg.eig(A)
    L = np.linalg.inv(R).T  # left eigenvectors, columns: L[:, i] . R[:, i] = 1
    Rf = basis @ R * scales[:, None]
    Lf = basis @ L / scales[:, None]
    p = np.abs(Lf * Rf)
    p = p / np.maximum(p.sum(axis=0, keepdims=True), 1e-300)
    sel = np.array([any(nm.startswith(px) for px in prefixes) for nm in state_names], bool)
    return lam, p[sel].sum(axis=0) if sel.any() else np.zeros(lam.size)


def mode_pole(lam, weight, exclude=()) -> complex | None:
    """The pole of largest ``weight`` among ``lam`` with imaginary part >= 0, real poles included,
    other than those in ``exclude`` (modes picked already; to 1e-9 relative). A real pole means the
    mode is overdamped (:func:`mode_frequency` is then None). None if no pole has weight."""
    lam = np.asarray(lam, complex)
    weight = np.asarray(weight, float)
    tol = 1e-12 * np.maximum(np.abs(lam), 1e-300)
    ok = lam.imag >= -tol
    for e in exclude:
        if e is not None:
            ok &= np.abs(lam - e) > 1e-9 * max(abs(e), 1e-300)
            ok &= np.abs(lam - np.conj(e)) > 1e-9 * max(abs(e), 1e-300)
    idx = np.flatnonzero(ok & (weight > 0))
    if not idx.size:
        return None
    return complex(lam[idx[np.argmax(weight[idx])]])


def _oscillating(pole) -> bool:
    return pole is not None and pole.imag > 1e-12 * max(abs(pole), 1e-300)


def mode_frequency(pole) -> float | None:
    """Natural frequency ``|s| / (2 pi)`` [Hz] of a mode's pole; None if there is no such mode or
    it is overdamped (a real pole)."""
    return abs(pole) / (2 * math.pi) if _oscillating(pole) else None


def mode_damping_ratio(pole) -> float | None:
    """Damping ratio ``-Re(s) / |s|`` [-] of a mode's pole; None if there is no such mode or it is
    overdamped (a real pole)."""
    return -pole.real / abs(pole) + 0.0 if _oscillating(pole) else None  # + 0.0: no "-0.0"


def mode_names(A, state_names, basis=None, scales=None) -> list[str]:
    """What each eigenvalue of ``A`` (in :func:`numpy.linalg.eig`'s order) is: the
    :data:`MODE_STATES` group that takes the largest part in it, or ``"pipe flow"`` where every
    group takes less than :data:`MODE_SHARE` (a mode of the chambers' air masses or pressures
    alone: the reservoir's pressure relaxation). The chambers' air takes part in the air column's
    mode too (it is its spring): the groups are compared with each other, not with it."""
    groups = list(MODE_STATES.items())
    W = np.array([participation_weights(A, state_names, px, basis, scales)[1] for _, px in groups])
    k = np.argmax(W, axis=0)
    return [groups[j][0] if W[j, i] >= MODE_SHARE else "pipe flow" for i, j in enumerate(k)]


def label_poles(poles, picked: dict, A, state_names, basis=None, scales=None) -> list[str]:
    """Names of ``poles`` (eigenvalues of ``A``): those of the modes ``picked`` (name -> pole, as
    the model reports them: its body mode, air column, wheel hop) for a pole of such a mode or its
    conjugate, else :func:`mode_names`."""
    lam = np.linalg.eig(np.asarray(A, float))[0]
    names = mode_names(A, state_names, basis, scales)
    out = []
    for p in poles:
        name = next((n for n, c in picked.items() if c is not None
                     and min(abs(p - c), abs(p - np.conj(c))) <= 1e-9 * max(abs(c), 1e-300)), None)
        if name is None:  # not a reported mode: by participation, but never another reported mode's name
            name = names[int(np.argmin(np.abs(lam - p)))]
            name = "pipe flow" if name in picked else name
        out.append(name)
    return out


#: The least participation of a group of :data:`MODE_STATES` in a pole for :func:`mode_names` to
#: name the pole after it [-].
MODE_SHARE = 0.2


def body_pole(A, state_names, basis=None, scales=None) -> complex | None:
    """The body mode's pole (:func:`mode_pole` by the participation of x, v), or for a system
    without them the complex pole of largest imaginary part; None if none."""
    if not any(n in ("x", "v") for n in state_names):
        r = np.linalg.eigvals(np.asarray(A)) if np.size(A) else np.zeros(0, complex)
        r = r[r.imag > 0]
        return complex(r[np.argmax(r.imag)]) if r.size else None
    lam, w = participation_weights(A, state_names, MODE_STATES["body"], basis, scales)
    return mode_pole(lam, w)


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
        if self.A.shape[0] == 0:
            return None
        return body_pole(self.A, self.state_names, self.basis, self.scales)

    @property
    def natural_frequency(self) -> float | None:
        """|s| / (2 pi) of the body mode [Hz] (the pole x, v take most part in; without them the
        complex pair of largest imaginary part); None if none or overdamped."""
        return mode_frequency(self._pair())

    @property
    def damping_ratio(self) -> float | None:
        """-Re(s) / |s| of that mode [-]; None if none or overdamped."""
        return mode_damping_ratio(self._pair())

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

