"""Design for the switching strategy: spring and reservoir volumes and a pipe pair over a mass range.

Nieto et al. (2008), section 5 and the conclusions: every pipe's transmissibility curve passes
through the transition point (eqs. 38-40),

.. math:: \\omega_{tr} = \\omega_s \\sqrt{2/(\\theta^2 + 1)}, \\qquad
          |X/Y|_{tr} = (\\theta^2 + 1)/(\\theta^2 - 1), \\qquad \\theta = \\sqrt{K_S/K},

and the switching strategy (the smallest-C_r pipe below f_tr, the largest above) has exactly that
floor as its peak. So the design goal is a large theta (small V_s, large V_r). The sprung mass moves
both: ``p_g = M g / A_s`` changes ``K_AS = -p_g lambda`` in proportion, and ``K_VS``, ``K_VSR``
through the absolute ``P = p_g + p_atm`` only (MODEL_NOTES 1, 9).

A design is described by a TOML *spec*::

    base = "nieto2008"                # preset, or a config path relative to the spec
    [mass]
    range = ["80 kg", "200 kg"]       # or values = ["80 kg", "120 kg"]
    points = 9
    [limits]
    spring_volume = ["0.5 L", "1.2 L"]
    reservoir_volume = ["0.5 L", "4 L"]
    pressure = ["0.5 bar", "6 bar"]           # optional: gauge pressure at every mass
    transition_frequency = ["1 Hz", "4 Hz"]   # optional: f_tr at every mass
    [[pipes]]                          # the catalogue (default: the base's pipes), >= 2
    name = "d3-l1m"
    diameter = "3 mm"
    length = "1 m"                     # or restriction = "1e-7 m^3/(Pa*s)"
    [objective]
    kind = "transition"                # or "road" with road_class = "C", speed = "20 m/s"
    band = ["0.5 Hz", "7 Hz"]          # band of the envelope RMS (tie-break, pair choice)
    points = 200
    [search]
    grid = 25                          # points per volume axis
    spacing = "log"                    # or "linear"
    refine = true

Objectives (smaller is better, the worst case over the masses):

- ``"transition"``: ``max_M |X/Y|_tr`` (eq. 40). It does not depend on the pipes (the
  transition point is a fixed point in epsilon), so the pair is chosen by the *envelope*: the RMS
  over ``band`` (uniform in log f) of ``min(|T_below(f)|, |T_above(f)|)``, the transmissibility of
  ideal switching, worst over the masses.
- ``"road"``: ``max_M a_w``, the ISO 2631-1 Wk-weighted r.m.s. acceleration of the mass on an
  ISO 8608 road at constant speed, in the frequency domain with the linear model,
  ``a_w^2 = int |W_k(f)|^2 (2 pi f)^4 |T(f)|^2 S_y(f) df`` (``S_y``: the road's temporal PSD,
  :meth:`airspring.signals.road.RoadExcitation.psd_time`). For a stationary road the ideal PSD-switching
  rule uses, per mass, the pipe of the pair with the smaller a_w. Ties (a pipe that wins at every
  mass pairs equally with any other) are broken by the envelope RMS.

:func:`design` evaluates the objective on a grid over (V_s, V_r) for every pipe pair (i < j by
C_r), vectorised over masses x volumes x pipes x frequencies with the closed forms of
:mod:`airspring.model.linear`, marks infeasible designs (f_tr outside its limits, K <= 0, a spring volume
that vanishes inside the stroke), and refines the best grid point with Nelder-Mead (bounded, in
normalised volume coordinates; infeasible points are rejected, so the refined design is feasible
and never worse than the grid's best). Units are read only from the spec; inside, all is SI.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..model.components import AirSpring, Pipe, Reservoir
from ..errors import ConfigError, InputError
from ..model.linear import (LinearModel, stiffness_terms, transition_frequency, transmissibility,
                     transmissibility_at_transition)
from ..model.suspension import Suspension
from ..io.spec import check_keys as _check_keys
from ..io.spec import choice as _choice
from ..io.spec import count as _count
from ..io.spec import quantity as _quantity
from ..io.spec import read_spec

__all__ = ["DesignSpec", "ObjectiveOptions", "DesignResult", "InfeasibleDesignError", "load_design_spec",
           "parse_design_spec", "design", "OBJECTIVES", "SPACINGS"]

#: Objective kinds of ``[objective] kind``.
OBJECTIVES = ("transition", "road")
#: Grid spacings of ``[search] spacing``.
SPACINGS = ("log", "linear")
_TOP_KEYS = ("base", "title", "description", "mass", "limits", "pipes", "objective", "search")
_MASS_KEYS = ("range", "points", "values")
_LIMIT_KEYS = ("spring_volume", "reservoir_volume", "pressure", "transition_frequency")
_PIPE_KEYS = ("name", "diameter", "length", "restriction")
_OBJECTIVE_KEYS = {"transition": ("kind", "band", "points"),
                   "road": ("kind", "band", "points", "road_class", "speed", "road_points")}
_SEARCH_KEYS = ("grid", "spacing", "refine")
#: Infeasibility reasons (bits of :attr:`DesignResult.grid_reasons`).
REASONS = {1: "K <= 0 (unstable) at some mass", 2: "V_s vanishes inside the stroke (V_s(min_height) <= 0)",
           4: "f_tr below its lower limit at some mass", 8: "f_tr above its upper limit at some mass"}
#: Largest number of array elements (masses x volumes x pipes x frequencies) evaluated at once.
_CHUNK_ELEMENTS = 2_000_000
#: Relative tolerance of the limits (a value on a limit is inside).
_LIMIT_RTOL = 1e-9


class InfeasibleDesignError(ConfigError):
    """No design of the spec satisfies its limits (the message says which limit and why)."""


# --- the spec ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class ObjectiveOptions:
    """What :func:`design` minimises.

    Attributes
    ----------
    kind : {"transition", "road"}
    band : tuple of float
        (fmin, fmax) [Hz] of the ideal-switching envelope RMS (tie-break and pair choice).
    points : int
        Log-spaced frequencies of the envelope.
    road_class : str or None
        ISO 8608 class ``"A"``-``"H"`` (road only).
    speed : float or None
        Vehicle speed [m/s] (road only).
    road_points : int
        Frequencies of the a_w integral (road only): a quarter log-spaced over the road's band,
        the rest log-spaced over the band of the resonances (where the light damping of extreme
        pipes needs them). With the default 2000 the trapezoidal rule is within 1e-4 of an
        adaptive quadrature for damping ratios above 0.005 (1e-5 typical); a nearly undamped pipe
        (damping ratio 1e-4, a peak narrower than the spacing) is underestimated by up to ~30 %,
        but its a_w is then ~20 times that of a well-damped pipe, so the ranking does not change.
    """

    kind: str = "transition"
    band: tuple[float, float] = (0.5, 7.0)
    points: int = 200
    road_class: str | None = None
    speed: float | None = None
    road_points: int = 2000

    @property
    def envelope_frequency(self) -> np.ndarray:
        """Frequencies of the envelope [Hz], log-spaced over ``band``."""
        return np.geomspace(self.band[0], self.band[1], self.points)


@dataclass(frozen=True)
class DesignSpec:
    """A parsed, validated design spec (see the module docstring for the TOML format).

    Build it with :func:`load_design_spec` or :func:`parse_design_spec`.

    Attributes
    ----------
    base : Suspension
        The base suspension; its spring (area, lambda, kappa, z0, stroke; linear laws at z0) and
        gas are kept, its volumes and pipes are the design's.
    base_source : str
        ``base`` as written.
    masses : tuple of float
        Sprung masses [kg].
    spring_volume, reservoir_volume : tuple of float
        (low, high) limits of V_s, V_r [m^3].
    pressure : tuple of float or None
        (low, high) limits of the static gauge pressure [Pa].
    transition_frequency : tuple of float or None
        (low, high) limits of f_tr [Hz].
    pipes : tuple of Pipe
        The catalogue, sorted by C_r (ascending).
    restrictions : tuple of float
        Their C_r [m^3/(Pa s)] with the base's gas.
    objective : ObjectiveOptions
    grid : int
        Grid points per volume axis.
    spacing : {"log", "linear"}
    refine : bool
    title, source, text : str
    """

    base: Suspension
    base_source: str
    masses: tuple[float, ...]
    spring_volume: tuple[float, float]
    reservoir_volume: tuple[float, float]
    pressure: tuple[float, float] | None
    transition_frequency: tuple[float, float] | None
    pipes: tuple[Pipe, ...]
    restrictions: tuple[float, ...]
    objective: ObjectiveOptions
    grid: int = 25
    spacing: str = "log"
    refine: bool = True
    title: str = ""
    source: str = "spec"
    text: str = ""

    @property
    def pairs(self) -> list[tuple[int, int]]:
        """Pipe pairs (i, j), i < j, as indices into :attr:`pipes` (i: the smaller C_r)."""
        n = len(self.pipes)
        return [(i, j) for i in range(n) for j in range(i + 1, n)]

    def axis(self, which: str, points: int | None = None) -> np.ndarray:
        """Grid values [m^3] of ``"spring_volume"`` or ``"reservoir_volume"``."""
        lo, hi = getattr(self, which)
        n = self.grid if points is None else points
        return np.geomspace(lo, hi, n) if self.spacing == "log" else np.linspace(lo, hi, n)

    def gauge_pressures(self) -> np.ndarray:
        """Static gauge pressure ``p_g = M g / A_s(z0)`` [Pa] at every mass."""
        return np.asarray(self.masses) * self.base.load.gravity / self.base.spring.area

    def suspension(self, spring_volume: float, reservoir_volume: float, mass: float,
                   pipes=None) -> Suspension:
        """The base with volumes V_s, V_r [m^3], sprung mass [kg] (pressure ``M g / A_s``) and
        ``pipes`` (default: the catalogue)."""
        spring = dataclasses.replace(self.base.spring, volume=float(spring_volume))
        s = self.base.replace(spring=spring, reservoir=Reservoir(float(reservoir_volume)),
                              pipes=tuple(self.pipes if pipes is None else pipes))
        return s.with_parameter("load.mass", float(mass))


def _table(data: dict, key: str, example: str) -> dict:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ConfigError(f"{key} = {value!r}: must be a table [{key}], e.g. {example}")
    return value


def _interval(value, kind: str, key: str, example: str, *, positive: bool = True) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ConfigError(f"{key} = {value!r}: must be [low, high], e.g. {example}")
    lo, hi = (_quantity(v, kind, f"{key}[{i}]") for i, v in enumerate(value))
    if positive and not lo > 0:
        raise ConfigError(f"{key} = {value!r}: the low end must be > 0")
    if not lo < hi:
        raise ConfigError(f"{key} = {value!r}: need low < high")
    return lo, hi


def _linear_spring(spring: AirSpring) -> AirSpring:
    """The spring with its linear laws at z0 (a measured table replaced by its tangents there)."""
    if spring.table is None:
        return spring
    return AirSpring(height=spring.height, area=spring.area, area_slope=spring.area_slope,
                     volume=spring.volume, volume_slope=spring.volume_slope,
                     min_height=spring.min_height, max_height=spring.max_height)


def _masses(sec: dict) -> tuple[float, ...]:
    _check_keys(sec, "mass", _MASS_KEYS)
    if "values" in sec:
        if "range" in sec or "points" in sec:
            raise ConfigError("mass: give values = [...] or range = [low, high] with points = N, not both")
        raw = sec["values"]
        if not isinstance(raw, list) or not raw:
            raise ConfigError(f"mass.values = {raw!r}: must be a non-empty list such as [\"80 kg\", \"200 kg\"]")
        values = [_quantity(v, "mass", f"mass.values[{i}]") for i, v in enumerate(raw)]
        for i, v in enumerate(values):
            if not v > 0:
                raise ConfigError(f"mass.values[{i}] = {raw[i]!r}: must be > 0")
        if len(set(values)) != len(values):
            raise ConfigError(f"mass.values = {raw!r}: holds the same mass twice")
        return tuple(sorted(values))
    if "range" not in sec:
        raise ConfigError("mass: [mass] needs range = [low, high] (e.g. [\"80 kg\", \"200 kg\"]) "
                          "and points = N, or values = [...]")
    lo, hi = _interval(sec["range"], "mass", "mass.range", "[\"80 kg\", \"200 kg\"]")
    points = _count(sec.get("points", 9), "mass.points", 2)
    return tuple(float(m) for m in np.linspace(lo, hi, points))


def _catalogue(raw, base: Suspension) -> tuple[Pipe, ...]:
    if raw is None:
        pipes = base.pipes
        if len(pipes) < 2:
            raise ConfigError(f"pipes: no [[pipes]] catalogue and the base has {len(pipes)} pipe(s); "
                              "give at least 2 [[pipes]] entries { name, diameter, length } or { name, restriction }")
        return tuple(pipes)
    if not isinstance(raw, list) or not all(isinstance(p, dict) for p in raw):
        raise ConfigError(f"pipes = {raw!r}: must be an array of tables [[pipes]] with name = \"...\", "
                          "diameter = \"3 mm\", length = \"1 m\" (or restriction = \"1e-7 m^3/(Pa*s)\")")
    if len(raw) < 2:
        raise ConfigError(f"pipes: the catalogue has {len(raw)} pipe; the switching strategy needs at least 2")
    out, names = [], set()
    for i, entry in enumerate(raw):
        key = f"pipes[{i}]"
        _check_keys(entry, key, _PIPE_KEYS)
        name = entry.get("name")
        if not isinstance(name, str) or not name.strip():
            raise ConfigError(f"{key}.name = {name!r}: must be a non-empty string such as \"d3-l1m\"")
        if name in names:
            raise ConfigError(f"{key}.name = {name!r}: pipe names must be unique")
        names.add(name)
        vals = {k: _quantity(entry[k], kind, f"{key}.{k}") for k, kind in
                (("diameter", "length"), ("length", "length"), ("restriction", "restriction")) if k in entry}
        try:
            out.append(Pipe(name=name, **vals))
        except InputError as exc:
            raise ConfigError(f"{key} ({name}): {exc}") from None
    return tuple(out)


def _objective(sec: dict) -> ObjectiveOptions:
    kind = _choice(sec.get("kind", "transition"), "objective.kind", OBJECTIVES)
    _check_keys(sec, "objective", _OBJECTIVE_KEYS[kind])
    band = (0.5, 7.0)
    if "band" in sec:
        band = _interval(sec["band"], "frequency", "objective.band", "[\"0.5 Hz\", \"7 Hz\"]")
    points = _count(sec.get("points", 200), "objective.points", 2)
    if kind == "transition":
        return ObjectiveOptions(kind, band, points)
    from ..signals.road import ROAD_CLASSES

    if "road_class" not in sec:
        raise ConfigError("objective.road_class is missing: kind = \"road\" needs an ISO 8608 class, "
                          f"one of {', '.join(ROAD_CLASSES)}")
    rc = sec["road_class"]
    letter = rc.strip().upper() if isinstance(rc, str) else None
    if letter not in ROAD_CLASSES:
        raise ConfigError(f"objective.road_class = {rc!r}: must be one of {', '.join(ROAD_CLASSES)} "
                          "(ISO 8608, A very good to H very poor)")
    if "speed" not in sec:
        raise ConfigError("objective.speed is missing: kind = \"road\" needs the vehicle speed, e.g. \"20 m/s\"")
    speed = _quantity(sec["speed"], "velocity", "objective.speed")
    if not speed > 0:
        raise ConfigError(f"objective.speed = {sec['speed']!r}: must be > 0")
    road_points = _count(sec.get("road_points", 2000), "objective.road_points", 16)
    return ObjectiveOptions(kind, band, points, letter, speed, road_points)


def parse_design_spec(text: str, *, source: str = "spec", base_dir: str | Path | None = None) -> DesignSpec:
    """Parse and validate the TOML text of a design spec.

    Parameters
    ----------
    text : str
        The spec (see the module docstring).
    source : str
        Name for messages (the file name).
    base_dir : str or Path, optional
        Folder against which a relative ``base`` path is resolved.

    Raises
    ------
    ConfigError
        On any error, naming the key, the value and what is allowed.
    """
    data, base, _ = read_spec(text, source, base_dir, _TOP_KEYS)
    base = base.replace(spring=_linear_spring(base.spring))
    title = data.get("title", "")
    if not isinstance(title, str):
        raise ConfigError(f"title = {title!r}: must be a string")

    if "mass" not in data:
        raise ConfigError(f"{source}: [mass] is missing: give range = [\"80 kg\", \"200 kg\"] and points = 9")
    masses = _masses(_table(data, "mass", "{ range = [\"80 kg\", \"200 kg\"], points = 9 }"))

    limits = _table(data, "limits", "[limits] spring_volume = [\"0.5 L\", \"1.2 L\"]")
    _check_keys(limits, "limits", _LIMIT_KEYS)
    for key, example in (("spring_volume", "[\"0.5 L\", \"1.2 L\"]"), ("reservoir_volume", "[\"0.5 L\", \"4 L\"]")):
        if key not in limits:
            raise ConfigError(f"limits.{key} is missing: give the search range, e.g. {key} = {example}")
    vs = _interval(limits["spring_volume"], "volume", "limits.spring_volume", "[\"0.5 L\", \"1.2 L\"]")
    vr = _interval(limits["reservoir_volume"], "volume", "limits.reservoir_volume", "[\"0.5 L\", \"4 L\"]")
    pressure = ftr = None
    if "pressure" in limits:
        pressure = _interval(limits["pressure"], "pressure", "limits.pressure", "[\"0.5 bar\", \"6 bar\"]")
    if "transition_frequency" in limits:
        ftr = _interval(limits["transition_frequency"], "frequency", "limits.transition_frequency",
                        "[\"1 Hz\", \"4 Hz\"]")

    pipes = _catalogue(data.get("pipes"), base)
    cr = [p.restriction_coefficient(base.gas) for p in pipes]
    order = np.argsort(cr, kind="stable")
    pipes = tuple(pipes[k] for k in order)
    cr = tuple(float(cr[k]) for k in order)

    objective = _objective(_table(data, "objective", "{ kind = \"transition\" }"))
    search = _table(data, "search", "{ grid = 25 }")
    _check_keys(search, "search", _SEARCH_KEYS)
    grid = _count(search.get("grid", 25), "search.grid", 2)
    spacing = _choice(search.get("spacing", "log"), "search.spacing", SPACINGS)
    refine = search.get("refine", True)
    if not isinstance(refine, bool):
        raise ConfigError(f"search.refine = {refine!r}: must be true or false")
    return DesignSpec(base=base, base_source=data["base"], masses=masses, spring_volume=vs,
                      reservoir_volume=vr, pressure=pressure, transition_frequency=ftr, pipes=pipes,
                      restrictions=cr, objective=objective, grid=grid, spacing=spacing, refine=refine,
                      title=title, source=source, text=text)


def load_design_spec(path: str | Path) -> DesignSpec:
    """Read a design spec file (TOML); a relative ``base`` path is taken from the spec's folder."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ConfigError(f"design spec {str(path)!r}: cannot read ({exc.strerror})") from None
    return parse_design_spec(text, source=str(path), base_dir=p.parent)


