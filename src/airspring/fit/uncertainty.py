"""How sure a fit is: standard errors, 95 % intervals, correlation, profile likelihood, and
warnings where the records cannot separate parameters, with the record that would.

The covariance in the fit's coordinates is ``s^2 (J^T J)^-1`` from the weighted Jacobian J at the
solution, scaled by the residual variance ``s^2 = 2 cost / dof``; a parameter fitted as its
logarithm gets the interval ``exp(theta +- t se)`` (asymmetric, never below 0) and the standard
error ``value * se`` (the delta method). ``t`` is Student's 97.5 % quantile at ``dof``, or at
the smallest estimated channel's share of it, ``n_g dof / n``. The
profile-likelihood interval of a parameter is where the cost, minimized over the others with it
held, rises by ``s^2 t^2 / 2`` above the minimum. A pair whose correlation exceeds
:data:`CORRELATION_LIMIT`, or a direction in which the cost is flat (singular values below
:data:`FLAT_LIMIT` of the largest), is warned about by name, with the record among a few
candidates (a wide stiffness sweep or transmissibility of each pipe, their modes) that would
separate the pair most, judged by the correlation after adding its information.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Uncertainty", "analyse", "log_likelihood", "CORRELATION_LIMIT", "FLAT_LIMIT"]

#: Correlation above which a pair is flagged as not separable [-].
CORRELATION_LIMIT = 0.95
#: Singular value of the weighted Jacobian, relative to the largest, below which a direction is flat [-].
FLAT_LIMIT = 1e-6


@dataclass
class Uncertainty:
    """Standard errors [SI], 95 % intervals [SI], correlation, profile intervals, warnings."""

    stderr: np.ndarray
    ci_low: np.ndarray
    ci_high: np.ndarray
    correlation: np.ndarray
    covariance: np.ndarray
    profile: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    pairs: list = field(default_factory=list)
    singular_values: np.ndarray | None = None


def log_likelihood(u, group_of, sigma, estimated) -> float:
    """Gaussian log-likelihood of residuals ``u`` with noise ``sigma`` per group."""
    ll = 0.0
    for g, s in enumerate(sigma):
        r = u[group_of == g]
        ll += -0.5 * (r.size * math.log(2 * math.pi * s * s) + float(r @ r) / (s * s))
    return ll


def _t(dof: int) -> float:
    from scipy.stats import t

    return float(t.ppf(0.975, dof)) if dof > 0 else float("nan")


def analyse(result, W, lb, ub, *, profile: bool, options) -> Uncertainty:
    """The uncertainty of ``result`` (:class:`~airspring.fit.solve.FitResult`); ``W`` its
    weighted residuals, ``lb``, ``ub`` the bounds in the fit's coordinates."""
    free, J, theta = result.problem.free, result.jacobian, result.theta
    p, dof = len(free), result.dof
    names = [q.name for q in free]
    warnings = []
    nan = np.full(p, np.nan)
    if dof <= 0:
        warnings.append(f"{result.problem.n} residuals for {p} parameters (dof = {dof}): no residual variance, "
                        "so no standard errors or intervals; add records")
        return Uncertainty(nan, nan.copy(), nan.copy(), np.full((p, p), np.nan), np.full((p, p), np.nan),
                           warnings=warnings)
    exact = bool(getattr(result, "exact", False))
    # an exact fit's residual variance is round-off: the covariance's shape (correlation) is kept,
    # its size is zero (intervals collapse to the values)
    s2 = 1.0 if exact else 2.0 * result.cost / dof
    _, S, Vt = np.linalg.svd(J, full_matrices=False)
    flat = S < FLAT_LIMIT * S[0] if S.size and S[0] > 0 else np.ones(p, bool)
    for k in np.flatnonzero(flat):
        involved = [names[i] for i in np.flatnonzero(np.abs(Vt[k]) > 0.2)]
        warnings.append(f"not identifiable: the records do not change with {' and '.join(involved)} along one "
                        f"direction (singular value {S[k] / S[0]:.1e} of the largest)")
    inv = np.where(flat, 0.0, 1.0 / np.where(S > 0, S, 1.0) ** 2)
    cov = s2 * (Vt.T * inv) @ Vt
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    if np.any(flat):
        se[np.any(np.abs(Vt[flat]) > 0.2, axis=0)] = np.inf
    with np.errstate(all="ignore"):
        corr = cov / np.outer(se, se)
    np.fill_diagonal(corr, 1.0)
    if exact:
        warnings.append("the records are reproduced exactly (every channel's r.m.s. residual is below 1e-10 of its "
                        "scale: a noise-free record, e.g. a synthetic one): there is no residual variance, so the "
                        "standard errors are 0 and the intervals collapse to the values; give the records' noise "
                        "(a '# noise_magnitude = 0.01' line in the file) for intervals")
        se = np.where(np.isfinite(se), 0.0, se)
        cov = np.where(np.isfinite(cov), 0.0, cov)
    # each estimated noise rests on its own channel's residuals: Student's t at the smallest
    # channel's share of the degrees of freedom, n_g (1 - p / n)
    prob = result.problem
    shares = [n_g * dof / prob.n for n_g, est in zip(prob.sizes, result.estimated) if est]
    tq = _t(min([dof] + shares))
    values = np.array([result.values[n] for n in names])
    lo, hi, stderr = np.empty(p), np.empty(p), np.empty(p)
    for i, q in enumerate(free):
        a, b = theta[i] - tq * se[i], theta[i] + tq * se[i]
        lo[i], hi[i] = (math.exp(a) if np.isfinite(a) else 0.0, math.exp(b) if np.isfinite(b) else math.inf) \
            if q.log else (a, b)
        stderr[i] = values[i] * se[i] if q.log else se[i]
    pairs = []
    for i in range(p):
        for j in range(i + 1, p):
            c = corr[i, j]
            if np.isfinite(c) and abs(c) > CORRELATION_LIMIT:
                pairs.append((names[i], names[j], float(c)))
                hint = _separating_record(result, i, j, J, s2)
                warnings.append(f"{names[i]} and {names[j]} are not separable by these records (correlation "
                                f"{c:+.3f}): {hint}")
    prof = {}
    if profile and not np.any(flat):
        for i in range(p):
            if exact:
                prof[names[i]] = (float(values[i]), float(values[i]))
                continue
            prof[names[i]], note = _profile(result, W, lb, ub, i, se[i], tq, s2, options)
            if note:
                warnings.append(f"profile interval of {names[i]}: {note}")
    return Uncertainty(stderr, lo, hi, corr, cov, prof, warnings, pairs, S)


