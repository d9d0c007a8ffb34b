"""The one linear system type (:class:`LinearSystem`) of every rig, and the linear model of any
combination of laws from the core's analytic Jacobian (:func:`linearize`).

At the static equilibrium ``u0`` the core (:class:`airspring.model.core.Model`) gives
``A = df/du``, ``B = df/de`` and the force's gradient; the state space of the rig's input to its
output follows. The model's invariants (the air mass of chambers joined by pipes) are modes at
s = 0 that the input neither excites nor shows (``c A = 0``, ``c B = 0``); they are projected out,
so that the poles are those of the paper's eq. (30) and of its generalizations. For the paper's
laws this system equals the closed forms of :mod:`airspring.model.closed_forms` (eqs. 21-40),
tested to 1e-9. Natural frequency and damping ratio of a pole are computed here only (:func:`damp`).

Input rate: a damper (mass and stiffness rigs) or the tyre's damping (quarter car) makes the
rates depend on the input's derivative, ``dw/dt = A w + B e + B1 de/dt`` (and on the stiffness rig
the force, ``D1``); the transfer function gains ``s B1`` and ``s D1``:
``H(s) = C (sI - A)^-1 (B + s B1) + D + s D1``.

Outputs: on the mass rig, the mass's displacement x (so the transfer function is the
transmissibility X/Y, eq. 30); on the quarter car, the body's x, its acceleration, the travel and
the dynamic tyre load (:data:`QUARTER_CAR_OUTPUTS`); on the stiffness rig, ``-F`` (so it is the
dynamic stiffness k(s) = -F/Z, eq. 24).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .core import Model
from .force_elements import linear_elements
from .rigs import rig_class
from .suspension import Suspension

__all__ = ["LinearSystem", "linearize", "linearize_many", "damp", "order_poles", "QUARTER_CAR_OUTPUTS", "signal_rows",
           "MODE_STATES", "in_group", "participation_weights", "mode_pole", "mode_frequency", "mode_damping_ratio",
           "mode_names", "label_poles", "body_pole", "mode_real_poles", "time_constants"]

#: The modes a linear suspension has, by what they are, and the states whose participation picks
#: each (a name ending in ``.``: every state it prefixes; else that state alone,
#: :func:`in_group`): the body (the sprung mass), the wheel hop (a quarter car's wheel, the core's
#: ``x_w``, ``v_w``), the air column (the pipe's air between the volumes, its Helmholtz
#: resonance), the thermal relaxation of chambers with heat transfer (their states ``s.*``,
#: ``r.*``) and a levelling valve's states. Poles no group takes most part in are the pipe's
#: (the reservoir's pressure relaxation).
MODE_STATES = {"body": ("x", "v"), "wheel hop": ("x_w", "v_w"), "air column (Helmholtz)": ("pipe.",),
               "thermal": ("s.", "r."), "levelling valve": ("level.",)}


def in_group(name: str, prefixes) -> bool:
    """Whether the state ``name`` is one of ``prefixes`` (a :data:`MODE_STATES` group): equal to
    one, or prefixed by one that ends in ``.`` (``"pipe."`` takes ``pipe.mdot``; ``"x"`` takes
    ``x`` only, not the wheel's ``x_w``)."""
    return any(name == px or (px.endswith(".") and name.startswith(px)) for px in prefixes)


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
    sel = np.array([in_group(nm, prefixes) for nm in state_names], bool)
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


def damp(poles) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequency and damping ratio of each pole: the one place they are computed.

    ``f_n = |s| / (2 pi)`` [Hz] and ``zeta = -Re(s) / |s|`` [-] of a pole s [rad/s], as
    python-control's ``LTI.damp`` (control/lti.py), with f in Hz: a pole pair
    ``s = w_n (-zeta +- j sqrt(1 - zeta^2))`` of ``s^2 + 2 zeta w_n s + w_n^2`` gives back its w_n and
    zeta. A real pole has ``zeta = -sign(s)`` (1 for s = 0).

    Parameters
    ----------
    poles : complex or array_like
        [rad/s], any shape.

    Returns
    -------
    f_n, zeta : ndarray
        Of the shape of ``poles``.
    """
    p = np.asarray(poles, complex)
    w = np.hypot(p.real, p.imag)  # |s|, as Python's abs (numpy's complex abs may differ in the last bit)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(w > 0, -p.real / np.where(w > 0, w, 1.0), 1.0) + 0.0  # + 0.0: no "-0.0"
    return w / (2 * math.pi), zeta


def _oscillating(pole) -> bool:
    return pole is not None and pole.imag > 1e-12 * max(abs(pole), 1e-300)


def mode_frequency(pole) -> float | None:
    """Natural frequency [Hz] of a mode's pole (:func:`damp`); None if there is no such mode or
    it is overdamped (a real pole)."""
    return float(damp(pole)[0]) if _oscillating(pole) else None


def mode_damping_ratio(pole) -> float | None:
    """Damping ratio [-] of a mode's pole (:func:`damp`); None if there is no such mode or it is
    overdamped (a real pole)."""
    return float(damp(pole)[1]) if _oscillating(pole) else None


def order_poles(poles) -> np.ndarray:
    """``poles`` in the one order every linear model reports: complex pairs first (largest
    |imaginary part| first, the positive one of a pair first), then the real poles (in the given
    order)."""
    r = np.asarray(poles, complex)
    return r[np.lexsort((-r.imag, -np.abs(r.imag)))]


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
            # ... unless that mode is overdamped and this is its other real pole
            overdamped = name in picked and picked[name] is not None and not _oscillating(picked[name])
            if name in picked and not (overdamped and _real(p)):
                name = ON_TYRE if _on_tyre(p, name, picked) else "pipe flow"
        out.append(name)
    return out


#: The name of a quarter car's oscillating mode in which the body and the wheel move together on
#: the tyre: what the 'body' and 'wheel hop' pair becomes when a stiff damper locks the wheel to
#: the body (both picks then real poles of the relative motion, ``-K/c`` and ``-c/m_w``).
ON_TYRE = "body and wheel on the tyre"


def _on_tyre(pole, name: str, picked: dict) -> bool:
    """Whether ``pole``, named by participation after the reported mode ``name`` (body or wheel
    hop) but not that mode's pick, is the body and wheel oscillating together on the tyre: it
    oscillates and the quarter car's wheel-hop pick does not (a damper locks the wheel)."""
    wheel = picked.get("wheel hop")
    return (name in ("body", "wheel hop") and not _real(pole) and "body" in picked
            and wheel is not None and not _oscillating(wheel))


def _real(pole) -> bool:
    return abs(complex(pole).imag) <= 1e-12 * max(abs(pole), 1e-300)


def mode_real_poles(A, state_names, group: str, pole, basis=None, scales=None) -> np.ndarray:
    """The real poles of an overdamped mode: ``pole`` (the mode's pick, :func:`mode_pole`) and
    the other real eigenvalues of ``A`` that :func:`mode_names` names ``group`` (an overdamped
    body has two: on the mass rig with a damper c, about ``-c/M`` and ``-K/c``), slowest first
    (smallest ``|s|``) [rad/s]. Empty if ``pole`` is None or oscillating (complex)."""
    if pole is None or _oscillating(pole):
        return np.zeros(0)
    lam = np.linalg.eig(np.asarray(A, float))[0]
    names = mode_names(A, state_names, basis, scales)
    real = [float(l.real) for l, n in zip(lam, names) if n == group and _real(l)]
    if not any(abs(r - pole.real) <= 1e-9 * max(abs(pole), 1e-300) for r in real):
        real.append(float(pole.real))
    return np.array(sorted(real, key=abs))


def time_constants(poles) -> np.ndarray:
    """``tau = 1 / |s|`` [s] of real poles ``s`` [rad/s] (inf for s = 0)."""
    s = np.abs(np.asarray(poles, float))
    with np.errstate(divide="ignore"):
        return np.where(s > 0, 1.0 / np.where(s > 0, s, 1.0), np.inf)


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
    """The one linear system of every rig: ``dw/dt = A w + B e + B1 de/dt``, outputs
    ``y = C w + D e + D1 de/dt``.

    :func:`linearize` returns it for the mass rig, the stiffness rig and the quarter car (the one
    construction of the quarter car's: :class:`airspring.model.linear_quarter_car.QuarterCarLinear`
    is a view over it); the closed forms' state space
    (:meth:`airspring.model.linear.LinearModel.system`) is one too. In the
    manner of python-control's ``LTI`` (control/lti.py): :meth:`poles`, :meth:`damp`,
    :meth:`frequency_response`, :meth:`to_lti`, and the modes by participation (:meth:`mode`).

    Attributes
    ----------
    name : str
        The pipe's name.
    rig : str
        ``"mass"``, ``"stiffness"`` or ``"quarter"``.
    A, B, C, D : ndarray
        The state space, (n_w, n_w), (n_w, 1), (p, n_w), (p, 1), in the reduced, scaled
        coordinates ``w`` (invariants removed).
    state_names : tuple of str
        The states (before reduction).
    basis : ndarray, (n, n_w)
        ``u - u0 = diag(scales) basis w``.
    scales : ndarray, (n,)
    input, output : str
        What e and the first output are, with units.
    B1 : ndarray (n_w, 1) or None
        The input rate's gain (None: no part uses it).
    D1 : float or ndarray (p, 1)
        The outputs' direct gain of the input rate (a damper on the stiffness rig [N s/m], the
        tyre's damping in the quarter car's tyre load).
    outputs : tuple of str
        The outputs' names, one per row of C (default: the first word of ``output``).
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
    D1: float | np.ndarray = 0.0
    outputs: tuple = ()

    @property
    def output_names(self) -> tuple:
        """The outputs' names, one per row of C."""
        return tuple(self.outputs) or (self.output.split()[0],)

    def _row(self, output) -> int:
        if output is None:
            return 0
        names = self.output_names
        if output not in names:
            raise InputError(f"output = {output!r}: must be one of {', '.join(names)}")
        return names.index(output)

    def _d1(self, i: int) -> float:
        return float(np.ravel(np.asarray(self.D1, float))[i] if np.ndim(self.D1) else self.D1)

    def frequency_response(self, frequency, output: str | None = None):
        """The complex transfer function ``H(s) = C (sI - A)^-1 (B + s B1) + D + s D1`` at
        frequencies f [Hz] (any shape), of ``output`` (default the first: X/Y [-] on the mass rig
        and the quarter car, k = -F/Z [N/m] on the stiffness rig)."""
        i = self._row(output)
        f = np.asarray(frequency, float)
        s = 2j * np.pi * f.ravel()
        d, d1 = float(self.D[i, 0]), self._d1(i)
        n = self.A.shape[0]
        if n == 0:
            return (d + s * d1 + 0j).reshape(f.shape)
        X = self.state_response(f.ravel())
        H = X @ self.C[i] + d + s * d1
        return H.reshape(f.shape)

    def state_response(self, frequency) -> np.ndarray:
        """The states ``W(s) = (sI - A)^-1 (B + s B1)`` per unit input at frequencies f [Hz] (1-d):
        (n_f, n_w) complex, in the reduced, scaled coordinates (``diag(scales) basis W`` are the
        state deviations)."""
        s = 2j * np.pi * np.asarray(frequency, float).ravel()
        n = self.A.shape[0]
        M = s[:, None, None] * np.eye(n)[None] - self.A[None]
        b = np.broadcast_to(self.B, (s.size, n, 1))
        if self.B1 is not None:
            b = b + s[:, None, None] * self.B1[None]
        return np.linalg.solve(M, b)[..., 0]

    def dc_gain(self, output: str | None = None) -> float:
        """``H(0) = D - C A^-1 B`` of ``output`` (the static stiffness K on the stiffness rig)."""
        i = self._row(output)
        if self.A.shape[0] == 0:
            return float(self.D[i, 0])
        return float(self.D[i, 0] - (self.C[i:i + 1] @ np.linalg.solve(self.A, self.B))[0, 0])

    def poles(self) -> np.ndarray:
        """Poles [rad/s], the eigenvalues of A in :func:`order_poles`' order."""
        if self.A.shape[0] == 0:
            return np.zeros(0, complex)
        return order_poles(np.linalg.eigvals(self.A))

    def damp(self) -> tuple[np.ndarray, np.ndarray]:
        """(f_n [Hz], zeta [-]) of each of :meth:`poles` (:func:`damp`)."""
        return damp(self.poles())

    def mode(self, group: str, exclude=()) -> complex | None:
        """The pole of the mode ``group`` of :data:`MODE_STATES` (``"body"``, ``"wheel hop"``,
        ``"air column (Helmholtz)"``...) by participation (:func:`mode_pole`), other than the
        modes ``exclude``; None if its states are not in the system. The body mode of a system
        without x, v is its complex pole of largest imaginary part (:func:`body_pole`)."""
        if self.A.shape[0] == 0:
            return None
        if group == "body":
            return body_pole(self.A, self.state_names, self.basis, self.scales)
        prefixes = MODE_STATES[group]
        if not any(in_group(nm, prefixes) for nm in self.state_names):
            return None
        lam, w = participation_weights(self.A, self.state_names, prefixes, self.basis, self.scales)
        return mode_pole(lam, w, exclude)

    def pole_modes(self, picked: dict, poles=None) -> list[str]:
        """What each of ``poles`` (default :meth:`poles`) is (:func:`label_poles`): the modes
        ``picked`` (name -> pole) by name, the others by participation."""
        poles = self.poles() if poles is None else poles
        return label_poles(poles, picked, self.A, self.state_names, self.basis, self.scales)

    def _pair(self):
        return self.mode("body")

    @property
    def natural_frequency(self) -> float | None:
        """f_n of the body mode [Hz] (the pole x, v take most part in; without them the complex
        pair of largest imaginary part; :func:`damp`); None if none or overdamped."""
        return mode_frequency(self._pair())

    @property
    def damping_ratio(self) -> float | None:
        """zeta of that mode [-] (:func:`damp`); None if none or overdamped."""
        return mode_damping_ratio(self._pair())

    def to_lti(self, output: str | None = None):
        """The system from e to ``output`` (default: the first) as a
        :class:`scipy.signal.StateSpace`; with an input rate in the states ``w - B1 e``, which need
        none (the same poles). An output's own input rate (``D1``: a damper on the stiffness rig,
        the tyre load with tyre damping) has no proper state space: :class:`InputError`."""
        from scipy import signal

        rows = [self._row(output)]
        for i in rows:
            if self._d1(i):
                raise InputError(f"pipe {self.name!r}: output {self.output_names[i]!r} depends on the input's rate "
                                 f"(direct gain {self._d1(i):.6g}): no proper state space; use frequency_response")
        C, D = self.C[rows], self.D[rows]
        if self.B1 is None:
            return signal.StateSpace(self.A, self.B, C, D)
        return signal.StateSpace(self.A, self.A @ self.B1 + self.B, C, C @ self.B1 + D)


def linearize(suspension: Suspension, rig: str = "mass") -> LinearSystem:
    """Linearize a single-pipe suspension (or closed spring) about its static equilibrium.

    Parameters
    ----------
    suspension : Suspension
        Any laws the core knows.
    rig : {"mass", "stiffness", "quarter"}
        The mass rig needs ``load.mass``; on the stiffness rig any mass is ignored; the quarter
        car needs ``[wheel]`` (outputs :data:`QUARTER_CAR_OUTPUTS`, input the road y and its rate).

    Returns
    -------
    LinearSystem
        The one linear system type, for every rig.
    """
    return linearize_many([suspension], rig)[0]


def linearize_many(suspensions, rig: str = "mass") -> list[LinearSystem]:
    """:func:`linearize` of many single-pipe suspensions at once: one model core per group of
    equal structure (:func:`airspring.model.core.group_by_structure`), its equilibrium and analytic
    Jacobian evaluated for the whole group in one call, then each design's system as
    :func:`linearize` builds it (the same numbers: the core's arithmetic is per design).

    Returns
    -------
    list of LinearSystem
        In the order of ``suspensions``.
    """
    from .core import group_by_structure

    if rig_class(rig).per_spring:
        raise InputError(f"rig = {rig_class(rig).name!r}: its springs are driven through their own ports (no single "
                         "input and output); its linear spring unit is airspring.model.vehicle_units.from_ports")
    on = rig_class(rig).on_rig
    # no mass on a rig that needs none; a friction law at its tangent (the small-amplitude limit;
    # the linear results say so: diagnostics.linear_notes.small_amplitude_notes)
    suspensions = [linear_elements(on(s))[0] for s in suspensions]
    out: list = [None] * len(suspensions)
    for idx in group_by_structure(suspensions, rig):
        core = Model([suspensions[i] for i in idx], rig)
        u0 = core.equilibrium()
        ev = core.evaluate(u0, np.zeros(core.B), jacobian=True)
        scales = core.scales()
        invariants = core.invariants()
        for b, i in enumerate(idx):
            out[i] = _system(suspensions[i], core, ev, b, scales[b], invariants)
    return out


def _system(suspension: Suspension, core: Model, ev, b: int, s: np.ndarray, invariants) -> LinearSystem:
    """The :class:`LinearSystem` of design ``b`` of ``core`` from its evaluation ``ev`` at the
    static equilibrium (with the Jacobians) and its state scales ``s``: the scaled state space,
    the rig's outputs, the invariants projected out."""
    A = ev.jacobian[b] * s[None, :] / s[:, None]
    Bv = (ev.input_jacobian[b] / s)[:, None]
    B1 = None if ev.input_rate_jacobian is None else (ev.input_rate_jacobian[b] / s)[:, None]
    names = ()
    if not core.rig.drives_height:  # the body x is the output (a driven height: the force)
        C = np.zeros((1, core.n))
        C[0, core.layout.index("x")] = s[core.layout.index("x")]
        D = np.zeros((1, 1))
        output = "x [m]"
        D1 = 0.0
        if core.rig.extra_outputs:
            C, D, D1, names = _quarter_outputs(suspension, core.state_names, s, A, Bv, B1, C)
    else:
        g = ev.force_gradient[b]
        C = -(g[:-1] * s)[None, :]
        D = np.array([[-g[-1]]])
        D1 = -float(ev.force_rate_gradient[b])
        output = "-F [N]"
    inv = [c * s for c in invariants]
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
                        input="z - z0 [m]" if core.rig.drives_height else "y [m]", output=output,
                        B1=None if B1 is None else Q.T @ B1, D1=D1, outputs=names)


