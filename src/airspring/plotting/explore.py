"""The explorer's figure (:func:`airspring.explore.export.curves_png`): every drawable view in one
figure. Drawn on :class:`matplotlib.figure.Figure` (no pyplot state, no backend set)."""

from __future__ import annotations

import io

from .common import new_figure

__all__ = ["plot_views", "png_bytes"]


def plot_views(drawn, title: str = "airspring explore"):
    """One panel per ``(view, data)`` of ``drawn`` (a view's axes and scales, the data's curves and
    marks), two columns. Returns the figure."""
    cols = 2
    rows = max(1, (len(drawn) + cols - 1) // cols)
    fig = new_figure(figsize=(11, 3.2 * rows), layout="constrained")
    fig.suptitle(title)
    for i, (view, d) in enumerate(drawn):
        ax = fig.add_subplot(rows, cols, i + 1)
        for c in d.curves:
            ax.plot(c.x, c.y, linestyle={"dashed": "--", "dotted": ":"}.get(c.dash, "-"), label=c.label)
        for m in d.marks:
            ax.plot([m.x], [m.y], "o", color="k", markersize=4)
        if view.x_log:
            ax.set_xscale("log")
        if view.y_log:
            ax.set_yscale("log")
        ax.set(title=d.title or view.title, xlabel=view.x_label, ylabel=view.y_label)
        if d.curves and len(d.curves) <= 12:
            ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the axes, over no curve
    return fig


def png_bytes(fig, *, dpi: int = 90) -> bytes:
    """``fig`` as PNG [bytes]."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()
