"""Flow laws: the mass flow through a connection between two chambers (a pipe, an orifice).

A flow law gives the mass flow from the upstream to the downstream chamber as a function of their
absolute pressures (and of states the law owns, such as a pipe's air column), with its analytic
derivatives. Each law is one class in :data:`FLOW_LAWS`, chosen per pipe by ``law``; the paper's
laminar law (Nieto et al. 2008, eqs. 13-14; MODEL_NOTES 4) is ``"nieto2008"``. A user adds a law
with :func:`register_flow_law`. Also here: the Poiseuille restriction (eq. 14) and the pipe's
Reynolds and Mach numbers.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from ..errors import InputError
from .registry import Law, Param, Registry

__all__ = [
    "FlowLaw",
    "Nieto2008Flow",
    "FLOW_LAWS",
    "register_flow_law",
    "flow_law",
    "poiseuille_restriction",
    "reynolds_number",
    "mach_number",
    "LAMINAR_REYNOLDS_LIMIT",
    "INCOMPRESSIBLE_MACH_LIMIT",
]

#: Reynolds number above which pipe flow is no longer reliably laminar [-].
LAMINAR_REYNOLDS_LIMIT = 2300.0
#: Mach number above which the incompressible pipe-flow assumption fails [-].
INCOMPRESSIBLE_MACH_LIMIT = 0.3


def poiseuille_restriction(diameter: float, length: float, viscosity: float) -> float:
    """Restriction coefficient of a laminar pipe, eq. (14).

    ``C_r = pi D^4 / (128 mu l)``.

    Parameters
    ----------
    diameter : float
        Pipe inner diameter D [m].
    length : float
        Pipe length l [m].
    viscosity : float
        Dynamic viscosity mu [Pa s].

    Returns
    -------
    float
        C_r [m^3/(Pa s)].
    """
    return math.pi * diameter**4 / (128.0 * viscosity * length)


def reynolds_number(mass_flow, diameter: float, viscosity: float):
    """Pipe Reynolds number ``Re = 4 |mdot| / (pi D mu)`` [-] (MODEL_NOTES 4)."""
    return 4.0 * np.abs(mass_flow) / (math.pi * diameter * viscosity)


def mach_number(mass_flow, diameter: float, pressure, RT: float, gamma: float):
    """Pipe Mach number ``Ma = |mdot| / (rho A_p c)`` [-].

    The density ``rho = P/(R T)`` is taken at ``pressure`` [Pa] (the mean of the two chamber
    pressures), ``A_p = pi D^2/4`` and ``c = sqrt(gamma R T)``.
    """
    area = math.pi * diameter**2 / 4.0
    rho = pressure / RT
    return np.abs(mass_flow) / (rho * area * math.sqrt(gamma * RT))


# --- flow laws: the connection between two chambers -------------------------------------------------
class FlowLaw(Law):
    """Base class of a flow law: the mass flow through a connection between two chambers.

    A flow law is a small class whose instance attributes are its parameters, SI floats (or, when
    the model stacks a batch of designs, NumPy arrays of shape (B,); the methods must broadcast).
    The core calls :meth:`mass_flow` with the two chambers' absolute pressures, and, for a law that
    owns states (:attr:`state_names`, e.g. a pipe's air column), :meth:`state_rates`. Derivatives
    are analytic: the model's Jacobian is assembled from them.

    Subclass it, declare :attr:`parameters` (the keys a config's ``[pipe]`` table may give, with
    their units) and register it with :func:`register_flow_law`; see the README's "adding a law".
    """

    kind = "flow law"
    #: True for a law that takes the temperature of the air it carries (``T=`` of
    #: :meth:`mass_flow` and :meth:`state_rates`, which then also return d/dT).
    uses_temperature: ClassVar[bool] = False

    @classmethod
    def from_pipe(cls, pipe, gas) -> "FlowLaw":
        """The law of ``pipe`` (a :class:`~airspring.model.components.Pipe`) in ``gas``.

        The default passes the declared :attr:`parameters` from the pipe's ``parameters`` (or the
        declared defaults); a law that needs the pipe's geometry or the gas overrides it.
        """
        return cls.from_parameters(pipe.parameters)

    @classmethod
    def check_pipe(cls, pipe) -> None:
        """Raise :class:`InputError` if ``pipe`` lacks what the law needs (default: every declared
        parameter without a default is given, and no other key)."""
        cls.check_parameters(pipe.parameters, pipe.key)

    def mass_flow(self, p_up, p_down, q=()):
        """Mass flow from the upstream to the downstream chamber and its derivatives.

        Parameters
        ----------
        p_up, p_down : ndarray (B,) or float
            Absolute pressures of the two chambers [Pa] (floats for a single design).
        q : tuple
            The law's own states, one component each (an empty tuple when it has none).

        Returns
        -------
        tuple
            ``(mdot [kg/s], d mdot/d p_up [kg/(s Pa)], d mdot/d p_down [kg/(s Pa)], d mdot/d q)``;
            the last a tuple over the law's states (empty, or None, when it has none).
        """
        raise NotImplementedError

    def state_rates(self, p_up, p_down, q):
        """Rates of the law's own states: ``(dq/dt, d/dp_up, d/dp_down, d/dq)``, tuples over the
        states (``d/dq`` a tuple of tuples, row by row). Only for laws with :attr:`state_names`."""
        raise NotImplementedError

    def initial_state(self, p_up, p_down):
        """The law's own states at rest between equal pressures, (B, n_q) [SI]."""
        return np.zeros(np.shape(p_up) + (len(self.state_names),))

    def state_scales(self, p_up):
        """Typical magnitudes of the law's own states, (B, n_q), for tolerances and scaling."""
        return np.ones(np.shape(p_up) + (len(self.state_names),))


