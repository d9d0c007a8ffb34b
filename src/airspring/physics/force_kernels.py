"""Compiled kernels of the built-in force laws (:mod:`.force`): the same equations as their Python
classes, as numba functions of plain floats and arrays (the compiled engine,
:mod:`airspring.model.compiled`).

A force law's compiled form (:meth:`airspring.physics.registry.Law.compiled`) has two kernels with
fixed signatures, the arguments of :meth:`~airspring.physics.force_law.ForceLaw.force` and
:meth:`~airspring.physics.force_law.ForceLaw.state_rates` for one design:

* ``force(z, zd, q, par, out)`` fills ``out = [F_e, dF_e/dz, dF_e/dzd, dF_e/dq...]``
  (the record ``ForceEval``);
* ``state_rates(z, zd, q, par, out)`` fills ``out[c] = [r, dr/dz, dr/dzd, dr/dq...]`` per own
  state c (the record ``ForceStateEval``; :func:`no_state_rates` for a law without states).

``z`` [m] is the spring's height, ``zd`` [m/s] its extension velocity, ``q`` the law's states and
``par`` its packed parameters (its ``compiled()`` method says the order; ``rest`` is the rest
height z_0). Units and the equations' sources are documented once, on the classes; the kernels are
tested against them to 1e-12 (tests/solvers/test_compiled.py). The built-in laws are dispatched
by code (:data:`BUILTIN_FORCE`, :func:`builtin_force`), so that one compiled assembly serves them
all. Every kernel is compiled with ``cache=True``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["damper_force", "damper_table_force", "stops_force", "kelvin_voigt_force", "berg_force",
           "berg_state_rates", "dahl_force", "dahl_state_rates", "lugre_force", "lugre_state_rates",
           "chain_force", "maxwell_state_rates", "fractional_state_rates", "emergency_force", "emergency_state_rates",
           "no_state_rates", "BUILTIN_FORCE", "builtin_force", "builtin_force_state_rates"]

_jit = njit(cache=True, error_model="numpy")


@_jit
def _sign(x):
    """``np.sign``: 0 at 0."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@_jit
def no_state_rates(z, zd, q, par, out):
    """A force law without states of its own."""
    return


# --- the damper and the stops -----------------------------------------------------------------------
@_jit
def damper_force(z, zd, q, par, out):
    """``LinearDamper``: ``F_e = -c zd``; par = [c]."""
    out[0] = -par[0] * zd
    out[1] = 0.0
    out[2] = -par[0]


@_jit
def damper_table_force(z, zd, q, par, out):
    """``TableDamper``: ``F_e = -F_d(zd)``, the PCHIP table (:func:`airspring.physics.force.damper_force`)
    linearly extended beyond its ends; par = [n, v_1..v_n, f_1..f_n, slopes_1..slopes_n]."""
    nk = int(par[0])
    v = par[1:1 + nk]
    f = par[1 + nk:1 + 2 * nk]
    d = par[1 + 2 * nk:1 + 3 * nk]
    if zd < v[0]:
        F, dF = f[0] + d[0] * (zd - v[0]), d[0]
    elif zd > v[nk - 1]:
        F, dF = f[nk - 1] + d[nk - 1] * (zd - v[nk - 1]), d[nk - 1]
    else:
        k = min(max(np.searchsorted(v, zd) - 1, 0), nk - 2)
        h = v[k + 1] - v[k]
        t = min(max((zd - v[k]) / h, 0.0), 1.0)
        F = ((2 * t**3 - 3 * t**2 + 1) * f[k] + (t**3 - 2 * t**2 + t) * h * d[k] + (-2 * t**3 + 3 * t**2) * f[k + 1]
             + (t**3 - t**2) * h * d[k + 1])
        dF = ((6 * t**2 - 6 * t) * f[k] + (3 * t**2 - 4 * t + 1) * h * d[k] + (-6 * t**2 + 6 * t) * f[k + 1]
              + (3 * t**2 - 2 * t) * h * d[k + 1]) / h
    out[0] = -F
    out[1] = 0.0
    out[2] = -dF


@_jit
def stops_force(z, zd, q, par, out):
    """``Stops`` (:func:`airspring.physics.force.stop_force`); par = [lower, upper, k, smoothing]."""
    lo, hi, k, dd = par[0], par[1], par[2], par[3]
    F, dF = 0.0, 0.0
    for j in range(2):
        p = lo - z if j == 0 else z - hi
        sign = 1.0 if j == 0 else -1.0
        if p > 0.0:
            if p < dd:
                f, s = k * p * p / (2 * dd), k * p / dd
            else:
                f, s = k * (p - 0.5 * dd), k
            F += sign * f
            dF += s
    out[0] = F
    out[1] = -dF
    out[2] = 0.0


