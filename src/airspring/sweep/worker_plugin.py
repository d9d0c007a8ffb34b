"""The Dask worker plugin of a local cluster: its worker processes die with the process that
started the cluster. Imported only when a local cluster starts (it imports dask.distributed)."""

from __future__ import annotations

from distributed.diagnostics.plugin import WorkerPlugin

from ..parallel import die_with_parent

__all__ = ["DieWithParent"]


class DieWithParent(WorkerPlugin):
    """Each worker process asks the kernel for SIGKILL when ``parent`` (the pid of the process
    that started the local cluster, the workers' parent) dies: :func:`airspring.parallel.die_with_parent`,
    the initializer of the package's process pools. Dask's own watch of its parent (a thread
    that needs the GIL) stays; this one holds while a worker computes. Registered only on a local cluster."""

    def __init__(self, parent: int):
        self.parent = parent

    def setup(self, worker) -> None:
        die_with_parent(self.parent)  # exits at once if the parent is gone already
