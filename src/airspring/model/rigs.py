"""Rigs: what holds the suspension and drives it. Each rig owns its states and outputs.

* :class:`MassRig` -- a sprung mass M on the spring, base displacement y(t) as the input, states
  ``x, v`` (absolute position and velocity of the mass), height ``z = z0 + x - y``, Newton
  ``M dv/dt = F - M g`` with the spring force ``F = (P_s - p_atm) A_s(z)`` (Nieto et al. 2008,
  eqs. 1, 17; MODEL_NOTES 6);
* :class:`StiffnessRig` -- the height driven, ``z = z0 + e(t)``, no states; the output is the
  force (MODEL_NOTES 6).

A rig is built for a batch of B suspensions (its parameters are arrays of shape (B,)); the core
(:mod:`airspring.model.core`) asks it for the height and its derivatives, and for its own states'
rates given the spring force.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from ..errors import InputError

__all__ = ["Rig", "MassRig", "StiffnessRig", "RIGS", "rig_class"]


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
    """

    name: ClassVar[str] = ""
    state_names: ClassVar[tuple[str, ...]] = ()
    primary_output: ClassVar[str] = "force"
    kinematic: ClassVar[tuple[tuple[int, int], ...]] = ()

    def __init__(self, suspensions) -> None:
        self.z0 = np.array([s.spring.height for s in suspensions], float)

    def height(self, ur, e):
        """Spring height ``z`` [m], ``{j: dz/d ur[j]}`` and ``dz/de``."""
        raise NotImplementedError

    def rates(self, ur, e, force):
        """Rates of the rig's states given the spring force [N]: ``(rates, d/d ur, d/dforce, d/de)``,
        each a tuple over the rig's states (``d/d ur`` as ``{j: value}`` per state)."""
        raise NotImplementedError

    def signals(self, ur, e) -> dict:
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

    def rates(self, ur, e, force):
        return (), (), (), ()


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

    def rates(self, ur, e, force):
        return (ur[1], force / self.M - self.g), ({1: 1.0}, {}), (0.0, 1.0 / self.M), (0.0, 0.0)

    def signals(self, ur, e) -> dict:
        return {"x": ur[0], "v": ur[1], "y": e}

    def state_scales(self) -> np.ndarray:
        return np.column_stack([np.full(self.M.size, 1e-3), self._vscale])


RIGS: dict[str, type[Rig]] = {"mass": MassRig, "stiffness": StiffnessRig}


def rig_class(rig: "str | type[Rig]") -> type[Rig]:
    """The rig class named ``rig`` (a Rig subclass is returned as is)."""
    if isinstance(rig, type) and issubclass(rig, Rig):
        return rig
    try:
        return RIGS[rig]
    except (KeyError, TypeError):
        raise InputError(f"rig = {rig!r}: must be one of {', '.join(RIGS)}") from None
