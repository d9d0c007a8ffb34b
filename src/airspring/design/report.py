"""The Markdown report of a design: the recommendation and why (the binding limits, the worst mass,
how f_tr moves with the mass, the pipe pair, the infeasible regions, the search)."""

from __future__ import annotations

import math

import numpy as np

from ..io.tables import markdown_table
from ..units import format_litres as litres
from .evaluate import REASONS, Evaluator, closed_forms, paper_laws

__all__ = ["design_report", "model_used", "span", "masses_text"]


def span(lo: float, hi: float, fmt: str = "g", unit: str = "") -> str:
    """``"lo-hi unit"``, or the one value where both ends print alike (a single mass)."""
    a, b = format(lo, fmt), format(hi, fmt)
    return (a if a == b else f"{a}-{b}") + (f" {unit}" if unit else "")


def masses_text(masses) -> str:
    """``"masses 80-200 kg (9 points)"``, or ``"mass 120 kg"`` for one."""
    m = np.asarray(masses, float)
    return f"mass {m[0]:g} kg" if m.size == 1 else f"masses {m.min():g}-{m.max():g} kg ({m.size} points)"


def model_used(spec) -> str:
    """Which linear model the design's numbers come from, in words (:func:`_model_used`), and, where
    a pipe's flow law has a conductance that depends on the amplitude
    (:attr:`~airspring.physics.flow.FlowLaw.amplitude_dependent`), that they are its zero-amplitude
    limit."""
    text = _model_used(spec)
    amp = sorted({p.law for p in spec.pipes if getattr(p.flow_law_class(), "amplitude_dependent", True)})
    if amp:
        text += (f". These numbers are the zero-amplitude limit of the flow law{'s' if len(amp) > 1 else ''} "
                 f"{', '.join(amp)}: {'their conductances depend' if len(amp) > 1 else 'its conductance depends'} "
                 "on the amplitude, so the damping and the peak |X/Y| hold only as the amplitude tends to 0; check "
                 "the chosen design at a real amplitude with the nonlinear model (airspring transmissibility) or "
                 "the equivalent linearization (airspring linear CONFIG --amplitude A)")
    return text


def _model_used(spec) -> str:
    """The linear model in words: the paper's closed forms (eqs. 25-40) for the paper's laws, the
    closed forms with each pipe's own law through its conductance where they hold, else the linear
    model of every design point."""
    laws = sorted({p.law for p in spec.pipes})
    if paper_laws(spec):
        return (f"the paper's closed forms, eqs. (25)-(40) (eq. 13 flow in every pipe, {spec.base.gas.thermal} "
                "chambers), with K_VS = n P A_s kappa / V_s and K_VSR = n P A_s kappa / (V_s + V_r)")
    if closed_forms(spec):
        states = sorted({p.name for p in spec.pipes if p.flow_law_class().state_names})
        return (f"the closed forms, eqs. (25)-(40) ({spec.base.gas.thermal} chambers, K_VS = n P A_s kappa / V_s, "
                f"K_VSR = n P A_s kappa / (V_s + V_r)), with each pipe's own flow law ({', '.join(laws)}) "
                "linearized at each mass's static pressure: W = n R T G / V_r with its small-signal conductance G"
                + (f", which for {'every pipe (all have' if len(states) == len(spec.pipes) else 'the pipes with'} the "
                   f"air column's inertance{')' if len(states) == len(spec.pipes) else ' (' + ', '.join(states) + ')'} depends on the "
                   "frequency, G(s) = 1 / (R + s l / A_p), so their X/Y keeps the Helmholtz mode and the curves of "
                   "different pipes cross f_tr only approximately" if states else "")
                + "; C_r below is each pipe's restriction (pi D^4 / (128 mu l), or the equivalent of its conductance)")
    return (f"the linear model of every design point (LinearModel.from_suspension: the pipes' laws "
            f"{', '.join(laws)}, {spec.base.gas.thermal} chambers), beyond the paper's closed forms; K = k(0), "
            "K_S = k(infinity) and K_VS = K_S - K_AS of that model (the closed forms' K_VS = n P A_s kappa / V_s "
            "does not hold for these laws)")


