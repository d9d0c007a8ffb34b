"""Files: CSV tables with units in their headers, and writes that are never half done.

Every result file airspring writes goes through :func:`atomic_write`: the content is written to a
temporary file in the same folder and renamed over the target only when complete, so an interrupted
run never leaves a half-written file that looks complete.
"""

from __future__ import annotations

import contextlib
import csv
import os
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..units import to_si

__all__ = ["atomic_write", "atomic_path", "read_csv_columns", "header_unit_scale"]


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


def read_csv_columns(path: str | Path, kinds: tuple[str, ...], *, names: tuple[str, ...] | None = None,
                     min_rows: int = 2):
    """Read columns of a CSV, converting each to SI from its header's unit (``height [mm]``).

    With ``names``, each column is found by the first word of its header (case-insensitive, any
    order); otherwise the first ``len(kinds)`` columns are taken in order. Lines starting with
    ``#`` are comments. Returns a list of 1-D float arrays.
    """
    path = Path(path)
    try:
        with path.open(newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except OSError as exc:
        raise InputError(f"{str(path)!r}: cannot read ({exc.strerror})") from None
    if len(rows) < 1 + min_rows:
        raise InputError(f"{str(path)!r}: needs a header line and at least {min_rows} rows, got {max(len(rows) - 1, 0)}")
    header = rows[0]
    if names is not None:
        words = [h.strip().split("[")[0].split("(")[0].strip().split(" ")[0].lower() for h in header]
        index = []
        for name in names:
            if name.lower() not in words:
                raise InputError(f"{str(path)!r}: no column {name!r}; the header is {header} "
                                 f"(expected columns {', '.join(names)}, units in brackets)")
            index.append(words.index(name.lower()))
    else:
        if len(header) < len(kinds):
            raise InputError(f"{str(path)!r}: needs {len(kinds)} columns ({', '.join(kinds)}), header is {header}")
        index = list(range(len(kinds)))
    scales = [header_unit_scale(header[j], k, str(path)) for j, k in zip(index, kinds)]
    data = np.empty((len(rows) - 1, len(kinds)))
    for i, r in enumerate(rows[1:]):
        try:
            data[i] = [float(r[j]) for j in index]
        except (ValueError, TypeError, IndexError):
            raise InputError(f"{str(path)!r}: row {i + 2} = {r}: expected {len(kinds)} numbers") from None
    if not np.all(np.isfinite(data)):
        raise InputError(f"{str(path)!r}: contains non-finite values")
    return [data[:, j] * scales[j] for j in range(len(kinds))]
