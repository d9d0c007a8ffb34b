"""Harmonic balance: the periodic steady state of the nonlinear model, batched over designs and
frequencies.

Why harmonic balance. The nonlinear analyses need the periodic steady state under a sine at many
frequencies for many designs. Time marching waits for transients to decay (tens to hundreds of
periods near the resonance of the mass rig) and pays Python overhead at every step; shooting still
integrates several periods per frequency. The model's nonlinearity is smooth and weak (the stroke
is small against V_s/kappa), so the periodic solution is a rapidly converging Fourier series and a
spectral (trigonometric) collocation of it with a few dozen points is exact to rounding. Every
(design, frequency) pair is an independent small Newton problem; all of them are solved together
with batched NumPy linear algebra. Measured on the paper's cases (benchmarks/): see
benchmarks/results.md.

Formulation (the states of :mod:`airspring.nonlinear`, MODEL_NOTES 5). The total air mass
``m_s + m_r = m_t`` is conserved and fixed by the static state, ``m_t = P0 (V_s(z0) + V_r)/(R T)``,
so one pressure state remains: the reservoir pressure ``u = P_r``, whose air mass is
``m_r(u) = rho0 V_r (u/P0)^(1/n)`` (:func:`airspring.gas.chamber_pressure` inverted); the spring
holds ``m_s = m_t - m_r`` at ``P_s = P0 (m_s / (rho0 V_s(z)))^n`` and

    du/dt = (dP_r/dm_r) mdot = n (u / m_r) c (P_s^2 - u^2),   c = gamma C_r / (2 R T)   (eq. 13)

and, on the mass rig, ``M x'' = (P_s - p_atm) A_s(z) - M g``, ``z = z0 + x - y(t)``. On the
stiffness rig ``z = z0 + e(t)`` is given. With N = 2H + 1 collocation points over one period,
``d/dt = w D`` (D the spectral differentiation matrix), the residuals ``w D u - f = 0`` and
``M w^2 D^2 x - (F - M g) = 0`` are solved by Newton from the linear model's periodic solution.

Hard cases. Where Newton from the linear solution fails (a sharp resonance at a large amplitude),
the amplitude is raised in steps, each solution starting the next; where that stops at a fold of
the response (the branch turns back in amplitude: a jump phenomenon, typically with the stroke
exceeded), the branch is followed by pseudo-arclength continuation to the full amplitude, which
lands on the upper branch a time-marching run from rest also reaches.

Verification. A solution is accepted only if Newton converged (scaled step < ``newton_tol``) and
the retained harmonics have decayed: the largest of the top two harmonics of the output (force or
x) is below ``tail_tol`` times its first harmonic, so truncation is negligible. Otherwise the
number of harmonics is doubled up to ``max_harmonics``; cases that still fail are reported as not
converged (the caller falls back to time marching or raises), never returned as results.

A closed spring is ``P_s = P0 (V_s(z0)/V_s(z))^n``. Springs with a measured table are not handled
here (the caller uses time marching).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import InputError
from ..model.linear import LinearModel
from ..model.suspension import Suspension

__all__ = ["HarmonicOptions", "HarmonicSolution", "harmonic_balance", "supports",
           "spectral_differentiation", "trig_interpolate"]


@dataclass(frozen=True)
class HarmonicOptions:
    """Options of the harmonic-balance engine.

    Parameters
    ----------
    harmonics : int
        Harmonics H retained at first (N = 2H + 1 collocation points).
    max_harmonics : int
        Largest H tried when the harmonics have not decayed.
    newton_tol : float
        Largest scaled Newton step accepted as converged [-].
    tail_tol : float
        Largest ratio of the top two retained harmonics to the first harmonic of the output [-].
    max_iter : int
        Newton iterations per attempt.
    continuation_steps : int
        Amplitude steps of the continuation tried when Newton from the linear solution fails.
    """

    harmonics: int = 12
    max_harmonics: int = 96
    newton_tol: float = 1e-11
    tail_tol: float = 1e-9
    max_iter: int = 40
    continuation_steps: int = 6

    def __post_init__(self) -> None:
        if not 2 <= self.harmonics <= self.max_harmonics:
            raise InputError(f"harmonics = {self.harmonics}, max_harmonics = {self.max_harmonics}: "
                             "need 2 <= harmonics <= max_harmonics")
        for name in ("newton_tol", "tail_tol"):
            v = getattr(self, name)
            if not 0 < v < 1:
                raise InputError(f"{name} = {v!r}: must be in (0, 1)")


@lru_cache(maxsize=32)
def spectral_differentiation(N: int) -> np.ndarray:
    """Spectral differentiation matrix d/dtheta on N (odd) equispaced points of [0, 2 pi).

    ``D[j, k] = 0.5 (-1)^(j-k) / sin((j - k) pi / N)``, zero on the diagonal (Trefethen,
    Spectral Methods in MATLAB, ch. 3); exact for trigonometric polynomials of degree < N/2.
    """
    if N % 2 == 0:
        raise ValueError("N must be odd")
    j = np.arange(N)
    d = j[:, None] - j[None, :]
    with np.errstate(divide="ignore"):
        D = 0.5 * (-1.0) ** d / np.sin(d * np.pi / N)
    D[d == 0] = 0.0
    D.setflags(write=False)
    return D


def trig_interpolate(values: np.ndarray, M: int) -> np.ndarray:
    """Resample periodic samples (last axis, N odd, endpoint excluded) to M points, exactly for a
    trigonometric polynomial of degree < N/2 (zero-padded FFT)."""
    N = values.shape[-1]
    c = np.fft.rfft(values, axis=-1)
    out = np.fft.irfft(c, n=M, axis=-1) * (M / N)
    return out


def supports(suspension: Suspension, rig: str) -> bool:
    """Whether this engine handles the suspension: linear spring laws (not a measured table)."""
    return suspension.spring.table is None


@dataclass
class HarmonicSolution:
    """Periodic solutions of a batch of (design, frequency) problems.

    Arrays have shape (B,) or (B, N) where B = number of problems and N = samples per period
    (the collocation points of the final attempt, resampled to ``samples`` when asked).

    Attributes
    ----------
    converged : ndarray of bool, (B,)
    harmonics : ndarray of int, (B,)
        H used for each problem.
    tail : ndarray, (B,)
        Ratio of the top retained harmonics to the first (output).
    iterations : ndarray of int, (B,)
    z, force : ndarray, (B, n_samples)
        Height [m] and spring force [N] over one period, t = k T / n_samples.
    x : ndarray or None, (B, n_samples)
        Mass displacement [m] (mass rig).
    ps, pr : ndarray, (B, n_samples)
        Absolute pressures [Pa].
    excitation : ndarray, (B, n_samples)
        The excitation over the period [m].
    arclength : ndarray of bool, (B,)
        Solved by following a fold (pseudo-arclength): the branch reached may differ from the one
        a run from rest settles on, so callers verify it by time marching.
    """

    converged: np.ndarray
    harmonics: np.ndarray
    tail: np.ndarray
    iterations: np.ndarray
    z: np.ndarray
    force: np.ndarray
    x: np.ndarray | None
    ps: np.ndarray
    pr: np.ndarray
    excitation: np.ndarray
    arclength: np.ndarray | None = None


class _Batch:
    """Per-problem parameters as arrays of shape (B, 1)."""

    def __init__(self, variants, rig):
        cols = {k: [] for k in ("z0", "A0", "lam", "V0", "kap", "Vr", "c", "mt", "rho0", "patm", "M", "g",
                                 "P0", "n", "closed", "Kref")}
        for s in variants:
            sp, gas = s.spring, s.gas
            Vr = 0.0 if s.is_closed else s.reservoir.volume
            P0 = s.static_pressure
            cols["z0"].append(sp.height)
            cols["A0"].append(sp.area)
            cols["lam"].append(sp.area_slope)
            cols["V0"].append(sp.volume)
            cols["kap"].append(sp.volume_slope)
            cols["Vr"].append(Vr)
            cols["c"].append(0.0 if s.is_closed else gas.gamma * s.restriction / (2.0 * gas.RT))
            cols["mt"].append(P0 * (sp.volume + Vr) / gas.RT)
            cols["rho0"].append(P0 / gas.RT)
            cols["patm"].append(gas.atmospheric_pressure)
            cols["M"].append(s.mass if (rig == "mass") else np.nan)
            cols["g"].append(s.load.gravity)
            cols["P0"].append(P0)
            cols["n"].append(gas.polytropic_index)
            cols["closed"].append(s.is_closed)
            lm_terms = gas.polytropic_index * P0 * sp.area * sp.volume_slope / sp.volume - s.load.pressure * sp.area_slope
            cols["Kref"].append(abs(lm_terms))
        for k, v in cols.items():
            setattr(self, k, np.asarray(v, float if k != "closed" else bool)[:, None])

    def take(self, idx):
        new = object.__new__(_Batch)
        for k, v in self.__dict__.items():
            setattr(new, k, v[idx])
        return new


def _laws(p, z):
    dz = z - p.z0
    return p.A0 + p.lam * dz, p.V0 + p.kap * dz


def _spring_pressure(p, V, u):
    """P_s, dP_s/dz and dP_s/du, and the reservoir's air mass m_r(u) (1 for a closed spring)."""
    closed = p.closed
    Vr = np.where(closed, 1.0, p.Vr)
    mr = p.rho0 * Vr * np.abs(u / p.P0) ** (1.0 / p.n)
    ms = np.where(closed, p.rho0 * p.V0, p.mt - mr)
    Ps = p.P0 * (np.abs(ms) / (p.rho0 * V)) ** p.n
    dPs_dz = -p.n * Ps * p.kap / V
    dPs_du = np.where(closed, 0.0, -Ps * mr / (ms * u))  # dP_s/dm_s * (-dm_r/du)
    return Ps, dPs_dz, dPs_du, mr


