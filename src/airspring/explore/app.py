"""The explorer's Bokeh document: controls for every key of the design, the registered views
(:mod:`.views`), pins to compare designs, downloads, and the sweep tab (:mod:`.sweep_tab`).

Every control edits a key of the design (:mod:`.design`); each change rebuilds the suspension
through the config reader, so an invalid value shows the reader's message beside its control and
the views keep the last valid curves. The page's URL carries the design (its query string).
"""

from __future__ import annotations

import base64
import math
import re
import time

import numpy as np

from ..errors import InputError
from ..model.linear import LinearModel
from ..model.suspension import Suspension
from ..units import to_si
from . import design as designs
from .export import curves_png, design_toml
from .markup import esc as _esc, join as _join, tag as _tag
from .network import sync_toggles, valve_states_html
from .views import LOAD_RANGE_FACTORS, VIEWS, Settings, ViewData, compute_all, curves_csv, default_fmax, nonlinear_overlay

__all__ = ["Explorer", "make_document", "css_class"]

#: Line colours per pipe (Bokeh's Category10).
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
          "#17becf")
#: The most designs pinned at once.
MAX_PINS = 6
#: The settings controls: name -> (label, kind, default text, limits for counts).
SETTINGS = {
    "fmin": ("lowest frequency [Hz]", "frequency", "0.1 Hz"),
    "fmax": ("highest frequency [Hz]", "frequency", "10 Hz"),
    "points": ("points per linear curve", "count", "200"),
    "amplitude": ("stiffness, Carding ampl. [m]", "length", "5 mm"),
    "base_amplitude": ("base (road) amplitude [m]", "length", "1.5 mm"),
    "carding_frequency": ("Carding frequency [Hz]", "frequency", "1 Hz"),
    "step_size": ("step size [m]", "length", "10 mm"),
    "step_duration": ("step duration [s]", "time", "6 s"),
    "mass_low": ("load range from [kg]", "mass", ""),  # empty: LOAD_RANGE_FACTORS x load.mass
    "mass_high": ("load range to [kg]", "mass", ""),
    "overlay_points": ("nonlinear points", "count", "60"),
}
_COUNTS = {"points": (10, 2000), "overlay_points": (5, 200)}
#: Settings that may be empty (then the design decides: the load range around load.mass).
_OPTIONAL = {"mass_low": f"{LOAD_RANGE_FACTORS[0]:g} x load.mass", "mass_high": f"{LOAD_RANGE_FACTORS[1]:g} x load.mass"}
#: Dash patterns of the pins, one per pin (the pins are grey; the legend names each).
PIN_DASHES = ("dashed", "dotted", "dotdash", "dashdot")

_DOWNLOAD_JS = """
const d = source.data;
if (!d.name || !d.name.length) { return; }
const bin = atob(d.b64[0]);
const bytes = new Uint8Array(bin.length);
for (let i = 0; i < bin.length; i++) { bytes[i] = bin.charCodeAt(i); }
const a = document.createElement("a");
a.href = URL.createObjectURL(new Blob([bytes], {type: d.mime[0]}));
a.download = d.name[0];
document.body.appendChild(a);
a.click();
a.remove();
"""
_URL_JS = """
const q = source.data.q[0] || "";
window.history.replaceState(null, "", window.location.pathname + (q ? "?" + q : ""));
"""


def css_class(key: str) -> str:
    """The CSS class of a key's control (``ctl-spring-height``): letters, digits and dashes."""
    return "ctl-" + re.sub(r"[^A-Za-z0-9]+", "-", key).strip("-")


