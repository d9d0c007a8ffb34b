"""The Dask cluster of a sweep: a client of an existing scheduler, or a local cluster of worker
processes started for the run and closed after it."""

from __future__ import annotations

import contextlib
import logging
import os

from ..errors import InputError

__all__ = ["dask_client"]


@contextlib.contextmanager
def dask_client(scheduler: str | None, workers: int | None):
    """A :class:`dask.distributed.Client`, closed (with its cluster) on leaving the block.

    Parameters
    ----------
    scheduler : str or None
        Address of a running scheduler (``"tcp://host:port"``); None: start a
        :class:`~dask.distributed.LocalCluster` of ``workers`` processes, one thread each.
    workers : int or None
        Processes of the local cluster (default ``os.cpu_count()``).

    Raises
    ------
    InputError
        Without dask.distributed, or if the scheduler cannot be reached.
    """
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - a dependency
        raise InputError("parallel sweeps need dask[distributed]: pip install 'dask[distributed]', "
                         "or run with serial=True (--serial)") from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, ValueError, TypeError) as exc:
            raise InputError(f"scheduler = {scheduler!r}: cannot connect ({exc})") from None
        with client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    # The nannies set OMP_NUM_THREADS=1, PYTHONHASHSEED, ... in *this* process's environment for
    # their children; put it back afterwards, so later subprocesses of the caller do not inherit them.
    environ = dict(os.environ)
    try:
        # no dashboard; the scheduler's HTTP server (health checks) on a free local port, not 8787
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                          scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            # the workers die with this process (a killed sweep leaves no process behind); the
            # scheduler gives the plugin to every worker, restarted ones included
            from .worker_plugin import DieWithParent

            client.register_plugin(DieWithParent(os.getpid()), name="airspring-die-with-parent")
            yield client
    finally:
        for key in set(os.environ) - set(environ):
            del os.environ[key]
        os.environ.update(environ)