# --- the vectorised evaluation ------------------------------------------------------------------
class _Evaluator:
    """The objective and constraints of a spec at many (V_s, V_r) at once.

    Arrays are laid out ``[mass, volume, pipe or pair, frequency]``; every equation comes from
    :mod:`airspring.model.linear`.
    """

    def __init__(self, spec: DesignSpec):
        self.spec = spec
        gas = spec.base.gas
        self.M = np.asarray(spec.masses, float)
        self.pg = spec.gauge_pressures()
        self.P = self.pg + gas.atmospheric_pressure
        self.cr = np.asarray(spec.restrictions, float)
        self.fe = spec.objective.envelope_frequency
        self.road = spec.objective.kind == "road"
        self.fr = self.wr = None
        if self.road:
            self._road_grid()

    # -- closed forms -------------------------------------------------------------------------
    def terms(self, Vs, Vr, restriction=0.0):
        """Stiffness terms, eqs. (25)-(29), broadcast: masses along axis 0 (the volumes and
        ``restriction`` carry a leading axis of length 1 for them)."""
        sp, gas = self.spec.base.spring, self.spec.base.gas
        shape = (-1,) + (1,) * (max(np.ndim(Vs), np.ndim(Vr), np.ndim(restriction)) - 1)
        return stiffness_terms(self.pg.reshape(shape), self.P.reshape(shape), sp.area, sp.area_slope,
                               Vs, sp.volume_slope, Vr, restriction, gas.polytropic_index, gas.gamma)

    def transition(self, Vs, Vr):
        """theta [-], f_tr [Hz], |X/Y|_tr [-], K [N/m], K_S [N/m], shapes [mass, volume]."""
        t = self.terms(np.asarray(Vs, float)[None, :], np.asarray(Vr, float)[None, :])
        with np.errstate(invalid="ignore", divide="ignore"):
            theta = np.sqrt(t["K_S"] / t["K"])                                     # eq. (31)
            omega_s = np.sqrt(t["K_S"] / self.M[:, None])
            f_tr = transition_frequency(omega_s, theta) / (2 * math.pi)            # eq. (39)
            T_tr = transmissibility_at_transition(theta)                            # eq. (40)
        return theta, f_tr, T_tr, t["K"], t["K_S"]

    def _transmissibility(self, Vs, Vr, f, cr):
        """Complex X/Y, eq. (30), shape [mass, volume, pipe, frequency], for restrictions ``cr``."""
        t = self.terms(np.asarray(Vs, float)[None, :, None, None], np.asarray(Vr, float)[None, :, None, None],
                       np.asarray(cr, float)[None, None, :, None])
        s = 2j * np.pi * np.asarray(f, float)
        M = self.M.reshape(-1, 1, 1, 1)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return transmissibility(s, M, t["K_AS"], t["K_VS"], t["K_VSR"], t["W"])

    def _road_grid(self) -> None:
        """Frequencies [Hz] and weights ``|W_k|^2 (2 pi f)^4 S_y`` of the a_w integral."""
        from ..signals.comfort import wk_response
        from ..signals.road import N_MAX, N_MIN, RoadExcitation

        obj = self.spec.objective
        road = RoadExcitation(obj.road_class, obj.speed, duration=1.0)
        lo, hi = N_MIN * obj.speed * (1 + 1e-12), N_MAX * obj.speed * (1 - 1e-12)
        # the resonances lie between f = sqrt(K/M)/2pi and f_s = sqrt(K_S/M)/2pi for every C_r;
        # both are monotonic in the volumes, so the corners of the box bound them
        corners = np.array([(a, b) for a in self.spec.spring_volume for b in self.spec.reservoir_volume])
        _, _, _, K, K_S = self.transition(corners[:, 0], corners[:, 1])
        with np.errstate(invalid="ignore"):
            f_all = np.sqrt(np.r_[K.ravel(), K_S.ravel()] / np.r_[np.repeat(self.M, 4), np.repeat(self.M, 4)])
        f_all = f_all[np.isfinite(f_all)] / (2 * math.pi)
        n_bg = max(obj.road_points // 4, 8)
        parts = [np.geomspace(lo, hi, n_bg)]
        if f_all.size:
            a, b = max(lo, f_all.min() / 1.25), min(hi, f_all.max() * 1.25)
            if a < b:
                parts.append(np.geomspace(a, b, obj.road_points - n_bg))
        f = np.unique(np.concatenate(parts))
        self.fr = f
        self.wr = np.abs(wk_response(f)) ** 2 * (2 * np.pi * f) ** 4 * road.psd_time(f)

    def _aw(self, Vs, Vr, cr):
        """Wk-weighted r.m.s. acceleration a_w [m/s^2] on the road, shape [mass, volume, pipe]:
        ``sqrt(int |W_k|^2 (2 pi f)^4 |T|^2 S_y df)`` by the trapezoidal rule on :attr:`fr`."""
        T = self._transmissibility(Vs, Vr, self.fr, cr)
        return np.sqrt(np.trapezoid(self.wr * np.abs(T) ** 2, self.fr, axis=-1))

    # -- objective and constraints ---------------------------------------------------------------
    def feasibility(self, Vs, Vr, K, f_tr) -> np.ndarray:
        """Bit mask of :data:`REASONS` per volume (0: feasible)."""
        sp = self.spec.base.spring
        Vs = np.asarray(Vs, float)
        reasons = np.zeros(Vs.shape, np.int64)
        with np.errstate(invalid="ignore"):
            reasons |= np.where(np.any(~(K > 0), axis=0), 1, 0)
            if sp.min_height is not None:
                reasons |= np.where(Vs + sp.volume_slope * (sp.min_height - sp.height) <= 0, 2, 0)
            lim = self.spec.transition_frequency
            if lim is not None:
                bad = ~np.isfinite(f_tr)
                reasons |= np.where(np.any(bad | (f_tr < lim[0] * (1 - _LIMIT_RTOL)), axis=0), 4, 0)
                reasons |= np.where(np.any(bad | (f_tr > lim[1] * (1 + _LIMIT_RTOL)), axis=0), 8, 0)
        return reasons

    def violation(self, Vs, Vr, K, f_tr) -> np.ndarray:
        """A relative measure of how far each volume is outside the constraints (0: inside)."""
        sp = self.spec.base.spring
        v = np.zeros(np.shape(Vs))
        with np.errstate(invalid="ignore"):
            v += np.where(np.any(~(K > 0), axis=0), 1.0, 0.0)
            if sp.min_height is not None:
                vmin = sp.volume_slope * (sp.height - sp.min_height)
                v += np.maximum(0.0, 1.0 - np.asarray(Vs) / vmin) + np.where(np.asarray(Vs) <= vmin, 1e-3, 0.0)
            lim = self.spec.transition_frequency
            if lim is not None:
                f = np.where(np.isfinite(f_tr), f_tr, 0.0)
                v += np.max(np.maximum(0.0, lim[0] * (1 - _LIMIT_RTOL) / f.clip(1e-300) - 1.0), axis=0)
                v += np.max(np.maximum(0.0, f / (lim[1] * (1 + _LIMIT_RTOL)) - 1.0), axis=0)
        return v

    def evaluate(self, Vs, Vr, pipes=None, pairs=None) -> dict:
        """Everything at volumes ``Vs``, ``Vr`` [m^3] (1-D, same length).

        ``pipes``: indices into the catalogue (default all); ``pairs``: (a, b) positions into
        ``pipes`` (default all a < b). Returns ``theta, f_tr, T_tr, K, K_S`` [mass, volume],
        ``reasons`` [volume], ``envelope`` [mass, volume, pair] (RMS), ``aw`` [mass, volume, pipe]
        (road), ``primary``, ``secondary`` [volume, pair].
        """
        Vs, Vr = np.atleast_1d(np.asarray(Vs, float)), np.atleast_1d(np.asarray(Vr, float))
        pipes = np.arange(len(self.cr)) if pipes is None else np.asarray(pipes, int)
        if pairs is None:
            pairs = [(a, b) for a in range(len(pipes)) for b in range(a + 1, len(pipes))]
        pa, pb = np.array([p[0] for p in pairs], int), np.array([p[1] for p in pairs], int)
        theta, f_tr, T_tr, K, K_S = self.transition(Vs, Vr)
        reasons = self.feasibility(Vs, Vr, K, f_tr)
        nm, nv, npp = self.M.size, Vs.size, pipes.size
        envelope = np.empty((nm, nv, len(pairs)))
        aw = np.empty((nm, nv, npp)) if self.road else None
        cr = self.cr[pipes]
        nf = self.fe.size + (self.fr.size if self.road else 0)
        chunk = max(1, _CHUNK_ELEMENTS // (nm * npp * nf))
        lnf = np.log(self.fe)
        for start in range(0, nv, chunk):
            sl = slice(start, min(nv, start + chunk))
            mag = np.abs(self._transmissibility(Vs[sl], Vr[sl], self.fe, cr))
            env = np.minimum(mag[:, :, pa, :], mag[:, :, pb, :])
            envelope[:, sl] = np.sqrt(np.trapezoid(env**2, lnf, axis=-1) / (lnf[-1] - lnf[0]))
            if self.road:
                aw[:, sl] = self._aw(Vs[sl], Vr[sl], cr)
        ok = reasons == 0
        with np.errstate(invalid="ignore"):
            if self.road:
                per_mass = np.minimum(aw[:, :, pa], aw[:, :, pb])
                primary = np.max(per_mass, axis=0)
            else:
                primary = np.repeat(np.max(T_tr, axis=0)[:, None], len(pairs), axis=1)
            secondary = np.max(envelope, axis=0)
        primary = np.where(ok[:, None], primary, np.nan)
        secondary = np.where(ok[:, None], secondary, np.nan)
        return {"theta": theta, "f_tr": f_tr, "T_tr": T_tr, "K": K, "K_S": K_S, "reasons": reasons,
                "envelope": envelope, "aw": aw, "primary": primary, "secondary": secondary,
                "pipes": pipes, "pairs": pairs}

    def primary(self, Vs: float, Vr: float, pair: tuple[int, int]) -> tuple[float, float]:
        """(objective, violation) of one design with one pair (catalogue indices)."""
        theta, f_tr, T_tr, K, K_S = self.transition(np.array([Vs]), np.array([Vr]))
        viol = float(self.violation(np.array([Vs]), np.array([Vr]), K, f_tr)[0])
        if not self.road:
            return float(np.max(T_tr)), viol
        aw = self._aw(np.array([Vs]), np.array([Vr]), self.cr[list(pair)])[:, 0, :]
        value = float(np.max(np.min(aw, axis=1)))
        return (value if math.isfinite(value) else math.inf), viol


def _lexicographic_best(primary: np.ndarray, secondary: np.ndarray) -> tuple[int, int]:
    """(volume, pair) index of the smallest primary; near-ties (1e-12 relative) by the secondary."""
    best = np.nanmin(primary)
    tie = np.isfinite(primary) & (primary <= best + 1e-12 * abs(best))
    sec = np.where(tie, np.where(np.isfinite(secondary), secondary, np.inf), np.inf)
    k = int(np.argmin(sec)) if np.isfinite(sec).any() else int(np.argmax(tie))
    return np.unravel_index(k, primary.shape)


# --- the result ---------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class DesignResult:
    """The recommended design and how it was found.

    Attributes
    ----------
    spec : DesignSpec
    spring_volume, reservoir_volume : float
        Recommended V_s, V_r [m^3].
    pipe_below, pipe_above : Pipe
        The pair: the smaller-C_r pipe (used below f_tr) and the larger (above).
    restriction_below, restriction_above : float
        Their C_r [m^3/(Pa s)].
    objective : float
        Worst case over the masses: |X/Y|_tr [-] ("transition") or a_w [m/s^2] ("road").
    envelope_rms : float
        Worst case over the masses of the ideal-switching envelope RMS over the band [-].
    worst_mass : float
        The mass [kg] where the objective is worst.
    masses, gauge_pressure : ndarray
        [kg], [Pa].
    theta, transition_frequency, transmissibility_at_transition : ndarray
        Per mass: theta [-], f_tr [Hz], |X/Y|_tr [-] (eqs. 31, 39, 40).
    envelope_by_mass : ndarray
        Envelope RMS per mass [-].
    aw_by_mass : ndarray or None
        Road: a_w [m/s^2] per mass and pipe of the pair, shape (n_masses, 2).
    road_pipe : tuple of str or None
        Road: the pipe the ideal rule uses at each mass.
    grid_spring_volume, grid_reservoir_volume : ndarray
        Grid axes [m^3].
    grid_objective, grid_secondary : ndarray
        Objective and envelope RMS on the grid, shape (n_Vs, n_Vr, n_pairs); NaN where infeasible.
    grid_reasons : ndarray of int
        Infeasibility bits (:data:`REASONS`) per grid point, shape (n_Vs, n_Vr); 0 feasible.
    grid_transition_frequency : ndarray
        (min, max) over masses of f_tr on the grid [Hz], shape (n_Vs, n_Vr, 2).
    pairs : list of (int, int)
        The pairs of the grid's last axis (indices into ``spec.pipes``).
    grid_best : dict
        The best grid point: spring_volume, reservoir_volume, pair, objective, envelope_rms.
    refinement : dict
        method, success, message, nfev, improved (bool), start and end objective.
    frequency : ndarray or None
        Road: the frequencies of the a_w integral [Hz].
    runtime : float
        Wall time of :func:`design` [s].
    """

    spec: DesignSpec
    spring_volume: float
    reservoir_volume: float
    pipe_below: Pipe
    pipe_above: Pipe
    restriction_below: float
    restriction_above: float
    objective: float
    envelope_rms: float
    worst_mass: float
    masses: np.ndarray
    gauge_pressure: np.ndarray
    theta: np.ndarray
    transition_frequency: np.ndarray
    transmissibility_at_transition: np.ndarray
    envelope_by_mass: np.ndarray
    aw_by_mass: np.ndarray | None
    road_pipe: tuple[str, ...] | None
    grid_spring_volume: np.ndarray
    grid_reservoir_volume: np.ndarray
    grid_objective: np.ndarray
    grid_secondary: np.ndarray
    grid_reasons: np.ndarray
    grid_transition_frequency: np.ndarray
    pairs: list
    grid_best: dict
    refinement: dict
    frequency: np.ndarray | None
    runtime: float

    # -- derived -------------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        return self.spec.objective.kind

    @property
    def worst_index(self) -> int:
        return int(np.argmin(np.abs(self.masses - self.worst_mass)))

    @property
    def pair_index(self) -> int:
        """Index of the recommended pair in :attr:`pairs`."""
        names = [p.name for p in self.spec.pipes]
        return self.pairs.index((names.index(self.pipe_below.name), names.index(self.pipe_above.name)))

    def suspension(self, mass: float | None = None) -> Suspension:
        """The recommended suspension with both pipes, at ``mass`` [kg] (default the worst case)."""
        return self.spec.suspension(self.spring_volume, self.reservoir_volume,
                                    self.worst_mass if mass is None else mass,
                                    pipes=(self.pipe_below, self.pipe_above))

    def linear_models(self, mass: float | None = None) -> tuple[LinearModel, LinearModel]:
        """The linear models of the two pipes (below, above) at ``mass`` [kg]."""
        s = self.suspension(mass)
        return tuple(LinearModel.from_suspension(v) for v in s.variants())

    def binding(self) -> list[dict]:
        """The limits the recommendation sits on, with the objective's slope if each were relaxed.

        Each entry: ``limit`` (e.g. ``"limits.reservoir_volume"``), ``side`` ("low"/"high"),
        ``value`` [SI], and for the volume limits ``slope``: d(objective)/d(ln V) just outside
        (negative: relaxing the limit would still improve the design).
        """
        spec, out = self.spec, []
        ev = _Evaluator(spec)
        pair = self.pairs[self.pair_index]
        for key, name, v in (("spring_volume", "V_s", self.spring_volume),
                             ("reservoir_volume", "V_r", self.reservoir_volume)):
            lo, hi = getattr(spec, key)
            for side, bound, sign in (("low", lo, -1.0), ("high", hi, 1.0)):
                if abs(v / bound - 1.0) < 1e-6:
                    h = 1e-4
                    vout = v * math.exp(sign * h)
                    args = (vout, self.reservoir_volume) if key == "spring_volume" else (self.spring_volume, vout)
                    f1, viol = ev.primary(*args, pair)
                    slope = (f1 - self.objective) / h
                    out.append({"limit": f"limits.{key}", "name": name, "side": side, "value": bound,
                                "slope": slope, "outside_feasible": viol == 0.0})
        sp = spec.base.spring
        if sp.min_height is not None:
            vmin = sp.volume_slope * (sp.height - sp.min_height)
            if self.spring_volume <= vmin * (1 + 1e-3):
                out.append({"limit": "spring stroke", "name": "V_s", "side": "low", "value": vmin, "slope": None,
                            "outside_feasible": False})
        if spec.transition_frequency is not None:
            lo, hi = spec.transition_frequency
            f = self.transition_frequency
            if f.min() <= lo * (1 + 1e-3):
                out.append({"limit": "limits.transition_frequency", "name": "f_tr", "side": "low", "value": lo,
                            "slope": None, "mass": float(self.masses[np.argmin(f)])})
            if f.max() >= hi * (1 - 1e-3):
                out.append({"limit": "limits.transition_frequency", "name": "f_tr", "side": "high", "value": hi,
                            "slope": None, "mass": float(self.masses[np.argmax(f)])})
        return out

    # -- output ----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The recommendation and its diagnostics (SI units, f in Hz; JSON-serialisable)."""
        def fl(a):
            return [None if not np.isfinite(x) else float(x) for x in np.ravel(a)]

        best_map = np.nanmin(np.where(np.isfinite(self.grid_objective), self.grid_objective, np.inf), axis=2)
        best_map = np.where(np.isfinite(best_map), best_map, np.nan)
        d = {
            "title": self.spec.title,
            "source": self.spec.source,
            "base": self.spec.base_source,
            "objective_kind": self.kind,
            "objective": float(self.objective),
            "objective_units": "1" if self.kind == "transition" else "m/s^2",
            "envelope_rms": float(self.envelope_rms),
            "envelope_band_hz": list(self.spec.objective.band),
            "spring_volume_m3": float(self.spring_volume),
            "reservoir_volume_m3": float(self.reservoir_volume),
            "pipe_below": {"name": self.pipe_below.name, "restriction": self.restriction_below,
                           "diameter_m": self.pipe_below.diameter, "length_m": self.pipe_below.length},
            "pipe_above": {"name": self.pipe_above.name, "restriction": self.restriction_above,
                           "diameter_m": self.pipe_above.diameter, "length_m": self.pipe_above.length},
            "worst_mass_kg": float(self.worst_mass),
            "masses_kg": fl(self.masses),
            "gauge_pressure_pa": fl(self.gauge_pressure),
            "theta": fl(self.theta),
            "transition_frequency_hz": fl(self.transition_frequency),
            "transmissibility_at_transition": fl(self.transmissibility_at_transition),
            "envelope_rms_by_mass": fl(self.envelope_by_mass),
            "transition_frequency_range_hz": [float(self.transition_frequency.min()),
                                              float(self.transition_frequency.max())],
            "binding": [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in b.items()}
                        for b in self.binding()],
            "grid": {
                "points": self.spec.grid, "spacing": self.spec.spacing,
                "spring_volume_m3": fl(self.grid_spring_volume),
                "reservoir_volume_m3": fl(self.grid_reservoir_volume),
                "best_objective": [fl(row) for row in best_map],
                "reasons": self.grid_reasons.tolist(),
                "n_infeasible": int(np.count_nonzero(self.grid_reasons)),
                "best": self.grid_best,
            },
            "refinement": self.refinement,
            "runtime_s": float(self.runtime),
        }
        if self.kind == "road":
            d["road"] = {"road_class": self.spec.objective.road_class, "speed_m_per_s": self.spec.objective.speed,
                         "aw_by_mass": [fl(r) for r in self.aw_by_mass], "pipe_by_mass": list(self.road_pipe)}
        return d

    def to_toml(self) -> str:
        """A config: the base with the recommended volumes and the two pipes, loaded at the worst-case
        mass (p_g = M g / A_s follows)."""
        spec, sp, gas = self.spec, self.spec.base.spring, self.spec.base.gas
        lo, hi = self.transition_frequency.min(), self.transition_frequency.max()
        unit = "" if self.kind == "transition" else " m/s^2"
        lines = [
            "# airspring design for the switching strategy (Nieto et al. 2008, section 5)",
            f"# spec: {spec.source}; base: {spec.base_source}; objective: {self.kind}",
            f"# masses {self.masses.min():g}-{self.masses.max():g} kg ({self.masses.size} points); "
            f"worst case {self.objective:.6g}{unit} at {self.worst_mass:g} kg",
            f"# f_tr = {lo:.4g}-{hi:.4g} Hz over the masses; switch to {self.pipe_above.name!r} above f_tr, "
            f"{self.pipe_below.name!r} below",
            "# loaded at the worst-case mass; change load.mass for another (the pressure follows M g / A_s)",
            f"title = {_toml_string('design: ' + (spec.title or spec.source))}",
            "",
            "[spring]",
            f'height = "{sp.height * 1e3:.10g} mm"',
            f'area = "{sp.area * 1e4:.10g} cm^2"',
            f'area_slope = "{sp.area_slope:.10g} m^2/m"',
            f'volume = "{self.spring_volume * 1e3:.10g} L"',
            f'volume_slope = "{sp.volume_slope * 1e4:.10g} cm^2"',
        ]
        if sp.min_height is not None:
            lines.append(f'min_height = "{sp.min_height * 1e3:.10g} mm"')
        if sp.max_height is not None:
            lines.append(f'max_height = "{sp.max_height * 1e3:.10g} mm"')
        lines += ["", "[reservoir]", f'volume = "{self.reservoir_volume * 1e3:.10g} L"']
        for pipe in (self.pipe_below, self.pipe_above):
            lines += ["", f"[pipes.{_toml_key(pipe.name)}]"]
            if pipe.restriction is not None:
                lines.append(f'restriction = "{pipe.restriction:.10g} m^3/(Pa*s)"')
                if pipe.diameter is not None:
                    lines.append(f'diameter = "{pipe.diameter * 1e3:.10g} mm"')
            else:
                lines.append(f'diameter = "{pipe.diameter * 1e3:.10g} mm"')
                lines.append(f'length = "{pipe.length:.10g} m"')
        lines += ["", "[gas]", f'temperature = "{gas.temperature:.10g} K"', f"gamma = {gas.gamma!r}",
                  f"polytropic_index = {gas.polytropic_index!r}",
                  f'gas_constant = "{gas.gas_constant:.10g} J/(kg*K)"',
                  f'atmospheric_pressure = "{gas.atmospheric_pressure:.10g} Pa"']
        if gas.viscosity is not None:
            lines.append(f'viscosity = "{gas.viscosity:.10g} Pa*s"')
        lines += ["", "[load]", f'mass = "{self.worst_mass:.10g} kg"',
                  f'gravity = "{spec.base.load.gravity:.10g} m/s^2"']
        return "\n".join(lines) + "\n"

    def report(self) -> str:
        """A short Markdown text: the recommendation and why (binding limits, worst mass, f_tr, pair)."""
        return _report(self)

    def plot(self, path=None, *, title=None):
        """Design chart: the worst-case objective over (V_r, V_s) (best pair at each point;
        infeasible designs hatched, optimum marked), and f_tr, |X/Y|_tr (and a_w) against mass.

        Returns ``(fig, axes)``; saves a PNG (atomically) if ``path`` is given.
        """
        return _plot(self, path, title)


def _toml_key(name: str) -> str:
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else _toml_string(name)


def _toml_string(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)


# --- the search ----------------------------------------------------------------------------------
def design(spec: DesignSpec | str | Path) -> DesignResult:
    """Find the volumes and pipe pair that minimise the spec's worst-case objective.

    Parameters
    ----------
    spec : DesignSpec, or str or Path of a spec file

    Returns
    -------
    DesignResult

    Raises
    ------
    InfeasibleDesignError
        If the pressure limits exclude a mass of the range (no volume changes ``p_g = M g / A_s``)
        or no grid point satisfies the other limits.
    ConfigError
        For a spec file with errors.
    """
    from scipy import optimize

    started = time.perf_counter()
    if not isinstance(spec, DesignSpec):
        spec = load_design_spec(spec)
    _check_pressure(spec)
    ev = _Evaluator(spec)
    vs_axis, vr_axis = spec.axis("spring_volume"), spec.axis("reservoir_volume")
    VS, VR = np.meshgrid(vs_axis, vr_axis, indexing="ij")
    res = ev.evaluate(VS.ravel(), VR.ravel())
    n = spec.grid
    reasons = res["reasons"].reshape(n, n)
    if np.all(reasons != 0):
        raise InfeasibleDesignError(_infeasible_message(spec, res, reasons))
    f_tr = np.where(np.isfinite(res["f_tr"]), res["f_tr"], np.nan)
    ftr_range = np.stack([np.fmin.reduce(f_tr, axis=0), np.fmax.reduce(f_tr, axis=0)], axis=-1)
    iv, ip = _lexicographic_best(res["primary"], res["secondary"])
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
            ip = int(_lexicographic_best(one["primary"], one["secondary"])[1])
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
    return DesignResult(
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
    bad = (pg < lo * (1 - _LIMIT_RTOL)) | (pg > hi * (1 + _LIMIT_RTOL))
    if not bad.any():
        return
    sp = spec.base.spring
    parts = []
    for side, mask, limit in (("below", pg < lo * (1 - _LIMIT_RTOL), lo), ("above", pg > hi * (1 + _LIMIT_RTOL), hi)):
        if mask.any():
            parts.append(f"{M[mask].min():g}-{M[mask].max():g} kg need p_g = {pg[mask].min() / 1e5:.4g}-"
                         f"{pg[mask].max() / 1e5:.4g} bar, {side} {limit / 1e5:g} bar")
    raise InfeasibleDesignError(
        f"limits.pressure = [{lo / 1e5:g} bar, {hi / 1e5:g} bar]: the masses {'; '.join(parts)} "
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
                 f"{lo:.4g}-{hi:.4g} Hz across the masses, and every design's f_tr moves by at least "
                 f"{spread:.3g} Hz over the mass range;")
    sp = spec.base.spring
    if counts[2] and sp.min_height is not None:
        vmin = sp.volume_slope * (sp.height - sp.min_height)
        extra += (f" V_s must exceed kappa (z0 - min_height) = {vmin * 1e3:.4g} L for the spring to keep a volume "
                  f"over its stroke (limits.spring_volume = [{spec.spring_volume[0] * 1e3:g} L, "
                  f"{spec.spring_volume[1] * 1e3:g} L]);")
    return (f"{spec.source}: no design on the {spec.grid} x {spec.grid} grid satisfies the limits ({why});"
            f"{extra} widen the limits or change mass.range")


# --- the report ------------------------------------------------------------------------------------
def _L(v: float) -> str:
    return f"{v * 1e3:.4g} L"


def _report(r: DesignResult) -> str:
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
    lines += [f"Base `{spec.base_source}`, masses {m.min():g}-{m.max():g} kg ({m.size} points); "
              f"objective: {what}.", ""]
    lim_vs, lim_vr = spec.spring_volume, spec.reservoir_volume
    lines += ["| | recommendation |", "|---|---|",
              f"| spring volume V_s | {_L(r.spring_volume)} (limits {_L(lim_vs[0])}-{_L(lim_vs[1])}) |",
              f"| reservoir volume V_r | {_L(r.reservoir_volume)} (limits {_L(lim_vr[0])}-{_L(lim_vr[1])}) |",
              f"| pipe below f_tr | `{r.pipe_below.name}`, C_r = {r.restriction_below:.3g} m^3/(Pa s) |",
              f"| pipe above f_tr | `{r.pipe_above.name}`, C_r = {r.restriction_above:.3g} m^3/(Pa s) |",
              f"| worst case | {obj_name.replace('|', chr(92) + '|')} = {obj_text} at {r.worst_mass:g} kg |",
              f"| worst-case \\|X/Y\\|_tr | {r.transmissibility_at_transition.max():.4g} at "
              f"{m[np.argmax(r.transmissibility_at_transition)]:g} kg (theta = {r.theta[np.argmax(r.transmissibility_at_transition)]:.4g}) |",
              f"| f_tr over the masses | {f.min():.4g}-{f.max():.4g} Hz |",
              f"| envelope RMS ({spec.objective.band[0]:g}-{spec.objective.band[1]:g} Hz, worst mass) | {r.envelope_rms:.4g} |",
              ""]
    lines += ["## Why", ""]
    lines += _why_volumes(r)
    lines += _why_mass(r)
    lines += _why_ftr(r)
    lines += _why_pair(r)
    lines += _why_infeasible(r)
    ref = r.refinement
    lines += [f"- **Search.** {spec.grid} x {spec.grid} grid ({spec.spacing}) x {len(r.pairs)} pipe pairs: best grid "
              f"point V_s = {_L(r.grid_best['spring_volume'])}, V_r = {_L(r.grid_best['reservoir_volume'])}, "
              f"{obj_name} = {r.grid_best['objective']:.6g}; refinement: "
              + (f"{ref['method']}, {ref['nfev']} evaluations, {ref['end']:.6g}"
                 + (" (improved)" if ref["improved"] else " (no improvement: the grid point stands)")
                 if ref["method"] else ref["message"])
              + f"; {r.runtime:.2g} s.", ""]
    lines += ["## Per mass", ""]
    head = "| mass [kg] | p_g [bar] | theta | f_tr [Hz] | \\|X/Y\\|_tr | envelope RMS |"
    sep = "|---|---|---|---|---|---|"
    if kind == "road":
        head += f" a_w `{r.pipe_below.name}` | a_w `{r.pipe_above.name}` | pipe used |"
        sep += "---|---|---|"
    lines += [head, sep]
    for i in range(m.size):
        row = (f"| {m[i]:g} | {r.gauge_pressure[i] / 1e5:.4g} | {r.theta[i]:.4g} | {f[i]:.4g} | "
               f"{r.transmissibility_at_transition[i]:.4g} | {r.envelope_by_mass[i]:.4g} |")
        if kind == "road":
            row += f" {r.aw_by_mass[i, 0]:.4g} | {r.aw_by_mass[i, 1]:.4g} | `{r.road_pipe[i]}` |"
        lines.append(row)
    return "\n".join(lines) + "\n"


def _why_volumes(r: DesignResult) -> list[str]:
    spec = r.spec
    ev = _Evaluator(spec)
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
            physics = {"V_s": "K_VS = n P A_s kappa / V_s rises faster than K_VSR = n P A_s kappa / (V_s + V_r) as V_s "
                              "shrinks, so K_S/K rises",
                       "V_r": "K_VSR = n P A_s kappa / (V_s + V_r) falls while K_S does not change"}[name]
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
            out.append(f"- **{name} at its {'lower' if b['side'] == 'low' else 'upper'} limit** ({_L(b['value'])}): "
                       f"{why}{still}. The limit binds.")
        elif held_by_ftr:
            b = held_by_ftr[0]
            out.append(f"- **{name} = {_L(v)}, inside its limits, held by the f_tr limit** ({b['value']:g} Hz at "
                       f"{b['mass']:g} kg): {why}; but f_tr^2 = 2 K_S K / (M (K_S + K)) grows as {name} "
                       f"{'shrinks' if name == 'V_s' else 'grows'} "
                       f"(both stiffnesses {'rise' if name == 'V_s' else 'fall'}), so {name} stops where f_tr meets "
                       "the limit.")
        else:
            out.append(f"- **{name} = {_L(v)}, inside its limits**: {why}; the objective is stationary there "
                       f"(d obj / d ln {name} = {d_obj:.3g}).")
    for b in binding:
        if b["limit"] == "spring stroke":
            out.append(f"- **The stroke.** V_s is within 0.1 % of kappa (z0 - min_height) = {_L(b['value'])}, "
                       "below which the spring's volume would vanish at min_height; the linear model holds only "
                       "for small strokes there (the compression ratio V_s / V_s(min_height) is huge).")
    sp = spec.base.spring
    if sp.min_height is not None and not road:
        vmin = sp.volume_slope * (sp.height - sp.min_height)
        if any(b["limit"] == "limits.spring_volume" and b["side"] == "low" for b in binding):
            out.append(f"  The physical floor is kappa (z0 - min_height) = {_L(vmin)}: at V_s = {_L(r.spring_volume)} "
                       f"the spring keeps only {_L(r.spring_volume - vmin)} at min_height "
                       f"(compression ratio {r.spring_volume / (r.spring_volume - vmin):.3g}), far outside the "
                       "small-stroke linear model; check large strokes with the nonlinear model.")
    both = sum(1 for b in binding if b["limit"].startswith("limits.") and b["name"] in ("V_s", "V_r")) == 2
    if not road and both:
        out.append("- **Trivial optimum.** The objective depends on the volumes only through theta, and theta is "
                   "monotonic in both, so eq. (40) is minimised at the corner (smallest V_s, largest V_r) unless an "
                   "f_tr limit cuts it off: the paper's conclusion, with the limits deciding how far it goes.")
    return out


def _why_mass(r: DesignResult) -> list[str]:
    spec, ev = r.spec, _Evaluator(r.spec)
    t = ev.terms(np.array([[r.spring_volume]]), np.array([[r.reservoir_volume]]))
    K_AS, K_S = t["K_AS"][:, 0], t["K_AS"][:, 0] + t["K_VS"][:, 0]
    m, th = r.masses, r.theta
    i0, i1 = 0, m.size - 1
    P = ev.P
    share0, share1 = K_AS[i0] / K_S[i0], K_AS[i1] / K_S[i1]
    lam = spec.base.spring.area_slope
    trend = "falls" if th[i1] < th[i0] else "rises"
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
        out.insert(0, f"- **Worst mass {r.worst_mass:g} kg** for a_w ({r.objective:.4g} m/s^2; "
                      f"{r.aw_by_mass.min(axis=1).min():.4g} m/s^2 at best): the used pipe's natural frequency goes "
                      f"{_fmt(fn[0])} Hz at {m[i0]:g} kg -> {_fmt(fn[1])} Hz at {m[i1]:g} kg (the stiffnesses grow "
                      "less than M because P carries p_atm); the worst mass is where the resonance sits highest in "
                      "the road's acceleration spectrum, net of damping.")
    return out


def _why_ftr(r: DesignResult) -> list[str]:
    ev = _Evaluator(r.spec)
    t = ev.terms(np.array([[r.spring_volume]]), np.array([[r.reservoir_volume]]))
    K_S = t["K_AS"][:, 0] + t["K_VS"][:, 0]
    fs = np.sqrt(K_S / r.masses) / (2 * math.pi)
    fac = np.sqrt(2.0 / (r.theta**2 + 1.0))
    f, m = r.transition_frequency, r.masses
    i0, i1 = 0, m.size - 1
    direction = "falls" if f[i1] < f[i0] else "rises"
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


def _why_pair(r: DesignResult) -> list[str]:
    spec = r.spec
    ev = _Evaluator(spec)
    one = ev.evaluate([r.spring_volume], [r.reservoir_volume])
    sec = one["secondary"][0]
    order = np.argsort(sec)
    names = [p.name for p in spec.pipes]
    ranked = ", ".join(f"({names[spec.pairs[q][0]]}, {names[spec.pairs[q][1]]}) {sec[q]:.6g}" for q in order[:3])
    extreme = (0, len(spec.pipes) - 1)
    chosen = spec.pairs[r.pair_index]
    k = r.worst_index
    lm_b, lm_a = r.linear_models(r.masses[k])
    damp = (f"at {r.worst_mass:g} kg `{r.pipe_below.name}` has epsilon = {lm_b.epsilon:.3g}, damping ratio "
            f"{_fmt(lm_b.damping_ratio)} at {_fmt(lm_b.natural_frequency)} Hz; `{r.pipe_above.name}` epsilon = "
            f"{lm_a.epsilon:.3g}, damping ratio {_fmt(lm_a.damping_ratio)} at {_fmt(lm_a.natural_frequency)} Hz")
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


def _why_infeasible(r: DesignResult) -> list[str]:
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
            parts.append(f"{text}: {int(mask.sum())} points (V_s {_L(r.grid_spring_volume[iv].min())}-"
                         f"{_L(r.grid_spring_volume[iv].max())}, V_r {_L(r.grid_reservoir_volume[ir].min())}-"
                         f"{_L(r.grid_reservoir_volume[ir].max())})")
    ok = reasons == 0
    cols = []
    for j in sorted({0, reasons.shape[1] - 1}):
        vs = r.grid_spring_volume[ok[:, j]]
        cols.append(f"at V_r = {_L(r.grid_reservoir_volume[j])}: "
                    + (f"V_s {_L(vs.min())}-{_L(vs.max())}" if vs.size else "none"))
    return [f"- **Infeasible regions** ({n_bad} of {reasons.size} grid points, hatched on the chart): "
            + "; ".join(parts) + f". Feasible {', '.join(cols)}."]


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.3g}"


# --- the chart ------------------------------------------------------------------------------------
def _plot(r: DesignResult, path, title):
    from matplotlib.figure import Figure

    from .. import plotting

    road = r.kind == "road"
    fig = Figure(figsize=(11, 5.2 if not road else 6.4), layout="constrained")
    gs = fig.add_gridspec(3 if road else 2, 2, width_ratios=[1.35, 1])
    ax = fig.add_subplot(gs[:, 0])
    x, y = r.grid_reservoir_volume * 1e3, r.grid_spring_volume * 1e3
    z = r.grid_objective[:, :, r.pair_index] if not road else \
        np.nanmin(np.where(np.isfinite(r.grid_objective), r.grid_objective, np.inf), axis=2)
    z = np.where(np.isfinite(z), z, np.nan)
    mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap="viridis_r")
    zf = z[np.isfinite(z)]
    if zf.size > 3 and np.ptp(zf) > 0 and min(z.shape) >= 2:
        lines = ax.contour(x, y, z, levels=8, colors="k", linewidths=0.5, alpha=0.6)
        ax.clabel(lines, fontsize=7, fmt="%.3g")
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
    ax.plot(r.grid_best["reservoir_volume"] * 1e3, r.grid_best["spring_volume"] * 1e3, "X", color="w", mec="k",
            ms=9, label="best grid point")
    ax.plot(r.reservoir_volume * 1e3, r.spring_volume * 1e3, "*", color="C3", ms=16, mec="k",
            label=f"optimum: V_s = {_L(r.spring_volume)}, V_r = {_L(r.reservoir_volume)}")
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
    ax.set_xlabel("reservoir volume V_r [L]")
    ax.set_ylabel("spring volume V_s [L]")
    label = "worst-case |X/Y|_tr [-]" if not road else "worst-case a_w [m/s^2] (best pair)"
    fig.colorbar(mesh, ax=ax, label=label, shrink=0.9)
    ax.legend(fontsize=7, loc="lower left", framealpha=0.85)
    ax.set_title(f"{r.kind} objective over {r.masses.min():g}-{r.masses.max():g} kg\n"
                 f"pipes {r.pipe_below.name} (below f_tr) / {r.pipe_above.name} (above)", fontsize=9)

    a1 = fig.add_subplot(gs[0, 1])
    m = r.masses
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
        plotting.save(fig, path)
    return fig, axes
