"""What an evaluation of the strategy takes: the excitation kinds, the controllers of the switching
run, and :class:`StrategyOptions` (how the excitations are built and the runs measured)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ... import checks
from ...control.names import CONTROLLERS, KINDS
from ...errors import InputError

__all__ = ["KINDS", "CONTROLLERS", "SINE_KINDS", "DEFAULT_DURATION", "StrategyOptions"]

#: The sine-type excitations (a frequency at every instant).
SINE_KINDS = ("stepped", "chirp", "startstop")
DEFAULT_DURATION = 60.0  # [s] chirp, start-stop and road runs


@dataclass(frozen=True)
class StrategyOptions:
    """How the excitations are built and the runs measured.

    Parameters
    ----------
    points : int
        Log-spaced stepped-sine frequencies over the band, >= 2; the transition frequency is
        added to them (or replaces the nearest one when closer than a quarter of a step).
    dwell : float
        Time per stepped-sine frequency [s] when no duration is given (else duration / dwells).
    fit_fraction : float
        Part of each dwell, at its end, over which the whole periods are fitted, in (0, 1].
    control_period : float
        Controller sampling period [s].
    sample_rate : float
        Output sampling rate of the runs [Hz], >= 20 Hz (the Wk filter needs >= 10 Hz and the
        metrics a few samples per period of band[1]).
    segment : float
        Welch segment length of the H1 estimate [s] (at most half the run).
    rtol : float or None
        Relative tolerance of the integration; None: 1e-7 for the sine-type excitations and 1e-5
        for roads. A road is a linear interpolation of its samples, so the base displacement has a
        kink at every sample (every 2.5 ms at 20 m/s) and a tight tolerance only spends steps on
        resolving those kinks: on a class C road at 20 m/s the Wk-weighted acceleration and the
        RMS deflection of rtol 1e-5 agree with rtol 1e-8 within 1e-5 relative, 9 times faster.
    """

    points: int = 15
    dwell: float = 4.0
    fit_fraction: float = 0.5
    control_period: float = 0.005
    sample_rate: float = 200.0
    segment: float = 8.0
    rtol: float | None = None

    def __post_init__(self) -> None:
        if isinstance(self.points, bool) or not isinstance(self.points, (int, np.integer)) or self.points < 2:
            raise InputError(f"points = {self.points!r}: must be an integer >= 2")
        checks.positive("dwell", self.dwell, "time")
        checks.in_range("fit_fraction", self.fit_fraction, "dimensionless", 0.0, 1.0, lo_open=True)
        checks.positive("control_period", self.control_period, "time")
        checks.in_range("sample_rate", self.sample_rate, "frequency", 20.0, math.inf)
        checks.positive("segment", self.segment, "time")
        if self.rtol is not None:
            checks.in_range("rtol", self.rtol, "dimensionless", 0.0, 1.0, lo_open=True, hi_open=True)

