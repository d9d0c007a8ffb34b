"""Running a sweep: :func:`run_sweep` evaluates the variants of a spec in chunks on Dask (a local
cluster of processes, or an existing one) or serially, keeps every finished chunk in a sidecar
folder ``OUT.parts/`` so that an interrupted run resumes where it stopped, and returns (and
writes, as NetCDF) an :class:`xarray.Dataset`: one dimension per swept parameter for a grid (a
``variant`` dimension for random or LHS samples), plus ``pipe`` and the frequency dimensions. A
variant that fails (:class:`InputError`, :class:`SimulationError`) is recorded with
``status = 1``, its message and NaNs; the sweep goes on."""

from __future__ import annotations

import math
import os
import time
import uuid
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..parallel import progress_bar
from .assemble import assemble, write_netcdf
from .chunk import run_chunk
from .cluster import dask_client
from .spec import SweepSpec, load_spec
from .store import Parts

__all__ = ["run_sweep"]

#: Largest default chunk [variants] with a nonlinear analysis (seconds each) and without.
_CHUNK_CAP_NONLINEAR = 8
_CHUNK_CAP_LINEAR = 1000


def _chunks(missing: np.ndarray, size: int) -> list[np.ndarray]:
    return [missing[i:i + size] for i in range(0, len(missing), size)]


def run_sweep(spec: SweepSpec | str | Path, out: str | Path | None = None, *, scheduler: str | None = None,
              workers: int | None = None, serial: bool = False, progress: bool | None = None,
              chunk: int | None = None, restart: bool = False) -> "xr.Dataset":  # noqa: F821
    """Run a sweep and return its results (and write them to ``out``).

    Parameters
    ----------
    spec : SweepSpec, str or Path
        A parsed spec or the path of a spec file.
    out : str or Path, optional
        NetCDF file to write (engine h5netcdf). Finished chunks are kept in ``OUT.parts/`` until
        the file is complete, so rerunning the same spec and ``out`` after an interruption computes
        only the missing variants. The file is written to a temporary name and renamed when whole.
        None: nothing is written and nothing resumed.
    scheduler : str, optional
        Address of a running Dask scheduler (``"tcp://host:port"``); its workers need airspring.
        None: a :class:`dask.distributed.LocalCluster` of ``workers`` processes (one thread each)
        is started here and closed at the end.
    workers : int, optional
        Processes of the local cluster (default ``os.cpu_count()``).
    serial : bool
        Run in this process, without Dask.
    progress : bool or None
        A progress bar (variants done / total) on stderr; None: only on a terminal.
    chunk : int, optional
        Variants per task (and per part file). Default: about four tasks per worker, at most
        8 variants with a nonlinear analysis and 1000 without.
    restart : bool
        Discard the parts of an earlier run at ``out`` and start afresh. Without it, parts of a
        *different* spec there are an error (parts of the same spec are resumed).

    Returns
    -------
    xarray.Dataset
        See the docstring of :mod:`airspring.sweep.run`; ``status`` (0 ok, 1 failed) and ``message`` per variant,
        ``computed_by_run`` (the id of the run that computed each variant; ``attrs["runs"]``).

    Raises
    ------
    InputError
        Bad arguments, an unreachable scheduler, or parts of another spec at ``out``.
    ConfigError
        A bad spec file.
    """
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    if serial and scheduler is not None:
        raise InputError(f"serial = True and scheduler = {scheduler!r}: choose one")
    if scheduler is not None and workers is not None:
        raise InputError(f"workers = {workers!r} is for the local cluster; an existing cluster "
                         f"(scheduler = {scheduler!r}) has its own workers")
    for name, val in (("workers", workers), ("chunk", chunk)):
        if val is not None and (isinstance(val, bool) or not isinstance(val, int) or val < 1):
            raise InputError(f"{name} = {val!r}: must be a whole number >= 1")
    started = time.perf_counter()
    run_id = uuid.uuid4().hex[:12]
    samples = spec.samples()
    total = len(samples)
    store = Parts(Path(out), spec, restart) if out is not None else None
    if out is not None:  # temporaries of a run killed while writing OUT
        for tmp in Path(out).parent.glob(f".{Path(out).name}.*.part"):
            tmp.unlink(missing_ok=True)
    parts = store.load() if store is not None else []
    done = np.zeros(total, bool)
    for p in parts:
        done[p["index"]] = True
    missing = np.flatnonzero(~done)
    if chunk is None:
        n_workers = 1 if serial else (workers or os.cpu_count() or 1)
        cap = _CHUNK_CAP_NONLINEAR if spec.nonlinear else _CHUNK_CAP_LINEAR
        chunk = max(1, min(cap, math.ceil(len(missing) / (4 * n_workers)) if len(missing) else 1))

    bar = progress_bar(total, "sweep", progress, unit="variant")
    bar.update(total - len(missing))

    def finished(part):
        part["run"] = np.full(len(part["index"]), run_id)
        if store is not None:
            store.save(part)
        parts.append(part)
        bar.update(len(part["index"]))

    try:
        tasks = _chunks(missing, chunk)
        if serial:
            for idx in tasks:
                finished(run_chunk(spec, idx, samples[idx]))
        elif tasks:
            from dask.distributed import as_completed

            with dask_client(scheduler, workers) as client:
                job = client.scatter(spec, broadcast=True, hash=False)
                futures = [client.submit(run_chunk, job, idx, samples[idx], pure=False) for idx in tasks]
                try:
                    for fut in as_completed(futures):
                        finished(fut.result())
                        fut.release()
                except BaseException:
                    client.cancel(futures)
                    raise
    finally:
        bar.close()

    ds = assemble(spec, samples, parts)
    runs = []
    for p in parts:
        r = str(p["run"][0])
        if r not in runs:
            runs.append(r)
    ds.attrs["runs"] = ", ".join(runs)
    ds.attrs["run"] = run_id
    ds.attrs["elapsed_s"] = round(time.perf_counter() - started, 3)
    if out is not None:
        write_netcdf(ds, Path(out))
        store.remove()
    return ds
