"""A :class:`~airspring.report.build.DesignReport` as one self-contained HTML page.

Nothing is loaded from anywhere: the style is inline, every figure is a PNG in a ``data:`` URI
(drawn by the result's own ``plot``), there is no script, and the page's Content-Security-Policy
forbids any other source (``default-src 'none'``). Everything that comes from the config (its
text, title, pipe names, values, the notes and error messages that quote them) is text, escaped
by :func:`airspring.explore.markup.esc`; the page's own markup is built around escaped parts only.
"""

from __future__ import annotations

import base64
import datetime
import math
import tomllib

import numpy as np

from .. import __version__
from ..explore.markup import Html, esc, join, tag
__all__ = ["render", "figure_img", "html_table", "linear_peak_notes", "CSP", "SECTIONS"]

#: The sections of a report, in order: key -> title.
SECTIONS = {
    "config": "Configuration", "linear": "Linear model", "static": "Static stiffness",
    "stiffness": "Dynamic stiffness", "transmissibility": "Transmissibility", "step": "Step response",
    "quarter_car": "Quarter car on a road", "levelling": "Levelling valve: a load step",
    "validity": "Validity notes",
}

#: The page's Content-Security-Policy: no script, no request; images only from ``data:`` URIs.
CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'; base-uri 'none'; form-action 'none'"

_STYLE = """
body { font-family: sans-serif; margin: 2em auto; max-width: 72em; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .6em 0; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .2em .5em; text-align: left; vertical-align: top; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f6f6f6; padding: .6em; overflow-x: auto; font-size: .85em; }
img.figure { max-width: 100%; height: auto; display: block; margin: .6em 0; }
.skipped { color: #8a5a00; } .note { color: #7a2200; } .meta { color: #555; font-size: .9em; }
nav ul { columns: 3; } summary { font-weight: bold; margin: .6em 0; cursor: pointer; }
"""


def figure_img(fig, alt: str, *, dpi: int = 100) -> Html:
    """``fig`` (a matplotlib Figure) as an ``<img>`` of its PNG in a ``data:`` URI."""
    from ..plotting.explore import png_bytes

    data = base64.b64encode(png_bytes(fig, dpi=dpi)).decode("ascii")
    return Html(f"<img class='figure' alt='{esc(alt)}' src='data:image/png;base64,{data}'>")


def _cell(v) -> Html:
    if isinstance(v, Html):
        return Html(f"<td>{v}</td>")
    if isinstance(v, (float, np.floating)) and not isinstance(v, bool):
        return Html(f"<td class='num'>{esc(format(float(v), '.6g') if math.isfinite(v) else '-')}</td>")
    return tag("td", "-" if v is None else v)


