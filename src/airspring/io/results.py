"""The result protocol, and writing result tables (CSV with one column per named array, atomically).

Every result the package returns to a user (an analysis's, a design's, a fit's, a simulation's)
follows :class:`Result`: ``to_dict()`` (JSON-ready, in the one shape below), ``to_csv(path)``
(atomic, :func:`write_table`), ``plot(path=None, ...)`` (delegating to :mod:`airspring.plotting`)
and ``table()`` (the text the command line prints). The command line prints these and nothing
else (:func:`airspring.cli.output.emit`).

The one JSON shape (:func:`result_dict`)::

    {"result": KIND, "units": {KEY: UNIT, ...}, "pipes": {NAME: {KEY: VALUE, ...}, ...}, KEY: VALUE, ...}

``pipes`` holds what differs between the pipes (or runs) of the result, keyed by name, as a
user indexes them (``d["pipes"]["A"]["f_n_hz"]``); the keys every pipe shares (a frequency axis,
the masses, the inputs) are said once, at the top; ``units`` gives the unit of every numeric key
(:data:`~airspring.io.glossary.GLOSSARY`: ``"1"`` dimensionless). A result that is not per pipe
(a fit, a characterization) has ``"pipes": {}``. Every dimensional key ends with its unit
(``frequency_hz``, ``x_final_m``); one name per quantity everywhere (:mod:`airspring.io.glossary`).
This shape was chosen over a list of records per pipe because pipes are what a user selects by,
the old frequency-response and load-range JSON already had it, and shared axes are not repeated.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from .files import atomic_write

__all__ = ["Result", "result_dict", "number", "write_table", "write_json", "stack_tables", "finite_list",
           "check_result_dict"]


@runtime_checkable
class Result(Protocol):
    """What every result offers (module docstring)."""

    def to_dict(self) -> dict:
        """JSON-ready, in the one shape (:func:`result_dict`)."""

    def to_csv(self, path) -> None:
        """Write the result's table as CSV, atomically; headers are glossary keys."""

    def plot(self, path=None, **kwargs):
        """The result's figure (``(fig, axes)``), saved to ``path`` if given."""

    def table(self) -> str:
        """The text the command line prints."""


def _numeric(v) -> bool:
    if isinstance(v, bool) or v is None:
        return False
    if isinstance(v, (int, float, np.integer, np.floating)):
        return True
    if isinstance(v, (list, tuple)):
        flat = [x for x in v if x is not None]
        return bool(flat) and all(_numeric(x) for x in flat)
    return False


def result_dict(result: str, pipes: dict | None = None, **shared) -> dict:
    """The one JSON shape: ``{"result": result, "units": ..., "pipes": pipes, **shared}``, ``units``
    naming the unit of every numeric key of ``shared`` and of the pipes' objects that the glossary
    knows (:func:`~airspring.io.glossary.units_for`)."""
    from .glossary import units_for

    pipes = {} if pipes is None else pipes
    keys = [k for k, v in shared.items() if _numeric(v)]
    for d in pipes.values():
        keys += [k for k, v in d.items() if _numeric(v) and k not in keys]
    return {"result": result, "units": units_for(keys), "pipes": pipes, **shared}


def number(v):
    """``v`` for JSON: an int stays an int, a finite float a float, anything non-finite (or None) None."""
    if v is None:
        return None
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    v = float(v)
    return v if math.isfinite(v) else None


#: Sub-objects of a result's JSON that are records of another kind, not quantities: the validity
#: notes (:meth:`~airspring.diagnostics.validity.ValidityNote.to_dict`) and flow regimes, each with its own
#: documented keys.
RECORD_KEYS = ("validity", "regime")
#: Keys whose object maps parameter names (``spring.volume``) to values in each one's own unit.
NAMED_KEYS = ("correlation", "values")


def check_result_dict(d) -> list[str]:
    """What is wrong with ``d`` as a result's JSON (:func:`result_dict`'s shape, every numeric key
    a glossary name ending with its unit's suffix); an empty list if nothing."""
    from .glossary import GLOSSARY, SUFFIXES

    problems = []
    if not isinstance(d, dict):
        return [f"not an object: {type(d).__name__}"]
    for key, kind in (("result", str), ("units", dict), ("pipes", dict)):
        if not isinstance(d.get(key), kind):
            problems.append(f"{key!r}: missing or not a {kind.__name__}")
    if problems:
        return problems
    for name, p in d["pipes"].items():
        if not isinstance(p, dict):
            problems.append(f"pipes[{name!r}]: not an object")

    def walk(obj, where):
        if isinstance(obj, dict):
            for k, v in obj.items():
                if k in RECORD_KEYS or k == "units" and where == "":
                    continue
                here = f"{where}.{k}" if where else k
                if where.endswith(("pipes", "parameters")):
                    walk(v, here)  # keys there are names (of pipes, runs, parameters), not quantities
                    continue
                if k in NAMED_KEYS:  # name -> value, in the named parameter's unit (the glossary's k)
                    continue
                if _numeric(v) or (isinstance(v, list) and v and all(_numeric(x) for x in v if x is not None)
                                   and any(x is not None for x in v)):
                    q = GLOSSARY.get(k)
                    if q is None:
                        problems.append(f"{here}: {k!r} is not a glossary quantity")
                    elif q.unit in SUFFIXES and SUFFIXES[q.unit] and not k.endswith(SUFFIXES[q.unit]):
                        problems.append(f"{here}: {k!r} does not end with its unit's suffix")
                else:
                    walk(v, here)
        elif isinstance(obj, list):
            for i, v in enumerate(obj):
                walk(v, f"{where}[{i}]")

    walk(d, "")
    top = [k for k, v in d.items() if _numeric(v) and k in GLOSSARY]
    for k in top:
        if k not in d["units"]:
            problems.append(f"units: no unit for {k!r}")
    return problems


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