def signal_rows(suspension: Suspension, system: LinearSystem, names) -> tuple[np.ndarray, np.ndarray]:
    """Output rows of the core's signals ``names`` (e.g. ``"ps"``, ``"pr"``, ``"mass_flow"``) in
    the reduced coordinates of ``system``: ``signal - signal0 = C w + D e``.

    The core gives no gradient of its signals, so they are central differences of
    :meth:`airspring.model.core.Model.evaluate` in the scaled coordinates (step 1e-6 of a state's
    typical magnitude: error ~1e-10 relative). A force law that is not linear is at its tangent,
    as in :func:`linearize` (the same states).
    """
    suspension = linear_elements(suspension)[0]
    core = Model([rig_class(system.rig).on_rig(suspension)], system.rig)
    u0 = core.equilibrium()[0]
    S = system.scales * system.basis.T  # (n_w, n): row k is the state direction of w_k
    h = 1e-6
    n_w = S.shape[0]
    U = np.concatenate([u0 + h * S, u0 - h * S, u0[None], u0[None], u0[None]])
    e = np.zeros(U.shape[0])
    e[2 * n_w + 1], e[2 * n_w + 2] = h, -h
    with np.errstate(all="ignore"):
        sig = core.take(np.zeros(U.shape[0], int)).evaluate(U, e).signals
    C = np.empty((len(names), n_w))
    D = np.empty(len(names))
    for i, name in enumerate(names):
        v = np.asarray(sig[name], float)
        C[i] = (v[:n_w] - v[n_w:2 * n_w]) / (2 * h)
        D[i] = (v[2 * n_w + 1] - v[2 * n_w + 2]) / (2 * h)
    return C, D


