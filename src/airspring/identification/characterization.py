"""Characterization of an air spring from measurements: A_s(z) and V_s(z) (Nieto et al. 2008, 2.1).

The paper characterizes the spring, without tank and pipe, by two tests over the stroke
(z = 0.09 ... 0.175 m), each repeated at several constant gauge pressures (2, 3 and 4 bar):

(a) **area test**: the spring is driven through the stroke at a constant gauge pressure ``p_g``
    and the force ``F`` on its ends is measured; the effective area is ``A_s = F / p_g``
    (:func:`effective_area`; gauge pressure, MODEL_NOTES 1);
(b) **volume test**: the spring is filled with water at a constant pressure and the volume
    ``V_s`` is measured at several heights.

Both are read from CSV files in long format (one row per measurement, a column giving the
pressure of the row; units in the headers), and fitted by least-squares polynomials in ``z`` of a
chosen degree (1 in the paper, which finds both curves close to linear and almost independent of
pressure). The fit pools all pressures; fits per pressure quantify how much the curves depend on
pressure. :func:`characterize` returns a :class:`CharacterizationResult` that gives the spring's
linear laws at a static height (``[spring]`` section of a config, :meth:`~CharacterizationResult.to_toml`)
or the full curves as a table (``spring.characterization = "table.csv"``,
:meth:`~CharacterizationResult.write_table_csv`).

CSV layout (``#`` lines are comments; columns are found by the first word of their header,
case-insensitive, in any order; extra columns are ignored; a header without a unit is SI)::

    height [mm],pressure [bar],force [N]        (area test; "area [cm^2]" may replace "force")
    height [mm],pressure [bar],volume [L]       (volume test)

The pressure column holds the gauge pressure of the test each row belongs to. Rows whose
pressures agree within ``pressure_tolerance`` (relative) belong to the same test, so measured
pressures that scatter about the set value are fine; the area of each row uses its own pressure.
"""

from __future__ import annotations

import csv
import math
import operator
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.polynomial import Polynomial

from ..model.components import AirSpring, SpringTable
from ..io.config import spring_to_toml
from ..errors import InputError
from ..io.files import atomic_write, header_unit_scale
from ..units import UNITS

__all__ = [
    "effective_area",
    "Measurement",
    "FitResiduals",
    "SpringPoint",
    "CharacterizationResult",
    "read_area_test",
    "read_volume_test",
    "characterize",
]

#: Static height used by :meth:`CharacterizationResult.to_toml` when inside the measured range [m]
#: (the paper's z0).
DEFAULT_HEIGHT = 0.130
#: Relative tolerance within which rows' pressures belong to the same test [-].
PRESSURE_TOLERANCE = 0.02
#: Points per test on which the per-pressure curves are compared [-].
_SPREAD_POINTS = 201

_EXAMPLE_UNITS = {"length": "mm", "pressure": "bar", "force": "N", "area": "cm^2", "volume": "L"}
#: Kind of quantity of the columns accepted in place of a wanted one.
_ALTERNATIVE_KINDS = {"area": "area"}


# -- the law ------------------------------------------------------------------------------------
def effective_area(force, gauge_pressure):
    """Effective area of an air spring from the area test: ``A_s = F / p_g`` (section 2.1).

    Parameters
    ----------
    force : float or array_like
        Force on the spring's ends at constant pressure [N].
    gauge_pressure : float or array_like
        Gauge pressure of the spring during the test [Pa], > 0.

    Returns
    -------
    float or ndarray
        A_s [m^2].
    """
    return np.asarray(force, float) / np.asarray(gauge_pressure, float)


