"""The figure of a nonlinear vehicle's road run (:class:`~airspring.analysis.vehicle_march_result.VehicleMarch`)."""

from __future__ import annotations

import numpy as np

from .common import finish_figure, new_figure, pipe_colors

__all__ = ["plot_vehicle_march"]


def plot_vehicle_march(res, path=None, *, title=None, span=None):
    """Four panels against time: the body's heave [mm] and its pitch and roll [deg] (right axis);
    each seat's vertical and horizontal accelerations [m/s^2]; each corner's travel [mm]; each
    corner's dynamic tyre load [N] (the static load's negative marked: below it the tyre lifts).
    ``span``: ``(t0, t1)`` [s], the stretch shown (default the whole run). Returns ``(fig, axes)``."""
    fig = new_figure(figsize=(8, 9), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    t = res.t
    ax = axes[0]
    ax.plot(t, res.body["heave"] * 1e3, color="k", lw=0.8, label="heave [mm]")
    ax.set_ylabel("heave [mm]")
    ax2 = ax.twinx()
    for d, c in (("pitch", "tab:blue"), ("roll", "tab:red")):
        if d in res.body:
            ax2.plot(t, np.degrees(res.body[d]), color=c, lw=0.8, label=f"{d} [deg]")
    ax2.set_ylabel("pitch, roll [deg]")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right", ncol=3)
    colors = pipe_colors(max(len(res.seats), 1))
    for (name, a), c in zip(res.seats.items(), colors):
        axes[1].plot(t, a["a_z"], color=c, lw=0.7, label=f"{name} a_z")
        axes[1].plot(t, a["a_x"], color=c, lw=0.5, ls="--", label=f"{name} a_x")
        if res.vehicle.kind == "full_car":
            axes[1].plot(t, a["a_y"], color=c, lw=0.5, ls=":", label=f"{name} a_y")
    axes[1].set_ylabel("seat acceleration [m/s^2]")
    if res.seats:
        axes[1].legend(fontsize=7, loc="upper right", ncol=3)
    colors = pipe_colors(len(res.corners))
    for (name, c), col in zip(res.corners.items(), colors):
        axes[2].plot(t, c["travel"] * 1e3, color=col, lw=0.7, label=name)
        axes[3].plot(t, c["tyre_force"], color=col, lw=0.7, label=name)
    static = min(res.static_tyre_load.values())
    axes[3].axhline(-static, color="0.4", lw=0.8, ls="--", label="tyre lifts")
    axes[2].set_ylabel("travel [mm]")
    axes[3].set_ylabel("dynamic tyre load [N]")
    axes[2].legend(fontsize=7, loc="upper right", ncol=4)
    axes[3].legend(fontsize=7, loc="upper right", ncol=5)
    for a in axes:
        a.grid(True, alpha=0.3)
        if res.discard > 0:
            a.axvspan(t[0], res.discard, color="0.9", zorder=0)
    if span is not None:
        axes[-1].set_xlim(*span)
    axes[-1].set_xlabel("time [s]" + (" (grey: left out of the measures)" if res.discard > 0 else ""))
    default = (f"{res.vehicle.kind.replace('_', ' ')}, nonlinear march: ISO 8608 class {res.road_class} at "
               f"{res.speed:g} m/s, seed {res.seed}")
    return finish_figure(fig, path, title or default), axes
