"""What the explorer hands out: the design as TOML (the one writer, exactly what ``airspring``
reads back), the curves as CSV (:func:`airspring.explore.views.curves_csv`) and as a PNG figure."""

from __future__ import annotations

from ..config.toml_writer import suspension_to_toml
from ..model.suspension import Suspension
from .views import VIEWS, ViewData

__all__ = ["design_toml", "curves_png"]


def design_toml(suspension: Suspension) -> str:
    """The design as a config: :func:`airspring.config.toml_writer.suspension_to_toml`."""
    return suspension_to_toml(suspension)


def curves_png(data: dict, title: str = "airspring explore") -> bytes:
    """Every drawable view of ``data`` (name -> ViewData) in one PNG figure [bytes]."""
    from ..plotting.explore import plot_views, png_bytes

    drawn = [(VIEWS[n], d) for n, d in data.items() if isinstance(d, ViewData) and n in VIEWS and (d.curves or d.marks)]
    return png_bytes(plot_views(drawn, title), dpi=90)

