"""Flow laws: the mass flow through a connection between two chambers (a pipe, an orifice).

A flow law gives the mass flow from the upstream to the downstream chamber as a function of their
absolute pressures (and of states the law owns, such as a pipe's air column), with its analytic
derivatives. Each law is one class in :data:`FLOW_LAWS`, chosen per pipe by ``law``; the paper's
laminar law (Nieto et al. 2008, eqs. 13-14; docs/theory.md section 4) is ``"nieto2008"``. A user adds a law
with :func:`register_flow_law`. Also here: the textbook isothermal Hagen-Poiseuille law
``"laminar"``, the Poiseuille restriction (eq. 14), the pipe's Reynolds and Mach numbers, and the
air column's inertance (:class:`InertanceMixin`) shared by ``"laminar"`` and ``"pipe"``
(:mod:`.pipe_flow`, compressible pipe flow in every regime).

The contract (:mod:`.flow_law`, re-exported here) is one record for every law: ``mass_flow(p_up, p_down, q, T)`` returns a
:class:`FlowEval` ``(mdot, d_up, d_down, d_q, d_T)`` and ``state_rates`` a :class:`StateEval`;
the model core reads nothing else (a plug-in returning the old 4- or 5-tuple is adapted, with a
:class:`DeprecationWarning`). A pipe's geometry (``diameter``, ``length``, ``restriction``:
:data:`DIAMETER`, :data:`LENGTH`, :data:`RESTRICTION`) is a key of the laws that use it, and each
law declares its regime and advice (:attr:`FlowLaw.assumptions`, :meth:`FlowLaw.advice`, ...),
which the diagnostics (:mod:`airspring.diagnostics.validity`) and the design read instead of its name.

Temperature: every built-in law takes ``T`` [K], the temperature of the air it carries (contract
of issue 9); with ``T = None`` it uses the gas temperature it was built with. When a law's
``C_r`` comes from the pipe's diameter and length and the gas's viscosity was not given
explicitly, the viscosity follows Sutherland's law at ``T``; a given ``restriction`` or viscosity
is held fixed.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from ..errors import InputError
from .gas import SUTHERLAND_S, sutherland_viscosity
from .registry import Compiled, Param, Registry

__all__ = [  # the built-in laws and their registry (the contract, re-exported below, is flow_law's)
    "Nieto2008Flow",
    "LaminarFlow",
    "LaminarInertanceFlow",
    "InertanceMixin",
    "PipeFlow",
    "PipeInertanceFlow",
    "default_flow_law",
    "viscosity_at",
    "FLOW_LAWS",
    "register_flow_law",
    "flow_law",
]

from .flow_law import (  # noqa: F401  (the contract, re-exported: flow.FlowLaw and the rest stay importable here)
    DIAMETER, GEOMETRY, INCOMPRESSIBLE_MACH_LIMIT, LAMINAR_REYNOLDS_LIMIT, LENGTH, RESTRICTION, FlowEval, FlowLaw,
    StateEval, mach_number, poiseuille_restriction, reynolds_number,
)


def viscosity_at(viscosity, follows, T):
    """The viscosity at ``T`` [K] and its derivative: Sutherland's law where ``follows`` is 1 (the
    gas's viscosity was not given), else the fixed ``viscosity`` [Pa s]. Returns ``(mu, dmu/dT)``."""
    mu_s = sutherland_viscosity(T)
    mu = viscosity + follows * (mu_s - viscosity)
    return mu, follows * mu_s * (1.5 / T - 1.0 / (T + SUTHERLAND_S))


def _follows_sutherland(pipe, gas) -> float:
    """1.0 if the pipe's resistance comes from its geometry and the gas viscosity from Sutherland's
    law (so both change with the air's temperature), else 0.0."""
    return 1.0 if pipe.restriction is None and gas.viscosity is None else 0.0


def _check_restriction_or_geometry(pipe) -> None:
    if pipe.restriction is not None and pipe.length is not None:
        raise InputError(f"{pipe.key}: give restriction, or diameter and length, not both "
                         f"(restriction = {pipe.restriction:.6g} m^3/(Pa*s), length = {pipe.length:.6g} m)")
    if pipe.restriction is None and (pipe.diameter is None or pipe.length is None):
        raise InputError(f"{pipe.key}: needs diameter and length, or restriction "
                         f"(got diameter = {pipe.diameter}, length = {pipe.length})")


