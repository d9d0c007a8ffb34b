"""Harmonic balance: the periodic steady state of the nonlinear model, batched over designs and
frequencies.

Why harmonic balance. The nonlinear analyses need the periodic steady state under a sine at many
frequencies for many designs. Time marching waits for transients to decay (tens to hundreds of
periods near the resonance of the mass rig) and pays Python overhead at every step; shooting still
integrates several periods per frequency. The model's nonlinearity is smooth and weak (the stroke
is small against V_s/kappa), so the periodic solution is a rapidly converging Fourier series and a
spectral (trigonometric) collocation of it with a few dozen points is exact to rounding. Every
(design, frequency) pair is an independent small Newton problem; all of them are solved together
with batched NumPy linear algebra. Measured: benchmarks/results.md.

Formulation. The unknowns are the model core's states (:class:`airspring.model.core.Model`) at
N = 2H + 1 collocation points over one period, scaled by the states' magnitudes; with ``d/dt =
w D`` (D the spectral differentiation matrix) the residuals are ``w D u - f(u, e) = 0`` at every
point, with f and its Jacobian from the core: every law the core knows works here unchanged. A
linear invariant of the model (the air mass of chambers joined by pipes, ``c . u = const``) makes
those residuals singular (their sum along ``c`` vanishes identically, and the invariant's level
is free); it is fixed by bordering: ``c_hat (mean_t(c . u) - c . u_static)`` is added to the
residuals, which keeps every root of the original system and fixes the air mass at its static
value. The iterations start from the linearization's periodic solution: chord steps with the
Jacobian at the static state (constant in time, so solved harmonic by harmonic by FFT, cheap) while
they contract fast, damped Newton where they do not (the collocation problem:
:mod:`airspring.solvers.collocation`).

Many harmonics: Newton-Krylov. A sharp feature (the `pipe` law's G|G|, the orifice's turn at each
flow reversal, a tyre's lift: :mod:`airspring.solvers.krylov` says why) needs hundreds to thousands of
harmonics (``max_harmonics`` 6144), and above a size Newton's
linear systems are solved matrix-free by GMRES (:mod:`airspring.solvers.krylov`, which says how).
The acceptance test below is unchanged.

Hard cases. Where Newton from the linear solution fails (a sharp resonance at a large amplitude),
the amplitude is raised in steps, each solution starting the next; where that stops at a fold of
the response (the branch turns back in amplitude: a jump phenomenon, typically with the stroke
exceeded), the branch is followed by pseudo-arclength continuation to the full amplitude, which
lands on the upper branch a time-marching run from rest also reaches.

Verification: the accuracy promised. A solution with H harmonics is accepted only if Newton
converged (scaled step < ``newton_tol``), the harmonics of the rig's primary output (force or x)
have decayed (the largest of the top two below ``tail_tol`` times the first), and the first
harmonic of every state and of the mass flow and primary output agrees with the solution at H/2
harmonics to ``first_harmonic_tol`` (default 1e-6): the states relative to the state vector's
first harmonic (each state scaled by its magnitude), the mass flow and the output each relative
to its own. That
difference is an estimate of the first-harmonic error of the H/2 solution (the H solution's is
smaller where the series converges: by orders of magnitude for a smooth law, by 2^p for
harmonics decaying like h^-(p+1)), so the engine promises the first harmonic of every state, of
the mass flow and of the output to ``first_harmonic_tol`` relative. The tail test alone is no
such promise: a law with a sharp feature (the orifice's turn at each flow reversal, a steep
laminar-turbulent transition) lets the output's harmonics decay below 1e-9 while the grid
still misses the feature (the orifice at 48 harmonics: output tail 8.7e-10, first harmonic 3e-5
off). The first attempt is therefore made at ``harmonics // 2``, which only provides that
estimate. Otherwise the number of harmonics is doubled up to ``max_harmonics``; cases that
still fail are reported as not converged (the caller falls back to time marching or raises),
never returned as results.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..errors import InputError
from ..model.problem import Problem, as_problem
from ..model.rigs import analysis_rig
from ..model.suspension import Suspension
from .collocation import Collocation, spectral_differentiation, trig_interpolate
from .hysteresis_hb import operator_core
from .krylov import newton_step, use_krylov
from .simulate import EXTRA_SIGNALS

__all__ = ["HarmonicOptions", "HarmonicSolution", "harmonic_balance", "spectral_differentiation",
           "trig_interpolate"]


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
    first_harmonic_tol : float
        Largest change of the first harmonic of any state, of the mass flow or of the output
        between H/2 and H harmonics, relative to its magnitude: the accuracy promised [-].
    max_iter : int
        Newton iterations per attempt.
    continuation_steps : int
        Amplitude steps of the continuation tried when Newton from the linear solution fails.
    linear_solver : {"auto", "dense"}
        Newton's linear systems: "auto" solves them by dense LU up to :data:`~airspring.solvers.krylov.DENSE_MAX` unknowns
        per problem and by matrix-free GMRES above (Newton-Krylov); "dense" always by dense LU
        (the engine before issue 18; with ``max_harmonics=192`` its old behaviour, kept for the
        benchmarks' comparison).
    hysteresis : bool
        Run a force law's hysteresis operator (:attr:`ForceLaw.hysteresis`: Berg's law exactly) in
        place of its states (:mod:`~airspring.solvers.hysteresis_hb`); False: collocate the states.
    """

    harmonics: int = 12
    max_harmonics: int = 6144
    newton_tol: float = 1e-11
    tail_tol: float = 1e-9
    first_harmonic_tol: float = 1e-6
    max_iter: int = 40
    continuation_steps: int = 6
    linear_solver: str = "auto"
    hysteresis: bool = True

    def __post_init__(self) -> None:
        if self.linear_solver not in ("auto", "dense"):
            raise InputError(f"linear_solver = {self.linear_solver!r}: must be 'auto' or 'dense'")
        checks.whole("max_harmonics", self.max_harmonics, "harmonics")
        if not 2 <= self.harmonics <= self.max_harmonics:
            raise InputError(f"harmonics = {self.harmonics}, max_harmonics = {self.max_harmonics}: "
                             "need 2 <= harmonics <= max_harmonics")
        for name in ("newton_tol", "tail_tol", "first_harmonic_tol"):
            v = getattr(self, name)
            if not 0 < v < 1:
                raise InputError(f"{name} = {v!r}: must be in (0, 1)")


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
    error : ndarray, (B,)
        The largest relative change of a first harmonic (states, mass flow, output) from H/2 to
        H harmonics (inf where there was no solution at H/2).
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
    mass_flow : ndarray, (B, n_samples)
        Mass flow spring -> reservoir [kg/s].
    states : list of ndarray (n_states, n_samples) or None, (B,)
        The core's states over the period, per problem (None where not converged; designs of
        different structure have different state layouts).
    signals : dict of ndarray (B, n_samples)
        The force elements' and the quarter car's signals over the period (``air_force``,
        ``damper_force``... ``emergency_deflection``: :data:`airspring.solvers.simulate.EXTRA_SIGNALS`
        less ``contact``), NaN where not converged.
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
    mass_flow: np.ndarray | None = None
    states: list | None = None
    error: np.ndarray | None = None
    signals: dict | None = None


