"""Quantities with units at the edge, SI floats inside.

This is the only module that imports :mod:`pint`. Config files and the command line give
dimensional values as strings (``"130 mm"``, ``"3 bar"``, ``"2 L"``, ``"20 degC"``); :func:`to_si`
turns them into plain floats in SI base units and checks their dimension.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import TYPE_CHECKING

from .errors import InputError

if TYPE_CHECKING:
    import pint

__all__ = ["to_si", "parse_unit", "MAX_LENGTH", "format_si", "format_litres", "example_unit", "unit_of", "UNITS"]

#: The SI unit expected for each kind of quantity used by airspring.
UNITS: dict[str, str] = {
    "length": "m",
    "area": "m^2",
    "volume": "m^3",
    "pressure": "Pa",
    "temperature": "K",
    "mass": "kg",
    "time": "s",
    "frequency": "Hz",
    "acceleration": "m/s^2",
    "velocity": "m/s",
    "viscosity": "Pa*s",
    "gas_constant": "J/(kg*K)",
    "restriction": "m^3/(Pa*s)",
    "sonic_conductance": "m^3/(s*Pa)",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "force": "N",
    "area_slope": "m^2/m",
    "volume_slope": "m^3/m",
    "dimensionless": "",
}


def unit_of(kind: str) -> str:
    """The SI unit of a kind of quantity (:data:`UNITS`); any other string is taken as a unit
    expression itself (``"kg/(s*Pa)"``: a law's parameter), so a law may declare its own units."""
    return UNITS.get(kind, kind)


#: Environment variable naming the folder of pint's cache of its parsed unit definitions; ``off``: no
#: cache. Default: ``airspring/pint-VERSION`` in the user's cache folder (one per pint version, whose
#: pickled objects another version may not read).
UNIT_CACHE_ENV = "AIRSPRING_UNIT_CACHE"


@lru_cache(maxsize=1)
def _registry() -> pint.UnitRegistry:
    """The unit registry, built on the first string with units (pint is imported here, not before).

    Parsing pint's unit definitions costs about 0.2 s, half of a command's start-up; pint's disk
    cache of the parsed definitions (keyed by their content hash) makes it about 0.01 s. Any
    failure of the cache (a folder that cannot be written, a file another process is writing)
    builds the registry without it: the same registry, only slower.
    """
    import os

    import pint

    folder = os.environ.get(UNIT_CACHE_ENV)
    if folder is None or folder.strip().lower() not in ("", "off", "0", "none"):
        try:
            if folder is None:
                import platformdirs  # pint's own dependency

                folder = platformdirs.user_cache_path("airspring", appauthor=False) / f"pint-{pint.__version__}"
            return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=folder)
        except Exception:  # noqa: BLE001  (any cache trouble: build as without one)
            pass
    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


# -- the quantity grammar ------------------------------------------------------------------------
#: Longest quantity string read [characters]; anything longer is refused before it is parsed.
MAX_LENGTH = 80
#: Largest magnitude of a power in a unit expression (``m^3``, ``s**-1``).
MAX_POWER = 4
#: Deepest nesting of parentheses in a unit expression.
MAX_DEPTH = 3

_NUMBER = re.compile(r"[+-]?(?:(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|(?i:nan|inf(?:inity)?)(?!\w))")
_TOKEN = re.compile(r"\s*(?:(?P<name>[^\W\d]\w*|%)|(?P<op>\*\*|[*/^()])|(?P<int>[+-]?\d+))")


class _Refused(ValueError):
    """A string outside the grammar; its message says why (it becomes an InputError)."""


def _tokens(text: str) -> list[tuple[str, str]]:
    out, pos = [], 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            rest = text[pos:].strip()
            if not rest:
                break
            raise _Refused(f"unexpected {rest[0]!r} in the unit")
        kind = m.lastgroup
        out.append((kind, m.group(kind)))
        pos = m.end()
    return out


