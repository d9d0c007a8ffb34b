"""Assembling a sweep's parts into an :class:`xarray.Dataset` with labelled dimensions and units,
and writing it as NetCDF (atomically)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import __version__
from ..io.files import atomic_path
from .spec import SweepSpec, VaryAxis
from .store import utc_now
from .variables import shape, variables

__all__ = ["assemble", "write_netcdf"]


def assemble(spec: SweepSpec, samples: np.ndarray, parts: list[dict]) -> "xr.Dataset":  # noqa: F821
    """The Dataset of a sweep from its finished ``parts`` (as :func:`~.chunk.run_chunk` returns
    them, with a ``run`` id per variant); variants in no part are NaN, ``status = 1`` and
    "not computed"."""
    import xarray as xr

    total = len(samples)
    outputs = variables(spec)
    data = {v.name: np.full((total,) + shape(spec, v), np.nan) for v in outputs}
    status = np.ones(total, np.int8)
    message = np.full(total, "not computed", dtype=object)
    run = np.full(total, "", dtype=object)
    for p in parts:
        idx = p["index"]
        for v in outputs:
            data[v.name][idx] = p[v.name]
        status[idx] = p["status"]
        message[idx] = p["message"].astype(object)
        run[idx] = p["run"].astype(object)

    if spec.method == "grid":
        vdims = tuple(a.name for a in spec.axes)
        vshape = spec.shape
        coords = {a.name: (a.name, np.asarray(a.values), _axis_attrs(a)) for a in spec.axes}
    else:
        vdims = ("variant",)
        vshape = (total,)
        coords = {"variant": ("variant", np.arange(total), {"long_name": "index of the sample"})}
        for k, a in enumerate(spec.axes):
            coords[a.name] = ("variant", samples[:, k], _axis_attrs(a))
    coords["pipe"] = ("pipe", np.array(spec.pipes, dtype=object), {"long_name": "pipe"})
    for key in ("transmissibility", "stiffness"):
        opt = getattr(spec, key)
        if opt is not None:
            coords[f"{key}_frequency"] = (f"{key}_frequency", opt.frequencies,
                                          {"units": "Hz", "long_name": f"frequency of the {key} analysis"})
    ds = xr.Dataset(coords={k: xr.Variable(*v) for k, v in coords.items()})
    for v in outputs:
        arr = data[v.name].reshape(vshape + shape(spec, v))
        ds[v.name] = xr.Variable(vdims + v.dims, arr, {"units": v.units, "long_name": v.long_name})
    ds["status"] = xr.Variable(vdims, status.reshape(vshape),
                               {"long_name": "status of the variant", "flag_values": np.array([0, 1], np.int8),
                                "flag_meanings": "ok failed"})
    ds["message"] = xr.Variable(vdims, message.reshape(vshape),
                                {"long_name": "why the variant failed, or validity notes"})
    ds["computed_by_run"] = xr.Variable(vdims, run.reshape(vshape),
                                        {"long_name": "id of the run_sweep call that computed the variant"})
    if spec.method != "grid":
        ds.attrs["seed"] = spec.seed
    ds.attrs.update({
        "title": spec.title or f"airspring sweep of {spec.base_source}",
        "spec": spec.text, "spec_hash": spec.hash, "spec_source": spec.source, "base": spec.base_source,
        "sampling": spec.method, "n_variants": total, "n_failed": int(status.sum()),
        "airspring_version": __version__, "created": utc_now(),
    })
    return ds


def _axis_attrs(a: VaryAxis) -> dict:
    return {"units": a.units, "long_name": a.name, "spacing": a.spacing}


def write_netcdf(ds, out: Path) -> None:
    """Write ``ds`` to a temporary file beside ``out`` and rename it over ``out`` when whole."""
    with atomic_path(out) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
