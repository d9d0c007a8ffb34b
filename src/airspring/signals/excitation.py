"""Excitations: base displacement y(t) for the mass rig, height change z(t) - z0 for the stiffness rig.

Each excitation is a small frozen object; ``excitation(t)`` gives the displacement [m] at times t
[s] (vectorised) and :meth:`Excitation.breakpoints` the times where it jumps or has a kink, where
the integrator restarts so that nothing is smeared across a discontinuity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import checks
from ..errors import InputError
from ..io.files import read_csv_columns

__all__ = ["Bump", "Excitation", "Sine", "Step", "Square", "Chirp", "Sampled", "SteppedSine", "RunUpDown"]


class Excitation:
    """Base class: a displacement history [m] as a function of time [s]."""

    #: Period [s] for periodic excitations, else None.
    period: float | None = None

    def __call__(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Times in (t0, t1) where the displacement is discontinuous or has a kink [s]."""
        return []

    def rate(self, t: float, lo: float = -math.inf, hi: float = math.inf) -> float:
        """The displacement's time derivative [m/s] at t [s], inside a smooth stretch [lo, hi] of
        it (between breakpoints; a step's impulse is not seen). By default a central difference
        (step 1e-6 s, kept inside [lo, hi]); excitations that know theirs override it."""
        h = 1e-6 * max(1.0, abs(t))
        a, b = max(t - h, lo), min(t + h, hi)
        if b <= a:
            return 0.0
        return (float(self(b)) - float(self(a))) / (b - a)

    def rates(self, t) -> np.ndarray:
        """:meth:`rate` at each of the times t [s] (1-D), as an array [m/s]; excitations with a
        vectorised form override it with the same numbers."""
        return np.array([self.rate(float(tt)) for tt in np.asarray(t, float)], float)

    def max_step(self) -> float:
        """Largest integrator step that resolves the excitation [s]."""
        return math.inf


@dataclass(frozen=True)
class Sine(Excitation):
    """``a sin(2 pi f t + phase)``.

    Parameters
    ----------
    amplitude : float
        a [m], > 0.
    frequency : float
        f [Hz], > 0.
    phase : float
        [rad].
    """

    amplitude: float
    frequency: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        checks.within("amplitude", self.amplitude, "amplitude")
        checks.within("frequency", self.frequency, "frequency")

    @property
    def period(self) -> float:  # type: ignore[override]
        return 1.0 / self.frequency

    def __call__(self, t):
        return self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t) + self.phase)

    def rate(self, t, lo=-math.inf, hi=math.inf) -> float:
        w = 2 * np.pi * self.frequency
        return float(self.amplitude * w * np.cos(w * t + self.phase))

    def max_step(self) -> float:
        return self.period / 40.0


@dataclass(frozen=True)
class Step(Excitation):
    """A step of ``size`` at ``time``, optionally spread over a linear ramp of ``rise_time``.

    Parameters
    ----------
    size : float
        Step height [m] (may be negative, not zero).
    time : float
        Start of the step [s], >= 0.
    rise_time : float
        Duration of the ramp [s]; 0 for an ideal step.
    """

    size: float
    time: float = 0.0
    rise_time: float = 0.0

    def __post_init__(self) -> None:
        checks.within("size", self.size, "length")
        if self.size == 0:
            raise InputError("size = 0 m: a step must be non-zero")
        checks.within("step time", self.time, "time")
        checks.within("rise_time", self.rise_time, "time")

    def __call__(self, t):
        t = np.asarray(t, float)
        if self.rise_time == 0:
            return np.where(t >= self.time, self.size, 0.0)
        return self.size * np.clip((t - self.time) / self.rise_time, 0.0, 1.0)

    def rate(self, t, lo=-math.inf, hi=math.inf) -> float:
        if self.rise_time == 0 or not self.time <= t < self.time + self.rise_time:
            return 0.0
        return self.size / self.rise_time

    def breakpoints(self, t0, t1):
        pts = [self.time, self.time + self.rise_time]
        return sorted({p for p in pts if t0 < p < t1})

    def max_step(self) -> float:
        return self.rise_time / 10 if self.rise_time > 0 else math.inf


@dataclass(frozen=True)
class Bump(Excitation):
    """A (1 - cos) road bump of ``height`` and ``length`` crossed at ``speed`` from ``time``:
    ``y = h/2 (1 - cos(2 pi (t - t0) V / L))`` for ``t0 <= t <= t0 + L/V``, else 0 (a speed bump
    or pothole, negative height; smooth: the input and its rate are continuous).

    Parameters
    ----------
    height : float
        [m] (non-zero; negative: a dip).
    length : float
        Length of the bump along the road [m], > 0.
    speed : float
        Vehicle speed [m/s], > 0.
    time : float
        When the tyre reaches the bump [s], >= 0.
    """

    height: float
    length: float
    speed: float
    time: float = 0.0

    def __post_init__(self) -> None:
        checks.within("bump height", self.height, "length")
        if self.height == 0:
            raise InputError("bump height = 0 m: a bump must be non-zero")
        checks.within("bump length", self.length, "pipe_length")
        checks.within("speed", self.speed, "speed")
        checks.within("bump time", self.time, "time")

    @property
    def duration(self) -> float:
        """Time to cross the bump L/V [s]."""
        return self.length / self.speed

    def __call__(self, t):
        t = np.asarray(t, float)
        u = (t - self.time) / self.duration
        inside = (u >= 0.0) & (u <= 1.0)
        return np.where(inside, 0.5 * self.height * (1.0 - np.cos(2 * np.pi * np.clip(u, 0.0, 1.0))), 0.0)

    def rate(self, t, lo=-math.inf, hi=math.inf) -> float:
        u = (t - self.time) / self.duration
        if not 0.0 <= u <= 1.0:
            return 0.0
        return float(np.pi * self.height / self.duration * math.sin(2 * np.pi * u))

    def breakpoints(self, t0, t1):
        pts = [self.time, self.time + self.duration]
        return sorted({p for p in pts if t0 < p < t1})

    def max_step(self) -> float:
        return self.duration / 40


