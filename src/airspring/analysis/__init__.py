"""Analyses of a suspension, each returning a result object (arrays per pipe, the linear model for
comparison, validity notes) with ``.to_dict()``, ``.to_csv()``, ``.plot()`` and ``.table()`` (the
result protocol, :class:`airspring.io.results.Result`).

* :func:`dynamic_stiffness` -- stiffness rig, modulus and phase, linear (eq. 24) or nonlinear;
* :func:`transmissibility` -- mass rig or quarter car, X/Y, linear (eq. 30) or nonlinear;
* :func:`carding` -- the steady-state force-height loop, energy per cycle, loss angle;
* :func:`step_response` -- mass rig step, f_n and damping by logarithmic decrement;
* :func:`bump_response` -- a (1 - cos) bump of the base or road crossed at a speed;
* :func:`amplitude_dependence` -- f_n and damping ratio against step size and sine amplitude
  (log decrement of nonlinear steps; the describing function by harmonic balance);
* :func:`load_range` -- the linear suspension across a range of sprung masses at the levelling
  valve's static solution (same height): f_n, damping ratio, transmissibility against load.

Modules: :mod:`.frequency` (dynamic stiffness and transmissibility), :mod:`.carding`,
:mod:`.step` (step and bump responses), :mod:`.amplitude` (the amplitude dependence), :mod:`.load_range` (the load range), :mod:`.conductance` (the
equivalent linearization at an amplitude and a pipe's equivalent conductance), :mod:`.load_step`
(a load step and the levelling valve re-levelling, ``airspring level``), :mod:`.quarter_car` (the
quarter car's road runs and linear responses), :mod:`.static` (the static force-height characteristic),
:mod:`.vehicle_road` and :mod:`.vehicle` (a half or full car's linear road run and its report with
the modes; its corners' pipes at their equivalent resistance at the run's travel,
:mod:`.vehicle_equivalent`), :mod:`.vehicle_march` and :mod:`.vehicle_march_result` (the nonlinear vehicle marched over
the road, and its result), :mod:`.strategy` (the switching strategy against
its oracle and the passive pipes; not re-exported here) and :mod:`.common` (the helpers the analyses
share). A suspension with several pipes is analysed pipe by pipe; results hold one row per pipe.

The re-exports are lazy (PEP 562): ``from airspring import analysis`` imports no analysis module;
``analysis.X`` imports the one that defines X (a command loads only what it uses)."""

from ..lazy import lazy_exports

# `carding` and `load_range` are both a submodule and its function: imported eagerly, so that
# importing the submodule (which binds the package attribute to the module) cannot hide the
# function. They are light.
from .carding import CardingResult, carding  # noqa: E402
from .load_range import LoadRangeResult, load_range  # noqa: E402

#: Public name -> the module (relative to this package) that defines it.
_LAZY = {
    **dict.fromkeys(("FrequencyResponse", "dynamic_stiffness", "transmissibility"), ".frequency"),
    **dict.fromkeys(("StepResult", "bump_response", "log_decrement", "static_equilibrium", "step_response"), ".step"),
    **dict.fromkeys(("AmplitudeResult", "amplitude_dependence"), ".amplitude"),
}

__all__ = ["FrequencyResponse", "dynamic_stiffness", "transmissibility", "CardingResult", "carding",
           "StepResult", "step_response", "bump_response", "log_decrement", "static_equilibrium", "LoadRangeResult", "load_range",
           "AmplitudeResult", "amplitude_dependence"]


__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY, __all__)
