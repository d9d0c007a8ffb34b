"""Files: CSV tables with units in their headers, and writes that are never half done.

Every result file airspring writes goes through :func:`atomic_write`: the content is written to a
temporary file in the same folder and renamed over the target only when complete, so an interrupted
run never leaves a half-written file that looks complete.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..units import UNITS, example_unit, to_si

__all__ = ["atomic_write", "atomic_path", "read_csv_table", "read_csv_columns", "CsvColumns", "header_unit_scale"]


@contextlib.contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path`` to write to (by any library); on success it is
    synced and renamed over ``path``, on an exception removed, leaving ``path`` as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_write(path: str | Path, mode: str = "w", **kwargs):
    """Open ``path`` for writing through a temporary file renamed into place on success.

    On an exception the temporary file is removed and ``path`` is left as it was.
    """
    with atomic_path(path) as tmp:
        with open(tmp, mode, **kwargs) as fh:
            yield fh


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def header_unit_scale(header: str, kind: str, source: str = "file") -> float:
    """Factor to SI from a CSV header such as ``"height [mm]"`` or ``"force (kN)"``; 1 when the
    header names no unit (SI assumed)."""
    h = header.strip()
    for open_, close in (("[", "]"), ("(", ")")):
        if open_ in h and h.endswith(close):
            unit = h[h.index(open_) + 1:-1].strip()
            return to_si(f"1 {unit}", kind, name=f"{source}: column {h!r}")
    return 1.0


@dataclass(frozen=True, eq=False)
class CsvColumns:
    """Columns read from a CSV file by :func:`read_csv_table`, keyed by the first word of their
    header (``"height"`` for ``height [mm]``).

    Attributes
    ----------
    source : str
        The file, for messages.
    si : dict of str to ndarray
        The values in SI (converted with the unit in each header).
    headers : dict of str to str
        Each column's header as written.
    raw : dict of str to ndarray
        The values as written (in the header's unit).
    lines : ndarray of int
        The line number in the file of each row (counting from 1, comments included).
    """

    source: str
    si: dict[str, np.ndarray]
    headers: dict[str, str]
    raw: dict[str, np.ndarray]
    lines: np.ndarray

    def require_positive(self, word: str, why: str) -> None:
        """Raise :class:`InputError` naming the first row whose ``word`` value is not > 0."""
        bad = np.flatnonzero(self.raw[word] <= 0)
        if bad.size:
            i = bad[0]
            raise InputError(f"{self.source!r}: line {self.lines[i]}, column {self.headers[word]!r} = "
                             f"{self.raw[word][i]:.6g}: must be > 0 ({why}); {bad.size} such row(s)")


def _first_word(header: str) -> str:
    m = re.match(r"\s*([a-z]+)", header, re.IGNORECASE)
    return m.group(1).lower() if m else ""


def read_csv_table(path: str | Path, wanted: dict[str, str] | tuple[str, ...], *,
                   alternatives: dict[str, tuple[str, str]] | None = None, min_rows: int = 1) -> CsvColumns:
    """Read columns of a CSV file, each converted to SI from the unit in its header.

    Lines starting with ``#`` and blank lines are skipped; the first other line is the header.
    A header without a unit means SI.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    wanted : dict of str to str, or tuple of str
        A dict maps the first word of a header (case-insensitive; columns in any order, extra
        ones ignored) to its kind of quantity (:data:`airspring.units.UNITS`). A tuple of kinds
        takes the first ``len(wanted)`` columns in order instead.
    alternatives : dict, optional
        Wanted word -> ``(word, kind)`` of a column accepted in its place (``{"force": ("area",
        "area")}``); the result is keyed by the word found.
    min_rows : int
        Fewest data rows.

    Raises
    ------
    InputError
        Naming the file, and the line and column where there is one: unreadable file, missing or
        repeated column, wrong unit, too few rows, a cell that is not a finite number.
    """
    src = str(path)
    try:
        with Path(path).open(newline="") as fh:
            lines = list(enumerate(csv.reader(fh), start=1))
    except OSError as exc:
        raise InputError(f"{src!r}: cannot read ({exc.strerror})") from None
    rows = [(n, r) for n, r in lines if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    alternatives = alternatives or {}
    if isinstance(wanted, dict):
        kinds = dict(wanted)
        example = ",".join(f"{w} [{example_unit(k)}]" for w, k in wanted.items())
    else:
        example = ",".join(f"{k} [{example_unit(k)}]" for k in wanted)
    if not rows:
        raise InputError(f"{src!r}: no header line; expected e.g. {example}")
    header = [h.strip() for h in rows[0][1]]
    words = [_first_word(h) for h in header]
    index: dict[str, int] = {}
    if isinstance(wanted, dict):
        for word in wanted:
            choices = [word] + ([alternatives[word][0]] if word in alternatives else [])
            for w in choices:
                hits = [j for j, x in enumerate(words) if x == w]
                if len(hits) > 1:
                    raise InputError(f"{src!r}: {len(hits)} columns start with {w!r} "
                                     f"({', '.join(repr(header[j]) for j in hits)}); give exactly one")
                if hits:
                    index[w] = hits[0]
                    break
            else:
                alt = f" (or {alternatives[word][0]!r})" if word in alternatives else ""
                raise InputError(f"{src!r}: no {word!r} column{alt}; expected a header such as "
                                 f"'{word} [{example_unit(wanted[word])}]', found columns {header}")
        kinds.update({w: k for w, k in alternatives.values() if w in index})
    else:
        if len(header) < len(wanted):
            raise InputError(f"{src!r}: needs {len(wanted)} columns ({', '.join(wanted)}), header is {header}")
        keys = [words[j] if words[j] and words[j] not in words[:j] else f"column{j + 1}" for j in range(len(wanted))]
        index = {w: j for j, w in enumerate(keys)}
        kinds = dict(zip(keys, wanted))
    scales = {}
    for w, j in index.items():
        kind = kinds[w]
        try:
            scales[w] = header_unit_scale(header[j], kind, src)
        except InputError:
            raise InputError(f"{src!r}: column {header[j]!r}: the unit is not a unit of {kind} "
                             f"(SI: {UNITS[kind] or 'none'}); write e.g. '{w} [{example_unit(kind)}]'") from None
    body = rows[1:]
    if len(body) < min_rows:
        raise InputError(f"{src!r}: needs at least {min_rows} data row(s) below the header, got {len(body)}")
    raw = {w: np.empty(len(body)) for w in index}
    for i, (n, r) in enumerate(body):
        for w, j in index.items():
            cell = r[j].strip() if j < len(r) else ""
            try:
                raw[w][i] = float(cell)
            except ValueError:
                raise InputError(f"{src!r}: line {n}, column {header[j]!r} = {cell!r}: expected a number") from None
            if not math.isfinite(raw[w][i]):
                raise InputError(f"{src!r}: line {n}, column {header[j]!r} = {cell!r}: must be finite")
    return CsvColumns(source=src, si={w: raw[w] * scales[w] for w in index},
                      headers={w: header[j] for w, j in index.items()}, raw=raw,
                      lines=np.array([n for n, _ in body], dtype=int))


def read_csv_columns(path: str | Path, kinds: tuple[str, ...], *, names: tuple[str, ...] | None = None,
                     min_rows: int = 2) -> list[np.ndarray]:
    """Columns of a CSV in SI, as a list in the order of ``kinds`` (:func:`read_csv_table`).

    With ``names``, each column is found by the first word of its header (case-insensitive, any
    order); otherwise the first ``len(kinds)`` columns are taken in order.
    """
    table = read_csv_table(path, dict(zip(names, kinds)) if names is not None else tuple(kinds), min_rows=min_rows)
    return list(table.si.values())
