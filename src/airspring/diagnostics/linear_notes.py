"""The notes of a linear result: what its zero-amplitude model leaves out (a pipe law whose
conductance depends on the amplitude, a friction law at its tangent) and an overdamped body mode
whose f_n is none (:class:`~airspring.diagnostics.validity.ValidityNote` records, like a run's)."""

from __future__ import annotations

import numpy as np

from .validity import ValidityNote

__all__ = ["small_amplitude_notes", "overdamped_notes", "air_column_notes", "air_column_modes"]


def small_amplitude_notes(suspension, *, advice: str | None = None) -> list:
    """The ``small_amplitude_limit`` notes of a linear result of ``suspension``: one per pipe
    whose flow law's conductance depends on the amplitude (its class's
    :attr:`~airspring.physics.flow.FlowLaw.amplitude_dependent`), none for laminar laws or a
    closed spring. ``advice``: what to run instead (default: the nonlinear model, or the
    equivalent linearization at an amplitude)."""
    if advice is None:
        advice = ("for a real amplitude use the nonlinear model (--model nonlinear) or the equivalent "
                  "linearization at an amplitude (airspring linear CONFIG --amplitude A)")
    notes = []
    for v in suspension.variants():
        pipe = v.pipe
        if pipe is None:
            continue
        law = pipe.flow_law_class()
        if getattr(law, "amplitude_dependent", True):
            notes.append(ValidityNote("small_amplitude_limit", 0.0, 0.0, v.name, advice=advice,
                                      detail=f"the flow law {pipe.law!r}"))
    from ..model.force_elements import linear_elements

    for slot, name, k, c, kept in linear_elements(suspension)[1]:
        what = (f"a stiffness of {k:.4g} N/m" + (f" and {c:.4g} N*s/m" if c else "")
                + (f", its linear part kept as law {kept!r}" if kept != "kelvin_voigt" else "" if c else ", no damping"))
        notes.append(ValidityNote("friction_tangent", 0.0, 0.0, suspension.name, advice=advice,
                                  detail=f"the force law {name!r} of [spring.{slot}] at its tangent at rest ({what})"))
    return notes


def overdamped_time_constant(notes) -> float | None:
    """The time constant [s] of the ``overdamped`` note among ``notes`` (:func:`overdamped_notes`:
    ``1/|s|`` of the body mode's slowest real pole, what a step settles with); None if there is none."""
    return next((float(n.value) for n in notes if n.kind == "overdamped"), None)


def overdamped_notes(name: str, system, body, *, mode: str = "mass mode", labels=None) -> list:
    """The ``overdamped`` note of a linear model whose body mode is overdamped: its pole ``body``
    (picked by the participation of x, v: :meth:`LinearSystem.mode
    <airspring.model.linearize.LinearSystem.mode>`) is real, so the model reports no f_n or damping
    ratio (never another mode's frequency). The note gives the mode's real poles
    (:func:`~airspring.model.linearize.mode_real_poles`), the time constant of the slowest
    (``tau = 1/|s|``, what a step settles with) and the modes that do oscillate (an air column,
    a wheel hop), named as not the suspension's. None if ``body`` is None or oscillates.

    Parameters
    ----------
    name : str
        The pipe.
    system : LinearSystem
        The rig's linear system (the mass rig's, or the quarter car's).
    body : complex or None
        The body mode's pole.
    mode : str
        What the body mode is called in the message (``"mass mode"``, ``"quarter car's body mode"``).
    labels : (poles, names), optional
        The model's poles and their names as it reports them (its ``pole_modes``), to name the
        oscillating ones alike; default the names by participation
        (:func:`~airspring.model.linearize.mode_names`).
    """
    from ..model.linearize import damp, mode_names, mode_real_poles, time_constants

    real = mode_real_poles(system.A, system.state_names, "body", body, system.basis, system.scales)
    if not real.size:
        return []
    if labels is None:
        lam = np.linalg.eig(np.asarray(system.A, float))[0]
        names = mode_names(system.A, system.state_names, system.basis, system.scales)
    else:
        lam, names = np.asarray(labels[0], complex), list(labels[1])
    others = sorted({(float(damp(p)[0]), n) for p, n in zip(lam, names) if p.imag > 1e-12 * abs(p)})
    advice = ""
    if others:
        advice = ("the poles that oscillate are other modes', not the suspension's f_n: "
                  + ", ".join(f"{f:.4g} Hz ({n})" for f, n in others))
    return [ValidityNote("overdamped", float(time_constants(real)[0]), 0.0, name, advice=advice, detail=mode,
                         poles=tuple(float(p) for p in real))]


