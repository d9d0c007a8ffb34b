"""The ``level`` command: a step of the sprung mass and the levelling valve re-levelling
(:func:`airspring.analysis.load_step.level`) on the command line."""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError
from ..units import to_si
from .args import DURATION, RESTRICTION, suspension_from
from .output import emit

__all__ = ["add_cli", "cmd_level", "signed_mass"]


def signed_mass(text: str) -> float:
    """argparse type: a change of mass with units and its sign, ``"+300 kg"``, ``"-50 kg"`` [kg]."""
    try:
        value = to_si(text.strip(), "mass", name=None)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if value == 0.0:
        raise argparse.ArgumentTypeError(f"{text!r}: a load change must be non-zero (+ adds, - takes away)")
    return value


def cmd_level(args) -> int:
    """``airspring level CONFIG --load "+300 kg" [--duration 60s] [--json] [--plot FILE] [--csv FILE]``."""
    from ..analysis.load_step import level

    s = suspension_from(args)
    res = level(s, args.load, args.duration, warn=False)  # its notes are printed here, once
    for note in res.notes:
        print(f"airspring: warning: {note}", file=sys.stderr)
    emit(args, res)
    return 0


def add_cli(subparsers) -> None:
    """Register the ``level`` command on the CLI's subparsers object."""
    p = subparsers.add_parser("level", help="a load change (step of the sprung mass) and the levelling valve "
                                            "re-levelling: time, overshoot, air used")
    p.add_argument("config", metavar="CONFIG", help="a TOML config file or a preset name with a [levelling] table")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--pipe", metavar="NAME", help="run only this pipe (default: every pipe)")
    g.add_argument("--restriction", type=RESTRICTION, metavar="VALUE",
                   help="use one pipe of this C_r instead, e.g. '1.4e-7 m^3/(Pa*s)' (bare number: SI)")
    p.add_argument("--load", type=signed_mass, required=True, metavar="MASS",
                   help="the step of the sprung mass at t = 0 with its sign and units, e.g. '+300 kg' or '-50 kg'")
    p.add_argument("--duration", type=DURATION, default=60.0,
                   help="simulated time with units (default 60s; a warning if not re-levelled by then)")
    p.add_argument("--json", action="store_true",
                   help="print JSON, per pipe under its name in 'pipes': relevel_time_s, overshoot_m, final_height_error_m, "
                        "air_in_kg, air_out_kg, air_balance_error, final_pressure_pa, ...")
    p.add_argument("--plot", metavar="OUT.png", help="write height, pressures and valve openings against time")
    p.add_argument("--csv", metavar="OUT", help="write the time histories of every pipe")
    p.set_defaults(func=cmd_level)
