""""Beyond the paper": the paper's rig with physical pipes, real pipe flow and heat transfer.

The presets ``nieto2008`` / ``nieto2008-rig`` carry restrictions C_r *identified* from Table 1
(docs/theory.md section 7): they reproduce the paper's linear model by construction, but no physical pipe of
the paper's stated range (2.7-8 mm wide, 0.5-2 m long, section 5) has them. This section takes
the two extreme pipes as physical pipes and runs the paper's step tests (Table 1, 10 and 2.5 mm)
and its stiffness test (Fig. 3, 3 bar, 5 mm) with the laws beyond the paper:

* ``laminar``: textbook isothermal Hagen-Poiseuille (eq. 13 without the factor gamma);
* ``pipe`` with ``inertance``: Churchill friction in every regime, minor losses, choking, the air
  column's momentum;
* the same with ``heat_transfer`` in both chambers (Newton heat exchange, the documented default
  coefficient and wall areas);

against the identified presets (law ``nieto2008``) and Table 1's experiment. Which pipe stands for
which label: the paper's labels C_r = 1e-8 and 1e-5 are, to a factor 3.6 and 1.1, the
Poiseuille C_r (eq. 14) of the two corners of the stated range, 2.7 mm x 2 m (the most
restrictive: 3.6e-8 m^3/(Pa s)) and 8 mm x 0.5 m (the least: 1.1e-5 m^3/(Pa s)).
"""

from __future__ import annotations

import copy
import math
import tomllib
import warnings
from pathlib import Path

import numpy as np

from .. import analysis
from ..errors import ValidityWarning
from ..config.reader import parse_config, preset_text
from ..io.results import write_table
from ..io.tables import markdown_table
from ..model.linear import LinearModel
from ..physics.flow import poiseuille_restriction
from .identified import STEP_OPTIONS, RIG, TABLE1

__all__ = ["PHYSICAL_PIPES", "VARIANTS", "SHORT_LABELS", "beyond_the_paper"]

#: The extreme pipes as physical pipes: label -> (diameter [m], length [m]).
PHYSICAL_PIPES = {"cr1e-8": (2.7e-3, 2.0), "cr1e-5": (8e-3, 0.5)}

#: Accuracy of the section's stiffness curves: first harmonics to this relative tolerance.
FIGURE_TOLERANCE = 1e-4

#: The model variants, in order: (key, label).
VARIANTS = (
    ("identified", "identified C_r, nieto2008 (the presets)"),
    ("laminar", "physical pipe, laminar"),
    ("pipe", "physical pipe, pipe + inertance"),
    ("pipe_heat", "physical pipe, pipe + inertance + heat transfer"),
)
#: The variants' short labels (the step tests' axis).
SHORT_LABELS = {"identified": "identified C_r\n(nieto2008)", "laminar": "physical pipe,\nlaminar",
                "pipe": "pipe +\ninertance", "pipe_heat": "pipe + inertance\n+ heat transfer"}


def _variant(preset: str, key: str):
    """The preset with its two extreme pipes as model variant ``key``."""
    data = tomllib.loads(preset_text(preset))
    pipes = data.pop("pipes")
    data["pipes"] = {}
    for label, (d, l) in PHYSICAL_PIPES.items():
        if key == "identified":
            data["pipes"][label] = copy.deepcopy(pipes[label])
        elif key == "laminar":
            data["pipes"][label] = {"law": "laminar", "diameter": f"{d * 1e3:g} mm", "length": f"{l:g} m"}
        else:
            data["pipes"][label] = {"law": "pipe", "diameter": f"{d * 1e3:g} mm", "length": f"{l:g} m",
                                    "inertance": True}
    if key == "pipe_heat":
        data["gas"]["thermal"] = "heat_transfer"
        data["gas"].pop("polytropic_index", None)
    return parse_config(data, source=f"{preset} ({key})")