def _laminar_advice(kind: str, value: float, gamma: float = 1.4) -> str:
    """The advice of a laminar law (``nieto2008``, ``laminar``) when a run is turbulent or fast."""
    if kind == "reynolds":
        return 'turbulent; use law = "pipe"'
    if value >= 1.0 / math.sqrt(gamma):
        return f'the pipe chokes (Ma >= 1/sqrt(gamma) = {1.0 / math.sqrt(gamma):.3f}, isothermal); use law = "pipe"'
    return 'compressible; use law = "pipe"'


class _PoiseuilleCoefficient:
    """``c(T) = c0 (T0 / T) (mu(T0) / mu(T))`` [kg/(s Pa^2)]: the coefficient of eq. (13)-type laws,
    ``mdot = c (P_up^2 - P_down^2)``, at the air's temperature (``1/(R T)`` of the density, and
    the viscosity of eq. 14 when the pipe is given by its geometry). Shared by ``nieto2008`` and
    ``laminar`` (their :meth:`mass_flow`, their advice beyond the laminar regime)."""

    @classmethod
    def advice(cls, kind: str, value: float, gamma: float = 1.4) -> str:
        return _laminar_advice(kind, value, gamma)

    def mass_flow(self, p_up, p_down, q=(), T=None) -> FlowEval:
        """``mdot = c(T) (P_up^2 - P_down^2)`` and its derivatives (:class:`FlowEval`)."""
        c, c_T = self._coefficient(T)
        dp2 = p_up * p_up - p_down * p_down
        return FlowEval(c * dp2, 2.0 * c * p_up, -2.0 * c * p_down, (), None if T is None else c_T * dp2)

    def _coefficient(self, T):
        c0 = self.coefficient
        if T is None:
            return c0, None
        mu, mu_T = viscosity_at(self.viscosity, self.follows, T)
        c = c0 * (self.temperature / T) * (self.viscosity / mu)
        return c, -c * (1.0 / T + mu_T / mu)


class Nieto2008Flow(_PoiseuilleCoefficient, FlowLaw):
    """The paper's laminar pipe flow, eq. (13) written for the mass (docs/theory.md section 4).

    ``mdot = gamma C_r (P_up^2 - P_down^2) / (2 R T)`` [kg/s], with ``C_r`` [m^3/(Pa s)] from the
    pipe's ``restriction`` or from its diameter and length by eq. (14),
    ``C_r = pi D^4 / (128 mu l)``. Source: Nieto et al. (2008), eqs. 13-14. Valid for laminar
    (Re < 2300), slow (Ma < 0.3) flow; the factor gamma is the paper's (docs/theory.md section 11). With
    ``T`` given, ``1/T`` and (pipe by geometry, Sutherland gas) ``mu(T)`` follow the air's
    temperature; ``T = None`` is eq. 13 exactly as before.

    Parameters
    ----------
    coefficient : float
        ``c = gamma C_r / (2 R T)`` [kg/(s Pa^2)] at the gas temperature.
    temperature : float
        The gas temperature T0 the coefficient was built at [K].
    viscosity : float
        The gas viscosity at T0 [Pa s].
    follows : float
        1.0 if C_r follows Sutherland's viscosity at ``T`` (geometry given, viscosity not), else 0.0.
    """

    parameters = {"diameter": DIAMETER, "length": LENGTH, "restriction": RESTRICTION}
    uses_temperature = True
    takes_restriction = True
    amplitude_dependent = False  # laminar: C_r does not depend on the flow
    paper_law = True

    def __init__(self, coefficient: float, temperature: float = 293.15, viscosity: float = 1.81e-5,
                 follows: float = 0.0) -> None:
        self.coefficient = coefficient
        self.temperature = temperature
        self.viscosity = viscosity
        self.follows = follows

    @classmethod
    def from_pipe(cls, pipe, gas) -> "Nieto2008Flow":
        return cls(gas.gamma * pipe.restriction_coefficient(gas) / (2.0 * gas.RT), gas.temperature, gas.mu,
                   _follows_sutherland(pipe, gas))

    @classmethod
    def check_pipe(cls, pipe) -> None:
        super().check_pipe(pipe)
        _check_restriction_or_geometry(pipe)

    def compiled(self):
        from . import kernels as k

        return Compiled({"mass_flow": k.poiseuille_mass_flow, "state_rates": k.no_state_rates},
                        self._floats("coefficient", "temperature", "viscosity", "follows"))