def html_table(rows, header) -> Html:
    """A ``<table>`` of ``rows`` (lists of cells: numbers to 6 significant digits, None as ``-``,
    anything else escaped text) under ``header``."""
    head = "".join(tag("th", h) for h in header)
    body = "".join("<tr>" + "".join(_cell(c) for c in r) + "</tr>" for r in rows)
    return Html(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")


def _pre(text) -> Html:
    return tag("pre", text)


def _plot(res, alt: str) -> Html:
    out = res.plot()
    return figure_img(out[0] if isinstance(out, tuple) else out, alt)


def _flatten(data: dict, prefix: str = "") -> list:
    rows = []
    for k, v in data.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            rows += _flatten(v, key + ".")
        else:
            rows.append([key, v if isinstance(v, str) else str(v).lower() if isinstance(v, bool) else str(v)])
    return rows


# --- sections ------------------------------------------------------------------------------------
def _config(rep) -> Html:
    from ..config.toml_writer import suspension_to_toml

    parts = [Html(f"<details open><summary>As given: {esc(rep.label)}</summary>{_pre(rep.text)}</details>"),
             Html("<details open><summary>Resolved values</summary>")]
    try:
        resolved = tomllib.loads(suspension_to_toml(rep.suspension))
        parts += [tag("p", "Every value the analyses use, defaults filled in, with its unit "
                           "(the config writer's text: it reads back as the same suspension)."),
                  html_table(_flatten(resolved), ["key", "value"])]
    except Exception as exc:  # noqa: BLE001 - the page shows what it could not resolve, never fails
        parts.append(tag("p", f"not resolved: {exc}", "skipped"))
    return join(parts + [Html("</details>")], "")


def _linear(sec) -> Html:
    res = sec.result
    rows = []
    for p, r in zip(res.pipes, res.rows):
        rows.append([p, r.get("f_n"), r.get("damping_ratio"), r.get("K"), r.get("K_S"), r.get("f_transition")]
                    + ([r.get("f_body"), r.get("damping_ratio_body"), r.get("f_wheel")] if res.quarter else []))
    head = ["pipe", "f_n [Hz]", "damping ratio xi [-]", "K, static [N/m]", "K_S, closed spring [N/m]", "f_tr [Hz]"]
    if res.quarter:
        head += ["quarter car f_body [Hz]", "xi body [-]", "f_wheel [Hz]"]
    parts = [tag("p", "The linear model at the static point (airspring linear): natural frequency and damping "
                      "ratio of the body mode, static and closed-spring stiffness, transition frequency."),
             html_table(rows, head)]
    three = sec.extra.get("three_element")
    if three:
        parts += [tag("h3", "Three-element equivalent"),
                  tag("p", "A spring K in parallel with a Maxwell branch (spring K_m in series with damper c_m): "
                           "k(s) = K + K_m s / (s + K_m/c_m). Exact: the closed form of eq. (24); otherwise the "
                           "elements matching k(0), k(infinity) and the damping of slow motion."),
                  html_table([[t.pipe, t.K, t.K_m, t.c_m, t.relaxation_time, t.peak_loss_frequency,
                               "yes" if t.exact else "no"] for t in three],
                             ["pipe", "K [N/m]", "K_m [N/m]", "c_m [N s/m]", "c_m/K_m [s]",
                              "largest loss angle at [Hz]", "exact"])]
    elif sec.extra.get("three_element_skipped"):
        parts.append(tag("p", "three-element equivalent not computed: " + sec.extra["three_element_skipped"], "skipped"))
    parts += [tag("h3", "Every linear quantity"), _pre(res.table())]
    return join(parts, "")


def _static(sec) -> Html:
    res = sec.result
    slow, closed = res.slopes()
    rows = [["slow (pressures equalized)", slow, res.tangents.get("K")],
            ["closed (no flow)", closed, res.tangents.get("K_S")]]
    return join([tag("p", "Force against height at rest with the static air mass: slow (the pipes equalize the "
                          "pressures) and closed (no flow). Their slopes at z0 are the static stiffness K and the "
                          "closed-spring stiffness K_S."),
                 _plot(res, "static force-height characteristic"),
                 html_table(rows, ["curve", "-dF/dz at z0 [N/m]", "linear model [N/m]"])], "")


def _frequency(sec) -> Html:
    res = sec.result
    rows = []
    for i, p in enumerate(res.pipes):
        mag, lin = res.magnitude[i], np.abs(res.linear[i])
        k = int(np.nanargmax(mag)) if np.any(np.isfinite(mag)) else None
        j = int(np.argmax(lin))
        rows.append([p, None if k is None else float(mag[k]), None if k is None else float(res.frequency[k]),
                     float(lin[j]), float(res.frequency[j]), float(np.nanmax(res.phase_deg[i]))])
    what = "|k| [N/m]" if res.kind == "stiffness" else "|X/Y| [-]"
    amp = f" at amplitude {res.amplitude * 1e3:.4g} mm" if res.amplitude else ""
    text = (f"{res.model.capitalize()} model{amp}, {res.frequency.size} frequencies "
            f"{res.frequency.min():.4g}-{res.frequency.max():.4g} Hz (airspring {res.kind}); dashed: the linear model.")
    parts = [tag("p", text), _plot(res, f"{res.kind} Bode plot"),
             html_table(rows, ["pipe", f"largest {what}", "at [Hz]", f"linear: largest {what}", "at [Hz]",
                               "largest phase [deg]"])]
    parts += [tag("p", note, "note") for note in linear_peak_notes(res)]
    if res.failures:
        parts.append(tag("p", f"{len(res.failures)} points failed: " + "; ".join(str(x) for x in res.failures[:10]),
                         "skipped"))
    return join(parts, "")


def linear_peak_notes(res, *, ratio: float = 1.5) -> list[str]:
    """Notes for the pipes whose linear (dashed) curve peaks where the amplitude's steady state does not.

    The linear model is the zero-amplitude limit; an air-column or pipe resonance it shows can be
    damped away at the figure's amplitude by the flow law's amplitude-dependent losses. For each
    pipe whose linear peak ``|lin|`` exceeds ``ratio`` times the steady state's magnitude at that
    frequency (linear interpolation on the grid), the note gives both, so a reader of the figure
    does not take the dashed peak for the spring's behaviour at that amplitude.
    """
    out = []
    f = np.asarray(res.frequency, float)
    for i, p in enumerate(res.pipes):
        lin, mag = np.abs(np.asarray(res.linear[i])), np.asarray(res.magnitude[i], float)
        ok = np.isfinite(mag)
        if ok.sum() < 2 or not np.any(np.isfinite(lin)):
            continue
        j = int(np.nanargmax(lin))
        there = float(np.interp(f[j], f[ok], mag[ok]))
        if there > 0 and lin[j] > ratio * there:
            amp = f" at {res.amplitude * 1e3:.4g} mm" if res.amplitude else ""
            unit = " N/m" if getattr(res, "kind", "") == "stiffness" else ""
            out.append(f"Pipe {p}: the dashed linear model peaks at {lin[j]:.4g}{unit} at {f[j]:.4g} Hz; the "
                       f"{res.model} steady state{amp} gives {there:.4g}{unit} there ({lin[j] / there:.3g} times less). "
                       "The linear model is the zero-amplitude limit: at this amplitude the flow's losses "
                       "damp that peak, so it is not the spring's behaviour here.")
    return out


def _step(sec) -> Html:
    res = sec.result
    return join([tag("p", f"A base step of {res.size * 1e3:.4g} mm ({res.model} model; airspring step); f_n and "
                          f"damping ratio by logarithmic decrement, of the {res.mode}."),
                 _plot(res, "step response"), _pre(res.table())], "")


def _road(sec) -> Html:
    res = sec.result
    return join([tag("p", "The quarter car over a generated ISO 8608 road (airspring road): ISO 2631 Wk-weighted RMS "
                          "body acceleration, RMS travel, RMS dynamic tyre load over the static one."),
                 _plot(res, "quarter car road run"), _pre(res.table())], "")


def _level(sec) -> Html:
    res = sec.result
    run = res.runs[0]
    return join([tag("p", f"The sprung mass steps by {run.load:+.4g} kg to {run.mass:.4g} kg at t = 0 and the "
                          "levelling valve restores the ride height (airspring level)."),
                 _plot(res, "levelling run"), _pre(res.table())], "")


def _validity(rep) -> Html:
    from ..diagnostics.validity import NOTE_KINDS

    parts = [tag("p", "What qualifies the results above: where a run left the model's validity (pipe-flow regime, "
                      "stroke, the chambers' heat exchange) and what a linear result leaves out.")]
    rows = []
    for key, sec in rep.sections.items():
        if key in ("config", "validity"):
            continue
        kinds = {n.message: n.kind for n in sec.validity}
        for msg in sec.notes:
            rows.append([SECTIONS[key], "note" if kinds.get(msg) in NOTE_KINDS else "warning", msg])
        if sec.skipped:
            rows.append([SECTIONS[key], "not computed", sec.skipped])
    parts.append(html_table(rows, ["section", "kind", "note"]) if rows else tag("p", "No notes: every run stayed "
                                                                                   "inside the model's validity."))
    return join(parts, "")


_RENDER = {"linear": _linear, "static": _static, "stiffness": _frequency, "transmissibility": _frequency,
           "step": _step, "quarter_car": _road, "levelling": _level}


def _section(rep, key: str) -> Html:
    sec = rep.sections.get(key)
    if key == "config":
        body = _config(rep)
    elif key == "validity":
        body = _validity(rep)
    elif sec is None or sec.result is None:
        body = tag("p", sec.skipped if sec is not None else "not computed", "skipped")
    else:
        body = _RENDER[key](sec)
        if sec.notes:
            body = join([body, tag("p", f"{len(sec.notes)} validity note{'s' if len(sec.notes) != 1 else ''}: "
                                        "see Validity notes.", "note")], "")
    return Html(f"<section id='{key}'>{tag('h2', SECTIONS[key])}{body}</section>")


def render(rep) -> str:
    """The report's HTML page (see the module)."""
    title = rep.title or rep.label
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    o = rep.options
    meta = (f"{rep.label}; airspring {__version__}, {now}; frequency responses and step: {o.model} model; "
            f"pipes: {', '.join(v.name for v in rep.suspension.variants())}")
    nav = "".join(f"<li><a href='#{k}'>{esc(t)}</a></li>" for k, t in SECTIONS.items())
    body = "".join(_section(rep, k) for k in SECTIONS)
    return ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<meta http-equiv='Content-Security-Policy' content=\"{CSP}\">"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>{esc('airspring report: ' + title)}</title><style>{_STYLE}</style></head><body>"
            f"<header>{tag('h1', title)}{tag('p', meta, 'meta')}</header><nav><ul>{nav}</ul></nav>"
            f"<main>{body}</main></body></html>\n")