def _profile(result, W, lb, ub, i, se_i, tq, s2, options):
    """Profile-likelihood interval of parameter ``i`` [SI] (None on a side the bounds cut, or
    where the profile cannot be bracketed) and a note on any side left undetermined (else "")."""
    from scipy.optimize import brentq, least_squares

    theta0, c0 = result.theta, result.cost
    target = 0.5 * s2 * tq * tq
    others = [k for k in range(theta0.size) if k != i]
    warm = {}

    def excess(t, side):
        th = theta0.copy()
        th[i] = t
        if others:
            x0 = warm.get(side, theta0[others])

            def f(x):
                th[others] = x
                return W.fun(th)

            def jac(x):
                th[others] = x
                return W.jac(th)[:, others]

            r = least_squares(f, np.clip(x0, lb[others] + 1e-12, ub[others] - 1e-12), jac=jac,
                              bounds=(lb[others], ub[others]), x_scale="jac", xtol=1e-12, ftol=1e-12,
                              max_nfev=100)
            warm[side] = r.x
            cost = r.cost
        else:
            res = W.fun(th)
            cost = 0.5 * float(res @ res)
        return cost - c0 - target

    q = result.problem.free[i]
    out, notes = [], []
    for side in (-1.0, 1.0):
        edge = lb[i] if side < 0 else ub[i]
        # a step below the coordinate's resolution would not move it: start at a few ulps
        step, a, found = max(se_i, 8 * np.spacing(abs(theta0[i]))), theta0[i], None
        for _ in range(8):
            b = theta0[i] + side * step
            if (b - edge) * side >= 0:
                b = edge
            if excess(b, side) > 0:
                # the re-minimised cost is only as reproducible as the inner solve: where it is
                # already above the target at the bracket's inner end, the side is undetermined
                fa = excess(a, side)
                if fa < 0:
                    found = brentq(lambda t: excess(t, side), a, b, xtol=1e-6 * max(se_i, 1e-12), maxiter=40)
                else:
                    notes.append(f"{'low' if side < 0 else 'high'} side undetermined (the cost, re-minimised over "
                                 f"the others, is not below the threshold {target:.3g} next to the fit: the residual "
                                 "is near round-off)")
                break
            if b == edge:
                break
            a, step = b, 2 * step
        out.append(None if found is None else float(q.from_theta(found)))
    return tuple(out), "; ".join(notes)


