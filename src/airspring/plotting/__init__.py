"""Figures of the result objects (matplotlib, no pyplot state), a module per kind of figure: the
common ones in :mod:`.common`, the design chart in :mod:`.design`, the load range's in :mod:`.load`, the strategy's in
:mod:`.strategy`. Their functions are re-exported here, so ``from airspring import plotting;
plotting.save(...)`` keeps working.

The re-exports are lazy (PEP 562): ``from airspring import plotting`` loads no matplotlib; the first
``plotting.X`` imports the module that defines X."""

import importlib as _importlib
from importlib.util import find_spec as _find_spec

#: Public name -> the module (relative to this package) that defines it.
_LAZY = {
    **dict.fromkeys(("log_frequency_axis", "pipe_colors", "plot_carding", "plot_frequency_response", "plot_simulation",
                     "plot_step", "save"), ".common"),
    "plot_design": ".design",
    "plot_load_range": ".load",
    "plot_strategy": ".strategy",
}

__all__ = ["save", "plot_frequency_response", "plot_carding", "plot_step", "plot_simulation", "pipe_colors",
           "log_frequency_axis", "plot_design", "plot_strategy", "plot_load_range"]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        if not name.startswith("_") and _find_spec(f"{__name__}.{name}") is not None:
            return _importlib.import_module(f".{name}", __name__)  # a submodule, as an eager import gave it
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(_importlib.import_module(module, __name__), name)
    globals()[name] = value  # cache: later lookups do not come here
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
