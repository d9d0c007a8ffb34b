"""What the closed forms and the general linear model share: theta, the undamped frequencies and
the transition point from the two stiffnesses K_S and K (Nieto et al. 2008, eqs. 31, 36, 37,
39, 40)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["StiffnessRatios", "transition_frequency", "transmissibility_at_transition"]


def transition_frequency(omega_s, theta):
    """Transition angular frequency ``w_tr = w_s sqrt(2/(theta^2 + 1))`` [rad/s], eq. (39)."""
    return omega_s * np.sqrt(2.0 / (theta**2 + 1.0))


def transmissibility_at_transition(theta):
    """``|X/Y|_tr = (theta^2 + 1)/(theta^2 - 1)`` [-], eq. (40); infinite for theta = 1."""
    with np.errstate(divide="ignore"):
        return (theta**2 + 1.0) / (theta**2 - 1.0)


class StiffnessRatios:
    """theta, the two undamped frequencies and the transition point from ``K_S``, ``K``, ``mass``
    and ``closed`` (eqs. 31, 36, 37, 39, 40), shared by the closed forms and the general linear
    model."""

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

    @property
    def transition_frequency(self) -> float | None:
        """f_tr = w_tr/(2 pi) [Hz], eq. (39); None without mass or for a closed spring."""
        if self.mass is None or self.closed:
            return None
        return float(transition_frequency(self.omega_s, self.theta)) / (2 * math.pi)

    @property
    def transmissibility_at_transition(self) -> float | None:
        """|X/Y| at the transition frequency [-], eq. (40) (infinite for theta = 1); None where
        undefined."""
        if self.mass is None or self.closed:
            return None
        return float(transmissibility_at_transition(np.float64(self.theta)))
