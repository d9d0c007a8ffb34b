"""The gas in the suspension: an ideal gas, its viscosity and the name of its chamber law.

Sources: Nieto et al. (2008) section 2 (isothermal ideal gas, eq. 10); docs/theory.md sections 4-5
(Sutherland viscosity, polytropic generalization).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from .. import checks
from .registry import key

__all__ = ["Gas", "sutherland_viscosity"]

#: Sutherland constants for air: mu = C1 T^1.5 / (T + S) [Pa s].
SUTHERLAND_C1 = 1.458e-6  # [Pa s K^-0.5]
SUTHERLAND_S = 110.4  # [K]


def sutherland_viscosity(temperature):
    """Dynamic viscosity of air by Sutherland's law.

    ``mu = 1.458e-6 T^1.5 / (T + 110.4)`` (White, Viscous Fluid Flow; docs/theory.md section 4).

    Parameters
    ----------
    temperature : float or array_like
        Absolute temperature T [K].

    Returns
    -------
    float or ndarray
        Dynamic viscosity mu [Pa s]; 1.81e-5 Pa s at 293.15 K.
    """
    return SUTHERLAND_C1 * temperature**1.5 / (temperature + SUTHERLAND_S)


@dataclass(frozen=True)
class Gas:
    """Ideal gas filling the spring, pipe and reservoir.

    Parameters
    ----------
    temperature : float
        Gas temperature T [K] (isothermal model: constant).
    gamma : float
        Ratio of specific heats [-]; enters the pipe flow law (eq. 13).
    polytropic_index : float
        Polytropic index n of the chamber law [-], 1 (isothermal, the paper) <= n <= gamma
        (adiabatic).
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    viscosity : float or None
        Dynamic viscosity mu [Pa s]; None for Sutherland's law at ``temperature``.
    atmospheric_pressure : float
        Ambient absolute pressure p_atm [Pa]; gauge pressures are relative to it.
    thermal : str or None
        The chamber law by its registry name (:mod:`airspring.physics.chambers`): ``"isothermal"``
        (the paper), ``"polytropic"`` or a registered law; None: ``"polytropic"`` where
        ``polytropic_index`` is not 1, else ``"isothermal"``.
    parameters : tuple of (str, float)
        Parameters of a registered chamber law beyond the gas's own, by name [SI].
    """

    SECTION: ClassVar[str] = "gas"

    temperature: float = key("temperature", 293.15, "the gas temperature T", parameter=True)
    gamma: float = key("dimensionless", 1.4, "the ratio of specific heats")
    polytropic_index: float = key("dimensionless", 1.0, "the chamber law's polytropic index n, 1 to gamma",
                                  log=False, parameter=True)
    gas_constant: float = key("gas_constant", 287.05, "the specific gas constant R")
    viscosity: float | None = key("viscosity", None, "the dynamic viscosity (default: Sutherland's law)")
    atmospheric_pressure: float = key("pressure", 101325.0, "the ambient absolute pressure",
                                      limit="atmospheric_pressure")
    thermal: str | None = key("name", None, "the chamber law (a registered name)")
    parameters: tuple = ()
    _mu: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        checks.within("gas.temperature", self.temperature, "temperature")
        checks.in_range("gas.gamma", self.gamma, "dimensionless", 1.0, 2.0, lo_open=True)
        checks.in_range("gas.polytropic_index", self.polytropic_index, "dimensionless", 1.0, self.gamma)
        checks.within("gas.gas_constant", self.gas_constant, "gas_constant")
        checks.within("gas.atmospheric_pressure", self.atmospheric_pressure, "atmospheric_pressure")
        if self.viscosity is not None:
            checks.within("gas.viscosity", self.viscosity, "viscosity")
            mu = float(self.viscosity)
        else:
            mu = float(sutherland_viscosity(self.temperature))
        object.__setattr__(self, "_mu", mu)
        from .chambers import chamber_law, default_chamber_law

        if self.thermal is None:
            object.__setattr__(self, "thermal", default_chamber_law(self.polytropic_index))
        object.__setattr__(self, "parameters", tuple(sorted((str(k), float(v)) for k, v in dict(self.parameters).items())))
        chamber_law(self.thermal).check_gas(self)

    @property
    def mu(self) -> float:
        """Dynamic viscosity [Pa s] (given, or Sutherland's law)."""
        return self._mu

    @property
    def RT(self) -> float:
        """Product R T [J/kg] = [m^2/s^2]."""
        return self.gas_constant * self.temperature

    @property
    def speed_of_sound(self) -> float:
        """Speed of sound ``sqrt(gamma R T)`` [m/s]."""
        return math.sqrt(self.gamma * self.RT)

    def density(self, pressure):
        """Density ``rho = P / (R T)`` [kg/m^3] at absolute pressure ``pressure`` [Pa]."""
        return pressure / self.RT
