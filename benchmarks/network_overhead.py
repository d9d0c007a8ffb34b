"""Issue 21 (networks): what the generalized assembly costs the old configs.

Times a bus step (examples/bus.toml, 10 mm, 10 s, the compiled CVODE engine, warm) and the linear
stiffness of the paper's rig, in the code given by PYTHONPATH; run it once against the code before
the change and once after (benchmarks/results.md, section "Networks"):

    PYTHONPATH=/path/to/old/src python benchmarks/network_overhead.py
    python benchmarks/network_overhead.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import airspring as air
from kernel_timing import best_cpu, kernel_loop  # benchmarks/kernel_timing.py
from airspring.model.compiled import CompiledModel
from airspring.model.core import Model
from airspring.signals.excitation import Step
from airspring.solvers.simulate import SolverOptions, simulate

EXAMPLES = Path(__file__).parents[1] / "examples"


def main() -> None:
    bus = air.load_config(EXAMPLES / "bus.toml").variants()[0]
    run = lambda: simulate(bus, Step(0.01, time=0.1), 10.0, n_points=2001,  # noqa: E731
                           options=SolverOptions(engine="compiled"), warn=False)
    run()
    step = best_cpu(run, 15)
    cm = CompiledModel(Model([bus], "mass"))
    u = Model([bus], "mass").equilibrium()[0]
    rates, J = np.zeros(cm.n), np.zeros((cm.n, cm.n + 2))
    n = 200_000
    kernel_loop(cm.evaluate_kernel, u, cm.P, rates, J, 10)
    kern = best_cpu(lambda: kernel_loop(cm.evaluate_kernel, u, cm.P, rates, J, n), 7) / n
    print(f"bus 10 mm step, 10 s, compiled: {step * 1e3:.1f} ms CPU (best of 15); "
          f"compiled rates + Jacobian in compiled code: {kern * 1e9:.0f} ns per call (best of 7)")


if __name__ == "__main__":
    main()