@dataclass(frozen=True)
class Square(Excitation):
    """A square wave between 0 and ``amplitude`` (the paper's rig makes steps with it), starting
    high at t = 0 and switching every half period.

    Parameters
    ----------
    amplitude : float
        Height of the wave [m] (non-zero).
    frequency : float
        [Hz], > 0.
    """

    amplitude: float
    frequency: float

    def __post_init__(self) -> None:
        checks.within("amplitude", self.amplitude, "length")
        if self.amplitude == 0:
            raise InputError("amplitude = 0 m: must be non-zero")
        checks.within("frequency", self.frequency, "frequency")

    @property
    def period(self) -> float:  # type: ignore[override]
        return 1.0 / self.frequency

    def __call__(self, t):
        phase = np.mod(np.asarray(t, float) * self.frequency, 1.0)
        return np.where(phase < 0.5, self.amplitude, 0.0)

    def breakpoints(self, t0, t1):
        half = 0.5 / self.frequency
        k0 = math.floor(t0 / half) + 1
        pts = []
        k = k0
        while k * half < t1:
            if k * half > t0:
                pts.append(k * half)
            k += 1
        return pts


@dataclass(frozen=True)
class Chirp(Excitation):
    """A swept sine ``a sin(phi(t))`` from f0 to f1 over ``duration`` (:func:`scipy.signal.chirp`).

    Parameters
    ----------
    amplitude : float
        [m], > 0.
    f0, f1 : float
        Start and end frequency [Hz], > 0.
    duration : float
        Sweep time [s], > 0; the frequency stays at f1 afterwards.
    method : {"logarithmic", "linear"}
    """

    amplitude: float
    f0: float
    f1: float
    duration: float
    method: str = "logarithmic"

    def __post_init__(self) -> None:
        checks.within("amplitude", self.amplitude, "amplitude")
        checks.within("f0", self.f0, "frequency")
        checks.within("f1", self.f1, "frequency")
        checks.within("duration", self.duration, "duration")
        if self.method not in ("logarithmic", "linear"):
            raise InputError(f"method = {self.method!r}: must be 'logarithmic' or 'linear'")

    def __call__(self, t):
        from scipy import signal

        t = np.asarray(t, float)
        y = signal.chirp(np.clip(t, 0.0, self.duration), self.f0, self.duration, self.f1,
                         method=self.method, phi=-90)
        if np.any(t > self.duration):  # hold f1 after the sweep, phase-continuous
            y = np.where(t > self.duration, self._after(t), y)
        return self.amplitude * y

    def _after(self, t):
        # instantaneous phase of scipy's chirp at the end, then constant frequency f1
        T = self.duration
        if self.method == "linear":
            phase_T = 2 * np.pi * (self.f0 * T + 0.5 * (self.f1 - self.f0) * T)
        else:
            beta = T / math.log(self.f1 / self.f0) if self.f1 != self.f0 else None
            phase_T = 2 * np.pi * (self.f0 * T if beta is None else beta * self.f0 * ((self.f1 / self.f0) - 1.0))
        return np.sin(phase_T + 2 * np.pi * self.f1 * (t - T))

    def frequency_at(self, t):
        """Instantaneous frequency [Hz] at times t [s]."""
        tt = np.clip(np.asarray(t, float), 0.0, self.duration)
        if self.method == "linear":
            return self.f0 + (self.f1 - self.f0) * tt / self.duration
        return self.f0 * (self.f1 / self.f0) ** (tt / self.duration)

    def max_step(self) -> float:
        return 1.0 / (40.0 * max(self.f0, self.f1))