@_jit
def kelvin_voigt_force(z, zd, q, par, out):
    """``KelvinVoigt``: ``F_e = -(k x + c zd)``; par = [k, c, rest]."""
    out[0] = -(par[0] * (z - par[2]) + par[1] * zd)
    out[1] = -par[0]
    out[2] = -par[1]


# --- friction ---------------------------------------------------------------------------------------
@_jit
def berg_force(z, zd, q, par, out):
    """``BergFriction`` (and ``BergViscousFriction``, a 4th state F_v):
    ``F_e = -(F_f + F_v + k_e x)``; par = [F_max, x_2, delta, k_e, rest, k_v, c_v]."""
    F = -(q[0] + par[3] * (z - par[4]))
    out[3] = -1.0
    out[4] = 0.0
    out[5] = 0.0
    if q.size > 3:
        F = F - q[3]
        out[6] = -1.0
    out[0] = F
    out[1] = -par[3]
    out[2] = 0.0


@_jit
def berg_state_rates(z, zd, q, par, out):
    """``BergFriction.state_rates``: states ``(F_f, F_s, sigma[, F_v])``."""
    F, Fs, sg = q[0], q[1], q[2]
    Fm, x2, delta = par[0], par[1], par[2]
    k0 = Fm / x2
    num, den = Fm - sg * F, Fm - sg * Fs
    g = num / den
    ag = abs(g)
    dg = 2.0 * ag * zd * k0
    av, sv = abs(zd), _sign(zd)
    rs = (zd - av * sg) / delta
    rs_zd = (1.0 - sv * sg) / delta
    rs_sg = -av / delta
    aw, sw = abs(rs), _sign(rs)
    for c in range(q.size):
        for j in range(3 + q.size):
            out[c, j] = 0.0
    out[0, 0] = zd * k0 * g * ag
    out[0, 2] = k0 * g * ag
    out[0, 3] = dg * (-sg) / den
    out[0, 4] = dg * num * sg / (den * den)
    out[0, 5] = dg * (-F * den + num * Fs) / (den * den)
    out[1, 0] = 4.0 * (F - Fs) * aw
    out[1, 2] = 4.0 * (F - Fs) * sw * rs_zd
    out[1, 3] = 4.0 * aw
    out[1, 4] = -4.0 * aw
    out[1, 5] = 4.0 * (F - Fs) * sw * rs_sg
    out[2, 0] = rs
    out[2, 2] = rs_zd
    out[2, 5] = rs_sg
    if q.size > 3:  # the viscous (Maxwell) branch: dF_v/dt = k_v zd - (k_v/c_v) F_v
        kv, cv = par[5], par[6]
        out[3, 0] = kv * zd - (kv / cv) * q[3]
        out[3, 2] = kv
        out[3, 6] = -(kv / cv)


@_jit
def dahl_force(z, zd, q, par, out):
    """``DahlFriction``: ``F_e = -F_f``; par = [F_c, sigma_0, i]."""
    out[0] = -q[0]
    out[1] = 0.0
    out[2] = 0.0
    out[3] = -1.0


@_jit
def dahl_state_rates(z, zd, q, par, out):
    """``DahlFriction.state_rates``: ``dF_f/dt = sigma_0 zd g(u)``, ``u = 1 - F_f sgn(zd)/F_c``."""
    Fc, s0, i = par[0], par[1], par[2]
    sg = _sign(zd)
    u = 1.0 - q[0] * sg / Fc
    au = abs(u)
    g = au ** i * _sign(u)
    dg_du = i * au ** (i - 1.0)
    out[0, 0] = s0 * zd * g
    out[0, 1] = 0.0
    out[0, 2] = s0 * g
    out[0, 3] = s0 * zd * dg_du * (-sg / Fc)


@_jit
def _lugre_bdot(zd, b, par):
    """``LuGreFriction._bdot``: ``(db/dt, d/dzd, d/db)``; par = [F_c, F_s, v_s, s0, s1, s2]."""
    Fc, Fs, vs, s0 = par[0], par[1], par[2], par[3]
    ex = math.exp(-(zd / vs) ** 2)
    g = Fc + (Fs - Fc) * ex
    dgv = (Fs - Fc) * ex * (-2.0 * zd / vs**2)
    av, sg = abs(zd), _sign(zd)
    r = zd - s0 * av * b / g
    r_zd = 1.0 - s0 * b * (sg * g - av * dgv) / (g * g)
    r_b = -s0 * av / g
    return r, r_zd, r_b


@_jit
def lugre_force(z, zd, q, par, out):
    """``LuGreFriction``: ``F_e = -(s0 b + s1 db/dt + s2 zd)``."""
    r, r_zd, r_b = _lugre_bdot(zd, q[0], par)
    s0, s1, s2 = par[3], par[4], par[5]
    out[0] = -(s0 * q[0] + s1 * r + s2 * zd)
    out[1] = 0.0
    out[2] = -(s1 * r_zd + s2)
    out[3] = -(s0 + s1 * r_b)


