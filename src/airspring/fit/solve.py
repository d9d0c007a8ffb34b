"""The fit: weighted least squares over records, multi-start, noise estimated per record channel.

Residuals are weighted by each record channel's noise (given in the record, else estimated): the
fit alternates a bounded :func:`scipy.optimize.least_squares` (trust-region reflective, scaled by
the Jacobian's columns) with the maximum-likelihood noise of every channel, ``sigma_g^2 =
RSS_g / n_g``, until the noise settles; records are so weighted jointly. The first solve starts
from the config's values and from points spread over the bounds (a scrambled Halton sequence,
seeded). Derivatives are central finite differences in the fit's coordinates (log of a positive
parameter), all 2 p parameter sets of a Jacobian in one batched call of the engines, and verified
at the solution against the differences of twice the step (their largest disagreement, relative
to the Jacobian's largest entry, is ``jacobian_check``).
"""

from __future__ import annotations

import warnings as _warnings_module
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, ValidityWarning
from .model import PENALTY, Problem, free_parameters, nonlinear_force_keys

__all__ = ["FitOptions", "FitResult", "fit", "fit_problem", "Weighted", "least_squares_solve"]


@dataclass(frozen=True)
class FitOptions:
    """How the fit searches.

    Attributes
    ----------
    starts : int or None
        Starting points of the first solve (the config's values and ``starts - 1`` spread over
        the bounds); None: 8 with the linear model, 1 with the nonlinear (which starts from the
        linear model's fit).
    seed : int
        Seed of the spread starting points.
    step : float or None
        Finite-difference step in the fit's coordinates; None: 1e-6 (linear model), 1e-3
        (nonlinear: its engines solve to about 1e-6).
    loss : str
        ``least_squares``'s loss (``"linear"``: the intervals assume it; ``"soft_l1"`` for outliers).
    reweight : int
        Largest number of noise re-estimations.
    profile : bool or None
        Profile-likelihood intervals; None: with the linear model only.
    max_nfev : int
        Residual evaluations per solve.
    """

    starts: int | None = None
    seed: int = 0
    step: float | None = None
    loss: str = "linear"
    reweight: int = 6
    profile: bool | None = None
    max_nfev: int = 400


