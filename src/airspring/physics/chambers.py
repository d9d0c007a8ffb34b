"""Chamber laws: a chamber's pressure from its states (air mass, and what the law owns).

A chamber (the spring's bellows, the reservoir) holds air of mass ``m`` in a volume ``V``; its
chamber law gives the absolute pressure and its derivatives. The paper's chamber is isothermal
(Nieto et al. 2008, eq. 10): ``P = m R T / V``. The polytropic law generalizes it (docs/theory.md section 5,
with the deviation docs/guide/reproduce.md explains): ``P = P0 (rho / rho0)^n``, ``rho = m / V``. Each law is
one class in :data:`CHAMBER_LAWS`, chosen by ``[gas] thermal``; a user registers their own with
:func:`register_chamber_law`. ``adiabatic`` is the polytropic law with ``n = gamma``;
``heat_transfer`` (:class:`HeatTransfer`) adds each chamber's entropy as a state
and Newton heat exchange with its wall.
"""

from __future__ import annotations

import math

import numpy as np

from dataclasses import dataclass, field
from typing import ClassVar

from ..errors import InputError
from .registry import Compiled, Law, Param, Registry

__all__ = ["ChamberLaw", "Chamber", "Isothermal", "Polytropic", "Adiabatic", "HeatTransfer", "CHAMBER_LAWS",
           "default_wall_area", "UPWIND_BLEND", "chamber_index",
           "register_chamber_law", "chamber_law", "default_chamber_law"]


@dataclass(frozen=True)
class Chamber:
    """What a chamber law may need of the chamber it describes.

    Parameters
    ----------
    table : str
        The config table of the chamber, ``"spring"`` or ``"reservoir"`` (for messages).
    volume : float
        Volume at the static state [m^3].
    wall_area : float
        The default area of its wall [m^2] (:func:`default_wall_area`).
    parameters : dict
        The chamber law's keys given in the chamber's table (:attr:`ChamberLaw.chamber_parameters`),
        by name [SI].
    """

    table: str
    volume: float
    wall_area: float
    parameters: dict = field(default_factory=dict)


