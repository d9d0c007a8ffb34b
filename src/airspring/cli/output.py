"""What the commands print: JSON on stdout, plain-text tables, and ``wrote PATH`` notes on stderr."""

from __future__ import annotations

import json
import sys

from ..io.tables import text_table

__all__ = ["print_json", "text_table", "wrote"]


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")


def wrote(path) -> None:
    """``wrote PATH`` on stderr (nothing for ``-``, standard output)."""
    if str(path) != "-":
        print(f"wrote {path}", file=sys.stderr)
