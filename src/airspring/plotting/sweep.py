"""Design charts of a sweep's results (:func:`airspring.sweep.run_sweep`): a scalar result mapped
over two swept parameters, drawn in an engineer's units (volumes in L, lengths in mm, pressures in
bar, areas in cm^2; a pipe's C_r in SI with scientific tick labels)."""

from __future__ import annotations

import math
import re

import numpy as np

from ..errors import InputError
from .common import label_contours, save

__all__ = ["design_chart", "shown_unit"]

#: SI unit of a result or parameter (its ``units`` attribute) -> (unit drawn, factor from SI).
_SHOWN = {"m^3": ("L", 1e3), "m": ("mm", 1e3), "Pa": ("bar", 1e-5), "m^2": ("cm^2", 1e4),
          "1": ("-", 1.0), "": ("-", 1.0), "degree": ("deg", 1.0)}
#: SI units drawn with scientific tick labels (values far from 1): the pipe restriction C_r.
_SCIENTIFIC = {"m^3/(Pa*s)"}


def shown_unit(units: str) -> tuple[str, float]:
    """The unit a chart draws a quantity in, and the factor from SI to it.

    Parameters
    ----------
    units : str
        The SI unit, as in a sweep's ``units`` attributes (``"m^3"``, ``"Hz"``, ``"1"``).

    Returns
    -------
    (str, float)
        ``("L", 1e3)`` for ``"m^3"``; ``("-", 1.0)`` for a dimensionless quantity; the SI unit
        and 1 for one without an engineer's unit (``"Hz"``, ``"N/m"``, ``"m^3/(Pa*s)"``).
    """
    return _SHOWN.get(units, (units, 1.0))


def _readable(da, var: str) -> str:
    """A result's description without its equation number and trailing parenthesis
    (``"|X/Y| at the transition frequency"``); the name with spaces if it has none."""
    name = da.attrs.get("long_name") or var.replace("_", " ")
    name = re.sub(r",?\s*eq\.\s*\(\d+\)", "", name)
    return re.sub(r"\s+\([^()]*\)$", "", name).strip()


#: Mantissas of the labelled ticks of a log axis, coarsest first.
_LOG_SUBS = ((1.0,), (1.0, 3.0), (1.0, 2.0, 5.0), (1.0, 2.0, 3.0, 5.0))


def _log_subs(lo: float, hi: float) -> tuple[float, ...]:
    """The coarsest :data:`_LOG_SUBS` that labels at least four ticks in [lo, hi] (the finest if none)."""
    decades = range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1)
    for subs in _LOG_SUBS:
        if sum(lo * (1 - 1e-9) <= m * 10.0**k <= hi * (1 + 1e-9) for k in decades for m in subs) >= 4:
            return subs
    return _LOG_SUBS[-1]


def _ticks(axis, values: np.ndarray, log: bool, scientific: bool) -> None:
    """Tick labels that do not overlap: on a log axis the decades, or 1-3 or 1-2-5 of each when it
    spans few of them, never the minor ticks; scientific notation for C_r."""
    from matplotlib import ticker

    if log:
        v = values[np.isfinite(values) & (values > 0)]
        if v.size and v.max() / v.min() < 3:  # less than half a decade: ticks as on a linear axis
            axis.set_major_locator(ticker.MaxNLocator(nbins=4))
        elif v.size:
            axis.set_major_locator(ticker.LogLocator(subs=_log_subs(v.min(), v.max())))
        axis.set_minor_locator(ticker.LogLocator(subs="auto"))
        axis.set_minor_formatter(ticker.NullFormatter())
        if scientific:
            axis.set_major_formatter(ticker.LogFormatterSciNotation(labelOnlyBase=False,
                                                                     minor_thresholds=(math.inf, math.inf)))
        else:
            axis.set_major_formatter(ticker.FuncFormatter(lambda x, _: f"{x:.3g}"))
    else:
        axis.set_major_locator(ticker.MaxNLocator(nbins=6))
        if scientific:
            fmt = ticker.ScalarFormatter(useMathText=True)
            fmt.set_powerlimits((0, 0))
            axis.set_major_formatter(fmt)