# --- the air column's inertance --------------------------------------------------------------------
class InertanceMixin:
    """The air column's momentum as the state ``mdot`` [kg/s] (plug flow).

    ``(l / A_p) d(mdot)/dt = P_up - P_down - loss(mdot)`` (docs/theory.md section 11), with the inductance
    ``l / A_p`` [1/m] and the pressure loss of the steady law it is mixed into (its
    :meth:`_drive`: ``P_up - P_down - loss``), so that the steady state is that law exactly. The
    connection's mass flow is the state. Mixed in before the steady law's class.
    """

    state_names = ("mdot",)

    @classmethod
    def steady_class(cls) -> type:
        """The law without inertance."""
        return next(c for c in cls.__mro__[1:] if issubclass(c, FlowLaw) and not issubclass(c, InertanceMixin))

    def steady_flow(self, p_up, p_down, T=None) -> FlowEval:
        """The steady law's :meth:`mass_flow` (no state): the next class in the MRO."""
        return super().mass_flow(p_up, p_down, (), T)

    def mass_flow(self, p_up, p_down, q=(), T=None) -> FlowEval:
        m = q[0]
        zero = 0.0 * m
        return FlowEval(m, zero, zero, (1.0 + zero,), None if T is None else zero)

    def state_rates(self, p_up, p_down, q, T=None) -> StateEval:
        d, d_m, d_up, d_dn, d_T = self._drive(q[0], p_up, p_down, T)
        k = 1.0 / self.inductance
        return StateEval((k * d,), (k * d_up,), (k * d_dn,), ((k * d_m,),), None if T is None else (k * d_T,))

    def initial_state(self, p_up, p_down):
        return np.zeros(np.shape(p_up) + (1,))

    def state_scales(self, p_up):
        """The steady flow at a 1 % pressure difference, (B, 1) [kg/s]."""
        p = np.asarray(p_up, float)
        return np.abs(np.asarray(self.steady_flow(p, 0.99 * p)[0], float)).reshape(np.shape(p) + (1,))


def _inductance(pipe) -> float:
    """``l / A_p`` [1/m] of the pipe's air column."""
    return pipe.length / (math.pi * pipe.diameter**2 / 4.0)


def _check_inertance(cls, pipe) -> bool:
    """The pipe's ``inertance`` flag (0 or 1), checked; with it on, diameter and length are needed."""
    given = dict(pipe.parameters).get("inertance", cls.parameters["inertance"].default)
    if given not in (0.0, 1.0):
        raise InputError(f"{pipe.key}.inertance = {given!r}: must be true or false")
    if given and (pipe.diameter is None or pipe.length is None):
        raise InputError(f"{pipe.key}.inertance = true: the air column needs {pipe.key}.diameter and "
                         f"{pipe.key}.length (got diameter = {pipe.diameter}, length = {pipe.length}); "
                         "or set inertance = false")
    return bool(given)


#: The ``inertance`` key of the laws that have it.
INERTANCE = Param("bool", 0.0, "the air column's momentum as a state (plug flow)")


