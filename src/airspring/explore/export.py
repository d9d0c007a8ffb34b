"""What the explorer hands out: the design as TOML (the one writer, exactly what ``airspring``
reads back), the curves as CSV (:func:`airspring.explore.views.curves_csv`) and as a PNG figure."""

from __future__ import annotations

import io

from ..io.toml_writer import suspension_to_toml
from ..model.suspension import Suspension
from .views import VIEWS, ViewData

__all__ = ["design_toml", "curves_png"]


def design_toml(suspension: Suspension) -> str:
    """The design as a config: :func:`airspring.io.toml_writer.suspension_to_toml`."""
    return suspension_to_toml(suspension)


def curves_png(data: dict, title: str = "airspring explore") -> bytes:
    """Every drawable view of ``data`` (name -> ViewData) in one PNG figure [bytes]."""
    from matplotlib.figure import Figure

    drawn = [(VIEWS[n], d) for n, d in data.items() if isinstance(d, ViewData) and n in VIEWS and (d.curves or d.marks)]
    cols = 2
    rows = max(1, (len(drawn) + cols - 1) // cols)
    fig = Figure(figsize=(11, 3.2 * rows), layout="constrained")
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
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return buf.getvalue()