def _solve(p: Collocation, e, N, Y0, opts: HarmonicOptions):
    """Chord iterations, then damped Newton where they do not contract, on the collocation
    residuals of the B problems of ``p``.

    Chord (simplified Newton): the steps use the Jacobian of the linearization at the static
    state, which is solved harmonic by harmonic (:meth:`Collocation.circulant`), so a step costs a
    residual and two FFTs; for the weakly nonlinear problems it contracts at a rate ~ the
    nonlinearity. A problem leaves the chord iterations when a step is not at most half the step
    before (so its error stays below its last step) and is solved by Newton from its last point
    whose step had contracted. Newton: each step is backtracked (halved, at most 12 times) until
    the residual's max norm decreases; near a sharp resonance the full Newton step from the
    linear guess can overshoot badly. A step below ``1e-7`` (scaled) is taken whole: it cannot
    overshoot, and near convergence the residual sits at rounding level. Both are converged when
    the scaled step is below ``newton_tol`` times (1 + the unknowns' magnitude).

    Returns ``(Y, newton_ok, iterations)``.
    """
    # many small systems: one BLAS thread each (multi-threaded LAPACK on a batch of 100 x 100
    # systems is 15-80x slower on two busy cores, measured)
    with _blas_limit():
        if Y0.shape[1] == 0:
            return _newton(p, e, N, Y0, opts)
        Y, start, ok, iters = _chord(p, e, N, Y0, opts)
        rest = np.flatnonzero(~ok)
        if rest.size:
            Yr, okr, itr = _newton(_sub(p, rest), e[rest], N, start[rest], opts, krylov=use_krylov(p, N, opts))
            Y[rest], ok[rest], iters[rest] = Yr, okr, iters[rest] + itr
        return Y, ok, iters