def _separating_record(result, i, j, J, s2) -> str:
    """The candidate record whose information brings the pair's correlation furthest down."""
    from .model import Problem
    from .records import FrequencyRecord, ModalRecord
    from ..model.linear import LinearModel

    prob, theta = result.problem, result.theta
    s = prob.suspension_at(theta)
    pipes = [p.name for p in s.pipes] or [None]
    cands = []
    for pipe in pipes:
        v = s.with_pipe(pipe) if pipe is not None else s
        label = f" of pipe {pipe}" if pipe is not None and len(pipes) > 1 else ""
        f = np.geomspace(0.01, 100.0, 60)
        lm = LinearModel.from_suspension(v.without_mass())
        cands.append((f"a stiffness sweep over 0.01-100 Hz{label}",
                      FrequencyRecord("stiffness", f, lm.stiffness(f), pipe=pipe)))
        if s.mass is not None:
            lm = LinearModel.from_suspension(v)
            f = np.geomspace(0.1, 30.0, 60)
            cands.append((f"a transmissibility sweep over 0.1-30 Hz{label}",
                          FrequencyRecord("transmissibility", f, lm.transmissibility(f), pipe=pipe)))
            if lm.natural_frequency is not None:
                cands.append((f"the mode (f_n, xi) of the mass rig{label}",
                              ModalRecord(lm.natural_frequency, lm.damping_ratio, pipe=pipe)))
    # the candidate's noise: that of the records' frequency channels (1 % where there are none)
    freq = [sg for (k, ch), sg in zip(prob.groups, result.sigma) if ch in ("magnitude", "phase")]
    noise = float(np.median(freq)) if freq else 0.01
    fisher = J.T @ J / s2
    best = (1.0, None)
    for text, rec in cands:
        try:
            P = Problem(s, [rec], prob.free, "linear")
            h = 1e-6
            sets = np.concatenate([theta + h * np.eye(theta.size), theta - h * np.eye(theta.size)])
            r = P.residuals(sets) / noise
            Jc = ((r[:theta.size] - r[theta.size:]) / (2 * h)).T
            cov = np.linalg.pinv(fisher + Jc.T @ Jc)
            c = abs(cov[i, j] / math.sqrt(cov[i, i] * cov[j, j]))
        except Exception:  # a candidate the suspension cannot take: skip it
            continue
        if c < best[0]:
            best = (c, text)
    if best[1] is not None and best[0] < CORRELATION_LIMIT:
        return f"add {best[1]} (the correlation would fall to {best[0]:.2f})"
    return "no single record of those tried (wide stiffness and transmissibility sweeps, modes) separates them: " \
           "fix one of them from another test (the area and volume tests of section 2.1, a drawing)"
