"""Force laws: the elements beside the air spring, on its axis (contract: :mod:`.force_law`).

Each law is one class in :data:`FORCE_LAWS`. Every force is ``F_e`` in the air force's sense
(> 0 pushes the spring open); ``x = z - z_0`` is the deflection from the static height ``z_0``
(``rest_height``) and ``v = dz/dt`` the extension velocity (> 0 in rebound).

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

import math
from typing import ClassVar

import numpy as np

from ..errors import InputError
from .force_law import ForceEval, ForceLaw, ForceStateEval
from .registry import Param, Registry

__all__ = ["LinearDamper", "TableDamper", "Stops", "KelvinVoigt", "BergFriction", "DahlFriction", "LuGreFriction",
           "MaxwellRubber", "FractionalRubber", "STOP_SMOOTHING", "damper_table", "damper_force", "stop_force",
           "fractional_branches", "berg_branch", "FORCE_LAWS", "register_force_law", "force_law"]

#: Penetration over which a stop's contact stiffness rises smoothly from 0 to k [m].
STOP_SMOOTHING = 1e-3


def _abs(x):
    return abs(x) if isinstance(x, float) else np.abs(x)


def _sign(x):
    return math.copysign(1.0, x) if isinstance(x, float) and x != 0.0 else (0.0 if isinstance(x, float)
                                                                            else np.sign(x))


def _tanh(x):
    return math.tanh(x) if isinstance(x, float) else np.tanh(x)


def _exp(x):
    return math.exp(x) if isinstance(x, float) else np.exp(x)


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

        return _compiled(k.damper_force, k.no_state_rates, self._floats("coefficient"))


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
        return _compiled(k.damper_table_force, k.no_state_rates, np.concatenate([[float(v.size)], v, f, d]))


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

        return _compiled(k.stops_force, k.no_state_rates, self._floats("lower", "upper", "stiffness", "smoothing"))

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

        return _compiled(k.kelvin_voigt_force, k.no_state_rates, self._floats("stiffness", "damping", "rest_height"))

    def tangent(self):
        return _f0(self.stiffness), _f0(self.damping)


# --- friction ---------------------------------------------------------------------------------------
def berg_branch(x, x_s, F_s, F_max, x2):
    """Berg's friction force on the branch that starts at the reversal ``(x_s, F_s)`` (Berg 1998,
    eqs. 5-6): the force that resists the deflection, ``F_f`` [N], at deflection ``x`` [m].

    ``F_f = F_s + (x - x_s) (F_max - F_s) / (x_2 (1 - a) + (x - x_s))`` for ``x >= x_s``
    (increasing) and ``F_f = F_s + (x - x_s) (F_max + F_s) / (x_2 (1 + a) - (x - x_s))`` for
    ``x < x_s``, with ``a = F_s / F_max``: ``F_f`` tends to ``+-F_max`` and reaches ``F_max / 2``
    at ``x_2`` from a reversal at zero force; its slope right after any reversal is
    ``F_max / x_2``.
    """
    d = np.asarray(x, float) - x_s
    a = F_s / F_max
    with np.errstate(divide="ignore", invalid="ignore"):  # the branch not taken may divide by 0
        up = F_s + d * (F_max - F_s) / (x2 * (1.0 - a) + d)
        down = F_s + d * (F_max + F_s) / (x2 * (1.0 + a) - d)
    return np.where(d >= 0.0, up, down)


class BergFriction(ForceLaw):
    """Berg's smooth friction, with the viscous and elastic parts of Berg's model.

    The friction force ``F_f`` (resisting the deflection) follows Berg's branches
    (:func:`berg_branch`) written as the rate law they obey on a branch that started at the
    reversal force ``F_s``:

    ``dF_f/dt = v (F_max / x_2) ((F_max - s F_f) / (F_max - s F_s))^2``, ``s`` the direction of
    the motion (+1 extending).

    The reversal memory is the law's own state: ``s`` is the state ``sigma``, a
    rate-independent detector of the direction, ``dsigma/dt = (v - |v| sigma) / delta``
    (``sigma`` relaxes to ``sgn(v)`` over a travel of a few ``delta``), and ``F_s`` relaxes to
    ``F_f`` while sigma swings: ``dF_s/dt = 4 (F_f - F_s) |dsigma/dt|`` (over one swing,
    ``int |dsigma/dt| dt = 2``: the gap shrinks by ``e^-8``). The rate written is
    ``v (F_max/x_2) g |g|``, ``g = (F_max - sigma F_f)/(F_max - sigma F_s)``: Berg's on every
    branch (``g > 0``), and stable should a solver step past ``F_max``. ``delta`` (key ``regularization``)
    is a length; as it goes to 0 the law tends to Berg's, and its force-deflection loops are
    within about ``delta / x_2`` of Berg's formula (tested). Like Berg's law it is rate
    independent.

    Berg's viscous part: a spring ``viscous_stiffness`` k_v in series with a damper
    ``viscous_damping`` c_v (a Maxwell branch, force state ``F_v``:
    ``dF_v/dt = k_v v - (k_v/c_v) F_v``), and an elastic part ``elastic_stiffness`` k_e (the
    bellows' own stiffness; the air spring is the model's elastic part). The element's force is
    ``F_e = -(F_f + F_v + k_e x)``.

    Keys: ``max_force`` F_max [N], ``half_displacement`` x_2 [m] (the displacement from a
    reversal at zero force to half the maximum force), ``regularization`` delta [m] (default
    ``x_2 / 1000`` when 0), ``viscous_stiffness``, ``viscous_damping`` (0: no viscous branch),
    ``elastic_stiffness`` (default 0).
    """

    signal = "friction_force"
    rate_independent = True
    # measured (tests/solvers/test_force_law_engines.py): at the default delta Newton fails from
    # 12 harmonics and from 384; at delta = x_2/10 the first harmonic still moves 1.4e-6 from
    # 3072 to 6144 harmonics (the cap is 10000): it marches
    harmonic_balance = False
    state_names = ("F", "F_s", "sigma")
    parameters = {
        "max_force": Param("force", None, "the maximum friction force F_max", limit="friction_force",
                           example="20 N"),
        "half_displacement": Param("length", None, "the deflection x_2 from a reversal at zero force to F_max/2",
                                   limit="friction_length", example="1 mm"),
        "regularization": Param("length", 0.0, "the length delta over which a reversal is detected "
                                "(0: x_2/1000)"),
        "viscous_stiffness": Param("stiffness", 0.0, "the viscous (Maxwell) branch's spring k_v (0: none)"),
        "viscous_damping": Param("damping", 0.0, "the viscous (Maxwell) branch's damper c_v"),
        "elastic_stiffness": Param("stiffness", 0.0, "the elastic part's stiffness k_e (the bellows)"),
    }

    @classmethod
    def law_class(cls, element):
        p = dict(element.parameters)
        return BergViscousFriction if p.get("viscous_stiffness", 0.0) > 0.0 else cls

    @classmethod
    def check(cls, params: dict, table: str) -> None:
        if params.get("viscous_stiffness", 0.0) > 0.0 and not params.get("viscous_damping", 0.0) > 0.0:
            raise InputError(f"{table}.viscous_damping: the viscous branch (viscous_stiffness = "
                             f"{params['viscous_stiffness']:.6g} N/m) needs a damping c_v > 0 (N*s/m)")
        if params.get("regularization", 0.0) < 0.0:
            raise InputError(f"{table}.regularization = {params['regularization']:.6g} m: must be >= 0 (0: x_2/1000)")

    def _delta(self):
        return np.where(self.regularization > 0.0, self.regularization, self.half_displacement / 1000.0) \
            if np.ndim(self.regularization) else (self.regularization if self.regularization > 0.0
                                                  else self.half_displacement / 1000.0)

    def force(self, z, zd, q=()):
        F = q[0]
        k_e = self.elastic_stiffness
        dq = (-1.0 + 0.0 * zd, 0.0 * zd, 0.0 * zd)
        out = -(F + k_e * (z - self.rest_height))
        if len(q) > 3:
            out = out - q[3]
            dq = dq + (-1.0 + 0.0 * zd,)
        return ForceEval(out, -k_e + 0.0 * zd, 0.0 * zd, dq)

    def state_rates(self, z, zd, q):
        F, Fs, sg = q[0], q[1], q[2]
        Fm, x2, delta = self.max_force, self.half_displacement, self._delta()
        k0 = Fm / x2
        num, den = Fm - sg * F, Fm - sg * Fs
        g = num / den
        ag = _abs(g)
        # dF/dt = v k0 g |g|: Berg's g^2 on a branch (g > 0), and a pull back should F pass
        # F_max / sigma numerically (g < 0), where g^2 would push it on
        rF = zd * k0 * g * ag
        rF_zd = k0 * g * ag
        dg = 2.0 * ag * zd * k0  # d(g|g|)/dg = 2|g|, times v k0
        rF_F = dg * (-sg) / den
        rF_Fs = dg * num * sg / (den * den)
        rF_sg = dg * (-F * den + num * Fs) / (den * den)
        av, sv = _abs(zd), _sign(zd)
        rs = (zd - av * sg) / delta  # dsigma/dt = (v - |v| sigma)/delta: sigma -> sgn(v) over a travel delta
        rs_zd = (1.0 - sv * sg) / delta
        rs_sg = -av / delta
        aw, sw = _abs(rs), _sign(rs)
        rFs = 4.0 * (F - Fs) * aw
        rFs_F = 4.0 * aw
        rFs_Fs = -4.0 * aw
        rFs_zd = 4.0 * (F - Fs) * sw * rs_zd
        rFs_sg = 4.0 * (F - Fs) * sw * rs_sg
        zero = 0.0 * zd
        rate = (rF, rFs, rs)
        d_zd = (rF_zd, rFs_zd, rs_zd)
        d_q = ((rF_F, rF_Fs, rF_sg), (rFs_F, rFs_Fs, rFs_sg), (zero, zero, rs_sg))
        return ForceStateEval(rate, (zero, zero, zero), d_zd, d_q)

    def state_scales(self, shape=()):
        s = np.ones(tuple(shape) + (len(self.state_names),))
        s[..., 0] = s[..., 1] = np.asarray(self.max_force, float)
        return s

    def compiled(self):
        from . import force_kernels as k

        par = self._floats("max_force", "half_displacement", "regularization", "elastic_stiffness", "rest_height",
                           "viscous_stiffness", "viscous_damping")
        par[2] = float(np.asarray(self._delta(), float).reshape(-1)[0])
        return _compiled(k.berg_force, k.berg_state_rates, par)

    def tangent(self):
        # F_f = (F_max/x_2) x at zero amplitude (from rest: sigma = 0, F_s = 0), plus k_e; the
        # viscous branch is linear (its own states: the linear layer keeps them)
        return float(_f0(self.max_force) / _f0(self.half_displacement) + _f0(self.elastic_stiffness)), 0.0


class BergViscousFriction(BergFriction):
    """:class:`BergFriction` with its viscous (Maxwell) branch, state ``F_v``."""

    state_names = ("F", "F_s", "sigma", "F_v")

    def state_rates(self, z, zd, q):
        base = super().state_rates(z, zd, q[:3])
        kv, cv = self.viscous_stiffness, self.viscous_damping
        zero = 0.0 * zd
        rv = kv * zd - (kv / cv) * q[3]
        rate = base.rate + (rv,)
        d_zd = base.d_zd + (kv + zero,)
        d_q = tuple(row + (zero,) for row in base.d_q) + ((zero, zero, zero, -(kv / cv) + zero),)
        return ForceStateEval(rate, base.d_z + (zero,), d_zd, d_q)

    def state_scales(self, shape=()):
        s = np.ones(tuple(shape) + (len(self.state_names),))
        for j in (0, 1, 3):
            s[..., j] = np.asarray(self.max_force, float)
        return s

    def tangent(self):
        k, _ = super().tangent()
        return k, 0.0

    def tangent_element(self):
        # the friction's tangent stiffness in parallel with the viscous branch, which is linear
        # and frequency dependent (a Kelvin-Voigt element would drop it)
        k, _ = self.tangent()
        return "maxwell", {"stiffness": k, "branch_stiffness": _f0(self.viscous_stiffness),
                           "branch_damping": _f0(self.viscous_damping)}


def _f0(x) -> float:
    return float(np.asarray(x, float).reshape(-1)[0])


def _compiled(force, state_rates, params):
    """A force law's compiled form (kernels of :mod:`.force_kernels`, packed parameters)."""
    from .registry import Compiled

    return Compiled({"force": force, "state_rates": state_rates}, np.asarray(params, float))


