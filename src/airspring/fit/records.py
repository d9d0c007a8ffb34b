"""Measured records: what a rig gives, read from CSV files with units in their headers.

Three record types carry what the fit compares against a model:

* :class:`FrequencyRecord`: a frequency response, dynamic stiffness ``k(j w) = -F1/Z1`` [N/m] of
  the stiffness rig or transmissibility ``X1/Y1`` [-] of the mass rig, at one excitation amplitude.
  Read directly (``stiffness``, ``transmissibility``: frequency, magnitude, phase, or real and
  imaginary parts), or estimated from time series (``stiffness-series``: time, displacement, force;
  ``transmissibility-series``: time, base, mass): a harmonic fit per dwell for stepped sines (a
  ``frequency`` column names each dwell), the H1 estimate ``S_xf / S_xx`` for sweeps; or from
  Carding loops (``carding``: height, force over one period) by their first harmonics.
* :class:`StepRecord`: a step response of the mass rig (time, mass displacement ``x``; the
  absolute pressures ``ps``, ``pr`` where measured).
* :class:`ModalRecord`: a measured mode (f_n, xi) of the mass rig with one pipe (Table 1).
* :class:`LoopRecord`: a force-height loop of the stiffness rig (``loop``: height, force, and
  optionally time, over whole periods of a sine, e.g. a quasi-static Carding record at 0.1 Hz),
  compared sample by sample: the record that carries friction's hysteresis (its shape, not only
  its first harmonic as ``carding`` does).

Every CSV airspring writes is a record as it is: ``airspring stiffness --csv`` (``pipe,
frequency_hz,magnitude_n_per_m,phase_deg``), ``transmissibility --csv``, ``step --csv``
(``pipe,time_s,x_m,ps_pa,pr_pa``), ``carding --csv`` (``pipe,height_m,force_n``). A ``pipe`` column
splits a file into one record per pipe. What a table cannot hold is given in comment lines above
the header, ``# amplitude = 5 mm``, ``# frequency = 1 Hz`` (Carding), ``# size = 10 mm`` (step),
``# noise_magnitude = 0.01`` (relative), ``# noise_phase = 0.5 deg``, ``# noise = 0.1 mm`` (step),
``# noise_force = 0.5 N`` (loop).
A phase is in degrees unless its header says ``[rad]``.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..io.files import MAX_CSV_BYTES, read_csv_table, read_text
from ..units import to_si

__all__ = ["FrequencyRecord", "StepRecord", "ModalRecord", "LoopRecord", "RECORD_KINDS", "parse_record_spec",
           "read_record", "read_records", "loop_phase", "harmonic_fit", "h1_estimate"]

#: Record kinds on the command line (``KIND:PATH`` or ``KIND@PIPE:PATH``), with what each file holds.
RECORD_KINDS = {
    "stiffness": "frequency, magnitude [N/m], phase [deg] (or real, imag) of the stiffness rig",
    "stiffness-series": "time, displacement, force of the stiffness rig (stepped sine with a frequency column, or a sweep)",
    "step": "time, x (mass displacement) and optionally ps, pr (absolute pressures) of the mass rig",
    "transmissibility": "frequency, magnitude [-], phase [deg] (or real, imag) of the mass rig",
    "transmissibility-series": "time, base, mass displacements of the mass rig",
    "carding": "height, force over one period of the stiffness rig (# frequency = 1 Hz)",
    "modes": "pipe, frequency [Hz] (f_n), damping (xi) of the mass rig",
    "loop": "height, force (optionally time) over whole periods of a sine on the stiffness rig, compared sample "
            "by sample (# frequency = 0.1 Hz)",
}

#: Metadata keys of comment lines and their kinds of quantity.
_META = {"amplitude": "length", "frequency": "frequency", "size": "length", "rise_time": "time",
         "noise_magnitude": "dimensionless", "noise_phase": "deg", "noise": "length", "noise_force": "force"}


@dataclass(frozen=True, eq=False)
class FrequencyRecord:
    """A measured frequency response at one amplitude.

    Attributes
    ----------
    kind : {"stiffness", "transmissibility"}
    frequency : ndarray
        [Hz].
    response : ndarray, complex
        ``k = -F1/Z1`` [N/m] or ``X1/Y1`` [-].
    amplitude : float or None
        Excitation amplitude [m]: the height on the stiffness rig, the base on the mass rig;
        None: not known (the linear model only).
    pipe : str or None
        The pipe it was measured with (None: the config's only pipe).
    source : str
        The file (and how it was read), for messages and reports.
    noise : dict
        Given noise, ``{"magnitude": relative, "phase": [rad]}``; absent keys are estimated.
    """

    kind: str
    frequency: np.ndarray
    response: np.ndarray
    amplitude: float | None = None
    pipe: str | None = None
    source: str = ""
    noise: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        f = np.asarray(self.frequency, float)
        k = np.asarray(self.response, complex)
        if f.shape != k.shape or f.ndim != 1 or f.size == 0:
            raise InputError(f"{self.source}: frequency and response must be 1-D of one length, got {f.shape}, {k.shape}")
        if np.any(f <= 0) or np.any(np.abs(k) == 0) or not np.all(np.isfinite(k)):
            raise InputError(f"{self.source}: frequencies must be > 0 and responses finite and non-zero")
        object.__setattr__(self, "frequency", f)
        object.__setattr__(self, "response", k)

    @property
    def rig(self) -> str:
        """``"stiffness"`` or ``"mass"``."""
        return "stiffness" if self.kind == "stiffness" else "mass"


@dataclass(frozen=True, eq=False)
class StepRecord:
    """A measured step response of the mass rig from rest.

    Attributes
    ----------
    time : ndarray
        [s] from the step (the first sample at 0).
    x : ndarray
        Mass displacement [m] from the static height.
    size : float
        Base step [m].
    rise_time : float
        Ramp time of the step [s].
    pressures : dict of str -> ndarray
        ``"ps"``, ``"pr"``: absolute pressures [Pa] where measured.
    pipe, source, noise
        As for :class:`FrequencyRecord`; ``noise`` may hold ``"x"`` [m].
    """

    time: np.ndarray
    x: np.ndarray
    size: float
    rise_time: float = 0.0
    pressures: dict = field(default_factory=dict)
    pipe: str | None = None
    source: str = ""
    noise: dict = field(default_factory=dict)
    kind: str = "step"

    def __post_init__(self) -> None:
        t = np.asarray(self.time, float)
        if t.ndim != 1 or t.size < 3 or np.any(np.diff(t) <= 0) or t[0] < 0:
            raise InputError(f"{self.source}: time must increase from >= 0 s over at least 3 samples")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "x", np.asarray(self.x, float))

    @property
    def rig(self) -> str:
        return "mass"


@dataclass(frozen=True, eq=False)
class ModalRecord:
    """A measured mode of the mass rig: f_n [Hz] and xi [-] with one pipe."""

    natural_frequency: float
    damping_ratio: float
    pipe: str | None = None
    source: str = ""
    noise: dict = field(default_factory=dict)
    kind: str = "modes"

    def __post_init__(self) -> None:
        where = f"{self.source}: " if self.source else ""
        if not self.natural_frequency > 0:
            raise InputError(f"{where}natural_frequency = {self.natural_frequency!r} Hz: must be > 0")
        if not 0 < self.damping_ratio < 1:
            raise InputError(f"{where}damping_ratio = {self.damping_ratio!r}: must be in (0, 1) (an underdamped mode)")

    @property
    def rig(self) -> str:
        return "mass"


@dataclass(frozen=True, eq=False)
class LoopRecord:
    """A measured force-height loop of the stiffness rig under ``z = z0 + a sin(phase)``.

    Attributes
    ----------
    height : ndarray
        Spring height [m] per sample.
    force : ndarray
        Spring force [N] per sample (the rig's force signal, as ``airspring carding`` writes it).
    phase : ndarray
        The sine's phase [rad] in [0, 2 pi) of each sample, from the height's first harmonic
        (:func:`loop_phase`): the model is compared at these phases of its periodic steady state.
    frequency : float
        [Hz].
    amplitude : float
        a [m] (the height's first harmonic, or the file's ``# amplitude``).
    pipe, source
        As for :class:`FrequencyRecord`.
    noise : dict
        ``{"force": [N]}`` where given (``# noise_force = 0.5 N``), else estimated.
    """

    height: np.ndarray
    force: np.ndarray
    phase: np.ndarray
    frequency: float
    amplitude: float
    pipe: str | None = None
    source: str = ""
    noise: dict = field(default_factory=dict)
    kind: str = "loop"

    def __post_init__(self) -> None:
        h, F, ph = (np.asarray(a, float) for a in (self.height, self.force, self.phase))
        if not (h.shape == F.shape == ph.shape) or h.ndim != 1 or h.size < 8:
            raise InputError(f"{self.source}: height, force and phase must be 1-D of one length >= 8, got "
                             f"{h.shape}, {F.shape}, {ph.shape}")
        if not (self.frequency > 0 and self.amplitude > 0):
            raise InputError(f"{self.source}: frequency = {self.frequency!r} Hz and amplitude = {self.amplitude!r} m "
                             "must be > 0")
        object.__setattr__(self, "height", h)
        object.__setattr__(self, "force", F)
        object.__setattr__(self, "phase", np.mod(ph, 2 * np.pi))

    @property
    def rig(self) -> str:
        return "stiffness"


def loop_phase(height, frequency: float, time=None) -> tuple[np.ndarray, float]:
    """The sine's phase [rad] of each sample of a loop, and its amplitude a [m].

    The samples are at ``theta_k = 2 pi f t_k`` (with a time column) or, without, one period
    sampled uniformly from its first row (``theta_k = 2 pi k / N``, endpoint excluded, as
    ``airspring carding --csv`` writes). The height is fitted by least squares with
    ``z0 + Re(c exp(j theta))``; ``z - z0 = |c| sin(theta + phi)`` with ``phi = arg(c) + pi/2``,
    so the sample's phase is ``theta_k + phi``.
    """
    h = np.asarray(height, float)
    theta = 2 * np.pi * np.arange(h.size) / h.size if time is None else 2 * np.pi * frequency * np.asarray(time, float)
    M = np.column_stack([np.ones_like(theta), np.cos(theta), np.sin(theta)])
    coef, *_ = np.linalg.lstsq(M, h, rcond=None)
    c = coef[1] - 1j * coef[2]
    return np.mod(theta + np.angle(c) + np.pi / 2, 2 * np.pi), float(abs(c))


# --- reading ----------------------------------------------------------------------------------
def parse_record_spec(text: str) -> tuple[str, str | None, str]:
    """``KIND:PATH`` or ``KIND@PIPE:PATH`` -> (kind, pipe or None, path)."""
    head, sep, path = text.partition(":")
    kind, _, pipe = head.partition("@")
    if not sep or not path or kind not in RECORD_KINDS:
        raise InputError(f"record {text!r}: write KIND:PATH or KIND@PIPE:PATH with KIND one of "
                         f"{', '.join(RECORD_KINDS)}")
    if "@" in head and not pipe.strip():
        raise InputError(f"record {text!r}: empty pipe name after '@'")
    return kind, (pipe.strip() or None), path


def _metadata(text: str, src: str) -> dict:
    out = {}
    for n, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s.startswith("#"):
            if s:
                break
            continue
        m = re.match(r"#\s*([a-z_]+)\s*[=:]\s*(.+?)\s*$", s, re.IGNORECASE)
        if m and m.group(1).lower() in _META:
            key = m.group(1).lower()
            try:
                out[key] = to_si(m.group(2).strip().strip('"'), _META[key], name=key)
            except InputError as exc:
                raise InputError(f"{src!r}: line {n}, {key} = {m.group(2)!r}: {exc}") from None
    return out


def _text_column(text: str, word: str, lines: np.ndarray) -> np.ndarray | None:
    """The cells of the column whose header starts with ``word`` (e.g. ``pipe``) at ``lines``."""
    rows = dict(enumerate(csv.reader(io.StringIO(text, newline="")), start=1))
    header = None
    for n, r in rows.items():
        if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#"):
            header = [h.strip().lower() for h in r]
            break
    if header is None:
        return None
    hits = [j for j, h in enumerate(header) if re.match(rf"{word}\b|{word}_", h) or h == word]
    if not hits:
        return None
    j = hits[0]
    return np.array([rows[n][j].strip() if j < len(rows[n]) else "" for n in lines], dtype=object)


def _split_by_pipe(text, table, pipe, src):
    """Row masks per pipe: [(pipe, mask)]; one (pipe, all rows) without a pipe column."""
    names = _text_column(text, "pipe", table.lines)
    if names is None:
        return [(pipe, np.ones(table.lines.size, bool))]
    present = list(dict.fromkeys(names))
    if pipe is not None:
        if pipe not in present:
            raise InputError(f"{src!r}: no rows of pipe {pipe!r}; the file's pipes: {', '.join(present)}")
        return [(pipe, names == pipe)]
    return [(p, names == p) for p in present]


def _complex_columns(path, mag_kind):
    """Frequency and the complex response from magnitude/phase or real/imag columns."""
    try:
        t = read_csv_table(path, {"frequency": "frequency", "magnitude": mag_kind, "phase": "deg"})
        return t, t.si["frequency"], t.si["magnitude"] * np.exp(1j * np.radians(t.si["phase"]))
    except InputError as first:
        if "no 'magnitude' column" not in str(first) and "no 'phase' column" not in str(first):
            raise
        try:
            t = read_csv_table(path, {"frequency": "frequency", "real": mag_kind, "imag": mag_kind})
        except InputError:
            raise first from None
        return t, t.si["frequency"], t.si["real"] + 1j * t.si["imag"]


def _noise(meta, time_series=False) -> dict:
    if time_series:
        return {"x": meta["noise"]} if "noise" in meta else {}
    out = {}
    if "noise_magnitude" in meta:
        out["magnitude"] = meta["noise_magnitude"]
    if "noise_phase" in meta:
        out["phase"] = float(np.radians(meta["noise_phase"]))
    return out


def read_record(kind: str, path: str, pipe: str | None = None) -> list:
    """The records of one file (one per pipe when it has a ``pipe`` column).

    Parameters
    ----------
    kind : str
        One of :data:`RECORD_KINDS`.
    path : str
    pipe : str or None
        Keep only this pipe's rows, and label the record(s) with it.

    Raises
    ------
    InputError
        Naming the file, and the line and column where there is one.
    """
    if kind not in RECORD_KINDS:
        raise InputError(f"record kind {kind!r}: one of {', '.join(RECORD_KINDS)}")
    src = str(path)
    text = read_text(path, limit=MAX_CSV_BYTES, label=repr(src))
    meta = _metadata(text, src)
    label = f"{kind}:{src}"
    out = []
    if kind in ("stiffness", "transmissibility"):
        table, f, k = _complex_columns(path, "stiffness" if kind == "stiffness" else "dimensionless")
        for p, m in _split_by_pipe(text, table, pipe, src):
            _positive(table, "frequency", m)
            out.append(FrequencyRecord(kind, f[m], k[m], meta.get("amplitude"), p, label + (f"@{p}" if p else ""),
                                       _noise(meta)))
    elif kind in ("stiffness-series", "transmissibility-series"):
        stiff = kind == "stiffness-series"
        cols = {"time": "time", "displacement": "length", "force": "force"} if stiff else \
            {"time": "time", "base": "length", "mass": "length"}
        table = read_csv_table(path, cols, min_rows=8)
        freq = _optional_frequency(path, table)
        a, b = (("displacement", "force") if stiff else ("base", "mass"))
        for p, m in _split_by_pipe(text, table, pipe, src):
            t, u, y = table.si["time"][m], table.si[a][m], table.si[b][m]
            _increasing(table, m)
            if freq is not None:
                fr, U, Y = harmonic_fit(t, u, y, freq[m])
            else:
                fr, U, Y = h1_estimate(t, u, y)
            resp = -Y / U if stiff else Y / U
            amp = float(np.median(np.abs(U)))
            out.append(FrequencyRecord("stiffness" if stiff else "transmissibility", fr, resp,
                                       meta.get("amplitude", amp), p, label + (f"@{p}" if p else ""), _noise(meta)))
    elif kind == "carding":
        table = read_csv_table(path, {"height": "length", "force": "force"}, min_rows=16)
        freq = _optional_frequency(path, table)
        for p, m in _split_by_pipe(text, table, pipe, src):
            fs = freq[m] if freq is not None else np.full(int(m.sum()), meta.get("frequency", 1.0))
            H, F = table.si["height"][m], table.si["force"][m]
            fr, ks, amps = [], [], []
            for fv in dict.fromkeys(fs.tolist()):
                sel = fs == fv
                from ..solvers.steady import first_harmonic

                Z1, F1 = first_harmonic(H[sel]), first_harmonic(F[sel])
                fr.append(fv)
                ks.append(-F1 / Z1)
                amps.append(abs(Z1))
            out.append(FrequencyRecord("stiffness", np.array(fr), np.array(ks), meta.get("amplitude", float(np.median(amps))),
                                       p, label + (f"@{p}" if p else ""), _noise(meta)))
    elif kind == "loop":
        table = read_csv_table(path, {"height": "length", "force": "force"}, min_rows=8)
        freq = _optional_frequency(path, table)
        try:
            ttable = read_csv_table(path, {"time": "time"}, min_rows=8)
            time = ttable.si["time"]
        except InputError as exc:
            if "no 'time' column" not in str(exc):
                raise
            time = None
        if freq is None and "frequency" not in meta:
            raise InputError(f"{src!r}: a loop record needs its frequency: a '# frequency = 0.1 Hz' line above the "
                             "header, or a frequency column")
        for p, m in _split_by_pipe(text, table, pipe, src):
            fs = freq[m] if freq is not None else np.full(int(m.sum()), meta["frequency"])
            for fv in dict.fromkeys(fs.tolist()):
                sel = np.flatnonzero(m)[fs == fv]
                if time is not None:
                    _increasing(ttable, np.isin(np.arange(m.size), sel))
                H, F = table.si["height"][sel], table.si["force"][sel]
                ph, amp = loop_phase(H, fv, None if time is None else time[sel])
                tag = (f"@{p}" if p else "") + (f" at {fv:.6g} Hz" if freq is not None else "")
                out.append(LoopRecord(H, F, ph, float(fv), meta.get("amplitude", amp), p, label + tag,
                                      {"force": meta["noise_force"]} if "noise_force" in meta else {}))
    elif kind == "step":
        table = read_csv_table(path, {"time": "time", "x": "length"}, min_rows=3)
        extra = {}
        for w in ("ps", "pr", "base"):
            try:
                extra[w] = read_csv_table(path, {w: "pressure" if w != "base" else "length"}).si[w]
            except InputError:
                pass
        for p, m in _split_by_pipe(text, table, pipe, src):
            _increasing(table, m)
            size = meta.get("size", float(extra["base"][m][-1]) if "base" in extra else 10e-3)
            pres = {w: extra[w][m] for w in ("ps", "pr") if w in extra and np.all(np.isfinite(extra[w][m]))}
            out.append(StepRecord(table.si["time"][m], table.si["x"][m], size, meta.get("rise_time", 0.0), pres, p,
                                  label + (f"@{p}" if p else ""), _noise(meta, True)))
    else:  # modes
        table = read_csv_table(path, {"frequency": "frequency", "damping": "dimensionless"})
        names = _text_column(text, "pipe", table.lines)
        for i in range(table.lines.size):
            p = None if names is None else names[i]
            if pipe is not None and p not in (None, pipe):
                continue
            out.append(ModalRecord(float(table.si["frequency"][i]), float(table.si["damping"][i]), p or pipe,
                                   f"{label}: line {table.lines[i]}"))
    if not out:
        raise InputError(f"{src!r}: no rows of pipe {pipe!r}")
    return out


def read_records(specs) -> list:
    """Records from ``KIND:PATH`` / ``KIND@PIPE:PATH`` strings (:func:`parse_record_spec`)."""
    out = []
    for spec in specs:
        kind, pipe, path = parse_record_spec(spec)
        out.extend(read_record(kind, path, pipe))
    return out


def _positive(table, word, mask) -> None:
    bad = np.flatnonzero(mask & (table.raw[word] <= 0))
    if bad.size:
        i = bad[0]
        raise InputError(f"{table.source!r}: line {table.lines[i]}, column {table.headers[word]!r} = "
                         f"{table.raw[word][i]:.6g}: must be > 0")


def _increasing(table, mask) -> None:
    t = table.si["time"]
    idx = np.flatnonzero(mask)
    bad = np.flatnonzero(np.diff(t[idx]) <= 0)
    if bad.size:
        i = idx[bad[0] + 1]
        raise InputError(f"{table.source!r}: line {table.lines[i]}, column {table.headers['time']!r} = "
                         f"{table.raw['time'][i]:.6g}: times must increase")


def _optional_frequency(path, table) -> np.ndarray | None:
    try:
        ft = read_csv_table(path, {"frequency": "frequency"}, min_rows=1)
    except InputError as exc:
        if "no 'frequency' column" in str(exc):
            return None
        raise
    _positive(ft, "frequency", np.ones(ft.lines.size, bool))
    return ft.si["frequency"]


# --- frequency responses from time series -------------------------------------------------------
def harmonic_fit(t, u, y, frequency, *, settle: float = 0.25):
    """First harmonics per dwell of a stepped sine.

    Each run of equal ``frequency`` is a dwell; its first ``settle`` fraction (transients) is
    dropped and ``u``, ``y`` are fitted by least squares with ``c0 + Re(c exp(j w t))``.

    Returns
    -------
    (frequency [Hz], U, Y) : ndarrays, the complex amplitudes per dwell.
    """
    t, u, y, fr = (np.asarray(a, float) for a in (t, u, y, frequency))
    edges = np.flatnonzero(np.diff(fr) != 0) + 1
    starts, ends = np.r_[0, edges], np.r_[edges, fr.size]
    F, U, Y = [], [], []
    for a, b in zip(starts, ends):
        a0 = a + int(settle * (b - a))
        if b - a0 < 4:
            raise InputError(f"dwell at {fr[a]:.6g} Hz: {b - a} samples; need at least 6 per dwell")
        w = 2 * np.pi * fr[a]
        tt = t[a0:b]
        M = np.column_stack([np.ones_like(tt), np.cos(w * tt), np.sin(w * tt)])
        cu, *_ = np.linalg.lstsq(M, u[a0:b], rcond=None)
        cy, *_ = np.linalg.lstsq(M, y[a0:b], rcond=None)
        F.append(fr[a])
        U.append(cu[1] - 1j * cu[2])
        Y.append(cy[1] - 1j * cy[2])
    return np.array(F), np.array(U), np.array(Y)


def h1_estimate(t, u, y, *, coherence: float = 0.9):
    """The H1 estimate ``S_uy / S_uu`` of a swept record (Welch, Hann windows, 8 segments),
    at the bins where the coherence is above ``coherence``; returned as (frequency, U, Y) with
    ``U`` the input's amplitude and ``Y = H U``."""
    from scipy import signal

    t, u, y = (np.asarray(a, float) for a in (t, u, y))
    dt = np.diff(t)
    if np.max(np.abs(dt / dt.mean() - 1.0)) > 1e-3:
        raise InputError("a swept series needs uniform time steps (or give a frequency column for a stepped sine)")
    fs = 1.0 / dt.mean()
    n = max(16, t.size // 8)
    f, Suu = signal.welch(u - u.mean(), fs, nperseg=n)
    _, Suy = signal.csd(u - u.mean(), y - y.mean(), fs, nperseg=n)
    _, Syy = signal.welch(y - y.mean(), fs, nperseg=n)
    with np.errstate(all="ignore"):
        coh = np.abs(Suy) ** 2 / (Suu * Syy)
    keep = (f > 0) & np.isfinite(coh) & (coh > coherence)
    if not np.any(keep):
        raise InputError(f"the swept series has no frequency with coherence above {coherence}")
    # csd gives conj(U) Y; the response is Y / U
    H = Suy[keep] / Suu[keep]
    U = np.sqrt(2 * Suu[keep] * (f[1] - f[0])) + 0j
    return f[keep], U, H * U
