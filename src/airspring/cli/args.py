"""argparse types of the command line: quantities with units parsed to SI at the edge, whole numbers.

Every type reads its text with the quantity grammar of :func:`airspring.units.to_si` (nothing is
evaluated) and checks the value against :data:`airspring.checks.LIMITS`; argparse names the option
in the error (``argument --points: '99999999999999999999': must be a whole number in [1, 1000000]``)
and exits with status 2.
"""

from __future__ import annotations

import argparse

from .. import checks
from ..errors import InputError
from ..units import to_si

__all__ = ["road_class_arg", "suspension_from", "quantity", "frequency_list", "mass_list", "whole_number", "positive_int", "LENGTH", "TIME",
           "FREQ", "RESTRICTION",
           "HEIGHT", "AMPLITUDE", "DURATION", "POINTS", "VELOCITY"]


def quantity(kind: str, *, bare_ok: bool = False, limit: str | None = None):
    """argparse type: a quantity of ``kind`` [SI] inside ``checks.LIMITS[limit]`` (default: the
    limit named like ``kind``, if any); ``bare_ok``: a bare number is taken as SI."""
    limit = limit if limit is not None else (kind if kind in checks.LIMITS else None)

    def parse(text: str) -> float:
        try:
            value = to_si(text.strip(), kind, name=None, bare=bare_ok)
            if limit is not None:
                checks.within(None, value, limit)
            return value
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = kind
    return parse


def _quantity_list(text: str, kind: str, what: str, empty: str) -> list[float]:
    """Comma-separated quantities of ``kind`` (bare numbers in SI), at most LIMITS["points"] of
    them, each within its limits; ``empty``: the message for none."""
    parse = quantity(kind, bare_ok=True)
    parts = [p for p in text.split(",") if p.strip()]
    if len(parts) > checks.LIMITS["points"].hi:
        raise argparse.ArgumentTypeError(f"more than {checks.LIMITS['points'].hi:g} {what}")
    out = [parse(p) for p in parts]
    if not out:
        raise argparse.ArgumentTypeError(empty)
    return out


def frequency_list(text: str) -> list[float]:
    """argparse type: comma-separated frequencies (bare numbers in Hz), each within the limits."""
    return _quantity_list(text, "frequency", "frequencies",
                          f"--frequencies {text!r}: give comma-separated values in Hz")


def mass_list(text: str) -> list[float]:
    """argparse type: comma-separated sprung masses with units (bare numbers in kg), each within
    the limits of a mass: ``80kg,200kg``."""
    return _quantity_list(text, "mass", "masses", f"{text!r}: give one mass, two (a range) or more, comma-separated, "
                          "e.g. 80kg,200kg")


def suspension_from(args):
    """The suspension a command's arguments name: ``args.config`` (a file or preset), with one
    pipe (``--pipe NAME``) or one pipe of a given restriction (``--restriction``) if asked."""
    from ..config.reader import load_config

    s = load_config(args.config)
    if getattr(args, "restriction", None) is not None:
        s = s.with_restriction(args.restriction)
    elif getattr(args, "pipe", None) is not None:
        if not args.pipe.strip():
            raise InputError(f"--pipe {args.pipe!r}: give a pipe's name; pipes: "
                             f"{', '.join(p.name for p in s.pipes) or '(none: closed spring)'}")
        s = s.with_pipe(args.pipe)
    return s


def whole_number(minimum: int, limit: str = "whole"):
    """argparse type: a whole number >= ``minimum`` within ``checks.LIMITS[limit]`` (default: any
    that fits in 64 bits)."""

    def parse(text: str) -> int:
        try:
            return checks.whole(None, text, limit, minimum=minimum)
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = f"whole number >= {minimum}"
    return parse


#: --points, --workers and --chunk of sweeps: 1 to 1e6.
positive_int = whole_number(1, "points")


LENGTH = quantity("length")
HEIGHT = quantity("length", limit="height")
AMPLITUDE = quantity("length", limit="amplitude")
TIME = quantity("time")
DURATION = quantity("time", limit="duration")
FREQ = quantity("frequency", bare_ok=True)
RESTRICTION = quantity("restriction", bare_ok=True)
POINTS = whole_number(1, "points")
VELOCITY = quantity("velocity", limit="speed")


def road_class_arg(text: str) -> str:
    """An ISO 8608 road class letter, ``A`` to ``H`` (case-insensitive)."""
    from ..signals.road import ROAD_CLASSES

    letter = text.strip().upper()
    if letter not in ROAD_CLASSES:
        raise argparse.ArgumentTypeError(f"{text!r}: must be one of {', '.join(ROAD_CLASSES)} (ISO 8608)")
    return letter
