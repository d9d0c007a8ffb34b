"""The nonlinear vehicle's right-hand side and Jacobian in one compiled call (numba): the equations of
:class:`airspring.model.vehicle_nonlinear.VehicleNonlinear` (its module docstring has them), each corner
group through the built-in assembly's kernel (:func:`airspring.model.assembly.evaluate`), the roads
through the packed excitations (:func:`airspring.model.excitation_kernels.excitation`: the spline roads of
:class:`~airspring.signals.road.RoadExcitation`, each with its offset along its track).
The Python composite stays the reference (tests/model/test_vehicle_nonlinear.py holds them to 1e-12,
linked groups and roads included);
this is the marching engine's form of it (:class:`VehicleKernel`), for groups on the built-in assembly.

Layouts (built by :class:`VehicleKernel`): the integer block ``I``: ``[nq, nc, N, groups, then per
group n, S, first composite state, P offset, P length, ports offset, then per corner its road's offset
and length in R, then the ports (corner of each spring)]``; the float block ``F``: ``[T (nc x nq), M_b
(nq), weight (nq), m_w, k_t, c_t, F_t0 (nc each), g, clip lo, clip hi]``.
"""

import numpy as np
from numba import njit

from airspring.model.jit_cache import drop_stale_cache

drop_stale_cache(("model/assembly.py", "model/excitation_kernels.py", "physics/kernels.py", "physics/force_kernels.py",
                  "model/stack_arrays.py"), here=__file__)

from airspring.model.assembly import evaluate as _group  # noqa: E402
from airspring.model.excitation_kernels import excitation as _road  # noqa: E402

__all__ = ["VehicleKernel", "vehicle_evaluate"]

_GROUP = 6  # integers per group in I


