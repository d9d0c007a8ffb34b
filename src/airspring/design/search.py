"""The search: the best volumes and pipe pair of a spec.

The objective is evaluated on a grid over (V_s, V_r) for every pipe pair
(:class:`~airspring.design.evaluate.Evaluator`); the best feasible grid point is refined with
Nelder-Mead (bounded, in normalised volume coordinates; infeasible points are rejected, so the
refined design is feasible and never worse than the grid's best).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from ..units import format_litres
from .evaluate import LIMIT_RTOL, REASONS, Evaluator, lexicographic_best
from .report import span
from .result import DesignResult
from .spec import DesignSpec, InfeasibleDesignError, load_design_spec

__all__ = ["design"]


# --- the search ----------------------------------------------------------------------------------
def design(spec: DesignSpec | str | Path) -> DesignResult:
    """Find the volumes and pipe pair that minimise the spec's worst-case objective.

    Parameters
    ----------
    spec : DesignSpec or NetworkDesignSpec, or str or Path of a spec file

    Returns
    -------
    DesignResult
        With :attr:`~DesignResult.tradeoff` for a quarter-car spec with ``[objectives]``; a
        :class:`~airspring.design.network_result.NetworkDesignResult` for a network's spec.

    Raises
    ------
    InfeasibleDesignError
        If the pressure limits exclude a mass of the range (no volume changes ``p_g = M g / A_s``)
        or no grid point satisfies the other limits.
    ConfigError
        For a spec file with errors.
    """
    from scipy import optimize

    from .network_spec import NetworkDesignSpec

    started = time.perf_counter()
    if not isinstance(spec, (DesignSpec, NetworkDesignSpec)):
        spec = load_design_spec(spec)
    if isinstance(spec, NetworkDesignSpec):  # a network: sizes and a valve schedule (:mod:`.network_search`)
        from .network_search import network_design

        return network_design(spec)
    _check_pressure(spec)
    ev = Evaluator(spec)
    vs_axis, vr_axis = spec.axis("spring_volume"), spec.axis("reservoir_volume")
    VS, VR = np.meshgrid(vs_axis, vr_axis, indexing="ij")
    res = ev.evaluate(VS.ravel(), VR.ravel())
    n = spec.grid
    reasons = res["reasons"].reshape(n, n)
    if np.all(reasons != 0):
        raise InfeasibleDesignError(_infeasible_message(spec, res, reasons))
    f_tr = np.where(np.isfinite(res["f_tr"]), res["f_tr"], np.nan)
    ftr_range = np.stack([np.fmin.reduce(f_tr, axis=0), np.fmax.reduce(f_tr, axis=0)], axis=-1)
    iv, ip = lexicographic_best(res["primary"], res["secondary"])
    pairs = spec.pairs
    grid_best = {"spring_volume": float(VS.ravel()[iv]), "reservoir_volume": float(VR.ravel()[iv]),
                 "pair": [spec.pipes[pairs[ip][0]].name, spec.pipes[pairs[ip][1]].name],
                 "objective": float(res["primary"][iv, ip]), "envelope_rms": float(res["secondary"][iv, ip])}
    vs, vr, pair = grid_best["spring_volume"], grid_best["reservoir_volume"], pairs[ip]

    refinement = {"method": None, "success": None, "message": "not refined (search.refine = false)",
                  "nfev": 0, "improved": False, "start": grid_best["objective"], "end": grid_best["objective"]}
    if spec.refine:
        vs, vr, refinement = _refine(spec, ev, vs, vr, pair, grid_best["objective"], optimize)
        if not spec.objective.kind == "road":
            # the objective does not depend on the pair: choose it again at the refined design
            one = ev.evaluate([vs], [vr])
            ip = int(lexicographic_best(one["primary"], one["secondary"])[1])
            pair = pairs[ip]

    # the recommendation in detail
    one = ev.evaluate([vs], [vr], pipes=list(pair), pairs=[(0, 1)])
    theta, f_rec, T_rec = one["theta"][:, 0], one["f_tr"][:, 0], one["T_tr"][:, 0]
    envelope = one["envelope"][:, 0, 0]
    if spec.objective.kind == "road":
        aw = one["aw"][:, 0, :]
        per_mass = aw.min(axis=1)
        road_pipe = tuple(spec.pipes[pair[int(k)]].name for k in np.argmin(aw, axis=1))
    else:
        aw, road_pipe, per_mass = None, None, T_rec
    worst = int(np.argmax(per_mass))
    below, above = spec.pipes[pair[0]], spec.pipes[pair[1]]
    result = DesignResult(
        spec=spec, spring_volume=float(vs), reservoir_volume=float(vr), pipe_below=below, pipe_above=above,
        restriction_below=spec.restrictions[pair[0]], restriction_above=spec.restrictions[pair[1]],
        objective=float(per_mass[worst]), envelope_rms=float(np.max(envelope)),
        worst_mass=float(spec.masses[worst]), masses=np.asarray(spec.masses, float),
        gauge_pressure=spec.gauge_pressures(), theta=theta, transition_frequency=f_rec,
        transmissibility_at_transition=T_rec, envelope_by_mass=envelope, aw_by_mass=aw, road_pipe=road_pipe,
        grid_spring_volume=vs_axis, grid_reservoir_volume=vr_axis,
        grid_objective=res["primary"].reshape(n, n, -1), grid_secondary=res["secondary"].reshape(n, n, -1),
        grid_reasons=reasons, grid_transition_frequency=ftr_range.reshape(n, n, 2), pairs=pairs,
        grid_best=grid_best, refinement=refinement, frequency=ev.fr, runtime=time.perf_counter() - started)
    if spec.tradeoff is None:
        return result
    from .tradeoff import tradeoff

    return dataclasses.replace(result, tradeoff=tradeoff(spec, result), runtime=time.perf_counter() - started)


def _refine(spec, ev, vs0, vr0, pair, f0, optimize):
    """Nelder-Mead from the best grid point in normalised coordinates u in [0, 1]^2; infeasible
    points are rejected (extreme barrier), so the result is feasible and never worse than f0."""
    box = np.array([spec.spring_volume, spec.reservoir_volume])
    log = spec.spacing == "log"

    def to_v(u):
        u = np.clip(u, 0.0, 1.0)
        if log:
            return np.exp(np.log(box[:, 0]) + u * (np.log(box[:, 1]) - np.log(box[:, 0])))
        return box[:, 0] + u * (box[:, 1] - box[:, 0])

    def to_u(v):
        v = np.asarray(v, float)
        if log:
            return (np.log(v) - np.log(box[:, 0])) / (np.log(box[:, 1]) - np.log(box[:, 0]))
        return (v - box[:, 0]) / (box[:, 1] - box[:, 0])

    def fun(u):
        v = to_v(u)
        value, viol = ev.primary(v[0], v[1], pair)
        if viol > 0 or not math.isfinite(value):
            return 1e6 * (1.0 + abs(f0)) * (1.0 + viol)
        return value

    u0 = np.clip(to_u([vs0, vr0]), 0.0, 1.0)
    step = 1.0 / max(spec.grid - 1, 1)
    simplex = [u0]
    for k in range(2):
        e = np.zeros(2)
        e[k] = step if u0[k] + step <= 1.0 else -step
        simplex.append(u0 + e)
    out = optimize.minimize(fun, u0, method="Nelder-Mead", bounds=[(0.0, 1.0), (0.0, 1.0)],
                            options={"initial_simplex": np.array(simplex), "xatol": 1e-7,
                                     "fatol": 1e-12 * max(abs(f0), 1e-300), "maxiter": 600, "maxfev": 1200})
    v = to_v(out.x)
    value, viol = ev.primary(v[0], v[1], pair)
    improved = viol == 0 and math.isfinite(value) and value <= f0
    info = {"method": "Nelder-Mead (bounded, normalised volumes, infeasible points rejected)",
            "success": bool(out.success), "message": str(out.message), "nfev": int(out.nfev),
            "improved": bool(improved and value < f0 * (1 - 1e-12)), "start": float(f0),
            "end": float(value if improved else f0)}
    if improved:
        return float(v[0]), float(v[1]), info
    return float(vs0), float(vr0), info


def _check_pressure(spec: DesignSpec) -> None:
    if spec.pressure is None:
        return
    lo, hi = spec.pressure
    pg = spec.gauge_pressures()
    M = np.asarray(spec.masses)
    bad = (pg < lo * (1 - LIMIT_RTOL)) | (pg > hi * (1 + LIMIT_RTOL))
    if not bad.any():
        return
    sp = spec.base.spring
    parts = []
    for side, mask, limit in (("below", pg < lo * (1 - LIMIT_RTOL), lo), ("above", pg > hi * (1 + LIMIT_RTOL), hi)):
        if mask.any():
            parts.append(f"the mass{'es' if mask.sum() > 1 else ''} {span(M[mask].min(), M[mask].max(), 'g', 'kg')} "
                         f"need{'' if mask.sum() > 1 else 's'} p_g = "
                         f"{span(pg[mask].min() / 1e5, pg[mask].max() / 1e5, '.4g', 'bar')}, {side} {limit / 1e5:g} bar")
    raise InfeasibleDesignError(
        f"limits.pressure = [{lo / 1e5:g} bar, {hi / 1e5:g} bar]: {'; '.join(parts)} "
        f"(p_g = M g / A_s with A_s = {sp.area * 1e4:.5g} cm^2 of base = {spec.base_source!r}); "
        f"{int(bad.sum())} of {M.size} masses are outside and no volume or pipe changes the pressure, so no "
        "design is feasible: widen limits.pressure or narrow mass.range")


def _infeasible_message(spec, res, reasons) -> str:
    counts = {bit: int(np.count_nonzero(reasons & bit)) for bit in REASONS}
    why = "; ".join(f"{REASONS[b]}: {c}" for b, c in counts.items() if c)
    extra = ""
    if spec.transition_frequency is not None:
        f = np.where(np.isfinite(res["f_tr"]), res["f_tr"], np.nan)
        lo, hi = np.fmin.reduce(f, axis=None), np.fmax.reduce(f, axis=None)
        spread = np.fmin.reduce(np.fmax.reduce(f, axis=0) - np.fmin.reduce(f, axis=0))
        a, b = spec.transition_frequency
        extra = (f" limits.transition_frequency = [{a:g} Hz, {b:g} Hz]: over the grid f_tr spans "
                 f"{lo:.4g}-{hi:.4g} Hz" + (f" across the masses, and every design's f_tr moves by at least "
                                           f"{spread:.3g} Hz over the mass range;" if len(spec.masses) > 1 else ";"))
    vmin = spec.spring_volume_floor
    if counts[2] and vmin is not None:
        extra += (f" V_s must exceed kappa (z0 - min_height) = {format_litres(vmin)} for the spring to keep a volume "
                  f"over its stroke (limits.spring_volume = [{spec.spring_volume[0] * 1e3:g} L, "
                  f"{spec.spring_volume[1] * 1e3:g} L]);")
    return (f"{spec.source}: no design on the {spec.grid} x {spec.grid} grid satisfies the limits ({why});"
            f"{extra} widen the limits or change mass.range")
