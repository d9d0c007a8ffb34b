"""Quantities with units at the edge, SI floats inside.

This is the only module that imports :mod:`pint`. Config files and the command line give
dimensional values as strings (``"130 mm"``, ``"3 bar"``, ``"2 L"``, ``"20 degC"``); :func:`to_si`
turns them into plain floats in SI base units and checks their dimension.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING

from .errors import InputError

if TYPE_CHECKING:
    import pint

__all__ = ["to_si", "format_si", "format_litres", "example_unit", "unit_of", "UNITS"]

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
    "stiffness": "N/m",
    "force": "N",
    "area_slope": "m^2/m",
    "volume_slope": "m^3/m",
    "dimensionless": "",
}


def unit_of(kind: str) -> str:
    """The SI unit of a kind of quantity (:data:`UNITS`); any other string is taken as a unit
    expression itself (``"kg/(s*Pa)"``: a law's parameter), so a law may declare its own units."""
    return UNITS.get(kind, kind)


@lru_cache(maxsize=1)
def _registry() -> pint.UnitRegistry:
    """The unit registry, built on the first string with units (pint is imported here, not before)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


@lru_cache(maxsize=4096)
def _parse(text: str, unit: str) -> float:
    ureg = _registry()
    try:
        q = ureg.Quantity(text)
    except Exception as exc:  # pint raises several types for garbage
        raise InputError(f"cannot read {text!r} as a quantity ({exc})") from None
    target = ureg.Quantity(1.0, unit) if unit else ureg.Quantity(1.0)
    if not q.is_compatible_with(target):
        raise InputError(f"{text!r} is not a quantity in {unit or 'no unit'}")
    if unit == "Hz" and "radian" in str(q.to_root_units().units):
        # pint counts radians as dimensionless: "60 rpm" or "1 rad/s" would be off by 2 pi.
        # A rotation rate in Hz is revolutions per second.
        return float(q.to("turn/s").magnitude)
    value = float(q.to(unit).magnitude) if unit else float(q.to("").magnitude)
    return value


def to_si(value: object, kind: str, name: str | None = "value") -> float:
    """Convert a quantity to a float in SI units.

    Parameters
    ----------
    value : str or float
        A string with units (``"130 mm"``, ``"5mm"``, ``"3 bar"``). A bare number is accepted only
        for dimensionless quantities.
    kind : str
        One of :data:`UNITS` (``"length"``, ``"pressure"``, ...).
    name : str or None
        The name used in error messages (a config key such as ``"spring.height"``); None to start
        the message with the value itself.

    Returns
    -------
    float
        The value in the SI unit of ``kind``.

    Raises
    ------
    InputError
        If the value has no units where units are needed, the wrong dimension, or cannot be read.
    """
    unit = unit_of(kind)
    what = kind.replace("_", " ") if kind in UNITS else "quantity"
    head = f"{value!r}" if name is None else f"{name} = {value!r}"
    example = f"1 {example_unit(kind)}"
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise InputError(f"{head}: must be " + (f"a string with units, such as \"{example}\"" if unit else "a number"))
    if isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            number = None
    else:
        number = float(value)
    if number is not None:
        if unit:
            raise InputError(f"{head}: give units, such as \"{number:g} {example_unit(kind)}\" "
                             f"(a {what} in {unit})")
        if not math.isfinite(number):
            raise InputError(f"{head}: must be finite")
        return number
    try:
        result = _parse(value.strip(), unit)
    except InputError as exc:
        reason = exc.args[0]
        if reason.startswith("cannot read"):
            raise InputError(f"{head}: cannot read it as a quantity; expected a {what} such as \"{example}\"") from None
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