@njit(cache=True, error_model="numpy")
def vehicle_evaluate(t, X, out, J, want, I, F, P, R):
    """dX/dt into ``out`` and with ``want`` dX/dt's Jacobian into ``J`` at time t [s], states X."""
    nq, nc, N, ng = I[0], I[1], I[2], I[3]
    iqd, ixw, ivw = nq, 2 * nq, 2 * nq + nc
    oT = 0
    oMb = oT + nc * nq
    oW = oMb + nq
    omw = oW + nq
    okt, oct, oF0 = omw + nc, omw + 2 * nc, omw + 3 * nc
    og = omw + 4 * nc
    oclip = og + 1
    g = F[og]
    tt = min(max(t, F[oclip]), F[oclip + 1])
    oroad = 4 + _GROUP * ng
    oports = oroad + 2 * nc
    d = np.empty(nc)
    w = np.empty(nc)
    for k in range(nc):
        a = -X[ixw + k]
        b = -X[ivw + k]
        for j in range(nq):
            a += F[oT + k * nq + j] * X[j]
            b += F[oT + k * nq + j] * X[iqd + j]
        d[k] = a
        w[k] = b
    for i in range(N):
        out[i] = 0.0
    if want:
        for i in range(N):
            for j in range(N):
                J[i, j] = 0.0
    dF = np.zeros((nc, N))
    Fk = np.empty(nc)
    for j in range(nq):
        out[j] = X[iqd + j]
        J[j, iqd + j] = 1.0
    for k in range(nc):
        out[ixw + k] = X[ivw + k]
        J[ixw + k, ivw + k] = 1.0
    for gi in range(ng):
        b0 = 4 + _GROUP * gi
        n, S, s0, po, pl, ko = I[b0], I[b0 + 1], I[b0 + 2], I[b0 + 3], I[b0 + 4], I[b0 + 5]
        S2 = 2 * S
        u = np.empty(n)
        r = np.empty(n)
        Jg = np.empty((n, n + 2))
        for s in range(S):
            k = I[oports + ko + s]
            u[2 * s] = d[k]
            u[2 * s + 1] = w[k]
        for i in range(n - S2):
            u[S2 + i] = X[s0 + i]
        _group(u, 0.0, 0.0, P[po:po + pl], r, Jg, want)
        for s in range(S):
            Fk[I[oports + ko + s]] = r[2 * s + 1]
        for i in range(n - S2):
            out[s0 + i] = r[S2 + i]
        if not want:
            continue
        for row in range(n):
            if row < S2 and row % 2 == 0:
                continue  # dd/dt = w: the composite's own kinematics
            dest = np.zeros(N)
            for s in range(S):
                k = I[oports + ko + s]
                cd, cw = Jg[row, 2 * s], Jg[row, 2 * s + 1]
                for j in range(nq):
                    dest[j] += cd * F[oT + k * nq + j]
                    dest[iqd + j] += cw * F[oT + k * nq + j]
                dest[ixw + k] -= cd
                dest[ivw + k] -= cw
            for i in range(n - S2):
                dest[s0 + i] += Jg[row, S2 + i]
            if row < S2:
                k = I[oports + ko + row // 2]
                for j in range(N):
                    dF[k, j] = dest[j]
            else:
                for j in range(N):
                    J[s0 + row - S2, j] = dest[j]
    for j in range(nq):
        acc = -F[oW + j]
        for k in range(nc):
            acc += F[oT + k * nq + j] * Fk[k]
        out[iqd + j] = acc / F[oMb + j]
        if want:
            for c in range(N):
                v = 0.0
                for k in range(nc):
                    v += F[oT + k * nq + j] * dF[k, c]
                J[iqd + j, c] = v / F[oMb + j]
    for k in range(nc):
        ro, rl = I[oroad + 2 * k], I[oroad + 2 * k + 1]
        y, yd = _road(tt, R[ro:ro + rl])
        mw, kt, ct = F[omw + k], F[okt + k], F[oct + k]
        raw = F[oF0 + k] + kt * (y - X[ixw + k]) + ct * (yd - X[ivw + k])
        on = 1.0 if raw > 0.0 else 0.0
        out[ivw + k] = (raw * on - Fk[k]) / mw - g
        if want:
            for c in range(N):
                J[ivw + k, c] = -dF[k, c] / mw
            J[ivw + k, ixw + k] -= on * kt / mw
            J[ivw + k, ivw + k] -= on * ct / mw


class VehicleKernel:
    """``vn`` (:class:`VehicleNonlinear`) with its ``roads`` (one excitation per corner, in its corner
    order) as one compiled call, or :attr:`why` it cannot be (a group off the compiled path or on a
    plug-in law's assembly, a road without a compiled form)."""

    def __init__(self, vn, roads) -> None:
        from ..solvers.compiled_march import pack_input
        from . import assembly

        self.why = None
        if any(g.kernel is None or g.kernel.module is not assembly for g in vn.groups):
            self.why = "a corner group is not on the built-in compiled assembly"
            return
        packed = [pack_input(r, True) for r in roads]
        if any(x is None for x in packed):
            self.why = "a road without a compiled form"
            return
        I = [vn.nq, vn.nc, vn.N, len(vn.groups)]
        Ps, ports, po = [], [], 0
        for g, sl in zip(vn.groups, vn.slices):
            I += [g.model.n, g.springs, sl.start, po, g.kernel.P.size, len(ports)]
            Ps.append(g.kernel.P)
            ports += list(g.corners)
            po += g.kernel.P.size
        ro = 0
        for x in packed:
            x[1], x[2] = -np.inf, np.inf
            I += [ro, x.size]
            ro += x.size
        I += ports
        self.I = np.array(I, np.int64)
        self.P = np.concatenate(Ps)
        self.R = np.concatenate(packed)
        self.F = np.concatenate([vn.T.ravel(), vn.Mb, vn.weight, vn.mw, vn.kt, vn.ct, vn.Ft0, [vn.g],
                                 [-np.inf, np.inf]]).astype(float)
        self.N = vn.N
        self._J = np.zeros((vn.N, vn.N))

    def clip(self, lo: float, hi: float) -> None:
        """Evaluate the roads inside ``[lo, hi]`` [s] (the march's segment)."""
        self.F[-2], self.F[-1] = lo, hi

    def rhs(self, t, X, out) -> None:
        vehicle_evaluate(float(t), X, out, self._J, False, self.I, self.F, self.P, self.R)

    def jac(self, t, X, J) -> None:
        out = np.empty(self.N)
        vehicle_evaluate(float(t), X, out, J, True, self.I, self.F, self.P, self.R)
