"""``airspring reproduce``: the paper's figures, Table 1 and a report, in one command.

Runs every analysis of Nieto et al. (2008) on the presets ``nieto2008`` (mass rig) and
``nieto2008-rig`` (stiffness rig) and writes, in the paper's layout:

* ``fig3_stiffness.png`` -- nonlinear dynamic stiffness, four pipes, 0.1-25 Hz, 5 mm, with the
  linear model overlaid (as in Fig. 8);
* ``fig4_carding.png`` -- Carding diagrams, four pipes x four frequencies, +-5 mm;
* ``fig5_step.png`` -- nonlinear step responses, 10 and 2.5 mm, extreme pipes;
* ``fig6_transmissibility.png`` and ``fig12_transmissibility.png`` -- transmissibility 0.5-7 Hz,
  1.5 mm, nonlinear (Fig. 6) and nonlinear against linear (Fig. 12);
* ``fig11_normalized_step.png`` -- normalized step responses, linear and nonlinear;
* ``fig13_transition.png`` -- the linear transmissibility family with the transition point;
* ``table1.csv``, ``table1.md`` -- Table 1 with our linear and nonlinear values and deviations;
* ``fig_beyond.png``, ``beyond_table.csv``, ``beyond_stiffness.csv``, ``beyond_prediction.csv`` --
  "Beyond the paper": the extreme pipes as physical pipes with the laws beyond the paper, and the
  friction fitted on the wide pipe with the narrow pipe predicted (:mod:`airspring.paper.beyond`);
* ``report.md`` -- all of it linked, with the identified parameters.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
from .. import analysis
from ..config.reader import load_config
from ..errors import ValidityWarning
from ..io.files import atomic_write
from ..model.linear import LinearModel
from ..parallel import available_cores, can_fork, process_pool
from .identified import STEP_OPTIONS, PIPE_LABELS, RIG, TABLE1, identify_rig
from ..io.results import write_table
from ..io.tables import markdown_table
from ..solvers.steady import SteadyStateOptions

__all__ = ["reproduce", "table1_rows"]

EXTREMES = ("cr1e-8", "cr1e-5")


def _say(msg: str, verbose: bool) -> None:
    if verbose:
        import sys

        print(msg, file=sys.stderr, flush=True)


def table1_rows(mass, steps: dict) -> list[dict]:
    """Rows of the reproduced Table 1 (one per pipe and method)."""
    rows = []
    for row in TABLE1:
        lm = LinearModel.from_suspension(mass.with_pipe(row.label))
        entries = [("paper, linear model", row.model_fn, row.model_xi),
                   ("paper, experiment", row.experiment_fn, row.experiment_xi),
                   ("airspring, linear model (poles)", lm.natural_frequency, lm.damping_ratio)]
        for size, res in steps.items():
            i = res.pipes.index(row.label)
            entries.append((f"airspring, nonlinear, {size * 1e3:g} mm step (log decrement)",
                            float(res.f_n[i]), float(res.damping_ratio[i])))
        for method, fn, xi in entries:
            rows.append({
                "pipe": row.label, "method": method, "f_n_hz": fn, "damping_ratio": xi,
                "dev_f_n_vs_paper_model_pct": 100 * (fn / row.model_fn - 1),
                "dev_xi_vs_paper_model_pct": 100 * (xi / row.model_xi - 1),
                "dev_f_n_vs_experiment_pct": 100 * (fn / row.experiment_fn - 1),
                "dev_xi_vs_experiment_pct": 100 * (xi / row.experiment_xi - 1),
            })
    return rows


def _table1_md(rows) -> str:
    header = ["pipe", "method", "f_n [Hz]", "xi [-]", "dev f_n vs paper model", "dev xi vs paper model",
              "dev f_n vs experiment", "dev xi vs experiment"]
    return markdown_table([[r["pipe"], r["method"], f"{r['f_n_hz']:.4f}", f"{r['damping_ratio']:.4f}",
                            f"{r['dev_f_n_vs_paper_model_pct']:+.2f} %", f"{r['dev_xi_vs_paper_model_pct']:+.2f} %",
                            f"{r['dev_f_n_vs_experiment_pct']:+.2f} %", f"{r['dev_xi_vs_experiment_pct']:+.2f} %"]
                           for r in rows], header)


def _fig5(steps, path):
    from ..plotting.paper import plot_paper_steps

    plot_paper_steps(steps, path, extremes=EXTREMES)


def _fig11(steps, linear_step, path):
    from ..plotting.paper import plot_normalized_steps

    plot_normalized_steps(steps, linear_step, path, extremes=EXTREMES)


def _fig13(mass, path):
    from ..plotting.paper import plot_transition_family

    lm_ref = LinearModel.from_suspension(mass.with_pipe("cr1e-8"))
    f = np.geomspace(0.5, 7.0, 400)
    crs = np.geomspace(mass.with_pipe("cr1e-8").restriction / 10, mass.with_pipe("cr1e-5").restriction * 10, 9)
    curves = {c: np.abs(LinearModel.from_suspension(mass.with_pipe("cr1e-8").with_restriction(c)).transmissibility(f))
              for c in crs}
    ftr, ttr = lm_ref.transition_frequency, lm_ref.transmissibility_at_transition
    plot_transition_family(f, curves, ftr, ttr, path)
    return ftr, ttr


def reproduce(outdir: str | Path = "out/nieto2008", *, points: int = 60, show_progress: bool | None = None,
              verbose: bool = True, options: SteadyStateOptions = SteadyStateOptions(),
              parallel: bool = True, beyond: bool = True, beyond_points: int = 30) -> dict:
    """Reproduce the paper's results into ``outdir``.

    Parameters
    ----------
    outdir : str or Path
    points : int
        Frequencies per frequency-response figure (log-spaced).
    show_progress : bool or None
        Progress bars (None: on a terminal).
    verbose : bool
        Print what is done, and the time it took, on stderr.
    options : SteadyStateOptions
        Periodic-steady-state engine of the nonlinear frequency responses and Carding diagrams.
    parallel : bool
        Draw the figures in a second process while the next results are computed.
    beyond : bool
        Add the section "Beyond the paper" (:func:`airspring.paper.beyond.beyond_the_paper`).
    beyond_points : int
        Frequencies of its stiffness curves.

    Returns
    -------
    dict
        ``paths`` (the figures, Table 1 and the report by name), ``files`` (every file written),
        Table 1 rows, and the elapsed time [s].
    """
    t_start = time.perf_counter()
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    mass = load_config("nieto2008")
    rig = load_config("nieto2008-rig")
    ident = identify_rig()
    notes: list[str] = []
    written: dict[str, Path] = {}
    tables: list[Path] = []  # the CSVs beside the figures
    from ..plotting.common import preload

    preload()  # matplotlib loaded before the drawing processes fork: they inherit it

    figs = _Figures(parallel)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ValidityWarning)

        _say("Fig. 3: nonlinear dynamic stiffness (4 pipes, 0.1-25 Hz, 5 mm) ...", verbose)
        f3 = np.geomspace(*RIG["stiffness_band"], points)
        stiff = analysis.dynamic_stiffness(rig, f3, on_failure="raise", amplitude=RIG["stiffness_amplitude"], options=options,
                                           show_progress=show_progress)
        figs.submit(_plot, stiff, out / "fig3_stiffness.png", layout="grid",
                    title="Fig. 3 / Fig. 8: dynamic stiffness, nonlinear (black) and linear (red), 5 mm, 3 bar")
        stiff.to_csv(out / "fig3_stiffness.csv")
        tables.append(out / "fig3_stiffness.csv")
        written["fig3"] = out / "fig3_stiffness.png"

        _say("Fig. 4: Carding diagrams (4 pipes x 4 frequencies, +-5 mm) ...", verbose)
        card = analysis.carding(rig, RIG["carding_frequencies"], on_failure="raise", amplitude=RIG["stiffness_amplitude"], options=options,
                                show_progress=show_progress)
        figs.submit(_plot, card, out / "fig4_carding.png", title="Fig. 4: Carding diagrams (nonlinear, +-5 mm, 3 bar)")
        card.to_csv(out / "fig4_carding.csv")
        tables.append(out / "fig4_carding.csv")
        written["fig4"] = out / "fig4_carding.png"

        _say("Fig. 5, 11: step responses (10 and 2.5 mm) ...", verbose)
        steps = {size: analysis.step_response(mass, size, 6.0, on_failure="raise", options=STEP_OPTIONS) for size in RIG["steps"]}
        lin_step = analysis.step_response(mass, RIG["steps"][0], 6.0, model="linear")
        figs.submit(_fig5, steps, out / "fig5_step.png")
        figs.submit(_fig11, steps, lin_step, out / "fig11_normalized_step.png")
        written["fig5"] = out / "fig5_step.png"
        written["fig11"] = out / "fig11_normalized_step.png"
        for size, res in steps.items():
            res.to_csv(out / f"fig5_step_{size * 1e3:g}mm.csv")
            tables.append(out / f"fig5_step_{size * 1e3:g}mm.csv")

        _say("Fig. 6, 12: transmissibility (4 pipes, 0.5-7 Hz, 1.5 mm) ...", verbose)
        f6 = np.geomspace(*RIG["transmissibility_band"], points)
        trans = analysis.transmissibility(mass, f6, on_failure="raise", amplitude=RIG["transmissibility_amplitude"], options=options,
                                          show_progress=show_progress)
        # the figures' curves: the same grid with points added at the peaks (refine_grid), so a sharp
        # peak is drawn at its height rather than flat-topped between two grid points; the table
        # (fig6_transmissibility.csv) keeps the log grid
        trans_fig = analysis.transmissibility(mass, f6, on_failure="raise", amplitude=RIG["transmissibility_amplitude"],
                                              options=options, show_progress=show_progress, refine=True)
        figs.submit(_fig6, trans_fig, out / "fig6_transmissibility.png")
        figs.submit(_plot, trans_fig, out / "fig12_transmissibility.png", layout="grid",
                    title="Fig. 12: transmissibility, nonlinear (black) and linear (red), 1.5 mm, 120 kg")
        trans.to_csv(out / "fig6_transmissibility.csv")
        tables.append(out / "fig6_transmissibility.csv")
        written["fig6"] = out / "fig6_transmissibility.png"
        written["fig12"] = out / "fig12_transmissibility.png"

        _say("Fig. 13: transition point ...", verbose)
        lm_ref = LinearModel.from_suspension(mass.with_pipe("cr1e-8"))
        ftr, ttr = lm_ref.transition_frequency, lm_ref.transmissibility_at_transition
        figs.submit(_fig13, mass, out / "fig13_transition.png")
        written["fig13"] = out / "fig13_transition.png"
    for w in caught:
        if str(w.message) not in notes:
            notes.append(str(w.message))
    extra = None
    if beyond:
        from .beyond import beyond_the_paper

        extra = beyond_the_paper(out, points=beyond_points, show_progress=show_progress,
                                 say=lambda m: _say(m, verbose))
        written["beyond"] = out / "fig_beyond.png"
        tables += [f for f in extra["files"] if f.suffix == ".csv"]

    rows = table1_rows(mass, steps)
    write_table(out / "table1.csv", {k: [r[k] for r in rows] for k in rows[0]})
    tables.append(out / "table1.csv")
    with atomic_write(out / "table1.md") as fh:
        fh.write(_table1_md(rows))
    written["table1"] = out / "table1.md"

    figs.wait()
    elapsed = time.perf_counter() - t_start
    with atomic_write(out / "report.md") as fh:
        fh.write(_report(mass, rig, ident, rows, stiff, trans, steps, ftr, ttr, notes, elapsed,
                         None if extra is None else extra["markdown"]))
    written["report"] = out / "report.md"
    files = list(dict.fromkeys([*written.values(), *tables]))
    n_png = sum(1 for f in files if f.suffix == ".png")
    n_csv = sum(1 for f in files if f.suffix == ".csv")
    n_md = sum(1 for f in files if f.suffix == ".md")
    _say(f"wrote {len(files)} files to {out}/ ({n_png} figures, {n_csv} CSV tables, {n_md} Markdown files: "
         f"report.md links them) in {elapsed:.1f} s", verbose)
    return {"paths": written, "files": files, "table1": rows, "elapsed_s": elapsed, "notes": notes}


def _plot(result, path, **kwargs):
    result.plot(path, **kwargs)


class _Figures:
    """Figures drawn in worker processes (fork) while the main process computes; inline otherwise."""

    def __init__(self, parallel: bool):
        self.pool = None
        self.jobs = []
        cores = available_cores()
        if parallel and cores > 1 and can_fork():
            self.pool = process_pool(min(2, cores))

    def submit(self, fn, *args, **kwargs):
        if self.pool is None:
            fn(*args, **kwargs)
        else:
            self.jobs.append(self.pool.submit(fn, *args, **kwargs))

    def wait(self):
        if self.pool is not None:
            try:
                for job in self.jobs:
                    job.result()  # re-raises a worker's error here
            finally:
                self.pool.shutdown()


def _fig6(trans, path):
    from ..plotting.paper import plot_paper_transmissibility

    plot_paper_transmissibility(trans, path)


def _report(mass, rig, ident, rows, stiff, trans, steps, ftr, ttr, notes, elapsed, beyond=None) -> str:
    lm = {p: LinearModel.from_suspension(mass.with_pipe(p)) for p in PIPE_LABELS}
    lr = {p: LinearModel.from_suspension(rig.with_pipe(p)) for p in PIPE_LABELS}
    v = ident.values
    dev_lin = max(abs(r["dev_f_n_vs_paper_model_pct"]) for r in rows if "linear model (poles)" in r["method"])
    dev_lin_xi = max(abs(r["dev_xi_vs_paper_model_pct"]) for r in rows if "linear model (poles)" in r["method"])
    dmag = np.max(np.abs(stiff.magnitude / np.abs(stiff.linear) - 1)) * 100
    dph = np.max(np.abs(stiff.phase_deg - np.degrees(np.angle(stiff.linear))))
    tmag = np.max(np.abs(trans.magnitude / np.abs(trans.linear) - 1)) * 100
    L = [
        "# Nieto et al. (2008) reproduced by airspring",
        "",
        "An analytical model of pneumatic suspensions based on an experimental characterization, "
        "J. Sound Vib. 313 (2008) 290-307. Read with docs/theory.md (absolute pressure in the gas, gauge "
        "in the force; air masses as states; corrected eqs. 10, 20, 23).",
        "",
        "## The rig, identified from Table 1",
        "",
        "The paper's measured A_s(z), V_s(z) are lost and its C_r labels cannot reproduce its Table 1, "
        "so four unknowns were **identified** (not measured) from Table 1's four linear-model values "
        "(f_n and xi of the two extreme pipes), with M = 120 kg, p_g = 1 bar, V_r = 2 L, "
        "kappa = A_s(z0), isothermal:",
        "",
        markdown_table([["V_s(z0)", f"{v['spring.volume'] * 1e3:.6g} L"],
                        ["lambda = dA_s/dz", f"{v['spring.area_slope']:.6g} m^2/m"],
                        ["C_r of pipe cr1e-8 (smallest)", f"{v['pipes.cr1e-8.restriction']:.6g} m^3/(Pa s)"],
                        ["C_r of pipe cr1e-5 (largest)", f"{v['pipes.cr1e-5.restriction']:.6g} m^3/(Pa s)"]],
                       ["parameter", "identified value"]).rstrip("\n"),
        "",
        f"Identification: {ident.n_converged}/{ident.n_starts} starts converged, to "
        f"{'one' if ident.unique else 'SEVERAL'} solution(s); max relative residual "
        f"{np.max(np.abs(ident.residuals)):.1e}. Pipes cr1e-7 and cr1e-6 are log-spaced between the two "
        "identified ones (not the paper's: its four-pipe figures need four pipes). The pipes' diameters "
        "are unknown, so the Reynolds and Mach numbers of the pipe flow cannot be checked for this preset.",
        "",
        "## Linear model",
        "",
        "| pipe | C_r [m^3/(Pa s)] | epsilon | f_n [Hz] | xi | K (3 bar) [N/m] | K_S (3 bar) [N/m] |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in PIPE_LABELS:
        L.append(f"| {p} | {mass.with_pipe(p).restriction:.4g} | {lm[p].epsilon:.4g} | "
                 f"{lm[p].natural_frequency:.4f} | {lm[p].damping_ratio:.4f} | {lr[p].K:.0f} | {lr[p].K_S:.0f} |")
    m0 = lm["cr1e-8"]
    L += [
        "",
        f"Mass rig (1 bar): K_AS = {m0.K_AS:.0f} N/m, K_VS = {m0.K_VS:.0f} N/m, K_VSR = {m0.K_VSR:.0f} N/m, "
        f"K_S = {m0.K_S:.0f} N/m, K = {m0.K:.0f} N/m, theta = {m0.theta:.4f}, "
        f"omega_s = {m0.omega_s:.3f} rad/s, omega = {m0.omega:.3f} rad/s.",
        "",
        f"**Transition frequency** (eq. 39): f_tr = {ftr:.4f} Hz, |X/Y|_tr = {ttr:.4f} (eq. 40); every "
        "transmissibility curve passes through it (Fig. 13).",
        "",
        "## Table 1",
        "",
        _table1_md(rows),
        f"Our linear model reproduces the paper's linear-model values within {dev_lin:.2g} % (f_n) and "
        f"{dev_lin_xi:.2g} % (xi): by construction, since the rig was identified from them. The nonlinear "
        "log-decrement values are an independent output: they include the third (real) pole's "
        "contribution and the nonlinearity, as a measurement would. [table1.csv](table1.csv)",
        "",
        "## Figures",
        "",
        f"- [Fig. 3 / 8: dynamic stiffness](fig3_stiffness.png) ([csv](fig3_stiffness.csv)); at 5 mm the "
        f"nonlinear modulus departs from eq. (24) by at most {dmag:.2f} % and the phase by {dph:.2f} deg.",
        "- [Fig. 4: Carding diagrams](fig4_carding.png) ([csv](fig4_carding.csv)); frequencies "
        f"{', '.join(f'{f:g}' for f in RIG['carding_frequencies'])} Hz (the paper does not state its four).",
        "- [Fig. 5: nonlinear step responses](fig5_step.png)",
        "- [Fig. 6: nonlinear transmissibility](fig6_transmissibility.png) ([csv](fig6_transmissibility.csv))",
        "- [Fig. 11: normalized step responses](fig11_normalized_step.png)",
        f"- [Fig. 12: transmissibility, nonlinear and linear](fig12_transmissibility.png); at 1.5 mm the "
        f"nonlinear modulus departs from eq. (30) by at most {tmag:.2f} %.",
        "- [Fig. 13: transition point](fig13_transition.png)",
        "",
        "![Fig. 3](fig3_stiffness.png)",
        "",
        "## Validity",
        "",
    ]
    L += [f"- {n}" for n in notes] or ["- No run left the stroke; no validity warning was raised."]
    if beyond:
        L += ["", beyond.rstrip("\n")]
    L += ["", f"Computed in {elapsed:.1f} s.", ""]
    return "\n".join(L)
