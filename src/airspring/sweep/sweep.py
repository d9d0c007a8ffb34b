"""Parameter sweeps: the analyses of one suspension run over many variants of it, in parallel.

A sweep is described by a TOML *spec*: a base suspension (a preset or a config file), the named
parameters to vary (:meth:`Suspension.with_parameter`), how to sample them (a grid, random or a
Latin hypercube) and which analyses to run on each variant::

    base = "nieto2008"                  # a preset, or a config path relative to this file
    pipes = ["cr1e-5"]                  # optional: only these pipes of the base

    [vary]
    "reservoir.volume" = { range = ["0.5 L", "4 L"], points = 8, spacing = "log" }
    "spring.volume" = { values = ["0.7 L", "0.875 L", "1 L"] }

    [sampling]                          # optional; grid is the default (cartesian product)
    method = "grid"                     # or "random", "lhs" with n = 1000, seed = 0

    [analyses]
    linear = true
    transmissibility = { model = "linear", fmin = "0.5 Hz", fmax = "7 Hz", points = 30 }
    stiffness = { model = "nonlinear", amplitude = "5 mm" }
    step = { size = "10 mm", duration = "6 s" }

:func:`run_sweep` evaluates the variants in chunks on Dask (a local cluster of processes, or an
existing one) or serially, keeps every finished chunk in a sidecar folder ``OUT.parts/`` so that
an interrupted run resumes where it stopped, and returns (and writes, as NetCDF) an
:class:`xarray.Dataset`: one dimension per swept parameter for a grid (a ``variant`` dimension
for random or LHS samples), plus ``pipe`` and the frequency dimensions. A variant that fails
(:class:`InputError`, :class:`SimulationError`) is recorded with ``status = 1``, its message and
NaNs; the sweep goes on. :func:`design_chart` maps a scalar result over two swept parameters.

Everything inside is SI; units are read only from the spec (:func:`airspring.units.to_si`).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import logging
import math
import os
import shutil
import sys
import time
import uuid
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import ConfigError, InputError, SimulationError, ValidityWarning
from ..model.suspension import Suspension
from ..io.spec import check_keys as _check_keys
from ..io.spec import choice as _choice
from ..io.spec import count as _count
from ..io.spec import quantity as _quantity
from ..io.spec import read_spec
from ..units import UNITS

__all__ = ["SweepSpec", "VaryAxis", "FrequencyOptions", "StepOptions", "load_spec", "parse_spec",
           "run_sweep", "design_chart", "METHODS", "SPACINGS"]

#: Sampling methods of ``[sampling] method``.
METHODS = ("grid", "random", "lhs")
#: Spacings of a ``range`` in ``[vary]``.
SPACINGS = ("linear", "log")
_MODELS = ("nonlinear", "linear")
_TOP_KEYS = ("base", "title", "description", "pipes", "vary", "sampling", "analyses")
_VARY_KEYS = ("values", "range", "points", "spacing")
_SAMPLING_KEYS = ("method", "n", "seed")
_ANALYSES = ("linear", "transmissibility", "stiffness", "step")
_FREQ_KEYS = ("model", "fmin", "fmax", "points", "amplitude")
_STEP_KEYS = ("size", "duration", "model")
#: Version of the layout of ``OUT.parts/`` (part files and manifest).
_PARTS_FORMAT = 1
#: Largest default chunk [variants] with a nonlinear analysis (seconds each) and without.
_CHUNK_CAP_NONLINEAR = 8
_CHUNK_CAP_LINEAR = 1000


# --- the spec ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class VaryAxis:
    """One varied parameter.

    Attributes
    ----------
    name : str
        A parameter name of :meth:`Suspension.with_parameter` (``"reservoir.volume"``).
    kind : str
        Its kind of quantity (:data:`airspring.units.UNITS`).
    values : tuple of float or None
        Explicit values [SI]; for a grid ``range`` they are the grid points.
    low, high : float or None
        The ``range`` [SI] (None for explicit values).
    spacing : {"linear", "log", "values"}
        How the range is filled or sampled (log: uniform in log of the value).
    """

    name: str
    kind: str
    values: tuple[float, ...] | None
    low: float | None
    high: float | None
    spacing: str

    @property
    def units(self) -> str:
        """SI unit of the parameter (``"1"`` for a dimensionless one)."""
        return UNITS[self.kind] or "1"

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Map samples ``u`` in [0, 1) onto the range (linearly, or linearly in log for "log")."""
        u = np.asarray(u, float)
        if self.spacing == "log":
            return np.exp(np.log(self.low) + u * (np.log(self.high) - np.log(self.low)))
        return self.low + u * (self.high - self.low)


@dataclass(frozen=True)
class FrequencyOptions:
    """A frequency response in a sweep: ``points`` log-spaced frequencies in [fmin, fmax] [Hz],
    excitation amplitude [m] (nonlinear model only)."""

    model: str
    fmin: float
    fmax: float
    points: int
    amplitude: float

    @property
    def frequencies(self) -> np.ndarray:
        """The frequencies [Hz] (geometric spacing, as the command line)."""
        return np.geomspace(self.fmin, self.fmax, self.points)


