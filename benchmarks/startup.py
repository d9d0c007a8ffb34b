"""Start-up time of the commands against a fresh ``python -c "import numpy, pint"``, the libraries
a command cannot do without.

    python benchmarks/startup.py [--repeat 7] [--only linear,step] [--before OLD/src]

Each command runs in a fresh process with this interpreter: ``airspring linear nieto2008 --json``
to its end (closed form, it computes nothing worth timing); the others (``stiffness``,
``transmissibility``, ``step``, ``road``, ``fit``, ``carding``, ``strategy``, ``level``,
``design``) up to the moment their computation starts, i.e. the first call of the function that
computes (``dynamic_stiffness``, ``step_response``,
``road_run``, ``fit``, ...): the process is stopped there, after parsing the arguments, loading
the config and importing everything the command imports before it computes. (What the computation
itself imports, e.g. numba for the compiled march, is its own time, not start-up.)
The stop is an import hook that wraps the function once its module has been executed; it adds
nothing measurable. All commands and the baseline run alternately (so a passing load hits them
alike); each figure is the best of ``--repeat`` wall-clock times (``time.perf_counter`` around the
subprocess). ``--before OLD/src`` (the ``src`` of another checkout, e.g. ``git archive REV src``)
measures that version of every command too, in the same run, alternating with this one.
The target of issue 18 item 4 is a ratio of at most 2. Nothing here asserts.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import airspring  # light: locates the package to run, imports nothing heavy

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"

BASELINE = ["-c", "import numpy, pint"]

#: name -> (command line after ``airspring``, (module, function) that starts the computation, or None:
#: run to the end).
COMMANDS: dict[str, tuple[list[str], tuple[str, str] | None]] = {
    "linear": (["linear", "nieto2008", "--json"], None),
    "stiffness": (["stiffness", "nieto2008", "--model", "linear", "--json"],
                  ("airspring.analysis.frequency", "dynamic_stiffness")),
    "transmissibility": (["transmissibility", "nieto2008", "--json"],
                         ("airspring.analysis.frequency", "transmissibility")),
    "step": (["step", str(EXAMPLES / "bus.toml"), "--size", "10mm", "--json"],
             ("airspring.analysis.step", "step_response")),
    "road": (["road", str(EXAMPLES / "quarter_car.toml"), "--duration", "5s", "--json"],
             ("airspring.analysis.quarter_car", "road_run")),
    "fit": (["fit", "nieto2008", f"step@cr1e-7:{EXAMPLES / 'identification' / 'step.csv'}",
             "--free", "pipes.cr1e-7.restriction", "--model", "nonlinear", "--json"],
            ("airspring.fit.solve", "fit")),
    "carding": (["carding", "nieto2008", "--json"], ("airspring.analysis.carding", "carding")),
    "strategy": (["strategy", str(EXAMPLES / "quarter_car.toml"), "--json"],
                 ("airspring.analysis.strategy.evaluate", "evaluate_strategy")),
    "level": (["level", str(EXAMPLES / "quarter_car.toml"), "--load", "400kg", "--json"],
              ("airspring.analysis.levelling", "level")),
    "design": (["design", str(EXAMPLES / "design" / "bus.toml"), "--json"], ("airspring.design.search", "design")),
}

#: Runs ``python -m airspring ARGV`` in this process; if a (module, function) is given, the first
#: call of that function ends the process with status 0 (its module is wrapped as it is imported).
_WRAPPER = """
import importlib.abc, json, os, runpy, sys
argv, stop = json.loads(sys.argv[1])
if stop:
    module, function = stop

    def _stop(*a, **k):
        sys.stdout.flush()
        os._exit(0)

    class _Loader(importlib.abc.Loader):
        def __init__(self, inner):
            self.inner = inner
        def create_module(self, spec):
            return self.inner.create_module(spec)
        def exec_module(self, mod):
            self.inner.exec_module(mod)
            setattr(mod, function, _stop)

    class _Finder(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path, target=None):
            if name != module:
                return None
            sys.meta_path.remove(self)
            spec = importlib.util.find_spec(name)
            spec.loader = _Loader(spec.loader)
            return spec

    import importlib.util
    sys.meta_path.insert(0, _Finder())
sys.argv = ["airspring"] + argv
try:
    runpy.run_module("airspring", run_name="__main__", alter_sys=True)
except SystemExit as exc:
    if exc.code not in (0, None):
        raise
sys.exit(3 if stop else 0)  # a stop that was never reached is an error of the benchmark
"""


def _env(src: str | None = None) -> dict[str, str]:
    """This process's environment, with the airspring being benchmarked (``src``, default this one)
    first on the path."""
    src = src or str(Path(airspring.__file__).resolve().parent.parent)
    rest = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return dict(os.environ, PYTHONPATH=os.pathsep.join([src] + rest), MPLBACKEND="Agg")


def command_args(name: str) -> list[str]:
    """The interpreter arguments that start command ``name`` and stop where it computes."""
    argv, stop = COMMANDS[name]
    return ["-c", _WRAPPER, json.dumps([argv, stop])]


def _wall(args: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *args], env=env, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def measure(repeat: int = 7, only: list[str] | None = None, before: str | None = None) -> dict:
    """Best-of-``repeat`` wall times [s] of each command and of the baseline, and their ratios;
    with ``before`` (another checkout's ``src``) that version's too, in the same run."""
    env, env_before = _env(), (_env(before) if before else None)
    names = only or list(COMMANDS)
    best = dict.fromkeys(["baseline", *names], math.inf)
    best_before = dict.fromkeys(names, math.inf)
    for _ in range(repeat):
        best["baseline"] = min(best["baseline"], _wall(BASELINE, env))
        for n in names:
            best[n] = min(best[n], _wall(command_args(n), env))
            if env_before is not None:
                best_before[n] = min(best_before[n], _wall(command_args(n), env_before))
    base = best["baseline"]
    out = {"baseline_s": base, "repeat": repeat, "before": before, "commands": {}}
    for n in names:
        row = {"argv": COMMANDS[n][0], "stop": COMMANDS[n][1], "s": best[n], "ratio": best[n] / base}
        if env_before is not None:
            row.update(before_s=best_before[n], before_ratio=best_before[n] / base)
        out["commands"][n] = row
    return out


def line(r: dict) -> str:
    """The Markdown table of the results file."""
    cmp = r.get("before") is not None
    rows = [f"`python -c \"import numpy, pint\"`: {r['baseline_s']:.3f} s (best of {r['repeat']}, all run "
            "alternately in one run). Target: ratio <= 2.", "",
            "| command | " + ("before [s] | before ratio | " if cmp else "") + "start-up [s] | ratio |",
            "|---|" + ("---:|---:|" if cmp else "") + "---:|---:|"]
    for n, c in r["commands"].items():
        where = "to its end" if c["stop"] is None else f"to `{c['stop'][1]}()`"
        was = f"{c['before_s']:.3f} | {c['before_ratio']:.2f} | " if cmp else ""
        rows.append(f"| `{n}` ({where}) | {was}{c['s']:.3f} | **{c['ratio']:.2f}** |")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="runs of each command; the best counts (default 7)")
    ap.add_argument("--only", default=None,
                    help="comma-separated commands (default: all of " + ", ".join(COMMANDS) + ")")
    ap.add_argument("--before", metavar="SRC", help="also measure the airspring in SRC (another checkout's src)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = ap.parse_args()
    r = measure(a.repeat, a.only.split(",") if a.only else None, a.before)
    print(json.dumps(r, indent=1) if a.json else line(r))


if __name__ == "__main__":
    main()
