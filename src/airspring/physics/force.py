"""Force laws: the elements beside the air spring, on its axis (contract: :mod:`.force_law`).

Each law is one class in :data:`FORCE_LAWS`. Every force is ``F_e`` in the air force's sense
(> 0 pushes the spring open); ``x = z - z_0`` is the deflection from the static height ``z_0``
(``rest_height``) and ``v = dz/dt`` the extension velocity (> 0 in rebound). The friction laws
are in :mod:`.friction`, the rubber laws in :mod:`.rubber`; all are registered here.

* ``"damper"``: a linear damper, ``F_e = -c v``; ``"damper_table"``: a force-velocity table
  through its points as a monotone cubic (PCHIP, Fritsch-Carlson slopes, C1) and beyond them
  along the end slopes (config ``[damper]``).
* ``"stops"``: one-sided springs of stiffness k at the stroke's ends (config ``[stops]``),
  C1 over the first :data:`STOP_SMOOTHING` of penetration.
* ``"berg"``: Berg's smooth friction (Berg 1998, eqs. 5-6; the friction element of Berg's
  air-spring model, Berg 1999), optionally with a Maxwell viscous branch and a parallel elastic
  stiffness (Berg's rubber-spring model: elastic + friction + viscous).
* ``"dahl"``: Dahl's friction model (Dahl 1968), ``dF/dx = sigma (1 - F sgn(v)/F_c)^i``.
* ``"lugre"``: the LuGre model (Canudas de Wit et al. 1995): bristles with Stribeck friction.
* ``"maxwell"``: a rubber element, a parallel spring and one to three Maxwell branches (a
  generalized Maxwell, or Zener, model).
* ``"kelvin_voigt"``: a linear spring and damper in parallel (what the linear layer puts in
  place of a friction law: its tangent, or its equivalent at an amplitude).
* ``"fractional"``: a fractional-derivative Kelvin-Voigt element,
  ``F_r = k x + k_f (D/w_ref)^alpha x``, realized by a chain of Maxwell branches fitted to its
  complex modulus over a frequency band (:func:`fractional_branches`).

Sources: M. Berg, "A non-linear rubber spring model for rail vehicle dynamics analysis", Vehicle
System Dynamics 30 (1998) 197-212; M. Berg, "A three-dimensional airspring model with friction and
orifice damping", Vehicle System Dynamics 33 suppl. (1999) 528-539; P. R. Dahl, "A solid
friction model", Aerospace Corp. TOR-0158(3107-18)-1 (1968); C. Canudas de Wit, H. Olsson,
K. J. Astrom, P. Lischinsky, "A new model for control of systems with friction", IEEE TAC 40
(1995) 419-425; R. L. Bagley, P. J. Torvik, "Fractional calculus in the transient analysis of
viscoelastically damped structures", AIAA J. 23 (1985) 918-925.
"""

from __future__ import annotations

import numpy as np

from .force_law import ForceEval, ForceLaw, compiled_form, first_float
from .registry import Param, Registry

__all__ = ["LinearDamper", "TableDamper", "Stops", "KelvinVoigt", "BergFriction", "DahlFriction", "LuGreFriction",
           "MaxwellRubber", "FractionalRubber", "STOP_SMOOTHING", "damper_table", "damper_force", "stop_force",
           "fractional_branches", "berg_branch", "FORCE_LAWS", "register_force_law", "force_law"]

#: Penetration over which a stop's contact stiffness rises smoothly from 0 to k [m].
STOP_SMOOTHING = 1e-3






# --- the damper and the stops ----------------------------------------------------------------------
def damper_table(velocity, force):
    """Knots, values and the (Fritsch-Carlson, SciPy's) PCHIP slopes of a damper table."""
    from scipy.interpolate import PchipInterpolator

    v, f = np.asarray(velocity, float), np.asarray(force, float)
    return v, f, PchipInterpolator(v, f).derivative()(v)


def damper_force(table, vel):
    """``(F_d, dF_d/dv)`` of a PCHIP table ``(v, f, slopes)`` (:func:`damper_table`) at velocities
    ``vel`` [m/s] (array or float), linearly extended beyond its end points. ``F_d`` opposes the
    motion (> 0 in rebound)."""
    v, f, d = table
    x = np.asarray(vel, float)
    k = np.clip(np.searchsorted(v, x) - 1, 0, v.size - 2)
    h = v[k + 1] - v[k]
    t = np.clip((x - v[k]) / h, 0.0, 1.0)
    h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
    F = h00 * f[k] + h10 * h * d[k] + h01 * f[k + 1] + h11 * h * d[k + 1]
    dF = ((6 * t**2 - 6 * t) * f[k] + (3 * t**2 - 4 * t + 1) * h * d[k] + (-6 * t**2 + 6 * t) * f[k + 1]
          + (3 * t**2 - 2 * t) * h * d[k + 1]) / h
    lo, hi = x < v[0], x > v[-1]
    F = np.where(lo, f[0] + d[0] * (x - v[0]), np.where(hi, f[-1] + d[-1] * (x - v[-1]), F))
    dF = np.where(lo, d[0], np.where(hi, d[-1], dF))
    if np.ndim(vel) == 0:
        return float(F), float(dF)
    return F, dF


