"""The explorer's sweep tab: open a sweep's NetCDF from the browser, a heat map of any variable
over two swept parameters, parallel coordinates with brushing, a click loads a point as the design."""

from __future__ import annotations

import base64
import binascii

import numpy as np

from ..errors import InputError
from ..config.reader import list_presets, load_config
from .design import from_suspension
from .markup import esc
from .sweeps import MAX_SWEEP_BYTES, display_axis, open_sweep

__all__ = ["SweepTab"]


class SweepTab:
    """The sweep tab of one session (``explorer``: the :class:`~.app.Explorer` it loads points into)."""

    def __init__(self, explorer) -> None:
        from bokeh.layouts import column, row
        from bokeh.models import (BoxSelectTool, ColumnDataSource, Div, FileInput,
                                  LinearColorMapper, Select, TapTool)
        from bokeh.plotting import figure

        self.explorer = explorer
        self.table = None
        self.file = FileInput(accept=".nc", css_classes=["sweep-file"])
        self.file.on_change("value", self._opened)
        self.info = Div(disable_math=True, text="Open a sweep's NetCDF (the output of <code>airspring sweep</code>).", name="sweep-info",
                        width=900)
        self.var = Select(title="variable (colour)", options=[], css_classes=["sweep-var"])
        self.x = Select(title="x parameter", options=[], css_classes=["sweep-x"])
        self.y = Select(title="y parameter", options=[], css_classes=["sweep-y"])
        self.pipe = Select(title="pipe", options=[], css_classes=["sweep-pipe"])
        for w in (self.var, self.x, self.y, self.pipe):
            w.on_change("value", lambda attr, old, new: self.draw())
        self.heat_source = ColumnDataSource(data=dict(x=[], y=[], value=[], row=[], alpha=[]), name="sweep-heat")
        self.mapper = LinearColorMapper(palette="Viridis256", low=0, high=1)
        self._scales = (False, False)
        self.heat = self._heat_figure(*self._scales)
        self.heat_source.selected.on_change("indices", self._picked)
        self.lines = ColumnDataSource(data=dict(xs=[], ys=[], alpha=[]), name="sweep-lines")
        self.vertices = ColumnDataSource(data=dict(x=[], y=[], row=[]), name="sweep-vertices")
        self.parallel = figure(title="parallel coordinates (drag a box over an axis to brush)", width=900,
                               height=360, tools="pan,reset", name="fig:sweep-parallel", y_range=(-0.05, 1.05))
        self.parallel.multi_line("xs", "ys", source=self.lines, line_alpha="alpha", color="#1f77b4")
        self.parallel.scatter("x", "y", source=self.vertices, size=3, color="#1f77b4", alpha=0.3)
        box = BoxSelectTool(renderers=[self.parallel.renderers[-1]])
        self.parallel.add_tools(box)
        self.parallel.toolbar.active_drag = box
        self.vertices.selected.on_change("indices", self._brushed)
        self.heat_row = row(self.heat)
        self.layout = column(row(self.file, self.info), row(self.var, self.x, self.y, self.pipe),
                             self.heat_row, self.parallel)
        self._axes = []

    def _heat_figure(self, x_log: bool, y_log: bool):
        """The heat map's figure, with a log or linear x and y axis (Bokeh cannot change an axis's
        type, so a change of scale is a new figure on the same source)."""
        from bokeh.models import ColorBar, HoverTool
        from bokeh.plotting import figure

        fig = figure(title="heat map (click a point to load it as the design)", width=560, height=460,
                     tools="tap,pan,wheel_zoom,reset,save", name="fig:sweep-heat",
                     x_axis_type="log" if x_log else "linear", y_axis_type="log" if y_log else "linear")
        r = fig.scatter("x", "y", source=self.heat_source, marker="square", size=22, alpha="alpha",
                        color={"field": "value", "transform": self.mapper}, line_color=None)
        fig.add_tools(HoverTool(renderers=[r], tooltips=[("x", "@x"), ("y", "@y"), ("value", "@value")]))
        fig.add_layout(ColorBar(color_mapper=self.mapper), "right")
        return fig

    def _opened(self, attr, old, new) -> None:
        text = new[0] if isinstance(new, list) else new
        from bokeh.core.property.descriptors import UnsetValueError

        try:
            name = self.file.filename if isinstance(self.file.filename, str) and self.file.filename else "sweep.nc"
        except UnsetValueError:  # the value may arrive before the name
            name = "sweep.nc"
        try:
            if not isinstance(text, str) or len(text) > MAX_SWEEP_BYTES * 4 // 3 + 4:
                raise InputError(f"{name}: larger than the {MAX_SWEEP_BYTES} bytes allowed")
            try:
                content = base64.b64decode(text, validate=True)
            except (binascii.Error, ValueError):
                raise InputError(f"{name}: the upload is not base64") from None
            self.open(content, name)
        except InputError as exc:
            self.info.text = f"<span class='sweep-error' style='color:#b00020'>{esc(str(exc))}</span>"

    def open(self, content: bytes, name: str) -> None:
        """Show the sweep in ``content`` (a NetCDF's bytes)."""
        self.table = t = open_sweep(content, name)
        self.x.options = self.y.options = t.parameters
        self.var.options, self.pipe.options = t.variables, t.pipes
        self.x.value = t.parameters[0]
        self.y.value = t.parameters[1] if len(t.parameters) > 1 else t.parameters[0]
        self.var.value = "transmissibility_at_transition" if "transmissibility_at_transition" in t.variables \
            else t.variables[0]
        self.pipe.value = t.pipes[-1]
        n = len(t.columns["pipe"]) // max(1, len(t.pipes))
        self.info.text = (f"<span class='sweep-ok'>{esc(name)}: {esc(t.title)}; {n} variants x "
                          f"{len(t.pipes)} pipes, parameters {esc(', '.join(t.parameters))}</span>")
        self.draw()

    def draw(self) -> None:
        t = self.table
        if t is None or not self.var.value or self.pipe.value not in t.pipes:
            return
        rows = t.rows(self.pipe.value)
        c = t.columns
        value = c[self.var.value][rows]
        ax, ay = display_axis(t, self.x.value), display_axis(t, self.y.value)
        if (ax.log, ay.log) != self._scales:
            self._scales = (ax.log, ay.log)
            self.heat = self._heat_figure(*self._scales)
            self.heat_row.children = [self.heat]
        self.heat.xaxis.axis_label = ax.label
        self.heat.yaxis.axis_label = ay.label
        self.heat.title.text = f"{self.var.value} [{t.units.get(self.var.value, '')}], pipe {self.pipe.value} " \
                               f"(click a point to load it as the design)"
        finite = value[np.isfinite(value)]
        if finite.size:
            self.mapper.low, self.mapper.high = float(finite.min()), float(finite.max()) + 1e-300
        self.heat_source.selected.indices = []
        self.heat_source.data = dict(x=(c[self.x.value][rows] * ax.factor).tolist(),
                                     y=(c[self.y.value][rows] * ay.factor).tolist(),
                                     value=np.where(np.isfinite(value), value, np.nan).tolist(),
                                     row=rows.tolist(), alpha=[0.9] * rows.size)
        # parallel coordinates: each parameter and the variable, scaled to [0, 1]
        self._axes = list(t.parameters) + [self.var.value]
        cols = []
        for a in self._axes:
            v = c[a][rows].astype(float)
            lo, hi = np.nanmin(v), np.nanmax(v)
            cols.append((v - lo) / (hi - lo) if hi > lo else np.full_like(v, 0.5))
        M = np.array(cols).T  # (rows, axes)
        xs = list(range(len(self._axes)))
        self.lines.data = dict(xs=[xs] * rows.size, ys=np.nan_to_num(M, nan=0.0).tolist(), alpha=[0.5] * rows.size)
        self.vertices.data = dict(x=np.tile(xs, rows.size).tolist(), y=np.nan_to_num(M, nan=0.0).ravel().tolist(),
                                  row=np.repeat(np.arange(rows.size), len(xs)).tolist())
        from bokeh.models import FixedTicker

        self.parallel.xaxis.ticker = FixedTicker(ticks=xs)
        labels = {}
        for i, a in enumerate(self._axes):
            d = display_axis(t, a)
            v = c[a][rows].astype(float) * d.factor
            labels[i] = f"{a} [{np.nanmin(v):.3g} to {np.nanmax(v):.3g} {d.unit}]"
        self.parallel.xaxis.major_label_overrides = labels

    def _brushed(self, attr, old, new) -> None:
        rows = self.vertices.data["row"]
        n = len(self.lines.data["alpha"])
        chosen = {rows[i] for i in new}
        alpha = [0.9 if (not chosen or k in chosen) else 0.05 for k in range(n)]
        self.lines.data = dict(self.lines.data, alpha=alpha)
        self.heat_source.data = dict(self.heat_source.data, alpha=[0.9 if (not chosen or k in chosen) else 0.15
                                                                   for k in range(n)])

    def _picked(self, attr, old, new) -> None:
        if not new or self.table is None:
            return
        row = self.heat_source.data["row"][new[0]]
        t = self.table
        base = load_config(t.base) if t.base in list_presets() else self.explorer.suspension
        try:
            s = t.design_at(row, base)
        except InputError as exc:
            self.info.text = f"<span style='color:#b00020'>{esc(str(exc))}</span>"
            return
        values = ", ".join(f"{p} = {t.columns[p][row]:.6g} {t.units.get(p, '')}" for p in t.parameters)
        self.explorer.set_design(from_suspension(s), message=f"loaded from the sweep: {values}")
        self.info.text = f"<span class='sweep-loaded'>loaded as the design: {esc(values)}</span>"
