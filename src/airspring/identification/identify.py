"""Identification of unknown parameters from measured eigenfrequencies and damping ratios.

Given a suspension whose some parameters are unknown, and measured (or published) natural
frequencies f_n and damping ratios xi of the mass rig for one or more pipes, find the parameters
for which the linear model's complex pole pair (eq. 30; docs/theory.md section 7) has those f_n and xi.
Solved by :func:`scipy.optimize.least_squares` on relative residuals, in log coordinates for
positive parameters, from several starting points (the problem is nonlinear and may have local
minima); the result reports the residuals and whether the solution is unique among the starts.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..model.linear import LinearModel
from ..model.suspension import Suspension

__all__ = ["ModalTarget", "Unknown", "IdentificationResult", "identify", "set_parameter",
           "get_parameter"]


@dataclass(frozen=True)
class ModalTarget:
    """A measured mode of the mass rig with one pipe.

    Parameters
    ----------
    pipe : str
        Name of the pipe of the suspension this measurement was made with.
    natural_frequency : float
        f_n [Hz].
    damping_ratio : float
        xi [-].
    """

    pipe: str
    natural_frequency: float
    damping_ratio: float

    def __post_init__(self) -> None:
        if not self.natural_frequency > 0:
            raise InputError(f"natural_frequency = {self.natural_frequency!r} Hz: must be > 0")
        if not 0 < self.damping_ratio < 1:
            raise InputError(f"damping_ratio = {self.damping_ratio!r}: must be in (0, 1)")


@dataclass(frozen=True)
class Unknown:
    """A parameter to identify.

    Parameters
    ----------
    name : str
        ``"spring.volume"``, ``"spring.area_slope"``, ``"spring.volume_slope"``,
        ``"reservoir.volume"``, ``"load.mass"`` or ``"pipes.NAME.restriction"`` (SI units).
    guesses : tuple of float
        Starting values to try (all combinations over the unknowns are tried).
    positive : bool
        Search in log coordinates (the parameter must stay > 0).
    """

    name: str
    guesses: tuple[float, ...]
    positive: bool = True


def get_parameter(suspension: Suspension, name: str) -> float:
    """The current value of a named parameter: :meth:`Suspension.parameter`."""
    return suspension.parameter(name)


def set_parameter(suspension: Suspension, name: str, value: float) -> Suspension:
    """A copy with the named parameter changed: :meth:`Suspension.with_parameter`."""
    return suspension.with_parameter(name, value)


@dataclass
class IdentificationResult:
    """Outcome of :func:`identify`.

    Attributes
    ----------
    suspension : Suspension
        The suspension with the identified values.
    values : dict
        Identified value of each unknown (SI).
    targets : list of ModalTarget
    achieved : list of (f_n, xi)
        The linear model's mode for each target at the solution.
    residuals : ndarray
        Relative residuals (f_n/f_target - 1, xi/xi_target - 1) per target.
    success : bool
        Converged with max |residual| below ``tolerance``.
    unique : bool
        Every start that converged reached the same solution (to 1e-6 relative).
    n_starts, n_converged : int
    message : str
    """

    suspension: Suspension
    values: dict
    targets: list
    achieved: list
    residuals: np.ndarray
    success: bool
    unique: bool
    n_starts: int
    n_converged: int
    message: str = ""
    solutions: list = field(default_factory=list)

    def _rows(self) -> list:
        return [(t, f, x) for t, (f, x) in zip(self.targets, self.achieved)]

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): per target pipe the
        identified ``f_n_hz``, ``damping_ratio`` and the targets' (``target_f_n_hz``,
        ``target_damping_ratio``); ``values`` (name -> identified value, SI), ``success``,
        ``unique``, ``n_starts``, ``n_converged``, ``message``."""
        from ..io.results import number, result_dict

        pipes = {t.pipe: {"f_n_hz": number(f), "damping_ratio": number(x), "target_f_n_hz": number(t.natural_frequency),
                          "target_damping_ratio": number(t.damping_ratio)} for t, f, x in self._rows()}
        return result_dict("identification", pipes, values={k: number(v) for k, v in self.values.items()},
                           success=bool(self.success), unique=bool(self.unique), n_starts=int(self.n_starts),
                           n_converged=int(self.n_converged), message=self.message)

    def to_csv(self, path) -> None:
        """Write ``pipe, f_n_hz, damping_ratio, target_f_n_hz, target_damping_ratio``, atomically."""
        from ..io.results import write_table

        rows = self._rows()
        write_table(path, {"pipe": np.array([t.pipe for t, _, _ in rows], dtype=object),
                           "f_n_hz": np.array([f for _, f, _ in rows], float),
                           "damping_ratio": np.array([x for _, _, x in rows], float),
                           "target_f_n_hz": np.array([t.natural_frequency for t, _, _ in rows], float),
                           "target_damping_ratio": np.array([t.damping_ratio for t, _, _ in rows], float)})

    def table(self) -> str:
        """The text (:meth:`report`)."""
        return self.report()

    def plot(self, path=None, *, title=None):
        """Targets against the identified modes (:func:`airspring.plotting.runs.plot_identification`)."""
        from ..plotting.runs import plot_identification

        return plot_identification(self, path=path, title=title)

    def report(self) -> str:
        """A readable summary."""
        lines = [f"identification: {'converged' if self.success else 'FAILED'}; "
                 f"{self.n_converged}/{self.n_starts} starts converged, solution "
                 f"{'unique' if self.unique else 'NOT unique'}"]
        for k, v in self.values.items():
            lines.append(f"  {k} = {v:.8g}")
        for t, (f, x), r in zip(self.targets, self.achieved, self.residuals.reshape(-1, 2)):
            lines.append(f"  pipe {t.pipe}: f_n = {f:.6g} Hz (target {t.natural_frequency:.6g}), "
                         f"xi = {x:.6g} (target {t.damping_ratio:.6g}); rel. residuals {r[0]:.1e}, {r[1]:.1e}")
        return "\n".join(lines)