# -- data ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Measurement:
    """One characterization test: a quantity against height at one or more gauge pressures.

    Parameters
    ----------
    source : str
        The file it was read from (for messages and reports).
    quantity : str
        ``"area"`` or ``"volume"``.
    height : ndarray
        Height z of each row [m].
    pressure : ndarray
        Gauge pressure of each row [Pa].
    value : ndarray
        A_s [m^2] or V_s [m^3] of each row.
    group : ndarray of int
        Index into ``pressures`` of each row's test.
    pressures : tuple of float
        Mean gauge pressure of each test [Pa], increasing.
    """

    source: str
    quantity: str
    height: np.ndarray
    pressure: np.ndarray
    value: np.ndarray
    group: np.ndarray
    pressures: tuple[float, ...]

    def __repr__(self) -> str:
        return (f"Measurement({self.quantity}, {self.source!r}, {self.height.size} rows at "
                f"{', '.join(_bar(p) for p in self.pressures)})")

    @property
    def range(self) -> tuple[float, float]:
        """(min, max) height measured [m]."""
        return float(self.height.min()), float(self.height.max())

    def rows(self, k: int) -> np.ndarray:
        """Boolean mask of the rows of the ``k``-th pressure."""
        return self.group == k

    @property
    def common_range(self) -> tuple[float, float]:
        """Heights [m] measured at every pressure (the whole range if they do not overlap)."""
        lo = max(float(self.height[self.rows(k)].min()) for k in range(len(self.pressures)))
        hi = min(float(self.height[self.rows(k)].max()) for k in range(len(self.pressures)))
        return (lo, hi) if lo < hi else self.range


@dataclass(frozen=True)
class FitResiduals:
    """Residuals of a fit, ``measured - fitted``, over all its points.

    Parameters
    ----------
    rms, max : float
        Root mean square and largest absolute residual [m^2 for areas, m^3 for volumes].
    rms_relative, max_relative : float
        The same relative to the fitted value [-].
    n_points : int
        Number of points.
    """

    rms: float
    max: float
    rms_relative: float
    max_relative: float
    n_points: int

    @classmethod
    def of(cls, measured: np.ndarray, fitted: np.ndarray) -> "FitResiduals":
        """Residuals of ``fitted`` against ``measured`` (same shape)."""
        r = np.asarray(measured, float) - np.asarray(fitted, float)
        rel = r / np.asarray(fitted, float)
        return cls(rms=float(np.sqrt(np.mean(r**2))), max=float(np.max(np.abs(r))),
                   rms_relative=float(np.sqrt(np.mean(rel**2))),
                   max_relative=float(np.max(np.abs(rel))), n_points=int(r.size))


@dataclass(frozen=True)
class SpringPoint:
    """The characterization at one height: the coefficients of the spring's linear laws.

    Parameters
    ----------
    height : float
        z0 [m].
    area : float
        A_s(z0) [m^2].
    area_slope : float
        lambda = dA_s/dz at z0 [m^2/m].
    volume : float
        V_s(z0) [m^3].
    volume_slope : float
        kappa = dV_s/dz at z0 [m^3/m].
    """

    height: float
    area: float
    area_slope: float
    volume: float
    volume_slope: float


# -- reading ------------------------------------------------------------------------------------
def _first_word(header: str) -> str:
    m = re.match(r"\s*([a-z]+)", header, re.IGNORECASE)
    return m.group(1).lower() if m else ""


