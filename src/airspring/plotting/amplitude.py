"""The amplitude-dependence figure: f_n and damping ratio against the spring's travel amplitude
(log x), a colour per pipe, the step sweep solid with circles, the sine sweep dashed with squares,
each sweep's linear model (its a -> 0 limit) dotted."""

from __future__ import annotations

import numpy as np

from .common import finish_figure, new_figure, pipe_colors

__all__ = ["plot_amplitude"]


def plot_amplitude(res, path=None, *, title=None):
    """Figure of an :class:`~airspring.analysis.amplitude.AmplitudeResult`; returns ``(fig, (ax_f, ax_zeta))``."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    fig = new_figure(figsize=(9.0, 3.8), layout="constrained")
    ax_f, ax_z = fig.subplots(1, 2)
    colors = pipe_colors(len(res.pipes))
    sweeps = [("step", res.sizes * 1e3, res.step_f_n, res.step_damping_ratio, res.step_linear_f_n,
               res.step_linear_damping_ratio, "o-", "step"),
              ("sine", res.amplitudes * 1e3, res.sine_f_n, res.sine_damping_ratio, res.sine_linear_f_n,
               res.sine_linear_damping_ratio, "s--", "sine")]
    for i, p in enumerate(res.pipes):
        for _, a, fn, xi, lf, lx, style, label in sweeps:
            if not a.size:
                continue
            for ax, y, lin in ((ax_f, fn[i], lf[i]), (ax_z, xi[i], lx[i])):
                ax.plot(a, np.where(np.isfinite(y), y, np.nan), style, color=colors[i], lw=1.3, ms=4,
                        label=f"{p}, {label}" if len(res.pipes) > 1 else label)
                if np.isfinite(lin):
                    ax.axhline(lin, color=colors[i], lw=0.8, ls=":")
    for ax, label in ((ax_f, "f_n [Hz]"), (ax_z, "damping ratio [-]")):
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("travel amplitude: step size or sine amplitude [mm]")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    if ax_f.lines:
        ax_f.legend(fontsize=7, title="dotted: linear model (a -> 0)", title_fontsize=7)
    fig = finish_figure(fig, path, title)
    return fig, (ax_f, ax_z)
