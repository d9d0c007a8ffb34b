"""Newton-Krylov for harmonic balance: Newton's linear systems solved matrix-free.

Where a law has a sharp feature (the `pipe` law's turbulent friction G|G|, whose curvature jumps at
each flow reversal; the orifice's turn there) the harmonics decay algebraically and 1e-6 needs
hundreds of them (the bus spring of ``examples/bus.toml``: 384; the orifice at 2.5 Hz: 768). Dense
LU of the collocation Jacobian costs (m N)^3 a Newton step; above :data:`DENSE_MAX` unknowns a
problem, :func:`newton_step` solves ``J dY = R`` by GMRES instead (:func:`batched_gmres`, all
problems of a batch iterated together) on matrix-free products ``J v = D v - blocks(df/du) v``: the
Jacobian is block-diagonal in time apart from the spectral derivative D, which is applied by FFT
(:meth:`airspring.solvers.collocation.Collocation.jvp`), so a product costs N log N. The
preconditioner is the block-circulant inverse of the point Jacobians averaged over the period
(:meth:`~airspring.solvers.collocation.Collocation.circulant`: exact for a Jacobian constant in
time, solved harmonic by harmonic); measured on the bus spring, GMRES needs about 15 products a
Newton step, independent of N. Used by :mod:`airspring.solvers.harmonic`.

Why so many harmonics (measured: benchmarks/results.md, section "Issue 18 item 1: every law").
The `pipe` law without inertance: in the turbulent regime ``dp ~ G|G|``, so the flow follows
``G ~ sign(dp) sqrt(|dp|)`` through each reversal (rounded only by the narrow laminar window):
its harmonics decay like h^-1.5 and the first harmonics' change from H/2 to H roughly like H^-1.5
(the bus spring's stiffness rig at 2.9 Hz: 1.8e-5 at 768, 4.6e-7 at 3072 harmonics), so 1e-6
needs 1536 to 6144 harmonics; with inertance the air column's momentum smooths the flow (384
suffice). The quarter car's tyre lifting off the road (the contact force's kink ``max(0, .)``)
needs 1536 to 3072 (10 mm road, 14-25 Hz). The stops are smoothed (C1) by the model.
"""

from __future__ import annotations

import numpy as np

from .collocation import Collocation

__all__ = ["DENSE_MAX", "KRYLOV_FLOATS", "use_krylov", "batched_gmres", "newton_step"]


#: Unknowns per problem above which Newton's linear systems are solved matrix-free (GMRES) rather
#: than by dense LU: dense LU costs (m_red N)^3, GMRES about m_red N log N a product (measured on the bus spring, 60 points: 2 s against 22 s with dense LU up to 192 harmonics).
DENSE_MAX = 300


def use_krylov(p: Collocation, N: int, opts=None) -> bool:
    """Whether the problems of ``p`` at N points are solved by Newton-Krylov (:func:`batched_gmres`);
    ``opts``: the :class:`~airspring.solvers.harmonic.HarmonicOptions` (``linear_solver``)."""
    if opts is not None and opts.linear_solver == "dense":
        return False
    return p.m_red * N > DENSE_MAX


