"""Figures for the result objects. Every function returns ``(fig, axes)`` and, given ``path``,
saves the figure (atomically) as PNG. Figures are built with :class:`matplotlib.figure.Figure`
directly: no global pyplot state, no display needed."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import OutputError
from ..io.files import atomic_write

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["save", "plot_frequency_response", "plot_carding", "plot_step", "plot_simulation",
           "pipe_colors"]


def check_figure_path(path) -> str:
    """The format of a figure written to ``path`` (its suffix, PNG without one); an
    :class:`OutputError` naming ``path`` if matplotlib cannot write that format."""
    from matplotlib.backend_bases import FigureCanvasBase

    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    formats = FigureCanvasBase.get_supported_filetypes()
    if fmt not in formats:
        raise OutputError(f"{path}: cannot write a figure as {fmt!r}; give a name ending in one of "
                          f"{', '.join('.' + f for f in sorted(formats))} (no suffix: PNG)")
    return fmt


def save(fig: Figure, path, *, dpi: int = 120) -> None:
    """Save ``fig`` to ``path`` (format from the suffix, PNG by default, ``dpi`` dots per inch),
    atomically."""
    fmt = check_figure_path(path)
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=dpi)


def _figure(**kwargs) -> Figure:
    """A new :class:`matplotlib.figure.Figure`; matplotlib is imported on the first figure."""
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def pipe_colors(n: int):
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.85, max(n, 1))]


def log_frequency_axis(ax) -> None:
    """Log frequency axis labelled with plain numbers (0.5, 1, 2, 5 ...)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_xscale("log")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _finish(fig, path, title):
    if title:
        fig.suptitle(title)
    if path is not None:
        save(fig, path)
    return fig


def plot_frequency_response(res, path=None, *, layout: str = "overlay", title=None):
    """Modulus and phase against frequency (log axis) for each pipe of a FrequencyResponse."""
    npp = len(res.pipes)
    unit = "|k| [N/m]" if res.kind == "stiffness" else "|X/Y| [-]"
    colors = pipe_colors(npp)
    show_linear = res.model == "nonlinear"
    if layout == "grid":
        fig = _figure(figsize=(3.2 * npp, 5.2), layout="constrained")
        axes = fig.subplots(2, npp, sharex=True, squeeze=False)
        for i, p in enumerate(res.pipes):
            am, ap = axes[0, i], axes[1, i]
            am.plot(res.frequency, res.magnitude[i], color="k", lw=1.0, label=res.model)
            ap.plot(res.frequency, res.phase_deg[i], color="k", lw=1.0)
            if show_linear:
                am.plot(res.frequency, np.abs(res.linear[i]), color="C3", lw=2.2, alpha=0.55, label="linear")
                ap.plot(res.frequency, np.degrees(np.angle(res.linear[i])), color="C3", lw=2.2, alpha=0.55)
            am.set_title(f"({chr(97 + 2 * i)}) {p}", fontsize=9)
            ap.set_title(f"({chr(98 + 2 * i)}) {p}", fontsize=9)
            log_frequency_axis(ap)
            ap.set_xlabel("frequency [Hz]")
            am.grid(True, which="both", alpha=0.3)
            ap.grid(True, which="both", alpha=0.3)
            if res.kind == "transmissibility" and res.f_transition and res.f_transition[i]:
                am.axvline(res.f_transition[i], color="0.5", ls=":", lw=0.8)
            _mark_failures(am, [x.frequency for x in getattr(res, "failures", []) if x.pipe == p], "C3")
            _mark_failures(ap, [x.frequency for x in getattr(res, "failures", []) if x.pipe == p], "C3", label=False)
        axes[0, 0].set_ylabel(unit)
        axes[1, 0].set_ylabel("phase [deg]")
        if show_linear:
            axes[0, 0].legend(fontsize=8)
    else:
        fig = _figure(figsize=(7, 6), layout="constrained")
        axes = fig.subplots(2, 1, sharex=True)
        am, ap = axes
        for i, p in enumerate(res.pipes):
            am.plot(res.frequency, res.magnitude[i], color=colors[i], lw=1.4, label=f"{p} ({res.model})")
            ap.plot(res.frequency, res.phase_deg[i], color=colors[i], lw=1.4)
            if show_linear:
                am.plot(res.frequency, np.abs(res.linear[i]), color=colors[i], lw=1.0, ls="--")
                ap.plot(res.frequency, np.degrees(np.angle(res.linear[i])), color=colors[i], lw=1.0, ls="--")
        if res.kind == "transmissibility" and res.f_transition and res.f_transition[0]:
            am.axvline(res.f_transition[0], color="0.5", ls=":", lw=0.8, label="transition frequency")
        for i, p in enumerate(res.pipes):
            ff = [x.frequency for x in getattr(res, "failures", []) if x.pipe == p]
            _mark_failures(am, ff, colors[i], label=f"{p}: failed points" if ff else False)
            _mark_failures(ap, ff, colors[i], label=False)
        log_frequency_axis(ap)
        ap.set_xlabel("frequency [Hz]")
        am.set_ylabel(unit)
        ap.set_ylabel("phase [deg]")
        am.grid(True, which="both", alpha=0.3)
        ap.grid(True, which="both", alpha=0.3)
        am.legend(fontsize=8, title="dashed: linear" if show_linear else None, title_fontsize=8)
    return _finish(fig, path, title), axes