class ChamberLaw(Law):
    """Base class of a chamber law.

    Instance attributes are the law's parameters (SI floats, or arrays of shape (B,) in a batch).
    :meth:`pressure` gives ``P(m, V)`` and its partial derivatives; :meth:`mass` inverts it. Its
    :attr:`parameters` are keys of the config's ``[gas]`` table beyond the gas's own.
    """

    kind = "chamber law"
    #: True for a law whose chambers have a temperature of their own (:meth:`temperature`); the
    #: core then passes the enthalpy flows to :meth:`state_rates` and temperatures to flow laws.
    has_temperature: ClassVar[bool] = False
    #: Keys of the chamber's own table (``[spring]``, ``[reservoir]``) the law reads.
    chamber_parameters: ClassVar[dict[str, Param]] = {}
    #: The range of ``w tau`` (the excitation's angular frequency times the chambers' thermal
    #: time constant) where the law's heat exchange holds: ``(0, 1)`` isothermal (complete
    #: exchange), ``(1, inf)`` adiabatic (none); beyond it a frequency response carries a
    #: ``thermal`` note with :meth:`thermal_advice` (:func:`airspring.diagnostics.validity.thermal_notes`).
    #: None: no note (a law that models the exchange, or an index the user chose).
    omega_tau_range: ClassVar[tuple | None] = None
    #: True for a law that models the chambers' heat exchange with their own time constants
    #: (the diagnostics then read them rather than estimate them).
    models_heat_exchange: ClassVar[bool] = False
    #: True for a law of the paper's (isothermal, polytropic): with it the closed forms are the
    #: paper's own.
    paper_law: ClassVar[bool] = False

    @classmethod
    def from_gas(cls, gas, static_pressure: float) -> "ChamberLaw":
        """The law of a chamber of ``gas`` whose static absolute pressure is ``static_pressure``
        [Pa]. The default passes the declared :attr:`parameters` from ``gas.parameters``."""
        return cls.from_parameters(gas.parameters)

    @classmethod
    def from_chamber(cls, gas, static_pressure: float, chamber: Chamber) -> "ChamberLaw":
        """The law of one chamber (:class:`Chamber`: its table, size and own keys); the core
        builds each chamber's law with it. The default is :meth:`from_gas` (a law the same in
        every chamber)."""
        return cls.from_gas(gas, static_pressure)

    @classmethod
    def check_chamber(cls, parameters, table: str) -> None:
        """Raise :class:`InputError` if a chamber's table ``table`` gives keys the law does not
        know (:attr:`chamber_parameters`)."""
        for k in dict(parameters):
            if k not in cls.chamber_parameters:
                raise InputError(f"{table}.{k}: not a key of chamber law {cls.name!r} (gas.thermal); its "
                                 f"{table} keys: {', '.join(sorted(cls.chamber_parameters)) or 'none'}")

    @classmethod
    def check_gas(cls, gas) -> None:
        """Raise :class:`InputError` if ``gas`` gives keys the law does not know or lacks one."""
        cls.check_parameters(gas.parameters, "gas")

    @classmethod
    def fast_index(cls, gas) -> float:
        """The chambers' index at frequencies far above their thermal relaxation (a pipe's air
        column): the gas's polytropic index (1 isothermal); gamma for laws whose fast limit is
        adiabatic."""
        return gas.polytropic_index

    @classmethod
    def thermal_advice(cls, low: float, high: float, one_frequency: bool) -> str:
        """What to use when ``w tau`` spans ``[low, high]`` over the band (``one_frequency``: a
        time-domain run at one frequency) outside :attr:`omega_tau_range`."""
        return 'use thermal = "heat_transfer"'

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
        """The air mass [kg] at absolute pressure ``P`` [Pa] in volume ``V`` [m^3], at rest."""
        raise NotImplementedError

    def rest_pressure(self, m, V):
        """The pressure [Pa] of air mass ``m`` [kg] at rest in volume ``V`` [m^3] (after any
        heat exchange has settled): the inverse of :meth:`mass`."""
        return self.pressure(m, V)[0]

    def temperature(self, m, V, q=()):
        """``(T [K], dT/dm, dT/dV, dT/dq)``; only for laws with :attr:`has_temperature`."""
        raise NotImplementedError

    def state_rates(self, m, V, q, power):
        """Rates of the law's own states given ``power`` [W], the enthalpy the flows bring
        beyond the chamber's own (``sum mdot_in (h_in - h)``; 0 for laws without
        :attr:`has_temperature`). Every law with :attr:`state_names` implements it.

        Returns ``(r, dr/dm, dr/dV, dr/dq, dr/dpower)``, tuples over the states (``dr/dq`` a tuple
        of rows)."""
        raise NotImplementedError

    def initial_state(self, P, V):
        """The law's own states at rest, (B, n_q)."""
        return np.zeros(np.shape(P) + (len(self.state_names),))

    def state_scales(self, P, V):
        """Typical magnitudes of the law's own states, (B, n_q)."""
        return np.ones(np.shape(P) + (len(self.state_names),))


class Isothermal(ChamberLaw):
    """Isothermal ideal gas, ``P = m R T / V`` (Nieto et al. 2008, eq. 10; docs/theory.md section 5).

    Parameters
    ----------
    RT : float
        R T [J/kg].
    """

    omega_tau_range = (0.0, 1.0)
    paper_law = True

    def __init__(self, RT: float) -> None:
        self.RT = RT

    @classmethod
    def from_gas(cls, gas, static_pressure):
        return cls(gas.RT)

    @classmethod
    def check_gas(cls, gas) -> None:
        super().check_gas(gas)
        if gas.polytropic_index != 1.0:
            raise InputError(f"gas.thermal = {cls.name!r} with gas.polytropic_index = {gas.polytropic_index}: "
                             "an isothermal chamber has n = 1; use thermal = \"polytropic\"")

    @classmethod
    def thermal_advice(cls, low, high, one_frequency):
        if low > 10.0:
            span = "at this frequency" if one_frequency else "over the whole band"
            return f'the chambers are near adiabatic {span}: use thermal = "adiabatic" or "heat_transfer"'
        return 'the band spans the isothermal-adiabatic transition: use thermal = "heat_transfer"'

    def pressure(self, m, V, q=()):
        P = m * self.RT / V
        return P, self.RT / V, -P / V, ()

    def mass(self, P, V):
        return P * V / self.RT

    def compiled(self):
        from . import kernels as k

        return Compiled({"pressure": k.isothermal_pressure, "temperature": k.no_temperature,
                         "state_rates": k.no_chamber_state_rates}, self._floats("RT"))


