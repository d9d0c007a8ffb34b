"""What a fit says: a plain-text summary, and a Markdown report with plots (records against the
fit, residuals, confidence ellipses of correlated pairs)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .records import FrequencyRecord, LoopRecord, StepRecord

__all__ = ["summary_text", "report_text", "write_report", "model_curves"]


def _rows(res):
    u = res.uncertainty
    out = []
    for i, name in enumerate(res.values):
        prof = u.profile.get(name)
        ptxt = "" if prof is None else " / ".join("-" if x is None else f"{x:.6g}" for x in prof)
        out.append((name, f"{res.values[name]:.8g}", f"{u.stderr[i]:.3g}", f"{u.ci_low[i]:.6g}", f"{u.ci_high[i]:.6g}", ptxt))
    return out


def summary_text(res, comparison=None) -> str:
    """The parameters with standard errors and 95 % intervals, the fit's figures and warnings."""
    from ..io.tables import text_table

    head = ("parameter", "value [SI]", "stderr", "95% low", "95% high", "profile 95%")
    lines = [f"fit ({res.problem.model} model): {len(res.problem.records)} record(s), {res.problem.n} residuals, "
             f"{len(res.values)} free parameter(s)", text_table(_rows(res), head).rstrip("\n"),
             f"cost {res.cost:.6g}, dof {res.dof}, AIC {res.aic:.2f}, BIC {res.bic:.2f}; "
             f"finite-difference check {res.jacobian_check:.1e}"]
    for label, s, est in zip(res.problem.labels, res.sigma, res.estimated):
        lines.append(f"  noise {label}: {s:.3g}{' (estimated)' if est else ''}")
    if comparison is not None:
        lines.append("compare: " + comparison.verdict)
        for r in comparison.rows:
            lines.append(f"  {r[0]}: AIC {r[4]:.2f} (d {r[6]:.2f}), BIC {r[5]:.2f}, cost {r[3]:.6g}")
        lines += [f"  note: {n}" for n in comparison.notes]
    lines += [f"warning: {w}" for w in res.warnings]
    return "\n".join(lines) + "\n"


def model_curves(res):
    """Per record: (record, model values) reconstructed from the unweighted residuals."""
    prob = res.problem
    u = prob.residuals(res.theta[None, :])[0]
    out, col = [], 0
    for r in prob.records:
        chans = prob._channels(r)
        pieces = []
        for _, n in chans:
            pieces.append(u[col:col + n])
            col += n
        if isinstance(r, FrequencyRecord):
            out.append((r, r.response * np.exp(pieces[0] + 1j * pieces[1]), pieces))
        elif isinstance(r, StepRecord):
            out.append((r, r.x + pieces[0], pieces))
        elif isinstance(r, LoopRecord):
            out.append((r, r.force + pieces[0], pieces))
        else:
            out.append((r, (r.natural_frequency * math.exp(pieces[0][0]), r.damping_ratio * math.exp(pieces[1][0])), pieces))
    return out


def report_text(res, comparison=None, figures=()) -> str:
    """The Markdown report (``figures``: file names to link)."""
    u = res.uncertainty
    names = list(res.values)
    lines = [f"# Fit: {res.name or 'config'}", "",
             f"{res.problem.model} model; {len(res.problem.records)} record(s), {res.problem.n} residuals, "
             f"{len(names)} free parameter(s); cost {res.cost:.6g}, dof {res.dof}, AIC {res.aic:.2f}, BIC {res.bic:.2f}.",
             "", "| parameter | value [SI] | stderr | 95 % low | 95 % high | profile 95 % |", "|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join(r) + " |" for r in _rows(res)]
    lines += ["", "## Correlation", "", "| | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for i, a in enumerate(names):
        lines.append(f"| {a} | " + " | ".join(f"{u.correlation[i, j]:+.3f}" for j in range(len(names))) + " |")
    lines += ["", "## Records and noise", ""]
    for label, s, est in zip(res.problem.labels, res.sigma, res.estimated):
        lines.append(f"- {label}: noise {s:.3g} ({'estimated from the residuals' if est else 'given'})")
    lines.append(f"- finite-difference Jacobian: steps h and 2h agree to {res.jacobian_check:.1e} (relative)")
    if comparison is not None:
        lines += ["", "## Which physics", "", comparison.markdown()]
    if res.warnings:
        lines += ["", "## Warnings", ""] + [f"- {w}" for w in res.warnings]
    if figures:
        lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figures]
    return "\n".join(lines) + "\n"


def write_report(res, outdir, comparison=None) -> str:
    """Write ``report.md``, ``fit.png`` (records against the fit, residuals) and, where a pair
    is correlated above 0.5, ``ellipses.png`` into ``outdir``; returns the report's path. The
    figures are drawn by :mod:`airspring.plotting.fit`."""
    from ..io.files import atomic_write
    from ..plotting.fit import correlated_pairs, plot_fit, plot_fit_ellipses

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    figs = []
    plot_fit(res, model_curves(res), out / "fit.png")
    figs.append("fit.png")
    pairs = correlated_pairs(res, 0.5)
    if pairs:
        plot_fit_ellipses(res, pairs, out / "ellipses.png")
        figs.append("ellipses.png")
    path = out / "report.md"
    with atomic_write(path) as fh:
        fh.write(report_text(res, comparison, figs))
    return str(path)
