"""Where a run leaves the model's validity: pipe-flow regime and the spring's stroke.

The paper's pipe law assumes laminar (Re < 2300), slow (Ma < 0.3) flow and never checks it
(MODEL_NOTES 4); airspring computes both along every run where the pipe's diameter is known, and
checks the spring height against its stroke.

A finding is a :class:`ValidityNote` (its kind, the worst value, the limit, and where: the run and
the time or frequency of the worst value). Notes of many runs or points are gathered per run and
kind (:func:`gather`, what a result carries) or per kind alone (:func:`gather` with
``by_run=False``, what is issued as one :class:`~airspring.errors.ValidityWarning` a kind,
:func:`warn`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ValidityWarning
from ..physics.flow import INCOMPRESSIBLE_MACH_LIMIT, LAMINAR_REYNOLDS_LIMIT, mach_number, reynolds_number

__all__ = ["ValidityNote", "KINDS", "flow_numbers", "validity_notes", "gather", "warn", "warning_lines",
           "notes_to_dicts", "out_of_range", "reraise_out_of_range"]

#: Kinds of notes, in the order they are reported.
KINDS = ("reynolds", "mach", "stroke")


@dataclass(frozen=True)
class ValidityNote:
    """One way a run left the model's validity.

    Attributes
    ----------
    kind : {"reynolds", "mach", "stroke"}
    value : float
        The worst value: the largest Reynolds or Mach number [-], or for the stroke the spring
        height furthest outside it [m].
    limit : float
        The limit crossed: 2300, 0.3, or the stroke's end crossed [m].
    run : str
        The run (pipe) where the worst value is.
    at : str
        Where in that run: ``"t = 0.0123 s"``, ``"2.5 Hz"`` (or both, or empty).
    count : int
        Runs or points gathered into this note that left the validity the same way.
    span : (float, float) or None
        Stroke notes: the lowest and highest spring height of the runs gathered [m].
    stroke : (float, float) or None
        Stroke notes: the stroke [m].
    """

    kind: str
    value: float
    limit: float
    run: str
    at: str = ""
    count: int = 1
    span: tuple | None = None
    stroke: tuple | None = None

    @property
    def excess(self) -> float:
        """How far outside: the ratio value/limit (flow) or the distance beyond the stroke [m]."""
        if self.kind == "stroke":
            return abs(self.value - self.limit)
        return self.value / self.limit

    @property
    def where(self) -> str:
        """``run 'pipe' at 2.5 Hz`` (and how many more runs or points, when gathered)."""
        w = f"in run {self.run!r}" + (f" at {self.at}" if self.at else "")
        if self.count > 1:
            w += f" (the worst of {self.count} runs)"
        return w

    @property
    def message(self) -> str:
        if self.kind == "reynolds":
            return (f"pipe flow leaves the laminar model: Reynolds number up to {self.value:.0f} "
                    f"(> {self.limit:.0f}) {self.where}")
        if self.kind == "mach":
            return (f"pipe flow leaves the incompressible model: Mach number up to {self.value:.3f} "
                    f"(> {self.limit}) {self.where}")
        (zmin, zmax), (lo, hi) = self.span, self.stroke
        return (f"spring height leaves the stroke: z from {zmin * 1e3:.2f} mm to {zmax * 1e3:.2f} mm, "
                f"stroke is [{lo * 1e3:.1f} mm, {hi * 1e3:.1f} mm] {self.where}")

    def __str__(self) -> str:
        return self.message

    def to_dict(self) -> dict:
        """JSON-ready: ``kind, value, limit, run, at, count, message``."""
        return {"kind": self.kind, "value": float(self.value), "limit": float(self.limit), "run": self.run,
                "at": self.at, "count": int(self.count), "message": self.message}


def flow_numbers(suspension, mass_flow, ps, pr):
    """Reynolds and Mach numbers of the pipe flow ``mass_flow`` [kg/s] between absolute pressures
    ``ps``, ``pr`` [Pa]; ``(None, None)`` when the pipe's diameter is unknown (or no pipe)."""
    pipe = suspension.pipe
    if pipe is None or pipe.diameter is None:
        return None, None
    gas = suspension.gas
    with np.errstate(over="ignore", invalid="ignore"):
        re = reynolds_number(mass_flow, pipe.diameter, gas.mu)
        ma = mach_number(mass_flow, pipe.diameter, 0.5 * (ps + pr), gas.RT, gas.gamma)
    return re, ma


def _at(t, k, at: str) -> str:
    parts = [at] if at else []
    if t is not None and np.size(t) > k:
        parts.append(f"t = {float(np.asarray(t)[k]):.4g} s")
    return ", ".join(parts)


def _worst(values):
    """Index and value of the largest finite entry, or (None, nan)."""
    v = np.asarray(values, float).ravel()
    ok = np.isfinite(v)
    if not ok.any():
        return None, math.nan
    k = int(np.argmax(np.where(ok, v, -np.inf)))
    return k, float(v[k])


