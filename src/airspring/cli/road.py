"""The ``road`` command: a quarter car over an ISO 8608 road
(:func:`airspring.analysis.quarter_car.road_run`), every passive pipe."""

from __future__ import annotations

from .args import quantity, road_class_arg, whole_number
from .output import emit
from .validity import HeldValidity

__all__ = ["add_cli", "cmd_road"]


def cmd_road(args) -> int:
    """``airspring road QUARTERCAR [--road-class C] [--speed 20m/s] [--duration 10s] [--json]``."""
    from ..analysis.quarter_car import road_run
    from ..config.reader import load_config

    s = load_config(args.config)
    with HeldValidity() as held:  # the table and the JSON carry the validity notes
        res = road_run(s, args.road_class, args.speed, args.duration, seed=args.seed)
        held.shown = True
    emit(args, res)
    return 0


def add_cli(subparsers) -> None:
    """Register the ``road`` command on the CLI's subparsers object."""
    p = subparsers.add_parser("road", help="a quarter car ([wheel]) over an ISO 8608 road: Wk comfort, RMS travel, "
                                           "RMS dynamic tyre load over static, tyre lift; every pipe")
    p.add_argument("config", metavar="CONFIG", help="a TOML config with [wheel]")
    p.add_argument("--road-class", type=road_class_arg, default="C", metavar="A-H",
                   help="ISO 8608 class of the generated road (default C)")
    p.add_argument("--speed", type=quantity("velocity"), default=20.0, help="vehicle speed with units (default 20m/s)")
    p.add_argument("--duration", type=quantity("time"), default=10.0, help="simulated time with units (default 10s)")
    p.add_argument("--seed", type=whole_number(0), default=0, help="seed of the generated road (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--csv", metavar="OUT", help="write the measures, one row per pipe")
    p.add_argument("--plot", metavar="OUT.png", help="write body acceleration, travel and tyre load against time")
    p.set_defaults(func=cmd_road)