def stop_force(z, lo, hi, k, d=STOP_SMOOTHING):
    """``(F_stop, dF_stop/dz)`` of the stops at heights z [m]: positive (pushing the spring open)
    below ``lo``, negative above ``hi``; ``k p^2 / (2 d)`` for a penetration ``0 < p < d`` and
    ``k (p - d/2)`` beyond (C1)."""
    if np.ndim(z) == 0 and np.ndim(lo) == 0:
        F, dF = 0.0, 0.0
        for p, sign in ((lo - z, 1.0), (z - hi, -1.0)):
            if p > 0.0:
                f, s = (k * p * p / (2 * d), k * p / d) if p < d else (k * (p - 0.5 * d), k)
                F += sign * f
                dF += s  # dp/dz = -sign: d(sign f)/dz = -s for both
        return F, -dF
    F, dF = 0.0 * z, 0.0 * z
    for p, sign in ((lo - z, 1.0), (z - hi, -1.0)):
        pp = np.maximum(p, 0.0)
        small = pp < d
        f = np.where(small, k * pp * pp / (2 * d), k * (pp - 0.5 * d))
        s = np.where(small, k * pp / d, k)
        F = F + sign * f
        dF = dF - s
    return F, dF


class LinearDamper(ForceLaw):
    """A linear damper beside the spring: ``F_e = -c dz/dt`` (config ``[damper] coefficient``)."""

    signal = "damper_force"
    linear = True
    parameters = {"coefficient": Param("damping", None, "the linear damping coefficient c", limit="damping")}

    @classmethod
    def from_element(cls, damper, suspension):
        law = cls(coefficient=float(damper.coefficient))
        object.__setattr__(law, "rest_height", float(suspension.spring.height))
        return law

    def force(self, z, zd, q=()):
        return ForceEval(-self.coefficient * zd, 0.0 * zd, -self.coefficient + 0.0 * zd)

    def compiled(self):
        from . import force_kernels as k

        return compiled_form(k.damper_force, k.no_state_rates, self._floats("coefficient"))


class TableDamper(ForceLaw):
    """A damper given by its force-velocity table (config ``[damper] table``): ``F_e = -F_d(dz/dt)``,
    :func:`damper_force`. The table of each design is held by index (:attr:`tables`)."""

    signal = "damper_force"
    linear = False

    @classmethod
    def from_element(cls, damper, suspension):
        law = cls()
        object.__setattr__(law, "table", 0.0)
        object.__setattr__(law, "rest_height", float(suspension.spring.height))
        object.__setattr__(law, "tables", [damper_table(damper.velocity, damper.force)])
        return law

    @classmethod
    def stack(cls, laws):
        new = super().stack([_without(x, "tables") for x in laws])
        object.__setattr__(new, "table", np.arange(len(laws), dtype=float))
        object.__setattr__(new, "tables", [t for x in laws for t in x.tables])
        return new

    def take(self, index):
        from .registry import take_law

        new = take_law(_without(self, "tables"), index)
        object.__setattr__(new, "tables", self.tables)
        return new

    def force(self, z, zd, q=()):
        if np.ndim(self.table) == 0:
            F, dF = damper_force(self.tables[int(self.table)], zd)
            return ForceEval(-F, 0.0 * F, -dF)
        F, dF = np.empty_like(zd), np.empty_like(zd)
        idx = np.asarray(self.table, int)
        for i in np.unique(idx):
            sel = idx == i
            F[sel], dF[sel] = damper_force(self.tables[i], zd[sel])
        return ForceEval(-F, 0.0 * F, -dF)

    def tangent(self):
        v, f, d = self.tables[int(np.asarray(self.table).reshape(-1)[0])]
        return 0.0, float(damper_force((v, f, d), 0.0)[1])

    def compiled(self):
        from . import force_kernels as k

        v, f, d = self.tables[int(np.asarray(self.table).reshape(-1)[0])]
        return compiled_form(k.damper_table_force, k.no_state_rates, np.concatenate([[float(v.size)], v, f, d]))