def _residual(p: _Batch, w, e, rig, D, D2, Y, *, jacobian: bool):
    """Scaled collocation residuals R(Y) (and Jacobians) for B problems.

    Y holds the unknowns per problem: ``u_hat = P_r / P0`` at the N points (stiffness rig), or
    ``[x / L, u_hat]`` (mass rig, L = 1 mm).
    """
    N = D.shape[0]
    L = 1e-3
    has_u = ~p.closed[:, 0]
    if rig == "mass":
        x_hat, u_hat = Y[:, :N], Y[:, N:]
        x = x_hat * L
        z = p.z0 + x - e
    else:
        u_hat = Y
        z = p.z0 + e
    u = u_hat * p.P0
    A, V = _laws(p, z)
    Ps, dPs_dz, dPs_du, mr = _spring_pressure(p, V, u)
    gain = p.n * u / mr * p.c  # dP_r/dm_r * c
    flow = Ps * Ps - u * u
    f = gain * flow
    R_u = np.where(has_u[:, None], w * (u_hat @ D.T) - f / p.P0, 0.0)
    if rig == "stiffness":
        R = R_u
    else:
        F = (Ps - p.patm) * A
        R1 = (p.M * w**2 * (x @ D2.T) - (F - p.M * p.g)) / (p.Kref * L)
        R = np.concatenate([R1, R_u], axis=1)
    # outside the physical domain (a volume, area, pressure or air mass <= 0) there is no root
    # to find: mark the residual, so that the line search never steps there
    unphysical = (np.any(V <= 0, axis=1) | np.any(A <= 0, axis=1) | np.any(u <= 0, axis=1)
                  | np.any(p.mt - mr <= 0, axis=1) & has_u)
    R = np.where(unphysical[:, None], np.nan, R)
    if not jacobian:
        return R
    eye = np.eye(N)
    df_du = p.c * (p.n - 1.0) / mr * flow + gain * (2 * Ps * dPs_du - 2 * u)
    J_uu = np.where(has_u[:, None, None], w[:, :, None] * D[None] - df_du[:, :, None] * eye[None], eye[None])
    if rig == "stiffness":
        return R, J_uu
    dF_dx = dPs_dz * A + (Ps - p.patm) * p.lam
    dF_du = dPs_du * A
    df_dx = gain * 2 * Ps * dPs_dz
    B = Y.shape[0]
    J = np.zeros((B, 2 * N, 2 * N))
    J[:, :N, :N] = (p.M[:, :, None] * (w**2)[:, :, None] * D2[None] - dF_dx[:, :, None] * eye[None]) / p.Kref[:, :, None]
    J[:, :N, N:] = -(dF_du * p.P0 / (p.Kref * L))[:, :, None] * eye[None]
    J[:, N:, :N] = np.where(has_u[:, None, None], -(df_dx * L / p.P0)[:, :, None] * eye[None], 0.0)
    J[:, N:, N:] = J_uu
    return R, J


