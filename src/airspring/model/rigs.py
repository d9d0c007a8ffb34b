"""Rigs: what holds the suspension and drives it. Each rig owns its states and outputs.

* :class:`MassRig` -- a sprung mass M on the spring, base displacement y(t) as the input, states
  ``x, v`` (absolute position and velocity of the mass), height ``z = z0 + x - y``, Newton
  ``M dv/dt = F - M g`` with the spring force ``F = (P_s - p_atm) A_s(z)`` (Nieto et al. 2008,
  eqs. 1, 17; docs/theory.md section 6);
* :class:`StiffnessRig` -- the height driven, ``z = z0 + e(t)``, no states; the output is the
  force (docs/theory.md section 6);
* :class:`QuarterCarRig` -- the quarter car: the body (mass M) on the spring unit, the wheel
  (mass m_w) on a one-sided tyre driven by the road ``y = e(t)``;
* :class:`PortsRig` -- each spring of the network driven by a caller through its own port: a unit
  mass per spring, no gravity, the rates of its velocity state the spring unit's force (the
  vehicle's corners that share one network, :mod:`airspring.model.corner_group`).

Spring heights: a rig gives the first spring's height; the further springs of a network move by
their pattern, ``z_k = z0_k + pattern_k (z - z0)`` (:meth:`Rig.spring_heights`), and the rig's
states move under the generalized force ``F = sum_k pattern_k F_k`` -- except on a rig with
:attr:`Rig.per_spring` (the ports rig), whose states hold every spring's deflection and rate and
whose rates take each spring's force ``F_k``.

The force a rig's states move under is the spring unit's: the air spring's, less a damper's, plus
the stops' (:mod:`airspring.model.force_elements`). A rig also gives the spring's extension
velocity ``dz/dt`` (:meth:`Rig.height_rate`), which the damper needs, and may use the input's
time derivative ``edot`` (the tyre's damping): the core's input-rate contract.

A rig is built for a batch of B suspensions (its parameters are arrays of shape (B,)); the core
(:mod:`airspring.model.core`) asks it for the height and its derivatives, and for its own states'
rates given the spring force.

A rig also owns what the analyses decide by it (class attributes and class methods, so that they
need no built rig): its input and output (names and labels), whether it needs a sprung mass, the
suspension as it drives it (:meth:`Rig.on_rig`), its frequency response from the periodic steady
state's first harmonics (:meth:`Rig.response`: ``X1/Y1`` or ``-F1/Z1``) and from the linear model
(:meth:`Rig.linear_response`), the spring's extension per unit input (:meth:`Rig.linear_travel`:
the height band the run needs, its validity band) and its parameter block in the compiled kernel
(:meth:`Rig.packed`). A new rig is one subclass here; the analyses and engines need no change.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from ..errors import InputError

__all__ = ["Rig", "MassRig", "StiffnessRig", "QuarterCarRig", "PortsRig", "RIGS", "rig_class", "analysis_rig"]


class Rig:
    """Base class of a rig for B suspensions.

    The core passes the rig's states as components (``ur[j]``: a (B,) array, or a float for a
    single design) and the input e; the rig returns values and sparse partial derivatives
    (``{rig state index: value}``), so one formula serves batches and single runs.

    Attributes
    ----------
    name : str
    state_names : tuple of str
    primary_output : str
        The output whose harmonics measure a periodic steady state ("x" or "force").
    response_kind : str
        The frequency response the rig gives (``FrequencyResponse.kind``): "transmissibility"
        (X1/Y1) or "stiffness" (k = -F1/Z1 [N/m]).
    input_name, input_label, output_name, output_label : str
        The input (``"y"``, base or road displacement, or ``"z"``, the driven height) and the
        output of the response (``"x"``, the mass's displacement, or ``"force"``), and their labels.
    requires_mass : bool
        The rig needs ``load.mass`` (a rig without it ignores any mass: :meth:`on_rig`).
    drives_height : bool
        The height is the input, ``z = z0 + e``: the band ``z0 +- a`` must lie in the spring
        laws' range before a run.
    undamped_pole : bool
        A closed spring on this rig has an undamped resonance (the linear response is infinite at
        its natural frequency).
    extra_outputs : tuple of str
        Further outputs the rig's frequency response gives per unit input (the quarter car's body
        acceleration, travel and dynamic tyre load): each a signal and a first harmonic.
    lower_state : int or None
        The rig state the spring's lower end follows (the wheel's ``x_w``), None where it is the
        input (the base); the spring's deflection is ``x - that`` (:meth:`deflection`).
    per_spring : bool
        The rig drives every spring of the network itself (:meth:`spring_heights`,
        :meth:`spring_height_rates`) and its :meth:`rates` take the list of the springs' forces
        ``F_k`` (``d/dforce`` per state a ``{spring k: value}``); else the further springs move by
        their pattern and :meth:`rates` take the generalized force ``sum_k pattern_k F_k``.
    analysable : bool
        A user may name the rig in an analysis (a simulation, a steady state, a harmonic balance, a
        frequency response, a step, a sweep); False for a building block of another model (the
        ports rig: the vehicle's composite), refused there by :func:`analysis_rig`.
    purpose : str
        What the rig is for, in a refusal's message (:func:`analysis_rig`).
    """

    name: ClassVar[str] = ""
    state_names: ClassVar[tuple[str, ...]] = ()
    primary_output: ClassVar[str] = "force"
    kinematic: ClassVar[tuple[tuple[int, int], ...]] = ()
    response_kind: ClassVar[str] = "stiffness"
    input_name: ClassVar[str] = "z"
    input_label: ClassVar[str] = "z - z0 [m]"
    output_name: ClassVar[str] = "force"
    output_label: ClassVar[str] = "k = -F1/Z1 [N/m]"
    requires_mass: ClassVar[bool] = False
    drives_height: ClassVar[bool] = True
    undamped_pole: ClassVar[bool] = False
    extra_outputs: ClassVar[tuple[str, ...]] = ()
    lower_state: ClassVar[int | None] = None
    per_spring: ClassVar[bool] = False
    analysable: ClassVar[bool] = True
    purpose: ClassVar[str] = ""

    # -- what the analyses take from the rig (no built rig needed) ---------------------------------
    @classmethod
    def on_rig(cls, suspension):
        """The suspension as the rig drives it: without its mass on a rig that needs none (a
        rig that needs one checks it when built)."""
        return suspension if cls.requires_mass else suspension.without_mass()

    @classmethod
    def response(cls, harmonics: dict):
        """The frequency response from the periodic steady state's first harmonics
        (:func:`airspring.solvers.steady.steady_states`): ``-F1/Z1`` [N/m] on a driven height,
        else ``X1/Y1`` [-] (the mass's displacement over the input's; docs/theory.md section 3)."""
        h = harmonics
        if cls.output_name == "force":
            return -h["force"] / h["z"]
        return h[cls.output_name] / h["excitation"]

    @classmethod
    def extra_responses(cls, harmonics: dict) -> dict:
        """:attr:`extra_outputs` per unit input, from the first harmonics (those present)."""
        return {k: harmonics[k] / harmonics["excitation"] for k in cls.extra_outputs if k in harmonics}

    @classmethod
    def linear_response(cls, lm, f):
        """The linear model ``lm``'s response at f [Hz]: ``lm.stiffness(f)`` (eq. 24) or
        ``lm.transmissibility(f)`` (eq. 30, or the quarter car's body over road)."""
        return lm.stiffness(f) if cls.response_kind == "stiffness" else lm.transmissibility(f)

    @classmethod
    def linear_travel(cls, lm, f):
        """The spring's extension per unit input at f [Hz] in the linear model: 1 on a driven
        height, ``X/Y - 1`` on the mass rig (the rig's height band is ``z0 +- a |this|``)."""
        return np.ones(np.shape(f)) if cls.drives_height else lm.transmissibility(f) - 1.0

    def deflection(self, ur, e):
        """The spring's deflection ``z - z0`` [m] from the rig's states and the input."""
        if self.drives_height:
            return e
        return ur[0] - (e if self.lower_state is None else ur[self.lower_state])

    def packed(self) -> list:
        """Design 0's parameter block in the compiled kernel (layout: :mod:`.assembly`)."""
        return [_first(self.z0)]

    def __init__(self, suspensions) -> None:
        self.z0 = np.array([s.spring.height for s in suspensions], float)

    @property
    def uses_input_rate(self) -> bool:
        """True when the rig's own rates depend on the input's derivative (the tyre's damping)."""
        return False

    def height(self, ur, e):
        """Spring height ``z`` [m], ``{j: dz/d ur[j]}`` and ``dz/de``."""
        raise NotImplementedError

    def height_rate(self, ur, e, edot):
        """Extension velocity ``dz/dt`` [m/s], ``{j: d/d ur[j]}`` and ``d/d edot``."""
        raise NotImplementedError

    def spring_heights(self, ur, e, further):
        """Each spring's height ``z_k`` [m], ``{j: dz_k/d ur[j]}`` and ``dz_k/de``: the first
        spring's :meth:`height`, the further springs' ``z_k = z0_k + pattern_k (z - z0)``
        (``further``: their ``(z0_k, pattern_k)``)."""
        z, g, de = self.height(ur, e)
        out = [(z, g, de)]
        for z0k, pk in further:
            out.append((z0k + pk * (z - self.z0), {j: pk * c for j, c in g.items()}, pk * de))
        return out

    def spring_height_rates(self, ur, e, edot, further):
        """Each spring's ``dz_k/dt`` [m/s], ``{j: d/d ur[j]}`` and ``d/d edot``
        (:meth:`spring_heights`: ``pattern_k dz/dt``)."""
        zd, g, de = self.height_rate(ur, e, edot)
        out = [(zd, g, de)]
        for _, pk in further:
            out.append((pk * zd, {j: pk * c for j, c in g.items()}, pk * de))
        return out

    def rates(self, ur, e, force, edot=0.0):
        """Rates of the rig's states given the spring unit's force [N] and the input's rate
        ``edot``: ``(rates, d/d ur, d/dforce, d/de, d/d edot)``, each a tuple over the rig's states
        (``d/d ur`` as ``{j: value}`` per state)."""
        raise NotImplementedError

    def signals(self, ur, e, force=0.0, edot=0.0) -> dict:
        """Named outputs of the rig (displacements...)."""
        return {}

    def state_scales(self) -> np.ndarray:
        """Typical magnitude of each rig state, (B, n_r)."""
        return np.ones((self.z0.size, len(self.state_names)))

    def take(self, index) -> "Rig":
        new = object.__new__(type(self))
        for k, v in vars(self).items():
            object.__setattr__(new, k, np.asarray(v)[index] if isinstance(v, np.ndarray) else v)
        return new


class StiffnessRig(Rig):
    """The stiffness rig: top locked, bottom driven, ``z = z0 + e(t)``; no states."""

    name = "stiffness"
    state_names = ()
    primary_output = "force"

    def height(self, ur, e):
        return self.z0 + e, {}, 1.0

    def height_rate(self, ur, e, edot):
        return edot, {}, 1.0

    def rates(self, ur, e, force, edot=0.0):
        return (), (), (), (), ()


class MassRig(Rig):
    """The mass rig: sprung mass M on the spring, base displacement ``y = e(t)``.

    States ``x`` [m] (absolute displacement of the mass from its static position) and ``v``
    [m/s]; ``z = z0 + x - y``; ``dv/dt = F / M - g``.
    """

    name = "mass"
    state_names = ("x", "v")
    primary_output = "x"
    #: (position, velocity) pairs of rig states: d x/dt = v exactly (harmonic balance uses it)
    kinematic = ((0, 1),)
    response_kind = "transmissibility"
    input_name, input_label = "y", "y [m]"
    output_name, output_label = "x", "X1/Y1 [-]"
    requires_mass = True
    drives_height = False
    undamped_pole = True

    def __init__(self, suspensions) -> None:
        super().__init__(suspensions)
        for s in suspensions:
            if s.mass is None:
                raise InputError(f"pipe {s.name!r}: the mass rig needs a sprung mass: load.mass is not set")
        self.M = np.array([s.mass for s in suspensions], float)
        self.g = np.array([s.load.gravity for s in suspensions], float)
        # velocity scale: 1 mm at the closed spring's natural frequency
        self._vscale = np.array([1e-3 * math.sqrt(max(s.static_pressure * s.spring.volume_slope * s.spring.area
                                                      / s.spring.volume, 1.0) / s.mass) for s in suspensions])

    def height(self, ur, e):
        return self.z0 + ur[0] - e, {0: 1.0}, -1.0

    def height_rate(self, ur, e, edot):
        return ur[1] - edot, {1: 1.0}, -1.0

    def rates(self, ur, e, force, edot=0.0):
        return (ur[1], force / self.M - self.g), ({1: 1.0}, {}), (0.0, 1.0 / self.M), (0.0, 0.0), (0.0, 0.0)

    def signals(self, ur, e, force=0.0, edot=0.0) -> dict:
        return {"x": ur[0], "v": ur[1], "y": e}

    def state_scales(self) -> np.ndarray:
        return np.column_stack([np.full(self.M.size, 1e-3), self._vscale])

    def packed(self) -> list:
        return [_first(self.z0), _first(self.M), _first(self.g)]


class QuarterCarRig(Rig):
    """The quarter car: the body (sprung mass M = ``load.mass``) on the spring unit, the wheel
    (unsprung mass m_w) on its tyre, the road ``y = e(t)`` under the tyre.

    States ``x, v`` (body) and ``x_w, v_w`` (wheel), absolute displacements from the static
    position [m] and velocities [m/s]; ``z = z0 + x - x_w``. With the spring unit's force F
    (air, damper, stops) and the tyre's contact force

    ``F_t = max(0, F_t0 + k_t (y - x_w) + c_t (dy/dt - v_w))``, ``F_t0 = (M + m_w) g``

    (the tyre never pulls: where the bracket is negative the wheel is in flight),
    ``M dv/dt = F - M g`` and ``m_w dv_w/dt = F_t - F - m_w g``. The tyre's damping makes the
    rates depend on the road's velocity ``dy/dt`` (the core's ``edot``).
    """

    name = "quarter"
    state_names = ("x", "v", "x_w", "v_w")
    primary_output = "x"
    kinematic = ((0, 1), (2, 3))
    response_kind = "transmissibility"
    input_name, input_label = "y", "y (road) [m]"
    output_name, output_label = "x", "X1/Y1 (body over road) [-]"
    requires_mass = True
    drives_height = False
    #: body acceleration [1/s^2], travel [-] and dynamic tyre load [N/m] per road displacement
    extra_outputs = ("a", "travel", "tyre_force")
    lower_state = 2

    @classmethod
    def linear_travel(cls, lm, f):
        """The suspension's travel per road displacement, ``(X - X_w)/Y`` (``lm.travel``)."""
        return lm.travel(f)

    def __init__(self, suspensions) -> None:
        super().__init__(suspensions)
        for s in suspensions:
            if s.wheel is None or s.mass is None:
                raise InputError(f"pipe {s.name!r}: the quarter car needs [wheel] and load.mass")
        col = lambda f: np.array([f(s) for s in suspensions], float)  # noqa: E731
        self.M = col(lambda s: s.mass)
        self.g = col(lambda s: s.load.gravity)
        self.mw = col(lambda s: s.wheel.mass)
        self.kt = col(lambda s: s.wheel.tyre_stiffness)
        self.ct = col(lambda s: s.wheel.tyre_damping)
        self.Ft0 = (self.M + self.mw) * self.g
        self._vscale = np.array([1e-3 * math.sqrt(max(s.static_pressure * s.spring.volume_slope * s.spring.area
                                                      / s.spring.volume, 1.0) / s.mass) for s in suspensions])
        self._wscale = 1e-3 * np.sqrt(self.kt / self.mw)

    @property
    def uses_input_rate(self) -> bool:
        return bool(np.any(np.asarray(self.ct) != 0.0))

    def height(self, ur, e):
        return self.z0 + ur[0] - ur[2], {0: 1.0, 2: -1.0}, 0.0

    def height_rate(self, ur, e, edot):
        return ur[1] - ur[3], {1: 1.0, 3: -1.0}, 0.0

    def tyre(self, ur, e, edot):
        """The contact force F_t [N] and whether the tyre touches the road (1.0 or 0.0)."""
        raw = self.Ft0 + self.kt * (e - ur[2]) + self.ct * (edot - ur[3])
        on = (raw > 0.0) * 1.0
        return raw * on, on

    def rates(self, ur, e, force, edot=0.0):
        Ft, on = self.tyre(ur, e, edot)
        kw, cw = on * self.kt / self.mw, on * self.ct / self.mw
        return ((ur[1], force / self.M - self.g, ur[3], (Ft - force) / self.mw - self.g),
                ({1: 1.0}, {}, {3: 1.0}, {2: -kw, 3: -cw}),
                (0.0, 1.0 / self.M, 0.0, -1.0 / self.mw), (0.0, 0.0, 0.0, kw), (0.0, 0.0, 0.0, cw))

    def signals(self, ur, e, force=0.0, edot=0.0) -> dict:
        Ft, on = self.tyre(ur, e, edot)
        return {"x": ur[0], "v": ur[1], "a": force / self.M - self.g, "x_w": ur[2], "v_w": ur[3], "y": e,
                "travel": ur[0] - ur[2], "tyre_force": Ft - self.Ft0, "contact": on > 0.5}

    def state_scales(self) -> np.ndarray:
        B = self.M.size
        return np.column_stack([np.full(B, 1e-3), self._vscale, np.full(B, 1e-3), self._wscale])

    def packed(self) -> list:
        return [_first(x) for x in (self.z0, self.M, self.g, self.mw, self.kt, self.ct, self.Ft0)]


class PortsRig(Rig):
    """Every spring of the network driven through its own port: a unit mass per spring, no gravity.

    For a network of S springs (the first spring, then the further springs in chamber order) the
    states are, per spring k, ``d_k = z_k - z0_k`` [m] (its deflection) and ``w_k = dz_k/dt``
    [m/s], named ``"<chamber>.d"`` and ``"<chamber>.w"`` (the network's chamber names:
    ``"spring.d"``, ``"FR.spring.w"``). Their rates are

    ``dd_k/dt = w_k``,  ``dw_k/dt = F_k``

    with ``F_k = (P_k - p_atm) A_k(z_k) + sum_e F_e(z_k, w_k, q_e)`` the spring unit's force of
    spring k [N] (its air force and the force elements attached to it,
    :mod:`airspring.model.force_elements`): rows ``2k + 1`` of the rates and the Jacobian are
    ``F_k`` and its exact gradient, for a caller that moves the spring ends itself (the vehicle,
    :mod:`airspring.model.vehicle_linear`). The input e is unused. With one spring this is the mass
    rig with ``M = 1 kg`` and ``g = 0`` (Nieto et al. 2008, eq. 17). Signals: ``force`` the first
    spring's ``F_0``, each spring's ``F_k`` as ``"F_k"`` (``"F_0"``, ``"F_1"``...), ``x``, ``v`` the
    first spring's ``d_0``, ``w_0``.
    """

    name = "ports"
    primary_output = "force"
    response_kind = "stiffness"
    input_name, input_label = "e", "e (unused) [-]"
    requires_mass = False
    drives_height = False
    per_spring = True
    analysable = False
    purpose = ("each spring driven through its own port, a building block of the vehicle's composite "
               "(airspring.model.vehicle_units.from_ports, airspring.model.vehicle_nonlinear)")

    def __init__(self, suspensions) -> None:
        super().__init__(suspensions)
        net = suspensions[0].topology()
        names = net.chamber_names[:1 + len(net.springs)]
        self.state_names = tuple(f"{c}.{q}" for c in names for q in ("d", "w"))
        self.kinematic = tuple((2 * k, 2 * k + 1) for k in range(len(names)))
        self.S = len(names)

    def deflection(self, ur, e):
        return ur[0]

    def height(self, ur, e):
        return self.z0 + ur[0], {0: 1.0}, 0.0

    def height_rate(self, ur, e, edot):
        return ur[1], {1: 1.0}, 0.0

    def spring_heights(self, ur, e, further):
        return [(self.z0 + ur[0], {0: 1.0}, 0.0)] + [(z0k + ur[2 * k], {2 * k: 1.0}, 0.0)
                                                     for k, (z0k, _) in enumerate(further, 1)]

    def spring_height_rates(self, ur, e, edot, further):
        return [(ur[2 * k + 1], {2 * k + 1: 1.0}, 0.0) for k in range(1 + len(further))]

    def rates(self, ur, e, forces, edot=0.0):
        S = len(forces)
        rr, dur, dF = [], [], []
        for k in range(S):
            rr += [ur[2 * k + 1], forces[k]]
            dur += [{2 * k + 1: 1.0}, {}]
            dF += [{}, {k: 1.0}]
        return tuple(rr), tuple(dur), tuple(dF), (0.0,) * 2 * S, (0.0,) * 2 * S

    def signals(self, ur, e, force=0.0, edot=0.0) -> dict:
        return {"x": ur[0], "v": ur[1]}

    def state_scales(self) -> np.ndarray:
        return np.tile([1e-3, 1e-2], (self.z0.size, self.S))


def _first(x) -> float:
    """Design 0's value of a rig parameter (an array of shape (B,) or a float)."""
    return float(np.asarray(x, float).reshape(-1)[0])


RIGS: dict[str, type[Rig]] = {"mass": MassRig, "stiffness": StiffnessRig, "quarter": QuarterCarRig,
                              "ports": PortsRig}


def rig_class(rig: "str | type[Rig]") -> type[Rig]:
    """The rig class named ``rig`` (a Rig subclass is returned as is)."""
    if isinstance(rig, type) and issubclass(rig, Rig):
        return rig
    try:
        return RIGS[rig]
    except (KeyError, TypeError):
        raise InputError(f"rig = {rig!r}: must be one of {', '.join(RIGS)}") from None


def analysis_rig(rig: "str | type[Rig]") -> type[Rig]:
    """The rig class named ``rig`` for an analysis a user runs on it (:func:`rig_class`), refusing
    a rig that is not :attr:`Rig.analysable` (the ports rig) with an :class:`InputError` naming it,
    what it is for and the rigs allowed."""
    R = rig_class(rig)
    if not R.analysable:
        ok = ", ".join(repr(k) for k, v in RIGS.items() if v.analysable)
        raise InputError(f"rig = {R.name!r}: {R.purpose}; an analysis runs on one of {ok}")
    return R
