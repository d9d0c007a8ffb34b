"""The levelling valve as a part of the model core: a height sensor with a dead band and a delay,
filling a chamber from a supply and exhausting it to the atmosphere through ISO 6358 valves
(config table ``[levelling]``, :class:`airspring.model.vehicle.Levelling`).

Equations (B designs, SI):

* **sensor** -- the height error ``e_h = z - z0`` (z0 = ``spring.height``, the ride height) through
  a delay; with ``sensor = ["left", "right"]`` (a network's springs, a valve per axle) the mean of
  those springs' deflections, ``e_h = sum_k (z_k - z0_k) / n`` (each spring's height as the rig gives
  it: on the stiffness rig ``z_k - z0_k = pattern_k (z - z0)``). ``delay_kind = "lag"``: one
  first-order lag of time constant ``delay``, ``dh/dt = (e_h - h) / delay`` (state ``level.h``).
  ``delay_kind = "dead_time"``: a chain of
  :data:`DEAD_TIME_STAGES` = 6 equal lags of ``delay / 6`` each (states ``level.h1`` ...
  ``level.h6``, the sensed height the last). Why a chain and not a Pade approximant: a Pade
  approximant's step response jumps the wrong way first (a non-minimum-phase zero), and a
  dead-band switch would act on that false signal; the chain's step response is monotone and
  smooth. Its error against the pure delay: the mean delay is exactly ``delay``, the spread of
  the arrival of a step is ``delay / sqrt(6)`` (41 %): a step of the height error reaches 10 %
  of its size at 0.53 ``delay``, 50 % at 0.95 ``delay`` and 90 % at 1.55 ``delay`` (a pure delay:
  all at 1). For a re-levelling over seconds behind a sensor delay of a fraction of a second
  this shifts the valve's switching by a fraction of the delay.
* **valves** -- the sensed height ``h`` opens the fill valve below ``-dead_band`` and the exhaust
  valve above ``+dead_band``, each with an opening ``o = s((|h| - dead_band) / w)``, ``s(x) =
  3 x^2 - 2 x^3`` on [0, 1] (0 below, 1 above: once continuously differentiable, so the
  integrator and Newton see a smooth law), over a width ``w`` = :data:`OPENING_WIDTH` = 10 % of
  the dead band. Inside the dead band both valves are exactly closed.
* **flows** -- each valve is an ISO 6358 orifice (:class:`airspring.physics.orifice.OrificeFlow`,
  the law itself, not a copy): the fill from the supply at ``supply_pressure`` (gauge; a network's
  supply node instead when it has one, at its pressure) into the chamber ``into`` (the spring, the
  reservoir, or any chamber of a network by name), the exhaust from the chamber to the atmosphere
  (a network's atmosphere node: the gas's atmospheric pressure), ``mdot = o * mdot_ISO``; an
  orifice passes air both ways, so a supply below the chamber's pressure would take air back (the
  level run refuses such a supply). The chamber's air mass rate gains ``mdot_fill - mdot_exhaust``.
* **air counters** -- ``level.air_in`` and ``level.air_out`` [kg] integrate the two flows, so the
  air balance ``air_in - air_out = change of the chambers' air`` is a linear invariant of the
  model (:meth:`airspring.model.core.Model.invariants`) and holds to rounding in any of the
  integrators (they keep linear invariants exactly with the analytic Jacobian).

Where the valve is not: the model core includes it only when asked (``Model(...,
levelling=True)``, the level run of :mod:`airspring.analysis.load_step`). The linearization, the
closed forms, harmonic balance and every other run leave it out: the valve acts over seconds to
minutes, far below the suspension's modes, and inside its dead band (where a small excitation
about the ride height stays) it is exactly closed, so leaving it out is the valve closed. A
suspension without ``[levelling]`` is not changed at all.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..physics.flow import FlowEval
from ..physics.orifice import OrificeFlow

__all__ = ["LevellingValve", "DEAD_TIME_STAGES", "OPENING_WIDTH", "opening", "levelling_chamber", "sensor_springs",
           "supply_gauge_pressure"]

#: Lags in the chain that stands for a dead time.
DEAD_TIME_STAGES = 6
#: Width of a valve's opening, from closed at the dead band's edge to fully open, as a fraction of
#: the dead band [-].
OPENING_WIDTH = 0.1


def _open(o) -> bool:
    """Whether a valve of opening ``o`` (a float, or an array over designs) is open anywhere."""
    return o > 0.0 if isinstance(o, float) else bool(np.any(o))


def opening(xi):
    """The opening ``s(xi) = 3 xi^2 - 2 xi^3`` clipped to [0, 1] and ``ds/dxi`` (C1 smoothstep;
    xi a float or an array)."""
    if isinstance(xi, float):
        x = min(max(xi, 0.0), 1.0)
    else:
        x = np.clip(xi, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x)


def levelling_chamber(suspension) -> int:
    """The core's index of the chamber ``levelling.into`` names: "spring" the first spring (0),
    "reservoir" today's reservoir (1); in a network any chamber by its name. InputError naming the
    key, its value and the chambers allowed."""
    lv, net = suspension.levelling, suspension.network
    into = lv.into
    if net is None:
        if into == "spring":
            return 0
        if into == "reservoir":
            if suspension.reservoir is None:
                raise InputError("levelling.into = 'reservoir' but the suspension has no reservoir: use into = "
                                 "\"spring\" or add [reservoir]")
            return 1
        raise InputError(f"levelling.into = {into!r}: must be one of 'spring', 'reservoir' (without a network)")
    if into == "spring" and into not in net.names:
        return 0
    if into in net.node_names:
        raise InputError(f"levelling.into = {into!r}: a boundary node (supply, atmosphere); the valve fills and "
                         f"exhausts a chamber: one of {', '.join(net.chamber_names)}")
    if into not in net.chamber_names:
        raise InputError(f"levelling.into = {into!r}: no such chamber; chambers: {', '.join(net.chamber_names)} "
                         "(or 'spring', the first spring)")
    return net.index(into)


def sensor_springs(suspension) -> tuple[int, ...]:
    """The springs ``levelling.sensor`` names, as spring indices (0 the first spring, k the
    network's further spring k); ``(0,)`` by default. InputError naming the allowed springs."""
    names = suspension.levelling.sensor
    if not names:
        return (0,)
    net = suspension.network
    springs = (net.spring,) + tuple(k.name for k in net.springs) if net is not None else ("spring",)
    out = []
    for name in names:
        if name not in springs:
            raise InputError(f"levelling.sensor = {list(names)!r}: {name!r} is no spring chamber; springs: "
                             f"{', '.join(springs)}")
        out.append(springs.index(name))
    return tuple(out)


def supply_gauge_pressure(suspension) -> float:
    """The gauge pressure [Pa] the levelling valve fills from: the network's supply node's, else
    ``levelling.supply_pressure``; InputError when neither or both give it."""
    node = suspension.network.node("supply") if suspension.network is not None else None
    given = suspension.levelling.supply_pressure
    if node is None and given is None:
        raise InputError("levelling.supply_pressure is missing: give the supply's gauge pressure, e.g. \"10 bar\" (or "
                         "a supply node in the network: [chambers.NAME] kind = \"supply\", pressure = \"10 bar\")")
    if node is not None and given is not None:
        raise InputError(f"levelling.supply_pressure = {given / 1e5:.6g} bar and the supply node chambers.{node.name} "
                         f"(pressure = {node.pressure / 1e5:.6g} bar): the valve fills from the node; give one of them")
    return given if node is None else node.pressure


class LevellingValve:
    """The levelling valve of B designs of one :class:`~airspring.model.core.Model`.

    Parameters
    ----------
    suspensions : list of Suspension
        Each with ``levelling`` (the same ``delay_kind`` and ``into`` for all).
    thermal : bool
        Whether the model's chamber law has a temperature (not supported: InputError).

    Attributes
    ----------
    state_names : tuple of str
        Without the ``level.`` prefix: the sensor's states, then ``air_in``, ``air_out``.
    chamber : int
        The chamber the valve fills and exhausts (0 spring, 1 reservoir).
    start : int
        Index of the first of its states in the model's layout (set by the core).
    """

    def __init__(self, suspensions, thermal: bool = False) -> None:
        missing = [s.name for s in suspensions if s.levelling is None]
        if missing:
            raise InputError(f"pipe {missing[0]!r}: no levelling valve: the config has no [levelling] table (give "
                             "supply_pressure, fill_conductance, exhaust_conductance, critical_pressure_ratio, "
                             "dead_band, delay)")
        lv = [s.levelling for s in suspensions]
        kinds, into = {v.delay_kind for v in lv}, {levelling_chamber(s) for s in suspensions}
        sensors = {sensor_springs(s) for s in suspensions}
        if len(kinds) > 1 or len(into) > 1 or len(sensors) > 1:
            raise InputError("a model's designs must share levelling.delay_kind, levelling.into and levelling.sensor")
        if thermal:
            raise InputError("levelling with gas.thermal = 'heat_transfer' is not supported: the valves' enthalpy "
                             "flows are not modelled; use an isothermal, polytropic or adiabatic chamber law")
        self.kind = kinds.pop()
        self.chamber = into.pop()
        self.sensors = sensors.pop()
        stages = 1 if self.kind == "lag" else DEAD_TIME_STAGES
        sensor = ("h",) if stages == 1 else tuple(f"h{k + 1}" for k in range(stages))
        self.state_names = sensor + ("air_in", "air_out")
        self.stages = stages
        col = lambda f: np.array([f(s) for s in suspensions], float)  # noqa: E731
        self.z0 = col(lambda s: s.spring.height)
        heights = lambda s: [s.spring.height] + [k.spring.height for k in s.topology().springs]  # noqa: E731
        self.z0s = [col(lambda s: heights(s)[k]) for k in self.sensors]  # each sensed spring's ride height
        self.dead_band = col(lambda s: s.levelling.dead_band)
        self.width = OPENING_WIDTH * self.dead_band
        self.rate = stages / col(lambda s: s.levelling.delay)  # 1 / (time constant of one stage)
        self.p_supply = col(lambda s: supply_gauge_pressure(s) + s.gas.atmospheric_pressure)
        self.p_atm = col(lambda s: s.gas.atmospheric_pressure)
        T = col(lambda s: s.gas.temperature)
        b = col(lambda s: s.levelling.critical_pressure_ratio)
        self.fill = OrificeFlow(col(lambda s: s.levelling.fill_conductance), b, 0.5, T)
        self.exhaust = OrificeFlow(col(lambda s: s.levelling.exhaust_conductance), b, 0.5, T)
        self.start = 0

    # -- the core's bookkeeping -------------------------------------------------------------------
    def take(self, index) -> "LevellingValve":
        new = object.__new__(LevellingValve)
        new.__dict__.update(self.__dict__)
        for k in ("z0", "dead_band", "width", "rate", "p_supply", "p_atm"):
            setattr(new, k, getattr(self, k)[index])
        new.z0s = [z[index] for z in self.z0s]
        new.fill, new.exhaust = (OrificeFlow(o.sonic_conductance[index], o.critical_pressure_ratio[index], 0.5,
                                             o.temperature[index]) for o in (self.fill, self.exhaust))
        return new

    def scalar(self) -> "LevellingValve":
        """This one-design part with float parameters (the core's fast path)."""
        new = object.__new__(LevellingValve)
        new.__dict__.update(self.__dict__)
        for k in ("z0", "dead_band", "width", "rate", "p_supply", "p_atm"):
            setattr(new, k, float(getattr(self, k)[0]))
        new.z0s = [float(z[0]) for z in self.z0s]
        new.fill, new.exhaust = (OrificeFlow(float(o.sonic_conductance[0]), float(o.critical_pressure_ratio[0]),
                                             0.5, float(o.temperature[0])) for o in (self.fill, self.exhaust))
        return new

    @property
    def states(self) -> slice:
        return slice(self.start, self.start + len(self.state_names))

    @property
    def air_in(self) -> int:
        """Index of ``level.air_in`` in the model's states (``air_out`` follows it)."""
        return self.start + self.stages

    def state_scales(self, air_mass):
        """Typical magnitudes (B, n_q): the dead band for the sensor, the chambers' static air
        mass ``air_mass`` (B,) [kg] for the counters."""
        B = self.z0.size
        return np.column_stack([np.broadcast_to(self.dead_band, (B,))] * self.stages + [air_mass, air_mass])

    # -- the equations ----------------------------------------------------------------------------
    def add(self, cols, heights, P, gP, rates, grads, gdm, chamber_mass, jacobian):
        """Add the valve to the core's assembly (in place): the sensor's and counters' rates, the
        flows into the chamber's air-mass rate (``rates``, and its sparse gradient ``gdm``), and
        the gradients of its own states' rates (``grads``).

        ``heights``: each spring's height [m] and its gradient ``(z_k, gz_k)`` (the first spring
        first); ``P``, ``gP``: the chambers' pressures [Pa] and gradients. Returns its signals:
        ``sensed_height`` [m], ``fill_opening``, ``exhaust_opening`` [-], ``fill_flow``,
        ``exhaust_flow`` [kg/s] (into and out of the chamber).
        """
        s0, ns, k = self.start, self.stages, self.rate
        h = [cols[s0 + j] for j in range(ns)]
        if len(self.sensors) == 1:  # one spring's deflection
            z, gz = heights[self.sensors[0]]
            upstream = z - self.z0s[0]
        else:  # the mean deflection of the sensed springs
            w = 1.0 / len(self.sensors)
            upstream = sum(heights[i][0] - z0 for i, z0 in zip(self.sensors, self.z0s)) * w
            gz = {}
            for i in self.sensors:
                for c, v in heights[i][1].items():
                    gz[c] = gz.get(c, 0.0) + w * v
        for j in range(ns):
            rates[s0 + j] = k * (upstream - h[j])
            if jacobian:
                g = {c: k * v for c, v in gz.items()} if j == 0 else {s0 + j - 1: k}
                g[s0 + j] = g.get(s0 + j, 0.0) - k
                grads[s0 + j] = g
            upstream = h[j]
        hs, isens = h[-1], s0 + ns - 1
        c = self.chamber
        Pc = P[c]
        o_f, do_f = opening((-hs - self.dead_band) / self.width)
        o_e, do_e = opening((hs - self.dead_band) / self.width)
        # a closed valve (o = 0, and then do/dh = 0) passes nothing: its law is not evaluated
        closed = FlowEval(0.0, 0.0, 0.0)
        fill = self.fill.mass_flow(self.p_supply, Pc) if _open(o_f) else closed
        exhaust = self.exhaust.mass_flow(Pc, self.p_atm) if _open(o_e) else closed
        mf, mf_dn, me, me_up = fill.mdot, fill.d_down, exhaust.mdot, exhaust.d_up
        qf, qe = o_f * mf, o_e * me
        im = chamber_mass[c]
        rates[im] = rates[im] + qf - qe
        rates[self.air_in] = qf
        rates[self.air_in + 1] = qe
        if jacobian:
            gf = {j: o_f * mf_dn * v for j, v in gP[c].items()}
            gf[isens] = gf.get(isens, 0.0) - mf * do_f / self.width
            ge = {j: o_e * me_up * v for j, v in gP[c].items()}
            ge[isens] = ge.get(isens, 0.0) + me * do_e / self.width
            g = dict(gdm[c])
            for j, v in gf.items():
                g[j] = g.get(j, 0.0) + v
            for j, v in ge.items():
                g[j] = g.get(j, 0.0) - v
            gdm[c] = g
            grads[self.air_in] = gf
            grads[self.air_in + 1] = ge
        return {"sensed_height": hs, "fill_opening": o_f, "exhaust_opening": o_e, "fill_flow": qf,
                "exhaust_flow": qe}


def chain_step_fractions(stages: int = DEAD_TIME_STAGES, fractions=(0.1, 0.5, 0.9)) -> list[float]:
    """Times [in units of the delay] at which the step response of ``stages`` equal lags (total
    mean delay 1) reaches each fraction: the dead-time approximation's error (module docstring)."""
    from scipy.special import gammaincinv

    return [float(gammaincinv(stages, f) / stages) for f in fractions]

