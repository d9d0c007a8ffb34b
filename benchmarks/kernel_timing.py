"""Timing helpers of the kernel benchmarks (network_overhead, nodes_overhead, ports_rig): the least
CPU time of repeated calls, and a compiled loop over the assembly's ``evaluate`` kernel. They use no
airspring code, so the same helpers time the code before a change (PYTHONPATH) and after."""

from __future__ import annotations

import time

from numba import njit

__all__ = ["best_cpu", "kernel_loop"]


def best_cpu(fn, reps: int) -> float:
    """The least CPU time [s] of ``reps`` calls of ``fn`` (CPU, not wall: the machine is shared)."""
    out = []
    for _ in range(reps):
        t0 = time.process_time()
        fn()
        out.append(time.process_time() - t0)
    return min(out)


@njit
def kernel_loop(kernel, u, P, rates, J, n):
    """``n`` evaluations of rates and Jacobian by the compiled ``kernel`` (no Python in between)."""
    for _ in range(n):
        kernel(u, 0.0, 0.0, P, rates, J, True)