class Polytropic(ChamberLaw):
    """A chamber polytropic in density about its static state: ``P = P0 (rho / rho0)^n``.

    ``rho = m / V``, ``rho0 = P0 / (R T)`` (:attr:`Gas.polytropic_index` n, 1 <= n <= gamma).
    Its time derivative ``dP/dt = n P (mdot_in / m - (dV/dt) / V)`` equals docs/theory.md section 5's chamber
    law ``n (R T mdot_in - P dV/dt) / V`` at the static state, so both linearize to the same
    K_VS, K_VSR and W; unlike that law it is a function of the state, so air is conserved exactly
    and periodic steady states exist for every n (docs/guide/reproduce.md, "where it departs").

    Parameters
    ----------
    p_ref : float
        Static absolute pressure P0 [Pa].
    RT : float
        R T [J/kg].
    n : float
        Polytropic index [-].
    """

    paper_law = True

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

    def compiled(self):
        from . import kernels as k

        return Compiled({"pressure": k.polytropic_pressure, "temperature": k.no_temperature,
                         "state_rates": k.no_chamber_state_rates}, self._floats("p_ref", "RT", "n"))


class Adiabatic(Polytropic):
    """The adiabatic (isentropic) chamber: :class:`Polytropic` with ``n = gamma``,
    ``P = P0 (rho / rho0)^gamma`` (no heat exchange, reversible; e.g. Moran & Shapiro,
    Fundamentals of Engineering Thermodynamics, isentropic ideal-gas process)."""

    name = "adiabatic"
    omega_tau_range = (1.0, math.inf)
    paper_law = False

    @classmethod
    def from_gas(cls, gas, static_pressure):
        return cls(static_pressure, gas.RT, gas.gamma)

    @classmethod
    def fast_index(cls, gas) -> float:
        return gas.gamma

    @classmethod
    def thermal_advice(cls, low, high, one_frequency):
        return 'heat exchange matters at the band\'s low end: use thermal = "heat_transfer"'

    @classmethod
    def check_gas(cls, gas) -> None:
        super().check_gas(gas)
        if gas.polytropic_index not in (1.0, gas.gamma):
            raise InputError(f"gas.polytropic_index = {gas.polytropic_index}: chamber law {cls.name!r} has "
                             f"n = gamma = {gas.gamma}; use thermal = \"polytropic\" for another index")


#: Width of the smooth upwind blend of a connection's enthalpy, relative to the static pressure:
#: the air in a connection a -> b has ``T = w T_a + (1 - w) T_b``, ``w = (1 + tanh(dP/delta))/2``,
#: ``dP = P_a - P_b``, ``delta = UPWIND_BLEND P0`` (smooth for Newton and harmonic balance; energy
#: is conserved for any w since both chambers use the same).
UPWIND_BLEND = 1e-3
#: Default heat-transfer coefficient of a chamber's wall [W/(m^2 K)]: natural convection of air
#: (typically 2-25 W/(m^2 K); Incropera & DeWitt, Fundamentals of Heat and Mass Transfer, table 1.1).
DEFAULT_HEAT_TRANSFER_COEFFICIENT = 10.0


def _exp(x):
    """exp of a Python float (the one-design path) or an array."""
    return math.exp(x) if isinstance(x, float) else np.exp(x)


def default_wall_area(table: str, volume: float, area: float | None = None) -> float:
    """The wall area [m^2] of a chamber from its size, when ``wall_area`` is not given.

    The spring (``table = "spring"``): a cylinder of cross-section ``area`` (its effective area
    A_s(z0)) holding ``volume``, ``A_w = 2 A + 2 sqrt(pi A) V / A``. The reservoir: a cylinder as
    long as wide holding ``volume``, ``D = (4 V / pi)^(1/3)``, ``A_w = 1.5 pi D^2``.
    """
    if table == "spring" and area is not None:
        return 2.0 * area + 2.0 * math.sqrt(math.pi * area) * volume / area
    d = (4.0 * volume / math.pi) ** (1.0 / 3.0)
    return 1.5 * math.pi * d * d