def _settings_from(texts: dict) -> tuple[Settings | None, dict]:
    """Settings from the settings controls' texts; ``(None, {name: message})`` where one is invalid."""
    values, errors = {}, {}
    for name, (label, kind, _) in SETTINGS.items():
        text = texts.get(name, "")
        if name in _OPTIONAL and not (text or "").strip():
            values[name] = None
            continue
        try:
            if kind == "count":
                lo, hi = _COUNTS[name]
                if not re.fullmatch(r"\s*\d{1,6}\s*", text or "") or not lo <= int(text) <= hi:
                    raise InputError(f"{name} = {text!r}: must be a whole number in [{lo}, {hi}]")
                values[name] = int(text)
            else:
                v = to_si(text, kind, name=name)
                if not (math.isfinite(v) and v > 0):
                    raise InputError(f"{name} = {text!r}: must be > 0")
                values[name] = v
        except InputError as exc:
            errors[name] = str(exc)
    if not errors:
        if values["fmin"] >= values["fmax"]:
            errors["fmax"] = f"fmax = {texts['fmax']!r}: must be above fmin = {texts['fmin']!r}"
        if None not in (values["mass_low"], values["mass_high"]) and values["mass_low"] >= values["mass_high"]:
            errors["mass_high"] = f"mass range: {texts['mass_high']!r} must be above {texts['mass_low']!r}"
    if errors:
        return None, errors
    return Settings(fmin=values["fmin"], fmax=values["fmax"], points=values["points"], amplitude=values["amplitude"],
                    base_amplitude=values["base_amplitude"], carding_frequency=values["carding_frequency"],
                    step_size=values["step_size"], step_duration=values["step_duration"],
                    mass_range=(values["mass_low"], values["mass_high"]),
                    overlay_points=values["overlay_points"]), {}


def _keys(design: dict) -> list | None:
    """The keys of the controls of a design (its fields, then keys no schema has); None when the
    design has no shape (a key that names no table)."""
    try:
        fs = [f.key for f in designs.fields(designs.to_data(design))]
    except InputError:
        return None
    return fs + [k for k in design if k not in set(fs)]


def linear_limit_html(s: Suspension) -> str:
    """The note that the linear numbers are the zero-amplitude limit, for each pipe whose flow law's
    conductance depends on the amplitude (:func:`~airspring.diagnostics.linear_notes.small_amplitude_notes`;
    empty for laminar laws and a closed spring), as escaped HTML below the summary."""
    from ..diagnostics.linear_notes import small_amplitude_notes

    notes = small_amplitude_notes(s, advice="for a real amplitude run the nonlinear overlay")
    return _join([_tag("p", "NOTE: " + n.message, cls="linear-limit") for n in notes], sep="")


def quarter_summary_html(s: Suspension) -> str:
    """A quarter car's numbers per pipe as an HTML table: its body and wheel-hop modes
    (:class:`~airspring.model.linear_quarter_car.QuarterCarLinear`), the air spring's K and K_S."""
    from ..model.linear_quarter_car import QuarterCarLinear

    def num(x, fmt=".5g"):
        return "-" if x is None else format(float(x), fmt)
    rows = []
    for v in s.variants():
        try:
            q = QuarterCarLinear.from_suspension(v)
        except (InputError, np.linalg.LinAlgError) as exc:
            rows.append(f"<tr><td>{_esc(v.name)}</td><td colspan=6>{_esc(exc)}</td></tr>")
            continue
        rows.append(f"<tr data-pipe='{_esc(v.name)}'><td>{_esc(v.name)}</td><td class='f_body'>{num(q.body_frequency)}"
                    f"</td><td>{num(q.body_damping_ratio, '.4g')}</td><td class='f_wheel'>{num(q.wheel_frequency)}</td>"
                    f"<td>{num(q.wheel_damping_ratio, '.4g')}</td><td>{num(q.spring.K, '.5g')}</td>"
                    f"<td>{num(q.spring.K_S, '.5g')}</td></tr>")
    head = ("<tr><th>pipe</th><th>f_body [Hz]</th><th>body damping ratio</th><th>f_wheel [Hz]</th>"
            "<th>wheel-hop damping ratio</th><th>K [N/m]</th><th>K_S [N/m]</th></tr>")
    return (f"<table class='summary quarter-car'><caption style='text-align:left'>the quarter car "
            f"(linear): body and wheel-hop modes; K, K_S: the air spring alone</caption>{head}{''.join(rows)}</table>"
            + linear_limit_html(s))


