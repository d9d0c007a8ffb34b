"""The suspension on a vehicle: the wheel and its tyre, a damper beside the air spring, bump and
rebound stops, and a levelling valve (config tables ``[wheel]``, ``[damper]``, ``[stops]``,
``[levelling]``).

These are components (validated data, SI floats); the model core and the engines give them their
equations. Sign conventions, used everywhere:

* the spring's **extension velocity** ``dz/dt`` [m/s] is positive when the spring lengthens
  (rebound) and negative when it shortens (compression, bump);
* a damper's **force** ``F_d(dz/dt)`` [N] opposes the motion: positive in rebound. The force the
  spring and damper together push the body up with is ``F_air - F_d(dz/dt)`` (and a stop's force).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .. import checks
from ..errors import InputError
from ..physics.registry import key

__all__ = ["Wheel", "Damper", "Stops", "ForceElement", "FORCE_SLOTS", "Levelling", "LEVELLING_TARGETS", "DELAY_KINDS"]

#: The config tables of the force elements a force law models: ``[spring.friction]``, ``[spring.rubber]``.
FORCE_SLOTS = ("friction", "rubber")

#: Where a levelling valve fills and exhausts without a network (with one: any of its chambers,
#: "spring" the first spring; :func:`airspring.model.levelling_valve.levelling_chamber`).
LEVELLING_TARGETS = ("spring", "reservoir")
#: How a levelling valve's height sensor is delayed: a first-order lag or a dead time.
DELAY_KINDS = ("lag", "dead_time")


@dataclass(frozen=True, kw_only=True)
class Wheel:
    """The wheel (unsprung mass) on its tyre: a config with ``[wheel]`` is a quarter car.

    Parameters
    ----------
    mass : float
        Unsprung mass m_w [kg] (wheel, hub, brake, half the axle and links).
    tyre_stiffness : float
        Radial stiffness k_t [N/m] of the tyre (typical car 150-300 kN/m, truck 1-4 MN/m).
    tyre_damping : float
        Radial damping c_t [N s/m] (default 0: a tyre's own damping is small).

    Notes
    -----
    The tyre is a one-sided spring-damper: its contact force ``F_t = F_t0 + k_t (y - x_w) +
    c_t (dy/dt - dx_w/dt)`` (``F_t0`` the static wheel load) never pulls: where it would, the
    tyre leaves the road and ``F_t = 0``.
    """

    SECTION: ClassVar[str] = "wheel"

    mass: float = key("mass", doc="the unsprung mass (wheel, hub, brake)", example="40 kg", parameter=True)
    tyre_stiffness: float = key("stiffness", doc="the tyre's radial stiffness", example="200 kN/m", parameter=True)
    tyre_damping: float = key("damping", 0.0, "the tyre's radial damping", parameter=True)

    def __post_init__(self) -> None:
        checks.within("wheel.mass", self.mass, "mass")
        checks.within("wheel.tyre_stiffness", self.tyre_stiffness, "stiffness")
        checks.within("wheel.tyre_damping", self.tyre_damping, "damping")


@dataclass(frozen=True, kw_only=True)
class Damper:
    """A damper beside the air spring: a linear coefficient or a force-velocity table.

    Parameters
    ----------
    coefficient : float or None
        Linear damping c [N s/m]: ``F_d = c dz/dt``.
    velocity, force : tuple of float
        A measured or bilinear characteristic: extension velocities [m/s] (increasing, spanning 0)
        and the damper's force [N] at each (non-decreasing: a passive damper; 0 at rest). Between
        the points the force is a monotone cubic (PCHIP, continuous slope, so that Newton and
        harmonic balance see a smooth law); beyond them it goes on along the end slopes.
    source : str
        Where the table came from (its CSV), for messages.

    Exactly one of ``coefficient`` and the table is given.
    """

    SECTION: ClassVar[str] = "damper"

    coefficient: float | None = key("damping", None, "the linear damping coefficient c", parameter=True)
    velocity: tuple[float, ...] = key("path", (), "a CSV of the damper's force against velocity", name="table")
    force: tuple[float, ...] = ()
    source: str = ""

    def __post_init__(self) -> None:
        table = bool(self.velocity) or bool(self.force)
        if (self.coefficient is None) == (not table):
            raise InputError("damper: give either damper.coefficient (N*s/m) or damper.table (a CSV of velocity "
                             "and force), not both or neither")
        if self.coefficient is not None:
            checks.within("damper.coefficient", self.coefficient, "damping")
            return
        v = np.asarray(self.velocity, float)
        f = np.asarray(self.force, float)
        where = f"damper.table {self.source!r}" if self.source else "damper.table"
        if v.size != f.size or v.size < 2:
            raise InputError(f"{where}: needs at least 2 rows of velocity and force, got {v.size} and {f.size}")
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(f))):
            raise InputError(f"{where}: velocities and forces must be finite")
        if np.any(np.diff(v) <= 0):
            i = int(np.flatnonzero(np.diff(v) <= 0)[0])
            raise InputError(f"{where}: velocities must increase; row {i + 2} ({v[i + 1]:.6g} m/s) follows "
                             f"{v[i]:.6g} m/s")
        if np.any(np.diff(f) < 0):
            i = int(np.flatnonzero(np.diff(f) < 0)[0])
            raise InputError(f"{where}: forces must not decrease with velocity (a passive damper); row {i + 2} "
                             f"({f[i + 1]:.6g} N) is below {f[i]:.6g} N")
        if not v[0] < 0.0 < v[-1]:
            raise InputError(f"{where}: velocities must span 0 (rebound > 0 and compression < 0), got "
                             f"{v[0]:.6g} to {v[-1]:.6g} m/s")
        f0 = float(np.interp(0.0, v, f))
        if abs(f0) > 1e-6 * float(np.max(np.abs(f))):
            raise InputError(f"{where}: the force at zero velocity is {f0:.6g} N; it must be 0 (a gas damper's "
                             "static force belongs to the load)")

    @property
    def is_linear(self) -> bool:
        return self.coefficient is not None


@dataclass(frozen=True, kw_only=True)
class Stops:
    """Bump and rebound stops: stiff one-sided springs at the spring's stroke limits
    (``spring.min_height``, ``spring.max_height``), instead of a warning when the stroke is left.

    Parameters
    ----------
    stiffness : float or None
        Contact stiffness k [N/m] of each stop; None: the default (:meth:`default_stiffness`).
    """

    SECTION: ClassVar[str] = "stops"

    stiffness: float | None = key("stiffness", None, "each stop's contact stiffness (default: 10 times the "
                                  "closed spring's rate)", parameter=True)

    def __post_init__(self) -> None:
        if self.stiffness is not None:
            checks.within("stops.stiffness", self.stiffness, "stiffness")

    @staticmethod
    def default_stiffness(area: float, volume: float, pressure: float) -> float:
        """The default stop stiffness [N/m]: 10 times the closed spring's adiabatic rate
        ``1.4 P A_s^2 / V_s`` at its static point (P absolute [Pa], A_s [m^2], V_s [m^3]): a rubber
        bump stop is an order of magnitude stiffer than the air spring it protects."""
        return 10.0 * 1.4 * pressure * area * area / volume


@dataclass(frozen=True)
class ForceElement:
    """A force element on the spring's axis modelled by a force law (:mod:`airspring.physics.force`):
    the bellows' friction (``[spring.friction]``) or the rubber's hysteresis (``[spring.rubber]``).

    Parameters
    ----------
    slot : {"friction", "rubber"}
        Its config table, ``spring.<slot>``.
    law : str
        The force law by its registry name (``"berg"``, ``"dahl"``, ``"lugre"``, ``"maxwell"``,
        ``"fractional"``, or a registered plug-in).
    parameters : mapping or tuple of (str, float)
        The law's keys [SI], checked by the law (each within its limit); its defaults are filled
        in on construction.
    """

    slot: str
    law: str
    parameters: tuple = ()

    def __post_init__(self) -> None:
        from ..physics.force import force_law

        if self.slot not in FORCE_SLOTS:
            raise InputError(f"force element {self.slot!r}: must be one of {', '.join(FORCE_SLOTS)} "
                             "([spring.friction], [spring.rubber])")
        given = {str(k): float(v) for k, v in dict(self.parameters).items()}
        cls = force_law(self.law)
        cls.check_parameters(given, self.key)
        for k, v in given.items():
            limit = cls.parameters[k].limit
            if limit is not None:
                checks.within(f"{self.key}.{k}", v, limit)
            else:
                checks.finite(f"{self.key}.{k}", v, cls.parameters[k].unit)
                if v < 0.0:
                    raise InputError(f"{self.key}.{k} = {v:.6g}: must be >= 0 ({cls.parameters[k].doc})")
        filled = {k: float(p.default) for k, p in cls.parameters.items() if p.default is not None and k not in given}
        full = {**given, **filled}
        cls.check(full, self.key)
        object.__setattr__(self, "parameters", tuple(sorted(full.items())))

    @property
    def key(self) -> str:
        """Its config table: ``"spring.friction"``."""
        return f"spring.{self.slot}"

    def law_class(self) -> type:
        """The force law's class for this element (:meth:`ForceLaw.law_class`: a variant by its keys)."""
        from ..physics.force import force_law

        return force_law(self.law).law_class(self)

    @property
    def given(self) -> dict:
        """The keys that differ from the law's defaults (what a config writes)."""
        from ..physics.force import force_law

        params = force_law(self.law).parameters
        return {k: v for k, v in self.parameters if params[k].default is None or v != params[k].default}


@dataclass(frozen=True, kw_only=True)
class Levelling:
    """A levelling valve: a height sensor with a dead band and a delay, filling from a supply and
    exhausting to the atmosphere through ISO 6358 valves.

    Parameters
    ----------
    supply_pressure : float or None
        Gauge pressure of the supply (compressor tank) [Pa]; None only in a network with a supply
        node (``[chambers.NAME] kind = "supply"``), which the valve then fills from (give one of the two).
    fill_conductance, exhaust_conductance : float
        ISO 6358 sonic conductances C [m^3/(s Pa)] of the fill and exhaust valves.
    critical_pressure_ratio : float
        ISO 6358 critical pressure ratio b [-] of both valves, 0 <= b < 1.
    dead_band : float
        Half-width of the dead band [m]: the valve fills below ``z0 - dead_band`` and exhausts above
        ``z0 + dead_band`` (z0 the ride height, ``spring.height``).
    delay : float
        The sensor's delay [s]: the time constant of a first-order lag, or a dead time
        (``delay_kind``).
    delay_kind : {"lag", "dead_time"}
    into : str
        The chamber the valve fills and exhausts: "spring" (the first spring) or "reservoir"; in a
        network any chamber by its name. The valve fills from the network's supply node when it has
        one (at that node's pressure, instead of ``supply_pressure``) and exhausts to its atmosphere.
    sensor : tuple of str
        The springs whose height the sensor reads (a network's spring chambers by name): it senses
        the mean of their deflections ``z_k - z0_k``; empty (the default): the first spring.
    """

    SECTION: ClassVar[str] = "levelling"

    supply_pressure: float | None = key("pressure", None, "the supply's gauge pressure (e.g. \"10 bar\"; in a "
                                        "network with a supply node: that node's pressure instead)")
    fill_conductance: float = key("sonic_conductance", doc="the fill valve's ISO 6358 sonic conductance",
                                  example="0.1 dm^3/(s*bar)")
    exhaust_conductance: float = key("sonic_conductance", doc="the exhaust valve's ISO 6358 sonic conductance",
                                     example="0.1 dm^3/(s*bar)")
    critical_pressure_ratio: float = key("dimensionless", doc="the valves' ISO 6358 critical pressure ratio b",
                                         example="0.4")
    dead_band: float = key("length", doc="the half-width of the height dead band", example="5 mm",
                           limit="dead_band")
    delay: float = key("time", doc="the height sensor's delay", example="0.5 s")
    delay_kind: str = key("name", "lag", "how the sensor is delayed: lag or dead_time")
    into: str = key("name", "spring", "the chamber the valve fills and exhausts: spring, reservoir or a network's "
                    "chamber by name")
    sensor: tuple = key("names", (), "the springs the height sensor reads (a network's spring chambers; their mean "
                        "deflection); default the first spring")

    def __post_init__(self) -> None:
        if self.supply_pressure is not None:
            checks.within("levelling.supply_pressure", self.supply_pressure, "pressure")
        checks.within("levelling.fill_conductance", self.fill_conductance, "sonic_conductance")
        checks.within("levelling.exhaust_conductance", self.exhaust_conductance, "sonic_conductance")
        checks.in_range("levelling.critical_pressure_ratio", self.critical_pressure_ratio, "dimensionless",
                        0.0, 1.0, hi_open=True)
        checks.within("levelling.dead_band", self.dead_band, "dead_band")
        checks.within("levelling.delay", self.delay, "time")
        if self.delay_kind not in DELAY_KINDS:
            raise InputError(f"levelling.delay_kind = {self.delay_kind!r}: must be one of {', '.join(DELAY_KINDS)}")
        if not isinstance(self.into, str) or not self.into:
            raise InputError(f"levelling.into = {self.into!r}: must be a chamber's name "
                             f"({', '.join(LEVELLING_TARGETS)}, "
                             "or a network's chamber)")
        sensor = () if self.sensor is None else (self.sensor,) if isinstance(self.sensor, str) else tuple(self.sensor)
        if not all(isinstance(k, str) and k for k in sensor) or len(set(sensor)) != len(sensor):
            raise InputError(f"levelling.sensor = {self.sensor!r}: must be a list of distinct spring chambers' names "
                             "(e.g. [\"left\", \"right\"])")
        object.__setattr__(self, "sensor", sensor)
