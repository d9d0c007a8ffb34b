"""Design for the switching strategy: spring and reservoir volumes and a pipe pair over a mass range.

Nieto et al. (2008), section 5 and the conclusions: every pipe's transmissibility curve passes
through the transition point (eqs. 38-40),

.. math:: \\omega_{tr} = \\omega_s \\sqrt{2/(\\theta^2 + 1)}, \\qquad
          |X/Y|_{tr} = (\\theta^2 + 1)/(\\theta^2 - 1), \\qquad \\theta = \\sqrt{K_S/K},

and the switching strategy (the smallest-C_r pipe below f_tr, the largest above) has exactly that
floor as its peak. So the design goal is a large theta (small V_s, large V_r). The sprung mass moves
both: ``p_g = M g / A_s`` changes ``K_AS = -p_g lambda`` in proportion, and ``K_VS``, ``K_VSR``
through the absolute ``P = p_g + p_atm`` only (docs/theory.md sections 1, 9).

A design is described by a TOML spec (the format: :mod:`.spec`). Objectives (smaller is better,
the worst case over the masses):

- ``"transition"``: ``max_M |X/Y|_tr`` (eq. 40). It does not depend on the pipes (the
  transition point is a fixed point in epsilon), so the pair is chosen by the *envelope*: the RMS
  over ``band`` (uniform in log f) of ``min(|T_below(f)|, |T_above(f)|)``, the transmissibility of
  ideal switching, worst over the masses.
- ``"road"``: ``max_M a_w``, the ISO 2631-1 Wk-weighted r.m.s. acceleration of the mass on an
  ISO 8608 road at constant speed, in the frequency domain with the linear model,
  ``a_w^2 = int |W_k(f)|^2 (2 pi f)^4 |T(f)|^2 S_y(f) df`` (``S_y``: the road's temporal PSD,
  :meth:`airspring.signals.road.RoadExcitation.psd_time`). For a stationary road the ideal PSD-switching
  rule uses, per mass, the pipe of the pair with the smaller a_w. Ties (a pipe that wins at every
  mass pairs equally with any other) are broken by the envelope RMS.

:func:`design` evaluates the objective on a grid over (V_s, V_r) for every pipe pair (i < j by
C_r), vectorised over masses x volumes x pipes x frequencies with the closed forms of
:mod:`airspring.model.linear`, marks infeasible designs (f_tr outside its limits, K <= 0, a spring volume
that vanishes inside the stroke), and refines the best grid point with Nelder-Mead (bounded, in
normalised volume coordinates; infeasible points are rejected, so the refined design is feasible
and never worse than the grid's best). Units are read only from the spec; inside, all is SI.

For a quarter car (a base with ``[wheel]``) the spec may add ``[objectives]`` and ``[road]``:
then :func:`design` also computes the comfort / road-holding / travel trade-off of the passive
designs (each pipe alone, the volumes and the damper coefficient) on an ISO 8608 road, its Pareto
front and optionally a chosen design (:mod:`.tradeoff`, :attr:`DesignResult.tradeoff`).

A base with a network (``[chambers.*]``, ``[connections.*]``) is designed by
:mod:`.network_search`: any named parameters of its chambers and connections as continuous
variables (``[limits] "chambers.small.volume" = ["0.5 L", "4 L"]``) and a valve schedule, the
valve state of each operating case (``[[cases]]``), with each case's objective (the spec:
:mod:`.network_spec`; the result, :class:`NetworkDesignResult`: :mod:`.network_result`).

Modules: :mod:`.spec` (reading and validating the spec), :mod:`.tradeoff` (the quarter car's
trade-off and the Pareto filter), :mod:`.evaluate` (the objective and
constraints at many designs at once), :mod:`.search` (:func:`design`), :mod:`.result`
(:class:`DesignResult`: dict/JSON, TOML config, report, chart), :mod:`.report` (the Markdown
report); the chart is :func:`airspring.plotting.design.plot_design`. Their public names are
re-exported here; ``airspring.design.design`` is the function :func:`design`.
"""

from .evaluate import REASONS
from .result import DesignResult
from .search import design
from .spec import (OBJECTIVES, SPACINGS, TRADEOFF_OBJECTIVES, DesignSpec, InfeasibleDesignError, ObjectiveOptions,
                   TradeoffOptions, load_design_spec, parse_design_spec)
from .tradeoff import Tradeoff, pareto_mask
from .network_spec import NetworkDesignSpec
from .network_result import NetworkDesignResult

__all__ = ["DesignSpec", "ObjectiveOptions", "TradeoffOptions", "DesignResult", "Tradeoff", "InfeasibleDesignError",
           "load_design_spec", "parse_design_spec", "design", "pareto_mask", "OBJECTIVES", "SPACINGS",
           "TRADEOFF_OBJECTIVES", "REASONS", "NetworkDesignSpec", "NetworkDesignResult"]