@dataclass(frozen=True)
class StepOptions:
    """A step response in a sweep: base step ``size`` [m], ``duration`` [s]."""

    size: float
    duration: float
    model: str = "nonlinear"


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, validated sweep spec (see the module docstring for the TOML format).

    Build it with :func:`load_spec` or :func:`parse_spec`.

    Attributes
    ----------
    base : Suspension
        The base suspension (only the selected pipes).
    base_source : str
        ``base`` as written in the spec.
    axes : tuple of VaryAxis
        The varied parameters, in the order of the spec.
    method : {"grid", "random", "lhs"}
    n : int or None
        Number of samples (random, lhs).
    seed : int
        Seed of the random and LHS samples.
    linear : bool
    transmissibility, stiffness : FrequencyOptions or None
    step : StepOptions or None
    text : str
        The spec as written.
    hash : str
        SHA-256 of the spec's content and of the base config's text (comments and layout of the
        spec do not count).
    source : str
        Where the spec came from, for messages.
    title : str
    """

    base: Suspension
    base_source: str
    axes: tuple[VaryAxis, ...]
    method: str
    n: int | None
    seed: int
    linear: bool
    transmissibility: FrequencyOptions | None
    stiffness: FrequencyOptions | None
    step: StepOptions | None
    text: str
    hash: str
    source: str = "spec"
    title: str = ""

    @property
    def pipes(self) -> list[str]:
        """Names of the pipes analysed in every variant (``"closed"`` for a closed spring)."""
        return [v.name for v in self.base.variants()]

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the grid (one entry per axis), or ``(n,)`` for random/LHS samples."""
        if self.method == "grid":
            return tuple(len(a.values) for a in self.axes)
        return (self.n,)

    @property
    def n_variants(self) -> int:
        return int(np.prod(self.shape))

    @property
    def nonlinear(self) -> bool:
        """True if an analysis uses the nonlinear model (seconds per variant, not microseconds)."""
        return any(o is not None and o.model == "nonlinear" for o in (self.transmissibility, self.stiffness, self.step))

    def samples(self) -> np.ndarray:
        """Parameter values of every variant [SI], shape (n_variants, n_axes).

        Grid: the cartesian product in C order (the last axis varies fastest). Random: uniform
        (log-uniform for ``spacing = "log"``) with ``numpy.random.default_rng(seed)``. LHS:
        :class:`scipy.stats.qmc.LatinHypercube` seeded with the same generator, so each of the n
        equal strata of every parameter (equal in log for ``"log"``) holds exactly one sample.
        """
        if self.method == "grid":
            mesh = np.meshgrid(*[np.asarray(a.values) for a in self.axes], indexing="ij")
            return np.stack([m.ravel() for m in mesh], axis=1)
        rng = np.random.default_rng(self.seed)
        d = len(self.axes)
        if self.method == "random":
            u = rng.random((self.n, d))
        else:
            from scipy.stats import qmc

            try:
                engine = qmc.LatinHypercube(d=d, rng=rng)
            except TypeError:  # scipy < 1.15 names it seed
                engine = qmc.LatinHypercube(d=d, seed=rng)
            u = engine.random(self.n)
        return np.stack([a.from_unit(u[:, k]) for k, a in enumerate(self.axes)], axis=1)


def _flatten_vary(table: dict, prefix: str = "") -> dict:
    """``[vary]`` entries by full parameter name: an unquoted dotted key (``spring.volume = {...}``)
    arrives as nested tables, a quoted one (``"spring.volume" = {...}``) as one key."""
    out = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and v and not (set(v) & set(_VARY_KEYS)):
            out.update(_flatten_vary(v, name + "."))
        else:
            out[name] = v
    return out


def _axis(name: str, entry, method: str, base: Suspension) -> VaryAxis:
    key = f"vary.{name}"
    try:
        kind = Suspension.parameter_kind(name)
    except InputError as exc:
        raise ConfigError(f"{key}: {exc}") from None
    parts = name.split(".")
    if parts[0] == "pipes" and parts[1] not in [p.name for p in base.pipes]:
        raise ConfigError(f"{key}: the base has no pipe {parts[1]!r}; its pipes: "
                          f"{', '.join(p.name for p in base.pipes) or '(none: closed spring)'}")
    if parts[0] in ("pipe", "pipes") and not base.pipes:
        raise ConfigError(f"{key}: the base is a closed spring (no pipe to vary)")
    if parts[0] == "reservoir" and base.reservoir is None:
        raise ConfigError(f"{key}: the base has no reservoir")
    if not isinstance(entry, dict):
        raise ConfigError(f"{key} = {entry!r}: must be a table such as {{ values = [...] }} or "
                          "{ range = [low, high], points = N, spacing = \"linear\" }")
    _check_keys(entry, key, _VARY_KEYS)
    spacing = _choice(entry.get("spacing", "linear"), f"{key}.spacing", SPACINGS)
    if "values" in entry:
        for other in ("range", "points", "spacing"):
            if other in entry:
                raise ConfigError(f"{key}: give either values = [...] or range = [low, high], not both "
                                  f"(found values and {other})")
        raw = entry["values"]
        if not isinstance(raw, list) or not raw:
            raise ConfigError(f"{key}.values = {raw!r}: must be a non-empty list such as [\"1 L\", \"2 L\"]")
        if method != "grid":
            raise ConfigError(f"{key}.values: sampling.method = {method!r} samples a range; give "
                              "range = [low, high] (values are for method = \"grid\")")
        values = tuple(_quantity(v, kind, f"{key}.values[{i}]") for i, v in enumerate(raw))
        if len(set(values)) != len(values):
            raise ConfigError(f"{key}.values = {raw!r}: holds the same value twice")
        return VaryAxis(name, kind, values, None, None, "values")
    if "range" not in entry:
        raise ConfigError(f"{key}: give values = [...] or range = [low, high]")
    raw = entry["range"]
    if not isinstance(raw, list) or len(raw) != 2:
        raise ConfigError(f"{key}.range = {raw!r}: must be [low, high], e.g. [\"0.5 L\", \"4 L\"]")
    low, high = (_quantity(v, kind, f"{key}.range[{i}]") for i, v in enumerate(raw))
    if not low < high:
        raise ConfigError(f"{key}.range = {raw!r}: need low < high")
    if spacing == "log" and not low > 0:
        raise ConfigError(f"{key}.range = {raw!r} with spacing = \"log\": both ends must be > 0")
    if method == "grid":
        if "points" not in entry:
            raise ConfigError(f"{key}: a range on a grid needs points = N (N >= 1)")
        points = _count(entry["points"], f"{key}.points")
        if points == 1:
            values = (low,)
        elif spacing == "log":
            values = tuple(float(v) for v in np.geomspace(low, high, points))
        else:
            values = tuple(float(v) for v in np.linspace(low, high, points))
        return VaryAxis(name, kind, values, low, high, spacing)
    if "points" in entry:
        raise ConfigError(f"{key}.points = {entry['points']!r}: points is for sampling.method = \"grid\"; "
                          f"with {method!r} the number of samples is sampling.n")
    return VaryAxis(name, kind, None, low, high, spacing)


