"""The result of a characterization (:func:`airspring.characterization.curves.characterize`):
the fitted A_s(z), V_s(z) and what they give, in four forms: the spring's linear laws at a static
height as a ``[spring]`` config section (:meth:`~CharacterizationResult.to_toml`), the full curves
as a table for ``spring.characterization = "table.csv"``
(:meth:`~CharacterizationResult.write_table_csv`), a readable report
(:meth:`~CharacterizationResult.report`) and the figure (:meth:`~CharacterizationResult.plot`)."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.polynomial import Polynomial

from ..errors import InputError
from ..io.files import atomic_write
from .spring_tests import SpringTest, format_bar
from ..config.toml_writer import spring_to_toml
from ..model.components import AirSpring, SpringTable

__all__ = ["CharacterizationResult", "FitResiduals", "SpringPoint", "DEFAULT_HEIGHT"]

#: Static height used by :meth:`CharacterizationResult.to_toml` when inside the measured range [m]
#: (the paper's z0).
DEFAULT_HEIGHT = 0.130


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



@dataclass(frozen=True, eq=False)
class CharacterizationResult:
    """A_s(z) and V_s(z) fitted to the area and volume tests (Nieto et al. 2008, section 2.1).

    The fitted curves are :class:`numpy.polynomial.Polynomial` objects: call them with heights z
    [m] to get A_s [m^2] or V_s [m^3]; ``.deriv()`` gives the slopes. They are valid over
    ``height_range``; polynomials extrapolate badly.

    Parameters
    ----------
    area_test, volume_test : SpringTest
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

    area_test: SpringTest
    volume_test: SpringTest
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
        return spring_to_toml(spring, comment=self._comment(spring.height))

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
    def _pressures_text(m: SpringTest) -> str:
        return f"{m.height.size} points at {', '.join(format_bar(p) for p in m.pressures)} gauge"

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

    # -- the result protocol (:class:`airspring.io.results.Result`) -----------------------------
    def to_dict(self, n: int = 101) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`, ``"pipes": {}``):
        ``degree``, the coefficients of A_s(z) and V_s(z) in increasing powers of z [m], the valid
        ``height_range_m``, the residuals (RMS and largest relative), and the table of
        :meth:`to_table` (``height_m``, ``area_m2``, ``volume_m3`` at ``n`` heights)."""
        from ..io.results import finite_list, number, result_dict

        t = self.to_table(n)
        return result_dict(
            "characterization", {}, degree=int(self.degree),
            area_coefficients=finite_list(self.area_coefficients), volume_coefficients=finite_list(self.volume_coefficients),
            height_range_m=[float(self.height_range[0]), float(self.height_range[1])],
            area_residual_rms=number(self.area_residuals.rms_relative),
            volume_residual_rms=number(self.volume_residuals.rms_relative),
            area_pressure_spread=number(self.area_pressure_spread),
            volume_pressure_spread=number(self.volume_pressure_spread),
            height_m=finite_list(t.height), area_m2=finite_list(t.area), volume_m3=finite_list(t.volume))

    def to_csv(self, path, n: int = 101) -> None:
        """:meth:`write_table_csv` (the table a config reads as ``spring.characterization``)."""
        self.write_table_csv(path, n)

    def table(self) -> str:
        """The text the command line prints (:meth:`report`)."""
        return self.report()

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
                vals = ", ".join(f"{format_bar(p)}: {float(f(z0)) * scale:.5g}" for p, f in fits.items())
                lines.append(f"  {name}(z0) per pressure [{unit}]: {vals}")
        return "\n".join(lines)

    def plot(self, path: str | Path | None = None):
        """Area and volume against height, measured points per pressure and the pooled fit, like
        the paper's Fig. 1 (:func:`airspring.plotting.characterization.plot_characterization`).

        Parameters
        ----------
        path : str or Path or None
            If given, the figure is saved there (format from the suffix, png by default), atomically.

        Returns
        -------
        (Figure, ndarray of Axes)
            The figure and its two axes: (a) effective area, (b) volume.
        """
        from ..plotting.characterization import plot_characterization

        return plot_characterization(self, path)
