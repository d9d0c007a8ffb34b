"""Compressible pipe flow in every regime: the numerics of flow law ``"pipe"`` (:mod:`.flow`).

Pure, vectorised functions of NumPy arrays (or floats), no law classes. In the signed Reynolds
number ``rho = 4 mdot / (pi D mu)`` and the pressure scale ``c = (mu / D) sqrt(R T)`` [Pa] the
isothermal compressible pipe relation with friction, minor losses and acceleration (Shapiro, The
Dynamics and Thermodynamics of Compressible Fluid Flow, 1953, ch. 6; White, Fluid Mechanics,
sec. 9.9)

    P_1^2 - P_2^2 = R T G^2 (f L/D + K + 2 ln(P_1/P_2)),    G = mdot / A_p,

reads ``E(rho) = Phi(rho) + 2 rho^2 ln(P_1/P_2) - (P_1^2 - P_2^2) / c^2 = 0`` with the odd,
smooth loss function ``Phi(rho) = 64 (L/D) rho g(|rho|) + K rho^3 / sqrt(rho^2 + 1)``:

* ``g(Re) = Re f / 64`` from an all-regime Darcy friction factor in Churchill's form (Churchill,
  Chem. Eng. 84(24), 1977) with softer blending: ``f = (f_L^n + f_T^n)^(1/n)``, ``f_L = 64/Re``,
  ``f_T = 8 (A^m + B^m)^(-1/(8 m))``, ``A = [-2.457 ln((7/Re)^0.9 + 0.27 eps/D)]^16``,
  ``B = (37530/Re)^16``. Churchill's own exponents are n = 12, m = 1; this law takes
  n = :data:`BLEND` = 4, m = :data:`SWITCH` = 1/4. Why: Churchill's switch is steep (the
  turbulent-to-laminar ratio goes like Re^36 near Re 2200, and A and B swap within ~6 % of Re),
  so under a sine the friction turns within a few thousandths of the period, and a periodic
  solution needs hundreds of harmonics for its first harmonic to 1e-6 (the 4 mm x 1 m pipe at
  3 Hz, 5 mm, Re 4e4, with inertance: 1.1e-5 off time marching at 96 harmonics, 2.2e-6 at 192;
  with the softer switch 1.9e-6 and 3.3e-7). The transition region is intermittent and
  physically uncertain (Churchill's own curve there is an interpolation); the softer switch
  moves f by at most ~20 % within Re 2000-4000 (0.0374 against 0.0406 at 4000, no hump of 0.043
  at 3000) and keeps the published values away from it: 64/Re within 2e-5 below Re 1000,
  Colebrook within 0.2 % at Re >= 1e4 (the Moody values in
  tests/physics/test_flow_laws.py). ``f L/D G^2`` is then ``64 (L/D) rho g (mu/D)^2``, linear in
  the flow at low Re (smooth through zero flow); below Re = 1, ``g = 1`` exactly (the
  correction there is below 1e-30).
* the minor loss ``K G |G|`` with ``|G|`` smoothed as ``G^2 / sqrt(G^2 + G_s^2)``, ``G_s`` the
  flux at Re = :data:`RE_MINOR` = 1: C-infinity through zero flow, relative change below 1e-8 of
  the minor loss at Re > 1e4, and below 1e-9 of the laminar friction at Re < 1e-3 (where
  ``pipe`` is ``laminar``). A wider smoothing (Re 300) was measured to change nothing in the
  harmonics a periodic solution needs (the laminar friction dominates there), and it would move
  the choked rate off Shapiro's closed form by 1e-6, so it is not taken. The sharp turn left is
  the physical one: friction ~ G|G| when turbulent, rounded only by the laminar window
  Re < ~2000; its harmonics decay algebraically (~h^-3) at high peak Re.

Choking: with the upstream pressure fixed the flow peaks where ``P_2 = G sqrt(R T)`` (exit Mach
number ``1/sqrt(gamma)``, isothermal choking; Shapiro ch. 6: ``x^2 - 1 - 2 ln x = f L/D + K`` with
``x = P_1 / P_2*``); below that downstream pressure the flow stays at the choked rate. The law
uses ``P_e = max(P_2, P_2*)``, C1 because ``d mdot / d P_2 = 0`` at ``P_2*``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["churchill", "darcy_friction_factor", "loss_function", "choke_pressure", "steady_reynolds",
           "drive", "choke_ratio_bound", "RE_SMOOTH", "RE_MINOR", "BLEND", "SWITCH"]

#: The Reynolds number below which the friction's g is 1 (its correction there is below 1e-30) [-].
RE_SMOOTH = 1.0
#: The Reynolds number of the smoothing of ``|G|`` in the minor loss [-].
RE_MINOR = 1.0
#: The exponent n blending laminar and turbulent friction, ``f = (f_L^n + f_T^n)^(1/n)`` (12: Churchill's) [-].
BLEND = 4.0
#: The exponent m switching Churchill's turbulent A and transitional B, ``(A^m + B^m)^(1/m)`` (1: Churchill's) [-].
SWITCH = 0.25


def churchill(re, rel_roughness):
    """``g = Re f / 64`` of the all-regime friction factor (Churchill's form with the blending
    exponent :data:`BLEND`, module docstring) and ``dg/dRe``, for ``Re >= 0``.

    Parameters
    ----------
    re : ndarray or float
        Reynolds number (>= 0) [-].
    rel_roughness : ndarray or float
        eps / D [-].
    """
    n, m = BLEND, SWITCH
    r = np.maximum(re, RE_SMOOTH)
    t = (7.0 / r) ** 0.9
    w = t + 0.27 * rel_roughness
    a0 = -2.457 * np.log(w)
    A = (a0 * a0) ** (8.0 * m)  # Churchill's A^m
    B = (37530.0 / r) ** (16.0 * m)  # B^m
    AB = A + B
    h = (r / 8.0) ** n * AB ** (-n / (8.0 * m))  # (f_T / f_L)^n
    g = (1.0 + h) ** (1.0 / n)
    dA = 16.0 * m * A / a0 * 2.457 * 0.9 * t / (r * w)
    dB = -16.0 * m * B / r
    dh = h * (n / r - (n / (8.0 * m)) * (dA + dB) / AB)
    dg = np.where(re > RE_SMOOTH, (1.0 + h) ** (1.0 / n - 1.0) * dh / n, 0.0)
    return g, dg


def darcy_friction_factor(re, rel_roughness=0.0):
    """Darcy friction factor f [-] by Churchill (1977), all regimes (64/Re laminar)."""
    re = np.asarray(re, float)
    return 64.0 * churchill(re, rel_roughness)[0] / re


def loss_function(rho, LD, K, e):
    """``Phi(rho)`` and ``Phi'(rho)``: friction and minor loss in reduced form (module docstring)."""
    a = np.abs(rho)
    g, dg = churchill(a, e)
    s2 = rho * rho + RE_MINOR**2
    s = np.sqrt(s2)
    phi = 64.0 * LD * rho * g + K * rho**3 / s
    dphi = 64.0 * LD * (g + a * dg) + K * (3.0 * rho * rho / s - rho**4 / (s * s2))
    return phi, dphi