def _frequency_options(value, key: str, band: tuple[str, str], amplitude: str) -> FrequencyOptions | None:
    if value is False:
        return None
    if value is True:
        value = {}
    if not isinstance(value, dict):
        raise ConfigError(f"analyses.{key} = {value!r}: must be true, false or a table "
                          f"{{ model = \"nonlinear\", fmin = \"{band[0]}\", fmax = \"{band[1]}\", points = 30, "
                          f"amplitude = \"{amplitude}\" }}")
    where = f"analyses.{key}"
    _check_keys(value, where, _FREQ_KEYS)
    model = _choice(value.get("model", "nonlinear"), f"{where}.model", _MODELS)
    fmin = _quantity(value.get("fmin", band[0]), "frequency", f"{where}.fmin")
    fmax = _quantity(value.get("fmax", band[1]), "frequency", f"{where}.fmax")
    if not 0 < fmin <= fmax:
        raise ConfigError(f"{where}: fmin = {fmin:g} Hz, fmax = {fmax:g} Hz: need 0 < fmin <= fmax")
    points = _count(value.get("points", 30), f"{where}.points")
    amp = _quantity(value.get("amplitude", amplitude), "length", f"{where}.amplitude")
    if not amp > 0:
        raise ConfigError(f"{where}.amplitude = {value.get('amplitude')!r}: must be > 0")
    return FrequencyOptions(model, fmin, fmax, points, amp)


def _step_options(value) -> StepOptions | None:
    if value is False:
        return None
    if value is True:
        value = {}
    if not isinstance(value, dict):
        raise ConfigError(f"analyses.step = {value!r}: must be true, false or a table "
                          "{ size = \"10 mm\", duration = \"6 s\", model = \"nonlinear\" }")
    _check_keys(value, "analyses.step", _STEP_KEYS)
    size = _quantity(value.get("size", "10 mm"), "length", "analyses.step.size")
    if size == 0:
        raise ConfigError(f"analyses.step.size = {value.get('size')!r}: must not be 0")
    duration = _quantity(value.get("duration", "6 s"), "time", "analyses.step.duration")
    if not duration > 0:
        raise ConfigError(f"analyses.step.duration = {value.get('duration')!r}: must be > 0")
    model = _choice(value.get("model", "nonlinear"), "analyses.step.model", _MODELS)
    return StepOptions(size, duration, model)


