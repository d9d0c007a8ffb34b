"""The ``fit`` command: :func:`airspring.fit.fit` of named parameters to measured records."""

from __future__ import annotations

import sys

from ..errors import InputError
from .output import emit, save_text

__all__ = ["add_cli", "cmd_fit"]


def _free(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise InputError(f"--free {text!r}: name at least one config key, e.g. spring.volume,pipe.restriction")
    return names


def cmd_fit(args) -> int:
    """``airspring fit CONFIG RECORD... --free KEY[,KEY...] [--bounds KEY=LO:HI ...] [--model
    linear|nonlinear] [--compare VARIANT.toml ...] [--without spring.friction] [--out fitted.toml]
    [--report DIR] [--json]``."""
    from ..fit.compare import compare_variants
    from ..fit.model import parse_bounds
    from ..fit.records import read_records
    from ..fit.solve import fit
    from ..config.reader import load_config

    s = load_config(args.config)
    records = read_records(args.records)
    free = [n for group in args.free for n in _free(group)]
    res = fit(s, records, free, bounds=parse_bounds(args.bounds, s), model=args.model)
    res.name = str(args.config)
    for w in res.model_warnings:  # the model cannot describe the records: say so whatever the output
        print(f"airspring: warning: {w}", file=sys.stderr)
    comparison = None
    if args.compare or args.without:
        from ..fit.compare import without_element

        variants = [(f"without {k.strip()}", without_element(s, k)) for k in args.without]
        variants += [(str(v), load_config(v)) for v in args.compare]
        comparison = compare_variants(res, variants, records, free, args.bounds, args.model)
    save_text(args.out, res.to_toml)
    if args.report:
        from ..fit.report import write_report
        from .output import wrote

        wrote(write_report(res, args.report, comparison))
    def to_json():
        out = res.to_dict()
        if comparison is not None:
            out["compare"] = comparison.to_dict()
        return out

    def text():
        from ..fit.report import summary_text

        return summary_text(res, comparison).rstrip("\n")

    emit(args, res, text, to_json=to_json)
    return 0


def add_cli(subparsers) -> None:
    """Register the ``fit`` command on the CLI's subparsers object."""
    from ..fit.records import RECORD_KINDS

    p = subparsers.add_parser("fit", help="fit named parameters of a config to measured records, with "
                                          "uncertainty; compare model variants")
    p.add_argument("config", metavar="CONFIG", help="the config (TOML) or a preset; parameters not freed keep its values")
    p.add_argument("records", nargs="+", metavar="RECORD",
                   help="KIND:PATH or KIND@PIPE:PATH, KIND one of " + ", ".join(RECORD_KINDS))
    p.add_argument("--free", action="append", required=True, metavar="KEY[,KEY...]",
                   help="config keys to fit: spring.volume, spring.area_slope, pipe.restriction, "
                        "pipes.NAME.minor_loss, spring.thermal_time_constant, damper.coefficient, ...")
    p.add_argument("--bounds", nargs="+", action="extend", default=[], metavar="KEY=LO:HI",
                   help="bounds with units (spring.volume=0.5L:3L); default from physics")
    p.add_argument("--model", choices=("linear", "nonlinear"), default="linear",
                   help="linear: the linear model; nonlinear: the steady state at each record's amplitude and "
                        "time marching of steps (default linear)")
    p.add_argument("--compare", nargs="+", action="extend", default=[], metavar="VARIANT.toml",
                   help="fit the same records with these configs too and compare them (AIC, BIC); default: none")
    p.add_argument("--without", nargs="+", action="extend", default=[], metavar="TABLE",
                   help="fit the same records with the config without this force element too (spring.friction, "
                        "spring.rubber) and compare (AIC, BIC): is it needed?; default: none")
    p.add_argument("--out", metavar="fitted.toml", help="write the fitted config")
    p.add_argument("--report", metavar="DIR", help="write report.md and its plots into DIR")
    p.add_argument("--json", action="store_true", help="print parameters, correlation, cost, aic, bic, dof, warnings")
    p.add_argument("--csv", metavar="OUT", help="write the fitted parameters with their intervals")
    p.set_defaults(func=cmd_fit, output_kinds={"report": "folder"})
