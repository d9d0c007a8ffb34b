"""Evaluation of the operating strategy (Nieto et al. 2008, section 5; docs/theory.md section 9).

Every transmissibility curve of the linear model passes through the transition point
``(f_tr, |X/Y|_tr)`` of eqs. (39), (40), whatever the pipe's restriction C_r. Below f_tr the
smallest-C_r pipe transmits least, above it the largest-C_r pipe does, so a valve that switches
between those two pipes at f_tr follows the lower envelope of the two curves, whose maximum is
``|X/Y|_tr`` itself. :func:`evaluate_strategy` checks that promise on the nonlinear model: on one
excitation it runs

* ``switching``: the valve driven by a realisable controller (:mod:`airspring.solvers.switching`):
  ``"known"`` (:class:`~airspring.control.controllers.KnownFrequency`, the excitation frequency known, with
  a small hysteresis and dwell), ``"estimated"``
  (:class:`~airspring.control.controllers.ZeroCrossingFrequency`, the frequency estimated from zero
  crossings of the base acceleration) or ``"psd"`` (:class:`~airspring.control.controllers.PSDRule`, a
  sliding Welch PSD of the base acceleration for broadband input);
* ``oracle``: the same switching with perfect knowledge: for sine-type excitations
  :class:`~airspring.control.controllers.KnownFrequency` with no hysteresis and no minimum dwell; for roads
  :class:`TruePSDRule`, the PSD rule fed with the true spectrum (the ISO 8608 PSD of a generated
  road, or a non-causal centred window of a measured one);
* every pipe of the suspension as a passive suspension
  (:class:`~airspring.control.controllers.FixedValve`),

all through the same integrator (:func:`~airspring.solvers.switching.simulate_switching`) on the same
excitation, and measures each run (:class:`StrategyRun`).

Excitations (``excitation_kind``):

* ``"stepped"``: :class:`~airspring.signals.excitation.SteppedSine` dwells at log-spaced frequencies over
  the band, with the transition frequency included among them: the switching envelope peaks
  exactly there, so leaving it out would hide the value the acceptance test is about. The
  transmissibility of a dwell is the ratio of the least-squares sine fits (with an offset) of x
  and y over the whole periods in the last half of the dwell (at least one period), where the
  transient of the previous dwell and of a switch has decayed;
* ``"chirp"``: :class:`~airspring.signals.excitation.Chirp`, logarithmic over the band;
* ``"startstop"``: :class:`~airspring.signals.excitation.RunUpDown`, band[0] -> band[1] -> band[0]
  (the run-up and run-down of a machine);
* ``"road"``: :class:`~airspring.signals.road.RoadExcitation`, an ISO 8608 road of a class at a speed,
  or a measured profile from CSV.

Metrics of a run (:class:`StrategyRun`):

* ``rms_transmissibility``, ``peak_transmissibility`` [-]: stepped: the RMS and the maximum of the
  per-dwell amplitude ratios ``|X/Y|`` over the dwell frequencies; other excitations: of the H1
  estimate ``|P_yx / P_yy|`` (:func:`scipy.signal.csd`, :func:`scipy.signal.welch` over the whole
  run, Hann segments of ``StrategyOptions.segment`` seconds, half overlap) over its frequency bins
  inside the band. For a switching run H1 is the best linear fit of a time-varying system, and a
  fast sweep never reaches the steady state: compare runs with each other, not with eq. (30);
* ``wk_rms_acceleration`` [m/s^2]: the ISO 2631-1 Wk-weighted RMS of the mass acceleration
  (:func:`airspring.signals.comfort.weighted_rms`), the acceleration taken from the model's force,
  ``a = F / M - g``, exactly the right-hand side of the integrated Newton equation;
* ``rms_rattle``, ``max_rattle`` [m]: RMS and largest modulus of the spring deflection
  ``z - z0 = x - y``;
* ``switches``: valve switches in the run;
* for the switching run, where measurable, the estimator's delay (:func:`crossing_delays`): the
  time from the true frequency crossing f_tr to the estimate crossing it (``delay_s``), and to
  the valve actually switching (``switch_delay_s``).

The package, by job: :mod:`.options` (what an evaluation takes: :class:`StrategyOptions`, the
excitation kinds and controllers), :mod:`.oracle` (:class:`TruePSDRule`), :mod:`.measures` (the
transmissibility estimates and delays of a run, pure functions), :mod:`.result`
(:class:`StrategyRun`, :class:`StrategyResult`: tables, JSON, CSV; the figure is
:func:`airspring.plotting.strategy.plot_strategy`) and :mod:`.evaluate` (:func:`evaluate_strategy`,
its runs in worker processes through :func:`airspring.parallel.run_parallel`; the runs and their
excitations in :mod:`.runs`), :mod:`.network` (the evaluation of a network's valve states,
:func:`~.network.evaluate_network`, with the envelope oracle) and
:mod:`.stiffness` (stiffness switching on a network's valve states: the crossing frequencies and
lower envelope of their transmissibilities, :func:`~.stiffness.crossing_frequencies`). Every public
name of the pipe strategy is importable from here; the stiffness functions from :mod:`.stiffness`.
"""

from .evaluate import evaluate_strategy
from .measures import (crossing_delays, dwell_transmissibility, h1_transmissibility, sine_fit, stepped_frequencies,
                       sweep_transmissibility)
from .options import CONTROLLERS, DEFAULT_DURATION, KINDS, SINE_KINDS, StrategyOptions
from .oracle import TruePSDRule
from .result import METRIC_UNITS, METRICS, StrategyResult, StrategyRun

__all__ = ["KINDS", "CONTROLLERS", "METRICS", "StrategyOptions", "TruePSDRule", "StrategyRun",
           "StrategyResult", "evaluate_strategy", "stepped_frequencies", "sine_fit", "dwell_transmissibility",
           "h1_transmissibility", "crossing_delays"]