def parse_spec(text: str, *, source: str = "spec", base_dir: str | Path | None = None) -> SweepSpec:
    """Parse and validate the TOML text of a sweep spec.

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
    data, base, base_text = read_spec(text, source, base_dir, _TOP_KEYS)
    if "pipes" in data:
        names = data["pipes"]
        have = [p.name for p in base.pipes]
        if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
            raise ConfigError(f"pipes = {names!r}: must be a non-empty list of pipe names of the base: "
                              f"{', '.join(have)}")
        for n in names:
            if n not in have:
                raise ConfigError(f"pipes = {names!r}: the base has no pipe {n!r}; its pipes: "
                                  f"{', '.join(have) or '(none: closed spring)'}")
        base = base.replace(pipes=tuple(p for p in base.pipes if p.name in names))
    title = data.get("title", "")
    if not isinstance(title, str):
        raise ConfigError(f"title = {title!r}: must be a string")

    sampling = data.get("sampling", {})
    if not isinstance(sampling, dict):
        raise ConfigError(f"sampling = {sampling!r}: must be a table [sampling]")
    _check_keys(sampling, "sampling", _SAMPLING_KEYS)
    method = _choice(sampling.get("method", "grid"), "sampling.method", METHODS)
    n, seed = None, 0
    if method == "grid":
        for k in ("n", "seed"):
            if k in sampling:
                raise ConfigError(f"sampling.{k} = {sampling[k]!r}: only for method = \"random\" or \"lhs\" "
                                  "(a grid is the product of the [vary] values)")
    else:
        if "n" not in sampling:
            raise ConfigError(f"sampling.n is missing: method = {method!r} needs the number of samples, e.g. n = 100")
        n = _count(sampling["n"], "sampling.n")
        seed = sampling.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"sampling.seed = {seed!r}: must be a whole number >= 0")

    vary = data.get("vary")
    if not isinstance(vary, dict) or not vary:
        raise ConfigError(f"{source}: [vary] is missing or empty: give at least one parameter, e.g. "
                          "\"reservoir.volume\" = { values = [\"1 L\", \"2 L\"] }")
    axes = tuple(_axis(name, entry, method, base) for name, entry in _flatten_vary(vary).items())

    analyses = data.get("analyses")
    if not isinstance(analyses, dict):
        raise ConfigError(f"{source}: [analyses] is missing: choose any of linear = true, "
                          "transmissibility = {...}, stiffness = {...}, step = {...}")
    _check_keys(analyses, "analyses", _ANALYSES)
    linear = analyses.get("linear", False)
    if not isinstance(linear, bool):
        raise ConfigError(f"analyses.linear = {linear!r}: must be true or false")
    trans = _frequency_options(analyses.get("transmissibility", False), "transmissibility",
                               ("0.5 Hz", "7 Hz"), "1.5 mm")
    stiff = _frequency_options(analyses.get("stiffness", False), "stiffness", ("0.1 Hz", "25 Hz"), "5 mm")
    step = _step_options(analyses.get("step", False))
    if not (linear or trans or stiff or step):
        raise ConfigError(f"{source}: [analyses] selects nothing: choose any of linear = true, "
                          "transmissibility = {...}, stiffness = {...}, step = {...}")
    if base.mass is None and "load.mass" not in [a.name for a in axes]:
        for what, opt in (("transmissibility", trans), ("step", step)):
            if opt is not None:
                raise ConfigError(f"analyses.{what}: needs a sprung mass, but base = {data['base']!r} has no "
                                  "load.mass (a stiffness rig); vary load.mass or drop it")

    digest = hashlib.sha256(json.dumps({"format": _PARTS_FORMAT, "spec": data, "base": base_text},
                                       sort_keys=True, default=str).encode()).hexdigest()
    return SweepSpec(base=base, base_source=data["base"], axes=axes, method=method, n=n, seed=seed,
                     linear=linear, transmissibility=trans, stiffness=stiff, step=step, text=text,
                     hash=digest, source=source, title=title)


def load_spec(path: str | Path) -> SweepSpec:
    """Read a sweep spec file (TOML); a relative ``base`` path is taken from the spec's folder."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ConfigError(f"sweep spec {str(path)!r}: cannot read ({exc.strerror})") from None
    return parse_spec(text, source=str(path), base_dir=p.parent)


# --- outputs of one variant -------------------------------------------------------------------
@dataclass(frozen=True)
class _Var:
    name: str
    dims: tuple[str, ...]  # beyond the variant dimensions
    units: str
    long_name: str


_LINEAR_VARS = (
    ("f_n", "Hz", "natural frequency of the linear model (complex pole pair)"),
    ("damping_ratio", "1", "damping ratio of the linear model (complex pole pair)"),
    ("f_transition", "Hz", "transition frequency of the linear model, eq. (39)"),
    ("transmissibility_at_transition", "1", "|X/Y| at the transition frequency, eq. (40)"),
    ("K", "N/m", "static stiffness K = K_AS + K_VSR, eq. (29)"),
    ("K_S", "N/m", "closed-spring stiffness K_S = K_AS + K_VS, eq. (28)"),
    ("theta", "1", "theta = sqrt(K_S/K), eq. (31)"),
    ("epsilon", "1", "epsilon, eq. (32)"),
)


def _describe(opt: FrequencyOptions) -> str:
    return opt.model if opt.model == "linear" else f"nonlinear, amplitude {opt.amplitude * 1e3:g} mm"


def _variables(spec: SweepSpec) -> list[_Var]:
    out = []
    if spec.linear:
        out += [_Var(n, ("pipe",), u, ln) for n, u, ln in _LINEAR_VARS]
    if spec.transmissibility is not None:
        d = _describe(spec.transmissibility)
        fd = ("pipe", "transmissibility_frequency")
        out += [_Var("transmissibility_magnitude", fd, "1", f"transmissibility |X/Y| ({d})"),
                _Var("transmissibility_phase_deg", fd, "degree", f"phase of X/Y ({d})"),
                _Var("transmissibility_peak", ("pipe",), "1", f"largest |X/Y| on the frequency grid ({d})"),
                _Var("transmissibility_peak_frequency", ("pipe",), "Hz",
                     f"frequency of the largest |X/Y| on the grid ({d})")]
    if spec.stiffness is not None:
        d = _describe(spec.stiffness)
        fd = ("pipe", "stiffness_frequency")
        out += [_Var("stiffness_magnitude", fd, "N/m", f"dynamic stiffness |k| ({d})"),
                _Var("stiffness_phase_deg", fd, "degree", f"phase of k, the loss angle ({d})"),
                _Var("stiffness_phase_peak", ("pipe",), "degree", f"largest phase of k on the frequency grid ({d})"),
                _Var("stiffness_phase_peak_frequency", ("pipe",), "Hz",
                     f"frequency of the largest phase of k on the grid ({d})")]
    if spec.step is not None:
        d = f"{spec.step.model}, step {spec.step.size * 1e3:g} mm"
        out += [_Var("step_f_n", ("pipe",), "Hz", f"natural frequency by logarithmic decrement ({d})"),
                _Var("step_damping_ratio", ("pipe",), "1", f"damping ratio by logarithmic decrement ({d})"),
                _Var("step_x_final", ("pipe",), "m", f"static mass position after the step ({d})")]
    return out


