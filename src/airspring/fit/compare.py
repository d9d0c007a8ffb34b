"""Which physics the records support: the same records fitted with model variants, compared by
their residuals and information criteria.

Each variant is a config (``laminar`` against ``pipe`` with inertance, with and without heat
transfer...); the free parameters that a variant has are fitted, the others named in a note.
AIC and BIC are those of :class:`~airspring.fit.solve.FitResult` (the Gaussian likelihood with
every record channel's noise estimated, so the variants' likelihoods are comparable). The variant
of least AIC is the one the data supports; it is said to be clearly so when the next is more than
:data:`CLEAR_DELTA` above it (Burnham and Anderson's rule of thumb), else the data cannot tell.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import InputError

__all__ = ["Comparison", "compare_variants", "compare_results", "CLEAR_DELTA"]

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
    return Comparison(rows, verdict, list(notes))


def compare_variants(base, variants, records, free, bounds_text, model: str) -> Comparison:
    """Fit ``records`` with every variant ``(name, Suspension)`` and compare with ``base`` (a
    :class:`~airspring.fit.solve.FitResult` of the same records)."""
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
            raise InputError(f"--compare {name}: none of the free parameters ({', '.join(free)}) is a parameter of it")
        bounds = parse_bounds([b for b in bounds_text or () if b.partition("=")[0].strip() in keep], s)
        r = fit(s, records, keep, bounds=bounds, model=model)
        r.name = name
        results[name] = r
    return compare_results(results, notes)