class DahlFriction(ForceLaw):
    """Dahl's friction model: ``dF_f/dt = sigma_0 v (1 - F_f sgn(v) / F_c)^i`` (Dahl 1968), the
    friction force ``F_f`` (resisting the deflection) its state; ``F_e = -F_f``.

    ``F_f`` tends to ``F_c sgn(v)`` (Coulomb) after a travel of a few ``F_c / sigma_0``; at
    small amplitude it is a spring ``sigma_0``. Keys: ``coulomb_force`` F_c [N],
    ``stiffness`` sigma_0 [N/m] (the slope at a reversal from zero force), ``exponent`` i (default
    1; Dahl's i >= 1 for a brittle, 0 < i < 1 a ductile contact). With i = 1 the rate
    ``sigma_0 (v - |v| F_f / F_c)`` is continuous in v.
    """

    signal = "friction_force"
    rate_independent = True
    state_names = ("F",)
    parameters = {"coulomb_force": Param("force", None, "the Coulomb friction force F_c", limit="friction_force",
                                         example="20 N"),
                  "stiffness": Param("stiffness", None, "the rest stiffness sigma_0", limit="stiffness",
                                     example="20 kN/m"),
                  "exponent": Param("dimensionless", 1.0, "Dahl's exponent i")}

    def force(self, z, zd, q=()):
        return ForceEval(-q[0], 0.0 * zd, 0.0 * zd, (-1.0 + 0.0 * zd,))

    def state_rates(self, z, zd, q):
        F = q[0]
        s0, Fc, i = self.stiffness, self.coulomb_force, self.exponent
        sg = _sign(zd)
        u = 1.0 - F * sg / Fc
        au = _abs(u)
        pw = au ** i
        g = pw * _sign(u)
        dg_du = i * au ** (i - 1.0) if not isinstance(au, float) or au > 0.0 else (1.0 if i == 1.0 else 0.0)
        r = s0 * zd * g
        r_zd = s0 * g  # d(sgn)/dv = 0 away from v = 0
        r_F = s0 * zd * dg_du * (-sg / Fc)
        zero = 0.0 * zd
        return ForceStateEval((r,), (zero,), (r_zd,), ((r_F,),))

    def state_scales(self, shape=()):
        return np.ones(tuple(shape) + (1,)) * np.asarray(self.coulomb_force, float)[..., None] \
            if np.ndim(self.coulomb_force) else np.full(tuple(shape) + (1,), float(self.coulomb_force))

    def compiled(self):
        from . import force_kernels as k

        return _compiled(k.dahl_force, k.dahl_state_rates, self._floats("coulomb_force", "stiffness", "exponent"))

    def tangent(self):
        return _f0(self.stiffness), 0.0


