"""Figures of the result objects (matplotlib, no pyplot state), a module per kind of figure: the
common ones in :mod:`.common`, the design chart in :mod:`.design`, the load range's in :mod:`.load`, the strategy's in
:mod:`.strategy`. Their functions are re-exported here, so ``from airspring import plotting;
plotting.save(...)`` keeps working."""

from .common import (log_frequency_axis, pipe_colors, plot_carding, plot_frequency_response, plot_simulation,
                     plot_step, save)
from .design import plot_design
from .load import plot_load_range
from .strategy import plot_strategy

__all__ = ["save", "plot_frequency_response", "plot_carding", "plot_step", "plot_simulation", "pipe_colors",
           "log_frequency_axis", "plot_design", "plot_strategy", "plot_load_range"]
