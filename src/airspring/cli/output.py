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


def save_text(path, text: Callable[[], str]) -> bool:
    """:func:`save` of the string ``text()``, written atomically."""
    from ..io.files import atomic_write

    def write(p):
        with atomic_write(p) as fh:
            fh.write(text())

    return save(path, write)
