"""The sweep spec: a TOML file read into a validated :class:`SweepSpec`.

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

Everything inside is SI; units are read only from the spec (:func:`airspring.units.to_si`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError, InputError
from ..config.spec import check_keys as _check_keys
from ..config.spec import choice as _choice
from ..config.spec import count as _count
from ..config.spec import quantity as _quantity
from ..config.spec import load_spec_file, read_spec
from ..model.suspension import Suspension
from ..units import UNITS

__all__ = ["SweepSpec", "VaryAxis", "FrequencyOptions", "StepOptions", "load_spec", "parse_spec",
           "METHODS", "SPACINGS", "PARTS_FORMAT"]

#: Sampling methods of ``[sampling] method``.
METHODS = ("grid", "random", "lhs")
#: Spacings of a ``range`` in ``[vary]``.
SPACINGS = ("linear", "log")
#: Version of the layout of ``OUT.parts/`` (part files and manifest); part of the spec hash, so
#: parts of another layout are never resumed.
PARTS_FORMAT = 1
_MODELS = ("nonlinear", "linear")
_TOP_KEYS = ("base", "title", "description", "pipes", "vary", "sampling", "analyses")
_VARY_KEYS = ("values", "range", "points", "spacing")
_SAMPLING_KEYS = ("method", "n", "seed")
_ANALYSES = ("linear", "transmissibility", "stiffness", "step")
_FREQ_KEYS = ("model", "fmin", "fmax", "points", "amplitude")
_STEP_KEYS = ("size", "duration", "model")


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
        kind = base.parameters()[name].unit  # the one parameter space: the laws' keys too (pipe.minor_loss)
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


def _analysis_table(value, key: str, example: str) -> dict | None:
    """``analyses.KEY``: false -> None (not run), true -> {} (the defaults), or its table."""
    if value is False:
        return None
    if value is True:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"analyses.{key} = {value!r}: must be true, false or a table {example}")
    return value


def _frequency_options(value, key: str, band: tuple[str, str], amplitude: str) -> FrequencyOptions | None:
    value = _analysis_table(value, key, f"{{ model = \"nonlinear\", fmin = \"{band[0]}\", fmax = \"{band[1]}\", "
                                        f"points = 30, amplitude = \"{amplitude}\" }}")
    if value is None:
        return None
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
    value = _analysis_table(value, "step", "{ size = \"10 mm\", duration = \"6 s\", model = \"nonlinear\" }")
    if value is None:
        return None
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
        The TOML of the sweep spec: ``base``, ``pipes``, ``[vary]``, ``[sampling]``, ``[analyses]`` (see the
        module docstring).
    source : str
        Name for messages (the file name).
    base_dir : str or Path, optional
        Folder against which a relative ``base`` path is resolved (:func:`load_spec`: the spec's).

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

    digest = hashlib.sha256(json.dumps({"format": PARTS_FORMAT, "spec": data, "base": base_text},
                                       sort_keys=True, default=str).encode()).hexdigest()
    return SweepSpec(base=base, base_source=data["base"], axes=axes, method=method, n=n, seed=seed,
                     linear=linear, transmissibility=trans, stiffness=stiff, step=step, text=text,
                     hash=digest, source=source, title=title)


def load_spec(path: str | Path) -> SweepSpec:
    """Read a sweep spec file (TOML); a relative ``base`` path is taken from the spec's folder."""
    return load_spec_file(path, "sweep spec", parse_spec)
