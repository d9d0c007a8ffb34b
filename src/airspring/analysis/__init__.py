"""Analyses of a suspension, each returning a result object with ``.plot()``, ``.to_csv()``,
``.to_dict()`` and ``.table()`` (:class:`airspring.io.results.Result`).

* :func:`dynamic_stiffness` -- stiffness rig, modulus and phase, linear (eq. 24) or nonlinear;
* :func:`transmissibility` -- mass rig, X/Y, linear (eq. 30) or nonlinear;
* :func:`carding` -- the steady-state force-height loop, energy per cycle, loss angle;
* :func:`step_response` -- mass rig step, f_n and damping by logarithmic decrement;
* :func:`bump_response` -- a (1 - cos) bump of the base or road crossed at a speed;
* :func:`load_range` -- the linear suspension across a range of sprung masses at the levelling
  valve's static solution (same height): f_n, damping ratio, transmissibility against load.

A suspension with several pipes is analysed pipe by pipe; results hold one row per pipe. The
evaluation of the switching strategy against its oracle and the passive pipes lives in
:mod:`.strategy` (not re-exported here); :mod:`.common` holds the helpers the analyses share.

The re-exports are lazy (PEP 562): ``from airspring import analysis`` imports no analysis module;
``analysis.X`` imports the one that defines X (a command loads only what it uses).
"""

from ..lazy import lazy_exports

# `carding` is both a submodule and its function: imported eagerly, so that importing the submodule
# (which binds the package attribute to the module) cannot hide the function. It is light.
from .carding import CardingResult, carding  # noqa: E402

#: Public name -> the module (relative to this package) that defines it.
_LAZY = {
    **dict.fromkeys(("FrequencyResponse", "dynamic_stiffness", "transmissibility"), ".frequency"),
    **dict.fromkeys(("LoadRangeResult", "load_range"), ".load"),
    **dict.fromkeys(("StepResult", "bump_response", "log_decrement", "static_equilibrium", "step_response"), ".step"),
}

__all__ = ["FrequencyResponse", "dynamic_stiffness", "transmissibility", "CardingResult", "carding",
           "StepResult", "step_response", "bump_response", "log_decrement", "static_equilibrium", "LoadRangeResult", "load_range"]


__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY, __all__)
