"""Small validators shared by the components: they raise :class:`InputError` naming the value."""

from __future__ import annotations

import math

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