class LaminarFlow(_PoiseuilleCoefficient, FlowLaw):
    """Textbook isothermal compressible Hagen-Poiseuille flow (White, Viscous Fluid Flow, 3rd ed.,
    sec. 3-3; docs/theory.md section 11).

    ``mdot = C_r (P_up^2 - P_down^2) / (2 R T)`` [kg/s]: laminar friction at the local density,
    integrated along an isothermal pipe; ``C_r`` [m^3/(Pa s)] from ``restriction`` or from
    diameter and length by eq. (14), ``C_r = pi D^4 / (128 mu l)``. Eq. (13) without the paper's
    factor gamma. Valid for Re < 2300 and Ma < 0.3 (use ``law = "pipe"`` beyond). With
    ``inertance = true`` (needs diameter and length) the air column's momentum is a state
    (:class:`LaminarInertanceFlow`).

    Parameters
    ----------
    coefficient : float
        ``c = C_r / (2 R T)`` [kg/(s Pa^2)] at the gas temperature.
    temperature, viscosity, follows
        As :class:`Nieto2008Flow`.
    inertance : float
        0.0 (this class) or 1.0 (:class:`LaminarInertanceFlow`).
    inductance : float
        ``l / A_p`` [1/m] (NaN if the pipe has no diameter and length).
    """

    parameters = {"diameter": DIAMETER, "length": LENGTH, "restriction": RESTRICTION, "inertance": INERTANCE}
    uses_temperature = True
    amplitude_dependent = False  # laminar (the inertance is linear too)
    takes_restriction = True

    def __init__(self, coefficient: float, temperature: float = 293.15, viscosity: float = 1.81e-5,
                 follows: float = 0.0, inertance: float = 0.0, inductance: float = math.nan) -> None:
        self.coefficient, self.temperature, self.viscosity, self.follows = coefficient, temperature, viscosity, follows
        self.inertance, self.inductance = inertance, inductance

    @classmethod
    def law_class(cls, pipe) -> type:
        return _with_inertance(cls, _check_inertance(cls, pipe))

    @classmethod
    def from_pipe(cls, pipe, gas) -> "LaminarFlow":
        geometry = pipe.diameter is not None and pipe.length is not None
        return cls(pipe.restriction_coefficient(gas) / (2.0 * gas.RT), gas.temperature, gas.mu,
                   _follows_sutherland(pipe, gas), float(bool(cls.state_names)),
                   _inductance(pipe) if geometry else math.nan)

    @classmethod
    def check_pipe(cls, pipe) -> None:
        super().check_pipe(pipe)
        _check_restriction_or_geometry(pipe)
        _check_inertance(cls, pipe)

    def compiled(self):
        from . import kernels as k

        par = self._floats("coefficient", "temperature", "viscosity", "follows", "inductance")
        if self.state_names:
            return Compiled({"mass_flow": k.laminar_inertance_mass_flow,
                             "state_rates": k.laminar_inertance_state_rates}, par)
        return Compiled({"mass_flow": k.poiseuille_mass_flow, "state_rates": k.no_state_rates}, par)

    def _drive(self, m, p_up, p_down, T):
        """``P_up - P_down - m / (c (P_up + P_down))`` [Pa] (the laminar loss at the mean
        density) and its derivatives in m, p_up, p_down, T."""
        c, c_T = self._coefficient(T)
        s = p_up + p_down
        loss = m / (c * s)
        d_p = loss / s
        d_T = None if T is None else loss * c_T / c
        return p_up - p_down - loss, -1.0 / (c * s), 1.0 + d_p, -1.0 + d_p, d_T


class LaminarInertanceFlow(InertanceMixin, LaminarFlow):
    """``laminar`` with ``inertance = true``: ``(l/A_p) d(mdot)/dt = P_up - P_down -
    2 R T mdot / (C_r (P_up + P_down))``, whose steady state is :class:`LaminarFlow`."""


