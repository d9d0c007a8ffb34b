"""The quarter car's trade-off chart (:class:`airspring.design.tradeoff.Tradeoff`): comfort against
road holding for every design (grey) and the Pareto front (coloured by RMS travel), the reference
designs (the base, the switching design's pipes) and the chosen design."""

from __future__ import annotations

import numpy as np

from .common import save

__all__ = ["plot_tradeoff"]


def plot_tradeoff(t, path=None, *, title=None):
    """Trade-off chart of a Tradeoff ``t``; returns ``(fig, ax)`` and saves a PNG (atomically) if
    ``path`` is given. ``title`` (default the spec's title) goes above the figure."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6.4), layout="constrained")
    ax = fig.add_subplot()
    v = t.values
    ok = np.isfinite(v["comfort"])
    ax.scatter(v["road_holding"][ok], v["comfort"][ok], s=6, color="0.8", label="designs", zorder=1)
    f = t.front
    sc = ax.scatter(v["road_holding"][f], v["comfort"][f], c=v["travel"][f] * 1e3, s=28, cmap="viridis",
                    edgecolors="k", linewidths=0.3, label="Pareto front", zorder=3)
    fig.colorbar(sc, ax=ax, label="RMS travel [mm]")
    for k, (label, m) in enumerate(t.marked):
        ax.scatter([m["road_holding"]], [m["comfort"]], marker="s", s=46, facecolors="none",
                   edgecolors=f"C{k % 10}", linewidths=1.4, zorder=4, label=label.replace("`", ""))
    if t.chosen is not None:
        c = t.chosen
        ax.scatter([v["road_holding"][c]], [v["comfort"][c]], marker="*", s=260, color="red", edgecolors="k",
                   zorder=5, label=f"chosen ({v['travel'][c] * 1e3:.3g} mm RMS travel)")
    tr = t.spec.tradeoff
    ax.set_xlabel("road holding: RMS dynamic tyre load / static tyre load [-]")
    ax.set_ylabel("comfort: Wk-weighted RMS body acceleration [m/s^2]")
    ax.grid(True, alpha=0.3)
    # below the axes, not over the designs (the front and the grey cloud fill the corners)
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="outside lower center", ncols=2)
    ax.set_title(f"ISO 8608 class {tr.road_class} at {tr.speed:g} m/s, linear quarter car: {t.front.size} of "
                 f"{t.n_designs} designs on the front of {', '.join(t.objectives)}", fontsize=9)
    fig.suptitle(title if title is not None else (t.spec.title or t.spec.source), fontsize=10)
    if path is not None:
        save(fig, path)
    return fig, ax
