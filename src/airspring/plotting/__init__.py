"""Figures of the result objects (matplotlib, no pyplot state): the functions live in
:mod:`.common` and are re-exported here, so ``from airspring import plotting; plotting.save(...)``
keeps working. The strategy's figure lives in :mod:`.strategy` (:func:`plot_strategy`)."""

from .common import (log_frequency_axis, pipe_colors, plot_carding, plot_frequency_response, plot_simulation,
                     plot_step, save)
from .strategy import plot_strategy

__all__ = ["save", "plot_frequency_response", "plot_carding", "plot_step", "plot_simulation", "pipe_colors",
           "log_frequency_axis", "plot_strategy"]
