"""The figure of a strategy evaluation (:class:`~airspring.analysis.strategy.StrategyResult`,
whose ``.plot()`` calls :func:`plot_strategy`)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..errors import SimulationError
from .common import log_frequency_axis, pipe_colors, save

__all__ = ["plot_strategy"]


def plot_strategy(result, path=None, *, title: str | None = None):
    """(i) Time histories of the switching run: base y and mass x (on the quarter car road y,
    body x and wheel x_w), the spring's travel z - z0 (the run's ``travel`` signal, x - x_w, on the
    quarter car; x - y on the mass rig), and the valve position as a step trace; (ii) the transmissibility of every run over frequency
    (stepped: a point per dwell; others: H1 curves or tracked sweeps), the transition point marked
    (a network's: the breaks of its states' lower envelope).

    Parameters
    ----------
    result : StrategyResult
    path : str or Path, optional
        Save the figure there (PNG unless the suffix says otherwise), atomically.
    title : str, optional
        Figure title (default: the excitation kind).

    Returns
    -------
    (fig, axes)
        axes: displacement, deflection, valve, transmissibility.

    Raises
    ------
    SimulationError
        The switching run failed: there is no time history to draw.
    """
    fig = Figure(figsize=(12, 6.5), layout="constrained")
    gs = fig.add_gridspec(3, 2, width_ratios=(1.35, 1.0), height_ratios=(1.2, 1.0, 0.6))
    ax_d = fig.add_subplot(gs[0, 0])
    ax_r = fig.add_subplot(gs[1, 0], sharex=ax_d)
    ax_v = fig.add_subplot(gs[2, 0], sharex=ax_d)
    ax_t = fig.add_subplot(gs[:, 1])
    sw = result.run("switching").run
    if sw is None:
        raise SimulationError(f"the switching run failed ({result.run('switching').message}): nothing to plot")
    res = sw.result
    wheel = res.signals.get("x_w")  # the quarter car's: the spring stands on the wheel, not the road
    ax_d.plot(res.t, res.y * 1e3, lw=0.7, color="0.45", label="y (base)" if wheel is None else "y (road)")
    ax_d.plot(res.t, res.x * 1e3, lw=0.9, color="C0", label="x (mass)" if wheel is None else "x (body)")
    if wheel is not None:
        ax_d.plot(res.t, wheel * 1e3, lw=0.7, color="C1", label="x_w (wheel)")
    ax_d.set_ylabel("displacement [mm]")
    ax_d.legend(fontsize=8, loc="upper right")
    travel = res.signals.get("travel", res.x - res.y)  # z - z0: x - x_w on the quarter car, x - y on the mass rig
    ax_r.plot(res.t, travel * 1e3, lw=0.8, color="C2")
    ax_r.set_ylabel("travel z - z0 [mm]")
    ax_v.step(res.t, sw.valve, where="post", color="C3", lw=1.0)
    used = sorted(set(int(v) for v in np.unique(sw.valve)) | {sw.positions.index(result.below),
                                                              sw.positions.index(result.above)})
    ax_v.set_yticks(used, [sw.positions[i] for i in used])
    ax_v.set_ylim(min(used) - 0.5, max(used) + 0.5)
    ax_v.set_ylabel("valve")
    ax_v.set_xlabel("time [s]")
    for a in (ax_d, ax_r, ax_v):
        a.grid(True, alpha=0.3)
    ax_d.set_title(f"switching run ({result.controller} controller, {sw.switches} "
                   f"switch{'' if sw.switches == 1 else 'es'})", fontsize=9)

    passive = result.passive
    colors = dict(zip([r.name for r in passive], pipe_colors(len(passive))))
    stepped = result.excitation_kind == "stepped"
    for r in result.runs:
        if not r.success:
            continue
        if r.kind == "switching":
            style = dict(color="C3", lw=2.0, zorder=5)
        elif r.kind == "oracle":
            style = dict(color="k", lw=1.2, ls="--", zorder=6)
        else:
            style = dict(color=colors[r.name], lw=1.0, alpha=0.9)
        mag = np.abs(r.transmissibility)
        if stepped:
            ax_t.plot(r.frequency, mag, marker="o", ms=3.5, label=r.name, **style)
        else:
            ax_t.plot(r.frequency, mag, label=r.name, **style)
    if getattr(result, "network", False):  # a network's valve states: the envelope's breaks
        for k, (fb, _, _) in enumerate(result.breaks):
            ax_t.axvline(fb, color="0.5", ls=":", lw=0.8, label="envelope break" if k == 0 else None)
        if result.breaks:
            ax_t.plot([result.f_transition], [result.transmissibility_at_transition], marker="*", ms=13,
                      color="gold", markeredgecolor="k", zorder=6, ls="none",
                      label=f"{result.below}/{result.breaks[0][2]} ({result.f_transition:.3g} Hz, "
                            f"{result.transmissibility_at_transition:.3g})")
    else:
        ax_t.axvline(result.f_transition, color="0.5", ls=":", lw=0.8)
        ax_t.plot([result.f_transition], [result.transmissibility_at_transition], marker="*", ms=13, color="gold",
                  markeredgecolor="k", zorder=6, ls="none",
                  label=f"transition ({result.f_transition:.3g} Hz, {result.transmissibility_at_transition:.3g})")
    log_frequency_axis(ax_t)
    ax_t.set_xlabel("frequency [Hz]")
    how = {"stepped": "", "road": " (H1 estimate)"}.get(result.excitation_kind, " (tracked sweep)")
    ax_t.set_ylabel("|X/Y| [-]" + how)
    ax_t.grid(True, which="both", alpha=0.3)
    ax_t.legend(fontsize=8)
    ax_t.set_title("transmissibility" + (" per dwell" if stepped else ""), fontsize=9)
    fig.suptitle(title or f"operating strategy: {result.excitation_kind} excitation")
    if path is not None:
        save(fig, path)
    return fig, (ax_d, ax_r, ax_v, ax_t)