def beyond_the_paper(out: Path, *, points: int = 40, options=None, show_progress=None, say=None) -> dict:
    """Run the section into ``out``: ``beyond_table.csv``, ``beyond_stiffness.csv``,
    ``fig_beyond.png``.

    Parameters
    ----------
    out : Path
        The folder (it exists).
    points : int
        Frequencies of the stiffness curves (log-spaced over the paper's 0.1-25 Hz).
    options : SteadyStateOptions or None
        Periodic-steady-state engine of the stiffness curves.
    show_progress : bool or None
    say : callable or None
        Called with a line of progress.

    Returns
    -------
    dict
        ``rows`` (the table), ``stiffness`` (a FrequencyResponse by variant), ``notes`` (validity),
        ``markdown`` (the report's section) and ``files`` (written).
    """
    say = say or (lambda msg: None)
    out = Path(out)
    rows: list[dict] = []
    stiff: dict = {}
    notes: list[str] = []
    f3 = np.geomspace(*RIG["stiffness_band"], points)
    if options is None:
        # curves for a figure and a table of a few digits: the first harmonics to 1e-4 (harmonic
        # balance; time marching where it declines), not the engine's default 1e-6
        from ..solvers.harmonic import HarmonicOptions
        from ..solvers.steady import SteadyStateOptions

        options = SteadyStateOptions(harmonic=HarmonicOptions(first_harmonic_tol=FIGURE_TOLERANCE,
                                                              tail_tol=FIGURE_TOLERANCE / 100),
                                     tolerance=FIGURE_TOLERANCE)
    kwargs = {"options": options}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ValidityWarning)
        for key, label in VARIANTS:
            say(f"Beyond the paper: {label} ...")
            mass, rig = _variant("nieto2008", key), _variant("nieto2008-rig", key)
            steps = {size: analysis.step_response(mass, size, 6.0, on_failure="raise", options=STEP_OPTIONS) for size in RIG["steps"]}
            for r in TABLE1:
                v = mass.with_pipe(r.label)
                lm = LinearModel.from_suspension(v)
                row = {"variant": key, "model": label, "pipe": r.label, "law": v.pipe.law,
                       "diameter_mm": None if v.pipe.diameter is None else v.pipe.diameter * 1e3,
                       "length_m": v.pipe.length, "linear_f_n_hz": lm.natural_frequency,
                       "linear_damping_ratio": lm.damping_ratio}
                for size, res in steps.items():
                    i = res.pipes.index(r.label)
                    row[f"f_n_{size * 1e3:g}mm_hz"] = float(res.f_n[i])
                    row[f"damping_ratio_{size * 1e3:g}mm"] = float(res.damping_ratio[i])
                row["experiment_f_n_hz"], row["experiment_damping_ratio"] = r.experiment_fn, r.experiment_xi
                rows.append(row)
            stiff[key] = analysis.dynamic_stiffness(rig, f3, on_failure="raise", amplitude=RIG["stiffness_amplitude"],
                                                    show_progress=show_progress, **kwargs)
    for w in caught:
        if str(w.message) not in notes:
            notes.append(str(w.message))
    write_table(out / "beyond_table.csv", {k: [r[k] for r in rows] for k in rows[0]})
    cols = {"frequency_hz": f3}
    for key, res in stiff.items():
        for i, p in enumerate(res.pipes):
            cols[f"{key}_{p}_magnitude_n_per_m"] = res.magnitude[i]
            cols[f"{key}_{p}_phase_deg"] = res.phase_deg[i]
    write_table(out / "beyond_stiffness.csv", cols)
    _figure(rows, stiff, f3, out / "fig_beyond.png")
    md = _markdown(rows, stiff, notes)
    files = [out / n for n in ("fig_beyond.png", "beyond_table.csv", "beyond_stiffness.csv")]
    return {"rows": rows, "stiffness": stiff, "notes": notes, "markdown": md, "files": files}


def _figure(rows, stiff, f, path=None):
    """The section's figure (:func:`airspring.plotting.paper.plot_beyond`); returns ``(fig, axes)``."""
    from ..plotting.paper import plot_beyond

    return plot_beyond(rows, stiff, f, path, pipes=PHYSICAL_PIPES, variants=VARIANTS, short_labels=SHORT_LABELS,
                       steps=RIG["steps"])