def batched_gmres(matvec, precond, b, *, rtol: float = 1e-10, restart: int = 30, restarts: int = 8):
    """Batched right-preconditioned GMRES(restart) for B systems ``A x = b`` (b: (B, n)).

    ``matvec`` and ``precond`` map (B, n) to (B, n): A and the preconditioner's inverse M^-1;
    GMRES minimizes ``|b - A M^-1 z|`` over the Krylov space of ``A M^-1`` (Arnoldi with modified
    Gram-Schmidt, Givens rotations per system; Saad, *Iterative Methods for Sparse Linear
    Systems*, 2nd ed., alg. 6.9 and sec. 9.3.2) and returns ``x = M^-1 z`` where every system's
    residual is below ``rtol |b|`` or the restarts ran out. The systems are iterated together
    (a product costs one batched FFT), each stops contributing once converged.
    """
    B, n = b.shape
    x = np.zeros_like(b)
    bnorm = np.linalg.norm(b, axis=1)
    target = rtol * bnorm
    r = b.copy()
    for _ in range(restarts):
        beta = np.linalg.norm(r, axis=1)
        todo = np.isfinite(beta) & (beta > target)
        if not todo.any():
            break
        V = np.zeros((restart + 1, B, n))
        Hs = np.zeros((B, restart + 1, restart))
        cs, sn = np.zeros((B, restart)), np.zeros((B, restart))
        g = np.zeros((B, restart + 1))
        g[:, 0] = np.where(todo, beta, 0.0)
        V[0] = np.where(todo[:, None], r / np.where(beta > 0, beta, 1.0)[:, None], 0.0)
        k_used = 0
        for k in range(restart):
            w = matvec(precond(V[k]))
            for j in range(k + 1):
                h = np.einsum("bi,bi->b", w, V[j])
                Hs[:, j, k] = h
                w -= h[:, None] * V[j]
            hn = np.linalg.norm(w, axis=1)
            Hs[:, k + 1, k] = hn
            V[k + 1] = w / np.where(hn > 0, hn, 1.0)[:, None]
            for j in range(k):  # the earlier rotations on the new column
                a, c = Hs[:, j, k].copy(), Hs[:, j + 1, k].copy()
                Hs[:, j, k] = cs[:, j] * a + sn[:, j] * c
                Hs[:, j + 1, k] = -sn[:, j] * a + cs[:, j] * c
            a, c = Hs[:, k, k], Hs[:, k + 1, k]
            d = np.hypot(a, c)
            safe = np.where(d > 0, d, 1.0)
            cs[:, k], sn[:, k] = np.where(d > 0, a / safe, 1.0), np.where(d > 0, c / safe, 0.0)
            Hs[:, k, k], Hs[:, k + 1, k] = d, 0.0
            g[:, k + 1] = -sn[:, k] * g[:, k]
            g[:, k] = cs[:, k] * g[:, k]
            k_used = k + 1
            if np.all(~todo | (np.abs(g[:, k + 1]) <= target) | ~np.isfinite(g[:, k + 1])):
                break
        # the least-squares solution y of the triangular system, per system
        Rt = Hs[:, :k_used, :k_used]
        with np.errstate(all="ignore"):
            diag = np.abs(np.diagonal(Rt, axis1=1, axis2=2))
            ok = todo & np.all(diag > 1e-300, axis=1)
            y = np.zeros((B, k_used))
            if ok.any():
                y[ok] = np.linalg.solve(Rt[ok], g[ok, :k_used][..., None])[..., 0]
        z = np.einsum("kbi,bk->bi", V[:k_used], y)
        x += precond(z)
        r = b - matvec(x)
    return x


#: Floats of the Krylov bases held at once (:func:`newton_step`): 8e6, 64 MB.
KRYLOV_FLOATS = 8e6


def newton_step(p: Collocation, Jr, R, N):
    """Newton's step ``J^-1 R`` by GMRES (:func:`batched_gmres`), matrix-free (:meth:`Collocation.jvp`),
    preconditioned by the block-circulant inverse of the Jacobian averaged over the period (the
    static state's where that is singular). The problems go in chunks that keep the Krylov
    basis (restart + 1 vectors a problem) under about 64 MB."""
    n = R.shape[1]
    chunk = max(1, int(KRYLOV_FLOATS // (31 * n)))
    if R.shape[0] > chunk:
        out = np.empty_like(R)
        for a in range(0, R.shape[0], chunk):
            idx = np.arange(a, min(a + chunk, R.shape[0]))
            out[idx] = newton_step(p.take(idx), Jr[idx], R[idx], N)
        return out
    Minv = p.circulant(N, blocks=Jr.mean(axis=1))
    if Minv is None:
        Minv = p.circulant(N)
    if Minv is None:
        precond = lambda V: V  # noqa: E731
    else:
        precond = lambda V: p.circulant_solve(Minv, V, N)  # noqa: E731
    return batched_gmres(lambda V: p.jvp(Jr, V, N), precond, R)
