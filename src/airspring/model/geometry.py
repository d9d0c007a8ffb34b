"""The spring's geometry for the model core: its area ``A_s(z)`` and volume ``V_s(z)`` for B designs
(linear laws as arrays, characterization tables per design)."""

from __future__ import annotations

import numpy as np

__all__ = ["Geometry", "scalar_copy"]


def scalar_copy(obj):
    """A copy of a part (law, rig, geometry) of a one-design model with its parameters as Python
    floats."""
    new = object.__new__(type(obj))
    for k, v in vars(obj).items():
        object.__setattr__(new, k, float(np.asarray(v).reshape(-1)[0]) if isinstance(v, np.ndarray) else v)
    return new


class Geometry:
    """The spring's A_s(z), V_s(z) for B designs: linear laws as arrays, tables per design."""

    def __init__(self, springs):
        self.springs = list(springs)
        self.linear = all(sp.table is None for sp in self.springs)
        col = lambda f: np.array([f(sp) for sp in self.springs], float)  # noqa: E731
        self.z0 = col(lambda sp: sp.height)
        self.A0 = col(lambda sp: sp.area)
        self.lam = col(lambda sp: sp.area_slope)
        self.V0 = col(lambda sp: sp.volume)
        self.kap = col(lambda sp: sp.volume_slope)
        rng = [sp.physical_range for sp in self.springs]
        self.lo = np.array([r[0] for r in rng]) + 1e-6
        self.hi = np.array([r[1] for r in rng]) - 1e-6
        self.index = np.arange(len(self.springs))

    def take(self, index):
        new = object.__new__(Geometry)
        new.springs, new.linear = self.springs, self.linear
        for k in ("z0", "A0", "lam", "V0", "kap", "lo", "hi", "index"):
            setattr(new, k, getattr(self, k)[index])
        return new

    def scalar(self) -> "Geometry":
        """This one-design geometry with float parameters."""
        new = scalar_copy(self)
        new.index = int(self.index[0])
        return new

    def evaluate(self, z):
        """``(A, dA/dz, V, dV/dz)`` at heights z ((B,) array, or a float for one design)."""
        if self.linear:
            dz = z - self.z0
            return self.A0 + self.lam * dz, self.lam, self.V0 + self.kap * dz, self.kap
        if isinstance(z, float):
            sp = self.springs[self.index]
            return (float(sp.area_at(z)), float(sp.area_slope_at(z)), float(sp.volume_at(z)),
                    float(sp.volume_slope_at(z)))
        A, dA, V, dV = (np.empty_like(z) for _ in range(4))
        for i in np.unique(self.index):
            sel = self.index == i
            sp, zz = self.springs[i], z[sel]
            A[sel], dA[sel] = sp.area_at(zz), sp.area_slope_at(zz)
            V[sel], dV[sel] = sp.volume_at(zz), sp.volume_slope_at(zz)
        return A, dA, V, dV