#: The quarter car's outputs (rows of its :class:`LinearSystem`), with units: body displacement,
#: body acceleration, travel ``x - x_w`` and dynamic tyre load ``F_t - F_t0``.
QUARTER_CAR_OUTPUTS = {"x": "m", "a": "m/s^2", "travel": "m", "tyre_force": "N"}


def _quarter_outputs(suspension, state_names, s, A, Bv, B1, Cx):
    """The rows (C, D, D1, names) of the quarter car's :data:`QUARTER_CAR_OUTPUTS` in the scaled
    states (before reduction): ``a = dv/dt`` (v's row of the state equation),
    ``travel = x - x_w``, ``F_t - F_t0 = k_t (y - x_w) + c_t (dy/dt - v_w)``."""
    names = list(state_names)
    iv, iw, ivw = names.index("v"), names.index("x_w"), names.index("v_w")
    n = len(names)
    w = suspension.wheel
    kt, ct = float(w.tyre_stiffness), float(w.tyre_damping)
    C = np.zeros((4, n))
    C[0] = Cx[0]
    C[1] = s[iv] * A[iv]
    C[2] = Cx[0]
    C[2, iw] -= s[iw]
    C[3, iw], C[3, ivw] = -kt * s[iw], -ct * s[ivw]
    D = np.array([[0.0], [s[iv] * Bv[iv, 0]], [0.0], [kt]])
    D1 = np.array([[0.0], [0.0 if B1 is None else s[iv] * B1[iv, 0]], [0.0], [ct]])
    return C, D, D1, tuple(QUARTER_CAR_OUTPUTS)