def parse_unit(text: str) -> tuple[tuple[str, int], ...]:
    """Read a unit expression of the strict grammar into ``((name, power), ...)``.

    The grammar: unit names (letters, digits after the first letter, ``_``; or ``%``) joined by
    ``*``, ``/`` or spaces (a product), each optionally raised to an integer power ``^p`` or
    ``**p`` with ``|p| <=`` :data:`MAX_POWER`; parentheses nest at most :data:`MAX_DEPTH` deep.
    Nothing is evaluated: no numbers but powers, no arithmetic. Names are not checked against
    the registry here.

    Raises
    ------
    ValueError
        (an internal ``_Refused``) If the text is outside the grammar.
    """
    toks = _tokens(text)
    if not toks:
        raise _Refused("no unit")
    pos = 0
    powers: dict[str, int] = {}

    def peek():
        return toks[pos] if pos < len(toks) else (None, None)

    def power() -> int:
        nonlocal pos
        kind, tok = peek()
        if tok in ("^", "**"):
            pos += 1
            kind, tok = peek()
            if kind != "int":
                raise _Refused(f"a power must be a whole number from -{MAX_POWER} to {MAX_POWER}")
            p = int(tok)
            if abs(p) > MAX_POWER:
                raise _Refused(f"power {tok}: must be from -{MAX_POWER} to {MAX_POWER}")
            pos += 1
            return p
        return 1

    def atom(depth: int) -> dict[str, int]:
        nonlocal pos
        kind, tok = peek()
        if kind == "name":
            pos += 1
            return {tok: 1}
        if tok == "(":
            if depth >= MAX_DEPTH:
                raise _Refused(f"parentheses nest deeper than {MAX_DEPTH}")
            pos += 1
            inner = expr(depth + 1)
            if peek()[1] != ")":
                raise _Refused("unbalanced parentheses")
            pos += 1
            return inner
        if tok is None:
            raise _Refused("the unit ends early")
        raise _Refused(f"unexpected {tok!r} in the unit")

    def term(depth: int) -> dict[str, int]:
        base = atom(depth)
        p = power()
        if peek()[1] in ("^", "**"):
            raise _Refused("only one power per unit")
        return {k: v * p for k, v in base.items()}

    def combine(into: dict[str, int], part: dict[str, int], sign: int) -> None:
        for k, v in part.items():
            into[k] = into.get(k, 0) + sign * v

    def expr(depth: int) -> dict[str, int]:
        nonlocal pos
        out: dict[str, int] = {}
        combine(out, term(depth), 1)
        while True:
            kind, tok = peek()
            if tok in ("*", "/"):
                pos += 1
                combine(out, term(depth), 1 if tok == "*" else -1)
            elif kind == "name" or tok == "(":
                combine(out, term(depth), 1)  # "N m": a product
            else:
                return out

    powers = expr(0)
    if pos != len(toks):
        kind, tok = toks[pos]
        raise _Refused(f"unexpected {tok!r} in the unit")
    return tuple((k, v) for k, v in powers.items() if v != 0) or (("dimensionless", 1),)


def _split(text: str) -> tuple[float, str]:
    """A quantity string -> (its number as a float, its unit text); :class:`_Refused` if it is
    outside the grammar. The number is read by ``float`` alone (never evaluated)."""
    if len(text) > MAX_LENGTH:
        raise _Refused(f"longer than {MAX_LENGTH} characters")
    m = _NUMBER.match(text)
    if m is None:
        raise _Refused("it must start with a number")
    return float(m.group()), text[m.end():].strip()


def _unit(ureg, unit_text: str):
    """The pint unit of a unit expression of the grammar; :class:`_Refused` for unknown names."""
    unit = None
    for name, p in parse_unit(unit_text):
        name = "percent" if name == "%" else name
        try:
            u = ureg.Unit(name)
        except Exception:  # pint's UndefinedUnitError and relatives
            raise _Refused(f"{name!r} is not a unit") from None
        u = u if p == 1 else u**p
        unit = u if unit is None else unit * u
    return unit


@lru_cache(maxsize=4096)
def _parse(text: str, unit: str) -> float:
    ureg = _registry()
    try:
        number, unit_text = _split(text)
        if not math.isfinite(number):
            return number
        q = ureg.Quantity(number, _unit(ureg, unit_text)) if unit_text else ureg.Quantity(number)
    except _Refused as exc:
        raise InputError(f"cannot read: {exc}") from None
    except Exception as exc:  # pint refusing a combination (an offset unit in a product, ...)
        raise InputError(f"cannot read: {exc}") from None
    target = ureg.Quantity(1.0, _unit(ureg, unit)) if unit else ureg.Quantity(1.0)
    try:
        if not q.is_compatible_with(target):
            raise InputError(f"{text!r} is not a quantity in {unit or 'no unit'}")
        if unit == "Hz" and "radian" in str(q.to_root_units().units):
            # pint counts radians as dimensionless: "60 rpm" or "1 rad/s" would be off by 2 pi.
            # A rotation rate in Hz is revolutions per second.
            return float(q.to("turn/s").magnitude)
        return float(q.to(target.units).magnitude) if unit else float(q.to("").magnitude)
    except OverflowError:
        return math.inf
    except InputError:
        raise
    except Exception as exc:  # pint: an offset unit that cannot be converted this way
        raise InputError(f"{text!r} is not a quantity in {unit or 'no unit'} ({exc})") from None