class Nieto2008Flow(FlowLaw):
    """The paper's laminar pipe flow, eq. (13) written for the mass (MODEL_NOTES 4).

    ``mdot = gamma C_r (P_up^2 - P_down^2) / (2 R T)`` [kg/s], with ``C_r`` [m^3/(Pa s)] from the
    pipe's ``restriction`` or from its diameter and length by eq. (14),
    ``C_r = pi D^4 / (128 mu l)``. Source: Nieto et al. (2008), eqs. 13-14. Valid for laminar
    (Re < 2300), slow (Ma < 0.3) flow; the factor gamma is the paper's (MODEL_NOTES 11).

    Parameters
    ----------
    coefficient : float
        ``c = gamma C_r / (2 R T)`` [kg/(s Pa^2)] at the gas temperature.
    temperature : float
        The gas temperature T [K] of ``coefficient``; with ``T=`` given the density scales as
        ``1 / T`` (C_r kept).
    """

    uses_temperature = True

    def __init__(self, coefficient: float, temperature: float = math.nan) -> None:
        self.coefficient = coefficient
        self.temperature = temperature

    @classmethod
    def from_pipe(cls, pipe, gas) -> "Nieto2008Flow":
        return cls(gas.gamma * pipe.restriction_coefficient(gas) / (2.0 * gas.RT), gas.temperature)

    @classmethod
    def check_pipe(cls, pipe) -> None:
        super().check_pipe(pipe)
        if pipe.restriction is None and (pipe.diameter is None or pipe.length is None):
            raise InputError(f"{pipe.key}: needs diameter and length, or restriction "
                             f"(got diameter = {pipe.diameter}, length = {pipe.length})")

    def mass_flow(self, p_up, p_down, q=(), T=None):
        c = self.coefficient if T is None else self.coefficient * self.temperature / T
        out = c * (p_up * p_up - p_down * p_down), 2.0 * c * p_up, -2.0 * c * p_down, ()
        return out if T is None else out + (-out[0] / T,)


#: The registry of flow laws; configs name them with ``[pipe] law = "..."``.
FLOW_LAWS: Registry = Registry("flow law", "airspring.flow_laws", FlowLaw)
FLOW_LAWS.register("nieto2008", Nieto2008Flow)
#: The law of a pipe that names none.
DEFAULT_FLOW_LAW = "nieto2008"


def register_flow_law(name: str, cls: type | None = None, *, replace: bool = False):
    """Register a flow law class under ``name`` (a decorator when ``cls`` is omitted).

    Examples
    --------
    >>> @register_flow_law("leak")                                          # doctest: +SKIP
    ... class Leak(FlowLaw):
    ...     parameters = {"conductance": Param("kg/(s*Pa)")}
    ...     def __init__(self, conductance): self.conductance = conductance
    ...     def mass_flow(self, p_up, p_down, q=()):
    ...         g = self.conductance
    ...         return g * (p_up - p_down), g + 0 * p_up, -g + 0 * p_up, None
    """
    return FLOW_LAWS.register(name, cls, replace=replace)


def flow_law(name: str | type | None) -> type:
    """The flow-law class registered as ``name`` (None: the default law)."""
    return FLOW_LAWS.get(DEFAULT_FLOW_LAW if name is None else name)
