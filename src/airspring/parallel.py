"""Worker processes of the package: the one place that starts a process pool.

:func:`run_parallel` maps a function over tasks (results in task order; in this process when
``workers`` is 1), :func:`process_pool` is the pool it uses, for callers that submit work as it
comes (the figures of :mod:`airspring.paper.reproduce`). The pool forks where the platform can
(spawn would re-run a calling script without a main guard), and its workers die with the process
that started them: on Linux each worker asks the kernel for SIGKILL when its parent dies
(``prctl(PR_SET_PDEATHSIG)``); elsewhere that request is silently left out.
"""

from __future__ import annotations

import numbers
import os
import signal
import sys
from typing import Callable, Iterable

from .errors import InputError

__all__ = ["available_cores", "check_workers", "can_fork", "die_with_parent", "process_pool", "run_parallel",
           "progress_bar"]

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the platform tells, else
    ``os.cpu_count()``), >= 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def check_workers(workers) -> int:
    """``workers`` as an int >= 1; None: :func:`available_cores`."""
    if workers is None:
        return available_cores()
    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1:
        raise InputError(f"workers = {workers!r}: must be an integer >= 1 (or None: the cores available)")
    return int(workers)


def can_fork() -> bool:
    """Whether the platform has the ``fork`` start method."""
    import multiprocessing

    return "fork" in multiprocessing.get_all_start_methods()


def die_with_parent(parent: int) -> None:
    """Pool initializer (also of the sweeps' Dask workers): have the kernel SIGKILL this worker when its parent dies (Linux); nothing
    where prctl is unavailable. Exits at once if the parent died before the request was made."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) != 0:
            return
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:
        os._exit(1)


def process_pool(workers: int):
    """A :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers`` processes (fork where
    available) whose workers die with this process. Use it as a context manager."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    context = multiprocessing.get_context("fork" if can_fork() else None)
    return ProcessPoolExecutor(max_workers=check_workers(workers), mp_context=context,
                               initializer=die_with_parent, initargs=(os.getpid(),))


def progress_bar(total: int, desc: str, enabled: bool | None, unit: str = "run"):
    """A tqdm bar on stderr; ``enabled=None`` shows it only on a terminal."""
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, disable=(None if enabled is None else not enabled), leave=False, unit=unit)


def run_parallel(fn: Callable, tasks: Iterable, workers: int | None = None, *, progress: bool | None = False,
                 desc: str = "", on_done: Callable | None = None) -> list:
    """``[fn(task) for task in tasks]``, in worker processes.

    Parameters
    ----------
    fn : callable
        A module-level function of one argument (worker processes pickle it, its tasks and
        results).
    tasks : iterable
    workers : int or None
        Processes, >= 1; None: :func:`available_cores`. 1, or a single task: in this process,
        without a pool. Never more processes than tasks.
    progress : bool or None
        A progress bar over the tasks on stderr (None: only on a terminal).
    desc : str
        The bar's label.
    on_done : callable, optional
        Called as ``on_done(i, result)`` in this process when task ``i`` has finished.

    Returns
    -------
    list
        The results in the order of ``tasks``. A task's exception is raised here (the tasks not
        started yet are cancelled).
    """
    tasks = list(tasks)
    n = min(check_workers(workers), max(len(tasks), 1))
    out: list = [None] * len(tasks)
    with progress_bar(len(tasks), desc, progress) as bar:
        if n == 1:
            for i, task in enumerate(tasks):
                out[i] = fn(task)
                bar.update(1)
                if on_done is not None:
                    on_done(i, out[i])
            return out
        from concurrent.futures import as_completed

        with process_pool(n) as pool:
            futures = {pool.submit(fn, task): i for i, task in enumerate(tasks)}
            try:
                for fut in as_completed(futures):
                    out[futures[fut]] = fut.result()
                    bar.update(1)
                    if on_done is not None:
                        on_done(futures[fut], out[futures[fut]])
            except BaseException:
                pool.shutdown(wait=True, cancel_futures=True)
                raise
    return out
