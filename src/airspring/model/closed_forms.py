"""The paper's closed forms of the linear model (Nieto et al. 2008, section 3, eqs. 21-40).

Pure, vectorised functions of the stiffness terms, one equation each (pvlib's style): the fast path
of every linear analysis on the paper's laws and the oracles of the tests. They import nothing of
the model; :class:`airspring.model.linear.LinearModel` evaluates them for one suspension, and
:class:`airspring.model.linearize.LinearSystem` is the general linear system they are a case of.
Pressures follow docs/theory.md section 1: gauge ``p_g`` in the area term, absolute
``P = p_g + p_atm`` in the volume and flow terms; the polytropic index n enters as in
docs/theory.md section 5.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "stiffness_terms",
    "dynamic_stiffness",
    "characteristic_coefficients",
    "transmissibility",
    "transmissibility_dimensionless",
    "stiffness_ratio",
    "epsilon",
    "transition_frequency",
    "transmissibility_at_transition",
]


def stiffness_terms(p_gauge, p_abs, area, area_slope, volume, volume_slope, reservoir_volume,
                    restriction, n=1.0, gamma=1.4):
    """Stiffness terms of the linear model, eqs. (25)-(29) and W (after eq. 24).

    Parameters
    ----------
    p_gauge, p_abs : float or array_like
        Static gauge and absolute pressures [Pa].
    area, area_slope : float or array_like
        A_s(z0) [m^2], lambda = dA_s/dz [m^2/m].
    volume, volume_slope : float or array_like
        V_s(z0) [m^3], kappa = dV_s/dz [m^3/m].
    reservoir_volume : float or array_like
        V_r [m^3]; 0 for a closed spring.
    restriction : float or array_like
        C_r [m^3/(Pa s)].
    n, gamma : float
        Polytropic index and ratio of specific heats [-].

    Returns
    -------
    dict
        ``K_AS = -p_g lambda``, ``K_VS = n P A kappa / V_s``, ``K_VSR = n P A kappa/(V_s + V_r)``,
        ``K_S = K_AS + K_VS``, ``K = K_AS + K_VSR`` [N/m], ``W = n gamma C_r P / V_r`` [1/s]
        (0 for a closed spring).
    """
    K_AS = -p_gauge * area_slope
    K_VS = n * p_abs * area * volume_slope / volume
    K_VSR = n * p_abs * area * volume_slope / (volume + reservoir_volume)
    with np.errstate(divide="ignore", invalid="ignore"):
        W = np.where(np.asarray(reservoir_volume) > 0,
                     n * gamma * restriction * p_abs / np.where(np.asarray(reservoir_volume) > 0, reservoir_volume, 1.0),
                     0.0)
    if np.ndim(W) == 0:
        W = float(W)
    return {"K_AS": K_AS, "K_VS": K_VS, "K_VSR": K_VSR, "K_S": K_AS + K_VS, "K": K_AS + K_VSR, "W": W}


def dynamic_stiffness(s, K_AS, K_VS, K_VSR, W):
    """Dynamic stiffness ``k(s) = -F(s)/Z(s)`` [N/m], eq. (24).

    ``k(s) = [s (K_AS + K_VS) + W K_VS (1 + K_AS/K_VSR)] / [s + W K_VS/K_VSR]``;
    ``k(0) = K``, ``k(inf) = K_S`` (eqs. 34, 35). Broadcasts over all arguments.
    """
    return (s * (K_AS + K_VS) + W * K_VS * (1.0 + K_AS / K_VSR)) / (s + W * K_VS / K_VSR)


def characteristic_coefficients(M, K_AS, K_VS, K_VSR, W):
    """Coefficients (a2, a1, a0) of the denominator of eq. (30): ``s^3 + a2 s^2 + a1 s + a0``."""
    a2 = W * K_VS / K_VSR
    a1 = (K_AS + K_VS) / M
    a0 = W * K_VS / M * (1.0 + K_AS / K_VSR)
    return a2, a1, a0


def transmissibility(s, M, K_AS, K_VS, K_VSR, W):
    """Transmissibility ``X(s)/Y(s)`` [-] of the mass rig, eq. (30). Broadcasts.

    Equal to ``k(s) / (M s^2 + k(s))`` with k from eq. (24).
    """
    a2, a1, a0 = characteristic_coefficients(M, K_AS, K_VS, K_VSR, W)
    return (s * a1 + a0) / (s**3 + a2 * s**2 + a1 * s + a0)


def transmissibility_dimensionless(s, omega_s, theta, epsilon):
    """Dimensionless transmissibility, eq. (33).

    ``X/Y = (s/(w_s eps) + 1) / (s^3/(w_s^3 eps) + s^2 theta^2/w_s^2 + s/(w_s eps) + 1)``.
    """
    ws = omega_s
    return (s / (ws * epsilon) + 1.0) / (s**3 / (ws**3 * epsilon) + s**2 * theta**2 / ws**2
                                        + s / (ws * epsilon) + 1.0)


def stiffness_ratio(K_S, K):
    """``theta = sqrt(K_S / K)`` [-], eq. (31), from the closed-spring and static stiffnesses [N/m]."""
    return np.sqrt(K_S / K)


def epsilon(W, K_VS, K_VSR, omega_s, theta):
    """``eps = W K_VS / (w_s theta^2 K_VSR)`` [-], eq. (32); W [1/s], stiffnesses [N/m], w_s [rad/s]."""
    return W / (omega_s * theta**2) * K_VS / K_VSR


def transition_frequency(omega_s, theta):
    """Transition angular frequency ``w_tr = w_s sqrt(2/(theta^2 + 1))`` [rad/s], eq. (39)."""
    return omega_s * np.sqrt(2.0 / (theta**2 + 1.0))


def transmissibility_at_transition(theta):
    """``|X/Y|_tr = (theta^2 + 1)/(theta^2 - 1)`` [-], eq. (40); infinite for theta = 1."""
    with np.errstate(divide="ignore"):
        return (theta**2 + 1.0) / (theta**2 - 1.0)
