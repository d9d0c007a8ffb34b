"""Run time of ``airspring amplitude`` (issue 20 item 3): the default sweep (steps and sine travel
amplitudes of 1, 2.5, 5, 10, 20 mm) on ``examples/bus.toml`` and on the preset ``nieto2008``.

    python benchmarks/amplitude.py [--repeat 3]

Each run is the whole command in a fresh process (``--json`` to /dev/null): start-up, the config,
the step sweep (five nonlinear step runs, log decrement), the sine sweep (five describing
functions by harmonic balance, each a fixed point f = f_n of a few steady states). The first run
of a worktree also compiles the model core (numba, cached on disk): it is run once before timing.
Reported: the best wall-clock time of ``--repeat`` runs and its CPU time (user + system, which a
loaded machine inflates far less). The command is new: no before. Nothing here asserts.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUS = str(ROOT / "examples" / "bus.toml")
CASES = {"bus (examples/bus.toml, 1 pipe), both sweeps": [BUS],
         "bus, --sweep step": [BUS, "--sweep", "step"],
         "bus, --sweep sine": [BUS, "--sweep", "sine"],
         "nieto2008 (4 pipes), both sweeps": ["nieto2008"]}


def _run(argv) -> tuple[float, float]:
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-m", "airspring", "amplitude", *argv, "--json"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"airspring amplitude {' '.join(argv)} failed")
    return wall, usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    print("| config | wall [s] (best of %d) | CPU [s] |" % args.repeat)
    print("|---|---|---|")
    for label, argv in CASES.items():
        _run(argv)  # compile caches warm
        runs = [_run(argv) for _ in range(args.repeat)]
        wall, cpu = min(runs)
        print(f"| {label} | {wall:.2f} | {cpu:.2f} |")


if __name__ == "__main__":
    main()