class PipeFlow(FlowLaw):
    """Compressible flow in a pipe in every regime (:mod:`.pipe_flow`; docs/theory.md section 11).

    The isothermal compressible pipe relation with friction, minor losses and acceleration
    (Shapiro 1953, ch. 6), ``P_up^2 - P_down^2 = R T G^2 (f L/D + K + 2 ln(P_up/P_down))``,
    ``G = mdot / A_p``, with Churchill's (1977) all-regime Darcy friction factor f (64/Re laminar,
    smooth through transition to Colebrook) and the sum of minor-loss coefficients K; choked
    (isothermal choking, ``P_down* = G sqrt(R T)``) the flow stays at the choked rate. Implicit in
    mdot: solved by safeguarded Newton, derivatives by the implicit function theorem. Equal to
    ``laminar`` at low Reynolds number. With ``inertance = true`` (the default) the air column's
    momentum is a state (:class:`PipeInertanceFlow`).

    Parameters
    ----------
    diameter, length : float
        D, L [m].
    roughness : float
        Wall roughness eps [m] (config default 1.5 um, drawn tubing).
    minor_loss : float
        Sum of loss coefficients K [-] (config default 1.5: entrance 0.5 + exit 1).
    gas_constant, temperature, viscosity : float
        R [J/(kg K)], T0 [K], mu(T0) [Pa s] of the gas.
    follows : float
        1.0 if the viscosity follows Sutherland's law at ``T`` (not given explicitly), else 0.0.
    inertance : float
        0.0 (this class) or 1.0 (:class:`PipeInertanceFlow`).
    inductance : float
        ``L / A_p`` [1/m].
    choke_bound : float
        :func:`~.pipe_flow.choke_ratio_bound` of K [-].
    """

    amplitude_dependent = True  # turbulent friction, minor losses, choking
    assumptions: ClassVar[dict] = {}  # every Reynolds number, compressible, choking: no regime note

    parameters = {
        "diameter": DIAMETER,
        "length": LENGTH,
        "roughness": Param("length", 1.5e-6, "wall roughness eps"),
        "minor_loss": Param("dimensionless", 1.5, "sum of minor-loss coefficients (entrance + exit)"),
        "inertance": Param("bool", 1.0, INERTANCE.doc),
    }
    uses_temperature = True

    def __init__(self, diameter, length, roughness=1.5e-6, minor_loss=1.5, gas_constant=287.05,
                 temperature=293.15, viscosity=1.81e-5, follows=0.0, inertance=0.0, inductance=math.nan,
                 choke_bound=None) -> None:
        from .pipe_flow import choke_ratio_bound

        self.diameter, self.length, self.roughness, self.minor_loss = diameter, length, roughness, minor_loss
        self.gas_constant, self.temperature, self.viscosity, self.follows = gas_constant, temperature, viscosity, follows
        self.inertance = inertance
        self.inductance = length / (math.pi * diameter**2 / 4.0) if inductance is None or np.all(np.isnan(inductance)) \
            else inductance
        self.choke_bound = float(choke_ratio_bound(minor_loss)) if choke_bound is None else choke_bound

    @classmethod
    def law_class(cls, pipe) -> type:
        return _with_inertance(cls, _check_inertance(cls, pipe))

    @classmethod
    def from_pipe(cls, pipe, gas) -> "PipeFlow":
        p = {k: dict(pipe.parameters).get(k, v.default) for k, v in cls.parameters.items()}
        return cls(pipe.diameter, pipe.length, p["roughness"], p["minor_loss"], gas.gas_constant, gas.temperature,
                   gas.mu, 1.0 if gas.viscosity is None else 0.0, float(bool(cls.state_names)), _inductance(pipe))

    @classmethod
    def check_pipe(cls, pipe) -> None:
        if pipe.diameter is None or pipe.length is None or pipe.restriction is not None:
            raise InputError(f"{pipe.key}: flow law 'pipe' needs diameter and length, or restriction with "
                             f"law = \"laminar\" (got diameter = {pipe.diameter}, length = {pipe.length}, "
                             f"restriction = {pipe.restriction})")
        super().check_pipe(pipe)
        p = dict(pipe.parameters)
        eps, K = p.get("roughness", 1.5e-6), p.get("minor_loss", 1.5)
        if not 0.0 <= eps < pipe.diameter / 2:
            raise InputError(f"{pipe.key}.roughness = {eps:.6g} m: must be >= 0 and below the radius "
                             f"({pipe.diameter / 2:.6g} m)")
        if not 0.0 <= K <= 1e3:
            raise InputError(f"{pipe.key}.minor_loss = {K!r}: must be between 0 and 1000")
        _check_inertance(cls, pipe)

    def _scales(self, T):
        """``(mu, mu_T, c, c_T, k)``: viscosity, pressure scale ``c = mu sqrt(R T) / D`` [Pa] and
        ``k = pi D mu / 4`` (mdot per unit Reynolds number) at ``T`` (None: the gas's)."""
        if T is None:
            mu, mu_T, TT = self.viscosity, None, self.temperature
        else:
            mu, mu_T = viscosity_at(self.viscosity, self.follows, T)
            TT = T
        c = mu * np.sqrt(self.gas_constant * TT) / self.diameter
        c_T = None if T is None else c * (mu_T / mu + 0.5 / T)
        return mu, mu_T, c, c_T, math.pi * self.diameter * mu / 4.0

    def _geometry(self):
        return self.length / self.diameter, self.minor_loss, self.roughness / self.diameter, self.choke_bound

    def mass_flow(self, p_up, p_down, q=(), T=None):
        from .pipe_flow import steady_reynolds

        mu, mu_T, c, c_T, k = self._scales(T)
        rho, r_up, r_dn, r_c = steady_reynolds(p_up, p_down, c, *self._geometry())
        d_T = None if T is None else _scalar(math.pi * self.diameter / 4.0 * (mu_T * rho + mu * r_c * c_T))
        return FlowEval(_scalar(k * rho), _scalar(k * r_up), _scalar(k * r_dn), (), d_T)

    def compiled(self):
        from . import kernels as k

        par = self._floats("diameter", "length", "roughness", "minor_loss", "gas_constant", "temperature",
                           "viscosity", "follows", "inductance", "choke_bound")
        if self.state_names:
            return Compiled({"mass_flow": k.pipe_inertance_mass_flow, "state_rates": k.pipe_inertance_state_rates},
                            par)
        return Compiled({"mass_flow": k.pipe_mass_flow, "state_rates": k.no_state_rates}, par)

    def _drive(self, m, p_up, p_down, T):
        from .pipe_flow import drive

        mu, mu_T, c, c_T, k = self._scales(T)
        rho = m / k
        d, d_rho, d_up, d_dn, d_c = drive(rho, p_up, p_down, c, *self._geometry())
        d_T = None if T is None else _scalar(d_rho * (-rho * mu_T / mu) + d_c * c_T)
        return _scalar(d), _scalar(d_rho / k), _scalar(d_up), _scalar(d_dn), d_T