def _arclength(p1: _Batch, w1, sin_theta, amplitude: float, rig, H, Y0, alpha0: float, opts: HarmonicOptions):
    """Pseudo-arclength continuation in amplitude for one problem, from a solution ``Y0`` at
    ``alpha0`` times the amplitude to the full amplitude, through folds of the response (where
    the amplitude, as a function of the branch, turns back). Returns the unknowns at the first
    point of the branch that reaches the full amplitude, or None."""
    N = 2 * H + 1
    D = spectral_differentiation(N)
    D2 = D @ D

    def R(X):
        return _residual(p1, w1, (X[-1] * amplitude) * sin_theta, rig, D, D2, X[None, :-1], jacobian=False)[0]

    def RJ(X):
        r, J = _residual(p1, w1, (X[-1] * amplitude) * sin_theta, rig, D, D2, X[None, :-1], jacobian=True)
        d = 1e-6
        dr = (R(np.r_[X[:-1], X[-1] + d]) - R(np.r_[X[:-1], X[-1] - d])) / (2 * d)
        return r[0], np.column_stack([J[0], dr])

    def tangent(X, prev):
        r, Ja = RJ(X)
        n = Ja.shape[1]
        # the tangent spans the null space of the n-1 x n Jacobian [dR/dY, dR/dalpha]
        _, _, vt = np.linalg.svd(Ja)
        t = vt[-1]
        if prev is not None and t @ prev < 0:
            t = -t
        elif prev is None and t[-1] < 0:
            t = -t
        return t / np.linalg.norm(t), n

    X = np.r_[Y0, alpha0]
    if not np.all(np.isfinite(R(X))):
        return None
    t_prev = None
    # the arclength runs mostly along Y (tens of components of order one or more): scale the step
    # to the solution's size, so that the amplitude advances by a useful fraction per step
    h_max = 0.25 * max(1.0, float(np.linalg.norm(Y0)))
    h = 0.05 * h_max
    for _ in range(600):
        t, n = tangent(X, t_prev)
        Xp = X + h * t
        Xn = Xp.copy()
        ok = False
        for _ in range(15):
            r, Ja = RJ(Xn)
            if not np.all(np.isfinite(r)):
                break
            G = np.r_[r, t @ (Xn - Xp)]
            JG = np.vstack([Ja, t])
            try:
                dX = np.linalg.solve(JG, G)
            except np.linalg.LinAlgError:
                break
            Xn = Xn - dX
            if np.max(np.abs(dX)) < 1e-10 * (1 + np.max(np.abs(Xn))):
                ok = True
                break
        if not ok:
            h *= 0.5
            if h < 1e-5:
                return None
            continue
        if X[-1] < 1.0 <= Xn[-1]:
            lam = (1.0 - X[-1]) / (Xn[-1] - X[-1])
            return (X + lam * (Xn - X))[:-1]
        X, t_prev = Xn, t
        h = min(h * 1.5, h_max)
    return None