def design_report(r) -> str:
    """The Markdown report of a :class:`~airspring.design.DesignResult` (see its :meth:`report`)."""
    spec = r.spec
    kind = r.kind
    obj_name = "|X/Y|_tr" if kind == "transition" else "a_w"
    obj_text = (f"{r.objective:.4g}" if kind == "transition" else f"{r.objective:.4g} m/s^2")
    f = r.transition_frequency
    m = r.masses
    lines = [f"# Design for the switching strategy{': ' + spec.title if spec.title else ''}", ""]
    what = ("the worst-case |X/Y| at the transition frequency, eq. (40)" if kind == "transition" else
            f"the worst-case Wk-weighted r.m.s. acceleration a_w on an ISO 8608 class {spec.objective.road_class} "
            f"road at {spec.objective.speed:g} m/s (ideal switching, linear model)")
    lines += [f"Base `{spec.base_source}`, {masses_text(m)}; "
              f"objective: {what}.", "", f"Model: {model_used(spec)}.", ""]
    lim_vs, lim_vr = spec.spring_volume, spec.reservoir_volume
    best = int(np.argmax(r.transmissibility_at_transition))
    summary = [
        ("spring volume V_s", f"{litres(r.spring_volume)} (limits {litres(lim_vs[0])}-{litres(lim_vs[1])})"),
        ("reservoir volume V_r", f"{litres(r.reservoir_volume)} (limits {litres(lim_vr[0])}-{litres(lim_vr[1])})"),
        ("pipe below f_tr", f"`{r.pipe_below.name}`, C_r = {r.restriction_below:.3g} m^3/(Pa s)"),
        ("pipe above f_tr", f"`{r.pipe_above.name}`, C_r = {r.restriction_above:.3g} m^3/(Pa s)"),
        ("worst case", f"{obj_name} = {obj_text} at {r.worst_mass:g} kg"),
        ("worst-case |X/Y|_tr", f"{r.transmissibility_at_transition[best]:.4g} at {m[best]:g} kg "
                                f"(theta = {r.theta[best]:.4g})"),
        ("f_tr over the masses" if m.size > 1 else "f_tr", span(f.min(), f.max(), ".4g", "Hz")),
        (f"envelope RMS ({spec.objective.band[0]:g}-{spec.objective.band[1]:g} Hz, worst mass)",
         f"{r.envelope_rms:.4g}"),
    ]
    # markdown_table ends in a newline: joined, it leaves the blank line after the table
    lines.append(markdown_table(summary, ["", "recommendation"]))
    lines += ["## Why", ""]
    lines += _why_volumes(r)
    lines += _why_mass(r)
    lines += _why_ftr(r)
    lines += _why_pair(r)
    lines += _why_infeasible(r)
    ref = r.refinement
    lines += [f"- **Search.** {spec.grid} x {spec.grid} grid ({spec.spacing}) x {len(r.pairs)} pipe pairs: best grid "
              f"point V_s = {litres(r.grid_best['spring_volume'])}, V_r = {litres(r.grid_best['reservoir_volume'])}, "
              f"{obj_name} = {r.grid_best['objective']:.6g}; refinement: "
              + (f"{ref['method']}, {ref['nfev']} evaluations, {ref['end']:.6g}"
                 + (" (improved)" if ref["improved"] else " (no improvement: the grid point stands)")
                 if ref["method"] else ref["message"])
              + f"; {r.runtime:.2g} s.", ""]
    lines += ["## Per mass", ""]
    header = ["mass [kg]", "p_g [bar]", "theta", "f_tr [Hz]", "|X/Y|_tr", "envelope RMS"]
    if kind == "road":
        header += [f"a_w `{r.pipe_below.name}`", f"a_w `{r.pipe_above.name}`", "pipe used"]
    rows = []
    for i in range(m.size):
        row = [f"{m[i]:g}", f"{r.gauge_pressure[i] / 1e5:.4g}", f"{r.theta[i]:.4g}", f"{f[i]:.4g}",
               f"{r.transmissibility_at_transition[i]:.4g}", f"{r.envelope_by_mass[i]:.4g}"]
        if kind == "road":
            row += [f"{r.aw_by_mass[i, 0]:.4g}", f"{r.aw_by_mass[i, 1]:.4g}", f"`{r.road_pipe[i]}`"]
        rows.append(row)
    return "\n".join(lines) + "\n" + markdown_table(rows, header)