class LuGreFriction(ForceLaw):
    """The LuGre friction model (Canudas de Wit et al. 1995): the mean bristle deflection ``b``
    [m] is the state,

    ``db/dt = v - sigma_0 |v| b / g(v)``, ``g(v) = F_c + (F_s - F_c) exp(-(v/v_s)^2)``,
    ``F_f = sigma_0 b + sigma_1 db/dt + sigma_2 v``, ``F_e = -F_f``.

    Keys: ``coulomb_force`` F_c, ``static_force`` F_s (>= F_c; default F_c), ``stribeck_velocity``
    v_s [m/s], ``stiffness`` sigma_0 [N/m], ``bristle_damping`` sigma_1 [N s/m],
    ``viscous_damping`` sigma_2 [N s/m].
    """

    signal = "friction_force"
    state_names = ("b",)
    parameters = {"coulomb_force": Param("force", None, "the Coulomb friction force F_c", limit="friction_force",
                                         example="20 N"),
                  "static_force": Param("force", 0.0, "the static (breakaway) force F_s (0: F_c)"),
                  "stribeck_velocity": Param("velocity", 0.01, "the Stribeck velocity v_s"),
                  "stiffness": Param("stiffness", None, "the bristle stiffness sigma_0", limit="stiffness",
                                     example="100 kN/m"),
                  "bristle_damping": Param("damping", 0.0, "the bristle damping sigma_1"),
                  "viscous_damping": Param("damping", 0.0, "the viscous damping sigma_2")}

    def _g(self, zd):
        Fc = self.coulomb_force
        Fs = np.where(self.static_force > 0.0, self.static_force, Fc) if np.ndim(self.static_force) else \
            (self.static_force if self.static_force > 0.0 else Fc)
        vs = self.stribeck_velocity
        ex = _exp(-(zd / vs) ** 2)
        return Fc + (Fs - Fc) * ex, (Fs - Fc) * ex * (-2.0 * zd / vs**2)

    def _bdot(self, zd, b):
        s0 = self.stiffness
        g, dg = self._g(zd)
        av, sg = _abs(zd), _sign(zd)
        r = zd - s0 * av * b / g
        r_zd = 1.0 - s0 * b * (sg * g - av * dg) / (g * g)
        r_b = -s0 * av / g
        return r, r_zd, r_b

    def force(self, z, zd, q=()):
        r, r_zd, r_b = self._bdot(zd, q[0])
        s0, s1, s2 = self.stiffness, self.bristle_damping, self.viscous_damping
        F = s0 * q[0] + s1 * r + s2 * zd
        return ForceEval(-F, 0.0 * zd, -(s1 * r_zd + s2), (-(s0 + s1 * r_b),))

    def state_rates(self, z, zd, q):
        r, r_zd, r_b = self._bdot(zd, q[0])
        return ForceStateEval((r,), (0.0 * zd,), (r_zd,), ((r_b,),))

    def state_scales(self, shape=()):
        sc = np.asarray(self.coulomb_force, float) / np.asarray(self.stiffness, float)
        return np.ones(tuple(shape) + (1,)) * (sc[..., None] if np.ndim(sc) else float(sc))

    def compiled(self):
        from . import force_kernels as k

        par = self._floats("coulomb_force", "static_force", "stribeck_velocity", "stiffness", "bristle_damping",
                           "viscous_damping")
        par[1] = par[1] if par[1] > 0.0 else par[0]  # F_s = 0: F_c (as _g)
        return _compiled(k.lugre_force, k.lugre_state_rates, par)

    def tangent(self):
        return _f0(self.stiffness), _f0(self.bristle_damping) + _f0(self.viscous_damping)


