"""The compiled assembly of the model core's right-hand side and dense Jacobian.

As it stands, this module serves every built-in law: its kernels are the built-in laws' dispatchers by code
(:data:`airspring.physics.kernels.BUILTIN_FLOW`, ``BUILTIN_CHAMBER``,
:data:`airspring.physics.force_kernels.BUILTIN_FORCE`), and it is compiled once and cached on disk (numba
``cache=True``). For a plug-in law with a compiled form, :mod:`airspring.model.compiled` writes a copy of this
file whose import block (between the markers) binds the plug-in's kernels instead, and compiles that copy
once. The equations are those of :meth:`airspring.model.core.Model.evaluate` (Nieto et al. 2008, eq. 20 as
corrected in docs/theory.md sections 2, 4, 5: air masses as states, ``dm_up/dt = -mdot``, ``dm_down/dt =
+mdot``, the spring unit's force ``F = (P_s - p_atm) A_s(z) + sum_e F_e(z, dz/dt, q_e)``), for the mass and
stiffness rigs, the quarter car and the ports rig, a spring with linear ``A_s(z)``, ``V_s(z)`` or a characterization table
(its PCHIP cubics, :class:`airspring.model.components.SpringTable`), a network of chambers (the spring,
chamber 0, and rigid volumes) and connections between any two (:mod:`airspring.model.network`: each its own
flow law by code, a check valve's too, parameters and open factor; one chamber law for all chambers, each chamber its own
parameters), the force elements (damper, stops, friction, rubber: each a force law's kernels, its states
``q_e`` after all other states) and the levelling valve (:mod:`airspring.model.levelling_valve`: the sensor's
lags, the fill and exhaust ISO 6358 valves with their C1 openings, the air counters); they are tested against
the Python core to 1e-12 (tests/solvers/test_compiled.py).

``P`` is the packed parameter vector built by :func:`airspring.model.compiled.pack`: a header of
:data:`HEADER` slots, then the blocks of the rig, the geometry, the chambers, the connections, the force
elements and the scalars; then, where present, the spring's table (header slot 18: its offset, 0 for linear
laws) and the levelling valve (slot 19: its offset, 0 without one; :mod:`airspring.model.levelling_kernel`).
Header: 0 rig code, 1 chambers and boundary nodes, 2 thermal,
3 connections, 4 force elements, 5 an element uses ``dz/dt``, 6 states per chamber, 7 most states of a
connection, 8-14 offsets (rig, geometry, chambers, connections, further springs, force elements, scalars), 15
n, 16 chamber-law code, 17 further springs (a network's springs after the first, on the stiffness rig: per
spring ``[z0, A0, lambda, V0, kappa, pattern, chamber]``). The chambers' block: per chamber ``[air mass's
state, parameters' offset, their number, fixed volume (-1 - k: spring k's V(z))]``, then per boundary node
(:mod:`airspring.model.nodes`) ``[its air counter's state, parameters' offset, 2, 0]`` (parameters: its
absolute pressure and temperature; the counter's rate is the air it gives), then the parameters; the
connections': per connection ``[from, to, flow-law code, first state, number of states, parameters' offset,
their number, open factor, uses temperature]``, then the parameters. The force elements' block (header slot 4:
their number, slot 5: 1 if one uses ``dz/dt``) is ``[max states of an element, then per element: code, first
state, number of states, offset of its parameters (from the block's start), their number, the spring it acts
on (0 the first; k the network's further spring k: at its height z_k and rate dz_k/dt); then the parameters]``.
Rig codes: 0 mass, 1 stiffness, 2 quarter car, 3 ports (:class:`airspring.model.rigs.PortsRig`: per spring k
the states ``d_k, w_k`` at ``2k, 2k + 1``, ``z_k = z0_k + d_k``, ``dw_k/dt = F_k`` the spring's unit force; its
block ``[z0]``, the further springs' z0 in their block).
"""

import math

import numpy as np
from numba import njit