def _short(value: object) -> str:
    """``repr`` of a value for a message, cut to 40 characters."""
    text = repr(value)
    return text if len(text) <= 40 else text[:36] + "...'"


def to_si(value: object, kind: str, name: str | None = "value", *, bare: bool = False) -> float:
    """Convert a quantity to a float in SI units.

    Strings are read by a strict grammar, never evaluated: an optional sign, a number (decimals,
    optional exponent), then optionally a unit expression (:func:`parse_unit`: unit names, ``*``,
    ``/``, spaces, ``^`` or ``**`` with integer powers from -4 to 4, parentheses), at most
    :data:`MAX_LENGTH` characters. ``"9**9**9 mm"``, ``"2+3 mm"``, names that are not units and
    longer strings are refused before pint sees them. The range of a value is checked by its
    user (:data:`airspring.checks.LIMITS`), not here.

    Parameters
    ----------
    value : str or float
        A string with units (``"130 mm"``, ``"5mm"``, ``"3 bar"``). A bare number is accepted only
        for dimensionless quantities (or with ``bare``).
    kind : str
        One of :data:`UNITS` (``"length"``, ``"pressure"``, ...), or a unit expression
        (a law's parameter, ``"kg/(s*Pa)"``).
    name : str or None
        The name used in error messages (a config key such as ``"spring.height"``); None to start
        the message with the value itself.
    bare : bool
        Take a bare number (no units) as SI (the command line's frequencies in Hz).

    Returns
    -------
    float
        The value in the SI unit of ``kind``, finite.

    Raises
    ------
    InputError
        If the value has no units where units are needed, the wrong dimension, is not finite, or
        cannot be read.
    """
    unit = unit_of(kind)
    what = kind.replace("_", " ") if kind in UNITS else "quantity"
    head = _short(value) if name is None else f"{name} = {_short(value)}"
    example = f"1 {example_unit(kind)}"
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise InputError(f"{head}: must be " + (f"a string with units, such as \"{example}\"" if unit else "a number"))
    number = None
    if isinstance(value, str):
        text = value.strip()
        if _NUMBER.fullmatch(text) and len(text) <= MAX_LENGTH:
            number = float(text)
    else:
        try:
            number = float(value)
        except OverflowError:  # an integer beyond any float
            raise InputError(f"{head}: must be finite") from None
    if number is not None:
        if not math.isfinite(number):
            raise InputError(f"{head}: must be finite")
        if unit and not bare:
            raise InputError(f"{head}: give units, such as \"{number:g} {example_unit(kind)}\" "
                             f"(a {what} in {unit})")
        return number
    try:
        result = _parse(text, unit)
    except InputError as exc:
        reason = exc.args[0]
        if reason.startswith("cannot read"):
            why = reason[len("cannot read: "):]
            raise InputError(f"{head}: cannot read it as a quantity ({why}); expected a {what} such as "
                             f"\"{example}\"") from None
        raise InputError(f"{head}: wrong units; expected a {what} in units of {unit or 'nothing'}"
                         + (f", such as \"{example}\"" if unit else "")) from None
    if not math.isfinite(result):
        raise InputError(f"{head}: must be finite")
    return result


_EXAMPLES = {
    "length": "mm",
    "area": "cm^2",
    "volume": "L",
    "pressure": "bar",
    "temperature": "degC",
    "time": "s",
    "frequency": "Hz",
    "sonic_conductance": "dm^3/(s*bar)",
}


def example_unit(kind: str) -> str:
    """The unit an example in a message uses for ``kind`` (``"mm"`` for a length; else the SI unit)."""
    return _EXAMPLES.get(kind, unit_of(kind))


def format_si(value: float, kind: str) -> str:
    """Format an SI float with its unit, e.g. ``format_si(0.13, "length") -> '0.13 m'``."""
    unit = unit_of(kind)
    return f"{value:.6g} {unit}".strip()


def format_litres(volume: float) -> str:
    """Format a volume [m^3] in litres to 4 significant digits, e.g. ``format_litres(5e-4) -> '0.5 L'``."""
    return f"{volume * 1e3:.4g} L"
