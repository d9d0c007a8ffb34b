"""The load step's figure (the level run, ``airspring level``): height error with the dead band,
gauge pressures and valve openings against time (:class:`airspring.analysis.load_step.LevelResult`)."""

from __future__ import annotations

from matplotlib.figure import Figure

from .common import pipe_colors, save

__all__ = ["plot_load_step"]


def plot_load_step(res, path=None, *, title=None):
    """Three panels against time, a colour per pipe: the height error ``z - z0`` [mm] between the
    dead band's edges, the spring's (solid) and reservoir's (dashed) gauge pressures [bar], and the
    fill (solid) and exhaust (dashed) valves' openings [-]. Returns the figure."""
    fig = Figure(figsize=(7, 7), layout="constrained")
    a1, a2, a3 = fig.subplots(3, 1, sharex=True)
    colors = pipe_colors(len(res.runs))
    for r, c in zip(res.runs, colors):
        a1.plot(r.t, r.height_error * 1e3, color=c, label=r.pipe)
        a2.plot(r.t, (r.ps - r.atmospheric_pressure) / 1e5, color=c, label=f"{r.pipe} spring")
        a2.plot(r.t, (r.pr - r.atmospheric_pressure) / 1e5, color=c, ls="--", lw=0.8)
        a3.plot(r.t, r.fill_opening, color=c, label=f"{r.pipe} fill")
        a3.plot(r.t, r.exhaust_opening, color=c, ls="--", lw=0.8)
    if res.runs:
        db = res.runs[0].dead_band * 1e3
        for y in (-db, db):
            a1.axhline(y, color="0.5", lw=0.8, ls=":")
        a2.axhline(res.runs[0].static_pressure / 1e5, color="0.5", lw=0.8, ls=":")
    a1.set_ylabel("height error z - z0 [mm]")
    a2.set_ylabel("gauge pressure [bar]")
    a3.set_ylabel("valve opening [-]")
    a3.set_xlabel("time [s]")
    a3.set_ylim(-0.05, 1.05)
    a1.legend(fontsize=8)
    a2.legend(fontsize=7, title="solid spring, dashed reservoir; dotted: M g / A_s(z0)", title_fontsize=7)
    a3.legend(fontsize=7, title="solid fill, dashed exhaust", title_fontsize=7)
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
    fig.suptitle(title or "level run")
    if path is not None:
        save(fig, path)
    return fig