_jit = njit(cache=True, error_model="numpy")


from airspring.model.jit_cache import drop_stale_cache  # noqa: E402

drop_stale_cache(here=__file__)

from airspring.model.stack_arrays import izeros as _izeros, zeros as _zeros, zeros2 as _zeros2  # noqa: E402

from airspring.model.levelling_kernel import levelling_valve as _levelling  # noqa: E402

# --- kernels ---
from airspring.physics.kernels import builtin_chamber_pressure as chamber_pressure  # noqa: E402,F401
from airspring.physics.kernels import builtin_chamber_temperature as chamber_temperature  # noqa: E402,F401
from airspring.physics.kernels import builtin_chamber_state_rates as chamber_state_rates  # noqa: E402,F401
from airspring.physics.kernels import builtin_flow_mass_flow as flow_mass_flow  # noqa: E402,F401
from airspring.physics.kernels import builtin_flow_state_rates as flow_state_rates  # noqa: E402,F401
from airspring.physics.force_kernels import builtin_force as force_force  # noqa: E402,F401
from airspring.physics.force_kernels import builtin_force_state_rates as force_state_rates  # noqa: E402,F401
# --- end kernels ---

#: Slots of the header of P.
HEADER = 20


@_jit
def height(u, e, P):
    """Spring height z [m] of states u at input e."""
    if P[0] == 0.0:
        return P[int(P[8])] + u[0] - e
    if P[0] == 2.0:
        return P[int(P[8])] + u[0] - u[2]
    if P[0] == 3.0:
        return P[int(P[8])] + u[0]
    return P[int(P[8])] + e


@_jit
def _ppoly(z, P, o, which):
    """``(f, df/dz)`` of a spring table's PCHIP piecewise cubic (scipy ``PPoly``, extrapolated by
    its end pieces) at height z: block ``[m, x_0..x_m, c_A (m x 4), c_V (m x 4)]`` at ``o``,
    ``which`` 0 the area, 1 the volume; the sums of scipy's ``evaluate_poly1``."""
    m = int(P[o])
    ob = o + 1
    lo, hi = 0, m  # the last break <= z, within the m pieces
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if P[ob + mid] <= z:
            lo = mid
        else:
            hi = mid
    oc = ob + m + 1 + which * 4 * m + 4 * lo
    s = z - P[ob + lo]
    f, df, zk, zd = 0.0, 0.0, 1.0, 1.0
    for kp in range(4):
        f += P[oc + 3 - kp] * zk
        if kp >= 1:
            df += P[oc + 3 - kp] * zd * kp
            if kp < 3:
                zd *= s
        if kp < 3:
            zk *= s
    return f, df


