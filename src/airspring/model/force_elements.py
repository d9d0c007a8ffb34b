"""Force elements beside the air spring: the damper and the bump and rebound stops.

They act along the spring's axis, between the same two points as the air spring (the stiffness
rig's force cell and its driven end; the mass rig's base and mass; the quarter car's body and
wheel), so the force the spring unit exerts is

``F = F_air - F_d(dz/dt) + F_stop(z)``

(:mod:`airspring.model.vehicle` for the signs: ``dz/dt`` > 0 in rebound; ``F_d`` opposes it).

* **Damper** (:class:`~airspring.model.vehicle.Damper`): ``F_d = c dz/dt``, or a force-velocity
  table through its points as a monotone cubic (PCHIP, Fritsch-Carlson slopes; C1) and beyond
  them along the end slopes (linear extension, C1 at the end points).
* **Stops** (:class:`~airspring.model.vehicle.Stops`): one-sided springs of stiffness k
  (:attr:`Suspension.stop_stiffness`) at ``spring.min_height`` (bump: pushes the spring open) and
  ``spring.max_height`` (rebound: pulls it shut). The contact is made C1 over the first
  :data:`STOP_SMOOTHING` of penetration p: ``k p^2 / (2 d)`` for ``0 < p < d`` and ``k (p - d/2)``
  beyond, so Newton and harmonic balance see a law with a continuous slope.

:func:`element_forces` is what the model core calls: the added force, its sparse gradient and
the signals ``air_force``, ``damper_force``, ``stop_force``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ForceElements", "STOP_SMOOTHING", "element_key", "element_forces", "damper_force", "stop_force"]

#: Penetration over which a stop's contact stiffness rises smoothly from 0 to k [m].
STOP_SMOOTHING = 1e-3


def element_key(suspension) -> tuple:
    """What of the force elements must agree for designs to share a model: the damper's kind
    (None, "linear", "table") and whether there are stops."""
    d = suspension.damper
    return (None if d is None else "linear" if d.is_linear else "table", suspension.stops is not None)


def _pchip(v, f):
    """Knots, values and the (Fritsch-Carlson, SciPy's) PCHIP slopes of a damper table."""
    from scipy.interpolate import PchipInterpolator

    v, f = np.asarray(v, float), np.asarray(f, float)
    return v, f, PchipInterpolator(v, f).derivative()(v)


def damper_force(table, vel):
    """``(F_d, dF_d/dv)`` of a PCHIP table ``(v, f, slopes)`` (:func:`_pchip`) at velocities
    ``vel`` [m/s] (array or float), linearly extended beyond its end points."""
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
    below ``lo``, negative above ``hi``; C1 over the first ``d`` of penetration."""
    if np.ndim(z) == 0:
        F, dF = 0.0, 0.0
        for p, sign in ((lo - z, 1.0), (z - hi, -1.0)):
            if p > 0.0:
                f, s = (k * p * p / (2 * d), k * p / d) if p < d else (k * (p - 0.5 * d), k)
                F += sign * f
                dF += s  # dp/dz = -sign: d(sign f)/dz = -s for both
        return F, -dF
    F, dF = np.zeros_like(z), np.zeros_like(z)
    for p, sign in ((lo - z, 1.0), (z - hi, -1.0)):
        pp = np.maximum(p, 0.0)
        small = pp < d
        f = np.where(small, k * pp * pp / (2 * d), k * (pp - 0.5 * d))
        s = np.where(small, k * pp / d, k)
        F = F + sign * f
        dF = dF - s
    return F, dF


class ForceElements:
    """The damper and stops of B designs of one structure (:func:`element_key`)."""

    def __init__(self, suspensions) -> None:
        first = suspensions[0]
        self.kind = element_key(first)[0]
        self.stops = first.stops is not None
        col = lambda f: np.array([f(s) for s in suspensions], float)  # noqa: E731
        self.c = col(lambda s: s.damper.coefficient) if self.kind == "linear" else None
        self.tables = [_pchip(s.damper.velocity, s.damper.force) for s in suspensions] if self.kind == "table" \
            else None
        self.index = np.arange(len(suspensions))
        if self.stops:
            self.lo = col(lambda s: s.spring.min_height)
            self.hi = col(lambda s: s.spring.max_height)
            self.k = col(lambda s: s.stop_stiffness)

    @property
    def active(self) -> bool:
        return self.kind is not None or self.stops

    def take(self, index) -> "ForceElements":
        new = object.__new__(ForceElements)
        for key, v in vars(self).items():
            setattr(new, key, v[index] if isinstance(v, np.ndarray) else v)
        return new

    def scalar(self) -> "ForceElements":
        """This one-design part with float parameters."""
        new = object.__new__(ForceElements)
        for key, v in vars(self).items():
            setattr(new, key, v.reshape(-1)[0].item() if isinstance(v, np.ndarray) else v)
        return new

    def damper(self, vel):
        """``(F_d, dF_d/dv)`` at extension velocities ``vel`` [m/s] ((B,) or a float)."""
        if self.kind is None:
            return 0.0, 0.0
        if self.kind == "linear":
            return self.c * vel, self.c
        if np.ndim(vel) == 0:
            return damper_force(self.tables[int(self.index)], vel)
        F, dF = np.empty_like(vel), np.empty_like(vel)
        for i in np.unique(self.index):
            sel = self.index == i
            F[sel], dF[sel] = damper_force(self.tables[i], vel[sel])
        return F, dF

    def stop(self, z):
        """``(F_stop, dF_stop/dz)`` at heights z [m]."""
        if not self.stops:
            return 0.0, 0.0
        return stop_force(z, self.lo, self.hi, self.k)


def element_forces(elements: ForceElements, rig, ur, e, edot, z, gz, r0: int, n: int, jacobian: bool):
    """The force the elements add to the air spring's, ``-F_d(dz/dt) + F_stop(z)`` [N], its sparse
    gradient (columns: states, n the input, n + 1 the input's rate) and the signals
    ``damper_force``, ``stop_force``."""
    Fd, dFd = 0.0, 0.0
    g: dict = {}
    if elements.kind is not None:
        zd, dzd_dur, dzd_dedot = rig.height_rate(ur, e, edot)
        Fd, dFd = elements.damper(zd)
        if jacobian:
            for j, c in dzd_dur.items():
                g[r0 + j] = g.get(r0 + j, 0.0) - dFd * c
            g[n + 1] = g.get(n + 1, 0.0) - dFd * dzd_dedot
    Fs, dFs = elements.stop(z)
    if jacobian and elements.stops:
        for j, c in gz.items():
            g[j] = g.get(j, 0.0) + dFs * c
    return Fs - Fd, g, {"damper_force": Fd, "stop_force": Fs}
