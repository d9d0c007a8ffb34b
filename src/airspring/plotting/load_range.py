"""The load-range figure: f_n, damping ratio and peak |X/Y| against the sprung mass, one line per
pipe, and the transmissibility curves across the load range, a panel per pipe."""

from __future__ import annotations

import numpy as np

from .common import log_frequency_axis, pipe_colors, save

__all__ = ["plot_load_range"]


def plot_load_range(res, path=None, *, title=None):
    """Figure of a :class:`~airspring.analysis.load_range.LoadRangeResult`; returns (fig, axes) with
    axes ``(top, bottom)``: the three trends, then one curve panel per pipe."""
    import matplotlib
    from matplotlib.figure import Figure

    n = len(res.pipes)
    ncol = max(3, min(n, 4))
    nrow_curves = -(-n // ncol)
    fig = Figure(figsize=(3.3 * ncol, 3.0 * (1 + nrow_curves) + 0.4), layout="constrained")
    top_fig, bottom_fig = fig.subfigures(2, 1, height_ratios=[1, nrow_curves])
    top = top_fig.subplots(1, 3)
    colors = pipe_colors(n)
    for i, p in enumerate(res.pipes):
        for ax, y in zip(top, (res.f_n[i], res.damping_ratio[i], res.peak_transmissibility[i])):
            ax.plot(res.mass, np.where(np.isfinite(y), y, np.nan), "o-", color=colors[i], lw=1.3, ms=3, label=p)
    for ax, label in zip(top, ("f_n [Hz]", "damping ratio [-]", "peak |X/Y| [-]")):
        ax.set_xlabel("sprung mass [kg]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    top[0].legend(fontsize=8)
    bottom = bottom_fig.subplots(nrow_curves, ncol, squeeze=False, sharex=True, sharey=True).ravel()
    cmap = matplotlib.colormaps["plasma"]
    shades = [cmap(x) for x in np.linspace(0.0, 0.85, res.mass.size)]
    for i, p in enumerate(res.pipes):
        ax = bottom[i]
        for j, M in enumerate(res.mass):
            lab = f"{M:g} kg" if j in (0, res.mass.size - 1) or res.mass.size <= 5 else None
            ax.plot(res.frequency, np.abs(res.transmissibility[i, j]), color=shades[j], lw=1.0, label=lab)
        ax.set_yscale("log")
        log_frequency_axis(ax)
        ax.set_title(p, fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in bottom[n:]:
        ax.set_visible(False)
    bottom[0].set_ylabel("|X/Y| [-]")
    bottom[0].legend(fontsize=7, title="sprung mass", title_fontsize=7)
    if title:
        fig.suptitle(title)
    if path is not None:
        save(fig, path)
    return fig, (top, bottom[:n])
