"""Writing result tables: CSV with one column per named array, written atomically."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .files import atomic_write

__all__ = ["write_table", "write_json", "stack_tables"]


def _cell(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v)) if np.isfinite(v) else ""
    return str(v)


def write_table(path: str | Path, columns: dict) -> None:
    """Write ``columns`` (name -> array or scalar, broadcast to the longest) as CSV, atomically.

    Non-finite numbers are written as empty cells.
    """
    n = max((np.size(v) for v in columns.values() if not isinstance(v, str)), default=1)
    cols = {}
    for k, v in columns.items():
        if isinstance(v, str) or np.ndim(v) == 0:
            cols[k] = [v] * n
        else:
            cols[k] = list(np.asarray(v).ravel())
    with atomic_write(path, newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(cols))
        for i in range(n):
            w.writerow([_cell(cols[k][i]) for k in cols])


def stack_tables(tables: list[dict]) -> dict:
    """Concatenate several column dicts with the same keys (one per pipe) into one."""
    keys = list(tables[0])
    out = {}
    for k in keys:
        parts = []
        for t in tables:
            n = max((np.size(v) for v in t.values() if not isinstance(v, str)), default=1)
            v = t[k]
            parts.append(np.asarray([v] * n, dtype=object) if isinstance(v, str) or np.ndim(v) == 0
                         else np.asarray(v, dtype=object))
        out[k] = np.concatenate(parts)
    return out


def finite_list(values) -> list:
    """``values`` as a list of floats for JSON, each non-finite one (a failed point) None."""
    return [float(v) if math.isfinite(v) else None for v in np.asarray(values, float).ravel()]


def write_json(path: str | Path, obj) -> None:
    """Write ``obj`` as indented JSON, atomically."""
    with atomic_write(path) as fh:
        json.dump(obj, fh, indent=2)
        fh.write("\n")