_CONTROLLER: list = []


def _blas_limit():
    """A context with one BLAS thread (the library scan of threadpoolctl is done once)."""
    from threadpoolctl import ThreadpoolController

    if not _CONTROLLER:
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0].limit(limits=1, user_api="blas")


def _chord(p: Collocation, e, N, Y0, opts: HarmonicOptions, steps: int = 40, rate: float = 0.5):
    """Chord iterations (see :func:`_solve`): ``(Y, start, converged, iterations)``, ``start``
    the point Newton goes on from where not converged."""
    B, mr = p.B, p.m_red
    Y, start = Y0.copy(), Y0.copy()
    iters = np.zeros(B, int)
    state = np.zeros(B, int)  # 0 iterating, 1 converged, 2 left for Newton
    Minv = p.circulant(N)
    if Minv is None:
        return Y, start, np.zeros(B, bool), iters
    prev = np.full(B, np.inf)
    idx, sub = np.arange(B), p  # the problems evaluated together
    R = p.residual(Y, e, N)[0]
    for _ in range(steps):
        act = state[idx] == 0
        if not act.any():
            break
        if 2 * act.sum() <= idx.size:  # evaluate only the problems still iterating
            sel = np.flatnonzero(act)
            idx, sub, R, act = idx[sel], sub.take(sel), R[sel], act[sel]
        Rh = np.fft.rfft(R.reshape(-1, mr, N), axis=-1)
        step = np.fft.irfft((Minv[idx] @ Rh.transpose(0, 2, 1)[..., None])[..., 0].transpose(0, 2, 1),
                            n=N, axis=-1).reshape(idx.size, mr * N)
        Yi = Y[idx]
        with np.errstate(invalid="ignore"):
            err = np.max(np.abs(step), axis=1) / (1.0 + np.max(np.abs(Yi), axis=1))
        Rn = sub.residual(Yi - step, e[idx], N)[0]
        with np.errstate(invalid="ignore"):
            fin = np.isfinite(err) & np.all(np.isfinite(Rn), axis=1)
            conv = act & fin & (err < opts.newton_tol)
            go = act & fin & (err <= rate * prev[idx])
        left = act & ~conv & ~go
        gi = idx[go | conv]
        start[gi], Y[gi], prev[gi] = Yi[go | conv], (Yi - step)[go | conv], err[go | conv]
        R[go | conv] = Rn[go | conv]
        iters[gi] += 1
        state[idx[conv]], state[idx[left]] = 1, 2
    going = state == 0  # still contracting when the steps ran out: Newton goes on from there
    start[going] = Y[going]
    return Y, start, state == 1, iters


def _sub(p: Collocation, idx) -> Collocation:
    return p if idx.size == p.B else p.take(idx)


