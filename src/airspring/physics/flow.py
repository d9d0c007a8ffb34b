"""Pipe flow laws between the air spring and the reservoir.

A flow law gives the mass flow from the spring to the reservoir as a function of the two absolute
pressures. Laminar Hagen-Poiseuille flow (Nieto et al. 2008, eqs. 13-14; MODEL_NOTES 4) is the
paper's; other laws (turbulent, orifice, valve) implement the same :class:`FlowLaw` interface.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

__all__ = [
    "FlowLaw",
    "LaminarFlow",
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


class FlowLaw(Protocol):
    """Mass flow from the spring to the reservoir [kg/s] and its pressure derivatives."""

    def mass_flow(self, p_spring, p_reservoir):  # pragma: no cover - protocol
        ...

    def derivatives(self, p_spring, p_reservoir):  # pragma: no cover - protocol
        ...


class LaminarFlow:
    """Laminar, slow, isothermal pipe flow (eq. 13 written for the mass; MODEL_NOTES 4).

    ``mdot = gamma C_r (P_s^2 - P_r^2) / (2 R T)``  [kg/s], positive from spring to reservoir.

    Parameters
    ----------
    restriction : float
        C_r [m^3/(Pa s)].
    gamma : float
        Ratio of specific heats [-].
    RT : float
        R T [J/kg].
    """

    __slots__ = ("restriction", "coefficient")

    def __init__(self, restriction: float, gamma: float, RT: float) -> None:
        self.restriction = float(restriction)
        #: gamma C_r / (2 R T) [kg/(s Pa^2)]
        self.coefficient = gamma * self.restriction / (2.0 * RT)

    def mass_flow(self, p_spring, p_reservoir):
        """Mass flow [kg/s] from absolute pressures [Pa]."""
        return self.coefficient * (p_spring * p_spring - p_reservoir * p_reservoir)

    def derivatives(self, p_spring, p_reservoir):
        """``(d mdot/d P_s, d mdot/d P_r)`` [kg/(s Pa)]."""
        c2 = 2.0 * self.coefficient
        return c2 * p_spring, -c2 * p_reservoir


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