def _without(law, name):
    new = object.__new__(type(law))
    for k, v in vars(law).items():
        if k != name:
            object.__setattr__(new, k, v)
    return new


class Stops(ForceLaw):
    """Bump and rebound stops (config ``[stops]``): one-sided springs of stiffness k at
    ``spring.min_height`` (bump) and ``spring.max_height`` (rebound), :func:`stop_force`."""

    signal = "stop_force"
    signal_sign = 1.0
    uses_rate = False
    linear = False
    parameters = {"lower": Param("length", None, "the bump stop's height (spring.min_height)"),
                  "upper": Param("length", None, "the rebound stop's height (spring.max_height)"),
                  "stiffness": Param("stiffness", None, "the contact stiffness k", limit="stiffness"),
                  "smoothing": Param("length", STOP_SMOOTHING, "the penetration over which the contact stiffens")}

    @classmethod
    def from_element(cls, stops, suspension):
        law = cls(lower=float(suspension.spring.min_height), upper=float(suspension.spring.max_height),
                  stiffness=float(suspension.stop_stiffness), smoothing=STOP_SMOOTHING)
        object.__setattr__(law, "rest_height", float(suspension.spring.height))
        return law

    def force(self, z, zd, q=()):
        F, dF = stop_force(z, self.lower, self.upper, self.stiffness, self.smoothing)
        return ForceEval(F, dF, 0.0 * F)

    def compiled(self):
        from . import force_kernels as k

        return compiled_form(k.stops_force, k.no_state_rates, self._floats("lower", "upper", "stiffness", "smoothing"))

    def tangent(self):
        return 0.0, 0.0


class KelvinVoigt(ForceLaw):
    """A linear spring and damper in parallel: ``F_e = -(k x + c v)``. The linear layer puts it in
    place of a non-linear force law at the law's tangent or its equivalent at an amplitude
    (:func:`airspring.model.force_elements.linear_elements`)."""

    signal = "element_force"
    linear = True
    parameters = {"stiffness": Param("stiffness", 0.0, "the stiffness k"),
                  "damping": Param("damping", 0.0, "the viscous damping c")}

    def force(self, z, zd, q=()):
        x = z - self.rest_height
        return ForceEval(-(self.stiffness * x + self.damping * zd), -self.stiffness + 0.0 * zd,
                         -self.damping + 0.0 * zd)

    def compiled(self):
        from . import force_kernels as k

        return compiled_form(k.kelvin_voigt_force, k.no_state_rates, self._floats("stiffness", "damping", "rest_height"))

    def tangent(self):
        return first_float(self.stiffness), first_float(self.damping)


from .friction import BergFriction, BergViscousFriction, DahlFriction, LuGreFriction, berg_branch  # noqa: E402,F401
from .emergency import EMERGENCY_LAW, EmergencySpring  # noqa: E402,F401
from .rubber import FractionalRubber, MaxwellRubber, MaxwellRubber2, MaxwellRubber3, fractional_branches  # noqa: E402,F401

#: The registry of force laws (config ``law = ...`` of ``[spring.friction]``, ``[spring.rubber]``).
FORCE_LAWS: Registry = Registry("force law", "airspring.force_laws", ForceLaw)
FORCE_LAWS.register("damper", LinearDamper)
FORCE_LAWS.register("damper_table", TableDamper)
FORCE_LAWS.register("stops", Stops)
FORCE_LAWS.register("berg", BergFriction)
FORCE_LAWS.register("dahl", DahlFriction)
FORCE_LAWS.register("lugre", LuGreFriction)
FORCE_LAWS.register("maxwell", MaxwellRubber)
FORCE_LAWS.register("fractional", FractionalRubber)
FORCE_LAWS.register("kelvin_voigt", KelvinVoigt)
FORCE_LAWS.register(EMERGENCY_LAW, EmergencySpring)  # [spring.emergency] (no law key): physics/emergency.py
for _c in (BergViscousFriction, MaxwellRubber2, MaxwellRubber3):
    _c.name = _c.__mro__[1].name


def register_force_law(name: str, cls: type | None = None, *, replace: bool = False):
    """Register a force law under ``name`` (usable as a decorator); a config then names it in
    ``[spring.friction]`` or ``[spring.rubber]`` (``law = "name"``)."""
    return FORCE_LAWS.register(name, cls, replace=replace)


def force_law(name) -> type:
    """The force law registered as ``name`` (a class is returned as is)."""
    return FORCE_LAWS.get(name)