@_jit
def lugre_state_rates(z, zd, q, par, out):
    r, r_zd, r_b = _lugre_bdot(zd, q[0], par)
    out[0, 0] = r
    out[0, 1] = 0.0
    out[0, 2] = r_zd
    out[0, 3] = r_b


# --- rubber: a spring in parallel with Maxwell branches ---------------------------------------------
@_jit
def chain_force(z, zd, q, par, out):
    """``MaxwellRubber`` / ``FractionalRubber``: ``F_e = -(k_0 x + sum_j f_j)``; par = [k_0, rest, ...]."""
    F = par[0] * (z - par[1])
    for j in range(q.size):
        F = F + q[j]
        out[3 + j] = -1.0
    out[0] = -F
    out[1] = -par[0]
    out[2] = 0.0


@_jit
def maxwell_state_rates(z, zd, q, par, out):
    """``MaxwellRubber.state_rates``: ``df_j/dt = k_j zd - (k_j/c_j) f_j``; par = [k_0, rest, k_1,
    c_1, k_2, c_2, k_3, c_3]."""
    n = q.size
    for j in range(n):
        k, c = par[2 + 2 * j], par[3 + 2 * j]
        for i in range(3 + n):
            out[j, i] = 0.0
        out[j, 0] = k * zd - (k / c) * q[j]
        out[j, 2] = k
        out[j, 3 + j] = -(k / c)


@_jit
def fractional_state_rates(z, zd, q, par, out):
    """``FractionalRubber.state_rates``: ``df_j/dt = k_j zd - r_j f_j``; par = [static, rest,
    k_1..k_n, r_1..r_n]."""
    n = q.size
    for j in range(n):
        k, r = par[2 + j], par[2 + n + j]
        for i in range(3 + n):
            out[j, i] = 0.0
        out[j, 0] = k * zd - r * q[j]
        out[j, 2] = k
        out[j, 3 + j] = -r


# --- the built-in laws by code -------------------------------------------------------------------------
#: The built-in force laws' kernels ``(force, state_rates)``, by code (the index): damper,
#: damper_table, stops, kelvin_voigt, berg, dahl, lugre, maxwell, fractional.
# --- the emergency spring (physics/emergency.py) ---------------------------------------------------
@_jit
def emergency_force(z, zd, q, par, out):
    """``EmergencySpring``: no force of its own (in series with the bellows); par = [k_e, c_e, F_air0]."""
    for i in range(out.size):
        out[i] = 0.0


@_jit
def emergency_state_rates(z, zd, q, par, out):
    """``EmergencySpring``: ``d(delta_e)/dt = (F_air - F_air0 - k_e delta_e) / c_e``, z the air force F_air [N]."""
    out[0, 0] = (z - par[2] - par[0] * q[0]) / par[1]
    out[0, 1] = 1.0 / par[1]
    out[0, 2] = 0.0
    out[0, 3] = -par[0] / par[1]


BUILTIN_FORCE = ((damper_force, no_state_rates), (damper_table_force, no_state_rates), (stops_force, no_state_rates),
                 (kelvin_voigt_force, no_state_rates), (berg_force, berg_state_rates),
                 (dahl_force, dahl_state_rates), (lugre_force, lugre_state_rates), (chain_force, maxwell_state_rates),
                 (chain_force, fractional_state_rates), (emergency_force, emergency_state_rates))


@_jit
def builtin_force(code, z, zd, q, par, out):
    """The built-in force law ``code`` (:data:`BUILTIN_FORCE`)."""
    if code == 0:
        damper_force(z, zd, q, par, out)
    elif code == 1:
        damper_table_force(z, zd, q, par, out)
    elif code == 2:
        stops_force(z, zd, q, par, out)
    elif code == 3:
        kelvin_voigt_force(z, zd, q, par, out)
    elif code == 4:
        berg_force(z, zd, q, par, out)
    elif code == 5:
        dahl_force(z, zd, q, par, out)
    elif code == 6:
        lugre_force(z, zd, q, par, out)
    elif code == 9:
        emergency_force(z, zd, q, par, out)
    else:
        chain_force(z, zd, q, par, out)


@_jit
def builtin_force_state_rates(code, z, zd, q, par, out):
    if code == 4:
        berg_state_rates(z, zd, q, par, out)
    elif code == 5:
        dahl_state_rates(z, zd, q, par, out)
    elif code == 6:
        lugre_state_rates(z, zd, q, par, out)
    elif code == 7:
        maxwell_state_rates(z, zd, q, par, out)
    elif code == 8:
        fractional_state_rates(z, zd, q, par, out)
    elif code == 9:
        emergency_state_rates(z, zd, q, par, out)