def _shape(spec: SweepSpec, var: _Var) -> tuple[int, ...]:
    sizes = {"pipe": len(spec.pipes)}
    if spec.transmissibility is not None:
        sizes["transmissibility_frequency"] = spec.transmissibility.points
    if spec.stiffness is not None:
        sizes["stiffness_frequency"] = spec.stiffness.points
    return tuple(sizes[d] for d in var.dims)


def _nan(x) -> float:
    return math.nan if x is None else float(x)


def _analyse(spec: SweepSpec, s: Suspension) -> dict[str, np.ndarray]:
    """Every selected analysis of one variant (all its pipes): name -> array."""
    from .. import analysis
    from ..model.linear import LinearModel

    out: dict[str, np.ndarray] = {}
    if spec.linear:
        rows = [LinearModel.from_suspension(v).to_dict() for v in s.variants()]
        for name, _, _ in _LINEAR_VARS:
            out[name] = np.array([_nan(r[name]) for r in rows])
    for key, fn in (("transmissibility", analysis.transmissibility), ("stiffness", analysis.dynamic_stiffness)):
        opt = getattr(spec, key)
        if opt is None:
            continue
        f = opt.frequencies
        res = fn(s, f, amplitude=opt.amplitude, model=opt.model, show_progress=False)
        mag, ph = res.magnitude, res.phase_deg
        out[f"{key}_magnitude"] = mag
        out[f"{key}_phase_deg"] = ph
        peak_of = mag if key == "transmissibility" else ph
        j = np.argmax(peak_of, axis=1)
        rows = np.arange(peak_of.shape[0])
        out[f"{key}_{'peak' if key == 'transmissibility' else 'phase_peak'}"] = peak_of[rows, j]
        out[f"{key}_{'peak' if key == 'transmissibility' else 'phase_peak'}_frequency"] = f[j]
    if spec.step is not None:
        res = analysis.step_response(s, spec.step.size, spec.step.duration, model=spec.step.model)
        out["step_f_n"] = np.asarray(res.f_n, float)
        out["step_damping_ratio"] = np.asarray(res.damping_ratio, float)
        out["step_x_final"] = np.asarray(res.x_final, float)
    return out


def _variant(spec: SweepSpec, values) -> tuple[dict[str, np.ndarray] | None, str]:
    """One variant: (outputs or None if it failed, message)."""
    notes: list[str] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ValidityWarning)
            s = spec.base
            for axis, v in zip(spec.axes, values):
                s = s.with_parameter(axis.name, float(v))
            out = _analyse(spec, s)
    except (InputError, SimulationError) as exc:
        return None, f"{type(exc).__name__}: {exc}"
    for w in caught:
        if issubclass(w.category, ValidityWarning):
            if str(w.message) not in notes:
                notes.append(str(w.message))
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return out, "; ".join(f"note: {n}" for n in notes)


def _run_chunk(spec: SweepSpec, indices: np.ndarray, values: np.ndarray) -> dict[str, np.ndarray]:
    """Evaluate the variants ``indices`` (parameter rows ``values``); runs on a Dask worker.

    Returns arrays keyed ``index``, ``status`` (0 ok, 1 failed), ``message`` and one per output
    variable, each with a leading axis of len(indices).
    """
    variables = _variables(spec)
    m = len(indices)
    res = {v.name: np.full((m,) + _shape(spec, v), np.nan) for v in variables}
    status = np.zeros(m, np.int8)
    messages = []
    for i, row in enumerate(values):
        out, msg = _variant(spec, row)
        messages.append(msg)
        if out is None:
            status[i] = 1
            continue
        for v in variables:
            res[v.name][i] = out[v.name]
    res["index"] = np.asarray(indices, np.int64)
    res["status"] = status
    res["message"] = np.array(messages, dtype=str)
    return res


