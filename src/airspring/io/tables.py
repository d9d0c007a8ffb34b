"""Tables as text: right-aligned plain-text columns (the command line, reports) and Markdown.

The one place that lays out a table; numbers are formatted by :func:`cell` (``%.6g`` for floats)
unless given as strings.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cell", "text_table", "markdown_table"]


def cell(value) -> str:
    """A table cell: floats (numpy's included) with 6 significant digits, anything else by ``str``."""
    if isinstance(value, (float, np.floating)):
        return "%.6g" % value
    return str(value)


def text_table(rows, header) -> str:
    """Plain-text columns, right-aligned, two spaces apart, header first (no trailing newline)."""
    cells = [[str(h) for h in header]] + [[cell(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells)


def markdown_table(rows, header) -> str:
    """A Markdown (GitHub) table, ``|`` in cells escaped, ending in a newline."""
    def row(cells):
        return "| " + " | ".join(cell(c).replace("|", "\\|") for c in cells) + " |"

    lines = [row(header), "|" + "---|" * len(header)] + [row(r) for r in rows]
    return "\n".join(lines) + "\n"