def _why_volumes(r) -> list[str]:
    spec = r.spec
    ev = Evaluator(spec)
    k = r.worst_index
    road = r.kind == "road"
    pair = r.pairs[r.pair_index]
    h = 1e-5
    # slopes at the recommendation, stepping inward from a limit: d theta / d ln V at the worst mass
    # and d(objective) / d ln V

    def theta(vs, vr):
        return float(ev.transition(np.array([vs]), np.array([vr]))[0][k, 0])

    def inward(key, v):
        lo, hi = getattr(spec, key)
        return -1.0 if v >= hi * (1 - 1e-9) else 1.0

    slopes = {}
    for key, name, v in (("spring_volume", "V_s", r.spring_volume), ("reservoir_volume", "V_r", r.reservoir_volume)):
        step = inward(key, v) * h
        vv = v * math.exp(step)
        args = (vv, r.reservoir_volume) if key == "spring_volume" else (r.spring_volume, vv)
        d_theta = (theta(*args) - theta(r.spring_volume, r.reservoir_volume)) / step
        d_obj = (ev.primary(*args, pair)[0] - r.objective) / step
        slopes[name] = (d_theta, d_obj)
    out = []
    binding = r.binding()
    held_by_ftr = [b for b in binding if b["limit"] == "limits.transition_frequency"]
    for key, name, v in (("spring_volume", "V_s", r.spring_volume), ("reservoir_volume", "V_r", r.reservoir_volume)):
        d_theta, d_obj = slopes[name]
        entries = [b for b in binding if b["limit"] == f"limits.{key}"]
        if road:
            why = (f"a_w {'falls' if d_obj < 0 else 'grows'} with {name} (d a_w / d ln {name} = {d_obj:.3g} m/s^2): "
                   + ("a larger reservoir lowers K = K_AS + K_VSR" if name == "V_r" else
                      "a larger spring lowers K_VS and K_VSR (so K_S and K)")
                   + ", so every pipe's resonance moves down, and on a road whose velocity spectrum is flat "
                     "(G_d ~ n^-2) the weighted acceleration grows with the stiffness")
            if name == "V_s" and d_obj < 0 < -d_theta:
                why += (f"; theta falls with V_s (d theta / d ln V_s = {d_theta:.3g}), the opposite of what eq. (40) "
                        "wants: on a stationary road the ideal rule keeps one pipe, and then the distance between "
                        "the two pipes' resonances (theta) does not matter, the softness does")
        else:
            if closed_forms(spec):
                physics = {"V_s": "K_VS = n P A_s kappa / V_s rises faster than K_VSR = n P A_s kappa / (V_s + V_r) "
                                  "as V_s shrinks, so K_S/K rises",
                           "V_r": "K_VSR = n P A_s kappa / (V_s + V_r) falls while K_S does not change"}[name]
            else:
                physics = {"V_s": "the closed spring's K_S = k(infinity) rises faster than K = k(0) as V_s shrinks "
                                  "(from the linear model of each point)",
                           "V_r": "K = k(0) falls while K_S = k(infinity) does not change "
                                  "(from the linear model of each point)"}[name]
            why = (f"theta {'grows' if d_theta > 0 else 'falls'} with {name} (d theta / d ln {name} = {d_theta:.3g} "
                   f"at {r.worst_mass:g} kg: {physics})")
        if entries:
            b = entries[0]
            slope = b["slope"]
            if not b.get("outside_feasible", True):
                still = "; beyond it the design would be infeasible"
            elif slope is not None and slope < 0:
                still = (f"; relaxing it would still lower the objective, by {abs(slope):.3g}"
                         f"{' m/s^2' if road else ''} per unit of ln {name}")
            else:
                still = ""
            side = "lower" if b["side"] == "low" else "upper"
            out.append(f"- **{name} at its {side} limit** ({litres(b['value'])}): "
                       f"{why}{still}. The limit binds.")
        elif held_by_ftr:
            b = held_by_ftr[0]
            out.append(f"- **{name} = {litres(v)}, inside its limits, held by the f_tr limit** ({b['value']:g} Hz at "
                       f"{b['mass']:g} kg): {why}; but f_tr^2 = 2 K_S K / (M (K_S + K)) grows as {name} "
                       f"{'shrinks' if name == 'V_s' else 'grows'} "
                       f"(both stiffnesses {'rise' if name == 'V_s' else 'fall'}), so {name} stops where f_tr meets "
                       "the limit.")
        else:
            out.append(f"- **{name} = {litres(v)}, inside its limits**: {why}; the objective is stationary there "
                       f"(d obj / d ln {name} = {d_obj:.3g}).")
    for b in binding:
        if b["limit"] == "spring stroke":
            out.append(f"- **The stroke.** V_s is within 0.1 % of kappa (z0 - min_height) = {litres(b['value'])}, "
                       "below which the spring's volume would vanish at min_height; the linear model holds only "
                       "for small strokes there (the compression ratio V_s / V_s(min_height) is huge).")
    vmin = spec.spring_volume_floor
    if vmin is not None and not road:
        if any(b["limit"] == "limits.spring_volume" and b["side"] == "low" for b in binding):
            out.append(f"  The physical floor is kappa (z0 - min_height) = {litres(vmin)}: "
                       f"at V_s = {litres(r.spring_volume)} "
                       f"the spring keeps only {litres(r.spring_volume - vmin)} at min_height "
                       f"(compression ratio {r.spring_volume / (r.spring_volume - vmin):.3g}), far outside the "
                       "small-stroke linear model; check large strokes with the nonlinear model.")
    both = sum(1 for b in binding if b["limit"].startswith("limits.") and b["name"] in ("V_s", "V_r")) == 2
    if not road and both:
        out.append("- **Trivial optimum.** The objective depends on the volumes only through theta, and theta is "
                   "monotonic in both, so eq. (40) is minimised at the corner (smallest V_s, largest V_r) unless an "
                   "f_tr limit cuts it off: the paper's conclusion, with the limits deciding how far it goes.")
    return out