def _read_long_csv(path: str | Path, wanted: dict[str, str], alternatives: dict[str, str] | None = None):
    """Read the columns named by the first words in ``wanted`` (word -> kind of quantity).

    ``alternatives`` maps a wanted word to another word accepted in its place. Returns
    ``(columns, headers, raw, lines)``: SI arrays, the header text and the values as written, by
    word, and the line number in the file of each row.
    """
    src = str(path)
    try:
        with Path(path).open(newline="") as fh:
            lines = [(i + 1, r) for i, r in enumerate(csv.reader(fh))]
    except OSError as exc:
        raise InputError(f"{src!r}: cannot read ({exc.strerror})") from None
    rows = [(n, r) for n, r in lines if r and any(c.strip() for c in r)
            and not r[0].lstrip().startswith("#")]
    if not rows:
        raise InputError(f"{src!r}: no header line; expected e.g. "
                         f"{','.join(f'{w} [{_EXAMPLE_UNITS[k]}]' for w, k in wanted.items())}")
    header = [h.strip() for h in rows[0][1]]
    words = [_first_word(h) for h in header]
    index: dict[str, int] = {}
    for word in wanted:
        choices = [word] + ([alternatives[word]] if alternatives and word in alternatives else [])
        for w in choices:
            hits = [j for j, x in enumerate(words) if x == w]
            if len(hits) > 1:
                raise InputError(f"{src!r}: {len(hits)} columns start with {w!r} "
                                 f"({', '.join(repr(header[j]) for j in hits)}); give exactly one")
            if hits:
                index[w] = hits[0]
                break
        else:
            kind = wanted[word]
            alt = f" (or {alternatives[word]!r})" if alternatives and word in alternatives else ""
            raise InputError(f"{src!r}: no {word!r} column{alt}; expected a header such as "
                             f"'{word} [{_EXAMPLE_UNITS[kind]}]', found columns {header}")
    kinds = {w: wanted[w] if w in wanted else _ALTERNATIVE_KINDS[w] for w in index}
    scales = {}
    for w, j in index.items():
        kind = kinds[w]
        try:
            scales[w] = header_unit_scale(header[j], kind, src)
        except InputError:
            raise InputError(f"{src!r}: column {header[j]!r}: the unit is not a unit of {kind} "
                             f"(SI: {UNITS[kind]}); write e.g. '{w} [{_EXAMPLE_UNITS[kind]}]'") from None
    body = rows[1:]
    if not body:
        raise InputError(f"{src!r}: no data rows below the header")
    raw = {w: np.empty(len(body)) for w in index}
    for i, (n, r) in enumerate(body):
        for w, j in index.items():
            cell = r[j].strip() if j < len(r) else ""
            try:
                raw[w][i] = float(cell)
            except ValueError:
                raise InputError(f"{src!r}: line {n}, column {header[j]!r} = {cell!r}: "
                                 "expected a number") from None
            if not math.isfinite(raw[w][i]):
                raise InputError(f"{src!r}: line {n}, column {header[j]!r} = {cell!r}: must be finite")
    lines_of = np.array([n for n, _ in body])
    cols = {w: raw[w] * scales[w] for w in index}
    return cols, {w: header[j] for w, j in index.items()}, raw, lines_of


def _check_positive(src, header, raw, lines_of, why):
    bad = np.flatnonzero(raw <= 0)
    if bad.size:
        i = bad[0]
        raise InputError(f"{src!r}: line {lines_of[i]}, column {header!r} = {raw[i]:.6g}: "
                         f"must be > 0 ({why}); {bad.size} such row(s)")


def _group_pressures(p: np.ndarray, tolerance: float) -> tuple[np.ndarray, tuple[float, ...]]:
    order = np.argsort(p, kind="stable")
    group = np.empty(p.size, int)
    k, start = 0, p[order[0]]
    for i in order:
        if p[i] > start * (1 + tolerance):
            k, start = k + 1, p[i]
        group[i] = k
    pressures = tuple(float(p[group == g].mean()) for g in range(k + 1))
    return group, pressures


def _read_test(path, quantity, *, pressure_tolerance):
    src = str(path)
    _check_tolerance(pressure_tolerance)
    if quantity == "area":
        cols, headers, raw, lines_of = _read_long_csv(
            path, {"height": "length", "pressure": "pressure", "force": "force"}, {"force": "area"})
    else:
        cols, headers, raw, lines_of = _read_long_csv(
            path, {"height": "length", "pressure": "pressure", "volume": "volume"})
    _check_positive(src, headers["height"], raw["height"], lines_of, "a spring height")
    _check_positive(src, headers["pressure"], raw["pressure"], lines_of,
                    "the gauge pressure of the test" + ("; A_s = F / p_g" if quantity == "area" else ""))
    if quantity == "area":
        if "force" in cols:
            _check_positive(src, headers["force"], raw["force"], lines_of,
                            "the force with which the pressurized spring pushes on its ends")
            value = effective_area(cols["force"], cols["pressure"])
        else:
            _check_positive(src, headers["area"], raw["area"], lines_of, "an effective area")
            value = cols["area"]
    else:
        _check_positive(src, headers["volume"], raw["volume"], lines_of, "a volume")
        value = cols["volume"]
    group, pressures = _group_pressures(cols["pressure"], pressure_tolerance)
    return Measurement(source=src, quantity=quantity, height=cols["height"], pressure=cols["pressure"],
                       value=np.asarray(value, float), group=group, pressures=pressures)


def _check_tolerance(tol):
    if not (isinstance(tol, (int, float)) and 0 <= tol < 1):
        raise InputError(f"pressure_tolerance = {tol!r}: must be a number in [0, 1)")


