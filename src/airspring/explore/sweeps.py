"""A sweep's NetCDF (the output of ``airspring sweep``) as the explorer shows it, with no Bokeh:
its swept parameters and result variables, the points of a heat map of one variable over two
parameters, the table of parallel coordinates, and a point as a design."""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..io.files import MAX_CSV_BYTES
from ..model.suspension import Suspension

__all__ = ["SweepTable", "open_sweep", "MAX_SWEEP_BYTES", "Axis", "display_axis", "DISPLAY_UNITS"]

#: The largest sweep file the browser may send [bytes].
MAX_SWEEP_BYTES = MAX_CSV_BYTES
#: Units the sweep tab shows in place of the file's SI ones: SI unit -> (unit shown, factor).
DISPLAY_UNITS = {"m^3": ("L", 1e3), "m3": ("L", 1e3), "m^2": ("cm^2", 1e4), "m2": ("cm^2", 1e4)}
#: Dimensions that are not swept parameters.
_NOT_SWEPT = ("pipe", "variant", "transmissibility_frequency", "stiffness_frequency")


@dataclass
class SweepTable:
    """A sweep flattened to one row per variant and pipe.

    Attributes
    ----------
    title : str
    base : str
        The spec's base config (a preset name or a file).
    parameters : list of str
        Swept parameters (``"reservoir.volume"``), in SI (``units`` gives each unit).
    variables : list of str
        Scalar results per variant and pipe (``"f_n"``, ``"transmissibility_at_transition"``...).
    pipes : list of str
    columns : dict of str -> ndarray
        ``parameters`` and ``variables`` (and ``"pipe"``, ``"status"``), one row per (variant, pipe).
    units : dict of str -> str
    """

    title: str
    base: str
    parameters: list
    variables: list
    pipes: list
    columns: dict
    units: dict

    def rows(self, pipe: str) -> np.ndarray:
        """Indices of the rows of ``pipe``."""
        return np.flatnonzero(self.columns["pipe"] == pipe)

    def design_at(self, row: int, base: Suspension) -> Suspension:
        """The suspension of row ``row``: ``base`` with each swept parameter set
        (:meth:`Suspension.with_parameter`, the sweep's own way of making a variant)."""
        s = base
        for name in self.parameters:
            s = s.with_parameter(name, float(self.columns[name][row]))
        return s


@dataclass(frozen=True)
class Axis:
    """How the sweep tab shows a swept parameter: ``value * factor`` in ``unit``, on a log
    scale when ``log``."""

    name: str
    unit: str
    factor: float
    log: bool

    @property
    def label(self) -> str:
        return f"{self.name} [{self.unit}]" + (" (log scale)" if self.log else "")


def display_axis(table: SweepTable, name: str) -> Axis:
    """The axis of parameter (or variable) ``name``: volumes in L, areas in cm^2
    (:data:`DISPLAY_UNITS`), others in their SI unit; a log scale where every value is positive
    (a sweep's values are most often log-spaced)."""
    si = table.units.get(name, "")
    unit, factor = DISPLAY_UNITS.get(si, (si, 1.0))
    v = np.asarray(table.columns[name], float)
    v = v[np.isfinite(v)]
    return Axis(name, unit, factor, bool(v.size) and bool(np.all(v > 0)) and np.unique(v).size > 1)


def open_sweep(content: bytes, name: str = "sweep.nc") -> SweepTable:
    """Read a sweep's NetCDF from its bytes (sent by the browser).

    Raises
    ------
    InputError
        Too large, not NetCDF, or not a sweep (no swept parameter or no scalar result), naming the file.
    """
    if len(content) > MAX_SWEEP_BYTES:
        raise InputError(f"{name}: {len(content)} bytes, more than the {MAX_SWEEP_BYTES} allowed")
    import xarray as xr

    fd, tmp = tempfile.mkstemp(suffix=".nc")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(content)
        try:
            with xr.open_dataset(tmp, engine="h5netcdf") as ds:
                ds = ds.load()
        except Exception as exc:  # noqa: BLE001 - h5py raises many kinds for a bad file
            raise InputError(f"{name}: not a sweep's NetCDF file ({type(exc).__name__}: {exc})") from None
    finally:
        os.unlink(tmp)
    return _table(ds, name)


def _table(ds, name: str) -> SweepTable:
    if "pipe" not in ds.coords or "status" not in ds:
        raise InputError(f"{name}: not the output of `airspring sweep` (no pipe coordinate or status variable)")
    vdims = list(ds["status"].dims)
    parameters = [c for c in ds.coords if c not in _NOT_SWEPT and set(ds[c].dims) <= set(vdims)
                  and ds[c].dtype.kind in "fiu"]
    variables = [v for v in ds.data_vars if set(ds[v].dims) == set(vdims) | {"pipe"} and ds[v].dtype.kind == "f"]
    if not parameters or not variables:
        raise InputError(f"{name}: no swept parameter or no scalar result to show")
    pipes = [str(p) for p in ds["pipe"].values]
    flat = ds[variables + ["status"]].stack(row=vdims + ["pipe"]) if vdims else None
    columns = {v: np.asarray(flat[v].values, float) for v in variables}
    columns["status"] = np.asarray(flat["status"].values)
    columns["pipe"] = np.asarray([str(p) for p in flat["pipe"].values], dtype=object)
    for p in parameters:
        columns[p] = np.asarray(ds[p].broadcast_like(ds["status"]).stack(row=vdims).values, float).repeat(len(pipes))
    units = {k: str(ds[k].attrs.get("units", "")) for k in parameters + variables}
    return SweepTable(title=str(ds.attrs.get("title", name)), base=str(ds.attrs.get("base", "")),
                      parameters=parameters, variables=variables, pipes=pipes, columns=columns, units=units)