def _why_mass(r) -> list[str]:
    spec, ev = r.spec, Evaluator(r.spec)
    t = ev.terms(np.array([[r.spring_volume]]), np.array([[r.reservoir_volume]]))
    K_AS, K_S = t["K_AS"][:, 0], t["K_AS"][:, 0] + t["K_VS"][:, 0]
    m, th = r.masses, r.theta
    i0, i1 = 0, m.size - 1
    P = ev.P
    share0, share1 = K_AS[i0] / K_S[i0], K_AS[i1] / K_S[i1]
    lam = spec.base.spring.area_slope
    trend = "falls" if th[i1] < th[i0] else "rises"
    if m.size == 1:
        out = [f"- **One mass, {m[0]:g} kg.** theta = {th[0]:.4g} there: p_g = M g / A_s = "
               f"{r.gauge_pressure[0] / 1e5:.3g} bar sets K_AS = -p_g lambda, while K_VS and K_VSR follow the absolute "
               f"P = p_g + p_atm = {P[0] / 1e5:.3g} bar. "
               + (f"K_AS is common to K_S and K, and its share of K_S ({share0:.0%}) pulls theta^2 = K_S/K toward 1: "
                  "a heavier load (a higher p_g, a larger share) would lower theta and raise |X/Y|_tr." if lam < 0 else
                  f"With lambda = {lam:.3g} m^2/m > 0, K_AS is negative and raises theta: a lighter load would be "
                  "worse for |X/Y|_tr.")]
    else:
        out = [f"- **Worst mass {r.worst_mass:g} kg.** theta {trend} from {th[i0]:.4g} at {m[i0]:g} kg to {th[i1]:.4g} at "
               f"{m[i1]:g} kg: p_g = M g / A_s goes {r.gauge_pressure[i0] / 1e5:.3g} -> {r.gauge_pressure[i1] / 1e5:.3g} bar "
               f"and K_AS = -p_g lambda with it (in proportion), while K_VS and K_VSR grow only with the absolute "
               f"P = p_g + p_atm ({P[i0] / 1e5:.3g} -> {P[i1] / 1e5:.3g} bar). "
               + ("K_AS is common to K_S and K, so its growing share of K_S "
                  f"({share0:.0%} -> {share1:.0%}) pulls theta^2 = K_S/K toward 1: the heaviest mass has the smallest "
                  "theta and the largest |X/Y|_tr." if lam < 0 else
                  f"With lambda = {lam:.3g} m^2/m > 0, K_AS is negative and a growing |K_AS| raises theta: the "
                  "lightest mass is the worst for |X/Y|_tr.")]
    if r.kind == "road":
        out[0] = out[0].replace(f"- **Worst mass {r.worst_mass:g} kg.**", "- **theta against mass.**")
        fn = []
        for i in (i0, i1):
            lm = dict(zip((r.pipe_below.name, r.pipe_above.name), r.linear_models(m[i])))[r.road_pipe[i]]
            fn.append(lm.natural_frequency)
        if m.size == 1:
            out.insert(0, f"- **a_w at {m[0]:g} kg** ({r.objective:.4g} m/s^2 with `{r.road_pipe[0]}`): its natural "
                          f"frequency is {_fmt(fn[0])} Hz, where the resonance sits in the road's acceleration "
                          "spectrum, net of damping.")
        else:
            out.insert(0, f"- **Worst mass {r.worst_mass:g} kg** for a_w ({r.objective:.4g} m/s^2; "
                          f"{r.aw_by_mass.min(axis=1).min():.4g} m/s^2 at best): the used pipe's natural frequency goes "
                          f"{_fmt(fn[0])} Hz at {m[i0]:g} kg -> {_fmt(fn[1])} Hz at {m[i1]:g} kg (the stiffnesses grow "
                          "less than M because P carries p_atm); the worst mass is where the resonance sits highest in "
                          "the road's acceleration spectrum, net of damping.")
    return out


