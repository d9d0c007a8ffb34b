"""The frequency rules of stiffness switching: the valve state on the lower envelope of the states'
transmissibilities at the excitation frequency, known (:class:`EnvelopeKnownFrequency`) or
estimated from zero crossings (:class:`EnvelopeZeroCrossing`).

The envelope is given by its breaks (:func:`airspring.analysis.strategy.stiffness.envelope_breaks`):
``[(f_k, left_k, right_k)]``, increasing f_k [Hz], the state ``left_k`` least below f_k and
``right_k`` above, up to the next break. The rule is the paper's two-pipe rule
(:class:`~airspring.control.controllers.KnownFrequency`, ``f_tr`` its one break) on any number of
breaks: with the nearest break ``f_b`` to the frequency f, the valve leaves its state for the
envelope's at f only once f is past ``f_b`` by the relative hysteresis (``f > f_b (1 + h)`` or
``f < f_b (1 - h)``) and the last switch is ``min_dwell`` ago. With one break it is exactly
:class:`~airspring.control.controllers.KnownFrequency` (and
:class:`~airspring.control.controllers.ZeroCrossingFrequency`); with ``hysteresis=0`` and
``min_dwell=0`` it is the oracle of sine-type excitations (the envelope state at every instant).
"""

from __future__ import annotations

import bisect

from ..errors import InputError
from .controllers import KnownFrequency, ZeroCrossingFrequency

__all__ = ["EnvelopeKnownFrequency", "EnvelopeZeroCrossing", "envelope_state"]


def _check_breaks(breaks, first: str | None):
    out = [(float(f), str(a), str(b)) for f, a, b in breaks]
    if not out and first is None:
        raise InputError("breaks: give at least one envelope break (f, left state, right state), or the one state")
    for (f0, _, r0), (f1, l1, _) in zip(out, out[1:]):
        if not f1 > f0 or r0 != l1:
            raise InputError(f"breaks at {f0:g} Hz and {f1:g} Hz: must increase, each right state the next "
                             f"break's left state ({r0!r} != {l1!r})" if r0 != l1 else
                             f"breaks at {f0:g} Hz and {f1:g} Hz: must increase")
    for f, _, _ in out:
        if not f > 0:
            raise InputError(f"envelope break at {f!r} Hz: must be > 0")
    return out


def envelope_state(breaks, f: float) -> str:
    """The state of the envelope ``breaks`` at frequency f [Hz] (the left state at a break)."""
    fs = [b[0] for b in breaks]
    k = bisect.bisect_left(fs, f)
    return breaks[0][1] if k == 0 else breaks[k - 1][2]


class _EnvelopeRule:
    """The decision on the envelope's breaks (module docstring); mixed before a two-pipe rule whose
    score is the frequency itself (its ``f_tr`` 1 Hz)."""

    def _set_breaks(self, breaks, hysteresis, min_dwell, state=None):
        self.breaks = _check_breaks(breaks, state)
        self.only = state if not self.breaks else None
        low = self.breaks[0][1] if self.breaks else state
        high = self.breaks[-1][2] if self.breaks else state
        return low, high

    def state_at(self, f: float) -> str:
        """The envelope's state at f [Hz]."""
        return self.only if not self.breaks else envelope_state(self.breaks, f)

    def decide(self, t: float, f: float | None) -> int:
        """``f`` the (known or estimated) frequency [Hz]; None keeps the current position."""
        if f is None or t - self.last_switch < self.min_dwell:
            return self.state
        want = self.index(self.state_at(f))
        if want == self.state:
            return self.state
        fb = min((b[0] for b in self.breaks), key=lambda x: abs(x - f))
        h = self.hysteresis
        if (f > fb and f > fb * (1 + h)) or (f < fb and f < fb * (1 - h)):
            self.state, self.last_switch = want, t
        return self.state


class EnvelopeKnownFrequency(_EnvelopeRule, KnownFrequency):
    """The envelope rule with the excitation frequency known (``excitation.frequency_at(t)``).

    Parameters
    ----------
    breaks : list of (float, str, str)
        The envelope's breaks ``(f [Hz], state below, state above)``, increasing; empty with ``state``
        (one state over every frequency: the valve never moves).
    hysteresis, min_dwell : float
        Relative hysteresis on f / f_b [-], in [0, 1); minimum time between switches [s], >= 0.
    state : str or None
        The one state when ``breaks`` is empty.
    """

    def __init__(self, breaks, *, hysteresis: float = 0.03, min_dwell: float = 0.2, state: str | None = None):
        low, high = self._set_breaks(breaks, hysteresis, min_dwell, state)
        KnownFrequency.__init__(self, 1.0, low, high, hysteresis=hysteresis, min_dwell=min_dwell)

    def reset(self, positions, control_period, excitation):
        KnownFrequency.reset(self, positions, control_period, excitation)
        self.state = self.index(self.state_at(float(excitation.frequency_at(0.0))))
        return self.state


class EnvelopeZeroCrossing(_EnvelopeRule, ZeroCrossingFrequency):
    """The envelope rule on the frequency estimated from zero crossings
    (:class:`~airspring.control.controllers.ZeroCrossingFrequency`: base acceleration by default);
    it starts in the envelope's lowest-frequency state.

    Parameters
    ----------
    breaks, hysteresis, min_dwell, state
        As :class:`EnvelopeKnownFrequency`.
    signal, crossings
        As :class:`~airspring.control.controllers.ZeroCrossingFrequency`.
    """

    def __init__(self, breaks, *, signal: str = "base_acceleration", crossings: int = 5, hysteresis: float = 0.03,
                 min_dwell: float = 0.2, state: str | None = None):
        low, high = self._set_breaks(breaks, hysteresis, min_dwell, state)
        ZeroCrossingFrequency.__init__(self, 1.0, low, high, signal=signal, crossings=crossings,
                                       hysteresis=hysteresis, min_dwell=min_dwell)
