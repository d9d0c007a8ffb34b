"""What the commands print: JSON on stdout, plain-text tables, and ``wrote PATH`` notes on stderr."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable

from ..io.tables import text_table

__all__ = ["emit", "print_json", "text_table", "wrote", "save", "save_text", "check_targets", "report_failures",
           "OUTPUT_OPTIONS"]

#: The options (argparse dests) that name what a command writes, and what each is: ``file``,
#: ``figure`` (its suffix a format matplotlib writes) or ``folder``. A command whose option is
#: another kind says so with ``set_defaults(output_kinds={dest: kind})``.
OUTPUT_OPTIONS = {"csv": "file", "plot": "figure", "out": "file", "table": "file", "report": "file",
                  "outdir": "folder"}
#: Failed points named on stderr, at most.
MAX_FAILURES_SHOWN = 10


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")


def wrote(path) -> None:
    """``wrote PATH`` on stderr (nothing for ``-``, standard output)."""
    if str(path) != "-":
        print(f"wrote {path}", file=sys.stderr)


def save(path, write: Callable[[str], object]) -> bool:
    """If ``path`` is given, ``write(path)`` and say ``wrote PATH``; returns whether it wrote."""
    if not path:
        return False
    write(path)
    wrote(path)
    return True


def emit(args, res, text: Callable[[], str] | None = None, *, to_json=None, plot=None) -> bool:
    """Every command's outputs, from the result's protocol (:class:`airspring.io.results.Result`):
    ``--csv`` (``res.to_csv``) and ``--plot`` (``plot``, default ``res.plot``) written, then with
    ``--json`` the JSON (``to_json()``, default ``res.to_dict()``) printed, else ``text()``
    (default ``res.table()``), unless a file went to standard output (``-``). Returns whether it
    printed."""
    targets = [getattr(args, "csv", None), getattr(args, "plot", None)]
    save(targets[0], res.to_csv)
    save(targets[1], plot or res.plot)
    if getattr(args, "json", False):
        print_json((to_json or res.to_dict)())
    elif "-" not in targets:
        print((text or res.table)())
    else:
        return False
    return True


def check_targets(args) -> None:
    """Refuse, before anything is computed, every output the command's arguments name that could
    not be written (a figure's suffix no format, a folder given as a file, a folder that cannot be
    made or written): :data:`OUTPUT_OPTIONS`, with the command's ``output_kinds``."""
    from ..io.files import check_output

    kinds = dict(OUTPUT_OPTIONS, **(getattr(args, "output_kinds", None) or {}))
    for dest, kind in kinds.items():
        path = getattr(args, dest, None)
        if not isinstance(path, str) or not path:
            continue
        if kind == "figure" and path != "-":
            from ..plotting.common import check_figure_path

            check_figure_path(path)
        check_output(path, folder=kind == "folder")


def report_failures(res, what: str = "points") -> int:
    """Name on stderr the points of ``res`` that failed (``res.failures``: pipe, frequency, why; of
    ``res.n_points`` if it says, else pipes x frequencies)
    after its other points were printed or written; the exit status: 1 if any failed, else 0."""
    failures = getattr(res, "failures", None) or []
    if not failures:
        return 0
    total = getattr(res, "n_points", None) or len(res.pipes) * (len(res.frequency) if hasattr(res, "frequency") else 1)
    print(f"airspring: simulation failed at {len(failures)} of {total} {what} (the others are shown or "
          "written; the failed ones are empty/NaN in CSV, null in JSON, marked on the plot):", file=sys.stderr)
    for x in failures[:MAX_FAILURES_SHOWN]:
        print(f"  {x}", file=sys.stderr)
    if len(failures) > MAX_FAILURES_SHOWN:
        print(f"  ... and {len(failures) - MAX_FAILURES_SHOWN} more (see the CSV's status column or the JSON's "
              "failures)", file=sys.stderr)
    return 1


def save_text(path, text: Callable[[], str]) -> bool:
    """:func:`save` of the string ``text()``, written atomically."""
    from ..io.files import atomic_write

    def write(p):
        with atomic_write(p) as fh:
            fh.write(text())

    return save(path, write)
