"""The oracle of the PSD rule on roads: :class:`TruePSDRule`, the rule fed with the true spectrum."""

from __future__ import annotations

import math

import numpy as np

from ...control.controllers import PSDRule, psd_score, psd_weight
from ...model.linear import LinearModel
from ...signals.road import RoadExcitation

__all__ = ["TruePSDRule"]


class TruePSDRule(PSDRule):
    """:class:`~airspring.control.controllers.PSDRule` with perfect knowledge of the spectrum (the oracle of
    road runs), without hysteresis or minimum dwell.

    For a generated ISO 8608 road the base acceleration's PSD is known exactly,
    ``S_a(f) = (2 pi f)^4 G(f)`` with ``G`` from :meth:`RoadExcitation.psd_time`; it is stationary,
    so the decision is made once, before the run, on a fine frequency grid (``grid`` points up to
    the control Nyquist frequency). For any other excitation (a measured profile) the Welch PSD of
    the true base acceleration over a window centred on the current time (non-causal: half of it
    lies in the future) replaces the rule's trailing window.

    The decision is the rule's: the energy the better pipe saves on each side of f_tr
    (:func:`~airspring.control.controllers.psd_score` of the weight
    :func:`~airspring.control.controllers.psd_weight` times the PSD); 'above' when
    ``-sum_{f > f_tr} w S > sum_{f < f_tr} w S``.

    Parameters
    ----------
    f_transition, below, above, linear_below, linear_above, comfort
        As :class:`~airspring.control.controllers.PSDRule`.
    window, update_period : float
        Centred window and decision period for a measured profile [s].
    grid : int
        Frequency points of the exact decision.
    """

    def __init__(self, f_transition, below, above, linear_below: LinearModel, linear_above: LinearModel, *,
                 window: float = 4.0, update_period: float = 0.25, comfort: bool = True, grid: int = 20000):
        super().__init__(f_transition, below, above, linear_below, linear_above, window=window,
                         update_period=update_period, comfort=comfort, hysteresis=0.0, min_dwell=0.0)
        self.grid = int(grid)

    def true_score(self, f: np.ndarray, psd_accel: np.ndarray) -> float:
        """``E_above / E_below`` of a base-acceleration PSD [(m/s^2)^2/Hz] given at frequencies f
        [Hz] (uniform grid, f > 0); inf when nothing is saved below f_tr (also when nothing is
        saved at all, where :meth:`score` gives None: the oracle always decides)."""
        sc = psd_score(f, psd_weight(f, self.lin_b, self.lin_a, comfort=self.comfort) * psd_accel, self.f_tr)
        return math.inf if sc is None else sc

    def reset(self, positions, control_period, excitation):
        super().reset(positions, control_period, excitation)
        self.fixed = isinstance(excitation, RoadExcitation) and excitation.road_class is not None
        if self.fixed:
            f = np.linspace(0.0, 0.5 / control_period, self.grid + 1)[1:]
            s_a = (2 * np.pi * f) ** 4 * excitation.psd_time(f)
            self.score_value = self.true_score(f, s_a)
            self.state = self.index(self.above if self.score_value > 1 else self.below)
            return self.state
        end = float(getattr(excitation, "duration", 0.0) or 0.0)
        tt = np.arange(-1, int(math.ceil(end / control_period)) + 2) * control_period
        y = np.asarray(excitation(np.maximum(tt, 0.0)), float)
        self.t_true = tt[1:-1]
        self.a_true = (y[2:] - 2 * y[1:-1] + y[:-2]) / control_period**2
        sc = self._centred(0.0)
        if sc is not None:
            self.state = self.index(self.above if sc > 1 else self.below)
        self.next_update = self.update_period
        return self.state

    def _centred(self, t: float):
        half = self.window / 2
        lo, hi = t - half, t + half
        if lo < self.t_true[0]:
            lo, hi = self.t_true[0], self.t_true[0] + self.window
        if hi > self.t_true[-1]:
            lo, hi = max(self.t_true[-1] - self.window, self.t_true[0]), self.t_true[-1]
        sel = (self.t_true >= lo - 1e-12) & (self.t_true <= hi + 1e-12)
        return self.score(self.a_true[sel])

    def update(self, m):
        if self.fixed:
            self.log_t.append(m.t)
            self.log_estimate.append(self.score_value)
            return self.state
        if m.t + 1e-12 < self.next_update:
            return self.state
        self.next_update = m.t + self.update_period
        sc = self._centred(m.t)
        self.log_t.append(m.t)
        self.log_estimate.append(np.nan if sc is None else sc)
        return self.decide(m.t, sc)
