"""The emergency spring: the rubber-metal spring under a rail air spring's bellows, in series with it.

A rail secondary air spring's bellows sits on a rubber-metal spring (the "emergency spring", on
which the car rides when the bellows is deflated; typically 1-3 MN/m). Between the bellows and the
rubber is a plate taken massless, so the rubber carries the bellows' own air force. Its
compression ``delta_e`` [m] (> 0 compressed; 0 at the static load) is a state of the model,
``"emergency.d"``, obeying a series Kelvin-Voigt element:

``k_e delta_e + c_e d(delta_e)/dt = F_air(z_a) - F_air0``

with ``k_e`` [N/m] its stiffness, ``c_e`` [N*s/m] its damping, ``F_air = (P_s - p_atm) A_s(z_a)``
[N] the bellows' air force (> 0 pushing the unit open) and ``F_air0`` [N] its static value
``(P_0 - p_atm) A_s(z_0)``. The bellows' own height is ``z_a = z + delta_e`` [m], ``z`` the unit's
height (the rubber compressed by ``delta_e`` leaves the bellows longer by as much); the spring's
volume and area are taken at ``z_a`` (:mod:`airspring.model.spring_units`). The unit's force is
``F_air(z_a)`` plus the elements across the whole unit (damper, stops, friction, rubber) at
``z`` and ``dz/dt``: the emergency spring adds no force of its own (in series, it carries the
air force).

``c_e`` must be > 0: with a massless plate and ``c_e = 0`` the plate's deflection is the algebraic
constraint ``k_e delta_e = F_air(z + delta_e) - F_air0``, not an ODE. For small ``c_e`` the unit's
slow stiffness is the series one, ``K k_e / (K + k_e)`` (K the air spring's), and its dynamic
stiffness ``K(jw) k_e(jw) / (K(jw) + k_e(jw))`` with ``k_e(jw) = k_e + j w c_e``.

In the force-law contract (:mod:`.force_law`) the law's force is 0 and its state rate is
:meth:`EmergencySpring.state_rates` called with the bellows' air force in place of the height
(the model core and the compiled assembly pass it so: the same kernel serves both).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .force_law import ForceEval, ForceLaw, ForceStateEval, compiled_form
from .registry import Param as _P

__all__ = ["EmergencySpring", "EMERGENCY_LAW"]

#: The registry name of :class:`EmergencySpring` (config ``[spring.emergency]``, no ``law`` key).
EMERGENCY_LAW = "emergency_spring"


class EmergencySpring(ForceLaw):
    """The emergency spring in series with the bellows (module docstring: the equations).

    Parameters: ``stiffness`` k_e [N/m] > 0, ``damping`` c_e [N*s/m] > 0, and (set by
    :meth:`from_element`) ``static_force`` F_air0 [N], the bellows' static air force.
    """

    signal = "emergency_deflection"
    signal_sign = 1.0
    linear = True
    uses_rate = False
    #: Marks the law the model core treats in series with the bellows (spring_units.py).
    series = True
    state_names = ("d",)
    parameters = {"stiffness": _P("stiffness", None, "the emergency spring's stiffness k_e (typically 1-3 MN/m)",
                                  example="2 MN/m"),
                  "damping": _P("damping", None, "the emergency spring's damping c_e (> 0: its deflection is "
                                "then a state)", example="5 kN*s/m")}

    @classmethod
    def check(cls, params: dict, table: str) -> None:
        for k, what in (("stiffness", "N/m"), ("damping", "N*s/m")):
            v = params.get(k)
            if v is None or not np.isfinite(v) or v <= 0.0:
                extra = (" (with a massless plate between the bellows and the rubber, the series damping "
                         "makes the plate's deflection an ODE; 0 would make it an algebraic constraint)"
                         if k == "damping" else "")
                raise InputError(f"{table}.{k} = {v!r}: must be a finite value > 0 {what}{extra}")

    @classmethod
    def from_element(cls, element, suspension) -> "EmergencySpring":
        from ..model.geometry import Geometry

        law = cls.from_parameters(element.parameters)
        sp = suspension.spring
        A0 = float(Geometry([sp]).evaluate(np.array([float(sp.height)]))[0][0])
        object.__setattr__(law, "rest_height", float(sp.height))
        object.__setattr__(law, "static_force",
                           (float(suspension.static_pressure) - float(suspension.gas.atmospheric_pressure)) * A0)
        return law

    def state_scales(self, shape=()):
        """0.1 mm: the rubber deflects about ``K / k_e`` (a few per cent) of the unit's travel, whose
        scale the rigs take as 1 mm."""
        return np.full(tuple(shape) + (1,), 1e-4)

    def force(self, z, zd, q=()):
        zero = 0.0 * q[0] if q else 0.0
        return ForceEval(zero, zero, zero, (zero,))

    def state_rates(self, z, zd, q):
        """``d(delta_e)/dt = (F_air - F_air0 - k_e delta_e) / c_e``, ``z`` here the air force F_air [N]."""
        k, c = self.stiffness, self.damping
        r = (z - self.static_force - k * q[0]) / c
        return ForceStateEval((r,), (1.0 / c + 0.0 * r,), (0.0 * r,), ((-k / c + 0.0 * r,),))

    def compiled(self):
        from . import force_kernels as kk

        return compiled_form(kk.emergency_force, kk.emergency_state_rates,
                             self._floats("stiffness", "damping", "static_force"))