def _why_ftr(r) -> list[str]:
    ev = Evaluator(r.spec)
    t = ev.terms(np.array([[r.spring_volume]]), np.array([[r.reservoir_volume]]))
    K_S = t["K_AS"][:, 0] + t["K_VS"][:, 0]
    fs = np.sqrt(K_S / r.masses) / (2 * math.pi)
    fac = np.sqrt(2.0 / (r.theta**2 + 1.0))
    f, m = r.transition_frequency, r.masses
    i0, i1 = 0, m.size - 1
    direction = "falls" if f[i1] < f[i0] else "rises"
    if m.size == 1:
        text = (f"- **f_tr at {m[0]:g} kg.** f_tr = f_s sqrt(2/(theta^2+1)) = {f[0]:.4g} Hz, with f_s = sqrt(K_S/M)/2 pi "
                f"= {fs[0]:.4g} Hz and sqrt(2/(theta^2+1)) = {fac[0]:.4g}. At another load f_tr moves (K_S grows less "
                "than M because P carries p_atm): a switching controller must know the load.")
        lim = r.spec.transition_frequency
        if lim is not None:
            text += f" Limit {lim[0]:g}-{lim[1]:g} Hz" + (" (binding)." if any(
                b["limit"] == "limits.transition_frequency" for b in r.binding()) else " (not binding).")
        return [text]
    text = (f"- **f_tr moves with the mass.** f_tr = f_s sqrt(2/(theta^2+1)) {direction} from {f[i0]:.4g} Hz at "
            f"{m[i0]:g} kg to {f[i1]:.4g} Hz at {m[i1]:g} kg: f_s = sqrt(K_S/M)/2 pi goes {fs[i0]:.4g} -> {fs[i1]:.4g} Hz "
            f"(K_S grows less than M because P carries p_atm) while sqrt(2/(theta^2+1)) goes {fac[i0]:.4g} -> "
            f"{fac[i1]:.4g} as theta changes. A switching controller must know the load: switching at the f_tr "
            f"of another mass costs up to the gap between the two pipes' curves there.")
    lim = r.spec.transition_frequency
    if lim is not None:
        text += f" Limit {lim[0]:g}-{lim[1]:g} Hz" + (" (binding)." if any(
            b["limit"] == "limits.transition_frequency" for b in r.binding()) else " (not binding).")
    return [text]


