"""The suspension: air spring + pipe(s) + reservoir + gas + load, and its static operating point."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .. import checks
from .components import AirSpring, Load, Pipe, Reservoir, restriction_law
from .network import Connection, Network, Volume
from . import network_parameters as _netp
from .parameters import Derived, Parameters, component_parameters, names as parameter_names, resolve
from .vehicle import Damper, ForceElement, Levelling, Stops, Wheel
from ..errors import InputError
from ..physics.gas import Gas
from ..physics.force import force_law

__all__ = ["Suspension", "EQUILIBRIUM_TOLERANCE"]

#: Largest relative disagreement allowed in ``p_g A_s(z0) = M g`` [-].
EQUILIBRIUM_TOLERANCE = 0.005


@dataclass(frozen=True, kw_only=True)
class Suspension:
    """A pneumatic suspension and its static operating point.

    A suspension may hold several alternative pipes (the paper's four); the models use one at a
    time: :meth:`variants` gives one single-pipe suspension per pipe. Without reservoir and pipes
    it is a closed air spring.

    Keyword arguments only; ``spring`` and ``load`` are required (the gas defaults to air at 20 degC).

    Parameters
    ----------
    spring : AirSpring
    gas : Gas
    load : Load
        Static gauge pressure, and the sprung mass (None: stiffness rig only).
    reservoir : Reservoir or None
    pipes : tuple of Pipe
        Alternative pipes between spring and reservoir; empty for a closed spring.
    wheel : Wheel or None
        The wheel on its tyre: the suspension is a quarter car (:mod:`airspring.model.vehicle`).
    damper : Damper or None
        A damper beside the air spring (every rig).
    stops : Stops or None
        Bump and rebound stops at the spring's stroke limits.
    forces : tuple of ForceElement
        Force elements modelled by force laws: the bellows' friction (``[spring.friction]``) and
        the rubber's hysteresis (``[spring.rubber]``), :mod:`airspring.physics.force`.
    levelling : Levelling or None
        A levelling valve.
    network : Network or None
        The chambers beyond the spring and their connections (``[chambers.*]``,
        ``[connections.*]``, :mod:`airspring.model.network`), instead of ``reservoir`` and
        ``pipes``; None: the network those describe (:meth:`topology`).

    Notes
    -----
    The static equilibrium of the mass rig is ``p_g A_s(z0) = M g`` (Nieto et al. 2008, eq. 17 at
    rest; docs/theory.md sections 1, 6); it must hold within :data:`EQUILIBRIUM_TOLERANCE`.
    """

    spring: AirSpring
    gas: Gas = dataclasses.field(default_factory=Gas)
    load: Load
    reservoir: Reservoir | None = None
    pipes: tuple[Pipe, ...] = ()
    wheel: Wheel | None = None
    damper: Damper | None = None
    stops: Stops | None = None
    levelling: Levelling | None = None
    forces: tuple[ForceElement, ...] = ()
    network: Network | None = None

    def __post_init__(self) -> None:
        if self.network is not None and (self.reservoir is not None or self.pipes):
            raise InputError("[chambers.*]/[connections.*] given with [reservoir] or [pipe]/[pipes.*]: describe the "
                             "air either as a network or as spring, reservoir and pipes, not both")
        pipes = tuple(self.pipes)
        object.__setattr__(self, "pipes", pipes)
        object.__setattr__(self, "forces", tuple(self.forces))
        slots = [f.slot for f in self.forces]
        if len(set(slots)) != len(slots):
            raise InputError(f"force elements: one per table, got {', '.join('spring.' + s for s in slots)}")
        if pipes and self.reservoir is None:
            raise InputError(f"pipe {pipes[0].name!r} given but no reservoir: add [reservoir] with a "
                             "volume, or remove the pipe for a closed spring")
        if self.reservoir is not None and not pipes:
            raise InputError(f"reservoir (volume = {self.reservoir.volume:.6g} m^3) given but no pipe: "
                             "add [pipe] or [pipes.NAME], or remove the reservoir for a closed spring")
        for p in pipes:  # C_r from diameter and length (eq. 14) stays within the limits too
            if p.restriction is None and p.diameter is not None and p.length is not None:
                checks.within(f"{p.key}.diameter = {p.diameter:.6g} m with {p.key}.length = {p.length:.6g} m "
                              "give C_r (eq. 14)", p.restriction_coefficient(self.gas), "restriction")
        from ..physics.chambers import chamber_law

        claw = chamber_law(self.gas.thermal)
        claw.check_chamber(self.spring.thermal, "spring")
        if self.reservoir is not None:
            claw.check_chamber(self.reservoir.thermal, "reservoir")
        for v in (self.network.springs + self.network.volumes if self.network is not None else ()):
            claw.check_chamber(getattr(v, "spring", v).thermal, f"chambers.{v.name}")
        names = [p.name for p in pipes]
        if len(set(names)) != len(names):
            raise InputError(f"pipe names must be unique, got {names}")
        self._check_vehicle()
        if self.load.mass is not None:
            weight = self.load.mass * self.load.gravity
            support = self.load.pressure * self.spring.area
            if abs(support / weight - 1.0) > EQUILIBRIUM_TOLERANCE:
                raise InputError(
                    f"load.mass = {self.load.mass:.6g} kg, load.pressure = {self.load.pressure:.6g} Pa and "
                    f"spring.area = {self.spring.area:.6g} m^2 disagree: p_g A_s = {support:.6g} N but "
                    f"M g = {weight:.6g} N (must agree within {EQUILIBRIUM_TOLERANCE:.1%})"
                )

    def _check_vehicle(self) -> None:
        """The vehicle parts need what they act on: a sprung mass for the wheel, stroke limits for
        the stops, the chamber a levelling valve fills (a reservoir, a network's chamber) and the
        springs it senses."""
        if self.wheel is not None and self.load.mass is None:
            raise InputError("[wheel] given but load.mass is not set: a quarter car carries a sprung mass (give "
                             "load.mass, e.g. \"400 kg\")")
        if self.stops is not None:
            missing = [k for k in ("min_height", "max_height") if getattr(self.spring, k) is None]
            if missing:
                raise InputError(f"[stops] given but spring.{' and spring.'.join(missing)} not set: the stops sit "
                                 "at the stroke limits (give both, e.g. min_height = \"90 mm\")")
        if self.levelling is not None:  # its chamber, its sensed springs, the network's one supply
            from .levelling_valve import levelling_chamber, sensor_springs, supply_gauge_pressure

            levelling_chamber(self), sensor_springs(self), supply_gauge_pressure(self)

    @property
    def is_quarter_car(self) -> bool:
        """True when the suspension stands on a wheel (``[wheel]``)."""
        return self.wheel is not None

    @property
    def stop_stiffness(self) -> float | None:
        """The stops' contact stiffness [N/m] (given, or :meth:`Stops.default_stiffness`); None
        without stops."""
        if self.stops is None:
            return None
        if self.stops.stiffness is not None:
            return self.stops.stiffness
        return Stops.default_stiffness(self.spring.area, self.spring.volume, self.static_pressure)

    def chambers(self) -> list:
        """The chambers (:class:`~airspring.physics.chambers.Chamber`): the spring, then the
        reservoir if any, with their static volumes, default wall areas and chamber-law keys."""
        from ..physics.chambers import Chamber, default_wall_area

        sp = self.spring
        out = [Chamber("spring", sp.volume, default_wall_area("spring", sp.volume, sp.area), dict(sp.thermal))]
        if self.reservoir is not None:
            V = self.reservoir.volume
            out.append(Chamber("reservoir", V, default_wall_area("reservoir", V), dict(self.reservoir.thermal)))
        for k in (self.network.springs if self.network is not None else ()):
            V, A = k.spring.volume, k.spring.area
            out.append(Chamber(f"chambers.{k.name}", V, default_wall_area("spring", V, A), dict(k.spring.thermal)))
        for v in (self.network.volumes if self.network is not None else ()):
            out.append(Chamber(f"chambers.{v.name}", v.volume, default_wall_area("reservoir", v.volume),
                               dict(v.thermal)))
        return out

    def topology(self) -> Network:
        """The suspension's air as a network (:mod:`airspring.model.network`): the given one, else
        the spring, its reservoir (``reservoir``) and its single pipe (``pipe``, spring -> reservoir),
        or the closed spring alone."""
        if self.network is not None:
            return self.network
        if self.reservoir is None:
            return Network()
        return Network((Volume("reservoir", self.reservoir.volume, self.reservoir.thermal),),
                       (Connection("pipe", "spring", "reservoir", self.pipe),))

    # -- operating point ---------------------------------------------------------------------
    @property
    def gauge_pressure(self) -> float:
        """Static gauge pressure p_g [Pa]: with a sprung mass the equilibrium pressure
        ``M g / A_s(z0)`` (within 0.5 % of ``load.pressure``), else ``load.pressure``."""
        if self.load.mass is not None:
            return self.load.mass * self.load.gravity / self.spring.area
        return self.load.pressure

    @property
    def static_pressure(self) -> float:
        """Static absolute pressure P = p_g + p_atm [Pa] in spring and reservoir."""
        return self.gauge_pressure + self.gas.atmospheric_pressure

    @property
    def mass(self) -> float | None:
        """Sprung mass M [kg], or None (stiffness rig)."""
        return self.load.mass

    @property
    def is_closed(self) -> bool:
        """True for a closed spring (no reservoir, no pipe, no network)."""
        return self.reservoir is None and self.network is None

    @property
    def pipe(self) -> Pipe | None:
        """The single pipe; None for a closed spring. Raises if several pipes are held."""
        if not self.pipes:
            return None
        if len(self.pipes) > 1:
            raise InputError(f"the suspension has {len(self.pipes)} pipes "
                             f"({', '.join(p.name for p in self.pipes)}): pick one with with_pipe(name)")
        return self.pipes[0]

    @property
    def restriction(self) -> float:
        """C_r of the single pipe [m^3/(Pa s)]; 0 for a closed spring."""
        pipe = self.pipe
        return 0.0 if pipe is None else pipe.restriction_coefficient(self.gas)

    @property
    def name(self) -> str:
        """The pipe's name, ``"network"`` or ``"closed"``."""
        if self.network is not None:
            return "network"
        pipe = self.pipe
        return "closed" if pipe is None else pipe.name

    # -- variants ----------------------------------------------------------------------------
    def replace(self, **changes) -> "Suspension":
        """A copy with some components replaced (validated again)."""
        return dataclasses.replace(self, **changes)

    def variants(self) -> list["Suspension"]:
        """One single-pipe suspension per pipe (the closed spring itself if it has none)."""
        if len(self.pipes) <= 1:
            return [self]
        return [self.replace(pipes=(p,)) for p in self.pipes]

    def with_pipe(self, name: str) -> "Suspension":
        """The suspension with only the pipe called ``name``."""
        for p in self.pipes:
            if p.name == name:
                return self.replace(pipes=(p,))
        raise InputError(f"pipe = {name!r}: no such pipe; choose one of "
                         f"{', '.join(p.name for p in self.pipes) or '(none: closed spring)'}")

    def with_restriction(self, restriction: float, name: str | None = None) -> "Suspension":
        """The suspension with a single pipe of restriction coefficient C_r [m^3/(Pa s)]."""
        if self.reservoir is None:
            raise InputError("restriction given for a closed spring: add a [reservoir] first")
        label = name or f"cr{restriction:.3g}"
        laws = {p.law for p in self.pipes}
        return self.replace(pipes=(Pipe(name=label, restriction=restriction, law=restriction_law(laws)),))

    # -- named parameters (identification, sweeps, design) -------------------------------------
    #: Parameters addressable by name, with their kind of quantity (units at the edge): the keys the
    #: components declare as parameters (:func:`~airspring.physics.registry.key`), pipes as ``pipe.*``.
    PARAMETERS = Derived(component_parameters)

    def parameters(self) -> Parameters:
        """The parameter space: name -> :class:`~airspring.model.parameters.Parameter` (value, unit,
        bounds, log scale, vary) of every named parameter of this suspension, the laws' keys included;
        a valid name not listed (``pipe.minor_loss``: every pipe) is resolved on lookup."""
        return Parameters(self, ((n, resolve(self, n)) for n in parameter_names(self)))

    def law_parameter(self, name: str):
        """The law's :class:`~airspring.physics.registry.Param` a name addresses, or None.

        Law keys: a pipe's flow-law keys (``pipe.minor_loss``, ``pipes.NAME.roughness``), a
        chamber's chamber-law keys (``spring.thermal_time_constant``,
        ``reservoir.heat_transfer_coefficient``, ``spring.wall_area``) and the chamber law's
        ``[gas]`` keys (``gas.wall_temperature``), as the laws of this suspension declare them.
        """
        from ..physics.chambers import chamber_law
        from ..physics.flow import flow_law

        parts = name.split(".")
        if parts[0] in _netp.TABLES:  # a network's key: chambers.small.volume, connections.NAME.open
            return _netp.param(self, name)
        if parts[0] == "spring" and len(parts) == 3:  # a force law's key: spring.friction.max_force
            f = self._force_element(name)
            param = force_law(f.law).parameters.get(parts[2])
            if param is None:
                raise InputError(f"parameter {name!r}: not a key of force law {f.law!r}; its keys: "
                                 f"{', '.join(force_law(f.law).parameters)}")
            return param
        if parts[0] in ("pipe", "pipes") and len(parts) == (2 if parts[0] == "pipe" else 3):
            if parts[-1] in ("restriction", "diameter", "length"):
                return None
            for p in self._named_pipes(name):
                param = flow_law(p.law).parameters.get(parts[-1])
                if param is not None and param.unit != "bool":
                    return param
            return None
        if len(parts) != 2:
            return None
        claw = chamber_law(self.gas.thermal)
        if parts[0] in ("spring", "reservoir") and (parts[0] == "spring" or self.reservoir is not None):
            return claw.chamber_parameters.get(parts[1])
        if parts[0] == "gas":
            return claw.parameters.get(parts[1])
        return None

    def _force_element(self, name: str):
        slot = name.split(".")[1]
        for f in self.forces:
            if f.slot == slot:
                return f
        raise InputError(f"parameter {name!r}: the suspension has no [spring.{slot}]; force elements: "
                         f"{', '.join(f.key for f in self.forces) or 'none'}")

    def _named_pipes(self, name: str) -> list:
        parts = name.split(".")
        pipes = list(self.pipes) if parts[0] == "pipe" else [p for p in self.pipes if p.name == parts[1]]
        if not pipes:
            raise InputError(f"parameter {name!r}: no such pipe; pipes: "
                             f"{', '.join(p.name for p in self.pipes) or '(none: closed spring)'}")
        return pipes

    def kind_of(self, name: str) -> str:
        """The kind of quantity (or the unit expression) of a named parameter, the laws' keys
        included: its :class:`~airspring.model.parameters.Parameter`'s ``unit``."""
        return Parameters(self)[name].unit

    @classmethod
    def parameter_kind(cls, name: str) -> str:
        """The kind of quantity of a component's named parameter (``"volume"``, ...); pipes as
        ``pipes.NAME.restriction|diameter|length`` or ``pipe.*`` (every pipe). The laws' keys:
        :meth:`kind_of`."""
        parts = name.split(".")
        if parts[0] == "pipes" and len(parts) == 3:
            name = "pipe." + parts[2]
        if name not in cls.PARAMETERS:
            raise InputError(f"parameter {name!r}: unknown; one of {', '.join(cls.PARAMETERS)} "
                             "or pipes.NAME.restriction|diameter|length")
        return cls.PARAMETERS[name]

    def parameter(self, name: str) -> float:
        """The value of a named parameter [SI] (see :meth:`with_parameter`); a law's key not
        given in the config is its default."""
        parts = name.split(".")
        if parts[0] in _netp.TABLES:
            return _netp.value(self, name)
        param = self.law_parameter(name)
        if param is not None:
            if len(parts) == 3 and parts[0] == "spring":
                given = dict(self._force_element(name).parameters)
            elif parts[0] in ("pipe", "pipes"):
                given = dict(self._named_pipes(name)[0].parameters)
            else:
                given = dict(getattr(self, parts[0]).thermal if parts[0] != "gas" else self.gas.parameters)
            value = given.get(parts[-1], param.default)
            if value is None:
                raise InputError(f"parameter {name!r}: not set (and the law has no default): give it in the "
                                 "config, or a start inside --bounds")
            return float(value)
        self.parameter_kind(name)
        if parts[0] in ("pipe", "pipes"):
            pipes = self.pipes if parts[0] == "pipe" else [p for p in self.pipes if p.name == parts[1]]
            if not pipes:
                raise InputError(f"parameter {name!r}: no such pipe; pipes: {', '.join(p.name for p in self.pipes)}")
            if parts[-1] == "restriction":
                return pipes[0].restriction_coefficient(self.gas)
            value = getattr(pipes[0], parts[-1])
            if value is None:
                raise InputError(f"parameter {name!r}: pipe {pipes[0].name!r} has no {parts[-1]}")
            return float(value)
        comp = getattr(self, parts[0])
        if comp is None:
            raise InputError(f"parameter {name!r}: the suspension has no {parts[0]}")
        value = getattr(comp, parts[1])
        if value is None:
            raise InputError(f"parameter {name!r}: not set")
        return float(value)

    def with_parameter(self, name: str, value: float) -> "Suspension":
        """A copy with one named parameter changed (validated again).

        Names: ``spring.height|area|area_slope|volume|volume_slope``, ``reservoir.volume``,
        ``load.mass``, ``load.pressure``, ``gas.temperature``, ``gas.polytropic_index``,
        ``pipes.NAME.restriction|diameter|length`` (one pipe) or ``pipe.*`` (every pipe). The static
        equilibrium ``p_g A_s = M g`` is kept: a new mass or area sets the pressure, a new pressure
        the mass. A restriction replaces diameter and length (the diameter is kept for the Reynolds
        number). A network's keys: ``chambers.NAME.volume``, ``connections.NAME.diameter|open``...
        (:mod:`~airspring.model.network_parameters`). The laws' keys (:meth:`law_parameter`: ``pipe.minor_loss``,
        ``spring.thermal_time_constant``, ``gas.wall_temperature``...) are set in the pipe's,
        chamber's or gas's parameters.
        """
        value = float(value)
        parts = name.split(".")
        if parts[0] in _netp.TABLES:  # a network's key (:mod:`.network_parameters`)
            return _netp.with_value(self, name, value)
        if self.law_parameter(name) is not None:
            key = parts[-1]
            if len(parts) == 3 and parts[0] == "spring":
                f = self._force_element(name)
                return self.replace(forces=tuple(
                    ForceElement(g.slot, g.law, {**dict(g.parameters), key: value}) if g is f else g
                    for g in self.forces))
            if parts[0] in ("pipe", "pipes"):
                chosen = {p.name for p in self._named_pipes(name)}
                return self.replace(pipes=tuple(
                    dataclasses.replace(p, parameters={**dict(p.parameters), key: value}) if p.name in chosen else p
                    for p in self.pipes))
            if parts[0] == "gas":
                return self.replace(gas=dataclasses.replace(self.gas, parameters={**dict(self.gas.parameters),
                                                                                   key: value}))
            comp = getattr(self, parts[0])
            return self.replace(**{parts[0]: dataclasses.replace(comp, thermal={**dict(comp.thermal), key: value})})
        self.parameter_kind(name)
        if parts[0] in ("pipe", "pipes"):
            if parts[0] == "pipes" and parts[1] not in [p.name for p in self.pipes]:
                raise InputError(f"parameter {name!r}: no such pipe; pipes: {', '.join(p.name for p in self.pipes)}")
            field = parts[-1]
            new = []
            for p in self.pipes:
                if parts[0] == "pipes" and p.name != parts[1]:
                    new.append(p)
                elif field == "restriction":
                    keep = restriction_law({p.law})
                    new.append(Pipe(name=p.name, restriction=value, diameter=p.diameter, law=keep,
                                    parameters=p.law_keys if keep == p.law else ()))
                else:
                    if p.restriction is not None:
                        raise InputError(f"parameter {name!r}: pipe {p.name!r} is given by its restriction")
                    new.append(dataclasses.replace(p, **{field: value}))
            return self.replace(pipes=tuple(new))
        comp = getattr(self, parts[0])
        if comp is None:
            raise InputError(f"parameter {name!r}: the suspension has no {parts[0]}")
        changes = {parts[1]: value}
        load = self.load
        if name == "load.mass":
            changes["pressure"] = value * load.gravity / self.spring.area
        elif name == "load.pressure" and load.mass is not None:
            changes["mass"] = value * self.spring.area / load.gravity
        elif name == "spring.area" and load.mass is not None:
            load = dataclasses.replace(load, pressure=load.mass * load.gravity / value)
        new_comp = dataclasses.replace(comp, **changes)
        if parts[0] == "spring":
            return self.replace(spring=new_comp, load=load)
        return self.replace(**{parts[0]: new_comp})

    def at_mass(self, mass: float, *, name: str = "load.mass") -> "Suspension":
        """The suspension carrying another sprung mass at the same height: the static solution of a
        levelling valve, which keeps the spring at ``spring.height`` and lets the static pressure
        rise to carry the load, ``P0 - p_atm = M g / A_s(z0)`` (the static air masses follow from
        P0 and the volumes).

        Parameters
        ----------
        mass : float
            Sprung mass M [kg], within the limits of a mass.
        name : str
            How the caller calls the mass (an option, ``--mass``), for the error.

        Raises
        ------
        InputError
            Naming ``name``, the mass and what is allowed: a mass outside the limits of a mass, or
            one whose static gauge pressure ``M g / A_s(z0)`` is outside the limits of a pressure
            (the spring cannot carry it at its height).
        """
        mass = checks.within(name, mass, "mass")
        g, area = self.load.gravity, self.spring.area
        pressure, lim = mass * g / area, checks.LIMITS["pressure"]
        if not lim.lo <= pressure <= lim.hi:
            raise InputError(
                f"{name} = {mass:.6g} kg: the spring would need the static gauge pressure M g / A_s(z0) = "
                f"{pressure:.6g} Pa to carry it at spring.height = {self.spring.height:.6g} m (A_s = {area:.6g} m^2, "
                f"g = {g:.6g} m/s^2), outside {lim.text()} (the limits of a pressure): the mass must be in "
                f"[{lim.lo * area / g:.6g} kg, {lim.hi * area / g:.6g} kg]")
        return self.with_parameter("load.mass", mass)

    def without_mass(self) -> "Suspension":
        """The same suspension on the stiffness rig (no sprung mass, so no wheel under it)."""
        return self.replace(load=dataclasses.replace(self.load, mass=None), wheel=None)
