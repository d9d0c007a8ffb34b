"""Figures of the result objects (matplotlib, no pyplot state), a module per kind of figure: the
common ones in :mod:`.common`, a spring's characterization in :mod:`.characterization`, the design
chart in :mod:`.design` (a network's in :mod:`.network_design`), the quarter car's trade-off in :mod:`.tradeoff`, the load range's in
:mod:`.load_range`, the amplitude dependence's in :mod:`.amplitude`, the load step's (the level run) in :mod:`.load_step`, the strategy's in
:mod:`.strategy`, a sweep's design charts in :mod:`.sweep`, a fit's in :mod:`.fit`, the road run's,
switching run's, linear model's and identification's in :mod:`.runs`, the paper's own figures in
:mod:`.paper`, the static force-height characteristic in :mod:`.static`, a vehicle's modes and
road run in :mod:`.vehicle` and the explorer's in :mod:`.explore`. Their functions are re-exported here, so
``from airspring import plotting; plotting.save(...)`` keeps working.

The re-exports are lazy (PEP 562): ``from airspring import plotting`` loads no matplotlib; the first
``plotting.X`` imports the module that defines X."""

from ..lazy import lazy_exports

#: Public name -> the module (relative to this package) that defines it.
_LAZY = {
    **dict.fromkeys(("log_frequency_axis", "pipe_colors", "plot_carding", "plot_frequency_response", "plot_simulation",
                     "plot_step", "save"), ".common"),
    "plot_design": ".design",
    "plot_network_design": ".network_design",
    "plot_load_range": ".load_range",
    "plot_load_step": ".load_step",
    "plot_amplitude": ".amplitude",
    "plot_static": ".static",
    "plot_strategy": ".strategy",
    "plot_vehicle": ".vehicle",
    **dict.fromkeys(("plot_fit", "plot_fit_ellipses"), ".fit"),
    **dict.fromkeys(("plot_paper_steps", "plot_normalized_steps", "plot_paper_transmissibility",
                     "plot_transition_family", "plot_beyond"), ".paper"),
    **dict.fromkeys(("plot_views", "png_bytes"), ".explore"),
    **dict.fromkeys(("plot_road_run", "plot_switching", "plot_linear", "plot_identification"), ".runs"),
}

__all__ = ["save", "plot_frequency_response", "plot_carding", "plot_step", "plot_simulation", "pipe_colors",
           "log_frequency_axis", "plot_design", "plot_network_design", "plot_strategy", "plot_load_range", "plot_load_step", "plot_fit", "plot_fit_ellipses", "plot_road_run",
           "plot_switching", "plot_linear", "plot_identification", "plot_paper_steps", "plot_normalized_steps",
           "plot_paper_transmissibility", "plot_transition_family", "plot_beyond", "plot_views", "png_bytes", "plot_amplitude",
           "plot_static", "plot_vehicle"]


__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY, __all__)
