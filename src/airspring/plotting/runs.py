"""Figures of the results that had none: a quarter car's road run, a switching run, the linear
model of every pipe, an identification. Drawn on :class:`matplotlib.figure.Figure` (no pyplot
state); each function returns ``(fig, axes)`` and saves to ``path`` if given."""

from __future__ import annotations

import numpy as np

from .common import finish_figure, log_frequency_axis, motion_axes, new_figure, pipe_colors

__all__ = ["plot_road_run", "plot_switching", "plot_linear", "plot_identification"]


def plot_road_run(res, path=None, *, title=None):
    """A :class:`~airspring.analysis.quarter_car.RoadRun`: body acceleration, suspension travel
    and dynamic tyre load against time, one line per pipe."""
    fig = new_figure(figsize=(7, 6.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for run, color, name in zip(res.results, pipe_colors(len(res.pipes)), res.pipes):
        sig = run.signals
        axes[0].plot(run.t, sig.get("a", np.full_like(run.t, np.nan)), color=color, lw=0.8, label=name)
        axes[1].plot(run.t, sig.get("travel", run.z - run.z[0]) * 1e3, color=color, lw=0.8)
        axes[2].plot(run.t, sig.get("tyre_force", np.full_like(run.t, np.nan)), color=color, lw=0.8)
    for ax, label in zip(axes, ("body acceleration [m/s^2]", "travel [mm]", "dynamic tyre load [N]")):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    default = f"ISO 8608 class {res.road_class} at {res.speed:g} m/s"
    return finish_figure(fig, path, title or default), axes


def plot_switching(res, path=None, *, title=None):
    """A :class:`~airspring.solvers.switching.SwitchingResult`: the displacements and the valve's
    position against time."""
    r = res.result
    fig = new_figure(figsize=(7, 5), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    motion_axes(a1, r)
    a2.step(r.t, res.valve, where="post")
    a2.set_yticks(range(len(res.positions)), [str(p) for p in res.positions])
    a2.set_ylabel("valve")
    a2.set_xlabel("time [s]")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    return finish_figure(fig, path, title or r.name), (a1, a2)


def plot_linear(res, path=None, *, title=None):
    """A :class:`~airspring.analysis.linear.LinearResult`: each pipe's linear X/Y (mass rig; the
    quarter car's body over road with ``[wheel]``) from 0.1 to 30 Hz, its f_n marked."""
    fig = new_figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.subplots()
    f = np.geomspace(0.1, 30.0, 400)
    for model, color, name in zip(res.models, pipe_colors(len(res.pipes)), res.pipes):
        ax.loglog(f, np.abs(model.transmissibility(f)), color=color, label=name)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("|X/Y| (linear) [-]")
    log_frequency_axis(ax)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return finish_figure(fig, path, title or "linear model"), ax


def plot_identification(res, path=None, *, title=None):
    """An :class:`~airspring.fit.identification.IdentificationResult`: each target's f_n and
    damping ratio against the identified model's."""
    fig = new_figure(figsize=(7, 3.5), layout="constrained")
    a1, a2 = fig.subplots(1, 2)
    names = [t.pipe for t in res.targets]
    x = np.arange(len(names))
    a1.bar(x - 0.2, [t.natural_frequency for t in res.targets], 0.4, label="target")
    a1.bar(x + 0.2, [a[0] for a in res.achieved], 0.4, label="identified")
    a2.bar(x - 0.2, [t.damping_ratio for t in res.targets], 0.4)
    a2.bar(x + 0.2, [a[1] for a in res.achieved], 0.4)
    for ax, label in ((a1, "f_n [Hz]"), (a2, "damping ratio [-]")):
        ax.set_xticks(x, names)
        ax.set_ylabel(label)
    a1.legend(fontsize=8)
    return finish_figure(fig, path, title or "identification"), (a1, a2)
