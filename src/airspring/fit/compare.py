"""Which physics the records support: the same records fitted with model variants, compared by
their residuals and information criteria.

Each variant is a config (``laminar`` against ``pipe`` with inertance, with and without heat
transfer...); the free parameters that a variant has are fitted, the others named in a note.
AIC and BIC are those of :class:`~airspring.fit.solve.FitResult` (the Gaussian likelihood with
every record channel's noise estimated, so the variants' likelihoods are comparable). The variant
of least AIC is the one the data supports; it is said to be clearly so when the next is more than
:data:`CLEAR_DELTA` above it (Burnham and Anderson's rule of thumb), else the data cannot tell;
the verdict says where BIC (which penalizes a parameter by ``ln n`` instead of 2) disagrees.

Whether a force element is needed (``--without spring.friction``): the same config without the
element (:func:`without_element`) is a variant; its free parameters are the others (none: the
config's values are evaluated as they are, :func:`evaluate_fixed`, with every channel's noise
still estimated, so the likelihoods compare). The element is needed when the config with it is
the variant the data supports.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import InputError

__all__ = ["Comparison", "compare_variants", "compare_results", "without_element", "evaluate_fixed", "CLEAR_DELTA"]

#: AIC difference above which a variant is clearly better [-].
CLEAR_DELTA = 10.0


@dataclass
class Comparison:
    """Rows ``(name, k, n, cost, aic, bic, delta_aic, delta_bic)``, best (least AIC) first."""

    rows: list
    verdict: str
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"variants": [dict(zip(("name", "parameters", "residuals", "cost", "aic", "bic", "delta_aic",
                                       "delta_bic"), r)) for r in self.rows],
                "verdict": self.verdict, "notes": list(self.notes)}

    def markdown(self) -> str:
        lines = ["| variant | free parameters | residuals | cost | AIC | BIC | dAIC | dBIC |", "|---|---|---|---|---|---|---|---|"]
        for r in self.rows:
            lines.append(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.6g} | {r[4]:.2f} | {r[5]:.2f} | {r[6]:.2f} | {r[7]:.2f} |")
        return "\n".join(lines + ["", self.verdict] + [f"- {n}" for n in self.notes]) + "\n"


def compare_results(results: dict, notes=()) -> Comparison:
    """Compare fits by name (:class:`~airspring.fit.solve.FitResult`) of the same records."""
    if not results:
        raise InputError("nothing to compare")
    n = {r.problem.n for r in results.values()}
    if len(n) != 1:
        raise InputError("the variants were fitted to different records; compare fits of the same records")
    a0 = min(r.aic for r in results.values())
    b0 = min(r.bic for r in results.values())
    rows = sorted(((name, len(r.values), r.problem.n, r.cost, r.aic, r.bic, r.aic - a0, r.bic - b0)
                   for name, r in results.items()), key=lambda row: row[4])
    if len(rows) == 1:
        verdict = f"only {rows[0][0]} was fitted"
    else:
        gap = rows[1][6]
        verdict = (f"the data supports {rows[0][0]} (AIC {gap:.1f} below {rows[1][0]})" if gap > CLEAR_DELTA else
                   f"the data cannot tell {rows[0][0]} from {rows[1][0]} (AIC {gap:.1f} apart, <= {CLEAR_DELTA:g})")
        best_bic = min(rows, key=lambda row: row[5])
        if best_bic[0] != rows[0][0]:
            verdict += f"; BIC prefers {best_bic[0]} ({rows[0][7]:.1f} below {rows[0][0]})"
        else:
            verdict += f"; BIC agrees ({min(r[7] for r in rows[1:]):.1f} below the next)"
    return Comparison(rows, verdict, list(notes))


def without_element(suspension, key: str):
    """``suspension`` without its force element ``key`` (``"spring.friction"``, ``"spring.rubber"``).

    Raises
    ------
    InputError
        If it has no such element (naming the ones it has).
    """
    key = key.strip()
    if not any(f.key == key for f in suspension.forces):
        raise InputError(f"--without {key!r}: the config has no [{key}]; its force elements: "
                         f"{', '.join(f.key for f in suspension.forces) or 'none'}")
    return suspension.replace(forces=tuple(f for f in suspension.forces if f.key != key))


def evaluate_fixed(suspension, records, model: str = "linear", *, name: str = ""):
    """A :class:`~airspring.fit.solve.FitResult` of ``records`` with no free parameter: the
    residuals of ``suspension`` as it is, every record channel's noise estimated (maximum
    likelihood, ``sigma_g^2 = RSS_g / n_g``) or given, its log-likelihood, AIC and BIC (k counting
    the estimated noises); no intervals."""
    import warnings

    import numpy as np

    from ..errors import ValidityWarning
    from .model import Problem
    from .solve import FitResult
    from .uncertainty import Uncertainty, log_likelihood

    prob = Problem(suspension, records, [], model)
    with warnings.catch_warnings():  # as in the fit's search: the model's notes are not the point here
        warnings.simplefilter("ignore", ValidityWarning)
        u = prob.residuals(np.zeros((1, 0)))[0]
    given = prob.given_noise()
    estimated = ~np.isfinite(given)
    sigma = given.copy()
    for g in np.flatnonzero(estimated):
        r = u[prob.group_of == g]
        sigma[g] = max(float(np.sqrt(np.mean(r**2))), 1e-300)
    w = u / sigma[prob.group_of]
    ll = log_likelihood(u, prob.group_of, sigma, estimated)
    k = int(estimated.sum())
    empty = np.zeros(0)
    res = FitResult(problem=prob, theta=empty, values={}, suspension=suspension, sigma=sigma, estimated=estimated,
                    residuals=w, jacobian=np.zeros((prob.n, 0)), cost=0.5 * float(w @ w), dof=prob.n, loglik=ll,
                    aic=-2 * ll + 2 * k, bic=-2 * ll + k * np.log(prob.n), name=name,
                    uncertainty=Uncertainty(empty, empty, empty, np.zeros((0, 0)), np.zeros((0, 0))))
    return res


def compare_variants(base, variants, records, free, bounds_text, model: str) -> Comparison:
    """Fit ``records`` with every variant ``(name, Suspension)`` and compare with ``base`` (a
    :class:`~airspring.fit.solve.FitResult` of the same records). A variant that has none of the
    free parameters is evaluated at its values (:func:`evaluate_fixed`)."""
    from .model import parse_bounds
    from .solve import fit

    results = {base.name or "config": base}
    notes = []
    for name, s in variants:
        keep = []
        for key in free:
            try:
                s.kind_of(key)
                s.parameter(key)
                keep.append(key)
            except InputError:
                if any(b.startswith(key + "=") for b in bounds_text or ()):
                    keep.append(key)
                else:
                    notes.append(f"{name}: {key} is not a parameter of this variant; not fitted")
        if not keep:
            notes.append(f"{name}: none of the free parameters is a parameter of it: evaluated at its values")
            r = evaluate_fixed(s, records, model, name=name)
            results[name] = r
            continue
        bounds = parse_bounds([b for b in bounds_text or () if b.partition("=")[0].strip() in keep], s)
        r = fit(s, records, keep, bounds=bounds, model=model)
        r.name = name
        results[name] = r
    return compare_results(results, notes)
