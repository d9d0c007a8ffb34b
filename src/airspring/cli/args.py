"""argparse types of the command line: quantities with units parsed to SI at the edge, whole numbers."""

from __future__ import annotations

import argparse

from ..errors import InputError
from ..units import to_si

__all__ = ["quantity", "frequency_list", "whole_number", "positive_int", "LENGTH", "TIME", "FREQ", "RESTRICTION"]


def quantity(kind: str, *, bare_ok: bool = False):
    def parse(text: str) -> float:
        try:
            if bare_ok:
                try:
                    return float(text)
                except ValueError:
                    pass
            return to_si(text.strip(), kind, name=None)
        except InputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = kind
    return parse


def frequency_list(text: str) -> list[float]:
    parse = quantity("frequency", bare_ok=True)
    out = [parse(p) for p in text.split(",") if p.strip()]
    if not out:
        raise argparse.ArgumentTypeError(f"--frequencies {text!r}: give comma-separated values in Hz")
    return out


def whole_number(minimum: int):
    """argparse type: a whole number >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: must be a whole number") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"{text!r}: must be >= {minimum}")
        return v

    parse.__name__ = f"whole number >= {minimum}"
    return parse


positive_int = whole_number(1)


LENGTH = quantity("length")
TIME = quantity("time")
FREQ = quantity("frequency", bare_ok=True)
RESTRICTION = quantity("restriction", bare_ok=True)