def _solve_batch(p: _Batch, w, e, rig, H, init, opts: HarmonicOptions):
    """Damped Newton on the collocation residuals for B problems with N = 2H + 1 points.

    Each step is backtracked (halved, at most 12 times) until the residual's max norm decreases;
    near a sharp resonance the full Newton step from the linear guess can overshoot badly.
    Converged when the scaled step is below ``newton_tol`` times (1 + the unknowns' magnitude).
    """
    B = e.shape[0]
    N = 2 * H + 1
    D = spectral_differentiation(N)
    D2 = D @ D
    u_hat, x_hat = init
    Y = u_hat.copy() if rig == "stiffness" else np.concatenate([x_hat, u_hat], axis=1)
    iters = np.zeros(B, int)
    done = np.zeros(B, bool)
    bad = np.zeros(B, bool)
    R, J = _residual(p, w, e, rig, D, D2, Y, jacobian=True)
    norm = np.max(np.abs(R), axis=1)
    for it in range(opts.max_iter):
        active = ~(done | bad)
        if not np.any(active):
            break
        ia = np.flatnonzero(active)
        pa = p.take(ia)
        with np.errstate(all="ignore"):
            step = np.linalg.solve(J[ia], R[ia][..., None])[..., 0]
        lam = np.ones(ia.size)
        accepted = np.zeros(ia.size, bool)
        Ytrial = Y[ia].copy()
        for _ in range(13):
            todo = ~accepted
            Yt = Y[ia] - lam[:, None] * step
            with np.errstate(all="ignore"):
                Rt = _residual(pa, w[ia], e[ia], rig, D, D2, Yt, jacobian=False)
            nt = np.max(np.abs(Rt), axis=1)
            ok = todo & np.isfinite(nt) & (nt < norm[ia])
            Ytrial[ok] = Yt[ok]
            accepted |= ok
            if np.all(accepted):
                break
            lam = np.where(accepted, lam, 0.5 * lam)
        # where no decrease was found take the full step (a local minimum of |R| is no root)
        Ytrial[~accepted] = (Y[ia] - step)[~accepted]
        scale = 1.0 + np.max(np.abs(Y[ia]), axis=1)
        err = np.max(np.abs(Ytrial - Y[ia]), axis=1) / scale
        Y[ia] = Ytrial
        iters[ia] = it + 1
        with np.errstate(all="ignore"):
            Rn, Jn = _residual(pa, w[ia], e[ia], rig, D, D2, Y[ia], jacobian=True)
        R[ia], J[ia] = Rn, Jn
        norm[ia] = np.max(np.abs(Rn), axis=1)
        bad[ia] = ~np.isfinite(err) | ~np.isfinite(norm[ia])
        done[ia] = (err < opts.newton_tol) & ~bad[ia]
    # outputs on the collocation grid
    if rig == "mass":
        x_hat, u_hat = Y[:, :N], Y[:, N:]
        x = x_hat * 1e-3
        z = p.z0 + x - e
    else:
        u_hat, x_hat, x = Y, None, None
        z = p.z0 + e
    u = u_hat * p.P0
    A, V = _laws(p, z)
    with np.errstate(all="ignore"):
        Ps, _, _, _ = _spring_pressure(p, V, u)
    F = (Ps - p.patm) * A
    out = F if rig == "stiffness" else x
    with np.errstate(all="ignore"):
        c = np.abs(np.fft.rfft(np.nan_to_num(out), axis=1))
        tail = np.max(c[:, -2:], axis=1) / np.maximum(c[:, 1], 1e-300)
    finite = np.all(np.isfinite(out), axis=1) & np.all(np.isfinite(Ps), axis=1)
    physical = np.all(V > 0, axis=1) & np.all(A > 0, axis=1) & np.all(Ps > 0, axis=1) & np.all(u > 0, axis=1)
    newton_ok = done & finite & physical
    ok = newton_ok & (tail < opts.tail_tol)
    has_u = ~p.closed[:, 0]
    pr = np.where(has_u[:, None], u, np.nan)
    return ok, tail, iters, z, F, x, Ps, pr, (u_hat, x_hat), newton_ok


