"""Parameter sweeps from a TOML spec, run serially or on Dask, resumable, written as NetCDF, and
design charts of their results. The code lives in :mod:`.sweep`; its public names are re-exported
here."""

from .sweep import (METHODS, SPACINGS, FrequencyOptions, StepOptions, SweepSpec, VaryAxis, design_chart, load_spec,
                    parse_spec, run_sweep)

__all__ = ["SweepSpec", "VaryAxis", "FrequencyOptions", "StepOptions", "load_spec", "parse_spec",
           "run_sweep", "design_chart", "METHODS", "SPACINGS"]
