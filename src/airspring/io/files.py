"""Files: CSV tables with units in their headers, and writes that are never half done.

Every result file airspring writes goes through :func:`atomic_write`: the content is written to a
temporary file in the same folder and renamed over the target only when complete, so an interrupted
run never leaves a half-written file that looks complete.
"""

from __future__ import annotations

import contextlib
import csv
import errno
import io
import math
import os
import re
import shutil
import stat
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, OutputError
from ..units import UNITS, example_unit, to_si

__all__ = ["atomic_write", "atomic_path", "check_output", "read_text", "input_stat", "MAX_CONFIG_BYTES", "MAX_CSV_BYTES",
           "STDOUT", "read_csv_table", "read_csv_columns", "CsvColumns", "header_unit_scale"]


#: Largest text file read as a config or spec [bytes].
MAX_CONFIG_BYTES = 1 << 20
#: Largest CSV file read (characterization, area and volume tests, excitation and road series) [bytes].
MAX_CSV_BYTES = 50 << 20
#: Standard output, as an output path (``--csv -``).
STDOUT = "-"

_BOM = b"\xef\xbb\xbf"
#: Names of standard output written through ``sys.stdout`` (so that a file behind it is written at
#: the shell's offset, after what was printed).
#: Errors of writing a file, named with the path given when they carry no file name.
_WRITE_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EPERM)
_STDOUT_NAMES = ("/dev/stdout", "/dev/fd/1", "/proc/self/fd/1")


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _too_long(path: str) -> str:
    return f"file name too long ({len(path)} characters; the system allows {os.pathconf('/', 'PC_NAME_MAX')} " \
           f"per name and {os.pathconf('/', 'PC_PATH_MAX')} in all)"


def input_stat(path: str | Path, label: str | None = None) -> os.stat_result | None:
    """``os.stat(path)``, or None when there is no such file.

    Raises
    ------
    InputError
        Naming ``label`` (default the path) when the path cannot be looked at: too long, not
        allowed, a loop of links.
    """
    label = str(path) if label is None else label
    try:
        return os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return None
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise InputError(f"{label[:60]}...: {_too_long(str(path))}") from None
        raise InputError(f"{label}: cannot read ({exc.strerror})") from None
    except ValueError as exc:  # an embedded NUL byte
        raise InputError(f"{label!r}: not a file name ({exc})") from None


def read_text(path: str | Path, *, limit: int = MAX_CONFIG_BYTES, label: str | None = None) -> str:
    """The text of a file that must be UTF-8 (a byte-order mark is allowed), at most ``limit`` bytes.

    The file type is checked before anything is read, and at most ``limit + 1`` bytes are ever
    read, so ``/dev/zero``, a FIFO nobody writes to or a huge file cannot hang or exhaust memory.
    ``/dev/null`` reads as empty text.

    Parameters
    ----------
    path : str or Path
    limit : int
        Largest size [bytes] (:data:`MAX_CONFIG_BYTES`, :data:`MAX_CSV_BYTES`).
    label : str, optional
        How messages name the file (default: the path as given).

    Raises
    ------
    InputError
        Naming the file: missing, a folder, a device, a FIFO or a socket, larger than ``limit``,
        unreadable, or not UTF-8 text (with the first bad byte and its offset; a NUL byte counts
        as not text).
    """
    label = str(path) if label is None else label
    st = input_stat(path, label)
    if st is None:
        raise InputError(f"{label}: cannot read (no such file)")
    if not stat.S_ISREG(st.st_mode):
        if stat.S_ISCHR(st.st_mode) and os.path.exists(os.devnull) and os.path.samefile(path, os.devnull):
            return ""
        raise InputError(f"{label}: is {_kind(st.st_mode)}, not a file; give a regular text file")
    if st.st_size > limit:
        raise InputError(f"{label}: {_size(st.st_size)} is larger than the limit of {_size(limit)} for this input")
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise InputError(f"{label}: cannot read ({exc.strerror})") from None
    if len(data) > limit:
        raise InputError(f"{label}: larger than the limit of {_size(limit)} for this input")
    skip = len(_BOM) if data.startswith(_BOM) else 0
    try:
        text = data[skip:].decode("utf-8")
    except UnicodeDecodeError as exc:
        at = skip + exc.start
        raise InputError(f"{label}: not UTF-8 text (byte 0x{data[at]:02x} at offset {at}); "
                         "save it as UTF-8 text") from None
    nul = text.find("\0")
    if nul >= 0:
        at = skip + len(text[:nul].encode("utf-8"))
        raise InputError(f"{label}: not UTF-8 text (byte 0x00 at offset {at}); save it as UTF-8 text")
    return text


def _size(n: int) -> str:
    return f"{n / (1 << 20):.3g} MB" if n >= 1 << 20 else f"{n} bytes"


def _direct(path: str) -> bool:
    """Whether ``path`` is written in place rather than replaced: standard output, a FIFO, a
    character device (also through a link), or anything under /dev or /proc."""
    if path == STDOUT:
        return True
    if os.path.abspath(path).startswith(("/dev/", "/proc/")):
        return True
    try:
        st = os.stat(path)
    except OSError:
        return False
    return stat.S_ISFIFO(st.st_mode) or stat.S_ISCHR(st.st_mode)


def _out_error(path, exc: OSError, what: str = "cannot write") -> OutputError:
    p = str(path)
    if exc.errno == errno.ENAMETOOLONG:
        return OutputError(f"{p[:60]}...: {what}: {_too_long(p)}")
    reason = exc.strerror or str(exc)
    if exc.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        reason += f" (the folder {str(Path(p).parent)!r})"
    return OutputError(f"{p}: {what} ({reason})")


