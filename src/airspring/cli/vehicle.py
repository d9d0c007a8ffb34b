"""The ``vehicle`` command: a half car or full car of today's corners, its modes and its linear road
run (:func:`airspring.analysis.vehicle.vehicle_report`); with ``--march`` the nonlinear vehicle
marched over the road instead (:func:`airspring.analysis.vehicle_march.vehicle_march`)."""

from __future__ import annotations

import argparse

from .args import quantity, road_class_arg, whole_number
from .output import emit, save

__all__ = ["add_cli", "cmd_vehicle"]


def cmd_vehicle(args) -> int:
    """``airspring vehicle CONFIG [--road-class C] [--speed V] [--duration T] [--json] [--csv DIR] [--plot FILE]``."""
    from ..analysis.vehicle import vehicle_report
    from ..config.vehicle_config import load_vehicle

    vehicle, road = load_vehicle(args.config)
    if args.march is not None:
        return _march(args, vehicle, road)
    res = vehicle_report(vehicle, args.road_class or road["road_class"], args.speed or road["speed"],
                         args.duration or road["duration"], coherence=road["coherence"],
                         equivalent=args.equivalent)
    save(args.csv, res.to_folder)  # --csv is a folder: the modes, the PSDs and the measures
    emit(argparse.Namespace(**dict(vars(args), csv=None)), res)
    return 0


def _march(args, vehicle, road) -> int:
    """``--march DURATION``: the nonlinear vehicle over the road; ``--csv DIR`` gets the measures
    (``measures.csv``), the time series (``series.csv``) and the summary (``summary.json``)."""
    from pathlib import Path

    from ..analysis.vehicle_march import vehicle_march
    from ..io.results import write_json

    res = vehicle_march(vehicle, args.road_class or road["road_class"], args.speed or road["speed"], args.march,
                        seed=args.seed, coherence=road["coherence"], levelling=args.levelling, progress=None)

    def folder(path):
        d = Path(path)
        d.mkdir(parents=True, exist_ok=True)
        res.to_csv(d / "measures.csv")
        res.write_series(d / "series.csv")
        write_json(d / "summary.json", res.to_dict())

    save(args.csv, folder)
    emit(argparse.Namespace(**dict(vars(args), csv=None)), res)
    return 0


def add_cli(subparsers) -> None:
    """Register the ``vehicle`` command on the CLI's subparsers object."""
    p = subparsers.add_parser("vehicle", help="a half car or full car of today's corners ([vehicle]): modes (heave, "
                                              "pitch, roll, wheel hop, pneumatic) and a linear road run (ISO 8608 "
                                              "tracks, ISO 2631 comfort at the seats, EN 12299 N_MV, travel, tyre load)")
    p.add_argument("config", metavar="CONFIG", help="a TOML config with [vehicle] (examples/full_car.toml)")
    p.add_argument("--road-class", type=road_class_arg, default=None, metavar="A-H",
                   help="ISO 8608 class of both tracks (default vehicle.road.class, else C)")
    p.add_argument("--speed", type=quantity("velocity"), default=None,
                   help="vehicle speed with units (default vehicle.road.speed, else 20m/s)")
    p.add_argument("--duration", type=quantity("time"), default=None,
                   help="exposure of the linear report's VDV with units (default vehicle.road.duration, else "
                        "300s; --march: the VDV is the run's)")
    p.add_argument("--march", type=quantity("time"), nargs="?", const=20.0, default=None, metavar="DURATION",
                   help="march the nonlinear vehicle (each corner's whole spring unit, tyres that lift) over the "
                        "road for DURATION with units (default 20s) instead of the linear report")
    p.add_argument("--seed", type=whole_number(0), default=0, help="--march: seed of the generated road (default 0)")
    p.add_argument("--levelling", action="store_true", help="--march: with the levelling valves (each unlinked "
                                                            "corner's [levelling], each [vehicle.levelling.NAME] axle's)")
    p.add_argument("--equivalent", type=whole_number(0), nargs="?", const=2, default=0, metavar="N",
                   help="linear: each `pipe`-law corner at its equivalent resistance at the run's travel, iterated "
                        "N times (default 2; docs/full_car.md, linear and marched: when they differ)")
    p.add_argument("--json", action="store_true", help="print the modes and the road run as JSON")
    p.add_argument("--csv", metavar="DIR", help="write modes.csv, psd.csv and measures.csv into DIR (--march: "
                                                "measures.csv, series.csv and summary.json)")
    p.add_argument("--plot", metavar="OUT.png", help="write the mode shapes and the road run's PSDs (--march: the "
                                                     "road run against time)")
    p.set_defaults(func=cmd_vehicle, output_kinds={"csv": "folder"})
