"""The oracles of the PSD rules on roads, each the rule fed with the true spectrum, without hysteresis
or minimum dwell: :class:`TruePSDRule` (the pipes' two-state rule) and :class:`TrueEnvelopePSDRule`
(the envelope rule on any number of valve states, a network's)."""

from __future__ import annotations

import math

import numpy as np

from ...control.controllers import EnvelopePSDRule, PSDRule, psd_score, psd_weight
from ...model.linear import LinearModel
from ...signals.road import RoadExcitation

__all__ = ["TruePSDRule", "TrueEnvelopePSDRule", "true_acceleration", "centred_window"]


def true_acceleration(excitation, control_period: float) -> tuple[np.ndarray, np.ndarray]:
    """The true base acceleration of a run [m/s^2] at the control instants ``t`` [s] (0 to the
    excitation's duration): the second difference of the base displacement sampled at the control
    rate (what the rules difference causally, here known ahead)."""
    end = float(getattr(excitation, "duration", 0.0) or 0.0)
    tt = np.arange(-1, int(math.ceil(end / control_period)) + 2) * control_period
    y = np.asarray(excitation(np.maximum(tt, 0.0)), float)
    return tt[1:-1], (y[2:] - 2 * y[1:-1] + y[:-2]) / control_period**2


def centred_window(t_true: np.ndarray, window: float, t: float) -> np.ndarray:
    """The samples (a boolean mask over ``t_true`` [s]) of a ``window`` [s] centred on t [s], moved
    inside the record at its ends (non-causal: half of it lies in the future)."""
    half = window / 2
    lo, hi = t - half, t + half
    if lo < t_true[0]:
        lo, hi = t_true[0], t_true[0] + window
    if hi > t_true[-1]:
        lo, hi = max(t_true[-1] - window, t_true[0]), t_true[-1]
    return (t_true >= lo - 1e-12) & (t_true <= hi + 1e-12)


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
        self.t_true, self.a_true = true_acceleration(excitation, control_period)
        sc = self._centred(0.0)
        if sc is not None:
            self.state = self.index(self.above if sc > 1 else self.below)
        self.next_update = self.update_period
        return self.state

    def _centred(self, t: float):
        return self.score(self.a_true[centred_window(self.t_true, self.window, t)])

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


class TrueEnvelopePSDRule(EnvelopePSDRule):
    """:class:`~airspring.control.controllers.EnvelopePSDRule` with perfect knowledge of the
    spectrum, without hysteresis or minimum dwell: the oracle of a network's road runs, as
    :class:`TruePSDRule` is the pipes'.

    Each state i would transmit ``J_i = sum_f |T_i(f)|^2 |Wk(f)|^2 S_a(f)`` (``comfort``; else
    without Wk); the valve is in the state of least ``J`` at every decision. For a generated ISO
    8608 road ``S_a(f) = (2 pi f)^4 G(f)`` exactly (:meth:`RoadExcitation.psd_time`, ``grid``
    points up to the control Nyquist frequency): the road is stationary, so the decision is made
    once, before the run. For any other excitation (a measured profile, a road of sections) the
    Welch PSD of the true base acceleration over a window centred on the current time
    (:func:`centred_window`, non-causal) replaces the rule's trailing window, every
    ``update_period``.

    Parameters
    ----------
    transmissibility, window, update_period, comfort, segment, initial
        As :class:`~airspring.control.controllers.EnvelopePSDRule`.
    grid : int
        Frequency points of the exact decision.
    """

    def __init__(self, transmissibility: dict, *, window: float = 4.0, update_period: float = 0.25,
                 comfort: bool = True, segment: float | None = None, initial: str | None = None, grid: int = 20000):
        super().__init__(transmissibility, window=window, update_period=update_period, comfort=comfort,
                         hysteresis=0.0, min_dwell=0.0, initial=initial, segment=segment)
        self.grid = int(grid)

    def true_energies(self, f: np.ndarray, psd_accel: np.ndarray) -> np.ndarray:
        """``J_i`` of each state (in ``transmissibility``'s order) of a base-acceleration PSD
        [(m/s^2)^2/Hz] at frequencies f [Hz] (a uniform grid, f > 0)."""
        g = np.ones_like(f)
        if self.comfort:
            from ...signals.comfort import wk_response

            g = np.abs(wk_response(f)) ** 2
        out = []
        for n in self.names:
            T = self.models[n]
            h = T.frequency_response(f) if hasattr(T, "frequency_response") else T(f)
            out.append(float(np.sum(np.abs(np.asarray(h, complex).reshape(-1)) ** 2 * g * psd_accel)))
        return np.array(out)

    def reset(self, positions, control_period, excitation):
        super().reset(positions, control_period, excitation)
        self.fixed = isinstance(excitation, RoadExcitation) and excitation.road_class is not None
        if self.fixed:
            f = np.linspace(0.0, 0.5 / control_period, self.grid + 1)[1:]
            J = self.true_energies(f, (2 * np.pi * f) ** 4 * excitation.psd_time(f))
            self.state = self.cols[int(np.argmin(J))]
            self.choice = float(np.argmin(J))
            return self.state
        self.t_true, self.a_true = true_acceleration(excitation, control_period)
        self._decide(0.0, log=False)
        self.next_update = self.update_period
        return self.state

    def _decide(self, t: float, log: bool = True) -> None:
        J = self.energies(self.a_true[centred_window(self.t_true, self.window, t)])
        if J is None:
            return
        best = int(np.argmin(J))
        if log:
            self.log_t.append(t)
            self.log_estimate.append(float(best))
        self.state = self.cols[best]

    def update(self, m):
        if self.fixed:
            self.log_t.append(m.t)
            self.log_estimate.append(self.choice)
            return self.state
        if m.t + 1e-12 < self.next_update:
            return self.state
        self.next_update = m.t + self.update_period
        self._decide(m.t)
        return self.state
