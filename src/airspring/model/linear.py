"""The linear model about static equilibrium (Nieto et al. 2008, section 3, eqs. 21-40).

The layering of the linear layer: the paper's closed forms are pure vectorised functions
(:mod:`airspring.model.closed_forms`, re-exported here); the one linear system type of every rig
is :class:`airspring.model.linearize.LinearSystem` (:func:`~airspring.model.linearize.linearize`);
:class:`LinearModel` here is the paper's quantities (K, K_S, theta, epsilon, f_tr, the body mode)
of one suspension as a view over them: the closed forms where they hold (the fast path), else the
core's linearization on both rigs. Pressures follow docs/theory.md section 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from .closed_forms import (characteristic_coefficients, dynamic_stiffness, epsilon, stiffness_ratio, stiffness_terms,
                           transition_frequency, transmissibility, transmissibility_at_transition,
                           transmissibility_dimensionless)
from .rigs import rig_class
from .linearize import (LinearSystem, linearize, mode_damping_ratio, mode_frequency, mode_real_poles, order_poles,
                        signal_rows, time_constants)
from .linear_result import OnePipeResultMixin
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
    "negative_stiffness",
]


class _NoClosedForm(InputError):
    """The closed forms of eqs. 21-40 do not apply to these laws."""


def _law_constants(suspension: Suspension, P: float) -> tuple[float, float]:
    """The polytropic index n and the flow constant W [1/s] of the closed forms, from the laws.

    ``n = (m / P) dP/dm`` of the chamber law at the static state (1 isothermal, n polytropic);
    ``W = (dP_r/dm_r) (d mdot/d P_s)`` at equal static pressures, which is eq. (24)'s
    ``W = n gamma C_r P / V_r`` for the paper's law (eq. 13). The closed forms hold for chamber
    laws that are functions of the density and for flow laws without states; others raise
    :class:`_NoClosedForm` (:meth:`LinearModel.from_suspension` then builds the general model,
    which keeps, e.g., the Helmholtz mode of a pipe with ``inertance = true``). A ``[damper]``
    beside the spring is not in eqs. 21-40 either (the paper's rig has none): :class:`_NoClosedForm`
    too, so that its damping is in the body mode and the transmissibility.
    """
    from ..physics.chambers import chamber_law

    if suspension.network is not None:
        raise _NoClosedForm("a network of chambers ([chambers.*], [connections.*]): the closed forms of eqs. 21-40 "
                            "hold for one spring and one reservoir; use airspring.linearize")
    if suspension.damper is not None:
        raise _NoClosedForm("a [damper] beside the spring: the closed forms of eqs. 21-40 have none; "
                            "use airspring.linearize")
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

    try:
        return pipe.restriction_coefficient(suspension.gas)
    except InputError:
        pass
    gas, P = suspension.gas, suspension.static_pressure
    G = float(conductance_response(pipe, gas, P, 0.0, symmetric=False).real)
    return G * gas.RT / (gas.gamma * P)


def negative_stiffness(K: float, form: str, K_AS: float, gauge_pressure: float, area_slope: float) -> str:
    """The message of a design whose static stiffness ``K`` [N/m] (written ``K = form``) is not
    positive, and why: the area term ``K_AS = -p_g dA_s/dz`` [N/m] (gauge pressure [Pa], area
    slope [m^2/m]) against the air's ``K - K_AS``."""
    air = K - K_AS
    text = (f"static stiffness K = {form} = {K:.6g} N/m at the static height: must be > 0 for a stable "
            f"suspension (statically unstable: a displacement grows, whatever the step or amplitude)")
    if K_AS < 0:
        text += (f"; the area term K_AS = -p_g dA_s/dz = {K_AS:.6g} N/m (gauge pressure "
                 f"{gauge_pressure / 1e5:.4g} bar, spring.area_slope = {area_slope:.6g} m^2/m: an area that grows with the height) outweighs the "
                 f"air's {air:.6g} N/m; make spring.area_slope negative or smaller, or stiffen the air (a smaller "
                 "volume)")
    else:
        text += f" (K_AS = {K_AS:.6g} N/m from spring.area_slope = {area_slope:.6g} m^2/m, the air's {air:.6g} N/m)"
    return text


# --- the model of one suspension -----------------------------------------------------------

def _closed_form_rig(rig) -> bool:
    """Whether ``rig`` is the mass rig (True) or the stiffness rig (False): the two rigs the closed
    forms' state spaces have (a rig that drives the height is the stiffness rig's; one that needs
    a mass and has no further outputs the mass rig's)."""
    R = rig_class(rig)
    if R.drives_height:
        return False
    if R.requires_mass and not R.extra_outputs:
        return True
    raise InputError(f"rig = {R.name!r}: the closed forms' state space is the mass or the stiffness rig's")

@dataclass(frozen=True)
class LinearModel(OnePipeResultMixin):
    """The paper's linear quantities of one single-pipe suspension (or closed spring) at its static
    point: a view over the closed forms or a :class:`~airspring.model.linearize.LinearSystem`.

    Build it with :meth:`from_suspension` (:meth:`closed_form` or :meth:`general`). Stiffness terms
    in [N/m], W in [1/s], frequencies omega in [rad/s], f in [Hz]; ``mass`` may be None (stiffness
    rig only: transmissibility, poles and frequencies are then undefined). For the general model
    (:attr:`is_closed_form` False) the paper's K_VS, K_VSR, W, epsilon are None, ``K = k(0)`` and
    ``K_S = k(infinity)`` of its stiffness rig, and theta, omega, f_tr follow from them by the
    paper's formulas.
    """

    name: str
    K_AS: float
    K_VS: float | None
    K_VSR: float | None
    W: float | None
    mass: float | None
    area: float
    volume: float
    reservoir_volume: float
    closed: bool
    stiffness_system: LinearSystem | None = field(default=None, repr=False, compare=False)
    mass_system: LinearSystem | None = field(default=None, repr=False, compare=False)
    suspension: Suspension | None = field(default=None, repr=False, compare=False)

    @classmethod
    def from_suspension(cls, suspension: Suspension, *, pressure: float | None = None) -> "LinearModel":
        """The linear model of ``suspension`` (a single pipe or closed) at its static point.

        For laws the closed forms hold for (chamber laws that are functions of the density, flow
        laws without states: the paper's and its polytropic, adiabatic, laminar and orifice
        variants) :meth:`closed_form`; for any other laws (a pipe's air column, heat transfer)
        :meth:`general`, the core's linearization. Every analysis builds its linear model here, so
        it accepts every law.

        Parameters
        ----------
        suspension : Suspension
        pressure : float, optional
            Static gauge pressure [Pa] to use instead of the suspension's (e.g. the stiffness rig's).
        """
        try:
            return cls.closed_form(suspension, pressure=pressure)
        except _NoClosedForm:
            return cls.general(suspension, pressure=pressure)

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
            raise InputError(f"pipe {suspension.name!r}: " + negative_stiffness(
                float(terms["K"]), "K_AS + K_VSR", float(terms["K_AS"]), pg, sp.area_slope))
        return cls(name=suspension.name, K_AS=float(terms["K_AS"]), K_VS=float(terms["K_VS"]),
                   K_VSR=float(terms["K_VSR"]), W=float(terms["W"]), mass=suspension.mass,
                   area=sp.area, volume=sp.volume, reservoir_volume=Vr, closed=suspension.is_closed)

    @classmethod
    def general(cls, suspension: Suspension, *, pressure: float | None = None) -> "LinearModel":
        """The core's linearization of ``suspension`` on the stiffness rig (and with a mass the mass
        rig; :func:`~airspring.model.linearize.linearize`), any laws."""
        if pressure is not None:
            suspension = suspension.replace(load=replace(suspension.load, pressure=float(pressure)))
        stiff = linearize(suspension, "stiffness")
        massys = linearize(suspension, "mass") if suspension.mass is not None else None
        sp = suspension.spring
        from .static import joined_volume

        Vr = joined_volume(suspension)
        slope = sp.area_slope + sum(k.pattern ** 2 * k.spring.area_slope for k in suspension.topology().springs)
        new = cls(name=suspension.name, K_AS=float(-suspension.gauge_pressure * slope), K_VS=None, K_VSR=None,
                  W=None, mass=suspension.mass, area=sp.area, volume=sp.volume, reservoir_volume=Vr,
                  closed=suspension.is_closed, stiffness_system=stiff, mass_system=massys, suspension=suspension)
        if not new.K > 0:
            raise InputError(f"pipe {suspension.name!r}: "
                             + negative_stiffness(new.K, "k(0)", new.K_AS, suspension.gauge_pressure, sp.area_slope))
        return new

    @property
    def is_closed_form(self) -> bool:
        """The closed forms of eqs. 21-40 (else the core's linearization)."""
        return self.stiffness_system is None

    # -- stiffness terms -------------------------------------------------------------------
    @property
    def K_S(self) -> float:
        """Closed-spring stiffness ``K_AS + K_VS`` [N/m], eq. (28); in general ``k(infinity) = D``
        of the stiffness rig (the closed spring at the fastest gas law the chambers have)."""
        if self.is_closed_form:
            return self.K_AS + self.K_VS
        return float(self.stiffness_system.D[0, 0])

    @property
    def K(self) -> float:
        """Static (slow) stiffness ``K_AS + K_VSR`` [N/m], eq. (29); in general ``k(0)`` of the
        stiffness rig (slow enough for the pipe to equalize the pressures)."""
        if self.is_closed_form:
            return self.K_AS + self.K_VSR
        return self.stiffness_system.dc_gain()

    @property
    def theta(self) -> float:
        """``theta = sqrt(K_S / K)`` [-], eq. (31)."""
        return float(stiffness_ratio(self.K_S, self.K))

    @property
    def omega_s(self) -> float | None:
        """``w_s = sqrt(K_S/M)`` [rad/s]; None without mass."""
        return None if self.mass is None else math.sqrt(self.K_S / self.mass)

    @property
    def omega(self) -> float | None:
        """``w = sqrt(K/M)`` [rad/s]; None without mass."""
        return None if self.mass is None else math.sqrt(self.K / self.mass)

    @property
    def epsilon(self) -> float | None:
        """``eps = W K_VS / (w_s theta^2 K_VSR)`` [-], eq. (32); None without mass or for the general
        model; 0 if closed."""
        if self.mass is None or not self.is_closed_form:
            return None
        return float(epsilon(self.W, self.K_VS, self.K_VSR, self.omega_s, self.theta))

    @property
    def transition_frequency(self) -> float | None:
        """f_tr = w_tr/(2 pi) [Hz], eq. (39); None without mass or for a closed spring."""
        if self.mass is None or self.closed:
            return None
        return float(transition_frequency(self.omega_s, self.theta)) / (2 * math.pi)

    @property
    def transmissibility_at_transition(self) -> float | None:
        """|X/Y| at the transition frequency [-], eq. (40) (infinite for theta = 1); None where
        undefined."""
        if self.mass is None or self.closed:
            return None
        return float(transmissibility_at_transition(np.float64(self.theta)))

    # -- transfer functions ------------------------------------------------------------------
    def stiffness(self, frequency):
        """Complex dynamic stiffness k(j 2 pi f) = -F/Z [N/m] at frequencies f [Hz], eq. (24)."""
        if not self.is_closed_form:
            return self.stiffness_system.frequency_response(frequency)
        s = 2j * np.pi * np.asarray(frequency, float)
        if self.closed:
            return np.full(np.shape(s), complex(self.K_S))
        return dynamic_stiffness(s, self.K_AS, self.K_VS, self.K_VSR, self.W)

    def transmissibility(self, frequency):
        """Complex transmissibility X/Y at frequencies f [Hz], eq. (30)."""
        M = self._need_mass("transmissibility")
        if not self.is_closed_form:
            return self.mass_system.frequency_response(frequency)
        s = 2j * np.pi * np.asarray(frequency, float)
        if self.closed:
            return self.K_S / (M * s**2 + self.K_S)
        return transmissibility(s, M, self.K_AS, self.K_VS, self.K_VSR, self.W)

    # -- poles and modes ------------------------------------------------------------------------
    def poles(self) -> np.ndarray:
        """Poles of X/Y [rad/s] (:func:`~airspring.model.linearize.order_poles`' order): the roots
        of the denominator of eq. (30) (2 for a closed spring), in general the eigenvalues of the
        mass rig's system."""
        M = self._need_mass("poles")
        if not self.is_closed_form:
            return self.mass_system.poles()
        if self.closed:
            w = math.sqrt(self.K_S / M)
            return np.array([1j * w, -1j * w])
        a2, a1, a0 = characteristic_coefficients(M, self.K_AS, self.K_VS, self.K_VSR, self.W)
        return order_poles(np.roots([1.0, a2, a1, a0]))

    def _body(self) -> complex | None:
        """The body mode's pole: by the participation of x, v in the mass rig's system
        (:meth:`LinearSystem.mode`); real if overdamped; None without mass."""
        if self.mass is None:
            return None
        if self.is_closed_form and self.closed:  # undamped: the pair +- j sqrt(K_S/M) exactly
            return complex(self.poles()[0])
        return self.system("mass").mode("body")

    def _helmholtz(self) -> complex | None:
        """The pipe's air-column mode (the states ``pipe.*``), other than the body's; None without."""
        if self.is_closed_form:
            return None
        return (self.mass_system or self.stiffness_system).mode("air column (Helmholtz)", (self._body(),))

    @property
    def natural_frequency(self) -> float | None:
        """f_n of the body mode [Hz] (the pole pair x, v take most part in;
        :func:`~airspring.model.linearize.damp`); None if it is overdamped (real poles) or without
        mass."""
        return mode_frequency(self._body())

    @property
    def damping_ratio(self) -> float | None:
        """zeta of the body mode [-] (:func:`~airspring.model.linearize.damp`); None if overdamped
        or without mass."""
        return mode_damping_ratio(self._body())

    @property
    def body_pole(self) -> complex | None:
        """The body mode's pole [rad/s] (picked by participation; real if overdamped; None
        without mass)."""
        return self._body()

    @property
    def overdamped_poles(self) -> np.ndarray:
        """The body mode's real poles [rad/s] when it is overdamped, slowest first
        (:func:`~airspring.model.linearize.mode_real_poles`: the pick and the other real poles x, v
        take most part in); empty if it oscillates or without mass."""
        body = self._body()
        if body is None or mode_frequency(body) is not None:
            return np.zeros(0)
        sy = self.system("mass")
        return mode_real_poles(sy.A, sy.state_names, "body", body, sy.basis, sy.scales)

    @property
    def body_time_constant(self) -> float | None:
        """The overdamped body mode's time constant ``1 / |s|`` of its slowest real pole [s]
        (what a step settles with); None if the mode oscillates or without mass."""
        p = self.overdamped_poles
        return float(time_constants(p)[0]) if p.size else None

    def mode_notes(self) -> list:
        """The ``overdamped`` note of the body mode on the mass rig
        (:func:`~airspring.diagnostics.linear_notes.overdamped_notes`): none if it oscillates or
        without mass."""
        from ..diagnostics.linear_notes import overdamped_notes

        if self.mass is None:
            return []
        body = self._body()
        if mode_frequency(body) is not None:
            return []
        return overdamped_notes(self.name, self.system("mass"), body, mode="mass mode",
                                labels=(self.poles(), self.pole_modes()))

    @property
    def helmholtz_frequency(self) -> float | None:
        """f of the pipe's air-column (Helmholtz) mode [Hz]; None if the laws have none."""
        return mode_frequency(self._helmholtz())

    @property
    def helmholtz_damping_ratio(self) -> float | None:
        """zeta of the Helmholtz mode [-]; None if the laws have none."""
        return mode_damping_ratio(self._helmholtz())

    def pole_modes(self) -> list[str]:
        """What each of :meth:`poles` is: ``"body"``, ``"air column (Helmholtz)"``, ``"thermal"``
        or ``"pipe flow"`` (the reservoir's pressure relaxation;
        :func:`airspring.model.linearize.label_poles`)."""
        if self.is_closed_form and self.closed:
            return ["body", "body"]
        picked = {"body": self._body()}
        if not self.is_closed_form:
            picked["air column (Helmholtz)"] = self._helmholtz()
        return self.system("mass").pole_modes(picked, self.poles())

    # -- state space ------------------------------------------------------------------------
    def system(self, rig: str = "mass") -> LinearSystem:
        """The :class:`~airspring.model.linearize.LinearSystem` on ``rig``: the core's
        linearization (general model) or the closed forms' :meth:`state_space` (states named
        ``x, v, pr`` on the mass rig, ``pr`` on the stiffness rig)."""
        mass = _closed_form_rig(rig)
        if not self.is_closed_form:
            if mass:
                self._need_mass("the mass-rig state space")
                return self.mass_system
            return self.stiffness_system
        A, B, C, D = self.state_space(rig)
        names = (("x", "v") if self.closed else ("x", "v", "pr")) if mass else (() if self.closed else ("pr",))
        return LinearSystem(name=self.name, rig=rig_class(rig).name, A=A, B=B, C=C, D=D, state_names=names,
                            basis=np.eye(len(names)), scales=np.ones(len(names)),
                            input="y [m]" if mass else "z - z0 [m]",
                            output="x [m]" if mass else "-F [N]")

    def state_space(self, rig: str = "mass"):
        """State-space matrices (A, B, C, D).

        Closed forms, ``rig="mass"``: states ``[x [m], v [m/s], p_r [Pa]]`` (p_r: reservoir
        pressure perturbation; the spring's follows from air-mass conservation,
        ``p_s = sigma - (K_VS/A) z`` with ``sigma = -(V_r/V_s) p_r``), input base displacement
        y [m], output x [m]. A closed spring has states ``[x, v]``.

        ``rig="stiffness"``: state ``[p_r]``, input height change z - z0 [m], output -F [N] (so the
        transfer function is k(s) of eq. 24); no state for a closed spring.

        General model: the core's states, reduced and scaled (:meth:`system`).
        """
        if not self.is_closed_form:
            s = self.system(rig)
            return s.A, s.B, s.C, s.D
        A_s, Vs, Vr = self.area, self.volume, self.reservoir_volume
        a = self.W * self.K_VS / self.K_VSR if not self.closed else 0.0
        if _closed_form_rig(rig):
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
        # the stiffness rig (_closed_form_rig raised for any other)
        if self.closed:
            return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[self.K_S]])
        g = self.W * self.K_VS / A_s
        return (np.array([[-a]]), np.array([[-g]]), np.array([[A_s * Vr / Vs]]),
                np.array([[self.K_S]]))

    def to_lti(self, rig: str = "mass"):
        """The model as a :class:`scipy.signal.StateSpace` system (see :meth:`state_space`)."""
        if not self.is_closed_form:
            return self.system(rig).to_lti()
        from scipy import signal

        return signal.StateSpace(*self.state_space(rig))

    def outputs(self, names, rig: str = "mass") -> tuple[np.ndarray, np.ndarray]:
        """Output rows ``(C, D)`` of the core's signals ``names`` in the general model's states
        (:func:`~airspring.model.linearize.signal_rows`)."""
        if self.is_closed_form:
            raise InputError("LinearModel.outputs: the closed forms have their own states (state_space); "
                             "use LinearModel.general for the core's signals")
        return signal_rows(self.suspension, self.system(rig), names)

    # -- the result protocol (to_dict, to_csv, table, plot): OnePipeResultMixin --
    def quantities(self) -> dict:
        """Every quantity of the CLI's ``linear --json`` (SI units, f in Hz, None where undefined;
        ``time_constant`` [s]: of an overdamped mass mode, its slowest real pole's ``1/|s|``, else
        None); the general model adds its Helmholtz mode and ``model = "general"``."""
        def opt(x):
            return None if x is None or not math.isfinite(x) else float(x)

        poles = None if self.mass is None else [[float(p.real), float(p.imag)] for p in self.poles()]
        general = not self.is_closed_form
        d = {
            "pipe": self.name,
            "K_AS": self.K_AS, "K_VS": None if general else self.K_VS,
            "K_VSR": None if self.closed or general else self.K_VSR,
            "K_S": self.K_S, "K": self.K,
            "W": None if self.closed or general else self.W,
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
            "time_constant": self.body_time_constant,
        }
        if general:
            d.update(helmholtz_frequency=opt(self.helmholtz_frequency),
                     helmholtz_damping_ratio=opt(self.helmholtz_damping_ratio), model="general")
        return d

    def _need_mass(self, what: str) -> float:
        if self.mass is None:
            raise InputError(f"{what} needs a sprung mass: load.mass is not set (stiffness rig)")
        return self.mass
