"""Characterization of an air spring from measurements: A_s(z) and V_s(z) (Nieto et al. 2008, 2.1).

The paper characterizes the spring, without tank and pipe, by two tests over the stroke
(z = 0.09 ... 0.175 m), each repeated at several constant gauge pressures (2, 3 and 4 bar): an
area test (force at constant pressure, ``A_s = F / p_g``, :func:`effective_area`) and a volume
test (water volume at several heights). Both are read from CSV files in long format by
:mod:`airspring.characterization.spring_tests` (which describes the layout; :func:`read_area_test`,
:func:`read_volume_test` and :class:`SpringTest` are re-exported here).

This module fits them by least-squares polynomials in ``z`` of a chosen degree (1 in the paper,
which finds both curves close to linear and almost independent of pressure). The fit pools all
pressures; fits per pressure quantify how much the curves depend on pressure. :func:`characterize`
returns a :class:`CharacterizationResult` (:mod:`.result`) that gives the
spring's linear laws at a static height (``[spring]`` section of a config,
:meth:`~CharacterizationResult.to_toml`) or the full curves as a table
(``spring.characterization = "table.csv"``, :meth:`~CharacterizationResult.write_table_csv`).
"""

from __future__ import annotations

import operator
from pathlib import Path

import numpy as np
from numpy.polynomial import Polynomial

from ..errors import InputError
from .spring_tests import PRESSURE_TOLERANCE, SpringTest, read_area_test, read_volume_test
from ..model.components import effective_area
from .result import DEFAULT_HEIGHT, CharacterizationResult, FitResiduals, SpringPoint

__all__ = [
    "effective_area",
    "SpringTest",
    "FitResiduals",
    "SpringPoint",
    "CharacterizationResult",
    "read_area_test",
    "read_volume_test",
    "characterize",
    "DEFAULT_HEIGHT",
    "PRESSURE_TOLERANCE",
]

#: Points per test on which the per-pressure curves are compared [-].
_SPREAD_POINTS = 201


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


def _fit_test(m: SpringTest, degree: int):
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