# --- parts: finished chunks on disk -----------------------------------------------------------
class _Parts:
    """The sidecar folder ``OUT.parts/``: a manifest (spec hash) and one .npz per finished chunk,
    each written atomically, so a killed run leaves only whole chunks."""

    def __init__(self, out: Path, spec: SweepSpec, restart: bool):
        self.folder = out.with_name(out.name + ".parts")
        self.manifest = self.folder / "manifest.json"
        self.spec = spec
        if self.folder.exists():
            old = self._read_manifest()
            if old is not None and old.get("spec_hash") != spec.hash and not restart:
                raise InputError(
                    f"{self.folder} holds partial results of a different sweep spec (hash "
                    f"{str(old.get('spec_hash'))[:12]}, this spec {spec.hash[:12]}, from {old.get('source')!r}): "
                    "rerun with --restart (restart=True) to discard them, or choose another output path")
            if restart or old is None or old.get("format") != _PARTS_FORMAT:
                self._discard()
        if not self.manifest.exists():
            from ..io.files import atomic_write

            self.folder.mkdir(parents=True, exist_ok=True)
            with atomic_write(self.manifest) as fh:
                json.dump({"format": _PARTS_FORMAT, "spec_hash": spec.hash, "n_variants": spec.n_variants,
                           "source": spec.source, "airspring_version": __version__,
                           "created": _now()}, fh, indent=2)

    def _read_manifest(self) -> dict | None:
        try:
            return json.loads(self.manifest.read_text())
        except (OSError, ValueError):  # missing, or not JSON: not a manifest
            return None

    def _discard(self) -> None:
        ours = [p for p in self.folder.iterdir()
                if not (p.name == "manifest.json" or p.name.startswith(("part-", ".part-", ".manifest.json.")))]
        if ours:
            raise InputError(f"{self.folder} exists but is not a sweep's parts folder (it holds "
                             f"{ours[0].name}): move it away or choose another output path")
        shutil.rmtree(self.folder)

    def load(self) -> list[dict[str, np.ndarray]]:
        """Every readable part (unreadable ones are deleted and so recomputed)."""
        shapes = {v.name: _shape(self.spec, v) for v in _variables(self.spec)}
        parts, seen = [], set()
        for p in sorted(self.folder.glob("part-*.npz")):
            try:
                with np.load(p, allow_pickle=False) as z:
                    part = {k: z[k] for k in z.files}
                idx = part["index"]
                if (idx.min() < 0 or idx.max() >= self.spec.n_variants or seen.intersection(idx.tolist())
                        or any(part[k].shape != (len(idx),) for k in ("status", "message", "run"))
                        or any(part[k].shape != (len(idx),) + sh for k, sh in shapes.items())):
                    raise ValueError("indices out of range or repeated, or arrays of the wrong shape")
            except Exception:  # a damaged file (any error reading it): recompute its variants
                p.unlink(missing_ok=True)
                continue
            seen.update(idx.tolist())
            parts.append(part)
        for tmp in self.folder.glob(".part-*"):  # temporaries of a killed run
            tmp.unlink(missing_ok=True)
        return parts

    def save(self, part: dict[str, np.ndarray]) -> None:
        from ..io.files import atomic_write

        idx = part["index"]
        path = self.folder / f"part-{int(idx[0]):09d}-{len(idx):06d}.npz"
        with atomic_write(path, "wb") as fh:
            np.savez(fh, **part)

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


# --- running ------------------------------------------------------------------------------------
@contextlib.contextmanager
def _dask_client(scheduler: str | None, workers: int | None):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - a dependency
        raise InputError("parallel sweeps need dask[distributed]: pip install 'dask[distributed]', "
                         "or run with serial=True (--serial)") from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, ValueError, TypeError) as exc:
            raise InputError(f"scheduler = {scheduler!r}: cannot connect ({exc})") from None
        with client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    # The nannies set OMP_NUM_THREADS=1, PYTHONHASHSEED, ... in *this* process's environment for
    # their children; put it back afterwards, so later subprocesses of the caller do not inherit them.
    environ = dict(os.environ)
    try:
        # no dashboard; the scheduler's HTTP server (health checks) on a free local port, not 8787
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                          scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            yield client
    finally:
        for key in set(os.environ) - set(environ):
            del os.environ[key]
        os.environ.update(environ)


def _chunks(missing: np.ndarray, size: int) -> list[np.ndarray]:
    return [missing[i:i + size] for i in range(0, len(missing), size)]


def run_sweep(spec: SweepSpec | str | Path, out: str | Path | None = None, *, scheduler: str | None = None,
              workers: int | None = None, serial: bool = False, progress: bool | None = None,
              chunk: int | None = None, restart: bool = False) -> "xr.Dataset":  # noqa: F821
    """Run a sweep and return its results (and write them to ``out``).

    Parameters
    ----------
    spec : SweepSpec, str or Path
        A parsed spec or the path of a spec file.
    out : str or Path, optional
        NetCDF file to write (engine h5netcdf). Finished chunks are kept in ``OUT.parts/`` until
        the file is complete, so rerunning the same spec and ``out`` after an interruption computes
        only the missing variants. The file is written to a temporary name and renamed when whole.
        None: nothing is written and nothing resumed.
    scheduler : str, optional
        Address of a running Dask scheduler (``"tcp://host:port"``); its workers need airspring.
        None: a :class:`dask.distributed.LocalCluster` of ``workers`` processes (one thread each)
        is started here and closed at the end.
    workers : int, optional
        Processes of the local cluster (default ``os.cpu_count()``).
    serial : bool
        Run in this process, without Dask.
    progress : bool or None
        A progress bar (variants done / total) on stderr; None: only on a terminal.
    chunk : int, optional
        Variants per task (and per part file). Default: about four tasks per worker, at most
        8 variants with a nonlinear analysis and 1000 without.
    restart : bool
        Discard the parts of an earlier run at ``out`` and start afresh. Without it, parts of a
        *different* spec there are an error (parts of the same spec are resumed).

    Returns
    -------
    xarray.Dataset
        See the module docstring; ``status`` (0 ok, 1 failed) and ``message`` per variant,
        ``computed_by_run`` (the id of the run that computed each variant; ``attrs["runs"]``).

    Raises
    ------
    InputError
        Bad arguments, an unreachable scheduler, or parts of another spec at ``out``.
    ConfigError
        A bad spec file.
    """
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    if serial and scheduler is not None:
        raise InputError(f"serial = True and scheduler = {scheduler!r}: choose one")
    if scheduler is not None and workers is not None:
        raise InputError(f"workers = {workers!r} is for the local cluster; an existing cluster "
                         f"(scheduler = {scheduler!r}) has its own workers")
    for name, val in (("workers", workers), ("chunk", chunk)):
        if val is not None and (isinstance(val, bool) or not isinstance(val, int) or val < 1):
            raise InputError(f"{name} = {val!r}: must be a whole number >= 1")
    started = time.perf_counter()
    run_id = uuid.uuid4().hex[:12]
    samples = spec.samples()
    total = len(samples)
    store = _Parts(Path(out), spec, restart) if out is not None else None
    if out is not None:  # temporaries of a run killed while writing OUT
        for tmp in Path(out).parent.glob(f".{Path(out).name}.*.part"):
            tmp.unlink(missing_ok=True)
    parts = store.load() if store is not None else []
    done = np.zeros(total, bool)
    for p in parts:
        done[p["index"]] = True
    missing = np.flatnonzero(~done)
    if chunk is None:
        n_workers = 1 if serial else (workers or os.cpu_count() or 1)
        cap = _CHUNK_CAP_NONLINEAR if spec.nonlinear else _CHUNK_CAP_LINEAR
        chunk = max(1, min(cap, math.ceil(len(missing) / (4 * n_workers)) if len(missing) else 1))

    from tqdm.auto import tqdm

    bar = tqdm(total=total, initial=total - len(missing), desc="sweep", unit="variant", file=sys.stderr,
               disable=(None if progress is None else not progress), leave=False)

    def finished(part):
        part["run"] = np.full(len(part["index"]), run_id)
        if store is not None:
            store.save(part)
        parts.append(part)
        bar.update(len(part["index"]))

    try:
        tasks = _chunks(missing, chunk)
        if serial:
            for idx in tasks:
                finished(_run_chunk(spec, idx, samples[idx]))
        elif tasks:
            from dask.distributed import as_completed

            with _dask_client(scheduler, workers) as client:
                job = client.scatter(spec, broadcast=True, hash=False)
                futures = [client.submit(_run_chunk, job, idx, samples[idx], pure=False) for idx in tasks]
                try:
                    for fut in as_completed(futures):
                        finished(fut.result())
                        fut.release()
                except BaseException:
                    client.cancel(futures)
                    raise
    finally:
        bar.close()

    ds = _assemble(spec, samples, parts)
    runs = []
    for p in parts:
        r = str(p["run"][0])
        if r not in runs:
            runs.append(r)
    ds.attrs["runs"] = ", ".join(runs)
    ds.attrs["run"] = run_id
    ds.attrs["elapsed_s"] = round(time.perf_counter() - started, 3)
    if out is not None:
        _write_netcdf(ds, Path(out))
        store.remove()
    return ds