def read_area_test(path: str | Path, *, pressure_tolerance: float = PRESSURE_TOLERANCE) -> Measurement:
    """Read the area test: force against height at constant gauge pressures.

    Parameters
    ----------
    path : str or Path
        CSV with columns ``height``, ``pressure`` (gauge) and ``force`` (or ``area``), units in
        the headers (``height [mm],pressure [bar],force [N]``).
    pressure_tolerance : float
        Rows whose pressures agree within this relative tolerance are one test [-].

    Returns
    -------
    Measurement
        ``value`` is A_s = F / p_g [m^2] of each row, with the row's own pressure.

    Raises
    ------
    InputError
        Naming the file, the line or column and what is expected.
    """
    return _read_test(path, "area", pressure_tolerance=pressure_tolerance)


def read_volume_test(path: str | Path, *, pressure_tolerance: float = PRESSURE_TOLERANCE) -> Measurement:
    """Read the volume test: volume against height at constant gauge pressures.

    Parameters
    ----------
    path : str or Path
        CSV with columns ``height``, ``pressure`` (gauge) and ``volume``, units in the headers
        (``height [mm],pressure [bar],volume [L]``).
    pressure_tolerance : float
        Rows whose pressures agree within this relative tolerance are one test [-].

    Returns
    -------
    Measurement
        ``value`` is V_s [m^3] of each row.

    Raises
    ------
    InputError
        Naming the file, the line or column and what is expected.
    """
    return _read_test(path, "volume", pressure_tolerance=pressure_tolerance)


# -- fitting ------------------------------------------------------------------------------------
def _check_degree(degree) -> int:
    if isinstance(degree, bool):
        raise InputError(f"degree = {degree!r}: must be an integer >= 0")
    try:
        d = operator.index(degree)
    except TypeError:
        raise InputError(f"degree = {degree!r}: must be an integer >= 0 (1 is the paper's linear fit)") from None
    if d < 0:
        raise InputError(f"degree = {d}: must be an integer >= 0 (1 is the paper's linear fit)")
    return d


def _fit(z: np.ndarray, y: np.ndarray, degree: int) -> Polynomial:
    return Polynomial.fit(z, y, degree)


def _fit_test(m: Measurement, degree: int):
    label = "effective area" if m.quantity == "area" else "volume"
    for k, p in enumerate(m.pressures):
        n = np.unique(m.height[m.rows(k)]).size
        if n < degree + 1:
            raise InputError(
                f"{m.source!r}: the {label} at pressure {p / 1e5:.6g} bar has {n} distinct height(s); "
                f"a polynomial of degree = {degree} needs at least {degree + 1} per pressure "
                "(lower the degree or measure more heights)")
    pooled = _fit(m.height, m.value, degree)
    z = np.linspace(*m.range, _SPREAD_POINTS)
    low = int(np.argmin(pooled(z)))
    if not pooled(z[low]) > 0:
        unit, scale = ("cm^2", 1e4) if m.quantity == "area" else ("L", 1e3)
        raise InputError(f"{m.source!r}: the degree-{degree} fit of the {label} gives "
                         f"{float(pooled(z[low])) * scale:.6g} {unit} at z = {z[low] * 1e3:.6g} mm: "
                         "it must stay > 0 over the measured heights (check the data and the degree)")
    per = {p: _fit(m.height[m.rows(k)], m.value[m.rows(k)], degree) for k, p in enumerate(m.pressures)}
    residuals = FitResiduals.of(m.value, pooled(m.height))
    spread = None
    if len(per) > 1:
        z = np.linspace(*m.common_range, _SPREAD_POINTS)
        curves = np.array([f(z) for f in per.values()])
        spread = float(np.max((curves.max(axis=0) - curves.min(axis=0)) / pooled(z)))
    return pooled, per, residuals, spread


# -- the result ---------------------------------------------------------------------------------
def _taylor(poly: Polynomial, z0: float) -> np.ndarray:
    """Coefficients of ``poly`` in powers of (z - z0)."""
    return poly.convert()(Polynomial([z0, 1.0])).coef


def _poly_text(coef: np.ndarray, z0: float) -> str:
    terms = [f"{coef[0]:.6g}"]
    for k, c in enumerate(coef[1:], start=1):
        sign = "-" if c < 0 else "+"
        power = "" if k == 1 else f"^{k}"
        terms.append(f"{sign} {abs(c):.6g} (z - {z0:.6g}){power}")
    return " ".join(terms)