def _fmt(x, spec=".4g") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _markdown(rows, stiff, notes) -> str:
    from ..config.reader import load_config

    preset = load_config("nieto2008")
    gas = preset.gas
    L = ["## Beyond the paper", "",
         "The presets' pipes are restrictions identified from Table 1; here the two extreme pipes are "
         "physical pipes at the corners of the paper's stated range (2.7-8 mm, 0.5-2 m), whose Poiseuille "
         "C_r (eq. 14) are nearest the paper's labels:", ""]
    tab = []
    for p, (d, l) in PHYSICAL_PIPES.items():
        cr = poiseuille_restriction(d, l, gas.mu)
        tab.append([p, f"{d * 1e3:g} mm x {l:g} m", f"{cr:.3g}", f"{cr / preset.with_pipe(p).restriction:.3g}"])
    L += [markdown_table(tab, ["label", "physical pipe", "Poiseuille C_r [m^3/(Pa s)]",
                               "over the identified C_r"]).rstrip("\n"), ""]
    L += ["Step tests on the mass rig (120 kg, 1 bar; f_n and xi by log decrement of the nonlinear run, and "
          "from the linear model's poles) against Table 1's experiment:", ""]
    head = ["pipe", "model", "linear f_n [Hz]", "linear xi", "f_n 10 mm", "xi 10 mm", "f_n 2.5 mm", "xi 2.5 mm",
            "experiment f_n", "experiment xi"]
    body = [[r["pipe"], r["model"], _fmt(r["linear_f_n_hz"]), _fmt(r["linear_damping_ratio"]),
             _fmt(r["f_n_10mm_hz"]), _fmt(r["damping_ratio_10mm"]), _fmt(r["f_n_2.5mm_hz"]),
             _fmt(r["damping_ratio_2.5mm"]), _fmt(r["experiment_f_n_hz"]), _fmt(r["experiment_damping_ratio"])]
            for r in rows]
    L += [markdown_table(body, head).rstrip("\n"), ""]
    # stiffness: the low- and high-frequency ends and the loss peak, per variant and pipe
    L += [f"Dynamic stiffness (stiffness rig, 3 bar, 5 mm; first harmonics to {FIGURE_TOLERANCE:g}, by harmonic "
          "balance or, where it declines, time marching): |k| at the band's ends and the largest loss angle:", ""]
    body = []
    for key, label in VARIANTS:
        res = stiff[key]
        for i, p in enumerate(res.pipes):
            ph = res.phase_deg[i]
            loss = np.abs(180.0 - np.abs(ph)) if np.median(np.abs(ph)) > 90 else np.abs(ph)
            k = int(np.argmax(loss))
            body.append([p, label, f"{res.magnitude[i][0] / 1e3:.1f}", f"{res.magnitude[i][-1] / 1e3:.1f}",
                         f"{loss[k]:.1f} deg at {res.frequency[k]:.3g} Hz"])
    L += [markdown_table(body, ["pipe", "model", "|k| 0.1 Hz [kN/m]", "|k| 25 Hz [kN/m]", "largest loss angle"])
          .rstrip("\n"), ""]
    L += _findings(rows)
    L += ["", "![Beyond the paper](fig_beyond.png)", "",
          "[beyond_table.csv](beyond_table.csv), [beyond_stiffness.csv](beyond_stiffness.csv)", ""]
    if notes:
        L += ["Validity of these runs:", ""] + [f"- {n}" for n in notes] + [""]
    return "\n".join(L)


def _findings(rows) -> list[str]:
    """What the numbers show, computed from them (no claim is written by hand)."""
    out = ["What it shows:", ""]
    for p in PHYSICAL_PIPES:
        sel = {r["variant"]: r for r in rows if r["pipe"] == p}
        e_fn, e_xi = sel["identified"]["experiment_f_n_hz"], sel["identified"]["experiment_damping_ratio"]
        parts = []
        for key, label in VARIANTS:
            r = sel[key]
            fn, xi = r["f_n_10mm_hz"], r["damping_ratio_10mm"]
            parts.append(f"{label}: f_n {100 * (fn / e_fn - 1):+.1f} %, xi {100 * (xi / e_xi - 1):+.0f} % "
                         f"(10 mm step)")
        out.append(f"- {p} against the experiment ({e_fn:g} Hz, xi {e_xi:g}): " + "; ".join(parts) + ".")
    return out