def _assemble(spec: SweepSpec, samples: np.ndarray, parts: list[dict]) -> "xr.Dataset":  # noqa: F821
    import xarray as xr

    total = len(samples)
    variables = _variables(spec)
    data = {v.name: np.full((total,) + _shape(spec, v), np.nan) for v in variables}
    status = np.ones(total, np.int8)
    message = np.full(total, "not computed", dtype=object)
    run = np.full(total, "", dtype=object)
    for p in parts:
        idx = p["index"]
        for v in variables:
            data[v.name][idx] = p[v.name]
        status[idx] = p["status"]
        message[idx] = p["message"].astype(object)
        run[idx] = p["run"].astype(object)

    if spec.method == "grid":
        vdims = tuple(a.name for a in spec.axes)
        shape = spec.shape
        coords = {a.name: (a.name, np.asarray(a.values), _axis_attrs(a)) for a in spec.axes}
    else:
        vdims = ("variant",)
        shape = (total,)
        coords = {"variant": ("variant", np.arange(total), {"long_name": "index of the sample"})}
        for k, a in enumerate(spec.axes):
            coords[a.name] = ("variant", samples[:, k], _axis_attrs(a))
    coords["pipe"] = ("pipe", np.array(spec.pipes, dtype=object), {"long_name": "pipe"})
    for key in ("transmissibility", "stiffness"):
        opt = getattr(spec, key)
        if opt is not None:
            coords[f"{key}_frequency"] = (f"{key}_frequency", opt.frequencies,
                                          {"units": "Hz", "long_name": f"frequency of the {key} analysis"})
    ds = xr.Dataset(coords={k: xr.Variable(*v) for k, v in coords.items()})
    for v in variables:
        arr = data[v.name].reshape(shape + _shape(spec, v))
        ds[v.name] = xr.Variable(vdims + v.dims, arr, {"units": v.units, "long_name": v.long_name})
    ds["status"] = xr.Variable(vdims, status.reshape(shape),
                               {"long_name": "status of the variant", "flag_values": np.array([0, 1], np.int8),
                                "flag_meanings": "ok failed"})
    ds["message"] = xr.Variable(vdims, message.reshape(shape),
                                {"long_name": "why the variant failed, or validity notes"})
    ds["computed_by_run"] = xr.Variable(vdims, run.reshape(shape),
                                        {"long_name": "id of the run_sweep call that computed the variant"})
    if spec.method != "grid":
        ds.attrs["seed"] = spec.seed
    ds.attrs.update({
        "title": spec.title or f"airspring sweep of {spec.base_source}",
        "spec": spec.text, "spec_hash": spec.hash, "spec_source": spec.source, "base": spec.base_source,
        "sampling": spec.method, "n_variants": total, "n_failed": int(status.sum()),
        "airspring_version": __version__, "created": _now(),
    })
    return ds


def _axis_attrs(a: VaryAxis) -> dict:
    return {"units": a.units, "long_name": a.name, "spacing": a.spacing}