class PipeInertanceFlow(InertanceMixin, PipeFlow):
    """``pipe`` with ``inertance = true``: ``(L/A_p) d(mdot)/dt = P_up - P_down - loss(mdot)``,
    the loss that of :class:`PipeFlow` (friction, minor losses, acceleration, choke), so that the
    steady state is :class:`PipeFlow`."""


LaminarFlow._inertance_class = LaminarInertanceFlow
PipeFlow._inertance_class = PipeInertanceFlow


def _with_inertance(cls, inertance: bool) -> type:
    """``cls`` (or its steady class) with or without the air column's state: the steady law, or its
    inertance variant (the built-in one declared beside it, :attr:`_inertance_class`; for a plug-in
    subclass one made once, ``InertanceMixin`` mixed before it), so a subclass keeps its own class."""
    steady = cls.steady_class() if issubclass(cls, InertanceMixin) else cls
    if not inertance:
        return steady
    variant = steady.__dict__.get("_inertance_class")
    if variant is None:
        variant = type(f"{steady.__name__}Inertance", (InertanceMixin, steady),
                       {"__module__": steady.__module__, "__qualname__": f"{steady.__qualname__}Inertance",
                        "__doc__": f"{steady.__qualname__} with inertance = true (the air column's state)."})
        steady._inertance_class = variant
    return variant


def _scalar(x):
    """A 0-d result as a NumPy float (the one-design path passes floats)."""
    return x[()] if isinstance(x, np.ndarray) and x.ndim == 0 else x


#: The registry of flow laws; configs name them with ``[pipe] law = "..."``.
FLOW_LAWS: Registry = Registry("flow law", "airspring.flow_laws", FlowLaw)
FLOW_LAWS.register("nieto2008", Nieto2008Flow)
FLOW_LAWS.register("laminar", LaminarFlow)
FLOW_LAWS.register("pipe", PipeFlow)
#: The law of a pipe that names none and is given by its diameter and length (``"laminar"`` if
#: given by its restriction: :func:`default_flow_law`).
DEFAULT_FLOW_LAW = "pipe"


def default_flow_law(restriction_given: bool) -> str:
    """The law of a pipe that names none: ``"laminar"`` for a pipe given by its ``restriction``,
    ``"pipe"`` for one given by its diameter and length."""
    return "laminar" if restriction_given else DEFAULT_FLOW_LAW


def register_flow_law(name: str, cls: type | None = None, *, replace: bool = False):
    """Register a flow law class under ``name`` (a decorator when ``cls`` is omitted).

    Examples
    --------
    >>> @register_flow_law("leak")                                          # doctest: +SKIP
    ... class Leak(FlowLaw):
    ...     parameters = {"conductance": Param("kg/(s*Pa)")}
    ...     def __init__(self, conductance): self.conductance = conductance
    ...     def mass_flow(self, p_up, p_down, q=(), T=None):
    ...         g = self.conductance
    ...         return FlowEval(g * (p_up - p_down), g + 0 * p_up, -g + 0 * p_up, (), None)
    """
    return FLOW_LAWS.register(name, cls, replace=replace)


def flow_law(name: str | type | None) -> type:
    """The flow-law class registered as ``name`` (None: the default law of a pipe given by its
    diameter and length, ``"pipe"``)."""
    return FLOW_LAWS.get(DEFAULT_FLOW_LAW if name is None else name)