def _bar(p: float) -> str:
    return f"{p / 1e5:.3g} bar"


@dataclass(frozen=True, eq=False)
class CharacterizationResult:
    """A_s(z) and V_s(z) fitted to the area and volume tests (Nieto et al. 2008, section 2.1).

    The fitted curves are :class:`numpy.polynomial.Polynomial` objects: call them with heights z
    [m] to get A_s [m^2] or V_s [m^3]; ``.deriv()`` gives the slopes. They are valid over
    ``height_range``; polynomials extrapolate badly.

    Parameters
    ----------
    area_test, volume_test : Measurement
        The data.
    degree : int
        Degree of the polynomials [-].
    area_fit, volume_fit : Polynomial
        Least-squares fits over all pressures pooled (every point weighs the same).
    area_fits, volume_fits : dict of float to Polynomial
        Fits per test pressure, keyed by the gauge pressure [Pa].
    area_residuals, volume_residuals : FitResiduals
        Residuals of the pooled fits [m^2], [m^3].
    area_pressure_spread, volume_pressure_spread : float or None
        Pressure dependence: the largest relative spread ``(max_p f_p(z) - min_p f_p(z)) / f(z)``
        of the per-pressure fits over the heights measured at every pressure [-]; None when the
        test has one pressure only.
    height_range : tuple of float
        (min, max) height covered by both tests [m]: where the characterization is valid.
    """

    area_test: Measurement
    volume_test: Measurement
    degree: int
    area_fit: Polynomial
    volume_fit: Polynomial
    area_fits: dict[float, Polynomial]
    volume_fits: dict[float, Polynomial]
    area_residuals: FitResiduals
    volume_residuals: FitResiduals
    area_pressure_spread: float | None
    volume_pressure_spread: float | None
    height_range: tuple[float, float]

    def __repr__(self) -> str:
        lo, hi = self.height_range
        return (f"CharacterizationResult(degree={self.degree}, z = {lo * 1e3:.6g}-{hi * 1e3:.6g} mm, "
                f"area_test={self.area_test!r}, volume_test={self.volume_test!r}, "
                f"A_s rms {self.area_residuals.rms_relative:.2%}, V_s rms {self.volume_residuals.rms_relative:.2%})")

    # -- the curves -----------------------------------------------------------------------------
    @property
    def area_coefficients(self) -> np.ndarray:
        """Coefficients of A_s(z) in increasing powers of z [m]: ``sum c_k z^k`` [m^2]."""
        return self.area_fit.convert().coef

    @property
    def volume_coefficients(self) -> np.ndarray:
        """Coefficients of V_s(z) in increasing powers of z [m]: ``sum c_k z^k`` [m^3]."""
        return self.volume_fit.convert().coef

    def area_at(self, z):
        """A_s(z) [m^2] of the pooled fit at height(s) z [m]."""
        return self.area_fit(np.asarray(z, float))

    def area_slope_at(self, z):
        """dA_s/dz [m^2/m] of the pooled fit at height(s) z [m]."""
        return self.area_fit.deriv()(np.asarray(z, float))

    def volume_at(self, z):
        """V_s(z) [m^3] of the pooled fit at height(s) z [m]."""
        return self.volume_fit(np.asarray(z, float))

    def volume_slope_at(self, z):
        """dV_s/dz [m^3/m] of the pooled fit at height(s) z [m]."""
        return self.volume_fit.deriv()(np.asarray(z, float))

    @property
    def default_height(self) -> float:
        """The paper's z0 = 130 mm if measured, else the middle of ``height_range`` [m]."""
        lo, hi = self.height_range
        return DEFAULT_HEIGHT if lo <= DEFAULT_HEIGHT <= hi else 0.5 * (lo + hi)

    def at(self, z0: float) -> SpringPoint:
        """A_s, dA_s/dz, V_s and dV_s/dz at height ``z0`` [m], which must be in ``height_range``.

        Returns
        -------
        SpringPoint
            ``area`` [m^2], ``area_slope`` [m^2/m], ``volume`` [m^3], ``volume_slope`` [m^3/m].

        Raises
        ------
        InputError
            If ``z0`` is outside the measured range.
        """
        z0 = self._check_height(z0)
        return SpringPoint(height=z0, area=float(self.area_at(z0)), area_slope=float(self.area_slope_at(z0)),
                           volume=float(self.volume_at(z0)), volume_slope=float(self.volume_slope_at(z0)))

    def _check_height(self, z0) -> float:
        try:
            z0 = float(z0)
        except (TypeError, ValueError):
            raise InputError(f"height = {z0!r}: must be a number [m]") from None
        lo, hi = self.height_range
        span = hi - lo
        if not (math.isfinite(z0) and lo - 1e-9 * span <= z0 <= hi + 1e-9 * span):
            raise InputError(f"height = {z0:.6g} m: outside the measured range [{lo:.6g} m, {hi:.6g} m]; "
                             "the fitted polynomials are valid only there")
        return z0

    # -- into the model -------------------------------------------------------------------------
    def to_spring(self, height: float | None = None) -> AirSpring:
        """The spring with the fit's linear laws about ``height`` (default :attr:`default_height`)
        [m], stroke limited to the measured range.

        Raises
        ------
        InputError
            If the tangent laws are not physical over the measured range (then use
            :meth:`to_table`).
        """
        pt = self.at(self.default_height if height is None else height)
        lo, hi = self.height_range
        try:
            return AirSpring(height=pt.height, area=pt.area, area_slope=pt.area_slope, volume=pt.volume,
                             volume_slope=pt.volume_slope, min_height=lo, max_height=hi)
        except InputError as exc:
            raise InputError(f"characterization linearized at z0 = {pt.height * 1e3:.6g} mm: {exc}; "
                             "use the full curves instead (write_table_csv, spring.characterization)") from None

    def to_toml(self, height: float | None = None) -> str:
        """A ``[spring]`` config section with the fit's linear laws about ``height``.

        Parameters
        ----------
        height : float or None
            Static height z0 [m], within ``height_range``; None: :attr:`default_height` (130 mm if
            measured, else the middle of the range).

        Returns
        -------
        str
            TOML text: a comment header (source files, degree, residuals, pressure dependence),
            then ``[spring]`` with height, area, area_slope, volume, volume_slope and the measured
            range as min_height and max_height.
        """
        spring = self.to_spring(height)
        return spring_to_toml(spring.height, spring.area, spring.area_slope, spring.volume,
                              spring.volume_slope, spring.min_height, spring.max_height,
                              comment=self._comment(spring.height))

    def _comment(self, z0: float | None = None) -> str:
        """Provenance and quality of the fit; with ``z0``, a note on the tangent laws there."""
        ra, rv = self.area_residuals, self.volume_residuals
        lo, hi = self.height_range
        lines = [
            "air spring characterized from measurements (Nieto et al. 2008, section 2.1) by airspring",
            f"area test:   {self.area_test.source} ({self._pressures_text(self.area_test)})",
            f"volume test: {self.volume_test.source} ({self._pressures_text(self.volume_test)})",
            f"least-squares polynomials of degree {self.degree} in z over all pressures, "
            f"heights {lo * 1e3:.6g}-{hi * 1e3:.6g} mm",
            f"residuals A_s: RMS {ra.rms * 1e4:.3g} cm^2 ({ra.rms_relative:.2%}), "
            f"max {ra.max * 1e4:.3g} cm^2 ({ra.max_relative:.2%})",
            f"residuals V_s: RMS {rv.rms * 1e3:.3g} L ({rv.rms_relative:.2%}), "
            f"max {rv.max * 1e3:.3g} L ({rv.max_relative:.2%})",
            f"pressure dependence (spread of the per-pressure fits): A_s {self._spread_text(self.area_pressure_spread)}, "
            f"V_s {self._spread_text(self.volume_pressure_spread)}",
        ]
        if z0 is not None and self.degree != 1:
            lines.append(f"linear laws: the tangents of the fitted curves at z0 = {z0 * 1e3:.6g} mm; "
                         "for the full curves use characterization = a table from write_table_csv")
        return "\n".join(lines)

    @staticmethod
    def _pressures_text(m: Measurement) -> str:
        return f"{m.height.size} points at {', '.join(_bar(p) for p in m.pressures)} gauge"

    @staticmethod
    def _spread_text(spread: float | None) -> str:
        return "not measured (one pressure)" if spread is None else f"{spread:.2%}"

    def to_table(self, n: int = 101) -> SpringTable:
        """The fitted curves sampled at ``n`` evenly spaced heights over ``height_range``.

        Parameters
        ----------
        n : int
            Number of heights, >= 2.

        Returns
        -------
        SpringTable
            Usable as ``AirSpring(table=...)``; between the samples it interpolates by PCHIP.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise InputError(f"n = {n!r}: must be an integer >= 2")
        z = np.linspace(*self.height_range, int(n))
        return SpringTable(tuple(z), tuple(self.area_at(z)), tuple(self.volume_at(z)),
                           source=f"degree-{self.degree} fit to {self.area_test.source}, {self.volume_test.source}")

    def write_table_csv(self, path: str | Path, n: int = 101) -> None:
        """Write :meth:`to_table` as CSV ``height [m],area [m^2],volume [m^3]``, atomically.

        The file starts with ``#`` comment lines naming its source, and can be given to a config
        as ``spring.characterization = "file.csv"``.

        Parameters
        ----------
        path : str or Path
            The CSV file to write.
        n : int
            Number of heights, >= 2.
        """
        table = self.to_table(n)
        with atomic_write(path, newline="") as fh:
            comment = self._comment() + f"\nsampled at {len(table.height)} heights; interpolated by PCHIP when read"
            for c in comment.splitlines():
                fh.write(f"# {c}\n")
            w = csv.writer(fh)
            w.writerow(["height [m]", "area [m^2]", "volume [m^3]"])
            for row in zip(table.height, table.area, table.volume):
                w.writerow([repr(float(x)) for x in row])

    # -- for people -----------------------------------------------------------------------------
    def report(self) -> str:
        """A readable summary: data, fitted curves, values at z0, residuals, pressure dependence."""
        z0 = self.default_height
        pt = self.at(z0)
        lo, hi = self.height_range
        ra, rv = self.area_residuals, self.volume_residuals
        lines = [
            f"air spring characterization (Nieto et al. 2008, section 2.1), polynomials of degree {self.degree}",
            f"  area test:   {self.area_test.source}: {self._pressures_text(self.area_test)}, "
            f"z = {self.area_test.range[0] * 1e3:.6g}-{self.area_test.range[1] * 1e3:.6g} mm",
            f"  volume test: {self.volume_test.source}: {self._pressures_text(self.volume_test)}, "
            f"z = {self.volume_test.range[0] * 1e3:.6g}-{self.volume_test.range[1] * 1e3:.6g} mm",
            f"  valid over z = {lo * 1e3:.6g}-{hi * 1e3:.6g} mm",
            "fit over all pressures (z in m):",
            f"  A_s(z) = {_poly_text(_taylor(self.area_fit, z0), z0)}  [m^2]",
            f"  V_s(z) = {_poly_text(_taylor(self.volume_fit, z0), z0)}  [m^3]",
            f"at z0 = {z0 * 1e3:.6g} mm:",
            f"  A_s = {pt.area * 1e4:.5g} cm^2, dA_s/dz = {pt.area_slope:.5g} m^2/m",
            f"  V_s = {pt.volume * 1e3:.5g} L, dV_s/dz = {pt.volume_slope * 1e4:.5g} cm^2 "
            f"(dV_s/dz / A_s = {pt.volume_slope / pt.area:.4f}; a bellows gives 1)",
            "residuals of the pooled fits (measured - fitted):",
            f"  A_s: RMS {ra.rms * 1e4:.3g} cm^2 ({ra.rms_relative:.2%}), max {ra.max * 1e4:.3g} cm^2 "
            f"({ra.max_relative:.2%}), {ra.n_points} points",
            f"  V_s: RMS {rv.rms * 1e3:.3g} L ({rv.rms_relative:.2%}), max {rv.max * 1e3:.3g} L "
            f"({rv.max_relative:.2%}), {rv.n_points} points",
            "pressure dependence (largest relative spread of the per-pressure fits):",
            f"  A_s: {self._spread_text(self.area_pressure_spread)}; V_s: {self._spread_text(self.volume_pressure_spread)}",
        ]
        for name, fits, unit, scale in (("A_s", self.area_fits, "cm^2", 1e4), ("V_s", self.volume_fits, "L", 1e3)):
            if len(fits) > 1:
                vals = ", ".join(f"{_bar(p)}: {float(f(z0)) * scale:.5g}" for p, f in fits.items())
                lines.append(f"  {name}(z0) per pressure [{unit}]: {vals}")
        return "\n".join(lines)

    def plot(self, path: str | Path | None = None):
        """Area and volume against height, measured points per pressure and the pooled fit, like
        the paper's Fig. 1.

        Parameters
        ----------
        path : str or Path or None
            If given, the figure is saved there (format from the suffix, png by default), atomically.

        Returns
        -------
        (Figure, ndarray of Axes)
            The figure and its two axes: (a) effective area, (b) volume.
        """
        from matplotlib.figure import Figure  # no pyplot: no global state, no GUI backend

        fig = Figure(figsize=(10, 4), layout="constrained")
        axes = fig.subplots(1, 2)
        markers = "os^vD<>phx*+"
        for ax, m, fit, scale, ylabel, title in (
                (axes[0], self.area_test, self.area_fit, 1e4, "effective area $A_s$ [cm$^2$]", "(a) effective area"),
                (axes[1], self.volume_test, self.volume_fit, 1e3, "volume $V_s$ [L]", "(b) volume")):
            for k, p in enumerate(m.pressures):
                rows = m.rows(k)
                ax.plot(m.height[rows] * 1e3, m.value[rows] * scale, linestyle="none",
                        marker=markers[k % len(markers)], markersize=4, fillstyle="none", label=_bar(p))
            z = np.linspace(*m.range, 200)
            ax.plot(z * 1e3, fit(z) * scale, color="k", linewidth=1.2,
                    label=f"fit, degree {self.degree}, all pressures")
            ax.set_xlabel("height $z$ [mm]")
            ax.set_ylabel(ylabel)
            ax.set_title(title)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize="small")
        if path is not None:
            path = Path(path)
            fmt = path.suffix[1:].lower() or "png"
            with atomic_write(path, "wb") as fh:
                fig.savefig(fh, format=fmt, dpi=150)
        return fig, axes


# -- the front end ------------------------------------------------------------------------------
def characterize(area_csv: str | Path, volume_csv: str | Path, degree: int = 1, *,
                 pressure_tolerance: float = PRESSURE_TOLERANCE) -> CharacterizationResult:
    """Fit A_s(z) and V_s(z) to the area and volume tests (Nieto et al. 2008, section 2.1).

    Parameters
    ----------
    area_csv : str or Path
        Area test: ``height``, ``pressure`` (gauge) and ``force`` columns (see
        :func:`read_area_test`); A_s = F / p_g.
    volume_csv : str or Path
        Volume test: ``height``, ``pressure`` and ``volume`` columns (see :func:`read_volume_test`).
    degree : int
        Degree of the least-squares polynomials in z, >= 0; 1 (linear, the paper's) by default.
        Each pressure needs at least ``degree + 1`` distinct heights.
    pressure_tolerance : float
        Rows whose pressures agree within this relative tolerance are one test [-].

    Returns
    -------
    CharacterizationResult

    Raises
    ------
    InputError
        On a missing or unreadable file or column, a wrong unit, a non-positive value, too few
        points for the degree, or tests whose height ranges do not overlap.
    """
    degree = _check_degree(degree)
    area = read_area_test(area_csv, pressure_tolerance=pressure_tolerance)
    volume = read_volume_test(volume_csv, pressure_tolerance=pressure_tolerance)
    a_fit, a_per, a_res, a_spread = _fit_test(area, degree)
    v_fit, v_per, v_res, v_spread = _fit_test(volume, degree)
    lo = max(area.range[0], volume.range[0])
    hi = min(area.range[1], volume.range[1])
    if not lo < hi:
        raise InputError(
            f"{area.source!r} covers z = {area.range[0]:.6g}-{area.range[1]:.6g} m and {volume.source!r} "
            f"covers z = {volume.range[0]:.6g}-{volume.range[1]:.6g} m: the two tests must share a height range")
    return CharacterizationResult(area_test=area, volume_test=volume, degree=degree,
                                  area_fit=a_fit, volume_fit=v_fit, area_fits=a_per, volume_fits=v_per,
                                  area_residuals=a_res, volume_residuals=v_res,
                                  area_pressure_spread=a_spread, volume_pressure_spread=v_spread,
                                  height_range=(lo, hi))
