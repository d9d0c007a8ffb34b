"""The message of an input that drives a spring out of the physical range of its laws (volume or
area <= 0), and the solver failure re-raised as one (:func:`out_of_range`,
:func:`reraise_out_of_range`; also public in :mod:`airspring.diagnostics.validity`)."""

from __future__ import annotations

import math

__all__ = ["out_of_range", "reraise_out_of_range"]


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
