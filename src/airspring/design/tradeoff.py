"""The quarter car's trade-off: comfort, road holding and suspension travel on an ISO 8608 road,
and the Pareto front over the design space.

**Objectives** (smaller is better; the worst case over the spec's masses), from the linear quarter
car (:class:`~airspring.model.linear_quarter_car.QuarterCarLinear`: the air spring's own linear
model as its spring, the damper's linear coefficient, the tyre in contact) and the road's temporal
displacement PSD ``G_y(f) = G_d(f/v)/v`` (:meth:`airspring.signals.road.RoadExcitation.psd_time`;
its velocity PSD ``(2 pi f)^2 G_y`` is flat, G_d ~ n^-2), in the frequency domain:

- ``comfort``: ``a_w = sqrt(int |W_k(f)|^2 |H_a(f)|^2 G_y(f) df)`` [m/s^2], the ISO 2631-1
  Wk-weighted RMS body acceleration. The weighting is applied as the magnitude of the standard's
  analog filter (:func:`airspring.signals.comfort.wk_response`, the filter whose digital version
  ``weighted_rms`` runs on a time series) multiplying the acceleration's transfer function: for a
  stationary Gaussian response the weighted RMS is the integral of the weighted PSD;
- ``road_holding``: ``sqrt(int |H_F|^2 G_y df) / ((M + m_w) g)`` [-], the RMS dynamic tyre load over
  the static one;
- ``travel``: ``sigma_z = sqrt(int |H_z|^2 G_y df)`` [m]; with it the probability that the
  (Gaussian) travel is beyond a stop at a given instant, ``Q(up/sigma_z) + Q(down/sigma_z)``
  (``up = max_height - z0``, ``down = z0 - min_height``), is reported (not an objective).

The integrals are trapezoidal over ``points`` log-spaced frequencies of the road's band
``[N_MIN v, N_MAX v]`` (where the generated road has content). The transfer functions of many
designs are evaluated at once from each design's eigen-decomposition,
``H(s) = sum_k c_k (b0_k + s b1_k) / (s - lambda_k) + D0 + s D1`` (arrays [design, frequency, mode]).

**Design space**: the spec's volume limits (``objectives.grid`` points per axis, spaced as
``search.spacing``), every pipe of the catalogue as a passive pipe, and the damper coefficient
(``limits.damper_coefficient`` with ``objectives.damper_points`` values; else the base's damper).
Designs whose spring volume vanishes inside the stroke or whose quarter car is unstable are left
out. :func:`pareto_mask` keeps the non-dominated designs of the chosen objectives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..units import format_litres
from .spec import DesignSpec

__all__ = ["pareto_mask", "road_frequencies", "rms_responses", "quarter_car_objectives", "Tradeoff", "tradeoff"]

#: The objectives' units (JSON and tables).
UNITS = {"comfort": "m/s^2", "road_holding": "1", "travel": "m"}
#: Largest number of complex elements (designs x frequencies x modes) evaluated at once.
_CHUNK_ELEMENTS = 4_000_000


def pareto_mask(values) -> np.ndarray:
    """Non-dominated rows of ``values`` (shape [n, k], smaller is better; NaN rows are dominated).

    A row is dominated if another is <= in every column and < in one. Equal rows are all kept.
    """
    v = np.asarray(values, float)
    if v.ndim != 2:
        raise InputError(f"values: must be 2-D [design, objective], got shape {v.shape}")
    ok = np.all(np.isfinite(v), axis=1)
    keep = ok.copy()
    idx = np.flatnonzero(ok)
    w = v[idx]
    for start in range(0, idx.size, 512):
        block = w[start:start + 512]
        le = np.all(w[None, :, :] <= block[:, None, :], axis=2)
        lt = np.any(w[None, :, :] < block[:, None, :], axis=2)
        keep[idx[start:start + 512]] = ~np.any(le & lt, axis=1)
    return keep


def road_frequencies(speed: float, points: int = 2000) -> np.ndarray:
    """``points`` log-spaced frequencies [Hz] over the ISO 8608 band ``[N_MIN v, N_MAX v]``."""
    from ..signals.road import N_MAX, N_MIN

    return np.geomspace(N_MIN * speed, N_MAX * speed, int(points))


def rms_responses(models, frequency, psd, *, weighting: bool = True) -> dict:
    """RMS body acceleration (Wk-weighted if ``weighting``), travel and dynamic tyre load of many
    linear quarter cars under a road displacement of one-sided PSD ``psd`` [m^2/Hz] at
    ``frequency`` [Hz] (trapezoidal rule).

    Parameters
    ----------
    models : sequence of QuarterCarLinear
    frequency, psd : array_like
        1-D, same length.

    Returns
    -------
    dict
        ``"a"`` [m/s^2], ``"travel"`` [m], ``"tyre_force"`` [N], arrays over the models.
    """
    from ..signals.comfort import wk_response

    f = np.asarray(frequency, float)
    g = np.asarray(psd, float)
    wk2 = np.abs(wk_response(f)) ** 2 if weighting else np.ones_like(f)
    rows = {"a": 1, "travel": 2, "tyre_force": 3}
    out = {k: np.full(len(models), np.nan) for k in rows}
    by_size: dict = {}
    for i, q in enumerate(models):
        by_size.setdefault(q.A.shape[0], []).append(i)
    s = 2j * np.pi * f
    for n, members in by_size.items():
        chunk = max(1, _CHUNK_ELEMENTS // (f.size * n))
        for start in range(0, len(members), chunk):
            ids = members[start:start + chunk]
            A = np.stack([models[i].A for i in ids])
            lam, V = np.linalg.eig(A)
            Vi = np.linalg.inv(V)
            b0 = (Vi @ np.stack([models[i].B0 for i in ids]))[..., 0]          # [design, mode]
            b1 = (Vi @ np.stack([models[i].B1 for i in ids]))[..., 0]
            pole = 1.0 / (s[None, :, None] - lam[:, None, :])                   # [design, freq, mode]
            C = np.stack([models[i].C[list(rows.values())] for i in ids]) @ V      # [design, output, mode]
            r0 = np.swapaxes(C * b0[:, None, :], 1, 2)                            # [design, mode, output]
            r1 = np.swapaxes(C * b1[:, None, :], 1, 2)
            d0 = np.stack([models[i].D0[list(rows.values()), 0] for i in ids])[:, None, :]
            d1 = np.stack([models[i].D1[list(rows.values()), 0] for i in ids])[:, None, :]
            H = pole @ r0 + s[None, :, None] * (pole @ r1) + d0 + s[None, :, None] * d1   # [design, freq, output]
            P = np.abs(H) ** 2 * g[None, :, None]
            P[:, :, 0] *= wk2[None, :]
            rms = np.sqrt(np.trapezoid(P, f, axis=1))
            for j, key in enumerate(rows):
                out[key][ids] = rms[:, j]
    return out


def quarter_car_objectives(models, road_class: str, speed: float, gravity: float, points: int = 2000) -> dict:
    """The trade-off's objectives of linear quarter cars on an ISO 8608 road at ``speed`` [m/s]
    (``gravity`` [m/s^2] for the static tyre load).

    Returns
    -------
    dict
        ``comfort`` (Wk-weighted RMS body acceleration [m/s^2]), ``road_holding`` (RMS dynamic tyre
        load over (M + m_w) g [-]), ``travel`` (RMS suspension travel [m]), arrays over the models.
    """
    from ..signals.road import RoadExcitation

    f = road_frequencies(speed, points)
    # psd_time is zero outside the band: its end points lie on it (a relative 1e-12 inside)
    f[0] *= 1 + 1e-12
    f[-1] *= 1 - 1e-12
    g = RoadExcitation(road_class, speed, duration=1.0).psd_time(f)
    r = rms_responses(models, f, g)
    static = np.array([(q.mass + q.wheel_mass) * gravity for q in models])
    return {"comfort": r["a"], "road_holding": r["tyre_force"] / static, "travel": r["travel"]}


def stop_probability(travel_rms, up: float | None, down: float | None) -> np.ndarray:
    """``P(z > up) + P(z < -down)`` for a zero-mean Gaussian travel of RMS ``travel_rms`` [m]
    (None: no stop on that side)."""
    sigma = np.asarray(travel_rms, float)
    p = np.zeros_like(sigma)
    for lim in (up, down):
        if lim is not None:
            p = p + 0.5 * np.vectorize(math.erfc)(lim / (sigma * math.sqrt(2.0)))
    return p


@dataclass(frozen=True, eq=False)
class Tradeoff:
    """The quarter car's trade-off over the design space.

    Attributes
    ----------
    spec : DesignSpec
    objectives : tuple of str
        The front's objectives.
    spring_volume, reservoir_volume, damping : ndarray
        Every feasible design's V_s, V_r [m^3] and damper coefficient [N s/m].
    pipe : ndarray of int
        Its pipe (index into ``spec.pipes``).
    values : dict
        ``comfort`` [m/s^2], ``road_holding`` [-], ``travel`` [m], ``stop_probability`` [-]: worst
        case over the masses, arrays over the designs.
    front : ndarray of int
        Indices of the non-dominated designs, by the first objective.
    chosen : int or None
        Index of the chosen design (``objectives.max_travel`` / ``weights``).
    marked : list of (str, dict)
        Reference designs (label, values): the base, and the switching design's pipes.
    n_designs, n_infeasible : int
    """

    spec: DesignSpec
    objectives: tuple
    spring_volume: np.ndarray
    reservoir_volume: np.ndarray
    damping: np.ndarray
    pipe: np.ndarray
    values: dict
    front: np.ndarray
    chosen: int | None
    marked: list
    n_designs: int
    n_infeasible: int

    def design(self, i: int) -> dict:
        """Design ``i``: variables and objective values (SI; JSON-ready)."""
        d = {"spring_volume_m3": float(self.spring_volume[i]), "reservoir_volume_m3": float(self.reservoir_volume[i]),
             "pipe": self.spec.pipes[int(self.pipe[i])].name, "damper_coefficient_n_s_per_m": float(self.damping[i])}
        d.update(_values(self.values, i))
        return d

    def to_dict(self) -> dict:
        """The front, the chosen design and the reference designs (JSON-ready)."""
        from ..io.results import result_dict

        t = self.spec.tradeoff
        return result_dict("tradeoff", {}, objectives=list(self.objectives),
                           objective_units=dict(UNITS, stop_probability="1"),
                           road={"road_class": t.road_class, "speed_m_per_s": t.speed, "points": t.points},
                           n_designs=self.n_designs, n_infeasible=self.n_infeasible,
                           front=[self.design(int(i)) for i in self.front],
                           chosen=None if self.chosen is None else self.design(self.chosen), rule=self.rule,
                           marked=[{"label": k, **_values({key: [x] for key, x in v.items()}, 0)} for k, v in self.marked])

    def to_csv(self, path) -> None:
        """Write the Pareto front, one row per design (:meth:`design`'s keys), atomically."""
        from ..io.results import write_table

        rows = [self.design(int(i)) for i in self.front]
        keys = list(rows[0]) if rows else ["spring_volume_m3"]
        write_table(path, {k: np.array([r[k] for r in rows], dtype=object if k == "pipe" else float) for k in keys})

    def table(self) -> str:
        """The text (:meth:`report`, Markdown)."""
        return self.report().rstrip("\n")

    @property
    def rule(self) -> str | None:
        """The choice rule in words (None: the spec picks no design)."""
        t = self.spec.tradeoff
        if not t.chooses:
            return None
        w = t.weights or {k: 1.0 for k in self.objectives}
        text = "min " + " + ".join(f"{w.get(k, 0):g} {k}/min_front({k})" for k in self.objectives if w.get(k, 0))
        if t.max_travel is not None:
            text += f" over the designs with RMS travel <= {t.max_travel * 1e3:g} mm"
        return text

    def report(self) -> str:
        """Markdown: the front as a table (at most 25 rows, evenly picked) and the chosen design."""
        from ..io.tables import markdown_table

        t = self.spec.tradeoff
        lines = ["## Quarter car trade-off", "",
                 f"Linear quarter car (tyre in contact) on an ISO 8608 class {t.road_class} road at {t.speed:g} m/s, "
                 f"frequency domain ({t.points} frequencies, {t.speed * 0.011:.3g}-{t.speed * 2.83:.3g} Hz); worst "
                 f"case over {len(self.spec.masses)} mass(es). {self.n_designs} designs ({self.n_infeasible} "
                 f"infeasible left out), {self.front.size} on the Pareto front of "
                 f"{', '.join(self.objectives)}.", ""]
        pick = self.front if self.front.size <= 25 else self.front[np.unique(np.linspace(0, self.front.size - 1, 25).astype(int))]
        rows = [self._row(int(i)) for i in pick]
        header = ["V_s", "V_r", "pipe", "c [N s/m]", "a_w [m/s^2]", "tyre load RMS / static", "travel RMS [mm]",
                  "P(stop)"]
        lines.append(markdown_table(rows, header))
        if self.chosen is not None:
            lines += [f"Chosen ({self.rule}): " + ", ".join(self._row(self.chosen)[:4]) + f"; a_w = "
                      f"{self.values['comfort'][self.chosen]:.4g} m/s^2, tyre load {self.values['road_holding'][self.chosen]:.4g}, "
                      f"travel {self.values['travel'][self.chosen] * 1e3:.4g} mm.", ""]
        for label, v in self.marked:
            lines.append(f"- {label}: a_w = {v['comfort']:.4g} m/s^2, tyre load {v['road_holding']:.4g}, "
                         f"travel {v['travel'] * 1e3:.4g} mm")
        return "\n".join(lines) + "\n"

    def _row(self, i: int) -> list:
        v = self.values
        return [format_litres(self.spring_volume[i]), format_litres(self.reservoir_volume[i]),
                f"`{self.spec.pipes[int(self.pipe[i])].name}`", f"{self.damping[i]:.4g}", f"{v['comfort'][i]:.4g}",
                f"{v['road_holding'][i]:.4g}", f"{v['travel'][i] * 1e3:.4g}", f"{v['stop_probability'][i]:.3g}"]

    def plot(self, path=None, *, title=None):
        """The front: comfort against road holding, coloured by travel (:func:`airspring.plotting.tradeoff.plot_tradeoff`)."""
        from ..plotting.tradeoff import plot_tradeoff

        return plot_tradeoff(self, path, title=title)


def _values(values: dict, i: int) -> dict:
    return {"comfort_m_per_s2": float(values["comfort"][i]), "road_holding": float(values["road_holding"][i]),
            "travel_rms_m": float(values["travel"][i]), "stop_probability": float(values["stop_probability"][i])}


def _evaluate(spec: DesignSpec, designs) -> dict:
    """Worst case over the masses of the objectives of ``designs`` ((V_s, V_r, pipe index, c) each);
    NaN where infeasible."""
    from ..model.linear_quarter_car import QuarterCarLinear
    from ..model.vehicle import Damper

    t = spec.tradeoff
    vmin = spec.spring_volume_floor
    sp = spec.base.spring
    up = None if sp.max_height is None else sp.max_height - sp.height
    down = None if sp.min_height is None else sp.height - sp.min_height
    candidates, of = [], []
    for k, (vs, vr, p, c) in enumerate(designs):
        if vmin is not None and vs <= vmin:
            continue
        for mass in spec.masses:
            s = spec.suspension(vs, vr, mass, pipes=(spec.pipes[p],))
            if c is not None:
                s = s.replace(damper=Damper(coefficient=float(c)))
            candidates.append(s)
            of.append(k)
    try:  # linearized together (one model core per structure)
        cars = QuarterCarLinear.from_suspensions(candidates)
    except InputError:  # one cannot be: each alone, without those
        cars = []
        for s in candidates:
            try:
                cars.append(QuarterCarLinear.from_suspension(s))
            except InputError:
                cars.append(None)
    models, where = [], []
    for q, k in zip(cars, of):
        if q is not None and np.all(np.linalg.eigvals(q.A).real < 0):
            models.append(q)
            where.append(k)
    n = len(designs)
    worst = {key: np.full(n, -np.inf) for key in UNITS}
    count = np.zeros(n, int)
    if models:
        obj = quarter_car_objectives(models, t.road_class, t.speed, spec.base.load.gravity, t.points)
        where = np.asarray(where)
        np.add.at(count, where, 1)
        for key in UNITS:
            np.maximum.at(worst[key], where, obj[key])
    ok = count == len(spec.masses)
    for key in UNITS:
        worst[key] = np.where(ok, worst[key], np.nan)
    worst["stop_probability"] = np.where(ok, stop_probability(np.where(ok, worst["travel"], 1.0), up, down), np.nan)
    return worst


def tradeoff(spec: DesignSpec, recommended=None) -> Tradeoff:
    """The trade-off of a spec with ``[objectives]`` over its design space (module docstring);
    ``recommended`` (a :class:`~airspring.design.DesignResult`) adds the switching design's volumes
    with each of its two pipes as reference designs."""
    from .spec import InfeasibleDesignError

    t = spec.tradeoff
    if t is None:
        raise InputError(f"{spec.source}: no [objectives]: the trade-off needs comfort / road_holding / travel")
    vs_axis, vr_axis = spec.axis("spring_volume", t.grid), spec.axis("reservoir_volume", t.grid)
    dampers = [None] if t.damper is None else list(np.linspace(t.damper[0], t.damper[1], t.damper_points))
    designs = [(vs, vr, p, c) for vs in vs_axis for vr in vr_axis for p in range(len(spec.pipes)) for c in dampers]
    values = _evaluate(spec, designs)
    ok = np.isfinite(values["comfort"])
    if not ok.any():
        raise InfeasibleDesignError(f"{spec.source}: none of the {len(designs)} trade-off designs is feasible (every "
                                    "spring volume vanishes inside the stroke or the quarter car is unstable)")
    stack = np.stack([values[k] for k in t.objectives], axis=1)
    front = np.flatnonzero(pareto_mask(stack))
    front = front[np.argsort(stack[front, 0], kind="stable")]
    base_c = _base_damping(spec)
    arr = np.array([(d[0], d[1], d[2], base_c if d[3] is None else d[3]) for d in designs])
    chosen = _choose(t, values, front)
    marked = []
    refs = [("base", spec.base.spring.volume, spec.base.reservoir.volume if spec.base.reservoir else None, p)
            for p in range(len(spec.pipes))] if spec.base.reservoir is not None else []
    if recommended is not None:
        names = [p.name for p in spec.pipes]
        refs += [("switching design (eq. 40)", recommended.spring_volume, recommended.reservoir_volume,
                  names.index(pp.name)) for pp in (recommended.pipe_below, recommended.pipe_above)]
    if refs:
        ref_values = _evaluate(spec, [(vs, vr, p, None) for _, vs, vr, p in refs])
        for k, (label, vs, vr, p) in enumerate(refs):
            if np.isfinite(ref_values["comfort"][k]):
                marked.append((f"{label}: V_s {format_litres(vs)}, V_r {format_litres(vr)}, `{spec.pipes[p].name}`, "
                               f"c {base_c:.4g} N s/m", {key: float(ref_values[key][k]) for key in ref_values}))
    return Tradeoff(spec=spec, objectives=t.objectives, spring_volume=arr[:, 0], reservoir_volume=arr[:, 1],
                    damping=arr[:, 3], pipe=arr[:, 2].astype(int), values=values, front=front, chosen=chosen,
                    marked=marked, n_designs=len(designs), n_infeasible=int(np.count_nonzero(~ok)))


def _base_damping(spec: DesignSpec) -> float:
    from ..model.linear_quarter_car import damper_coefficient

    return damper_coefficient(spec.base.damper)


def _choose(t, values: dict, front: np.ndarray) -> int | None:
    """The design of the weighted rule (each objective over its best on the front) among the
    feasible designs with RMS travel <= ``max_travel`` (all feasible ones without it); with
    positive weights it is non-dominated among them, and on the front when travel is an objective
    or the constraint does not bind."""
    from .spec import InfeasibleDesignError

    if not t.chooses:
        return None
    cand = np.flatnonzero(np.isfinite(values["comfort"]))
    if t.max_travel is not None:
        cand = cand[values["travel"][cand] <= t.max_travel]
        if cand.size == 0:
            raise InfeasibleDesignError(f"objectives.max_travel = {t.max_travel * 1e3:g} mm: no design keeps the RMS "
                                        f"travel that small (smallest {np.nanmin(values['travel']) * 1e3:.4g} mm); "
                                        "raise it or widen the limits")
    w = t.weights or {k: 1.0 for k in t.objectives}
    score = np.zeros(cand.size)
    for k in t.objectives:
        if w.get(k, 0.0):
            score += w[k] * values[k][cand] / np.min(values[k][front])
    return int(cand[np.argmin(score)])