# --- rubber -------------------------------------------------------------------------------------------
class MaxwellRubber(ForceLaw):
    """A rubber element: a spring in parallel with one to three Maxwell branches (a spring k_j in
    series with a damper c_j; the generalized Maxwell or, with one branch, the Zener model).

    ``F_r = k_0 x + sum_j f_j``, ``df_j/dt = k_j v - (k_j / c_j) f_j`` (the branch forces ``f_j``
    the states), ``F_e = -F_r``. Its complex stiffness is
    ``K*(w) = k_0 + sum_j k_j i w tau_j / (1 + i w tau_j)``, ``tau_j = c_j / k_j``
    (:meth:`complex_stiffness`). Keys ``stiffness`` k_0 (default 0), ``branch_stiffness``,
    ``branch_damping`` (the first branch), ``branch_stiffness_2``, ``branch_damping_2``,
    ``branch_stiffness_3``, ``branch_damping_3`` (optional).
    """

    signal = "rubber_force"
    linear = True
    branches: ClassVar[int] = 1
    state_names = ("f1",)
    parameters = {"stiffness": Param("stiffness", 0.0, "the parallel (equilibrium) stiffness k_0"),
                  "branch_stiffness": Param("stiffness", None, "the first Maxwell branch's spring k_1",
                                            limit="stiffness", example="50 kN/m"),
                  "branch_damping": Param("damping", None, "the first Maxwell branch's damper c_1", example="500 N*s/m"),
                  "branch_stiffness_2": Param("stiffness", 0.0, "the second branch's spring (0: none)"),
                  "branch_damping_2": Param("damping", 0.0, "the second branch's damper"),
                  "branch_stiffness_3": Param("stiffness", 0.0, "the third branch's spring (0: none)"),
                  "branch_damping_3": Param("damping", 0.0, "the third branch's damper")}

    @classmethod
    def law_class(cls, element):
        p = dict(element.parameters)
        n = 1 + sum(p.get(f"branch_stiffness_{j}", 0.0) > 0.0 for j in (2, 3))
        return {1: MaxwellRubber, 2: _Maxwell2, 3: _Maxwell3}[n]

    @classmethod
    def check(cls, params: dict, table: str) -> None:
        for j in ("", "_2", "_3"):
            k, c = params.get(f"branch_stiffness{j}", 0.0), params.get(f"branch_damping{j}", 0.0)
            if k > 0.0 and not c > 0.0:
                raise InputError(f"{table}.branch_damping{j}: a Maxwell branch with branch_stiffness{j} = {k:.6g} N/m "
                                 "needs a damper c > 0 (N*s/m)")
        if params.get("branch_stiffness_3", 0.0) > 0.0 and not params.get("branch_stiffness_2", 0.0) > 0.0:
            raise InputError(f"{table}: give branch_stiffness_2 before branch_stiffness_3")

    def _branches(self):
        sfx = ["", "_2", "_3"][:self.branches]
        return [(getattr(self, f"branch_stiffness{j}"), getattr(self, f"branch_damping{j}")) for j in sfx]

    def force(self, z, zd, q=()):
        x = z - self.rest_height
        F = self.stiffness * x
        for f in q:
            F = F + f
        return ForceEval(-F, -self.stiffness + 0.0 * zd, 0.0 * zd, tuple(-1.0 + 0.0 * zd for _ in q))

    def state_rates(self, z, zd, q):
        zero = 0.0 * zd
        br = self._branches()
        n = len(br)
        rate, d_zd, d_q = [], [], []
        for j, ((k, c), f) in enumerate(zip(br, q)):
            rate.append(k * zd - (k / c) * f)
            d_zd.append(k + zero)
            d_q.append(tuple((-(k / c) + zero) if i == j else zero for i in range(n)))
        return ForceStateEval(tuple(rate), tuple(zero for _ in range(n)), tuple(d_zd), tuple(d_q))

    def state_scales(self, shape=()):
        return np.ones(tuple(shape) + (self.branches,)) * 100.0

    def compiled(self):
        from . import force_kernels as k

        return _compiled(k.chain_force, k.maxwell_state_rates, self._floats(
            "stiffness", "rest_height", "branch_stiffness", "branch_damping", "branch_stiffness_2", "branch_damping_2",
            "branch_stiffness_3", "branch_damping_3"))

    def complex_stiffness(self, frequency):
        """``K*(w)`` [N/m] (complex) at ``frequency`` [Hz] (design 0): storage + i loss stiffness."""
        w = 2.0 * np.pi * np.asarray(frequency, float)
        K = _f0(self.stiffness) + 0j * w
        for k, c in self._branches():
            k, c = _f0(k), _f0(c)
            tau = c / k
            K = K + k * 1j * w * tau / (1.0 + 1j * w * tau)
        return K

    def tangent(self):
        return _f0(self.stiffness), 0.0


