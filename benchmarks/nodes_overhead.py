"""Issue 21 (boundary nodes, levelling in a network): what they cost the old configs.

Times one compiled rates + Jacobian evaluation of the bus (no nodes, no levelling) and of the
quarter car with its levelling valve (the valve's kernel now a function of its own,
``model/levelling_kernel.py``), and a level run of the quarter car (+30 kg, 12 s, compiled CVODE), in
the code given by PYTHONPATH; run once against the code before the change and once after
(benchmarks/results.md, section "Boundary nodes"):

    PYTHONPATH=/path/to/old/src python benchmarks/nodes_overhead.py
    python benchmarks/nodes_overhead.py
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

import airspring as air
from kernel_timing import best_cpu, kernel_loop  # benchmarks/kernel_timing.py
from airspring.analysis.load_step import level
from airspring.model.compiled import CompiledModel
from airspring.model.core import Model

EXAMPLES = Path(__file__).parents[1] / "examples"


def _kernel(model) -> float:
    cm = CompiledModel(model)
    u = model.equilibrium()[0]
    if model.levelling is not None:  # the fill valve open
        u[model.levelling.start:model.levelling.start + model.levelling.stages] = -0.01
    rates, J = np.zeros(cm.n), np.zeros((cm.n, cm.n + 2))
    n = 200_000
    kernel_loop(cm.evaluate_kernel, u, cm.P, rates, J, 10)
    return best_cpu(lambda: kernel_loop(cm.evaluate_kernel, u, cm.P, rates, J, n), 7) / n


def main() -> None:
    warnings.simplefilter("ignore")
    bus = air.load_config(EXAMPLES / "bus.toml").variants()[0]
    car = air.load_config(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-6")
    kb = _kernel(Model([bus], "mass"))
    kq = _kernel(Model([car], "quarter", levelling=True))
    run = lambda: level(car, 30.0, 12.0, warn=False)  # noqa: E731
    run()
    lr = best_cpu(run, 5)
    print(f"bus kernel {kb * 1e9:.0f} ns, quarter car + levelling kernel {kq * 1e9:.0f} ns (best of 7 x 200000); "
          f"level run +30 kg, 12 s: {lr * 1e3:.0f} ms CPU (best of 5)")


if __name__ == "__main__":
    main()