def summary_html(s: Suspension) -> str:
    """The linear model's numbers per pipe as an HTML table (f_n, damping, transition point); a
    quarter car's: :func:`quarter_summary_html`."""
    if s.is_quarter_car:
        return quarter_summary_html(s)
    rows = []
    for v in s.variants():
        try:
            lm = LinearModel.from_suspension(v)
        except InputError as exc:
            rows.append(f"<tr><td>{_esc(v.name)}</td><td colspan=6>{_esc(exc)}</td></tr>")
            continue

        def num(x, fmt=".5g"):
            return "-" if x is None else format(float(x), fmt)
        rows.append(f"<tr data-pipe='{_esc(v.name)}'><td>{_esc(v.name)}</td><td>{num(lm.natural_frequency)}</td>"
                    f"<td>{num(lm.damping_ratio, '.4g')}</td><td class='f_transition'>{num(lm.transition_frequency)}"
                    f"</td><td>{num(lm.transmissibility_at_transition, '.5g')}</td><td>{num(lm.K, '.5g')}</td>"
                    f"<td>{num(lm.K_S, '.5g')}</td></tr>")
    head = ("<tr><th>pipe</th><th>f_n [Hz]</th><th>damping ratio</th><th>f_tr [Hz]</th><th>|X/Y|_tr</th>"
            "<th>K [N/m]</th><th>K_S [N/m]</th></tr>")
    return f"<table class='summary'>{head}{''.join(rows)}</table>" + linear_limit_html(s) + valve_states_html(s)


