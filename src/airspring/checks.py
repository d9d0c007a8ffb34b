"""Small validators shared by the components: they raise :class:`InputError` naming the value."""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError
from .units import format_si


def describe(name: str, value: float, kind: str) -> str:
    """``"spring.volume = -0.001 m^3"``."""
    return f"{name} = {format_si(value, kind)}"


def finite(name: str, value: float, kind: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: must be a number") from None
    if not math.isfinite(value):
        raise InputError(f"{describe(name, value, kind)}: must be finite")
    return value


def positive(name: str, value: float, kind: str) -> float:
    value = finite(name, value, kind)
    if value <= 0.0:
        raise InputError(f"{describe(name, value, kind)}: must be > 0")
    return value


def non_negative(name: str, value: float, kind: str) -> float:
    value = finite(name, value, kind)
    if value < 0.0:
        raise InputError(f"{describe(name, value, kind)}: must be >= 0")
    return value


def in_range(name: str, value: float, kind: str, lo: float, hi: float, *, lo_open=False, hi_open=False) -> float:
    value = finite(name, value, kind)
    bad_lo = value <= lo if lo_open else value < lo
    bad_hi = value >= hi if hi_open else value > hi
    if bad_lo or bad_hi:
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise InputError(
            f"{describe(name, value, kind)}: must be in {lb}{format_si(lo, kind)}, {format_si(hi, kind)}{rb}"
        )
    return value


def sampled(source: str, x: np.ndarray, y: np.ndarray, names: tuple[str, str], symbol: str, unit: str) -> None:
    """Check samples ``y(x)`` of a measured signal: 1-D, equal length, at least 2, finite, ``x``
    strictly increasing. ``names`` of x and y and the ``symbol`` and ``unit`` of x are for the
    message, e.g. ``("time", "displacement"), "t", "s"``."""
    if x.ndim != 1 or x.shape != y.shape or x.size < 2:
        raise InputError(f"{source}: needs at least 2 samples of {names[0]} and {names[1]} of equal length")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise InputError(f"{source}: contains non-finite values")
    steps = np.diff(x)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise InputError(f"{source}: {names[0]} must increase strictly; sample {i + 2} (counting from 1) "
                         f"has {symbol} = {x[i + 1]:.6g} {unit} after {x[i]:.6g} {unit}")
