"""The ``adams`` target: the static chart as an Adams Solver dataset holding one three-dimensional
``SPLINE`` statement, the form Adams' air springs interpolate.

Adams Car (and Adams Car Truck) air springs tabulate the spring force against the deflection from
the trim length and the trim load, stored in a 3-D SPLINE and read with ``AKISPL(deflection,
trim load, spline)`` (Akima in x, linear in z); Adams Chassis air-spring splines are the same: X
the deflection (X = 0 at the trim position), Y the force, Z the trim load, and each Z must equal
the Y at X = 0. The SPLINE statement's family-of-curves form is
``SPLINE/id, X=x1,...,xn, Y=z1,y11,...,y1n, Y=z2,y21,...`` with at least four increasing x and
increasing z (docs/guide/export.md cites the pages).

Written here: X = z0 - z, the compression from the design (trim) height [mm], increasing; one
curve per charge pressure with Z its trim load (the force at X = 0) [N]; Y the force [N];
``LINEAR_EXTRAPOLATE``; ``UNITS/FORCE=NEWTON, MASS=KILOGRAM, LENGTH=MILLIMETER, TIME=SECOND``.
Lines start with ``,`` when they continue a statement, ``!`` for comments, and stay within 80
characters.
"""

from __future__ import annotations

from pathlib import Path

from ..io.files import atomic_write
from .chart import static_chart

__all__ = ["write", "SUFFIX", "SPLINE_ID", "spline_text"]

SUFFIX = ".adm"
#: The SPLINE's id.
SPLINE_ID = 1
_WIDTH = 78


def _values(label: str, values) -> list[str]:
    """``, LABEL=v1, v2, ...`` wrapped into continuation lines within the width."""
    lines, line = [], f", {label}="
    first = True
    for v in values:
        cell = f"{float(v):.9g}"
        piece = cell if first else f", {cell}"
        if len(line) + len(piece) > _WIDTH:
            lines.append(line)
            line = f", {cell}"
        else:
            line += piece
        first = False
    lines.append(line)
    return lines


def spline_text(chart, spline_id: int = SPLINE_ID) -> str:
    """The dataset text of a :class:`~airspring.export.chart.StaticChart`."""
    x = (chart.design_height - chart.height[::-1]) * 1e3  # compression [mm], increasing
    force = chart.force[::-1]
    trim = chart.trim_load
    out = [f"airspring export --to adams: {chart.title}"[:80],
           "!",
           f"! SPLINE/{spline_id}: air spring force [N] (Y, > 0 pushes the ends apart) against",
           "! the deflection from the trim height X = z0 - z [mm] (compression positive;",
           f"! z0 = {chart.design_height * 1e3:.6g} mm) and the",
           "! trim load Z [N] (the force at X = 0 of each curve). Each curve: the air sealed",
           "! at one gauge pressure at z0, compressed by the chamber law at rest:",
           *[f"!   Z = {t:.9g} N: charged at {p:.9g} Pa (gauge)" for t, p in zip(trim, chart.charge_pressure)],
           f"! chamber law '{chart.chamber_law}'; "
           + (f"spring and reservoir ({chart.reservoir_volume * 1e3:.6g} L) equalized" if chart.reservoir_volume > 0
              else "the spring alone"),
           "! Use: force = AKISPL(OffsetCalc - DM(I,J), trimLoad, spline)",
           f"! linear interpolation between the rows is within {chart.linear_error:.2g} of the force",
           "!",
           "UNITS/FORCE=NEWTON, MASS=KILOGRAM, LENGTH=MILLIMETER, TIME=SECOND",
           "!",
           f"SPLINE/{spline_id}"]
    out += _values("X", x)
    for j, t in enumerate(trim):
        out += _values("Y", [t, *force[:, j]])
    out += [", LINEAR_EXTRAPOLATE", "!", "END"]
    return "\n".join(out) + "\n"


def write(suspension, out, *, heights=None, pressures=None, spring_only: bool = False,
          title: str = "airspring") -> list[Path]:
    """Write the static chart of ``suspension`` (:func:`~airspring.export.chart.static_chart`) to
    ``out`` as an Adams Solver dataset with its SPLINE; returns ``[out]``."""
    text = spline_text(static_chart(suspension, heights, pressures, spring_only=spring_only, title=title))
    with atomic_write(out) as fh:
        fh.write(text)
    return [Path(out)]