def _initial(p, variants, lms, w, e_phase_t, amplitude, rig, N):
    """Linear periodic solution at the collocation points: (u_hat, x_hat)."""
    B = len(variants)
    theta = 2 * np.pi * np.arange(N) / N
    u_hat = np.ones((B, N))
    x_hat = np.zeros((B, N)) if rig == "mass" else None
    for b, lm in enumerate(lms):
        A, Bm, _, _ = lm.state_space(rig)
        if A.shape[0] == 0:
            continue
        X = np.linalg.solve(1j * w[b, 0] * np.eye(A.shape[0]) - A, Bm[:, 0] * amplitude[b])
        states = np.imag(X[:, None] * np.exp(1j * theta)[None, :])  # input a sin(theta)
        if rig == "mass":
            x_hat[b] = states[0] / 1e-3
            pr = states[2] if not lm.closed else 0.0
        else:
            pr = states[0]
        u_hat[b] = 1.0 + pr / p.P0[b, 0]
    return u_hat, x_hat


def harmonic_balance(variants: list[Suspension], frequencies, amplitudes, *, rig: str,
                     options: HarmonicOptions = HarmonicOptions(), samples: int | None = None,
                     linear_models: list[LinearModel] | None = None) -> HarmonicSolution:
    """Periodic steady states for B problems (one design and one frequency each).

    Parameters
    ----------
    variants : list of Suspension
        One single-pipe suspension (or closed spring) per problem, supported by :func:`supports`.
    frequencies : array_like, (B,)
        Excitation frequency [Hz] per problem.
    amplitudes : array_like, (B,) or float
        Excitation amplitude [m]: base (mass rig) or height (stiffness rig), ``a sin(2 pi f t)``.
    rig : {"mass", "stiffness"}
    options : HarmonicOptions
    samples : int, optional
        Resample the period to this many points (default: the collocation points).
    linear_models : list of LinearModel, optional
        The linear models at the same operating points (initial guess).

    Returns
    -------
    HarmonicSolution
        ``converged`` says which problems were solved; the others must not be used.
    """
    B = len(variants)
    f = np.asarray(frequencies, float).reshape(B)
    amp = np.broadcast_to(np.asarray(amplitudes, float), (B,)).copy()
    for s in variants:
        if not supports(s, rig):
            raise InputError(f"harmonic balance does not handle pipe {s.name!r} (tabulated spring): "
                             "use time marching")
    if linear_models is None:
        linear_models = [LinearModel.from_suspension(s) for s in variants]
    p = _Batch(variants, rig)
    w = (2 * np.pi * f)[:, None]
    H = options.harmonics
    nS = samples
    pending = np.arange(B)
    res = {
        "converged": np.zeros(B, bool), "harmonics": np.zeros(B, int), "tail": np.full(B, np.inf),
        "iterations": np.zeros(B, int),
    }
    store: dict[str, np.ndarray] = {}
    M = nS or (2 * options.harmonics + 1)  # one sample count for every attempt
    followed = np.zeros(B, bool)
    prev: dict[int, tuple] = {}  # Newton-converged solutions whose harmonics had not decayed
    while pending.size and H <= options.max_harmonics:
        N = 2 * H + 1
        theta = 2 * np.pi * np.arange(N) / N
        pp = p.take(pending)
        e = amp[pending, None] * np.sin(theta)[None, :]
        u0, x0 = _initial(pp, [variants[i] for i in pending], [linear_models[i] for i in pending],
                          w[pending], None, amp[pending], rig, N)
        for r, i in enumerate(pending):  # start from the coarser solution where there is one
            if i in prev:
                u0[r] = trig_interpolate(prev[i][0], N)
                if x0 is not None:
                    x0[r] = trig_interpolate(prev[i][1], N)
        out = list(_solve_batch(pp, w[pending], e, rig, H, (u0, x0), options))
        failed = np.flatnonzero(~out[9])
        if failed.size:
            # Newton failed from the linear guess: continuation in amplitude, each solution
            # starting the next, up to the full amplitude (strong resonances, large strokes)
            sub = pp.take(failed)
            steps = options.continuation_steps
            guess = (1.0 + (u0[failed] - 1.0) / steps, None if x0 is None else x0[failed] / steps)
            last_ok: dict[int, tuple] = {}  # per failed problem: (fraction, unknowns) of its last converged step
            for k in range(1, steps + 1):
                c = list(_solve_batch(sub, w[pending[failed]], e[failed] * (k / steps), rig, H, guess, options))
                u_next, x_next = c[8]
                if k < steps:
                    for r_ in np.flatnonzero(c[9]):
                        Yk = u_next[r_] if x_next is None else np.r_[x_next[r_], u_next[r_]]
                        last_ok[int(r_)] = (k / steps, Yk.copy())
                guess = (1.0 + (u_next - 1.0) * (k + 1) / k, None if x_next is None else x_next * (k + 1) / k)
            # where continuation stopped at a fold: follow the branch by pseudo-arclength from the
            # last amplitude that converged
            for r_, i in enumerate(failed):
                if c[9][r_]:
                    continue
                sub1 = sub.take([r_])
                Y0 = last_ok.get(int(r_))
                if Y0 is None:
                    continue
                Yf = _arclength(sub1, w[pending[failed]][[r_]], np.sin(theta)[None, :], float(amp[pending[i]]),
                                rig, H, Y0[1], Y0[0], options)
                if Yf is None:
                    continue
                g = (Yf[None, N:], Yf[None, :N]) if rig == "mass" else (Yf[None, :], None)
                c1 = list(_solve_batch(sub1, w[pending[failed]][[r_]], e[failed][[r_]], rig, H, g, options))
                followed[pending[i]] = bool(c1[0][0])
                for q in (0, 1, 2, 3, 4, 5, 6, 7, 9):
                    if c[q] is not None:
                        c[q][r_] = c1[q][0]
                c[8][0][r_] = c1[8][0][0]
                if c[8][1] is not None:
                    c[8][1][r_] = c1[8][1][0]
            for q in (0, 1, 2, 3, 4, 5, 6, 7, 9):
                if out[q] is not None:
                    out[q][failed] = c[q]
            out[8][0][failed] = c[8][0]
            if out[8][1] is not None:
                out[8][1][failed] = c[8][1]
        ok, tail, iters, z, F, x, Ps, Pr, state, newton_ok = out
        for name, arr in (("z", z), ("force", F), ("x", x), ("ps", Ps), ("pr", Pr), ("excitation", e)):
            if arr is None:
                continue
            if name not in store:
                store[name] = np.full((B, M), np.nan)
            vals = arr if M == N else trig_interpolate(np.nan_to_num(arr), M)
            if name == "pr":
                vals = np.where(np.isnan(arr).any(axis=1, keepdims=True), np.nan, vals)
            store[name][pending] = np.where(ok[:, None], vals, store[name][pending])
        res["converged"][pending] = ok
        res["harmonics"][pending] = H
        res["tail"][pending] = tail
        res["iterations"][pending] = iters
        for r in np.flatnonzero(newton_ok & ~ok):
            prev[int(pending[r])] = (state[0][r], None if state[1] is None else state[1][r])
        pending = pending[~ok]
        H *= 2
    return HarmonicSolution(converged=res["converged"], harmonics=res["harmonics"], tail=res["tail"],
                            iterations=res["iterations"], z=store["z"], force=store["force"],
                            x=store.get("x"), ps=store["ps"], pr=store["pr"], excitation=store["excitation"],
                            arclength=followed & res["converged"])