class HeatTransfer(ChamberLaw):
    """A chamber with its own temperature: the energy equation with Newton heat exchange.

    State: the specific entropy over c_v relative to the gas's reference state (``entropy``,
    ``sigma = (s - s0) / c_v = ln(P / P0) - gamma ln(rho / rho0)``, rho0 = P0 / (R T0), T0 the
    gas temperature), so the pressure is a function of the states alone,
    ``P = P0 (rho / rho0)^gamma exp(sigma)``, ``T = T0 (rho / rho0)^(gamma - 1) exp(sigma)``, and
    no volume rate is needed (a sudden change of volume is isentropic). Gibbs' relation for a
    uniform open chamber (``dU = m T ds - P dV + h dm``) and the energy balance
    ``dU/dt = Qdot + sum mdot_in h_in - sum mdot_out h - P dV/dt`` give

        ``m c_v T dsigma/dt = Qdot + sum_in mdot_in (h_in - h)``,  ``h = c_p T``,

    the power term being :meth:`state_rates`'s ``power`` (the core computes it with the
    connection's upwind-blended enthalpy, :data:`UPWIND_BLEND`), and Newton's law of cooling
    ``Qdot = h_w A_w (T_wall - T)``. ``h_w A_w`` comes from the chamber's
    ``thermal_time_constant`` tau (``h_w A_w = m0 c_v / tau``, m0 the static mass) or from its
    ``heat_transfer_coefficient`` (default :data:`DEFAULT_HEAT_TRANSFER_COEFFICIENT`) and
    ``wall_area`` (default :func:`default_wall_area`). tau -> 0 tends to the isothermal chamber
    at the wall temperature, tau -> infinity to the adiabatic one. Sources: Moran & Shapiro,
    Fundamentals of Engineering Thermodynamics (control-volume energy balance, ideal-gas
    entropy); Incropera & DeWitt (Newton's law of cooling).

    Parameters
    ----------
    p_ref : float
        Static absolute pressure P0 [Pa].
    T_ref : float
        Reference temperature T0 [K] (the gas temperature).
    R : float
        Specific gas constant [J/(kg K)].
    gamma : float
        c_p / c_v [-].
    T_wall : float
        Wall temperature [K].
    hA : float
        Wall conductance h_w A_w [W/K].
    """

    parameters = {"wall_temperature": Param("temperature", doc="temperature of the chambers' walls "
                                                                "(default: the gas temperature)")}
    chamber_parameters = {
        "thermal_time_constant": Param("time", doc="tau = m c_v / (h A_w) at the static state"),
        "heat_transfer_coefficient": Param("W/(m^2*K)", DEFAULT_HEAT_TRANSFER_COEFFICIENT,
                                           doc="h of the wall (with wall_area; not with thermal_time_constant)"),
        "wall_area": Param("area", doc="area of the wall A_w (default from the chamber's size)"),
    }
    state_names = ("entropy",)
    has_temperature = True
    models_heat_exchange = True

    @classmethod
    def fast_index(cls, gas) -> float:
        return gas.gamma  # the air column's frequencies are far above the thermal relaxation

    def __init__(self, p_ref, T_ref, R, gamma, T_wall, hA) -> None:
        self.p_ref, self.T_ref, self.R, self.gamma, self.T_wall, self.hA = p_ref, T_ref, R, gamma, T_wall, hA
        self.rho_ref = p_ref / (R * T_ref)
        self.cv = R / (gamma - 1.0)
        self.cp = gamma * self.cv

    @classmethod
    def check_gas(cls, gas) -> None:
        given = dict(gas.parameters)
        cls.check_parameters({"wall_temperature": gas.temperature, **given}, "gas")
        if gas.polytropic_index != 1.0:
            raise InputError(f"gas.polytropic_index = {gas.polytropic_index}: not a key of chamber law "
                             f"{cls.name!r} (its index follows from the heat exchange); its gas keys: "
                             f"{', '.join(sorted(cls.parameters))}")

    @classmethod
    def check_chamber(cls, parameters, table):
        super().check_chamber(parameters, table)
        given = dict(parameters)
        if "thermal_time_constant" in given and ({"heat_transfer_coefficient", "wall_area"} & set(given)):
            raise InputError(f"{table}.thermal_time_constant with {table}.heat_transfer_coefficient or "
                             f"{table}.wall_area: give either the time constant or the wall's coefficient "
                             "and area")
        for k, v in given.items():
            if not v > 0:
                raise InputError(f"{table}.{k} = {v!r}: must be > 0")

    @classmethod
    def from_gas(cls, gas, static_pressure):
        return cls.from_chamber(gas, static_pressure, Chamber("chamber", math.nan, math.nan))

    @classmethod
    def from_chamber(cls, gas, static_pressure, chamber):
        T_wall = dict(gas.parameters).get("wall_temperature", gas.temperature)
        R, gamma = gas.gas_constant, gas.gamma
        given = dict(chamber.parameters)
        if "thermal_time_constant" in given:
            m0 = static_pressure * chamber.volume / (R * T_wall)
            hA = m0 * R / (gamma - 1.0) / given["thermal_time_constant"]
        else:
            h = given.get("heat_transfer_coefficient", DEFAULT_HEAT_TRANSFER_COEFFICIENT)
            hA = h * given.get("wall_area", chamber.wall_area)
        return cls(static_pressure, gas.temperature, R, gamma, T_wall, hA)

    def pressure(self, m, V, q=()):
        g = self.gamma
        P = self.p_ref * (m / (V * self.rho_ref)) ** g * _exp(q[0])
        return P, g * P / m, -g * P / V, (P,)

    def temperature(self, m, V, q=()):
        g1 = self.gamma - 1.0
        T = self.T_ref * (m / (V * self.rho_ref)) ** g1 * _exp(q[0])
        return T, g1 * T / m, -g1 * T / V, (T,)

    def state_rates(self, m, V, q, power):
        T, T_m, T_V, (T_s,) = self.temperature(m, V, q)
        hA, mc = self.hA, m * self.cv
        r = (hA * (self.T_wall - T) + power) / (mc * T)
        # d/dx of X / (m c_v T), X = hA (T_w - T) + power
        r_m = -hA * T_m / (mc * T) - r * (1.0 / m + T_m / T)
        r_V = -hA * T_V / (mc * T) - r * T_V / T
        r_s = -hA * T_s / (mc * T) - r * T_s / T
        return (r,), (r_m,), (r_V,), ((r_s,),), (1.0 / (mc * T),)

    def mass(self, P, V):
        return P * V / (self.R * self.T_wall)

    def compiled(self):
        from . import kernels as k

        return Compiled({"pressure": k.heat_transfer_pressure, "temperature": k.heat_transfer_temperature,
                         "state_rates": k.heat_transfer_state_rates},
                        self._floats("p_ref", "T_ref", "R", "gamma", "T_wall", "hA", "rho_ref", "cv", "cp"))

    def rest_pressure(self, m, V):
        return m * self.R * self.T_wall / V

    def initial_state(self, P, V):
        rho = P / (self.R * self.T_wall)
        sigma = np.log(P / self.p_ref) - self.gamma * np.log(rho / self.rho_ref)
        return np.reshape(sigma, np.shape(P) + (1,))

    def state_scales(self, P, V):
        return np.full(np.shape(P) + (1,), 1e-2)