def validity_notes(name: str, spring, z, reynolds=None, mach=None, *, t=None, at: str = "") -> list[ValidityNote]:
    """Where a run leaves the model's validity: laminar (Re <= 2300) and slow (Ma <= 0.3) pipe
    flow (MODEL_NOTES 4), and the spring's stroke.

    Parameters
    ----------
    name : str
        The run.
    spring : AirSpring
    z : array_like
        Spring heights of the run [m].
    reynolds, mach : array_like or None
        Along the run (None: unknown).
    t : array_like, optional
        The times of the samples [s] (to say when the worst value is).
    at : str
        Where the run is (e.g. ``"2.5 Hz"``).
    """
    notes = []
    for kind, values, limit in (("reynolds", reynolds, LAMINAR_REYNOLDS_LIMIT),
                                ("mach", mach, INCOMPRESSIBLE_MACH_LIMIT)):
        if values is None or not np.size(values):
            continue
        k, worst = _worst(values)
        if k is not None and worst > limit:
            notes.append(ValidityNote(kind, worst, limit, name, _at(t, k, at)))
    lo, hi = spring.stroke
    z = np.asarray(z, float)
    if z.size:
        kmin, kmax = int(np.argmin(z)), int(np.argmax(z))
        zmin, zmax = float(z[kmin]), float(z[kmax])
        if zmin < lo or zmax > hi:
            low = (lo - zmin) >= (zmax - hi)
            k, value, limit = (kmin, zmin, lo) if low else (kmax, zmax, hi)
            notes.append(ValidityNote("stroke", value, limit, name, _at(t, k, at), span=(zmin, zmax),
                                      stroke=(lo, hi)))
    return notes


def gather(notes, *, by_run: bool = True) -> list[ValidityNote]:
    """One note per run and kind (``by_run=False``: per kind), the worst kept, counts summed and
    stroke spans joined; in the order of :data:`KINDS`, then of the runs' first appearance."""
    out: dict = {}
    for n in notes:
        key = (n.kind, n.run) if by_run else n.kind
        old = out.get(key)
        if old is None:
            out[key] = n
            continue
        best = n if n.excess > old.excess else old
        span = None if n.span is None else (min(n.span[0], old.span[0]), max(n.span[1], old.span[1]))
        out[key] = replace(best, count=old.count + n.count, span=span)
    return sorted(out.values(), key=lambda n: KINDS.index(n.kind) if n.kind in KINDS else len(KINDS))


def warn(notes, stacklevel: int = 2) -> None:
    """Issue one :class:`ValidityWarning` a kind: the worst of ``notes`` and where."""
    for n in gather(notes, by_run=False):
        warnings.warn(n.message, ValidityWarning, stacklevel=stacklevel + 1)


def warning_lines(notes) -> list[str]:
    """The lines a text output or report starts with when ``notes`` is not empty: one per kind."""
    return [f"WARNING: computed outside the model's validity: {n.message}" for n in gather(notes, by_run=False)]


def notes_to_dicts(notes, run: str | None = None) -> list[dict]:
    """``notes`` (of ``run`` only, if given) as JSON-ready dicts."""
    return [n.to_dict() for n in notes if run is None or n.run == run]


def _mm(x: float) -> str:
    return f"{x * 1e3:.2f} mm" if math.isfinite(x) else "inf"


def out_of_range(cause: str, remedy: str, height: float, spring_range, *, pipe: str | None = None,
                 time: float | None = None) -> str:
    """The message of an input that drives the spring out of the physical range of its laws:
    ``"{cause} drives the spring height to 12.00 mm (pipe 'a', t = 0.1 s), outside the physical
    range [55.67 mm, 217.92 mm] of the spring laws: {remedy}"``."""
    where = ", ".join(([f"pipe {pipe!r}"] if pipe is not None else [])
                      + ([f"t = {time:.4g} s"] if time is not None else []))
    lo, hi = spring_range
    return (f"{cause} drives the spring height to {_mm(height)}{f' ({where})' if where else ''}, outside the "
            f"physical range [{_mm(lo)}, {_mm(hi)}] of the spring laws (volume or area would be <= 0): {remedy}")


def reraise_out_of_range(exc, cause: str, remedy: str):
    """A :class:`~airspring.errors.SimulationError` saying that ``cause`` (e.g. ``"amplitude
    60 mm at 2.5 Hz"``) drove the spring out of range, if ``exc`` is such a failure of the
    solver; else ``exc`` itself."""
    info = getattr(exc, "outside", None)
    if info is None:
        return exc
    from ..errors import SimulationError

    err = SimulationError(out_of_range(cause, remedy, info["height"], info["range"], pipe=info["pipe"],
                                       time=info["time"]))
    err.outside = info
    return err
