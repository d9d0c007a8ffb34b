"""The ``design`` command: :func:`airspring.design.design` on the command line."""

from __future__ import annotations

from .output import emit, save_text

__all__ = ["add_cli", "cmd_design"]


def cmd_design(args) -> int:
    """``airspring design SPEC.toml [--json] [--plot OUT.png] [--out design.toml] [--report OUT.md]``."""
    from ..design import design, load_design_spec

    res = design(load_design_spec(args.spec))
    save_text(args.out, res.to_toml)
    save_text(args.report, res.report)
    emit(args, res)
    return 0


def add_cli(subparsers) -> None:
    """Register the ``design`` command on the CLI's subparsers object."""
    p = subparsers.add_parser("design", help="choose V_s, V_r and a pipe pair for the switching strategy over a mass range "
                                             "(a quarter-car spec with [objectives]: and the comfort / road-holding / "
                                             "travel Pareto front; a network base: the chambers' and connections' sizes and a valve "
                                             "schedule per operating case)")
    p.add_argument("spec", metavar="SPEC.toml", help="the design spec")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of the report "
                                                       "(with [objectives]: 'tradeoff' holds the front)")
    p.add_argument("--plot", metavar="OUT.png", help="write the design chart (with [objectives]: the Pareto front)")
    p.add_argument("--out", metavar="design.toml", help="write a config with the recommended volumes and pipes")
    p.add_argument("--report", metavar="OUT.md", help="write the Markdown report")
    p.add_argument("--csv", metavar="OUT", help="write f_tr, |X/Y|_tr and the envelope against mass")
    p.set_defaults(func=cmd_design)