def _mode(susp: Suspension, pipe: str):
    lm = LinearModel.from_suspension(susp.with_pipe(pipe))
    return lm.natural_frequency, lm.damping_ratio


def identify(suspension: Suspension, targets: list[ModalTarget], unknowns: list[Unknown], *,
             tolerance: float = 1e-9) -> IdentificationResult:
    """Identify ``unknowns`` so that the linear model matches the measured modes.

    Parameters
    ----------
    suspension : Suspension
        Mass-rig suspension with all pipes named in the targets; the unknowns' current values are
        ignored.
    targets : list of ModalTarget
        Two equations (f_n, xi) per target.
    unknowns : list of Unknown
        At most ``2 * len(targets)`` unknowns.
    tolerance : float
        Largest relative residual accepted for success.

    Returns
    -------
    IdentificationResult
    """
    from scipy.optimize import least_squares  # here: loading scipy.optimize costs start-up

    if suspension.mass is None:
        raise InputError("identification from modes needs the mass rig: load.mass is not set")
    if not targets or not unknowns:
        raise InputError("identify needs at least one target and one unknown")
    if len(unknowns) > 2 * len(targets):
        raise InputError(f"{len(unknowns)} unknowns but only {2 * len(targets)} equations "
                         f"({len(targets)} targets x (f_n, xi)): the problem is underdetermined")
    goal = np.array([[t.natural_frequency, t.damping_ratio] for t in targets]).ravel()

    def to_susp(p):
        s = suspension
        for u, val in zip(unknowns, p):
            s = set_parameter(s, u.name, math.exp(val) if u.positive else val)
        return s

    def residual(p):
        try:
            s = to_susp(p)
            out = []
            for t in targets:
                f, x = _mode(s, t.pipe)
                if f is None:  # overdamped: no complex pair
                    return np.full(goal.size, 10.0)
                out += [f, x]
        except InputError:
            return np.full(goal.size, 10.0)
        return np.asarray(out) / goal - 1.0

    starts = list(itertools.product(*[[math.log(g) if u.positive else g for g in u.guesses]
                                      for u in unknowns]))
    sols = []
    for x0 in starts:
        r = least_squares(residual, np.array(x0, float), xtol=1e-15, ftol=1e-15, gtol=1e-15,
                          max_nfev=2000)
        if np.max(np.abs(r.fun)) < tolerance:
            sols.append(r.x)
    if not sols:
        best = min((least_squares(residual, np.array(x0, float)) for x0 in starts[:1]),
                   key=lambda r: r.cost)
        p = best.x
        success = False
        msg = f"no start reached max |relative residual| < {tolerance:g}"
    else:
        p = sols[0]
        success = True
        msg = "ok"
    vals = np.array([[math.exp(v) if u.positive else v for u, v in zip(unknowns, s)] for s in sols]) \
        if sols else np.zeros((0, len(unknowns)))
    unique = bool(len(vals) > 0 and np.all(np.abs(vals / vals[0] - 1.0) < 1e-6))
    s = to_susp(p)
    achieved = [_mode(s, t.pipe) for t in targets]
    return IdentificationResult(
        suspension=s,
        values={u.name: (math.exp(v) if u.positive else v) for u, v in zip(unknowns, p)},
        targets=list(targets), achieved=achieved, residuals=residual(p), success=success,
        unique=unique, n_starts=len(starts), n_converged=len(sols), message=msg,
        solutions=[dict(zip([u.name for u in unknowns], row)) for row in vals])