@_jit
def evaluate(u, e, ed, P, rates, J, want):
    """Rates (n,) into ``rates`` and, with ``want``, d(rates)/d(u, e, edot) (n, n + 2) into ``J``
    at states u, input e [m] and its rate ed [m/s]."""
    n = u.size
    N = n + 2
    mass_rig = P[0] == 0.0
    quarter = P[0] == 2.0
    ports = P[0] == 3.0  # PortsRig: per spring k, states d_k, w_k; dw_k/dt = F_k
    nch = int(P[1])
    thermal = P[2] > 0.0
    ncon = int(P[3])
    nqc = int(P[6])
    mqf = int(P[7])
    orig, ogeo, och, ocon, oel, omisc = int(P[8]), int(P[9]), int(P[10]), int(P[11]), int(P[13]), int(P[14])
    p_atm, blend, cp = P[omisc], P[omisc + 1], P[omisc + 3]
    ccode = int(P[16])
    for i in range(n):
        rates[i] = 0.0
    if want:
        for i in range(n):
            for j in range(N):
                J[i, j] = 0.0
    gz = _zeros(N)
    if mass_rig:
        z = P[orig] + u[0] - e
        gz[0] = 1.0
        gz[n] = -1.0
    elif quarter:  # QuarterCarRig: z = z0 + x - x_w
        z = P[orig] + u[0] - u[2]
        gz[0] = 1.0
        gz[2] = -1.0
    elif ports:  # PortsRig: z = z0 + d_0
        z = P[orig] + u[0]
        gz[0] = 1.0
    else:
        z = P[orig] + e
        gz[n] = 1.0
    otab, olv = int(P[18]), int(P[19])
    if otab == 0:
        dz = z - P[ogeo]
        A = P[ogeo + 1] + P[ogeo + 2] * dz
        dA = P[ogeo + 2]
        Vs = P[ogeo + 3] + P[ogeo + 4] * dz
        dVs = P[ogeo + 4]
    else:  # the characterization table (components.SpringTable)
        A, dA = _ppoly(z, P, otab, 0)
        Vs, dVs = _ppoly(z, P, otab, 1)
    # further springs (block at P[12], P[17] of them, 7 slots each: z0, A0, lambda, V0, kappa,
    # pattern, chamber): z_k = z0_k + pattern (z - z0) (the ports rig: z0_k + d_k), linear laws;
    # spring k's height zx[k] and its gradient gzx[k] (spring 0: z, gz)
    nsx, osx = int(P[17]), int(P[12])
    Ax = _zeros(nsx + 1)
    dAx = _zeros(nsx + 1)
    Vx = _zeros(nsx + 1)
    dVx = _zeros(nsx + 1)
    zx = _zeros(nsx + 1)
    gzx = _zeros2(nsx + 1, N)
    zx[0] = z
    for j in range(N):
        gzx[0, j] = gz[j]
    for k in range(nsx):
        o = osx + 7 * k
        if ports:
            dzk = u[2 * k + 2]
            gzx[k + 1, 2 * k + 2] = 1.0
        else:
            dzk = P[o + 5] * (z - P[ogeo])
            for j in range(N):
                gzx[k + 1, j] = P[o + 5] * gz[j]
        zx[k + 1] = P[o] + dzk
        Ax[k + 1] = P[o + 1] + P[o + 2] * dzk
        dAx[k + 1] = P[o + 2]
        Vx[k + 1] = P[o + 3] + P[o + 4] * dzk
        dVx[k + 1] = P[o + 4]  # dV_k/dz_k
    # chambers (block at och, 4 slots each: air mass's state, parameters' offset and number, fixed
    # volume or -1 - k for spring k's V(z)): pressures (and temperatures) with their gradients
    Pc = _zeros(nch)
    Tc = _zeros(nch)
    Vc = _zeros(nch)
    gP = _zeros2(nch, N)
    gT = _zeros2(nch, N)
    gV = _zeros2(nch, N)
    im = _izeros(nch)
    cout = _zeros(3 + nqc)
    for i in range(nch):
        ob = och + 4 * i
        cpar = P[int(P[ob + 1]):int(P[ob + 1]) + int(P[ob + 2])]
        imi = int(P[ob])
        im[i] = imi
        if P[ob + 3] == 0.0:  # a boundary node (model/nodes.py): parameters [P, T], no gradient
            Pc[i], Tc[i] = cpar[0], cpar[1]
            continue
        q = u[imi + 1:imi + 1 + nqc]
        spring = P[ob + 3] < 0.0
        ksp = int(-P[ob + 3]) - 1 if spring else 0
        V = (Vs if ksp == 0 else Vx[ksp]) if spring else P[ob + 3]
        Vc[i] = V
        if spring:
            dV = dVs if ksp == 0 else dVx[ksp]
            for j in range(N):
                gV[i, j] = dV * gzx[ksp, j]
        chamber_pressure(ccode, u[imi], V, q, cpar, cout)
        Pc[i] = cout[0]
        if want:
            for j in range(N):
                gP[i, j] = cout[2] * gV[i, j]
            gP[i, imi] += cout[1]
            for c in range(nqc):
                gP[i, imi + 1 + c] += cout[3 + c]
        if thermal:
            chamber_temperature(ccode, u[imi], V, q, cpar, cout)
            Tc[i] = cout[0]
            if want:
                for j in range(N):
                    gT[i, j] = cout[2] * gV[i, j]
                gT[i, imi] += cout[1]
                for c in range(nqc):
                    gT[i, imi + 1 + c] += cout[3 + c]
    # the connections (block at ocon, 9 slots each: from, to, flow code, first state, number of
    # states, parameters' offset and number, open factor, uses temperature): mass flows, their
    # states, the enthalpy they carry
    power = _zeros(nch)
    gpow = _zeros2(nch, N)
    gdm = _zeros2(nch, N)
    gw = _zeros(N)
    gTc = _zeros(N)
    gm = _zeros(N)
    fout = _zeros(4 + mqf)
    fsr = _zeros2(max(mqf, 1), 4 + mqf)
    for k in range(ncon):
        ob = ocon + 9 * k
        a, b, fcode, ks, nqf = int(P[ob]), int(P[ob + 1]), int(P[ob + 2]), int(P[ob + 3]), int(P[ob + 4])
        fpar = P[int(P[ob + 5]):int(P[ob + 5]) + int(P[ob + 6])]
        opn = P[ob + 7]
        hot = P[ob + 8] > 0.0
        q = u[ks:ks + nqf]
        w, dw, Tcon = 0.0, 0.0, math.nan
        if thermal:
            th = math.tanh((Pc[a] - Pc[b]) / blend)
            w, dw = 0.5 * (1.0 + th), 0.5 * (1.0 - th * th) / blend
            Tcon = w * Tc[a] + (1.0 - w) * Tc[b]
            if want:
                for j in range(N):
                    gw[j] = dw * gP[a, j] - dw * gP[b, j]
                    gTc[j] = w * gT[a, j] + (1.0 - w) * gT[b, j] + (Tc[a] - Tc[b]) * gw[j]
        Targ = Tcon if hot else math.nan
        flow_mass_flow(fcode, Pc[a], Pc[b], q, Targ, fpar, fout)
        mdot = opn * fout[0]
        rates[im[a]] -= mdot
        rates[im[b]] += mdot
        if nqf > 0:
            flow_state_rates(fcode, Pc[a], Pc[b], q, Targ, fpar, fsr)
            for c in range(nqf):
                rates[ks + c] = fsr[c, 0]
                if want:
                    for j in range(N):
                        J[ks + c, j] = fsr[c, 1] * gP[a, j] + fsr[c, 2] * gP[b, j]
                        if hot:
                            J[ks + c, j] += fsr[c, 3] * gTc[j]
                    for cc in range(nqf):
                        J[ks + c, ks + cc] += fsr[c, 4 + cc]
        if want:
            for j in range(N):
                gm[j] = opn * fout[1] * gP[a, j] + opn * fout[2] * gP[b, j]
                if hot:
                    gm[j] += opn * fout[3] * gTc[j]
            for c in range(nqf):
                gm[ks + c] += opn * fout[4 + c]
            for j in range(N):
                gdm[a, j] -= gm[j]
                gdm[b, j] += gm[j]
        if thermal:  # m T ds/dt: chamber a gets mdot (h_a - h_c), chamber b mdot (h_c - h_b)
            dT = Tc[a] - Tc[b]
            power[a] += cp * mdot * (1.0 - w) * dT
            power[b] += cp * mdot * w * dT
            if want:
                for j in range(N):
                    gdT = gT[a, j] - gT[b, j]
                    gpow[a, j] += cp * (1.0 - w) * dT * gm[j] + cp * mdot * (1.0 - w) * gdT - cp * mdot * dT * gw[j]
                    gpow[b, j] += cp * w * dT * gm[j] + cp * mdot * w * gdT + cp * mdot * dT * gw[j]
    for i in range(nch):  # a boundary node's counter: the air it has given (minus its inflow)
        if P[och + 4 * i + 3] == 0.0:
            rates[im[i]] = -rates[im[i]]
            for j in range(N):
                gdm[i, j] = -gdm[i, j]
    if olv > 0:  # the levelling valve (model/levelling_kernel.py; model/levelling_valve.py: LevellingValve.add)
        _levelling(u, zx, gzx, Pc, gP, im, P, olv, rates, J, gdm, want)
    if want:
        for i in range(nch):
            for j in range(N):
                J[im[i], j] = gdm[i, j]
    # the chambers' own states (with temperature: driven by the enthalpy flows)
    if nqc > 0:
        cso = _zeros2(nqc, 4 + nqc)
        for i in range(nch):
            ob = och + 4 * i
            if P[ob + 3] == 0.0:  # a boundary node has no states of its own
                continue
            cpar = P[int(P[ob + 1]):int(P[ob + 1]) + int(P[ob + 2])]
            imi = im[i]
            q = u[imi + 1:imi + 1 + nqc]
            E = power[i] if thermal else 0.0
            chamber_state_rates(ccode, u[imi], Vc[i], q, E, cpar, cso)
            for c in range(nqc):
                rates[imi + 1 + c] = cso[c, 0]
                if want:
                    for j in range(N):
                        J[imi + 1 + c, j] = cso[c, 2] * gV[i, j]
                        if thermal:
                            J[imi + 1 + c, j] += cso[c, 3] * gpow[i, j]
                    J[imi + 1 + c, imi] += cso[c, 1]
                    for cc in range(nqc):
                        J[imi + 1 + c, imi + 1 + cc] += cso[c, 4 + cc]
    # the springs' unit forces F_k (air and the force elements attached to spring k) and the rig's
    # generalized force F = sum_k pattern_k F_k (the ports rig: each F_k to its own state)
    S = nsx + 1
    wk = _zeros(S)  # each spring's weight in F: its pattern (the ports rig: F is spring 0's)
    wk[0] = 1.0
    Fk = _zeros(S)
    gFk = _zeros2(S, N)
    Ps = Pc[0]
    F = (Ps - p_atm) * A
    Fk[0] = F
    gF = _zeros(N)
    if want:
        for j in range(N):
            gF[j] = A * gP[0, j] + (Ps - p_atm) * dA * gz[j]
            gFk[0, j] = gF[j]
    for k in range(nsx):  # the generalized force: F += pattern_k (P_k - p_atm) A_k
        o = osx + 7 * k
        pk, c = P[o + 5], int(P[o + 6])
        wk[k + 1] = 0.0 if ports else pk
        Fa = (Pc[c] - p_atm) * Ax[k + 1]
        Fk[k + 1] = Fa
        F += wk[k + 1] * Fa
        if want:
            for j in range(N):
                gFk[k + 1, j] = Ax[k + 1] * gP[c, j] + (Pc[c] - p_atm) * dAx[k + 1] * gzx[k + 1, j]
                gF[j] += wk[k + 1] * gFk[k + 1, j]
    ne = int(P[4])  # the force elements (physics/force_kernels.py): F_k += F_e(z_k, dz_k/dt, q_e)
    if ne > 0:
        zdx = _zeros(S)
        gzdx = _zeros2(S, N)
        if P[5] > 0.0:  # an element uses dz/dt (the rig's height_rate)
            if mass_rig:
                zdx[0] = u[1] - ed
                gzdx[0, 1] = 1.0
                gzdx[0, n + 1] = -1.0
            elif quarter:
                zdx[0] = u[1] - u[3]
                gzdx[0, 1] = 1.0
                gzdx[0, 3] = -1.0
            elif ports:
                zdx[0] = u[1]
                gzdx[0, 1] = 1.0
            else:
                zdx[0] = ed
                gzdx[0, n + 1] = 1.0
            for k in range(nsx):
                if ports:
                    zdx[k + 1] = u[2 * k + 3]
                    gzdx[k + 1, 2 * k + 3] = 1.0
                else:
                    pk = P[osx + 7 * k + 5]
                    zdx[k + 1] = pk * zdx[0]
                    for j in range(N):
                        gzdx[k + 1, j] = pk * gzdx[0, j]
        mq = int(P[oel])
        fo = _zeros(3 + mq)
        fr = _zeros2(max(mq, 1), 3 + mq)
        for k in range(ne):
            ob = oel + 1 + 6 * k
            code, s0, nq, op = int(P[ob]), int(P[ob + 1]), int(P[ob + 2]), oel + int(P[ob + 3])
            par = P[op:op + int(P[ob + 4])]
            sp = int(P[ob + 5])  # the spring it acts on
            q = u[s0:s0 + nq]
            zs, zds = zx[sp], zdx[sp]
            force_force(code, zs, zds, q, par, fo)
            Fk[sp] += fo[0]
            F += wk[sp] * fo[0]
            if want:
                for j in range(N):
                    ge = fo[1] * gzx[sp, j] + fo[2] * gzdx[sp, j]
                    gFk[sp, j] += ge
                    gF[j] += wk[sp] * ge
                for c in range(nq):
                    gFk[sp, s0 + c] += fo[3 + c]
                    gF[s0 + c] += wk[sp] * fo[3 + c]
            if nq > 0:
                force_state_rates(code, zs, zds, q, par, fr)
                for c in range(nq):
                    rates[s0 + c] = fr[c, 0]
                    if want:
                        for j in range(N):
                            J[s0 + c, j] = fr[c, 1] * gzx[sp, j] + fr[c, 2] * gzdx[sp, j]
                        for cc in range(nq):
                            J[s0 + c, s0 + cc] += fr[c, 3 + cc]
    if ports:  # dd_k/dt = w_k, dw_k/dt = F_k
        for k in range(S):
            rates[2 * k] = u[2 * k + 1]
            rates[2 * k + 1] = Fk[k]
            if want:
                J[2 * k, 2 * k + 1] = 1.0
                for j in range(N):
                    J[2 * k + 1, j] = gFk[k, j]
    if mass_rig or quarter:
        M = P[orig + 1]
        rates[0] = u[1]
        rates[1] = F / M - P[orig + 2]
        if want:
            J[0, 1] = 1.0
            for j in range(N):
                J[1, j] = gF[j] / M
    if quarter:  # the wheel on its one-sided tyre: F_t = max(0, F_t0 + k_t (y - x_w) + c_t (dy/dt - v_w))
        mw, kt, ct, Ft0 = P[orig + 3], P[orig + 4], P[orig + 5], P[orig + 6]
        raw = Ft0 + kt * (e - u[2]) + ct * (ed - u[3])
        on = 1.0 if raw > 0.0 else 0.0
        rates[2] = u[3]
        rates[3] = (raw * on - F) / mw - P[orig + 2]
        if want:
            J[2, 3] = 1.0
            for j in range(N):
                J[3, j] = -gF[j] / mw
            J[3, 2] += -on * kt / mw
            J[3, 3] += -on * ct / mw
            J[3, n] += on * kt / mw
            J[3, n + 1] += on * ct / mw
    return F


from airspring.model.excitation_kernels import (  # noqa: E402,F401  (moved: the excitations' kernels)
    INPUT_BUMP, INPUT_CHIRP, INPUT_CONSTANT, INPUT_RAMP, INPUT_RUNUPDOWN, INPUT_SINE, INPUT_SPLINE, INPUT_STEPPED,
    excitation, pack_signal)


@_jit
def evaluate_at(t, u, X, P, rates, J, want):
    """:func:`evaluate` at time t [s] with the input of the packed excitation X (:func:`excitation`)."""
    e, ed = excitation(t, X)
    evaluate(u, e, ed, P, rates, J, want)


@_jit
def height_at(t, u, X, P):
    """:func:`height` at time t [s] with the input of the packed excitation X."""
    e, _ = excitation(t, X)
    return height(u, e, P)