def _check_target(path: str) -> None:
    """Refuse, naming ``path``, a target that is a folder, a block device or a socket."""
    st = None
    try:
        st = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        pass
    except OSError as exc:
        raise _out_error(path, exc) from None
    if st is not None and not (stat.S_ISREG(st.st_mode) or stat.S_ISFIFO(st.st_mode) or stat.S_ISCHR(st.st_mode)):
        raise OutputError(f"{path}: cannot write: it is {_kind(st.st_mode)}; give a file name (or - for standard output)")


def check_output(path: str | Path, *, folder: bool = False) -> None:
    """Refuse, with an :class:`OutputError` naming ``path`` and before anything is computed, an
    output that :func:`atomic_write` could not write: a folder (or, with ``folder``, a file), a
    block device or a socket, a name too long, a place under a file, or a folder that does not
    exist and cannot be made, or cannot be written. Standard output (``-``), a FIFO and a
    device pass."""
    p = str(path)
    if p == STDOUT:
        return
    if folder:
        if os.path.exists(p) and not os.path.isdir(p):
            raise OutputError(f"{p}: cannot write into it: it is not a folder; give a folder's name")
        place = Path(os.path.abspath(p))
    else:
        _check_target(p)
        if _direct(p):
            return
        target = Path(os.path.realpath(p)) if os.path.islink(p) else Path(os.path.abspath(p))
        try:
            too_long = len(target.name) > os.pathconf(str(target.anchor or "/"), "PC_NAME_MAX")
        except (OSError, ValueError):
            too_long = False
        if too_long:
            raise OutputError(f"{p[:60]}...: cannot write: {_too_long(p)}")
        place = target.parent
    while not place.exists():  # the folders atomic_path makes: the first existing one must take them
        place = place.parent
    if not place.is_dir():
        raise OutputError(f"{p}: cannot write: {str(place)!r} is a file, not a folder")
    if not os.access(place, os.W_OK | os.X_OK):
        raise OutputError(f"{p}: cannot write (Permission denied (the folder {str(place)!r}))")


@contextlib.contextmanager
def _direct_stream(path: str, mode: str, **kwargs):
    """``path`` opened in place (standard output for ``-``), never replaced."""
    if path == STDOUT or path in _STDOUT_NAMES:
        import sys

        stream = sys.stdout.buffer if "b" in mode else sys.stdout
        if "b" in mode:
            sys.stdout.flush()
        yield stream
        stream.flush()
        return
    import sys

    sys.stdout.flush()  # /dev/stdout & co. after what was printed
    try:  # in place: no O_TRUNC, no O_CREAT (a file behind /dev/stdout is appended to, not emptied)
        fd = os.open(path, os.O_WRONLY | os.O_APPEND)
    except OSError as exc:
        raise _out_error(path, exc) from None
    try:
        with open(fd, mode.replace("w", "a"), **kwargs) as fh:
            yield fh
    except BrokenPipeError:
        raise
    except OSError as exc:  # a full device, an I/O error: name the path
        if not (exc.filename == path or (exc.filename is None and exc.errno in _WRITE_ERRNOS)):
            raise
        raise _out_error(path, exc) from None


@contextlib.contextmanager
def atomic_path(path: str | Path):
    """Yield a temporary path beside ``path`` to write to (by any library); on success it is
    synced and renamed over ``path``, on an exception removed, leaving ``path`` as it was.

    ``-`` (:data:`STDOUT`), a FIFO or a device (also through a link) are not replaced: the
    temporary file is written in a private folder and copied there when complete. A link to a
    regular file keeps the link (its target is replaced). A folder, a block device, a socket, a
    folder that cannot be made or written are refused with an :class:`OutputError` naming
    ``path``, before anything is written.
    """
    p = str(path)
    _check_target(p)
    if _direct(p):
        with tempfile.TemporaryDirectory(prefix="airspring-") as folder:
            tmp = Path(folder) / (Path(p).name if p != STDOUT else "stdout")
            yield tmp
            with open(tmp, "rb") as src, _direct_stream(p, "wb") as dst:
                shutil.copyfileobj(src, dst)
        return
    target = Path(os.path.realpath(p)) if os.path.islink(p) else Path(p)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    except OSError as exc:
        raise _out_error(p, exc) from None
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
    try:
        try:
            yield Path(tmp)
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        except OSError as exc:
            if exc.filename in (tmp, str(target)) or exc.filename2 in (tmp, str(target)) or \
                    (exc.filename is None and exc.errno in _WRITE_ERRNOS):
                raise _out_error(p, exc) from None
            raise
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_write(path: str | Path, mode: str = "w", **kwargs):
    """Open ``path`` for writing through a temporary file renamed into place on success.

    On an exception the temporary file is removed and ``path`` is left as it was. ``-``
    (:data:`STDOUT`) writes to standard output; a FIFO or a device is written in place, not
    replaced; everything else as :func:`atomic_path` (errors name ``path``).
    """
    p = str(path)
    _check_target(p)
    if _direct(p):
        with _direct_stream(p, mode, **kwargs) as fh:
            yield fh
        return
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
    text = read_text(path, limit=MAX_CSV_BYTES, label=repr(src))
    try:
        lines = list(enumerate(csv.reader(io.StringIO(text, newline="")), start=1))
    except csv.Error as exc:
        raise InputError(f"{src!r}: not a CSV table ({exc})") from None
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