def air_column_modes(vehicle, modes, weighting: str = "k") -> tuple[list, dict]:
    """``(modes, lossy)``: the pneumatic ``modes`` of a linear vehicle that oscillate inside the
    ``weighting``'s band with at least a fifth of their spring participation in corners whose
    flow law is amplitude dependent, and those corners (name -> law)."""
    from ..signals.comfort import WEIGHTINGS

    w = WEIGHTINGS[weighting]
    lossy = {c.name: c.suspension.pipe.law for c in vehicle.corners
             if c.suspension.pipe is not None
             and getattr(c.suspension.pipe.flow_law_class(), "amplitude_dependent", True)}
    hits = []
    for m in modes:
        if not m.name.startswith("pneumatic") or m.frequency is None or not w.f1 <= m.frequency <= w.f2:
            continue
        springs = {g.split(" ", 1)[1]: p for g, p in m.participation.items() if g.startswith("spring ")}
        total = sum(springs.values())
        share = sum(p for label, p in springs.items() if any(c in lossy for c in label.split("+")))
        if total > 0 and share >= 0.2 * total:
            hits.append(m)
    return hits, lossy


def air_column_notes(run, modes, *, weighting: str = "k", around: float = 0.2) -> list:
    """The ``amplitude_mode`` note of a linear vehicle's road run ``run``
    (:class:`~airspring.analysis.vehicle_road.VehicleRun`) with ``modes``
    (:meth:`~airspring.model.vehicle_linear.VehicleLinear.modes`): its pneumatic modes (the
    corners' air columns, their Helmholtz modes) that oscillate inside the comfort ``weighting``'s
    band (ISO 2631-1 Wk: 0.4-100 Hz) are damped by corners whose flow law's conductance depends on
    the amplitude (:attr:`~airspring.physics.flow.FlowLaw.amplitude_dependent`: ``pipe``,
    ``orifice``). The linear vehicle takes that law at its zero-amplitude limit, the least damping
    it has; at the road's amplitude its turbulent losses damp the air columns harder, so the
    seats' weighted accelerations and N_MV near those modes are overstated (the march, ``airspring
    vehicle CONFIG --march``, has the amplitude's answer).

    The note gives what the linear run knows: the modes' frequencies and damping ratios, the
    corners' r.m.s. travel, and each seat's share of its Wk mean square within ``around`` (20 %)
    of the modes' frequencies, ``int_{band} |W_k|^2 G_az df / int |W_k|^2 G_az df`` [-] (the share
    the modes' damping governs). Value the lowest such mode's frequency [Hz], limit 0, ``band``
    the weighting's. None (an empty list) without such a mode, e.g. for laminar-law corners."""
    from ..signals.comfort import WEIGHTINGS, weighting_response

    vehicle = run.linear.vehicle
    w = WEIGHTINGS[weighting]
    hits, lossy = air_column_modes(vehicle, modes, weighting)
    if not hits:
        return []
    fs = [m.frequency for m in hits]
    zs = [m.damping_ratio for m in hits]
    lo, hi = min(fs) * (1 - around), max(fs) * (1 + around)
    inside = (run.f >= lo) & (run.f <= hi)
    wk2 = np.abs(weighting_response(run.f, weighting)) ** 2
    shares = []
    for seat in vehicle.seats:
        g = run._psd("a_z", seat.name) * wk2
        tot = float(np.trapezoid(g, run.f))
        shares.append(f"{seat.name} {np.trapezoid(np.where(inside, g, 0.0), run.f) / tot:.0%}" if tot > 0 else "")
    travel = [d["travel_rms"] for d in run.corners().values()]
    laws = sorted(set(lossy.values()))

    def span(xs, fmt):
        a, b = min(xs), max(xs)
        return format(a, fmt) if f"{a:{fmt}}" == f"{b:{fmt}}" else f"{a:{fmt}}-{b:{fmt}}"

    detail = (f"{len(hits)} pneumatic mode{'s' if len(hits) > 1 else ''} (air column) at {span(fs, '.4g')} Hz, "
              f"damping ratio {span(zs, '.3g')} at the zero-amplitude limit of the flow law "
              f"{', '.join(map(repr, laws))} of {', '.join(lossy)}; "
              f"corner travel r.m.s. {span([t * 1e3 for t in travel], '.3g')} mm"
              + (f"; share of the Wk mean square within {around:.0%} of these modes: "
                 + ", ".join(s for s in shares if s) if any(shares) else ""))
    return [ValidityNote("amplitude_mode", float(min(fs)), 0.0, vehicle.name, band=(w.f1, w.f2), detail=detail,
                         advice="run `airspring vehicle CONFIG --march` for the response at the road's amplitude, "
                                "or --equivalent for the linear vehicle at the pipes' equivalent resistance "
                                "(docs/full_car.md, linear and marched: when they differ)")]
