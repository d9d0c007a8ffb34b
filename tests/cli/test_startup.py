"""Start-up: which libraries a command loads in a fresh process. Times are for
``benchmarks/startup.py``; these tests only look at ``sys.modules``, never at the clock."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import airspring

#: Libraries a closed-form command must not need.
HEAVY = ("scipy", "matplotlib", "dask", "distributed", "xarray", "h5netcdf", "tqdm", "bokeh", "tornado", "playwright")

_WRAPPER = """
import contextlib, io, json, runpy, sys
sys.argv = ["airspring"] + json.loads(sys.argv[1])
with contextlib.redirect_stdout(io.StringIO()):
    try:
        runpy.run_module("airspring", run_name="__main__", alter_sys=True)
    except SystemExit as exc:
        code = exc.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def _env():
    src = str(Path(airspring.__file__).resolve().parent.parent)
    rest = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return dict(os.environ, PYTHONPATH=os.pathsep.join([src] + rest), MPLBACKEND="Agg")


def _modules_of(*argv) -> set[str]:
    """The modules loaded by ``python -m airspring ARGV`` (which must succeed)."""
    out = subprocess.run([sys.executable, "-c", _WRAPPER, json.dumps(list(argv))], capture_output=True,
                         text=True, env=_env(), check=True)
    result = json.loads(out.stdout)
    assert result["code"] == 0, out.stderr
    return set(result["modules"])


def _baseline() -> set[str]:
    """The modules of ``import numpy, pint``: pint itself loads part of dask and scipy's top level."""
    code = "import json, sys, numpy, pint; print(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(), check=True)
    return set(json.loads(out.stdout))


def _heavy(modules) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in HEAVY)


@pytest.fixture(scope="module")
def linear_modules():
    return _modules_of("linear", "nieto2008", "--json")


@pytest.fixture(scope="module")
def baseline():
    return _baseline()


def test_presets_loads_no_heavy_library_and_no_pint():
    # the parser of every command is built, yet none of the commands' engines is imported
    mods = _modules_of("presets")
    assert _heavy(mods) == []
    assert "pint" not in mods
    assert not [m for m in mods if m.startswith(("airspring.solvers", "airspring.analysis", "airspring.sweep",
                                                 "airspring.design", "airspring.plotting",
                                                 "airspring.identification", "airspring.control.controllers",
                                                 "airspring.explore"))]


def test_linear_loads_only_the_model(linear_modules):
    loaded = [m for m in linear_modules if m.startswith("airspring.")]
    assert "airspring.model.linear" in loaded and "airspring.io.config" in loaded
    assert not [m for m in loaded if m.startswith(("airspring.solvers", "airspring.analysis", "airspring.sweep",
                                                   "airspring.design", "airspring.plotting",
                                                   "airspring.identification", "airspring.control.controllers",
                                                   "airspring.paper"))]


def test_linear_loads_no_plotting_dask_or_xarray(linear_modules, baseline):
    extra = linear_modules - baseline  # what the command loads beyond numpy and pint
    assert [m for m in extra if m.split(".")[0] in {"matplotlib", "dask", "distributed", "xarray", "h5netcdf",
                                                    "tqdm"}] == []


def test_linear_loads_no_scipy_beyond_pint(linear_modules, baseline):
    assert _heavy(linear_modules - baseline) == []
