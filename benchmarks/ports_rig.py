"""Issue 21 (linked corners): what an evaluation of the ports rig costs against the mass rig.

The rates and the Jacobian of one design, in the Python core (:meth:`Model.evaluate`) and in the
compiled kernel (a loop in compiled code), for

* the bus (examples/bus.toml, one spring, a 3 kN s/m damper) on the mass rig and on the ports rig
  (the same equations with M = 1 kg, g = 0);
* the quarter car's corner (examples/quarter_car.toml, cr1e-6, damper, stops) on the mass rig, and
  two of them linked by a pipe (model.corner_group) on the ports rig;

and the linear full car (examples/full_car.toml against examples/full_car_linked.toml). CPU
times, best of several (the machine is shared); benchmarks/results.md, section "Ports rig".

    python benchmarks/ports_rig.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import airspring as air
from kernel_timing import best_cpu, kernel_loop  # benchmarks/kernel_timing.py
from airspring.config.vehicle_config import load_vehicle
from airspring.model.compiled import CompiledModel
from airspring.model.components import Pipe
from airspring.model.core import Model
from airspring.model.corner_group import corner_group
from airspring.model.network import Connection
from airspring.model.vehicle import Damper
from airspring.model.vehicle_linear import VehicleLinear

EXAMPLES = Path(__file__).parents[1] / "examples"


def _costs(model):
    """(Python core [us], compiled kernel [ns]) per evaluation with the Jacobian."""
    u = model.equilibrium()
    e = np.zeros(1)
    py = best_cpu(lambda: [model.evaluate(u, e, jacobian=True, want_signals=False) for _ in range(200)], 5) / 200
    cm = CompiledModel(model)
    rates, J = np.zeros(cm.n), np.zeros((cm.n, cm.n + 2))
    kernel_loop(cm.evaluate_kernel, u[0], cm.P, rates, J, 10)
    n = 100_000
    kern = best_cpu(lambda: kernel_loop(cm.evaluate_kernel, u[0], cm.P, rates, J, n), 5) / n
    return py * 1e6, kern * 1e9


def main() -> None:
    bus = air.load_config(EXAMPLES / "bus.toml").variants()[0].replace(damper=Damper(coefficient=3000.0))
    corner = air.load_config(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-6")
    link = Connection("axle", "FL.spring", "FR.spring", Pipe("axle", law="pipe", diameter=6e-3, length=1.5))
    pair = corner_group([("FL", corner), ("FR", corner)], [link])
    rows = [("bus, mass rig", Model([bus], "mass")), ("bus, ports rig", Model([bus], "ports")),
            ("quarter-car corner, mass rig", Model([corner], "mass")),
            ("two linked corners, ports rig", Model([pair], "ports"))]
    for name, model in rows:
        py, kern = _costs(model)
        print(f"{name:32s} n = {model.n:2d}: Python core {py:7.1f} us, compiled {kern:6.0f} ns per evaluation "
              "(rates + Jacobian)")
    for path in ("full_car.toml", "full_car_linked.toml"):
        v = load_vehicle(EXAMPLES / path)[0]
        t = best_cpu(lambda: VehicleLinear.from_vehicle(v), 5)
        lin = VehicleLinear.from_vehicle(v)
        print(f"{path:32s} linear vehicle: {t * 1e3:.1f} ms CPU, {lin.A.shape[0]} states")


if __name__ == "__main__":
    main()