class _Maxwell2(MaxwellRubber):
    branches = 2
    state_names = ("f1", "f2")


class _Maxwell3(MaxwellRubber):
    branches = 3
    state_names = ("f1", "f2", "f3")


def fractional_branches(alpha: float, band: tuple[float, float], n: int = 12):
    """Maxwell branches ``(weights w_j, relaxation times tau_j [s])`` whose sum
    ``sum_j w_j i w tau_j / (1 + i w tau_j)`` approximates ``(i w / w_ref)^alpha`` for
    ``w_ref = 1`` rad/s over the band ``band`` [Hz] (0 < alpha < 1).

    The relaxation times are spaced evenly in log over the band widened by a factor of 30 on each
    side (``n`` of them); the weights are the non-negative least squares fit (scipy ``nnls``) of the
    real and imaginary parts, relative to ``|(i w)^alpha|``, at 64 frequencies log-spaced over the
    band; the parallel static part ``w_0`` (the limit at w -> 0, a spring) is fitted too and
    returned as ``weights[0]`` with ``tau[0] = inf``. Outside the band the chain is not the
    fractional element (its modulus flattens). With the default 12 branches the chain is within
    1 % of ``(i w)^alpha`` for 0 < alpha <= 0.95 over bands of up to four decades (0.09 % over
    the default 0.1-100 Hz at alpha = 0.5, 0.65 % at 0.95; tests/physics/test_force_laws.py).
    """
    from scipy.optimize import nnls

    f_lo, f_hi = band
    w = 2.0 * np.pi * np.geomspace(f_lo, f_hi, 64)
    tau = 1.0 / (2.0 * np.pi * np.geomspace(f_lo / 30.0, f_hi * 30.0, n))
    target = (1j * w) ** alpha
    scale = np.abs(target)
    cols = [np.ones_like(w) + 0j] + [1j * w * t / (1.0 + 1j * w * t) for t in tau]
    A = np.array([np.concatenate([(c / scale).real, (c / scale).imag]) for c in cols]).T
    b = np.concatenate([(target / scale).real, (target / scale).imag])
    x, _ = nnls(A, b, maxiter=50 * A.shape[1])
    return x, np.concatenate([[np.inf], tau])


