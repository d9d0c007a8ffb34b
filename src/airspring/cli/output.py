"""What the commands print: JSON on stdout, plain-text tables, and ``wrote PATH`` notes on stderr."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable

from ..io.tables import text_table

__all__ = ["print_json", "text_table", "wrote", "save", "save_text"]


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


def emit(args, res, text: Callable[[], str], *, to_json=None, plot=None) -> bool:
    """A command's outputs: ``--csv`` (``res.to_csv``) and ``--plot`` (``plot``, default
    ``res.plot``) written, then with ``--json`` the JSON (``to_json()``, default ``res.to_dict()``)
    printed, else, if nothing was written, ``text()``. Returns whether it printed."""
    did = save(getattr(args, "csv", None), res.to_csv)
    did = save(getattr(args, "plot", None), plot or res.plot) or did
    if getattr(args, "json", False):
        print_json((to_json or res.to_dict)())
    elif not did:
        print(text())
    else:
        return False
    return True


def save_text(path, text: Callable[[], str]) -> bool:
    """:func:`save` of the string ``text()``, written atomically."""
    from ..io.files import atomic_write

    def write(p):
        with atomic_write(p) as fh:
            fh.write(text())

    return save(path, write)
