"""What the closed forms and the general linear model share: theta and the undamped frequencies
from the two stiffnesses K_S and K (Nieto et al. 2008, eqs. 31, 36, 37)."""

from __future__ import annotations

import math

__all__ = ["StiffnessRatios"]


class StiffnessRatios:
    """theta and the two undamped frequencies from ``K_S``, ``K`` and ``mass`` (eqs. 31, 36, 37),
    shared by the closed forms and the general linear model."""

    @property
    def theta(self) -> float:
        """``theta = sqrt(K_S / K)`` [-], eq. (31)."""
        return math.sqrt(self.K_S / self.K)

    @property
    def omega_s(self) -> float | None:
        """``w_s = sqrt(K_S/M)`` [rad/s]; None without mass."""
        return None if self.mass is None else math.sqrt(self.K_S / self.mass)

    @property
    def omega(self) -> float | None:
        """``w = sqrt(K/M)`` [rad/s]; None without mass."""
        return None if self.mass is None else math.sqrt(self.K / self.mass)