class FractionalRubber(ForceLaw):
    """A fractional-derivative Kelvin-Voigt rubber element (Bagley and Torvik 1985):

    ``F_r = k x + k_f (D / w_ref)^alpha x``, complex stiffness ``K*(w) = k + k_f (i w / w_ref)^alpha``
    (:meth:`exact_complex_stiffness`), ``F_e = -F_r``; ``D^alpha`` the Riemann-Liouville
    derivative of order alpha (0 < alpha < 1), ``w_ref = 2 pi f_ref``.

    It is realized by a chain of :data:`BRANCHES` Maxwell branches (:func:`fractional_branches`)
    fitted to ``(i w / w_ref)^alpha`` over the band ``band_low`` to ``band_high`` [Hz], so that
    every engine runs it as ordinary states; its modulus is within 1 % of the closed form inside
    the band (tested) and not the fractional element's outside it.

    Keys: ``stiffness`` k [N/m], ``fractional_stiffness`` k_f [N/m] (the fractional part's
    stiffness magnitude at f_ref), ``order`` alpha, ``reference_frequency`` f_ref [Hz] (default
    1 Hz), ``band_low``, ``band_high`` [Hz] (default 0.1 and 100 Hz).
    """

    BRANCHES: ClassVar[int] = 12
    signal = "rubber_force"
    linear = True
    state_names = tuple(f"f{j + 1}" for j in range(12))
    parameters = {"stiffness": Param("stiffness", 0.0, "the parallel stiffness k"),
                  "fractional_stiffness": Param("stiffness", None, "the fractional part's stiffness k_f at f_ref",
                                                limit="stiffness", example="20 kN/m"),
                  "order": Param("dimensionless", None, "the derivative's order alpha (0 < alpha < 1)",
                                 example="0.3"),
                  "reference_frequency": Param("frequency", 1.0, "the reference frequency f_ref"),
                  "band_low": Param("frequency", 0.1, "the lowest frequency of the fitted band"),
                  "band_high": Param("frequency", 100.0, "the highest frequency of the fitted band")}

    @classmethod
    def check(cls, params: dict, table: str) -> None:
        a = params.get("order")
        if a is not None and not 0.0 < a < 1.0:
            raise InputError(f"{table}.order = {a:.6g}: the derivative's order alpha must be between 0 and 1 "
                             "(0: a spring, 1: a damper)")
        lo, hi = params.get("band_low", 0.1), params.get("band_high", 100.0)
        if not 0.0 < lo < hi:
            raise InputError(f"{table}.band_low = {lo:.6g} Hz, band_high = {hi:.6g} Hz: need 0 < band_low < band_high")

    @classmethod
    def from_element(cls, element, suspension):
        law = super().from_element(element, suspension)
        wref = 2.0 * math.pi * law.reference_frequency
        wts, tau = fractional_branches(law.order, (law.band_low, law.band_high), cls.BRANCHES)
        # (i w / w_ref)^a = w_ref^-a (i w)^a: branch j a spring k_f w_ref^-a w_j, time tau_j
        scale = law.fractional_stiffness * wref ** (-law.order)
        object.__setattr__(law, "static", float(law.stiffness + scale * wts[0]))
        for j in range(cls.BRANCHES):
            object.__setattr__(law, f"k{j}", float(scale * wts[j + 1]))
            object.__setattr__(law, f"r{j}", float(1.0 / tau[j + 1]))  # 1/tau_j [1/s]
        return law

    def force(self, z, zd, q=()):
        F = self.static * (z - self.rest_height)
        for f in q:
            F = F + f
        return ForceEval(-F, -self.static + 0.0 * zd, 0.0 * zd, tuple(-1.0 + 0.0 * zd for _ in q))

    def state_rates(self, z, zd, q):
        zero = 0.0 * zd
        n = self.BRANCHES
        rate, d_zd, d_q = [], [], []
        for j in range(n):
            k, r = getattr(self, f"k{j}"), getattr(self, f"r{j}")
            rate.append(k * zd - r * q[j])
            d_zd.append(k + zero)
            d_q.append(tuple((-r + zero) if i == j else zero for i in range(n)))
        return ForceStateEval(tuple(rate), tuple(zero for _ in range(n)), tuple(d_zd), tuple(d_q))

    def state_scales(self, shape=()):
        return np.ones(tuple(shape) + (self.BRANCHES,)) * 100.0

    def compiled(self):
        from . import force_kernels as k

        n = self.BRANCHES
        return _compiled(k.chain_force, k.fractional_state_rates, self._floats(
            "static", "rest_height", *(f"k{j}" for j in range(n)), *(f"r{j}" for j in range(n))))

    def complex_stiffness(self, frequency):
        """The realized chain's ``K*(w)`` [N/m] at ``frequency`` [Hz] (design 0)."""
        w = 2.0 * np.pi * np.asarray(frequency, float)
        K = _f0(self.static) + 0j * w
        for j in range(self.BRANCHES):
            k, r = _f0(getattr(self, f"k{j}")), _f0(getattr(self, f"r{j}"))
            K = K + k * 1j * w / (r + 1j * w)
        return K

    def exact_complex_stiffness(self, frequency):
        """The fractional element's closed form ``k + k_f (i w / w_ref)^alpha`` [N/m]."""
        w = 2.0 * np.pi * np.asarray(frequency, float)
        wref = 2.0 * np.pi * _f0(self.reference_frequency)
        return _f0(self.stiffness) + _f0(self.fractional_stiffness) * (1j * w / wref) ** _f0(self.order)

    def tangent(self):
        return _f0(self.static), 0.0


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
for _c in (BergViscousFriction, _Maxwell2, _Maxwell3):
    _c.name = _c.__mro__[1].name


def register_force_law(name: str, cls: type | None = None, *, replace: bool = False):
    """Register a force law under ``name`` (usable as a decorator); a config then names it in
    ``[spring.friction]`` or ``[spring.rubber]`` (``law = "name"``)."""
    return FORCE_LAWS.register(name, cls, replace=replace)


def force_law(name) -> type:
    """The force law registered as ``name`` (a class is returned as is)."""
    return FORCE_LAWS.get(name)