def _newton(p: Collocation, e, N, Y0, opts: HarmonicOptions, krylov: bool = False):
    """Damped Newton (see :func:`_solve`): ``(Y, converged, iterations)``. With ``krylov`` the
    linear systems are solved by GMRES on matrix-free products (:func:`_newton_step`), whose cost
    grows as N log N, in place of dense LU (N^3)."""
    B = Y0.shape[0]
    if Y0.shape[1] == 0:  # nothing left to solve (a closed spring driven in height): the states are fixed
        ok = p.residual(Y0, e, N)[1].signals["physical"].reshape(B, N).all(axis=1)
        return Y0.copy(), ok, np.zeros(B, int)
    Y = Y0.copy()
    iters = np.zeros(B, int)
    done = np.zeros(B, bool)
    bad = np.zeros(B, bool)
    jac = {"blocks": True} if krylov else {"jacobian": True}
    R, _, J = p.residual(Y, e, N, **jac)
    norm = np.max(np.abs(R), axis=1)
    ia = np.arange(B)  # the active problems; J holds their Jacobians (or, krylov, point blocks)
    for it in range(opts.max_iter):
        if not ia.size:
            break
        pa = _sub(p, ia)
        with np.errstate(all="ignore"):
            if krylov:
                step = newton_step(pa, J, R[ia], N)
            else:
                try:
                    step = np.linalg.solve(J, R[ia][..., None])[..., 0]
                except np.linalg.LinAlgError:
                    step = np.stack([np.linalg.lstsq(Ji, R[i], rcond=None)[0] for Ji, i in zip(J, ia)])
        Ya = Y[ia]
        scale = 1.0 + np.max(np.abs(Ya), axis=1)
        Yn = Ya - step  # where no decrease is found the full step is taken (a local minimum of |R| is no root)
        Rn = np.empty_like(Yn)
        known = np.zeros(ia.size, bool)  # Rn holds the residual at Yn
        with np.errstate(invalid="ignore"):
            todo = np.flatnonzero(~(np.max(np.abs(step), axis=1) < 1e-7 * scale))
        lam = 1.0
        for _ in range(13):
            if not todo.size:
                break
            Yt = Ya[todo] - lam * step[todo]
            Rt, _ = _sub(pa, todo).residual(Yt, e[ia[todo]], N)
            nt = np.max(np.abs(Rt), axis=1)
            ok = np.isfinite(nt) & (nt < norm[ia[todo]])
            acc = todo[ok]
            Yn[acc], Rn[acc], known[acc] = Yt[ok], Rt[ok], True
            todo, lam = todo[~ok], 0.5 * lam
        err = np.max(np.abs(Yn - Ya), axis=1) / scale
        Y[ia] = Yn
        iters[ia] = it + 1
        with np.errstate(invalid="ignore"):
            conv = err < opts.newton_tol
        go = np.flatnonzero(~conv & np.isfinite(err))  # these need the Jacobian at the new point
        if go.size:
            Rn[go], _, J = _sub(pa, go).residual(Yn[go], e[ia[go]], N, **jac)
            known[go] = True
        rest = np.flatnonzero(~known)
        if rest.size:
            Rn[rest] = _sub(pa, rest).residual(Yn[rest], e[ia[rest]], N)[0]
        R[ia] = Rn
        norm[ia] = np.max(np.abs(Rn), axis=1)
        bad[ia] = ~np.isfinite(err) | ~np.isfinite(norm[ia])
        done[ia] = conv & ~bad[ia]
        on = ~bad[ia[go]]
        if not on.all():
            J = J[on]
        ia = ia[go[on]]
    return Y, done & ~bad, iters


def _signals(p: Collocation, Y, e, N):
    """Signals (B, N) of the solutions and the decay of their primary output's harmonics."""
    _, ev = p.residual(Y, e, N)
    sig = {k: np.asarray(v).reshape(Y.shape[0], N) for k, v in ev.signals.items()}
    out = sig[p.primary]
    with np.errstate(all="ignore"):
        c = np.abs(np.fft.rfft(np.nan_to_num(out), axis=1))
        tail = np.max(c[:, -2:], axis=1) / np.maximum(c[:, 1], 1e-300)
    finite = np.all(np.isfinite(out), axis=1) & np.all(np.isfinite(sig["ps"]), axis=1)
    return sig, tail, finite & sig["physical"].all(axis=1)


