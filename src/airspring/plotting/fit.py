"""Figures of a fit (:class:`airspring.fit.solve.FitResult`): the records against the fit with
their residuals, and the 95 % confidence ellipses of correlated pairs. Drawn on
:class:`matplotlib.figure.Figure` (no pyplot state, no backend set)."""

from __future__ import annotations

import math

import numpy as np

from .common import finish_figure, new_figure

__all__ = ["plot_fit", "plot_fit_ellipses", "correlated_pairs"]


def plot_fit(res, curves, path=None, *, title=None):
    """Each record (a column) against the fit above, its residuals below. ``curves``: per record
    ``(record, model values, residual pieces)`` (:func:`airspring.fit.report.model_curves`).
    Returns ``(fig, axes)``; saves to ``path`` if given."""
    from ..fit.records import FrequencyRecord, LoopRecord, StepRecord

    n = len(curves)
    fig = new_figure(figsize=(4.5 * n, 6.5), layout="tight")
    axes = fig.subplots(2, n, squeeze=False)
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
        elif isinstance(r, LoopRecord):
            o = np.argsort(r.phase)
            top.plot(r.height * 1e3, r.force, ".", ms=2, label="record")
            top.plot(r.height[o] * 1e3, model[o], "-", label="fit")
            top.set_ylabel("force [N]")
            top.set_xlabel("height [mm]")
            bottom.plot(np.degrees(r.phase[o]), pieces[0][o], ".", ms=2, label="residual [N]")
            bottom.set_xlabel("phase [deg]")
        else:
            top.bar(["f_n", "damping_ratio"], [pieces[0][0], pieces[1][0]])
            top.set_ylabel("log(model/record)")
        top.set_title(r.source[-40:], fontsize=8)
        top.legend(fontsize=7)
        bottom.legend(fontsize=7)
        bottom.axhline(0, color="k", lw=0.5)
    return finish_figure(fig, path, title), axes


def correlated_pairs(res, limit: float = 0.5) -> list:
    """The index pairs (at most 4) of fitted parameters correlated above ``limit``."""
    c = res.uncertainty.correlation
    p = c.shape[0]
    return [(i, j) for i in range(p) for j in range(i + 1, p) if np.isfinite(c[i, j]) and abs(c[i, j]) > limit][:4]


def plot_fit_ellipses(res, pairs, path=None, *, title=None):
    """The 95 % confidence region of each pair of ``pairs`` (:func:`correlated_pairs`) of the fit
    ``res``. Returns ``(fig, axes)``; saves to ``path`` if given."""
    fig = new_figure(figsize=(4.2 * len(pairs), 4), layout="tight")
    axes = fig.subplots(1, len(pairs), squeeze=False)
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
    return finish_figure(fig, path, title), axes