#: The registry of chamber laws; configs name them with ``[gas] thermal = "..."``.
CHAMBER_LAWS: Registry = Registry("chamber law", "airspring.chamber_laws", ChamberLaw)
CHAMBER_LAWS.register("isothermal", Isothermal)
CHAMBER_LAWS.register("polytropic", Polytropic)
CHAMBER_LAWS.register("adiabatic", Adiabatic)
CHAMBER_LAWS.register("heat_transfer", HeatTransfer)


def chamber_index(gas, pressure: float) -> float:
    """The polytropic index n of ``gas``'s chamber law for the closed forms (eqs. 21-40):
    ``(m / P) dP/dm`` at the static absolute pressure ``pressure`` [Pa] (1 isothermal, n
    polytropic, gamma adiabatic).

    Raises
    ------
    InputError
        For a law with states of its own (heat_transfer: its index depends on the frequency).
    """
    law = chamber_law(gas.thermal)
    if law.state_names:
        raise InputError(f"chamber law {law.name!r} has states: the closed forms of eqs. 21-40 do not apply; "
                         "use airspring.linearize")
    P, V = float(pressure), 1e-3
    claw = law.from_gas(gas, P)
    m = claw.mass(P, V)
    return float(claw.pressure(m, V)[1] * m / P)


def register_chamber_law(name: str, cls: type | None = None, *, replace: bool = False):
    """Register a chamber law class under ``name`` (a decorator when ``cls`` is omitted)."""
    return CHAMBER_LAWS.register(name, cls, replace=replace)


def chamber_law(name: str | type) -> type:
    """The chamber-law class registered as ``name``."""
    return CHAMBER_LAWS.get(name)


def default_chamber_law(polytropic_index: float) -> str:
    """``"polytropic"`` where an index other than 1 is given, else ``"isothermal"``."""
    return "isothermal" if polytropic_index == 1.0 else "polytropic"