@dataclass
class FitResult:
    """What :func:`fit` found (see :mod:`airspring.fit.uncertainty` for the intervals).

    Attributes
    ----------
    problem : Problem
    theta : ndarray
        The solution in the fit's coordinates.
    values : dict
        name -> value [SI].
    suspension : Suspension
        The config with the fitted values.
    sigma : ndarray
        Noise per record channel (``problem.labels``) [record units], given or estimated.
    estimated : ndarray of bool
        Which of ``sigma`` were estimated.
    residuals : ndarray
        Weighted residuals at the solution.
    jacobian : ndarray
        Weighted Jacobian (n, p) at the solution, in the fit's coordinates.
    cost : float
        ``0.5 * sum(residuals^2)``.
    dof : int
        Residuals minus free parameters.
    loglik : float
        Gaussian log-likelihood of the unweighted residuals with ``sigma``.
    aic, bic : float
        ``-2 loglik + 2 k`` and ``-2 loglik + k ln n``, k counting the free parameters and the
        estimated noises.
    uncertainty : Uncertainty or None
        Standard errors, intervals, correlation, warnings (:func:`~airspring.fit.uncertainty.analyse`).
    starts : list of (theta, cost)
        The first solve's end points.
    jacobian_check : float
        Finite-difference check (see the module).
    warnings : list of str
    exact : bool
        Every record channel's r.m.s. residual is at most 1e-10 of its scale (the noise floor): a
        noise-free record the model reproduces (e.g. synthetic). The residual variance is then
        round-off, so the intervals collapse to the values (:func:`~airspring.fit.uncertainty.analyse`).
    model_warnings : list of str
        Where the model cannot describe the records (:mod:`airspring.fit.adequacy`: structured
        residuals, residuals above the given noise, amplitude dependence); also in ``warnings``.
    """

    problem: Problem
    theta: np.ndarray
    values: dict
    suspension: object
    sigma: np.ndarray
    estimated: np.ndarray
    residuals: np.ndarray
    jacobian: np.ndarray
    cost: float
    dof: int
    loglik: float
    aic: float
    bic: float
    uncertainty: object = None
    starts: list = field(default_factory=list)
    jacobian_check: float = float("nan")
    warnings: list = field(default_factory=list)
    name: str = ""
    exact: bool = False
    model_warnings: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`, ``"pipes": {}``):
        ``parameters`` (name -> value, stderr, ci_low, ci_high [SI]), ``correlation``, ``cost``,
        ``aic``, ``bic``, ``dof``, ``model``, ``warnings``."""
        from ..io.results import result_dict

        u = self.uncertainty
        names = list(self.values)

        def num(x):
            return None if x is None or not np.isfinite(x) else float(x)

        params = {n: {"value": self.values[n], "stderr": num(u.stderr[i]), "ci_low": num(u.ci_low[i]),
                      "ci_high": num(u.ci_high[i])} for i, n in enumerate(names)}
        corr = {a: {b: num(u.correlation[i, j]) for j, b in enumerate(names)} for i, a in enumerate(names)}
        return result_dict("fit", {}, parameters=params, correlation=corr, cost=float(self.cost), aic=num(self.aic),
                           bic=num(self.bic), dof=int(self.dof), model=self.problem.model,
                           warnings=list(self.warnings))

    def to_csv(self, path) -> None:
        """Write ``parameter, value, stderr, ci_low, ci_high`` (SI), one row per free parameter,
        atomically."""
        from ..io.results import write_table

        u = self.uncertainty
        names = list(self.values)
        write_table(path, {"parameter": np.array(names, dtype=object),
                           "value": np.array([float(self.values[n]) for n in names]),
                           "stderr": np.asarray(u.stderr, float), "ci_low": np.asarray(u.ci_low, float),
                           "ci_high": np.asarray(u.ci_high, float)})

    def table(self) -> str:
        """The text the command line prints (:func:`airspring.fit.report.summary_text`)."""
        from .report import summary_text

        return summary_text(self).rstrip("\n")

    def plot(self, path=None, *, title=None):
        """Each record against the fit, with its residuals (:func:`airspring.plotting.fit.plot_fit`)."""
        from ..plotting.fit import plot_fit
        from .report import model_curves

        return plot_fit(self, model_curves(self), path, title=title)

    def to_toml(self) -> str:
        """The fitted config (:func:`~airspring.config.toml_writer.suspension_to_toml`)."""
        from ..config.toml_writer import suspension_to_toml

        notes = {}
        for i, n in enumerate(self.values):
            se = self.uncertainty.stderr[i] if self.uncertainty is not None else np.nan
            notes[n] = f"fitted; stderr {se:.3g} (SI)" if np.isfinite(se) else "fitted"
        return suspension_to_toml(self.suspension, comment="fitted by airspring fit", notes=_note_keys(self.suspension, notes))

    def report(self, outdir=None) -> str:
        """The Markdown report (and its plots in ``outdir``): :func:`airspring.fit.report.write_report`."""
        from .report import report_text, write_report

        return write_report(self, outdir) if outdir is not None else report_text(self)


def _note_keys(s, notes: dict) -> dict:
    """Notes keyed as the TOML writer names keys (``pipe.*`` for a config's single ``[pipe]``)."""
    out = {}
    for k, v in notes.items():
        parts = k.split(".")
        if parts[0] == "pipe":
            for p in s.pipes:
                out[f"{p.key}.{parts[1]}" if p.name != "pipe" else f"pipe.{parts[1]}"] = v
        else:
            out[k] = v
    return out


def _exact(problem: Problem, u, floor) -> bool:
    """Whether every record channel's r.m.s. residual ``u`` is at most its noise floor ``floor``
    (1e-10 of the channel's scale): the record is reproduced to round-off."""
    for g in range(len(problem.groups)):
        r = u[problem.group_of == g]
        if r.size and float(np.sqrt(np.mean(r**2))) > floor[g]:
            return False
    return True


def _halton(n: int, d: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    if n <= 0:
        return np.zeros((0, d))
    return qmc.Halton(d, scramble=True, seed=seed).random(n)


def _typical_scale(problem: Problem) -> np.ndarray:
    """A first noise per channel before any estimate: 1 for log and phase channels, a step's
    range for its displacement and pressures, a loop's range for its force."""
    out = []
    for i, ch in problem.groups:
        r = problem.records[i]
        if ch == "x":
            out.append(float(np.ptp(r.x)) or 1.0)
        elif ch in ("ps", "pr"):
            out.append(float(np.ptp(r.pressures[ch])) or 1e3)
        elif ch == "force":
            out.append(float(np.ptp(r.force)) or 1.0)
        else:
            out.append(1.0)
    return np.array(out)


class Weighted:
    """A problem's residuals divided by each channel's noise ``sigma`` (:attr:`Problem.groups`),
    and their batched central-difference Jacobian in the fit's coordinates (step ``step``): all
    ``2 p`` parameter sets of a Jacobian in one call of :meth:`Problem.residuals`."""

    def __init__(self, problem: Problem, sigma, step: float):
        self.problem, self.step = problem, step
        self.w = 1.0 / sigma[problem.group_of]

    def fun(self, theta):
        return self.problem.residuals(theta[None, :])[0] * self.w

    def jac(self, theta, step=None):
        h = self.step if step is None else step
        p = theta.size
        sets = np.concatenate([theta + h * np.eye(p), theta - h * np.eye(p)])
        r = self.problem.residuals(sets) * self.w
        return ((r[:p] - r[p:]) / (2 * h)).T


def least_squares_solve(W: Weighted, x0, *, bounds=None, loss: str = "linear", tol: float = 1e-12,
                        max_nfev: int = 400):
    """The one least-squares solve of the package's fits (:func:`fit`, :func:`~airspring.fit.identification.identify`).

    :func:`scipy.optimize.least_squares`, trust-region reflective, on ``W``'s residuals with its
    batched Jacobian, the variables scaled by the Jacobian's columns.

    Parameters
    ----------
    W : Weighted
        The residuals and their Jacobian.
    x0 : array_like
        The start, in the fit's coordinates (clipped into the bounds).
    bounds : (ndarray, ndarray) or None
        Lower and upper bounds in the fit's coordinates; None: unbounded.
    loss : str
        ``least_squares``'s loss.
    tol : float
        Its ``xtol``, ``ftol`` and ``gtol``.
    max_nfev : int
        Residual evaluations allowed.

    Returns
    -------
    scipy.optimize.OptimizeResult
    """
    from scipy.optimize import least_squares

    x0 = np.asarray(x0, float)
    if bounds is None:
        bounds = (-np.inf, np.inf)
    else:
        lb, ub = bounds
        x0 = np.clip(x0, lb + 1e-12 * (ub - lb), ub - 1e-12 * (ub - lb))
    return least_squares(W.fun, x0, jac=lambda th: W.jac(th), bounds=bounds, x_scale="jac", method="trf",
                         loss=loss, xtol=tol, ftol=tol, gtol=tol, max_nfev=max_nfev)


def _solve(W: Weighted, x0, lb, ub, options: FitOptions):
    return least_squares_solve(W, x0, bounds=(lb, ub), loss=options.loss, max_nfev=options.max_nfev)


@contextmanager
def _quiet():
    """No validity warnings from the many model runs of the search (the model at the solution says
    its notes once, :func:`fit_problem`)."""
    with _warnings_module.catch_warnings():
        _warnings_module.simplefilter("ignore", ValidityWarning)
        yield


def fit_problem(problem: Problem, options: FitOptions = FitOptions(), *, start=None) -> FitResult:
    """Fit a :class:`~airspring.fit.model.Problem` (see :func:`fit`).

    The search runs with one BLAS thread: its linear algebra is on matrices of a few states (a
    linear step response's matrix exponential, a Jacobian of a few columns), where OpenBLAS's
    threads cost more than they give (``scipy.linalg.expm`` of a 5 x 5 matrix: 6-8 ms with the
    default threads on this 2-core machine, 0.03-0.3 ms with one; the step-record fit's linear
    start took 11.5 s, 2.3 s with one thread). SciPy's BLAS is a library of its own, loaded with
    ``scipy.linalg``: it is loaded first, so that the limit finds it.
    """
    import scipy.linalg  # noqa: F401  (its BLAS loaded, for the limit below)
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return _fit_problem(problem, options, start)


def _fit_problem(problem: Problem, options: FitOptions, start) -> FitResult:
    from .uncertainty import analyse, log_likelihood

    step = options.step or (1e-6 if problem.model == "linear" else 1e-3)
    lb = np.array([p.theta_bounds[0] for p in problem.free])
    ub = np.array([p.theta_bounds[1] for p in problem.free])
    given = problem.given_noise()
    estimated = ~np.isfinite(given)
    sigma = np.where(estimated, _typical_scale(problem), given)
    floor = 1e-10 * _typical_scale(problem)
    n_starts = options.starts or (8 if problem.model == "linear" and start is None else 1)
    x0 = problem.start() if start is None else np.asarray(start, float)
    starts = [x0] + list(lb + _halton(n_starts - 1, lb.size, options.seed) * (ub - lb))
    with _quiet():  # the search's many runs: no notes (the solution's are said below)
        W = Weighted(problem, sigma, step)
        ends = []
        for s in starts:
            r = _solve(W, s, lb, ub, options)
            ends.append((r.x, float(r.cost)))
        theta = min(ends, key=lambda e: e[1])[0]
        for _ in range(options.reweight if np.any(estimated) else 0):
            u = problem.residuals(theta[None, :])[0]
            new = sigma.copy()
            for g in np.flatnonzero(estimated):
                m = problem.group_of == g
                new[g] = max(float(np.sqrt(np.mean(u[m] ** 2))), floor[g])
            ratio = np.log(new / sigma)
            change = np.max(np.abs(ratio))
            uniform = np.all(estimated) and np.ptp(ratio) < 1e-12  # every weight scaled alike: same minimum
            sigma = new
            W = Weighted(problem, sigma, step)
            if uniform:
                break
            theta = _solve(W, theta, lb, ub, options).x
            if change < 1e-3:
                break
        res = W.fun(theta)
        J = W.jac(theta)
        J2 = W.jac(theta, 2 * step)
        check = float(np.max(np.abs(J - J2)) / max(np.max(np.abs(J)), 1e-300))
    u = problem.residuals(theta[None, :], memo=False)[0]  # the model at the solution: its validity notes, once
    warnings = []
    if np.any(np.abs(u) >= PENALTY * (1 - 1e-12)):
        warnings.append("the model could not be evaluated at the solution for some records (outside the laws' range, "
                        "or no steady state): check the bounds")
    at_bound = [p.name for p, t, a, b in zip(problem.free, theta, lb, ub) if min(t - a, b - t) < 1e-6 * (b - a)]
    if at_bound:
        warnings.append(f"{', '.join(at_bound)} at a bound: widen --bounds or the data cannot place it")
    best_theta, best = min(ends, key=lambda e: e[1])
    others = [e for e in ends if e[1] <= best * (1 + 1e-3) + 1e-12 and np.max(np.abs(e[0] - best_theta)) > 1e-4]
    if others:
        warnings.append(f"{len(others)} start(s) reached a different solution with the same cost: the records "
                        "do not fix the parameters uniquely")
    if check > 1e-3:
        warnings.append(f"finite-difference Jacobian uncertain: steps h and 2h disagree by {check:.1e} (relative)")
    N, p = problem.n, len(problem.free)
    dof = N - p
    ll = log_likelihood(u, problem.group_of, sigma, estimated)
    k = p + int(estimated.sum())
    result = FitResult(problem=problem, theta=theta, values=problem.values(theta),
                       suspension=problem.suspension_at(theta), sigma=sigma, estimated=estimated, residuals=res,
                       jacobian=J, cost=0.5 * float(res @ res), dof=dof, loglik=ll, aic=-2 * ll + 2 * k,
                       bic=-2 * ll + k * np.log(N), starts=ends, jacobian_check=check, warnings=warnings,
                       exact=_exact(problem, u, floor))
    profile = options.profile if options.profile is not None else problem.model == "linear"
    with _quiet():
        result.uncertainty = analyse(result, W, lb, ub, profile=profile, options=options)
    result.warnings.extend(result.uncertainty.warnings)
    from .adequacy import adequacy_warnings

    result.model_warnings = adequacy_warnings(result)
    result.warnings.extend(result.model_warnings)
    return result


def fit(suspension, records, free, *, bounds: dict | None = None, model: str = "linear",
        options: FitOptions = FitOptions(), steady_options=None) -> FitResult:
    """Fit the named parameters of ``suspension`` to ``records``.

    Parameters
    ----------
    suspension : Suspension
        The config; every parameter not freed keeps its value.
    records : list
        :mod:`airspring.fit.records` records (``read_records``), jointly.
    free : list of str
        Config keys to fit (``spring.volume``, ``pipes.NAME.restriction``, ``pipe.minor_loss``...).
    bounds : dict, optional
        name -> (lo, hi) [SI]; defaults from physics (:func:`~airspring.fit.model.free_parameters`).
    model : {"linear", "nonlinear"}
        ``nonlinear`` starts from the linear model's fit (of the parameters the linear model
        sees: a friction law's keys start from the config's values), then evaluates frequency
        records at their amplitude by the periodic steady state, steps by time marching and
        loops by their periodic steady state.
    options : FitOptions

    Returns
    -------
    FitResult
    """
    params = free_parameters(suspension, free, bounds)
    if model == "nonlinear":
        # the linear model sees a friction law only through its tangent (F_max / x_2 as a
        # stiffness): its keys start from the config's values, the others from the linear fit
        hidden = set(nonlinear_force_keys(suspension))
        seen = [p for p in params if p.name not in hidden]
        start = np.array([float(p.to_theta(p.start)) for p in params])
        if seen:
            lin = Problem(suspension, records, seen, "linear")
            theta = fit_problem(lin, FitOptions(starts=options.starts or 8, seed=options.seed, profile=False)).theta
            where = {p.name: i for i, p in enumerate(params)}
            for p, t in zip(seen, theta):
                start[where[p.name]] = t
        return fit_problem(Problem(suspension, records, params, "nonlinear", steady_options), options, start=start)
    if model != "linear":
        raise InputError(f"--model {model!r}: one of linear, nonlinear")
    return fit_problem(Problem(suspension, records, params, model), options)
