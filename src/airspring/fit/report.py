"""What a fit says: a plain-text summary, and a Markdown report with plots (records against the
fit, residuals, confidence ellipses of correlated pairs)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .records import FrequencyRecord, StepRecord

__all__ = ["summary_text", "report_text", "write_report"]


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


def _model_curves(res):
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
    is correlated above 0.5, ``ellipses.png`` into ``outdir``; returns the report's path."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from ..io.files import atomic_path, atomic_write

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    curves = _model_curves(res)
    figs = []
    n = len(curves)
    fig, axes = plt.subplots(2, n, figsize=(4.5 * n, 6.5), squeeze=False)
    for j, (r, model, pieces) in enumerate(curves):
        top, bottom = axes[0, j], axes[1, j]
        if isinstance(r, FrequencyRecord):
            top.loglog(r.frequency, np.abs(r.response), "o", ms=3, label="record")
            top.loglog(r.frequency, np.abs(model), "-", label="fit")
            top.set_ylabel("|k| [N/m]" if r.kind == "stiffness" else "|X/Y| [-]")
            bottom.semilogx(r.frequency, pieces[0], "o", ms=3, label="log |model/record|")
            bottom.semilogx(r.frequency, pieces[1], "s", ms=3, label="phase [rad]")
            bottom.set_xlabel("frequency [Hz]")
        elif isinstance(r, StepRecord):
            top.plot(r.time, r.x * 1e3, ".", ms=2, label="record")
            top.plot(r.time, model * 1e3, "-", label="fit")
            top.set_ylabel("x [mm]")
            bottom.plot(r.time, pieces[0] * 1e3, ".", ms=2, label="residual [mm]")
            bottom.set_xlabel("time [s]")
        else:
            top.bar(["f_n", "xi"], [pieces[0][0], pieces[1][0]])
            top.set_ylabel("log(model/record)")
        top.set_title(r.source[-40:], fontsize=8)
        top.legend(fontsize=7)
        bottom.legend(fontsize=7)
        bottom.axhline(0, color="k", lw=0.5)
    fig.tight_layout()
    with atomic_path(out / "fit.png") as p:
        fig.savefig(p, format="png", dpi=110)
    plt.close(fig)
    figs.append("fit.png")
    pairs = _correlated(res, 0.5)
    if pairs:
        fig, axes = plt.subplots(1, len(pairs), figsize=(4.2 * len(pairs), 4), squeeze=False)
        t = np.linspace(0, 2 * np.pi, 200)
        for ax, (i, j) in zip(axes[0], pairs):
            C = res.uncertainty.covariance[np.ix_([i, j], [i, j])]
            w, V = np.linalg.eigh(C)
            r95 = math.sqrt(5.991)  # chi^2 with 2 dof, 95 %
            e = (V @ (np.sqrt(np.maximum(w, 0))[:, None] * np.vstack([np.cos(t), np.sin(t)]))) * r95
            qi, qj = res.problem.free[i], res.problem.free[j]
            x = qi.from_theta(res.theta[i] + e[0])
            y = qj.from_theta(res.theta[j] + e[1])
            ax.plot(x, y)
            ax.plot([res.values[qi.name]], [res.values[qj.name]], "k+")
            ax.set_xlabel(qi.name)
            ax.set_ylabel(qj.name)
            ax.set_title(f"95 % region, correlation {res.uncertainty.correlation[i, j]:+.2f}", fontsize=8)
        fig.tight_layout()
        with atomic_path(out / "ellipses.png") as p:
            fig.savefig(p, format="png", dpi=110)
        plt.close(fig)
        figs.append("ellipses.png")
    path = out / "report.md"
    with atomic_write(path) as fh:
        fh.write(report_text(res, comparison, figs))
    return str(path)


def _correlated(res, limit):
    c = res.uncertainty.correlation
    p = c.shape[0]
    return [(i, j) for i in range(p) for j in range(i + 1, p) if np.isfinite(c[i, j]) and abs(c[i, j]) > limit][:4]