def _mark_failures(ax, frequencies, color, label="failed points") -> None:
    """Red-crossed ticks along the bottom of ``ax`` at the frequencies [Hz] of failed points (no
    verified steady state: their values are missing from the curves)."""
    if not len(frequencies):
        return
    f = np.asarray(frequencies, float)
    ax.vlines(f, 0.0, 1.0, transform=ax.get_xaxis_transform(), colors=color, linestyles=":", lw=0.8, alpha=0.8)
    ax.plot(f, np.full(f.size, 0.03), "x", color="C3", ms=6, mew=1.5, transform=ax.get_xaxis_transform(),
            label=label or None, clip_on=False)


def plot_carding(res, path=None, *, title=None):
    """Force against height, one panel per pipe (rows) and frequency (columns)."""
    npp, nf = len(res.pipes), res.frequency.size
    fig = _figure(figsize=(2.6 * nf + 0.5, 2.3 * npp + 0.5), layout="constrained")
    axes = fig.subplots(npp, nf, squeeze=False, sharex=True)
    for i, p in enumerate(res.pipes):
        for j, f in enumerate(res.frequency):
            ax = axes[i, j]
            z = np.append(res.height[i, j], res.height[i, j][0]) * 1e3
            F = np.append(res.force[i, j], res.force[i, j][0])
            ax.plot(z, F, color="k", lw=1.0)
            if not np.all(np.isfinite(F)):  # a failed loop: said in its panel
                ax.set_title(f"{p}, {f:g} Hz\nfailed: no steady state", fontsize=8, color="C3")
                ax.text(0.5, 0.5, "failed", transform=ax.transAxes, ha="center", va="center", color="C3")
            else:
                ax.set_title(f"{p}, {f:g} Hz\nE = {res.energy[i, j]:.3g} J, "
                             f"phi = {res.loss_angle[i, j]:.1f} deg", fontsize=8)
            ax.grid(True, alpha=0.3)
            if i == npp - 1:
                ax.set_xlabel("height z [mm]")
            if j == 0:
                ax.set_ylabel("force [N]")
    return _finish(fig, path, title), axes


def plot_step(res, path=None, *, normalized=False, title=None, ax=None):
    """Mass displacement after a base step, per pipe."""
    if ax is None:
        fig = _figure(figsize=(7, 4), layout="constrained")
        ax = fig.subplots()
    else:
        fig = ax.figure
    colors = pipe_colors(len(res.pipes))
    for i, p in enumerate(res.pipes):
        y = res.normalized[i] if normalized else res.x[i] * 1e3
        lab = f"{p}: f_n = {res.f_n[i]:.3f} Hz, xi = {res.damping_ratio[i]:.3f}"
        if not np.all(np.isfinite(res.x[i])):  # a failed run (its reason in res.failures)
            lab = f"{p}: failed"
        ax.plot(res.t, y, color=colors[i], lw=1.2, label=lab)
        ax.axhline(1.0 if normalized else res.x_final[i] * 1e3, color=colors[i], lw=0.6, ls=":")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("x / x_final [-]" if normalized else "x [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, title=f"{res.model}, step {res.size * 1e3:g} mm", title_fontsize=8)
    return _finish(fig, path, title), ax


def plot_simulation(res, path=None, title=None):
    """Displacement (or height) and pressures of a SimulationResult."""
    fig = _figure(figsize=(7, 5), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    if res.x is not None:
        a1.plot(res.t, res.x * 1e3, label="x (mass)")
        a1.plot(res.t, res.y * 1e3, label="y (base)", lw=0.8)
        a1.set_ylabel("displacement [mm]")
    else:
        a1.plot(res.t, res.z * 1e3, label="z (height)")
        a1.set_ylabel("height [mm]")
    a1.legend(fontsize=8)
    a2.plot(res.t, (res.ps - res.atmospheric_pressure) / 1e5, label="P_s - p_atm")
    a2.plot(res.t, (res.pr - res.atmospheric_pressure) / 1e5, label="P_r - p_atm")
    a2.set_ylabel("gauge pressure [bar]")
    a2.set_xlabel("time [s]")
    a2.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    return _finish(fig, path, title or res.name), (a1, a2)
