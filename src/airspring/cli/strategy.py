"""The ``strategy`` command: :func:`airspring.analysis.strategy.evaluate_strategy` on the command line."""

from __future__ import annotations

import sys

from ..control.names import CONTROLLERS, KINDS
from ..errors import InputError
from ..parallel import available_cores
from .args import quantity, road_class_arg, whole_number
from .output import emit
from .validity import HeldValidity

__all__ = ["add_cli", "cmd_strategy"]


def cmd_strategy(args) -> int:
    """``airspring strategy CONFIG [--excitation ...] ...``: evaluate and print a table or JSON."""
    from ..analysis.strategy import evaluate_strategy
    from ..config.reader import load_config

    if args.road_csv is not None and args.road_class is not None:
        raise InputError("--road-class and --road-csv: give one of them (a generated or a measured road)")
    if args.excitation != "road" and (args.road_csv is not None or args.road_class is not None):
        raise InputError(f"--road-class/--road-csv need --excitation road, not {args.excitation!r}")
    band = (0.5 if args.fmin is None else args.fmin, 7.0 if args.fmax is None else args.fmax)
    s = load_config(args.config)
    with HeldValidity() as held:  # the report and the JSON carry the validity notes
        res = evaluate_strategy(s, args.excitation, controller=args.controller,
                                road_class=args.road_class or "C", speed=args.speed, duration=args.duration,
                                amplitude=args.amplitude, seed=args.seed, road_csv=args.road_csv, band=band,
                                show_progress=None, workers=args.workers, valves=args.valves)
        held.shown = True
    if not res.run("switching").success:
        args.plot = None  # nothing to draw without the switching run
    emit(args, res)
    failed = [r.name for r in res.runs if not r.success]
    if failed:
        print(f"airspring: simulation failed in run(s) {', '.join(failed)} (see the notes)", file=sys.stderr)
        return 1
    return 0


def add_cli(subparsers) -> None:
    """Register the ``strategy`` command on the CLI's subparsers object."""
    length, time_, freq, velocity = (quantity("length"), quantity("time"), quantity("frequency", bare_ok=True),
                                     quantity("velocity"))
    p = subparsers.add_parser("strategy", help="evaluate the switching strategy (section 5) against its oracle "
                                               "and every passive pipe (a network: every fixed valve state)")
    p.add_argument("config", metavar="CONFIG", help="a TOML config file or a preset name with two or more pipes, "
                                                    "or a network whose valves switch its states")
    p.add_argument("--valves", metavar="NAME[,NAME...]", default=None,
                   help="a network's connections whose valves switch (every open/closed combination is a state; "
                        "default: every connection)")
    p.add_argument("--excitation", choices=KINDS, default="stepped", help="excitation (default stepped)")
    p.add_argument("--controller", choices=CONTROLLERS, default=None,
                   help="controller of the switching run (default: known for sines, psd for roads)")
    p.add_argument("--road-class", type=road_class_arg, default=None, metavar="A-H",
                   help="ISO 8608 class of a generated road (default C)")
    p.add_argument("--road-csv", metavar="FILE", default=None,
                   help="a measured road profile: columns distance [m], height [mm]")
    p.add_argument("--speed", type=velocity, default=20.0, help="vehicle speed with units (default 20m/s)")
    p.add_argument("--duration", type=time_, default=None,
                   help="simulated time with units (default: 16 dwells of 4 s for stepped, 60 s otherwise)")
    p.add_argument("--amplitude", type=length, default=1.5e-3,
                   help="base amplitude of the sine excitations (default 1.5mm)")
    p.add_argument("--fmin", type=freq, default=None, help="band low end [Hz] (default 0.5 Hz)")
    p.add_argument("--fmax", type=freq, default=None, help="band high end [Hz] (default 7 Hz)")
    p.add_argument("--seed", type=whole_number(0), default=0, help="seed of the generated road (default 0)")
    p.add_argument("--workers", type=whole_number(1), default=None,
                   help=f"parallel processes (default: the cores available, {available_cores()} here)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="OUT.png", help="write time histories and transmissibilities")
    p.add_argument("--csv", metavar="OUT", help="write the metrics table as CSV")
    p.set_defaults(func=cmd_strategy)