def _arclength(p1: Collocation, N, Y0, alpha0: float, opts: HarmonicOptions | None = None):
    """Pseudo-arclength continuation in amplitude for one problem, from a solution ``Y0`` at
    ``alpha0`` times the amplitude to the full amplitude, through folds of the response (where
    the amplitude, as a function of the branch, turns back). Returns the unknowns at the first
    point of the branch that reaches the full amplitude, or None (also where the problem is too
    large for the dense Jacobians this needs: :func:`~airspring.solvers.krylov.use_krylov`)."""
    if use_krylov(p1, N, opts):
        return None
    sin = np.sin(2 * np.pi * np.arange(N) / N)[None, :]
    amp = float(p1.amp[0])

    def R(X):
        return p1.residual(X[None, :-1], (X[-1] * amp) * sin, N)[0][0]

    def RJ(X):
        r, _, J = p1.residual(X[None, :-1], (X[-1] * amp) * sin, N, jacobian=True)
        d = 1e-6
        dr = (R(np.r_[X[:-1], X[-1] + d]) - R(np.r_[X[:-1], X[-1] - d])) / (2 * d)
        return r[0], np.column_stack([J[0], dr])

    def tangent(X, prev):
        _, Ja = RJ(X)
        # the null space of the n-1 x n [dR/dY, dR/dalpha]: SVD first, then [Ja; t_prev] t = e_n (LU)
        try:
            t = np.linalg.svd(Ja)[2][-1] if prev is None else \
                np.linalg.solve(np.vstack([Ja, prev]), np.eye(len(X))[-1])
        except np.linalg.LinAlgError:
            t = np.linalg.svd(Ja)[2][-1]
        if (prev is not None and t @ prev < 0) or (prev is None and t[-1] < 0):
            t = -t
        return t / np.linalg.norm(t)

    X = np.r_[Y0, alpha0]
    if not np.all(np.isfinite(R(X))):
        return None
    t_prev = None
    # the arclength runs mostly along Y: scale the step to the oscillating part of the solution,
    # so that the amplitude advances by a useful fraction per step
    osc = Y0.reshape(N, -1)
    h_max = 0.25 * max(1.0, float(np.linalg.norm(osc)))
    h = 0.05 * h_max
    for _ in range(600):
        t = tangent(X, t_prev)
        Xp = X + h * t
        Xn = Xp.copy()
        ok = False
        for _ in range(15):
            r, Ja = RJ(Xn)
            if not np.all(np.isfinite(r)):
                break
            try:
                dX = np.linalg.solve(np.vstack([Ja, t]), np.r_[r, t @ (Xn - Xp)])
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


def _attempt(p: Collocation, N, Y_start, opts: HarmonicOptions):
    """One attempt with N points: Newton from ``Y_start``; amplitude continuation and then
    pseudo-arclength where Newton fails. Returns ``(Y, newton_ok, iterations, followed)``."""
    theta = 2 * np.pi * np.arange(N) / N
    e = p.amp[:, None] * np.sin(theta)[None, :]
    Y, ok, iters = _solve(p, e, N, Y_start, opts)
    followed = np.zeros(p.B, bool)
    failed = np.flatnonzero(~ok)
    if not failed.size:
        return Y, ok, iters, followed
    # continuation in amplitude, each solution starting the next, up to the full amplitude
    sub = p.take(failed)
    steps = opts.continuation_steps
    guess = sub.initial(N, 1.0 / steps)
    last_ok: dict[int, tuple] = {}
    for k in range(1, steps + 1):
        Yk, okk, itk = _solve(sub, e[failed] * (k / steps), N, guess, opts)
        if k < steps:
            for r in np.flatnonzero(okk):
                last_ok[int(r)] = (k / steps, Yk[r].copy())
            # extrapolate the deviation from the static state to the next amplitude
            guess = np.where(okk[:, None], Yk * (k + 1) / k, sub.initial(N, (k + 1) / steps))
    Y[failed], ok[failed], iters[failed] = Yk, okk, iters[failed] + itk
    # where continuation stopped at a fold: follow the branch by pseudo-arclength from the last
    # amplitude that converged
    for r, i in enumerate(failed):
        if okk[r] or int(r) not in last_ok:
            continue
        p1 = sub.take([r])
        alpha0, Y0 = last_ok[int(r)]
        Yf = _arclength(p1, N, Y0, alpha0, opts)
        if Yf is None:
            continue
        Y1, ok1, it1 = _solve(p1, e[[i]], N, Yf[None, :], opts)
        Y[i], ok[i], iters[i] = Y1[0], ok1[0], iters[i] + it1[0]
        followed[i] = bool(ok1[0])
    return Y, ok, iters, followed


