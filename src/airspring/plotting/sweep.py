"""Design charts of a sweep's results (:func:`airspring.sweep.run_sweep`): a scalar result mapped
over two swept parameters."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .common import save

__all__ = ["design_chart"]


def design_chart(ds, var: str, x: str, y: str, *, pipe: str | None = None, path=None, **select):
    """A map of a scalar result over two swept parameters.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`run_sweep` (or the NetCDF it wrote, opened with xarray).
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
        samples with ``tricontourf`` plus the sample points (failed ones as red crosses).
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
    units = da.attrs.get("units", "")
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    xs, ys = ds[x], ds[y]
    if grid:
        z = da.transpose(y, x).values
        ox, oy = np.argsort(xs.values), np.argsort(ys.values)
        xg, yg, zg = xs.values[ox], ys.values[oy], z[np.ix_(oy, ox)]
        mesh = ax.pcolormesh(xg, yg, zg, shading="nearest")
        if min(zg.shape) >= 2 and np.isfinite(zg).all() and np.ptp(zg) > 0:
            lines = ax.contour(xg, yg, zg, levels=7, colors="k", linewidths=0.6, alpha=0.7)
            ax.clabel(lines, fontsize=7, fmt="%.3g")
    else:
        xv, yv, zv = xs.values, ys.values, da.values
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
    for coord, set_scale, set_label in ((xs, ax.set_xscale, ax.set_xlabel), (ys, ax.set_yscale, ax.set_ylabel)):
        if coord.attrs.get("spacing") == "log":
            set_scale("log")
        set_label(f"{coord.name} [{coord.attrs.get('units', '-')}]")
    cbar = fig.colorbar(mesh, ax=ax)
    cbar.set_label(f"{var} [{units or '-'}]")
    where = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in chosen.items())
    ax.set_title(da.attrs.get("long_name", var) + (f"\n{where}" if where else ""), fontsize=9)
    if path is not None:
        save(fig, path)
    return fig, ax
