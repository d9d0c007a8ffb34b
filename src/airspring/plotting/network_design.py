"""The chart of a network design (:class:`~airspring.design.network_result.NetworkDesignResult`):
each valve state's transmissibility |T| at the design with the lower envelope and the cases (a
frequency: a marker on its scheduled state's curve; a band: shaded), and each state's static
stiffness and natural frequency with the cases' targets."""

from __future__ import annotations

import numpy as np

from .common import finish_figure, log_frequency_axis, new_figure, pipe_colors

__all__ = ["plot_network_design"]


def plot_network_design(r, path=None, *, title=None):
    """Chart of a network design ``r``; returns ``(fig, axes)`` and saves it (atomically) if ``path``
    is given."""
    from ..analysis.strategy.stiffness import lower_envelope, valve_state_systems

    spec = r.spec
    fig = new_figure(figsize=(11, 4.6), layout="constrained")
    a1, a2 = fig.subplots(1, 2, width_ratios=[1.5, 1])
    colors = pipe_colors(len(r.states))
    tm = [c.mass for c in spec.cases if c.transmits]
    if tm:
        m = tm[0]
        sys = valve_state_systems(r.suspension(m), spec.positions, "mass")
        f = np.geomspace(spec.band[0], spec.band[1], 400)
        for k, s in enumerate(r.states):
            a1.plot(f, np.abs(np.asarray(sys[s].frequency_response(f), complex).reshape(-1)), color=colors[k], label=s)
        _, env = lower_envelope(f, sys)
        a1.plot(f, env, color="k", lw=2.5, alpha=0.35, label="lower envelope")
        for c, case in enumerate(spec.cases):
            if not case.transmits or case.mass != m:
                continue
            k = r.states.index(r.schedule[c])
            if case.kind == "band":
                a1.axvspan(*case.band, color=colors[k], alpha=0.12)
                a1.text(np.sqrt(case.band[0] * case.band[1]), 0.97, f"{case.name}: {r.schedule[c]}", fontsize=7,
                        ha="center", va="top", transform=a1.get_xaxis_transform())
            else:
                a1.plot(case.frequency, r.objectives[c, k], "o", color=colors[k], mec="k", ms=7)
                a1.annotate(f"{case.name}: {r.schedule[c]}", (case.frequency, r.objectives[c, k]), fontsize=7,
                            xytext=(4, 6), textcoords="offset points")
        a1.set_yscale("log")
        log_frequency_axis(a1)
        a1.set_xlabel("frequency [Hz]")
        a1.set_ylabel("|T| = |X/Y| [-]")
        a1.set_title(f"each valve state at the design, {m:g} kg", fontsize=9)
        a1.grid(True, which="both", alpha=0.3)
        a1.legend(fontsize=7)
    else:
        a1.axis("off")
        a1.text(0.5, 0.5, "no transmissibility case", ha="center", va="center", transform=a1.transAxes)
    x = np.arange(len(r.states))
    width = 0.8 / len(spec.masses)
    for i, m in enumerate(spec.masses):
        a2.bar(x + (i - (len(spec.masses) - 1) / 2) * width, r.natural_frequency[i], width,
               color=[colors[k] for k in range(len(r.states))], alpha=0.5 + 0.5 * (i + 1) / len(spec.masses),
               edgecolor="k", label="the base's load" if m is None else f"{m:g} kg")
    for c, case in enumerate(spec.cases):
        if case.kind == "natural_frequency":
            a2.axhline(case.target, color="C3", ls="--", lw=0.9)
            a2.text(x[-1] + 0.45, case.target, f"{case.name}: {r.schedule[c]}", fontsize=7, ha="right", va="bottom")
    a2.set_xticks(x, r.states, rotation=20, fontsize=7)
    if all(m is None for m in spec.masses):  # no mass: the stiffness itself
        a2.cla()
        a2.bar(x, r.stiffness[0] / 1e3, 0.8, color=colors, edgecolor="k")
        for case in spec.cases:
            a2.axhline(case.target / 1e3, color="C3", ls="--", lw=0.9)
        a2.set_ylabel("K [kN/m]")
    else:
        a2.set_ylabel("f_n = sqrt(K/M) / 2 pi [Hz]")
    a2.set_title("static stiffness of each state", fontsize=9)
    a2.grid(True, axis="y", alpha=0.3)
    if len(spec.masses) > 1:
        a2.legend(fontsize=7)
    finish_figure(fig, path, title or spec.title or None)
    return fig, (a1, a2)