def design_chart(ds, var: str, x: str, y: str, *, pipe: str | None = None, path=None, **select):
    """A map of a scalar result over two swept parameters.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`airspring.sweep.run_sweep` (or the NetCDF it wrote, opened with
        xarray).
    var : str
        A result variable (``"f_n"``, ``"transmissibility_peak"``, ...).
    x, y : str
        Two swept parameters (``"reservoir.volume"``).
    pipe : str, optional
        The pipe to show; needed if the sweep has several.
    path : str or Path, optional
        Save the figure there (PNG, atomically).
    **select
        Values of the other dimensions (e.g. ``transmissibility_frequency=2.0`` [Hz], or a third
        swept parameter of a grid [SI]); numeric coordinates pick the nearest value.

    Returns
    -------
    (Figure, Axes)
        A grid is drawn with ``pcolormesh`` (cells centred on the values, failed variants blank), scattered
        samples with ``tricontourf`` plus the sample points (failed ones as red crosses). Axes and
        colour bar are in the units of :func:`shown_unit`; the colour bar names the result.
    """
    from matplotlib.figure import Figure

    if var not in ds.data_vars:
        numeric = [k for k, v in ds.data_vars.items() if v.dtype.kind == "f"]
        raise InputError(f"var = {var!r}: no such result; results: {', '.join(numeric)}")
    params = [k for k, c in ds.coords.items() if "spacing" in c.attrs]
    for key, name in (("x", x), ("y", y)):
        if name not in params:
            raise InputError(f"{key} = {name!r}: not a swept parameter; swept: {', '.join(params)}")
    if x == y:
        raise InputError(f"x = y = {x!r}: choose two different parameters")
    da = ds[var]
    if pipe is not None:
        select["pipe"] = pipe
    elif "pipe" in da.dims and da.sizes["pipe"] == 1:
        select["pipe"] = str(da["pipe"].values[0])
    chosen = {}
    for dim, value in select.items():
        if dim not in da.dims:
            raise InputError(f"{dim} = {value!r}: {var} has no dimension {dim!r}; its dimensions: {', '.join(da.dims)}")
        coord = da[dim]
        if coord.dtype.kind in "fiu":
            da = da.sel({dim: value}, method="nearest")
        else:
            if value not in coord.values.tolist():
                raise InputError(f"{dim} = {value!r}: no such value; one of {', '.join(map(str, coord.values))}")
            da = da.sel({dim: value})
        chosen[dim] = da[dim].values.item()
    grid = "variant" not in da.dims
    keep = {x, y} if grid else {"variant"}
    extra = [d for d in da.dims if d not in keep]
    if extra:
        hints = ", ".join(f"{d}={ds[d].values[:1].tolist()[0]!r}" if d in ds.coords else d for d in extra)
        raise InputError(f"{var} has dimensions {', '.join(extra)} beyond x and y: select them "
                         f"(e.g. {hints}{' or --pipe NAME' if 'pipe' in extra else ''})")
    z_unit, z_factor = shown_unit(da.attrs.get("units", ""))
    (x_unit, x_factor), (y_unit, y_factor) = (shown_unit(ds[c].attrs.get("units", "")) for c in (x, y))
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    xs, ys = ds[x], ds[y]
    lines = None
    if grid:
        z = da.transpose(y, x).values * z_factor
        ox, oy = np.argsort(xs.values), np.argsort(ys.values)
        xg, yg, zg = xs.values[ox] * x_factor, ys.values[oy] * y_factor, z[np.ix_(oy, ox)]
        mesh = ax.pcolormesh(xg, yg, zg, shading="nearest")
        if min(zg.shape) >= 2 and np.isfinite(zg).all() and np.ptp(zg) > 0:
            lines = ax.contour(xg, yg, zg, levels=7, colors="k", linewidths=0.6, alpha=0.7)
    else:
        xv, yv, zv = xs.values * x_factor, ys.values * y_factor, da.values * z_factor
        ok = np.isfinite(zv)
        if ok.sum() < 3:
            raise InputError(f"{var}: {int(ok.sum())} finite values; a map needs at least 3")
        from matplotlib.tri import Triangulation

        def plotted(c):  # the coordinate as it is drawn (log axes in log), scaled to [0, 1]
            v = c.values[ok]
            v = np.log(v) if c.attrs.get("spacing") == "log" else v
            return (v - v.min()) / (np.ptp(v) or 1.0)

        # Delaunay triangles of the points as seen on the axes
        tri = Triangulation(xv[ok], yv[ok], Triangulation(plotted(xs), plotted(ys)).triangles)
        mesh = ax.tricontourf(tri, zv[ok], levels=14)
        ax.scatter(xv[ok], yv[ok], s=8, c="k", lw=0, label="samples")
        if (~ok).any():
            ax.scatter(xv[~ok], yv[~ok], s=18, c="C3", marker="x", label="failed")
            ax.legend(fontsize=8, loc="best")
    for coord, axis, unit, factor, set_scale, set_label in (
            (xs, ax.xaxis, x_unit, x_factor, ax.set_xscale, ax.set_xlabel),
            (ys, ax.yaxis, y_unit, y_factor, ax.set_yscale, ax.set_ylabel)):
        log = coord.attrs.get("spacing") == "log"
        if log:
            set_scale("log")
        _ticks(axis, coord.values * factor, log, coord.attrs.get("units") in _SCIENTIFIC)
        set_label(f"{coord.name} [{unit}]")
    if lines is not None:  # on the final scales: once a level, clear of the frame and of each other
        label_contours(ax, lines)
    cbar = fig.colorbar(mesh, ax=ax)
    cbar.set_label(f"{_readable(da, var)} [{z_unit}]")

    def where(dim, value):
        if not isinstance(value, float):
            return f"{dim} = {value}"
        unit, factor = shown_unit(ds[dim].attrs.get("units", ""))
        return f"{dim} = {value * factor:.4g}" + ("" if unit == "-" else f" {unit}")

    chosen_text = ", ".join(where(k, v) for k, v in chosen.items())
    ax.set_title(da.attrs.get("long_name", var) + (f"\n{chosen_text}" if chosen_text else ""), fontsize=9)
    if path is not None:
        save(fig, path)
    return fig, ax
