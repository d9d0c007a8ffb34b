"""Start-up time of a closed-form command: ``airspring linear nieto2008 --json`` in a fresh process
against a fresh ``python -c "import numpy, pint"``, the libraries the command cannot do without.

    python benchmarks/startup.py [--repeat 7]

Both commands run with this interpreter, alternately (so a passing load hits both alike); each
figure is the best of ``--repeat`` wall-clock times (``time.perf_counter`` around the subprocess).
The target of the issue "Fast start" is a ratio of at most 2. Nothing here asserts.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import airspring  # light: locates the package to run, imports nothing heavy

COMMAND = ["-m", "airspring", "linear", "nieto2008", "--json"]
BASELINE = ["-c", "import numpy, pint"]


def _env() -> dict[str, str]:
    """This process's environment, with the airspring being benchmarked first on the path."""
    src = str(Path(airspring.__file__).resolve().parent.parent)
    rest = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return dict(os.environ, PYTHONPATH=os.pathsep.join([src] + rest))


def _wall(args: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *args], env=env, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def measure(repeat: int = 7) -> dict:
    """Best-of-``repeat`` wall times [s] of the command and of the baseline, and their ratio."""
    env = _env()
    best_cmd = best_base = math.inf
    for _ in range(repeat):
        best_base = min(best_base, _wall(BASELINE, env))
        best_cmd = min(best_cmd, _wall(COMMAND, env))
    return {"command_s": best_cmd, "baseline_s": best_base, "ratio": best_cmd / best_base, "repeat": repeat}


def line(r: dict) -> str:
    """The Markdown paragraph of the results file."""
    return (f"`airspring linear nieto2008 --json` in a fresh process: {r['command_s']:.3f} s; "
            f"`python -c \"import numpy, pint\"`: {r['baseline_s']:.3f} s; ratio **{r['ratio']:.2f}** "
            f"(target <= 2; best of {r['repeat']}, run alternately).")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="runs of each command; the best counts (default 7)")
    r = measure(ap.parse_args().repeat)
    print(line(r))


if __name__ == "__main__":
    main()