def _why_pair(r) -> list[str]:
    spec = r.spec
    ev = Evaluator(spec)
    one = ev.evaluate([r.spring_volume], [r.reservoir_volume])
    sec = one["secondary"][0]
    order = np.argsort(sec)
    names = [p.name for p in spec.pipes]
    ranked = ", ".join(f"({names[spec.pairs[q][0]]}, {names[spec.pairs[q][1]]}) {sec[q]:.6g}" for q in order[:3])
    extreme = (0, len(spec.pipes) - 1)
    chosen = spec.pairs[r.pair_index]
    k = r.worst_index
    lm_b, lm_a = r.linear_models(r.masses[k])
    def mode(lm) -> str:
        eps = "" if lm.epsilon is None else f"epsilon = {lm.epsilon:.3g}, "
        hz = getattr(lm, "helmholtz_frequency", None)
        air = "" if hz is None else f"; its air column resonates at {hz:.3g} Hz (damping ratio {_fmt(lm.helmholtz_damping_ratio)})"
        return f"{eps}damping ratio {_fmt(lm.damping_ratio)} at {_fmt(lm.natural_frequency)} Hz{air}"

    damp = (f"at {r.worst_mass:g} kg `{r.pipe_below.name}` has {mode(lm_b)}; `{r.pipe_above.name}` {mode(lm_a)}")
    if r.kind == "transition":
        text = ("- **Pipe pair.** |X/Y|_tr is the same for every pipe (the transition point is a fixed point in "
                "epsilon, and epsilon is proportional to C_r), so the pipes only shape the curves on either side: "
                "|X/Y| rises with epsilon below f_tr and falls above it (eq. 38 has the one root), so the smallest "
                "C_r is the best pipe at every frequency below f_tr and the largest at every frequency above. ")
        if tuple(chosen) == extreme:
            text += (f"The extreme pair of the catalogue, (`{r.pipe_below.name}`, `{r.pipe_above.name}`), has the "
                     "lowest envelope at every frequency and so the lowest RMS, as section 5 of the paper says. ")
        else:
            text += "The chosen pair is not the extreme one: the envelope's RMS ranks it first on this band. "
        text += f"Envelope RMS (worst mass), best three pairs: {ranked}. Note: {damp}; the extreme pipes are the "
        text += ("least damped, so a late or missed switch meets an almost undamped resonance (ideal switching "
                 "never does).")
        return [text]
    used = sorted(set(r.road_pipe))
    prim = one["primary"][0]
    rank_p = np.argsort(np.where(np.isfinite(prim), prim, np.inf))
    ranked_p = ", ".join(f"({names[spec.pairs[q][0]]}, {names[spec.pairs[q][1]]}) {prim[q]:.4g}" for q in rank_p[:3])
    text = (f"- **Pipe pair.** A stationary road excites a broad band, so the ideal PSD rule keeps one pipe per "
            f"mass: the one with the smaller a_w. Used here: {', '.join(f'`{u}`' for u in used)}. Worst-case a_w "
            f"at this design, best three pairs: {ranked_p} m/s^2. ")
    if len(used) == 1:
        text += ("One pipe wins at every mass, so every pair containing it ties on a_w; the tie is broken by the "
                 f"transition-switching envelope RMS (best three: {ranked}). ")
    text += f"Note: {damp}."
    return [text]


def _why_infeasible(r) -> list[str]:
    reasons = r.grid_reasons
    n_bad = int(np.count_nonzero(reasons))
    if not n_bad:
        return ["- **Feasibility.** Every grid point is feasible"
                + (f" (pressure {r.gauge_pressure.min() / 1e5:.3g}-{r.gauge_pressure.max() / 1e5:.3g} bar within "
                   f"{r.spec.pressure[0] / 1e5:g}-{r.spec.pressure[1] / 1e5:g} bar)" if r.spec.pressure else "")
                + "."]
    parts = []
    for bit, text in REASONS.items():
        mask = (reasons & bit) != 0
        if mask.any():
            iv, ir = np.nonzero(mask)
            parts.append(f"{text}: {int(mask.sum())} points (V_s {litres(r.grid_spring_volume[iv].min())}-"
                         f"{litres(r.grid_spring_volume[iv].max())}, V_r {litres(r.grid_reservoir_volume[ir].min())}-"
                         f"{litres(r.grid_reservoir_volume[ir].max())})")
    ok = reasons == 0
    cols = []
    for j in sorted({0, reasons.shape[1] - 1}):
        vs = r.grid_spring_volume[ok[:, j]]
        cols.append(f"at V_r = {litres(r.grid_reservoir_volume[j])}: "
                    + (f"V_s {litres(vs.min())}-{litres(vs.max())}" if vs.size else "none"))
    return [f"- **Infeasible regions** ({n_bad} of {reasons.size} grid points, hatched on the chart): "
            + "; ".join(parts) + f". Feasible {', '.join(cols)}."]


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.3g}"