def _write_netcdf(ds, out: Path) -> None:
    """Write ``ds`` to a temporary file beside ``out`` and rename it over ``out`` when whole."""
    from ..io.files import atomic_path

    with atomic_path(out) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")


# --- design charts ------------------------------------------------------------------------------
def design_chart(ds, var: str, x: str, y: str, *, pipe: str | None = None, path=None, **select):
    """A map of a scalar result over two swept parameters.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`run_sweep` (or the NetCDF it wrote, opened with xarray).
    var : str
        A result variable (``"f_n"``, ``"transmissibility_peak"``, ...).
    x, y : str
        Two swept parameters (``"reservoir.volume"``).
    pipe : str, optional
        The pipe to show; needed if the sweep has several.
    path : str or Path, optional
        Save the figure there (PNG, atomically).
    **select
        Values of the other dimensions (e.g. ``transmissibility_frequency=2.0`` [Hz], or a third
        swept parameter of a grid [SI]); numeric coordinates pick the nearest value.

    Returns
    -------
    (Figure, Axes)
        A grid is drawn with ``pcolormesh`` (cells centred on the values, failed variants blank), scattered
        samples with ``tricontourf`` plus the sample points (failed ones as red crosses).
    """
    from matplotlib.figure import Figure

    from .. import plotting

    if var not in ds.data_vars:
        numeric = [k for k, v in ds.data_vars.items() if v.dtype.kind == "f"]
        raise InputError(f"var = {var!r}: no such result; results: {', '.join(numeric)}")
    params = [k for k, c in ds.coords.items() if "spacing" in c.attrs]
    for key, name in (("x", x), ("y", y)):
        if name not in params:
            raise InputError(f"{key} = {name!r}: not a swept parameter; swept: {', '.join(params)}")
    if x == y:
        raise InputError(f"x = y = {x!r}: choose two different parameters")
    da = ds[var]
    if pipe is not None:
        select["pipe"] = pipe
    elif "pipe" in da.dims and da.sizes["pipe"] == 1:
        select["pipe"] = str(da["pipe"].values[0])
    chosen = {}
    for dim, value in select.items():
        if dim not in da.dims:
            raise InputError(f"{dim} = {value!r}: {var} has no dimension {dim!r}; its dimensions: {', '.join(da.dims)}")
        coord = da[dim]
        if coord.dtype.kind in "fiu":
            da = da.sel({dim: value}, method="nearest")
        else:
            if value not in coord.values.tolist():
                raise InputError(f"{dim} = {value!r}: no such value; one of {', '.join(map(str, coord.values))}")
            da = da.sel({dim: value})
        chosen[dim] = da[dim].values.item()
    grid = "variant" not in da.dims
    keep = {x, y} if grid else {"variant"}
    extra = [d for d in da.dims if d not in keep]
    if extra:
        hints = ", ".join(f"{d}={ds[d].values[:1].tolist()[0]!r}" if d in ds.coords else d for d in extra)
        raise InputError(f"{var} has dimensions {', '.join(extra)} beyond x and y: select them "
                         f"(e.g. {hints}{' or --pipe NAME' if 'pipe' in extra else ''})")
    units = da.attrs.get("units", "")
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    xs, ys = ds[x], ds[y]
    if grid:
        z = da.transpose(y, x).values
        ox, oy = np.argsort(xs.values), np.argsort(ys.values)
        xg, yg, zg = xs.values[ox], ys.values[oy], z[np.ix_(oy, ox)]
        mesh = ax.pcolormesh(xg, yg, zg, shading="nearest")
        if min(zg.shape) >= 2 and np.isfinite(zg).all() and np.ptp(zg) > 0:
            lines = ax.contour(xg, yg, zg, levels=7, colors="k", linewidths=0.6, alpha=0.7)
            ax.clabel(lines, fontsize=7, fmt="%.3g")
    else:
        xv, yv, zv = xs.values, ys.values, da.values
        ok = np.isfinite(zv)
        if ok.sum() < 3:
            raise InputError(f"{var}: {int(ok.sum())} finite values; a map needs at least 3")
        from matplotlib.tri import Triangulation

        def plotted(c):  # the coordinate as it is drawn (log axes in log), scaled to [0, 1]
            v = c.values[ok]
            v = np.log(v) if c.attrs.get("spacing") == "log" else v
            return (v - v.min()) / (np.ptp(v) or 1.0)

        # Delaunay triangles of the points as seen on the axes
        tri = Triangulation(xv[ok], yv[ok], Triangulation(plotted(xs), plotted(ys)).triangles)
        mesh = ax.tricontourf(tri, zv[ok], levels=14)
        ax.scatter(xv[ok], yv[ok], s=8, c="k", lw=0, label="samples")
        if (~ok).any():
            ax.scatter(xv[~ok], yv[~ok], s=18, c="C3", marker="x", label="failed")
            ax.legend(fontsize=8, loc="best")
    for coord, set_scale, set_label in ((xs, ax.set_xscale, ax.set_xlabel), (ys, ax.set_yscale, ax.set_ylabel)):
        if coord.attrs.get("spacing") == "log":
            set_scale("log")
        set_label(f"{coord.name} [{coord.attrs.get('units', '-')}]")
    cbar = fig.colorbar(mesh, ax=ax)
    cbar.set_label(f"{var} [{units or '-'}]")
    where = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in chosen.items())
    ax.set_title(da.attrs.get("long_name", var) + (f"\n{where}" if where else ""), fontsize=9)
    if path is not None:
        plotting.save(fig, path)
    return fig, ax