def harmonic_balance(variants: "list[Suspension] | Problem", frequencies, amplitudes, *, rig: str | None = None,
                     options: HarmonicOptions = HarmonicOptions(), samples: int | None = None) -> HarmonicSolution:
    """Periodic steady states for B problems (one design and one frequency each).

    Parameters
    ----------
    variants : list of Suspension, or Problem
        One single-pipe suspension (or closed spring) per problem; any laws the core knows. A
        :class:`~airspring.model.problem.Problem` brings its rig and its models, built once.
    frequencies : array_like, (B,)
        Excitation frequency [Hz] per problem.
    amplitudes : array_like, (B,) or float
        Excitation amplitude [m]: base (mass rig) or height (stiffness rig), ``a sin(2 pi f t)``.
    rig : {"mass", "stiffness", "quarter"} or Rig subclass (with a list of Suspension)
    options : HarmonicOptions
    samples : int, optional
        Resample the period to this many points (default: the collocation points).

    Returns
    -------
    HarmonicSolution
        ``converged`` says which problems were solved; the others must not be used.
    """
    problem = as_problem(variants, rig)
    analysis_rig(problem.rig)
    B = len(problem)
    f = np.asarray(frequencies, float).reshape(B)
    amp = np.broadcast_to(np.asarray(amplitudes, float), (B,)).copy()
    M = samples or (2 * options.harmonics + 1)  # one sample count for every attempt
    store: dict[str, np.ndarray] = {}
    res = {"converged": np.zeros(B, bool), "harmonics": np.zeros(B, int), "tail": np.full(B, np.inf),
           "iterations": np.zeros(B, int), "arclength": np.zeros(B, bool), "error": np.full(B, np.inf)}
    states: list = [None] * B  # per problem: designs of different structure have different layouts
    for idx in problem.groups():
        idx = np.asarray(idx)
        core = problem.core(idx)
        p_all = Collocation(operator_core(core) if options.hysteresis else core, 2 * np.pi * f[idx], amp[idx])
        pending = np.arange(idx.size)
        prev_Y = prev_c1 = None  # of the pending problems: the coarser Newton-converged solutions
        has = np.zeros(idx.size, bool)  # (not accepted) and their first harmonics; which have one
        H = max(1, options.harmonics // 2)  # the first attempt only estimates the error of the next
        coarse = True
        while pending.size and H <= options.max_harmonics:
            N = 2 * H + 1
            p = _sub(p_all, pending)
            m = p.m_red
            if m and has.all():  # start from the coarser solutions
                Y0 = trig_interpolate(prev_Y.reshape(pending.size, m, -1), N).reshape(pending.size, m * N)
            else:
                Y0 = p.initial(N)
                if m and has.any():
                    Y0[has] = trig_interpolate(prev_Y[has].reshape(-1, m, prev_Y.shape[1] // m), N).reshape(-1, m * N)
            Y, newton_ok, iters, followed = _attempt(p, N, Y0, options)
            theta = 2 * np.pi * np.arange(N) / N
            e = p.amp[:, None] * np.sin(theta)[None, :]
            sig, tail, good = _signals(p, Y, e, N)
            newton_ok &= good
            U = p.states(Y, N).transpose(0, 2, 1)
            c1, mag = _first_harmonics(U, sig, p)
            err = _changes(c1, mag, prev_c1, has)
            ok = newton_ok & (tail < options.tail_tol) & (err <= options.first_harmonic_tol)
            gi = idx[pending]
            sig["excitation"] = e
            names = [k for k in ("z", "force", "x", "ps", "pr", "mass_flow", "excitation") + _EXTRA if k in sig]
            for name in names:
                if name not in store:
                    store[name] = np.full((B, M), np.nan)
            acc = np.flatnonzero(ok)
            if acc.size:  # the accepted solutions' signals and states, resampled (one FFT)
                raw = np.stack([sig[k][acc] for k in names])
                vals = raw if M == N else trig_interpolate(np.nan_to_num(raw), M)
                for name, arr, v in zip(names, raw, vals):
                    if name == "pr":
                        v = np.where(np.isnan(arr).any(axis=1, keepdims=True), np.nan, v)
                    store[name][gi[acc]] = v
                Us = U[acc] if M == N else trig_interpolate(U[acc], M)
                for r, b in enumerate(gi[acc]):
                    states[b] = Us[r]
            res["converged"][gi] = ok
            res["harmonics"][gi] = H
            res["tail"][gi] = tail
            res["iterations"][gi] = iters
            res["arclength"][gi] = followed & ok
            res["error"][gi] = err
            # more harmonics only where Newton converged but the solution was not accepted (and
            # after the first, coarse attempt); where Newton failed even with continuation, more
            # harmonics cost much and help little: those are left unconverged (the caller
            # marches, and says what went wrong)
            keep = (newton_ok | coarse) & ~ok
            pending, prev_Y, prev_c1, has = pending[keep], Y[keep], c1[keep], newton_ok[keep]
            coarse = False
            H *= 2
    x = store.get("x")
    return HarmonicSolution(converged=res["converged"], harmonics=res["harmonics"], tail=res["tail"],
                            iterations=res["iterations"], z=store["z"], force=store["force"], x=x,
                            ps=store["ps"], pr=store["pr"], excitation=store["excitation"],
                            arclength=res["arclength"], mass_flow=store.get("mass_flow"), states=states,
                            error=res["error"], signals={k: store[k] for k in _EXTRA if k in store})


#: The force elements' and the quarter car's signals a solution keeps (a march's, less the tyre's contact).
_EXTRA = tuple(k for k in EXTRA_SIGNALS if k != "contact")


def _first_harmonics(U, sig, p: Collocation):
    """The first harmonics of the states (B, n, N), scaled by the states' magnitudes, and of the
    mass flow and primary output, with the magnitudes their changes are measured against:
    ``(values, magnitudes)``, (B, n + k) complex and real. The states are measured together
    (against the largest scaled first harmonic of any state: the state vector's), so that a
    secondary state with a small oscillation (a chamber's entropy) need not meet 1e-6 of itself;
    the mass flow and the output each against its own (floor 1e-9 of its largest value, so that
    a closed spring's zero flow makes no relative change of rounding)."""
    N = U.shape[-1]
    sigs = [sig[k] for k in ("mass_flow", p.primary) if k in sig]
    cu = np.fft.rfft(U, axis=-1)[..., 1] / (N * p.s)
    cs = [np.fft.rfft(v, axis=-1)[:, 1:2] / N for v in sigs]
    # floor 1e-9 of the states' scaled size (a closed spring's constant air mass: rounding)
    floor = 1e-9 * np.max(np.abs(U / p.s[:, :, None]), axis=(1, 2))[:, None] + 1e-300
    mu = np.broadcast_to(np.maximum(np.max(np.abs(cu), axis=1, keepdims=True), floor), cu.shape)
    ms = [np.maximum(np.abs(c), 1e-9 * np.max(np.abs(v), axis=1, keepdims=True) + 1e-300) for c, v in zip(cs, sigs)]
    return np.concatenate([cu] + cs, axis=1), np.concatenate([mu] + ms, axis=1)


def _changes(c, mag, c_prev, has) -> np.ndarray:
    """The largest change of the first harmonics ``c`` (magnitudes ``mag``, :func:`_first_harmonics`)
    of each problem from those of its coarser solution ``c_prev``, relative to ``mag`` (inf
    where ``has`` says there is no coarser solution, or where not finite)."""
    err = np.full(c.shape[0], np.inf)
    if has.any():
        with np.errstate(invalid="ignore"):
            d = np.max(np.abs(c[has] - c_prev[has]) / mag[has], axis=1, initial=0.0)
        err[has] = np.where(np.isfinite(d), d, np.inf)
    return err