@dataclass(frozen=True)
class SteppedSine(Excitation):
    """Sine dwells at successive frequencies, phase-continuous: ``a sin(phi(t))`` with
    ``dphi/dt = 2 pi f_k`` during dwell k (displacement continuous at every change).

    Parameters
    ----------
    amplitude : float
        [m], > 0.
    frequencies : tuple of float
        [Hz], > 0, in the order played.
    dwell : float
        Time per frequency [s], > 0.
    """

    amplitude: float
    frequencies: tuple[float, ...]
    dwell: float
    _phase0: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        checks.within("amplitude", self.amplitude, "amplitude")
        f = np.asarray(self.frequencies, float)
        if f.ndim != 1 or f.size == 0 or np.any(~np.isfinite(f)) or np.any(f <= 0):
            raise InputError(f"frequencies = {self.frequencies!r}: need one or more frequencies > 0 Hz")
        checks.within("dwell", self.dwell, "duration")
        object.__setattr__(self, "frequencies", tuple(map(float, f)))
        object.__setattr__(self, "_phase0", np.concatenate([[0.0], np.cumsum(2 * np.pi * f * self.dwell)]))

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return self.dwell * len(self.frequencies)

    def _k(self, t):
        return np.clip((np.asarray(t, float) // self.dwell).astype(int), 0, len(self.frequencies) - 1)

    def frequency_at(self, t):
        """Frequency [Hz] at times t [s]."""
        return np.asarray(self.frequencies)[self._k(t)]

    def __call__(self, t):
        t = np.asarray(t, float)
        k = self._k(t)
        f = np.asarray(self.frequencies)[k]
        return self.amplitude * np.sin(self._phase0[k] + 2 * np.pi * f * (t - k * self.dwell))

    def breakpoints(self, t0, t1):
        return [k * self.dwell for k in range(1, len(self.frequencies)) if t0 < k * self.dwell < t1]

    def max_step(self) -> float:
        return 1.0 / (40.0 * max(self.frequencies))


@dataclass(frozen=True)
class RunUpDown(Excitation):
    """Run-up and run-down of a rotating machine (the paper's start-stop case): the base vibrates
    at the running speed, which ramps linearly from ``f_min`` to ``f_max`` over ``ramp``, holds
    for ``hold``, and ramps back down over ``ramp``. ``a sin(phi(t))``, ``dphi/dt = 2 pi f(t)``.

    Parameters
    ----------
    amplitude : float
        Base displacement amplitude [m], > 0.
    f_min, f_max : float
        [Hz], 0 < f_min < f_max.
    ramp, hold : float
        [s]; ramp > 0, hold >= 0.
    """

    amplitude: float
    f_min: float
    f_max: float
    ramp: float
    hold: float = 0.0

    def __post_init__(self) -> None:
        checks.within("amplitude", self.amplitude, "amplitude")
        checks.within("f_min", self.f_min, "frequency")
        checks.within("f_max", self.f_max, "frequency")
        if not self.f_max > self.f_min:
            raise InputError(f"f_max = {self.f_max:g} Hz: must be > f_min = {self.f_min:g} Hz")
        checks.within("ramp", self.ramp, "duration")
        checks.within("hold", self.hold, "time")

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return 2 * self.ramp + self.hold

    def frequency_at(self, t):
        """Running speed [Hz] at times t [s]."""
        t = np.asarray(t, float)
        up = self.f_min + (self.f_max - self.f_min) * np.clip(t / self.ramp, 0, 1)
        down = self.f_max - (self.f_max - self.f_min) * np.clip((t - self.ramp - self.hold) / self.ramp, 0, 1)
        return np.where(t <= self.ramp + self.hold, up, down)

    def _phase(self, t):
        t = np.clip(np.asarray(t, float), 0.0, None)
        r, h, df = self.ramp, self.hold, self.f_max - self.f_min
        t1 = np.minimum(t, r)
        ph = self.f_min * t1 + 0.5 * df * t1**2 / r
        t2 = np.clip(t - r, 0.0, h)
        ph = ph + self.f_max * t2
        t3 = np.clip(t - r - h, 0.0, r)
        ph = ph + self.f_max * t3 - 0.5 * df * t3**2 / r
        t4 = np.clip(t - 2 * r - h, 0.0, None)
        ph = ph + self.f_min * t4
        return 2 * np.pi * ph

    def __call__(self, t):
        return self.amplitude * np.sin(self._phase(t))

    def max_step(self) -> float:
        return 1.0 / (40.0 * self.f_max)


@dataclass(frozen=True)
class Sampled(Excitation):
    """A sampled displacement series, linearly interpolated (held at its ends).

    Parameters
    ----------
    time : tuple of float
        Sample times [s], strictly increasing.
    displacement : tuple of float
        Displacements [m].
    source : str
        Where it came from, for messages.
    """

    time: tuple[float, ...]
    displacement: tuple[float, ...]
    source: str = "series"
    _t: np.ndarray = field(init=False, repr=False, compare=False)
    _y: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.time, float)
        y = np.asarray(self.displacement, float)
        checks.sampled(self.source, t, y, ("time", "displacement"), "t", "s")
        object.__setattr__(self, "_t", t)
        object.__setattr__(self, "_y", y)

    def __call__(self, t):
        return np.interp(t, self._t, self._y)

    def max_step(self) -> float:
        return float(np.min(np.diff(self._t)))

    @classmethod
    def from_csv(cls, path: str | Path) -> "Sampled":
        """Read a CSV with a time column and a displacement column, units in the headers
        (``time [s],y [mm]``; a header without units means s and m)."""
        cols = read_csv_columns(path, ("time", "length"))
        return cls(tuple(cols[0]), tuple(cols[1]), source=str(path))