def _newton(fun, lo, hi, x, maxit: int = 80):
    """Safeguarded vectorised Newton for an increasing ``fun`` (returns F, F') bracketed by
    [lo, hi]: a Newton step that leaves the bracket is replaced by bisection."""
    for _ in range(maxit):
        F, dF = fun(x)
        lo = np.where(F < 0, x, lo)
        hi = np.where(F > 0, x, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(F == 0, 0.0, F / dF)
        xn = x - step
        bad = ~((xn >= lo) & (xn <= hi)) | ~np.isfinite(xn)
        xn = np.where(bad, 0.5 * (lo + hi), xn)
        done = np.all((np.abs(xn - x) <= 1e-13 * np.abs(x)) | (hi - lo <= 1e-15 * hi) | (F == 0))
        x = xn
        if done:
            break
    return x


def choke_ratio_bound(K):
    """``1 / x_K`` with ``x_K^2 - 1 - 2 ln x_K = K``: the choked exit pressure is at most this
    fraction of the upstream one (friction only lowers it) [-]."""
    K = np.asarray(K, float)
    x = np.sqrt(1.0 + K) + 1.0  # above the root; Newton on a convex increasing function
    for _ in range(60):
        F = x * x - 1.0 - 2.0 * np.log(x) - K
        with np.errstate(all="ignore"):
            xn = x - F / (2.0 * x - 2.0 / x)
        x = np.where(K > 0, np.where(np.isfinite(xn) & (xn >= 1.0), xn, x), 1.0)
    return 1.0 / x


def choke_pressure(p_hi, c, LD, K, e):
    """The choked exit pressure ``P_2* = c rho*`` [Pa] for upstream ``p_hi`` [Pa], with
    ``dP_2*/dp_hi`` and ``dP_2*/dc``: ``rho*^2 + Phi(rho*) + 2 rho*^2 ln(pi_h / rho*) = pi_h^2``,
    ``pi_h = p_hi / c`` (module docstring)."""
    ph = p_hi / c
    ph2 = ph * ph
    a, b = 1.0 + K, 64.0 * LD
    upper = 2.0 * (ph2 + 0.5 * K) / (b + np.sqrt(b * b + 4.0 * a * (ph2 + 0.5 * K)))
    upper = np.minimum(upper, ph)

    def fun(x):
        phi, dphi = loss_function(x, LD, K, e)
        ln = np.log(ph / np.maximum(x, 1e-300))
        return x * x + phi + 2.0 * x * x * ln - ph2, dphi + 4.0 * x * ln

    rho = _newton(fun, 0.0 * ph, upper, upper)
    _, dH = fun(rho)
    drho = -(2.0 * rho * rho / ph - 2.0 * ph) / dH
    return c * rho, drho, rho - ph * drho


def _effective(p1, p2, c, LD, K, e, bound):
    """Upstream and downstream pressures with the choke applied, ``(pu, pd, fwd, map)``, ``map``
    the derivatives ``(d pe/d p_hi, d pe/d p_lo, d pe/d c)`` of the limited pressure ``pe``."""
    fwd = p1 >= p2
    hi, lo = np.maximum(p1, p2), np.minimum(p1, p2)
    zero = 0.0 * hi
    if np.all(lo >= bound * hi):  # no choking possible anywhere: skip the choke solve
        pe, maps = lo, (zero, zero + 1.0, zero)
    else:
        ps, dps_dhi, dps_dc = choke_pressure(hi, c, LD, K, e)
        choked = lo < ps
        pe = np.where(choked, ps, lo)
        maps = (np.where(choked, dps_dhi, 0.0), np.where(choked, 0.0, 1.0), np.where(choked, dps_dc, 0.0))
    return np.where(fwd, hi, pe), np.where(fwd, pe, hi), fwd, maps


def _chain(d_pu, d_pd, d_c, fwd, maps):
    """Derivatives in (p1, p2, c) from those in the effective (pu, pd) and c."""
    e_hi, e_lo, e_c = maps
    d_p1 = np.where(fwd, d_pu + d_pd * e_hi, d_pu * e_lo)
    d_p2 = np.where(fwd, d_pd * e_lo, d_pd + d_pu * e_hi)
    return d_p1, d_p2, d_c + np.where(fwd, d_pd, d_pu) * e_c


def steady_reynolds(p1, p2, c, LD, K, e, bound):
    """The steady signed Reynolds number from p1 to p2 [Pa] and its derivatives in p1, p2 and c.

    Solved by safeguarded Newton for ``|rho|`` on the forward relation (started above the root,
    where Newton on the convex ``E`` descends monotonically); derivatives by the implicit
    function theorem on the signed relation ``E(rho; pu, pd, c) = 0``.
    """
    pu, pd, fwd, maps = _effective(p1, p2, c, LD, K, e, bound)
    c2 = c * c
    hi, lo = np.maximum(pu, pd), np.minimum(pu, pd)
    lam = np.log(hi / lo)
    delta = (hi - lo) * (hi + lo) / c2
    b, q = 64.0 * LD, K + 2.0 * lam
    upper = np.minimum(delta / b, 2.0 * (delta + 0.5 * K) / (b + np.sqrt(b * b + 4.0 * q * (delta + 0.5 * K))))

    def fun(x):
        phi, dphi = loss_function(x, LD, K, e)
        return phi + 2.0 * x * x * lam - delta, dphi + 4.0 * x * lam

    r = _newton(fun, 0.0 * upper, upper, upper)
    rho = np.where(fwd, r, -r)
    _, dphi = loss_function(rho, LD, K, e)
    E_rho = dphi + 4.0 * rho * np.log(pu / pd)
    d_pu = -(2.0 * rho * rho / pu - 2.0 * pu / c2) / E_rho
    d_pd = -(-2.0 * rho * rho / pd + 2.0 * pd / c2) / E_rho
    d_c = -(2.0 * (pu * pu - pd * pd) / (c2 * c)) / E_rho
    return (rho,) + _chain(d_pu, d_pd, d_c, fwd, maps)


def drive(rho, p1, p2, c, LD, K, e, bound):
    """The net pressure driving a pipe's air column, ``pu - pd - c^2 (Phi + 2 rho^2 ln(pu/pd)) /
    (pu + pd)`` [Pa] (zero exactly on :func:`steady_reynolds`), and its derivatives in rho, p1,
    p2 and c."""
    pu, pd, fwd, maps = _effective(p1, p2, c, LD, K, e, bound)
    c2 = c * c
    phi, dphi = loss_function(rho, LD, K, e)
    lam = np.log(pu / pd)
    S = pu + pd
    M = phi + 2.0 * rho * rho * lam
    d = pu - pd - c2 * M / S
    d_rho = -c2 * (dphi + 4.0 * rho * lam) / S
    d_pu = 1.0 - c2 * 2.0 * rho * rho / (pu * S) + c2 * M / (S * S)
    d_pd = -1.0 + c2 * 2.0 * rho * rho / (pd * S) + c2 * M / (S * S)
    d_c = -2.0 * c * M / S
    return (d, d_rho) + _chain(d_pu, d_pd, d_c, fwd, maps)
