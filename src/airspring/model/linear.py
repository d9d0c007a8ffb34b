"""The linearized model about static equilibrium (Nieto et al. 2008, section 3, eqs. 21-40).

Pure, vectorised functions of the stiffness terms come first (each equation in one place); the
:class:`LinearModel` class evaluates them for one suspension. Pressures follow docs/theory.md section 1: gauge
``p_g`` in the area term, absolute ``P = p_g + p_atm`` in the volume and flow terms; the polytropic
index n enters as in docs/theory.md section 5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .ratios import StiffnessRatios, transition_frequency, transmissibility_at_transition
from .suspension import Suspension

__all__ = [
    "LinearModel",
    "stiffness_terms",
    "dynamic_stiffness",
    "transmissibility",
    "transmissibility_dimensionless",
    "transition_frequency",
    "transmissibility_at_transition",
    "characteristic_coefficients",
    "closed_forms_apply",
    "conductance_response",
    "equivalent_restriction",
]


class _NoClosedForm(InputError):
    """The closed forms of eqs. 21-40 do not apply to these laws."""


# --- equations -------------------------------------------------------------------------------
def stiffness_terms(p_gauge, p_abs, area, area_slope, volume, volume_slope, reservoir_volume,
                    restriction, n=1.0, gamma=1.4):
    """Stiffness terms of the linear model, eqs. (25)-(29) and W (after eq. 24).

    Parameters
    ----------
    p_gauge, p_abs : float or array_like
        Static gauge and absolute pressures [Pa].
    area, area_slope : float or array_like
        A_s(z0) [m^2], lambda = dA_s/dz [m^2/m].
    volume, volume_slope : float or array_like
        V_s(z0) [m^3], kappa = dV_s/dz [m^3/m].
    reservoir_volume : float or array_like
        V_r [m^3]; 0 for a closed spring.
    restriction : float or array_like
        C_r [m^3/(Pa s)].
    n, gamma : float
        Polytropic index and ratio of specific heats [-].

    Returns
    -------
    dict
        ``K_AS = -p_g lambda``, ``K_VS = n P A kappa / V_s``, ``K_VSR = n P A kappa/(V_s + V_r)``,
        ``K_S = K_AS + K_VS``, ``K = K_AS + K_VSR`` [N/m], ``W = n gamma C_r P / V_r`` [1/s]
        (0 for a closed spring).
    """
    K_AS = -p_gauge * area_slope
    K_VS = n * p_abs * area * volume_slope / volume
    K_VSR = n * p_abs * area * volume_slope / (volume + reservoir_volume)
    with np.errstate(divide="ignore", invalid="ignore"):
        W = np.where(np.asarray(reservoir_volume) > 0,
                     n * gamma * restriction * p_abs / np.where(np.asarray(reservoir_volume) > 0, reservoir_volume, 1.0),
                     0.0)
    if np.ndim(W) == 0:
        W = float(W)
    return {"K_AS": K_AS, "K_VS": K_VS, "K_VSR": K_VSR, "K_S": K_AS + K_VS, "K": K_AS + K_VSR, "W": W}


def dynamic_stiffness(s, K_AS, K_VS, K_VSR, W):
    """Dynamic stiffness ``k(s) = -F(s)/Z(s)`` [N/m], eq. (24).

    ``k(s) = [s (K_AS + K_VS) + W K_VS (1 + K_AS/K_VSR)] / [s + W K_VS/K_VSR]``;
    ``k(0) = K``, ``k(inf) = K_S`` (eqs. 34, 35). Broadcasts over all arguments.
    """
    return (s * (K_AS + K_VS) + W * K_VS * (1.0 + K_AS / K_VSR)) / (s + W * K_VS / K_VSR)


def characteristic_coefficients(M, K_AS, K_VS, K_VSR, W):
    """Coefficients (a2, a1, a0) of the denominator of eq. (30): ``s^3 + a2 s^2 + a1 s + a0``."""
    a2 = W * K_VS / K_VSR
    a1 = (K_AS + K_VS) / M
    a0 = W * K_VS / M * (1.0 + K_AS / K_VSR)
    return a2, a1, a0


def transmissibility(s, M, K_AS, K_VS, K_VSR, W):
    """Transmissibility ``X(s)/Y(s)`` [-] of the mass rig, eq. (30). Broadcasts.

    Equal to ``k(s) / (M s^2 + k(s))`` with k from eq. (24).
    """
    a2, a1, a0 = characteristic_coefficients(M, K_AS, K_VS, K_VSR, W)
    return (s * a1 + a0) / (s**3 + a2 * s**2 + a1 * s + a0)


def transmissibility_dimensionless(s, omega_s, theta, epsilon):
    """Dimensionless transmissibility, eq. (33).

    ``X/Y = (s/(w_s eps) + 1) / (s^3/(w_s^3 eps) + s^2 theta^2/w_s^2 + s/(w_s eps) + 1)``.
    """
    ws = omega_s
    return (s / (ws * epsilon) + 1.0) / (s**3 / (ws**3 * epsilon) + s**2 * theta**2 / ws**2
                                        + s / (ws * epsilon) + 1.0)


def _law_constants(suspension: Suspension, P: float) -> tuple[float, float]:
    """The polytropic index n and the flow constant W [1/s] of the closed forms, from the laws.

    ``n = (m / P) dP/dm`` of the chamber law at the static state (1 isothermal, n polytropic);
    ``W = (dP_r/dm_r) (d mdot/d P_s)`` at equal static pressures, which is eq. (24)'s
    ``W = n gamma C_r P / V_r`` for the paper's law (eq. 13). The closed forms hold for chamber
    laws that are functions of the density and for flow laws without states; others raise
    :class:`_NoClosedForm` (:meth:`LinearModel.from_suspension` then builds the general model,
    which keeps, e.g., the Helmholtz mode of a pipe with ``inertance = true``).
    """
    from ..physics.chambers import chamber_law

    gas, V = suspension.gas, suspension.spring.volume
    law = chamber_law(gas.thermal)
    claw = law.from_gas(gas, P)
    if law.state_names:
        raise _NoClosedForm(f"chamber law {law.name!r} has states: the closed forms of eqs. 21-40 do not apply; "
                         "use airspring.linearize")
    m = claw.mass(P, V)
    _, dP_dm, dP_dV, _ = claw.pressure(m, V)
    n = float(dP_dm * m / P)
    if not math.isclose(n, float(-dP_dV * V / P), rel_tol=1e-9):
        raise _NoClosedForm(f"chamber law {law.name!r} is not a function of the density: the closed forms of "
                         "eqs. 21-40 do not apply; use airspring.linearize")
    pipe = suspension.pipe
    if pipe is None:
        return n, 0.0
    flaw = pipe.flow_law_class()
    if not flaw.linear_conductance:
        raise _NoClosedForm(f"flow law {flaw.name!r} of pipe {pipe.name!r} declares no linear conductance: the "
                            "closed forms of eqs. 21-40 do not apply; use airspring.linearize")
    if flaw.state_names:
        raise _NoClosedForm(f"flow law {flaw.name!r} of pipe {pipe.name!r} has states "
                            f"({', '.join(flaw.state_names)}): the closed forms of eqs. 21-40 do not apply; "
                            "use airspring.linearize")
    G = flaw.from_pipe(pipe, gas).mass_flow(P, P, ()).d_up
    Vr = suspension.reservoir.volume
    dPr_dm = claw.pressure(claw.mass(P, Vr), Vr)[1]
    return n, float(dPr_dm * G)


def closed_forms_apply(suspension: Suspension) -> bool:
    """Whether the closed forms of eqs. 21-40 hold for the laws of ``suspension`` (chamber law a
    function of the density, flow law without states)."""
    try:
        _law_constants(suspension, suspension.static_pressure)
    except _NoClosedForm:
        return False
    return True


def conductance_response(pipe, gas, pressure: float, s=0.0, *, symmetric: bool = True):
    """Small-signal conductance ``G(s) = d mdot / d(P_up - P_down)`` [kg/(s Pa)] of ``pipe``'s flow
    law between two chambers at the same static absolute pressure ``pressure`` [Pa].

    The law linearized at rest, its own states q eliminated in the Laplace domain at ``s`` [1/s]
    (scalar or array; complex): ``q' = r_up dP_up + r_down dP_down + r_q q``,
    ``mdot = d_up dP_up + d_down dP_down + d_q q`` give ``G(s) = d_up + d_q (s I - r_q)^-1 r_up``.
    A law without states has the constant ``G = d_up`` (eq. 13: ``gamma C_r P / (R T)``); a pipe's
    air column (``(l/A_p) mdot' = P_up - P_down - R mdot``) gives ``G(s) = 1 / (R + s l / A_p)``.
    ``G(0)`` is the steady conductance of :func:`equivalent_restriction`.

    Parameters
    ----------
    pipe : Pipe
    gas : Gas
    pressure : float
        Static absolute pressure [Pa] of both chambers.
    s : complex or array_like
        Laplace variable(s) [1/s], e.g. ``2j pi f``.
    symmetric : bool
        Require the linearization to depend on the pressure difference only (``d_down = -d_up``,
        ``r_down = -r_up`` to 1e-9); :class:`InputError` otherwise.

    Returns
    -------
    complex ndarray of the shape of ``s``
    """
    law = pipe.flow_law_class().from_pipe(pipe, gas)
    P = float(pressure)
    q = tuple(float(v) for v in np.ravel(law.initial_state(P, P)))
    _, d_up, d_dn, d_q, _ = law.mass_flow(P, P, q)
    s = np.asarray(s, complex)
    G = np.full(s.shape, complex(float(d_up)))
    ok = math.isclose(float(d_dn), -float(d_up), rel_tol=1e-9, abs_tol=1e-300)
    if law.state_names:
        nq = len(law.state_names)
        _, r_up, r_dn, r_q, _ = law.state_rates(P, P, q)
        r_up, r_dn = np.asarray(r_up, float).reshape(nq), np.asarray(r_dn, float).reshape(nq)
        r_q, d_q = np.asarray(r_q, float).reshape(nq, nq), np.asarray(d_q, float).reshape(nq)
        ok = ok and bool(np.allclose(r_dn, -r_up, rtol=1e-9, atol=0.0))
        A = s[..., None, None] * np.eye(nq) - r_q
        x = np.linalg.solve(A, np.broadcast_to(r_up.astype(complex), s.shape + (nq,))[..., None])[..., 0]
        G = G + x @ d_q
    if symmetric and not ok:
        raise _NoClosedForm(f"flow law {law.name!r} of pipe {pipe.name!r}: its linearization at rest is not a "
                            "function of the pressure difference alone")
    return G


def equivalent_restriction(pipe, suspension: Suspension) -> float:
    """The C_r [m^3/(Pa s)] of ``pipe``: its own (restriction, or eq. 14 from diameter and length),
    or for a law without one the eq. (13) pipe of the same small-signal steady conductance at the
    static pressure, ``C_r = G RT / (gamma P)`` with ``G = d mdot / d P_up`` (through the law's
    states at their steady value: ``G = d_up - d_q r_q^-1 r_up``). Orders pipes for the switching
    strategy and the design catalogue."""
    from ..physics.flow import flow_law

    try:
        return pipe.restriction_coefficient(suspension.gas)
    except InputError:
        pass
    gas, P = suspension.gas, suspension.static_pressure
    G = float(conductance_response(pipe, gas, P, 0.0, symmetric=False).real)
    return G * gas.RT / (gas.gamma * P)


# --- the model of one suspension -----------------------------------------------------------
@dataclass(frozen=True)
class LinearModel(StiffnessRatios):
    """Linear model of one single-pipe suspension (or closed spring) about static equilibrium.

    Build it with :meth:`from_suspension`. Stiffness terms in [N/m], W in [1/s], frequencies
    omega in [rad/s]; ``mass`` may be None (stiffness rig only: transmissibility, poles and
    frequencies are then undefined).
    """

    name: str
    K_AS: float
    K_VS: float
    K_VSR: float
    W: float
    mass: float | None
    area: float
    volume: float
    reservoir_volume: float
    closed: bool

    @classmethod
    def from_suspension(cls, suspension: Suspension, *, pressure: float | None = None):
        """The linear model of ``suspension`` (a single pipe or closed) at its static point.

        For laws the closed forms hold for (chamber laws that are functions of the density, flow
        laws without states: the paper's and its polytropic, adiabatic, laminar and orifice
        variants) the closed forms, a :class:`LinearModel`; for any other laws (a pipe's air
        column, heat transfer) the core's linearization with the same interface, a
        :class:`~airspring.model.linear_general.GeneralLinearModel` (K = k(0), K_S = k(infinity);
        None for the paper's W, epsilon, K_VS, K_VSR). Every analysis builds its linear model
        here, so it accepts every law.

        Parameters
        ----------
        suspension : Suspension
        pressure : float, optional
            Static gauge pressure [Pa] to use instead of the suspension's (e.g. the stiffness rig's).
        """
        try:
            return cls.closed_form(suspension, pressure=pressure)
        except _NoClosedForm:
            from .linear_general import GeneralLinearModel

            return GeneralLinearModel.from_suspension(suspension, pressure=pressure)

    @classmethod
    def closed_form(cls, suspension: Suspension, *, pressure: float | None = None) -> "LinearModel":
        """The closed forms of eqs. 21-40 for ``suspension``; :class:`InputError` for laws they do
        not hold for (see :meth:`from_suspension`)."""
        sp, gas = suspension.spring, suspension.gas
        pg = suspension.gauge_pressure if pressure is None else pressure
        P = pg + gas.atmospheric_pressure
        Vr = 0.0 if suspension.reservoir is None else suspension.reservoir.volume
        n, W = _law_constants(suspension, P)
        terms = stiffness_terms(pg, P, sp.area, sp.area_slope, sp.volume, sp.volume_slope, Vr, 0.0, n, gas.gamma)
        terms["W"] = W
        if not terms["K"] > 0:
            from .linear_general import negative_stiffness

            raise InputError(f"pipe {suspension.name!r}: " + negative_stiffness(
                float(terms["K"]), "K_AS + K_VSR", float(terms["K_AS"]), pg, sp.area_slope))
        return cls(name=suspension.name, K_AS=float(terms["K_AS"]), K_VS=float(terms["K_VS"]),
                   K_VSR=float(terms["K_VSR"]), W=float(terms["W"]), mass=suspension.mass,
                   area=sp.area, volume=sp.volume, reservoir_volume=Vr, closed=suspension.is_closed)

    # -- stiffness terms -------------------------------------------------------------------
    @property
    def K_S(self) -> float:
        """Closed-spring stiffness ``K_AS + K_VS`` [N/m], eq. (28)."""
        return self.K_AS + self.K_VS

    @property
    def K(self) -> float:
        """Static (slow) stiffness ``K_AS + K_VSR`` [N/m], eq. (29)."""
        return self.K_AS + self.K_VSR

    @property
    def epsilon(self) -> float | None:
        """``eps = W K_VS / (w_s theta^2 K_VSR)`` [-], eq. (32); None without mass; 0 if closed."""
        if self.mass is None:
            return None
        return self.W / (self.omega_s * self.theta**2) * self.K_VS / self.K_VSR

    # -- transfer functions ------------------------------------------------------------------
    def stiffness(self, frequency):
        """Complex dynamic stiffness k(j 2 pi f) = -F/Z [N/m] at frequencies f [Hz], eq. (24)."""
        s = 2j * np.pi * np.asarray(frequency, float)
        if self.closed:
            return np.full(np.shape(s), complex(self.K_S))
        return dynamic_stiffness(s, self.K_AS, self.K_VS, self.K_VSR, self.W)

    def transmissibility(self, frequency):
        """Complex transmissibility X/Y at frequencies f [Hz], eq. (30)."""
        M = self._need_mass("transmissibility")
        s = 2j * np.pi * np.asarray(frequency, float)
        if self.closed:
            return self.K_S / (M * s**2 + self.K_S)
        return transmissibility(s, M, self.K_AS, self.K_VS, self.K_VSR, self.W)

    # -- poles and the modal pair -----------------------------------------------------------
    def poles(self) -> np.ndarray:
        """Poles of X/Y [rad/s]: roots of the denominator of eq. (30) (2 for a closed spring)."""
        M = self._need_mass("poles")
        if self.closed:
            w = math.sqrt(self.K_S / M)
            return np.array([1j * w, -1j * w])
        a2, a1, a0 = characteristic_coefficients(M, self.K_AS, self.K_VS, self.K_VSR, self.W)
        r = np.roots([1.0, a2, a1, a0])
        return r[np.argsort(-np.abs(r.imag))]

    @property
    def _mass_state_names(self) -> tuple:
        return ("x", "v") if self.closed else ("x", "v", "pr")

    def _complex_pair(self) -> complex | None:
        """The body mode's pole: by the participation of x, v in the state space of
        :meth:`state_space` (:func:`airspring.model.linearize.body_pole`); real if overdamped."""
        from .linearize import body_pole

        if self.closed:  # undamped: the pair +- j sqrt(K_S/M) exactly
            return complex(self.poles()[0])
        return body_pole(self.state_space("mass")[0], self._mass_state_names)

    @property
    def natural_frequency(self) -> float | None:
        """f_n = |s|/(2 pi) of the body mode [Hz] (the pole pair x, v take most part in); None if
        it is overdamped (real poles) or without mass."""
        from .linearize import mode_frequency

        return None if self.mass is None else mode_frequency(self._complex_pair())

    @property
    def damping_ratio(self) -> float | None:
        """xi = -Re(s)/|s| of the body mode [-]; None if overdamped or without mass."""
        from .linearize import mode_damping_ratio

        return None if self.mass is None else mode_damping_ratio(self._complex_pair())

    def pole_modes(self) -> list[str]:
        """What each of :meth:`poles` is: ``"body"`` or ``"pipe flow"`` (the reservoir's pressure
        relaxation; :func:`airspring.model.linearize.mode_names`)."""
        from .linearize import label_poles

        if self.closed:
            return ["body", "body"]
        return label_poles(self.poles(), {"body": self._complex_pair()}, self.state_space("mass")[0],
                           self._mass_state_names)

    # -- state space ------------------------------------------------------------------------
    def state_space(self, rig: str = "mass"):
        """State-space matrices (A, B, C, D).

        ``rig="mass"``: states ``[x [m], v [m/s], p_r [Pa]]`` (p_r: reservoir pressure perturbation;
        the spring's follows from air-mass conservation, ``p_s = sigma - (K_VS/A) z`` with
        ``sigma = -(V_r/V_s) p_r``), input base displacement y [m], output x [m]. A closed spring
        has states ``[x, v]``.

        ``rig="stiffness"``: state ``[p_r]``, input height change z - z0 [m], output -F [N] (so the
        transfer function is k(s) of eq. 24); no state for a closed spring.
        """
        A_s, Vs, Vr = self.area, self.volume, self.reservoir_volume
        a = self.W * self.K_VS / self.K_VSR if not self.closed else 0.0
        if rig == "mass":
            M = self._need_mass("the mass-rig state space")
            if self.closed:
                A = np.array([[0.0, 1.0], [-self.K_S / M, 0.0]])
                B = np.array([[0.0], [self.K_S / M]])
                C = np.array([[1.0, 0.0]])
                return A, B, C, np.zeros((1, 1))
            g = self.W * self.K_VS / A_s
            A = np.array([[0.0, 1.0, 0.0],
                          [-self.K_S / M, 0.0, -A_s * Vr / (Vs * M)],
                          [-g, 0.0, -a]])
            B = np.array([[0.0], [self.K_S / M], [g]])
            C = np.array([[1.0, 0.0, 0.0]])
            return A, B, C, np.zeros((1, 1))
        if rig == "stiffness":
            if self.closed:
                return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[self.K_S]])
            g = self.W * self.K_VS / A_s
            return (np.array([[-a]]), np.array([[-g]]), np.array([[A_s * Vr / Vs]]),
                    np.array([[self.K_S]]))
        raise InputError(f"rig = {rig!r}: must be 'mass' or 'stiffness'")

    def to_lti(self, rig: str = "mass"):
        """The model as a :class:`scipy.signal.StateSpace` system (see :meth:`state_space`)."""
        from scipy import signal

        return signal.StateSpace(*self.state_space(rig))

    # -- output ------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """Every quantity of the CLI's ``linear --json`` (SI units, f in Hz, None where undefined)."""
        def opt(x):
            return None if x is None or not math.isfinite(x) else float(x)

        poles = None
        if self.mass is not None:
            poles = [[float(p.real), float(p.imag)] for p in self.poles()]
        return {
            "pipe": self.name,
            "K_AS": self.K_AS, "K_VS": self.K_VS,
            "K_VSR": None if self.closed else self.K_VSR,
            "K_S": self.K_S, "K": self.K,
            "W": None if self.closed else self.W,
            "theta": None if self.closed else self.theta,
            "epsilon": None if self.closed else opt(self.epsilon),
            "omega_s": opt(self.omega_s),
            "omega": None if self.closed else opt(self.omega),
            "f_n": opt(self.natural_frequency),
            "damping_ratio": opt(self.damping_ratio),
            "f_transition": opt(self.transition_frequency),
            "transmissibility_at_transition": opt(self.transmissibility_at_transition),
            "poles": poles,
            "pole_modes": None if self.mass is None else self.pole_modes(),
        }

    def _need_mass(self, what: str) -> float:
        if self.mass is None:
            raise InputError(f"{what} needs a sprung mass: load.mass is not set (stiffness rig)")
        return self.mass
