"""Parameter sweeps from a TOML spec, run serially or on Dask, resumable, written as NetCDF, and
design charts of their results. The spec is read in :mod:`.spec`; :mod:`.variables` names the
results of a variant, :mod:`.chunk` computes them, :mod:`.store` keeps finished chunks on disk,
:mod:`.cluster` provides the Dask client (its workers die with their parent through the plugin
of :mod:`.worker_plugin`), :mod:`.assemble` builds the Dataset and :mod:`.run` drives
it all (:func:`run_sweep`). The chart is :func:`airspring.plotting.sweep.design_chart`, re-exported
here lazily (importing this package loads no matplotlib). The public names are re-exported here."""

from .run import run_sweep
from .spec import METHODS, SPACINGS, FrequencyOptions, StepOptions, SweepSpec, VaryAxis, load_spec, parse_spec

__all__ = ["SweepSpec", "VaryAxis", "FrequencyOptions", "StepOptions", "load_spec", "parse_spec",
           "run_sweep", "design_chart", "METHODS", "SPACINGS"]


def __getattr__(name: str):
    if name == "design_chart":  # matplotlib only when the chart is wanted
        from ..plotting.sweep import design_chart

        return design_chart
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