class Explorer:
    """One browser session: the design, its controls, the views and what they draw.

    Parameters
    ----------
    base : Suspension
        The design the session starts from (the CONFIG given to ``airspring explore``).
    arguments : dict
        The page request's query arguments (a design carried by a link), ``{key: [bytes]}``.
    """

    def __init__(self, base: Suspension, arguments: dict | None = None) -> None:
        from bokeh.layouts import column, row
        from bokeh.models import Button, CheckboxGroup, ColumnDataSource, CustomJS, Div, TabPanel, Tabs, TextInput

        self.base = base
        self.suspension = base  # the last valid design's suspension
        self.data: dict = {}
        self.overlay: dict = {}
        self.pins: list = []
        self.timings: dict = {}
        self.base_design = designs.from_suspension(base)
        self.valid_design = dict(self.base_design)
        self.design, message = designs.apply_link(self.base_design, arguments or {})
        self._quiet = False  # set while the app itself changes a control's value
        self.status = Div(disable_math=True, text="", name="status", css_classes=["status"], width=900)
        self.summary = Div(disable_math=True, text="", name="summary", width=900)
        self.download = ColumnDataSource(data={"name": [], "mime": [], "b64": []}, name="download")
        self.download.js_on_change("data", CustomJS(args={"source": self.download}, code=_DOWNLOAD_JS))
        self.url = ColumnDataSource(data={"q": [""]}, name="url")
        self.url.js_on_change("data", CustomJS(args={"source": self.url}, code=_URL_JS))

        self.setting_inputs, self.setting_errors = {}, {}
        for name, (label, _, default) in SETTINGS.items():
            w = TextInput(title=label, value=default, width=165, css_classes=[css_class("set." + name)],
                          placeholder=_OPTIONAL.get(name, ""))
            w.on_change("value", lambda attr, old, new: None if self._quiet else self.refresh())
            self.setting_inputs[name] = w
            self.setting_errors[name] = Div(disable_math=True, text="", css_classes=["error", css_class("err.set." + name)], width=165,
                                            styles={"color": "#b00020"}, visible=False)
        self._fmax_auto = SETTINGS["fmax"][2]  # the band's top follows the design until the user sets it
        self.settings = Settings()
        self.tables = CheckboxGroup(labels=list(designs.OPTIONAL_TABLES.values()), css_classes=["tables"],
                                    active=[i for i, t in enumerate(designs.OPTIONAL_TABLES)
                                            if t in designs.tables(self.design)])
        self.tables.on_change("active", lambda attr, old, new: None if self._quiet else self.set_tables(new))
        self.toml_reason = Div(disable_math=True, text="", name="toml-reason", css_classes=["toml-reason"], width=260,
                               styles={"color": "#b00020"}, visible=False)

        self.controls = column(name="controls", width=300)
        self.inputs: dict = {}
        self.errors: dict = {}
        buttons, self.buttons = [], {}
        for label, action, cls in (("Nonlinear overlay (harmonic balance)", self.run_overlay, "btn-overlay"),
                                   ("Pin this design", self.pin, "btn-pin"), ("Clear pins", self.clear_pins, "btn-clear"),
                                   ("Download TOML", self.send_toml, "btn-toml"),
                                   ("Download CSV", self.send_csv, "btn-csv"), ("Download PNG", self.send_png, "btn-png")):
            b = Button(label=label, css_classes=[cls], width=260)
            b.on_click(action)
            buttons.append(b)
            self.buttons[cls] = b
            if cls == "btn-toml":
                buttons.append(self.toml_reason)
        self.figures = self._figures()
        cells = [column(self.setting_inputs[n], self.setting_errors[n]) for n in SETTINGS]
        settings = column([Div(disable_math=True, text="<b>Settings</b>")] + [row(cells[i:i + 6]) for i in range(0, len(cells), 6)],
                          name="settings")
        views = column([settings, self.status, self.summary] + self.figures["layout"])
        tables = column(Div(disable_math=True, text="<b>Tables</b> (tick to add, untick to remove)"), self.tables)
        design_tab = row(column(buttons + [tables, self.controls]), views)
        from .sweep_tab import SweepTab

        self.sweep = SweepTab(self)
        self.layout = Tabs(tabs=[TabPanel(child=design_tab, title="Design"),
                                 TabPanel(child=self.sweep.layout, title="Sweep")])
        self._build_controls()
        self.refresh(message)

    # -- controls ------------------------------------------------------------------------------
    def _build_controls(self) -> None:
        from bokeh.models import Div, TextInput

        from .network import is_valve_key, valve_toggle

        try:
            data = designs.to_data(self.design)
        except InputError:
            data = designs.to_data(designs.from_suspension(self.suspension))
        fs = designs.fields(data)
        known = {f.key for f in fs}
        extra = [k for k in self.design if k not in known]  # keys no schema has: shown, so the error is seen
        if _keys(self.design) is None:
            fs, extra = designs.fields(data), []
        children, self.inputs, self.errors, self.toggles = [], {}, {}, {}
        section = None
        for key, f in [(f.key, f) for f in fs] + [(k, None) for k in extra]:
            sec = f.section if f is not None else key.rpartition(".")[0]
            if sec != section:
                children.append(Div(disable_math=True, text=f"<b>[{_esc(sec)}]</b>"))
                section = sec
            name = f.name if f is not None else key.rpartition(".")[2]
            unit = f" [{f.unit}]" if f is not None and f.unit else ""
            hint = "" if f is None else "required" if f.required else "" if f.default is None \
                else f"default {f.default}"
            w = TextInput(title=f"{name}{unit}", value=self.design.get(key, ""), placeholder=hint,
                          width=280, css_classes=[css_class(key)], description=f.doc if f is not None and f.doc else None)
            w.on_change("value", lambda attr, old, new, key=key: None if self._quiet else self.set_key(key, new))
            if is_valve_key(key):  # a network's valve: an open/closed toggle above its box (a factor: typed)
                self.toggles[key] = valve_toggle(self, key, css_class("toggle." + key))
                children.append(self.toggles[key])
            err = Div(disable_math=True, text="", css_classes=["error", css_class("err." + key)], width=280, name=f"err:{key}",
                      styles={"color": "#b00020"})
            self.inputs[key], self.errors[key] = w, err
            children += [w, err]
        self.controls.children = children
        self._fields = list(self.inputs)

    def set_key(self, key: str, text: str) -> None:
        """A control changed: the design's key takes its text (a law's key: the table's keys become
        the new law's, :func:`.design.change`), and everything follows."""
        self.design = designs.change(self.design, key, text)
        self.refresh()

    def set_tables(self, active: list) -> None:
        """The tables' boxes changed: add the ticked optional tables, remove the unticked ones."""
        names = list(designs.OPTIONAL_TABLES)
        want = {names[i] for i in active}
        d = self.design
        for t in names:
            if t in want and t not in designs.tables(d):
                d = designs.add_table(d, t)
            elif t not in want and t in designs.tables(d):
                d = designs.remove_table(d, t)
        self.design = d
        self._build_controls()
        self.refresh()

    def set_design(self, design: dict, message: str | None = None) -> None:
        """Load another design (a sweep's point) into the controls."""
        self.design = dict(design)
        self._build_controls()
        self.refresh(message)

    def _sync_tables(self) -> None:
        active = [i for i, t in enumerate(designs.OPTIONAL_TABLES) if t in designs.tables(self.design)]
        if self.tables.active != active:
            self._quiet = True
            try:
                self.tables.active = active
            finally:
                self._quiet = False

    def _follow_fmax(self, s: Suspension) -> None:
        """The band's top follows the design (a quarter car's wheel hop in view) while the user
        has not set it."""
        w = self.setting_inputs["fmax"]
        if w.value.strip() != self._fmax_auto:
            return
        auto = f"{default_fmax(s):g} Hz"
        if auto != w.value:
            self._quiet = True
            try:
                w.value = auto
            finally:
                self._quiet = False
        self._fmax_auto = auto

    # -- recompute and draw ---------------------------------------------------------------------
    def refresh(self, message: str | None = None) -> None:
        """Validate the design and the settings; on success recompute and redraw every view,
        otherwise show the messages and keep the last valid curves."""
        started = time.perf_counter()
        s, error, key = designs.build(self.design)
        self._sync_tables()
        sync_toggles(self)
        if s is not None:
            self._follow_fmax(s)
        settings, serrors = _settings_from({n: w.value for n, w in self.setting_inputs.items()})
        for n, d in self.setting_errors.items():
            d.text = _esc(serrors.get(n, ""))
            d.visible = bool(d.text)
        toml = self.buttons["btn-toml"]
        toml.disabled = error is not None
        self.toml_reason.text = ("" if error is None else "Download TOML is off until the design is valid: "
                                 + _esc(error))
        self.toml_reason.visible = error is not None
        shape_changed = _keys(self.design) not in (None, self._fields)
        if shape_changed:  # a law changed: its keys are other keys
            self._build_controls()
        for k, d in self.errors.items():
            d.text = _esc(error) if k == key else ""
        notes = [message] if message else []
        if error is not None:
            self.status.text = (f"<span class='design-error' style='color:#b00020'>invalid design: {_esc(error)}"
                                "</span> (the curves are the last valid design's)")
            return
        if settings is None:
            self.status.text = "<span style='color:#b00020'>invalid settings (see the settings column)</span>"
            return
        self.settings = settings
        if s != self.suspension:
            self.overlay = {}  # computed for another design
        self.suspension = s
        self.valid_design = dict(self.design)  # the design of the curves drawn (a pin's label)
        t0 = time.perf_counter()
        self.data = compute_all(s, settings)
        self.timings["compute_s"] = time.perf_counter() - t0
        self.summary.text = summary_html(s)
        self.url.data = {"q": [designs.to_query(self.design, self.base_design)]}
        self.draw()
        self.timings["refresh_s"] = time.perf_counter() - started
        self.status.text = (f"<span class='design-ok'>design valid: {len(s.variants())} pipe(s); linear views "
                            f"computed in {self.timings['compute_s'] * 1e3:.0f} ms</span>"
                            + "".join(f"<br>{_esc(n)}" for n in notes))

    def _figures(self) -> dict:
        from bokeh.models import ColumnDataSource, Div, HoverTool, Legend, TapTool
        from bokeh.plotting import figure
        from bokeh.events import Tap

        out: dict = {"layout": [], "sources": {}}
        self._legends: dict = {}
        shared = None
        for name, view in VIEWS.items():
            kw = {"x_axis_type": "log" if view.x_log else "linear", "y_axis_type": "log" if view.y_log else "linear"}
            if view.group == "frequency" and shared is not None:
                kw["x_range"] = shared.x_range
            fig = figure(title=view.title, width=1010, height=300, x_axis_label=view.x_label,
                         y_axis_label=view.y_label, name=f"fig:{name}", tools="pan,wheel_zoom,box_zoom,reset,save",
                         **kw)
            if view.group == "frequency" and shared is None:
                shared = fig
            src = {k: ColumnDataSource(data=dict(xs=[], ys=[], color=[], label=[], dash=[]), name=f"{k}:{name}")
                   for k in ("lines", "overlay", "pinned")}
            pinned = fig.multi_line("xs", "ys", source=src["pinned"], color="color", line_width=1.5,
                                    line_dash="dash")
            lines = fig.multi_line("xs", "ys", source=src["lines"], color="color", line_width=2, line_dash="dash")
            over = fig.multi_line("xs", "ys", source=src["overlay"], color="color", line_width=2.5,
                                  line_dash="dashdot")
            src["marks"] = ColumnDataSource(data=dict(x=[], y=[], label=[], color=[]), name=f"marks:{name}")
            src["flags"] = ColumnDataSource(data=dict(x=[], y=[], kind=[], message=[]), name=f"flags:{name}")
            m = fig.scatter("x", "y", source=src["marks"], size=9, color="color", line_color="black")
            fl = fig.scatter("x", "y", source=src["flags"], size=11, marker="x", color="#b00020", line_width=2)
            fig.add_tools(HoverTool(renderers=[m], tooltips=[("", "@label"), ("x", "@x"), ("y", "@y")]),
                          HoverTool(renderers=[pinned, over], tooltips=[("", "@label")]),
                          HoverTool(renderers=[fl], tooltips=[("validity", "@message")]))
            legend = Legend(items=[], location="top_left", label_text_font_size="8pt", spacing=0, padding=4,
                            label_height=12, glyph_height=12, name=f"legend:{name}")
            fig.add_layout(legend, "right")  # beside the plot: it hides no curve (items set by draw)
            self._legends[name] = (legend, lines, pinned)
            if view.group == "frequency":  # a click on a frequency sets the Carding loop's frequency
                fig.add_tools(TapTool())
                fig.on_event(Tap, self._tap_frequency)
            note = Div(disable_math=True, text="", name=f"note:{name}", width=1010, css_classes=[f"note-{name}"])
            out["sources"][name] = (fig, src, note)
            out["layout"] += [fig, note]
        return out

    def _tap_frequency(self, event) -> None:
        if event.x is not None and event.x > 0:
            self.setting_inputs["carding_frequency"].value = f"{event.x:.4g} Hz"

    def _lines(self, curves, colors) -> dict:
        d = dict(xs=[], ys=[], color=[], label=[], dash=[])
        for c in curves:
            y = np.asarray(c.y, float)
            d["xs"].append(np.asarray(c.x, float).tolist())
            d["ys"].append(np.where(np.isfinite(y), y, np.nan).tolist())
            d["color"].append(colors.get(c.group, "#444444"))
            d["label"].append(c.label)
            d["dash"].append(c.dash)
        return d

    def _legend(self, name: str, src: dict) -> None:
        """The legend of a view: an entry per curve, and one per pin (its label says what it was)."""
        from bokeh.models import LegendItem

        legend, lines, pinned = self._legends[name]
        items = [LegendItem(label=label, renderers=[lines], index=i) for i, label in enumerate(src["lines"].data["label"])]
        seen = set()
        for i, label in enumerate(src["pinned"].data["label"]):
            if label not in seen:
                seen.add(label)
                items.append(LegendItem(label=label, renderers=[pinned], index=i))
        legend.items = items
        legend.visible = bool(items)

    def draw(self) -> None:
        """Put the view data, the overlay and the pins into the figures' sources."""
        colors = {v.name: COLORS[i % len(COLORS)] for i, v in enumerate(self.suspension.variants())}
        for name, (fig, src, note) in self.figures["sources"].items():
            d = self.data.get(name)
            texts = []
            fig.title.text = d.title if isinstance(d, ViewData) and d.title else VIEWS[name].title
            if isinstance(d, ViewData):
                src["lines"].data = self._lines(d.curves, colors)
                src["marks"].data = dict(x=[m.x for m in d.marks], y=[m.y for m in d.marks],
                                         label=[m.label for m in d.marks],
                                         color=[colors.get(m.group, "#000000") for m in d.marks])
                src["flags"].data = dict(x=[f.x for f in d.flags], y=[f.y for f in d.flags],
                                         kind=[f.kind for f in d.flags], message=[f.message for f in d.flags])
                texts += d.notes
                if d.flags:
                    kinds = sorted({f.kind for f in d.flags})
                    texts.append(f"validity flags (red x, hover for the message): {', '.join(kinds)} at "
                                 f"{len(d.flags)} point(s) (linear model at the settings' amplitude)")
            else:
                for k in ("lines", "marks", "flags"):
                    src[k].data = {c: [] for c in src[k].data}
                texts.append(_tag("b", d, cls="unavailable") if d else "")
            o = self.overlay.get(name)
            if isinstance(o, ViewData):
                src["overlay"].data = self._lines(o.curves, colors)
                texts += [f"nonlinear: {n}" for n in o.notes]
                if o.flags:
                    src["flags"].data = {k: list(v) + [getattr(f, k) for f in o.flags]
                                         for k, v in src["flags"].data.items()}
            else:
                src["overlay"].data = dict(xs=[], ys=[], color=[], label=[], dash=[])
                if isinstance(o, str):
                    texts.append(o)
            pinned = [c for i, (label, pdata) in enumerate(self.pins) if isinstance(pdata.get(name), ViewData)
                      for c in pdata[name].curves]
            src["pinned"].data = self._lines(pinned, {c.group: c.group for c in pinned})
            self._legend(name, src)
            note.text = _join(texts)  # each text escaped; only the page's own tags (Html) kept

    # -- actions -------------------------------------------------------------------------------
    def run_overlay(self) -> None:
        """The nonlinear model (harmonic balance) at the settings' amplitudes, overlaid."""
        t0 = time.perf_counter()
        self.overlay = nonlinear_overlay(self.suspension, self.settings)
        self.timings["overlay_s"] = time.perf_counter() - t0
        self.draw()
        self.status.text = (f"<span class='overlay-done'>nonlinear overlay ({self.settings.overlay_points} points) "
                            f"computed in {self.timings['overlay_s']:.2f} s</span>")

    def pin(self) -> None:
        """Keep the current curves (grey, a dash pattern per pin) to compare the next design with;
        the legend names each pin by what its design changed from the starting one."""
        self._pin_count = getattr(self, "_pin_count", 0) + 1
        self.pins = (self.pins + [(f"pin {self._pin_count}", self._relabel(self._pin_count))])[-MAX_PINS:]
        self.draw()

    def pin_label(self, k: int) -> str:
        """``pin k: KEY = TEXT, ...`` (the keys that differ from the starting design)."""
        d = self.valid_design
        changed = [f"{key} = {text or '(default)'}" for key, text in d.items() if self.base_design.get(key, "") != text]
        changed += [f"no {key}" for key in sorted(designs.tables(self.base_design) - designs.tables(d))]
        what = ", ".join(changed) or "the starting design"
        return f"pin {k}: " + (what if len(what) <= 48 else what[:47] + "...")

    def _relabel(self, k: int) -> dict:
        out, label = {}, self.pin_label(k)
        grey, dash = ("#7f7f7f", "#b0b0b0")[(k - 1) // len(PIN_DASHES) % 2], PIN_DASHES[(k - 1) % len(PIN_DASHES)]
        for name, d in self.data.items():
            if isinstance(d, ViewData):
                out[name] = ViewData(curves=[type(c)(label, c.x, c.y, grey, dash) for c in d.curves])
        return out

    def clear_pins(self) -> None:
        self.pins, self._pin_count = [], 0
        self.draw()

    def _send(self, name: str, mime: str, content: bytes) -> None:
        self.download.data = {"name": [name], "mime": [mime], "b64": [base64.b64encode(content).decode("ascii")]}

    def send_toml(self) -> None:
        """Download the design as TOML (what ``airspring`` reads back); refused (the button is
        disabled, the reason beside it) while the design is invalid."""
        if designs.build(self.design)[1] is not None:
            return
        self._send("design.toml", "application/toml", design_toml(self.suspension).encode("utf-8"))

    def send_csv(self) -> None:
        self._send("curves.csv", "text/csv", curves_csv({**self.data, **{f"{k} (nonlinear)": v for k, v in
                                                                          self.overlay.items()}}).encode("utf-8"))

    def send_png(self) -> None:
        self._send("curves.png", "image/png", curves_png(self.data))


def disable_math(layout) -> None:
    """Turn off TeX typesetting in every text model under ``layout`` (a Div's ``$$...$$`` would
    otherwise be typeset, and a design's text can hold it)."""
    from bokeh.models import Markup

    for m in layout.select({"type": Markup}):
        m.disable_math = True


def make_document(doc, base: Suspension) -> Explorer:
    """Build a session's document (Bokeh's application handler calls this)."""
    request = getattr(doc.session_context, "request", None)
    arguments = getattr(request, "arguments", None) or {}
    ex = Explorer(base, arguments)
    doc.add_root(ex.layout)
    for model in (ex.download, ex.url):  # drawn by nothing: roots, so the page has them and their callbacks
        doc.add_root(model)
    disable_math(ex.layout)  # every Div is made with disable_math=True; this catches any other text model
    doc.title = "airspring explore"
    return ex
