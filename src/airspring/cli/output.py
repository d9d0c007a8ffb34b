"""What the commands print: JSON on stdout, plain-text tables, and ``wrote PATH`` notes on stderr."""

from __future__ import annotations

import json
import sys

__all__ = ["print_json", "text_table", "wrote"]


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")


def text_table(rows: list[list], header: list[str]) -> str:
    cells = [header] + [[("%.6g" % c) if isinstance(c, float) else str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells)


def wrote(path) -> None:
    print(f"wrote {path}", file=sys.stderr)
