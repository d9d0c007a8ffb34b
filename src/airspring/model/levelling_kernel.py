"""The levelling valve in the compiled assembly (:mod:`airspring.model.assembly`): the numba form of
:meth:`airspring.model.levelling_valve.LevellingValve.add` (its equations are documented there),
tested against it to 1e-12 (tests/solvers/test_compiled.py).

Its block of P (:func:`airspring.model.compiled._levelling_block`): ``[stages, 1/(stage time
constant), z0, dead band, opening width, supply pressure, p_atm, chamber, first state, fill
orifice (7), exhaust orifice (7), number of sensed springs, then per sensed spring its index and
ride height]``.
"""

import math

import numpy as np
from numba import njit

from airspring.physics.kernels import orifice_mass_flow as _orifice

_jit = njit(cache=True, error_model="numpy")

__all__ = ["smoothstep", "levelling_valve"]


@_jit
def smoothstep(x):
    """:func:`airspring.model.levelling_valve.opening`: ``(s, ds/dx)``, ``s = 3 x^2 - 2 x^3`` on [0, 1]."""
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x)


@_jit
def levelling_valve(u, zx, gzx, Pc, gP, im, P, olv, rates, J, gdm, want):
    """Add the levelling valve of the block at ``olv`` to the assembly's ``rates``, its Jacobian
    rows to ``J`` and its flows' gradient to the chamber's row of ``gdm`` (with ``want``).

    ``zx``, ``gzx``: each spring's height [m] and its gradient (the first spring first); ``Pc``,
    ``gP``: the chambers' pressures [Pa] and gradients; ``im``: each chamber's air-mass state.
    """
    N = gdm.shape[1]
    ns, kr, db, wd = int(P[olv]), P[olv + 1], P[olv + 3], P[olv + 4]
    psup, patm_l, c, s0 = P[olv + 5], P[olv + 6], int(P[olv + 7]), int(P[olv + 8])
    osn = olv + 23  # the sensed springs: their mean deflection
    nsn = int(P[osn])
    if nsn == 1:
        ks = int(P[osn + 1])
        up = zx[ks] - P[osn + 2]
    else:
        w = 1.0 / nsn
        up = 0.0
        for i in range(nsn):
            up += zx[int(P[osn + 1 + 2 * i])] - P[osn + 2 + 2 * i]
        up = up * w
    for j in range(ns):
        rates[s0 + j] = kr * (up - u[s0 + j])
        if want:
            if j == 0:
                for jj in range(N):
                    if nsn == 1:
                        J[s0, jj] = kr * gzx[ks, jj]
                    else:
                        g = 0.0
                        for i in range(nsn):
                            g += w * gzx[int(P[osn + 1 + 2 * i]), jj]
                        J[s0, jj] = kr * g
            else:
                J[s0 + j, s0 + j - 1] += kr
            J[s0 + j, s0 + j] -= kr
        up = u[s0 + j]
    isens = s0 + ns - 1
    hs = u[isens]
    o_f, do_f = smoothstep((-hs - db) / wd)
    o_e, do_e = smoothstep((hs - db) / wd)
    lout = np.zeros(4)
    noq = np.zeros(0)
    mf, mf_dn, me, me_up = 0.0, 0.0, 0.0, 0.0
    if o_f > 0.0:  # a closed valve passes nothing: its law is not evaluated
        _orifice(psup, Pc[c], noq, math.nan, P[olv + 9:olv + 16], lout)
        mf, mf_dn = lout[0], lout[2]
    if o_e > 0.0:
        _orifice(Pc[c], patm_l, noq, math.nan, P[olv + 16:olv + 23], lout)
        me, me_up = lout[0], lout[1]
    qf, qe = o_f * mf, o_e * me
    ia = isens + 1
    rates[im[c]] = rates[im[c]] + qf - qe
    rates[ia] = qf
    rates[ia + 1] = qe
    if want:
        for j in range(N):
            gf = o_f * mf_dn * gP[c, j]
            ge = o_e * me_up * gP[c, j]
            J[ia, j] = gf
            J[ia + 1, j] = ge
            gdm[c, j] += gf - ge
        J[ia, isens] -= mf * do_f / wd
        J[ia + 1, isens] += me * do_e / wd
        gdm[c, isens] += -mf * do_f / wd - me * do_e / wd
