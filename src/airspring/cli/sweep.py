"""The ``sweep`` and ``chart`` commands: :func:`airspring.sweep.run_sweep` and
:func:`airspring.sweep.design_chart` on the command line."""

from __future__ import annotations

import time
from pathlib import Path

from ..errors import InputError
from ..units import UNITS, to_si
from .args import positive_int
from .output import wrote

__all__ = ["add_cli", "cmd_sweep", "cmd_chart"]


def cmd_sweep(args) -> int:
    """``airspring sweep SPEC.toml``: run, write the NetCDF, print a one-line summary."""
    from ..sweep.run import run_sweep

    spec_path = Path(args.spec)
    out = Path(args.out) if args.out else spec_path.with_suffix(".nc")
    started = time.perf_counter()
    ds = run_sweep(spec_path, out, scheduler=args.scheduler, workers=args.workers, serial=args.serial,
                   chunk=args.chunk, restart=args.restart, progress=None)
    seconds = time.perf_counter() - started
    print(f"{ds.attrs['n_variants']} variants, {ds.attrs['n_failed']} failed, {seconds:.1f} s: wrote {out}")
    return 0


def _open_results(path):
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise InputError(f"results {str(path)!r}: no such file")
    try:
        with xr.open_dataset(p, engine="h5netcdf") as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        raise InputError(f"results {str(path)!r}: not a sweep's NetCDF file ({exc})") from None


def _select_value(ds, name: str, text: str):
    if name not in ds.coords:
        raise InputError(f"--select {name}={text}: no dimension {name!r}; dimensions: {', '.join(ds.dims)}")
    coord = ds[name]
    if coord.dtype.kind not in "fiu":
        return text
    try:
        return float(text)
    except ValueError:
        pass
    unit = coord.attrs.get("units", "")
    kinds = [k for k, u in UNITS.items() if (u or "1") == unit]
    if not kinds:
        raise InputError(f"--select {name}={text}: give a number in {unit or 'SI'}")
    return to_si(text, kinds[0], name=f"--select {name}")


def cmd_chart(args) -> int:
    """``airspring chart RESULTS.nc --var NAME --x PARAM --y PARAM --plot OUT.png``."""
    from ..plotting.sweep import design_chart  # matplotlib only for this command

    ds = _open_results(args.results)
    select = {}
    for item in args.select or []:
        if "=" not in item:
            raise InputError(f"--select {item!r}: must be NAME=VALUE, e.g. transmissibility_frequency=2Hz")
        name, text = item.split("=", 1)
        select[name.strip()] = _select_value(ds, name.strip(), text.strip())
    design_chart(ds, args.var, args.x, args.y, pipe=args.pipe, path=args.plot, **select)
    wrote(args.plot)
    return 0


def add_cli(subparsers) -> None:
    """Register the ``sweep`` and ``chart`` commands on the CLI's subparsers object."""
    p = subparsers.add_parser("sweep", help="run a parameter sweep from a spec (parallel on Dask, resumable)")
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep spec")
    p.add_argument("--out", metavar="RESULTS.nc", help="NetCDF output (default: SPEC with .nc, next to it)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="ADDRESS", help="use a running Dask cluster, e.g. tcp://host:8786")
    g.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    p.add_argument("--workers", type=positive_int, metavar="N",
                   help="processes of the local cluster (default: the number of CPUs)")
    p.add_argument("--chunk", type=positive_int, metavar="N", help="variants per task and per part file")
    p.add_argument("--restart", action="store_true",
                   help="discard the parts of an earlier, unfinished run at the same output and start afresh "
                        "(needed when that run had another spec)")
    p.set_defaults(func=cmd_sweep)

    p = subparsers.add_parser("chart", help="design chart: a swept result over two swept parameters")
    p.add_argument("results", metavar="RESULTS.nc", help="the output of `airspring sweep`")
    p.add_argument("--var", required=True, metavar="NAME", help="result variable, e.g. f_n")
    p.add_argument("--x", required=True, metavar="PARAM", help="swept parameter on the x axis")
    p.add_argument("--y", required=True, metavar="PARAM", help="swept parameter on the y axis")
    p.add_argument("--pipe", metavar="NAME", help="the pipe to show (needed with several)")
    p.add_argument("--select", action="append", metavar="NAME=VALUE",
                   help="value of another dimension, e.g. transmissibility_frequency=2Hz (repeatable)")
    p.add_argument("--plot", required=True, metavar="OUT.png", help="the figure to write")
    p.set_defaults(func=cmd_chart)
