"""Chamber laws: a chamber's pressure from its states (air mass, and what the law owns).

A chamber (the spring's bellows, the reservoir) holds air of mass ``m`` in a volume ``V``; its
chamber law gives the absolute pressure and its derivatives. The paper's chamber is isothermal
(Nieto et al. 2008, eq. 10): ``P = m R T / V``. The polytropic law generalizes it (MODEL_NOTES 5,
with the deviation the README explains): ``P = P0 (rho / rho0)^n``, ``rho = m / V``. Each law is
one class in :data:`CHAMBER_LAWS`, chosen by ``[gas] thermal``; a user registers their own with
:func:`register_chamber_law`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .registry import Law, Registry

__all__ = ["ChamberLaw", "Isothermal", "Polytropic", "CHAMBER_LAWS", "register_chamber_law", "chamber_law",
           "default_chamber_law"]


class ChamberLaw(Law):
    """Base class of a chamber law.

    Instance attributes are the law's parameters (SI floats, or arrays of shape (B,) in a batch).
    :meth:`pressure` gives ``P(m, V)`` and its partial derivatives; :meth:`mass` inverts it. Its
    :attr:`parameters` are keys of the config's ``[gas]`` table beyond the gas's own.
    """

    kind = "chamber law"

    @classmethod
    def from_gas(cls, gas, static_pressure: float) -> "ChamberLaw":
        """The law of a chamber of ``gas`` whose static absolute pressure is ``static_pressure``
        [Pa]. The default passes the declared :attr:`parameters` from ``gas.parameters``."""
        return cls.from_parameters(gas.parameters)

    @classmethod
    def check_gas(cls, gas) -> None:
        """Raise :class:`InputError` if ``gas`` gives keys the law does not know or lacks one."""
        cls.check_parameters(gas.parameters, "gas")

    def pressure(self, m, V, q=()):
        """Absolute pressure and its derivatives.

        Parameters
        ----------
        m : ndarray (B,) or float
            Air mass [kg].
        V : ndarray (B,) or float
            Volume [m^3].
        q : tuple
            The law's own states, one component each (empty when it has none).

        Returns
        -------
        tuple
            ``(P [Pa], dP/dm [Pa/kg], dP/dV [Pa/m^3], dP/dq)``, the last a tuple over the law's
            states (empty, or None).
        """
        raise NotImplementedError

    def mass(self, P, V):
        """The air mass [kg] at absolute pressure ``P`` [Pa] in volume ``V`` [m^3]."""
        raise NotImplementedError

    def initial_state(self, P, V):
        """The law's own states at rest, (B, n_q)."""
        return np.zeros(np.shape(P) + (len(self.state_names),))

    def state_scales(self, P, V):
        """Typical magnitudes of the law's own states, (B, n_q)."""
        return np.ones(np.shape(P) + (len(self.state_names),))


class Isothermal(ChamberLaw):
    """Isothermal ideal gas, ``P = m R T / V`` (Nieto et al. 2008, eq. 10; MODEL_NOTES 5).

    Parameters
    ----------
    RT : float
        R T [J/kg].
    """

    def __init__(self, RT: float) -> None:
        self.RT = RT

    @classmethod
    def from_gas(cls, gas, static_pressure):
        return cls(gas.RT)

    def pressure(self, m, V, q=()):
        P = m * self.RT / V
        return P, self.RT / V, -P / V, ()

    def mass(self, P, V):
        return P * V / self.RT


class Polytropic(ChamberLaw):
    """A chamber polytropic in density about its static state: ``P = P0 (rho / rho0)^n``.

    ``rho = m / V``, ``rho0 = P0 / (R T)`` (:attr:`Gas.polytropic_index` n, 1 <= n <= gamma).
    Its time derivative ``dP/dt = n P (mdot_in / m - (dV/dt) / V)`` equals MODEL_NOTES 5's chamber
    law ``n (R T mdot_in - P dV/dt) / V`` at the static state, so both linearize to the same
    K_VS, K_VSR and W; unlike that law it is a function of the state, so air is conserved exactly
    and periodic steady states exist for every n (README, "where it departs").

    Parameters
    ----------
    p_ref : float
        Static absolute pressure P0 [Pa].
    RT : float
        R T [J/kg].
    n : float
        Polytropic index [-].
    """

    def __init__(self, p_ref: float, RT: float, n: float) -> None:
        self.p_ref, self.RT, self.n = p_ref, RT, n

    @classmethod
    def from_gas(cls, gas, static_pressure):
        return cls(static_pressure, gas.RT, gas.polytropic_index)

    def pressure(self, m, V, q=()):
        n = self.n
        P = self.p_ref * (m * self.RT / (self.p_ref * V)) ** n
        return P, n * P / m, -n * P / V, ()

    def mass(self, P, V):
        return self.p_ref * V / self.RT * (P / self.p_ref) ** (1.0 / self.n)


#: The registry of chamber laws; configs name them with ``[gas] thermal = "..."``.
CHAMBER_LAWS: Registry = Registry("chamber law", "airspring.chamber_laws", ChamberLaw)
CHAMBER_LAWS.register("isothermal", Isothermal)
CHAMBER_LAWS.register("polytropic", Polytropic)


def register_chamber_law(name: str, cls: type | None = None, *, replace: bool = False):
    """Register a chamber law class under ``name`` (a decorator when ``cls`` is omitted)."""
    return CHAMBER_LAWS.register(name, cls, replace=replace)


def chamber_law(name: str | type) -> type:
    """The chamber-law class registered as ``name``."""
    return CHAMBER_LAWS.get(name)


def default_chamber_law(polytropic_index: float) -> str:
    """``"polytropic"`` where an index other than 1 is given, else ``"isothermal"``."""
    return "isothermal" if polytropic_index == 1.0 else "polytropic"
