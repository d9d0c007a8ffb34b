"""The design chart of a :class:`~airspring.design.DesignResult`: the worst-case objective over
(V_r, V_s) with the infeasible designs hatched, the f_tr limits, the best grid point and the
optimum; and f_tr, |X/Y|_tr (and a_w) of the recommendation against mass."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..units import format_litres
from .common import label_contours, save

__all__ = ["plot_design"]

#: Smallest distance [axes fraction] of a contour label's anchor from the axes' edges.
_LABEL_MARGIN = 0.04


def plot_design(r, path=None, *, title=None):
    """Design chart of a DesignResult ``r``; returns ``(fig, axes)`` and saves a PNG (atomically)
    if ``path`` is given. ``title`` (default the spec's title) goes above the figure."""
    road = r.kind == "road"
    fig = Figure(figsize=(11, 5.2 if not road else 6.4), layout="constrained")
    gs = fig.add_gridspec(3 if road else 2, 2, width_ratios=[1.35, 1])
    ax = fig.add_subplot(gs[:, 0])
    _objective_map(ax, fig, r)

    a1 = fig.add_subplot(gs[0, 1])
    m = r.masses
    lim = r.spec.transition_frequency
    a1.plot(m, r.transition_frequency, "o-", color="C0", ms=4)
    if lim is not None:
        for v in lim:
            a1.axhline(v, color="0.4", ls="--", lw=0.8)
    a1.set_ylabel("f_tr [Hz]")
    a1.grid(True, alpha=0.3)
    a1.set_title("recommended design against mass", fontsize=9)
    a2 = fig.add_subplot(gs[1, 1], sharex=a1)
    a2.plot(m, r.transmissibility_at_transition, "o-", color="C1", ms=4, label="|X/Y|_tr, eq. (40)")
    k = int(np.argmax(r.transmissibility_at_transition))
    a2.plot(m[k], r.transmissibility_at_transition[k], "*", color="C3", ms=12, mec="k", label="worst")
    a2.set_ylabel("|X/Y|_tr [-]")
    a2.grid(True, alpha=0.3)
    a2.legend(fontsize=7)
    axes = [ax, a1, a2]
    if road:
        a3 = fig.add_subplot(gs[2, 1], sharex=a1)
        a3.plot(m, r.aw_by_mass[:, 0], "o-", ms=3, label=r.pipe_below.name)
        a3.plot(m, r.aw_by_mass[:, 1], "s-", ms=3, label=r.pipe_above.name)
        a3.plot(r.worst_mass, r.objective, "*", color="C3", ms=12, mec="k", label="worst")
        a3.set_ylabel("a_w [m/s^2]")
        a3.grid(True, alpha=0.3)
        a3.legend(fontsize=7)
        axes.append(a3)
    axes[-1].set_xlabel("sprung mass [kg]")
    if title or r.spec.title:
        fig.suptitle(title or r.spec.title, fontsize=10)
    if path is not None:
        save(fig, path)
    return fig, axes


def _objective_map(ax, fig, r) -> None:
    """The worst-case objective over (V_r [L], V_s [L]): the recommended pair ("transition") or the
    best pair at each point ("road"); contours labelled inside the axes, infeasible designs hatched,
    the f_tr limits, the best grid point and the (refined) optimum."""
    road = r.kind == "road"
    x, y = r.grid_reservoir_volume * 1e3, r.grid_spring_volume * 1e3
    z = r.grid_objective[:, :, r.pair_index] if not road else \
        np.nanmin(np.where(np.isfinite(r.grid_objective), r.grid_objective, np.inf), axis=2)
    z = np.where(np.isfinite(z), z, np.nan)
    mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap="viridis_r")
    if r.spec.spacing == "log":
        from matplotlib.ticker import FuncFormatter

        ax.set_xscale("log")
        ax.set_yscale("log")
        plain = FuncFormatter(lambda v, _: f"{v:g}")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(plain)
            axis.set_minor_formatter(plain)
        ax.tick_params(which="minor", labelsize=7)
    ax.margins(0.02)
    zf = z[np.isfinite(z)]
    if zf.size > 3 and np.ptp(zf) > 0 and min(z.shape) >= 2:
        lines = ax.contour(x, y, z, levels=8, colors="k", linewidths=0.5, alpha=0.6)
        label_contours(ax, lines, margin=_LABEL_MARGIN)
    bad = (r.grid_reasons != 0).astype(float)
    if bad.any():
        hatch = ax.contourf(x, y, bad, levels=[0.5, 1.5], colors="none", hatches=["///"])
        hatch.set_edgecolor("0.35")
        ax.plot([], [], color="0.35", lw=0, marker="s", mfc="none", label="infeasible (hatched)")
    lim = r.spec.transition_frequency
    if lim is not None and min(z.shape) >= 2:
        fr = r.grid_transition_frequency
        for level, field, style in ((lim[0], fr[:, :, 0], ":"), (lim[1], fr[:, :, 1], "--")):
            if np.nanmin(field) < level < np.nanmax(field):
                ax.contour(x, y, field, levels=[level], colors="C3", linestyles=style, linewidths=1.2)
                ax.plot([], [], color="C3", ls=style, label=f"f_tr = {level:g} Hz at some mass")
    # the optimum as a hollow star over the best grid point, both drawn whole (not clipped) on the
    # axes' edge: the refinement often ends at (or next to) the grid point, which shows inside the star
    ax.plot(r.grid_best["reservoir_volume"] * 1e3, r.grid_best["spring_volume"] * 1e3, "X", color="w", mec="k",
            ms=7, clip_on=False, zorder=6, label="best grid point")
    ax.plot(r.reservoir_volume * 1e3, r.spring_volume * 1e3, "*", mfc="none", mec="C3", mew=2.0, ms=20,
            clip_on=False, zorder=5,
            label=f"optimum: V_s = {format_litres(r.spring_volume)}, V_r = {format_litres(r.reservoir_volume)}")
    ax.set_xlabel("reservoir volume V_r [L]")
    ax.set_ylabel("spring volume V_s [L]")
    label = "worst-case |X/Y|_tr [-]" if not road else "worst-case a_w [m/s^2] (best pair)"
    fig.colorbar(mesh, ax=ax, label=label, shrink=0.9)
    ax.legend(fontsize=7, loc="lower left", framealpha=0.85)
    from ..design.report import span

    ax.set_title(f"{r.kind} objective {'over' if r.masses.size > 1 else 'at'} {span(r.masses.min(), r.masses.max(), 'g', 'kg')}\n"
                 f"pipes {r.pipe_below.name} (below f_tr) / {r.pipe_above.name} (above)", fontsize=9)
