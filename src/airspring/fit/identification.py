"""Identification: the unknown parameters for which the linear model has given modes.

Given a suspension some of whose parameters are unknown, and measured (or published) natural
frequencies f_n and damping ratios xi of the mass rig for one or more pipes
(:class:`~airspring.fit.records.ModalRecord`), find the parameters for which the linear model's
complex pole pair (eq. 30; docs/theory.md section 7) has those f_n and xi: an exactly determined
(or over-determined) fit of mode records, solved to round-off from every combination of given
starting values (the problem is nonlinear and may have several solutions); the result says
whether every start that converged reached the same one.

It is the fit's machinery, not a second one: the residuals are the fit problem's
(:class:`~airspring.fit.model.Problem`: ``log(f_n / f_n,target)`` and ``log(xi / xi_target)`` per
mode), the unknowns are named parameters of the one parameter space
(:meth:`Suspension.parameters <airspring.model.suspension.Suspension.parameters>`, searched in log
coordinates where the physics keeps them positive, as the fit's
:class:`~airspring.fit.model.FreeParameter`), and the solve is the fit's
(:func:`~airspring.fit.solve.least_squares_solve`), unbounded and to 1e-15.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..model.suspension import Suspension
from .model import FreeParameter, Problem
from .records import ModalRecord
from .solve import Weighted, least_squares_solve

__all__ = ["Unknown", "IdentificationResult", "identify"]

#: Finite-difference step of the Jacobian in the search's coordinates.
_STEP = 1e-7


@dataclass(frozen=True)
class Unknown:
    """A parameter to identify.

    Parameters
    ----------
    name : str
        A named parameter of the suspension (:meth:`Suspension.parameters
        <airspring.model.suspension.Suspension.parameters>`): ``"spring.volume"``,
        ``"spring.area_slope"``, ``"reservoir.volume"``, ``"pipes.NAME.restriction"``... (SI units).
    guesses : tuple of float
        Starting values to try [SI] (all combinations over the unknowns are tried).
    positive : bool or None
        Search in log coordinates (the parameter must stay > 0); None: as the parameter space
        says (its ``log`` flag).
    """

    name: str
    guesses: tuple[float, ...]
    positive: bool | None = None


@dataclass
class IdentificationResult:
    """Outcome of :func:`identify`.

    Attributes
    ----------
    suspension : Suspension
        The suspension with the identified values.
    values : dict
        Identified value of each unknown (SI).
    targets : list of ModalRecord
    achieved : list of (f_n, xi)
        The linear model's mode for each target at the solution.
    residuals : ndarray
        Relative residuals (``log(f_n / f_target)``, ``log(xi / xi_target)``) per target.
    success : bool
        Converged with max |residual| below ``tolerance``.
    unique : bool
        Every start that converged reached the same solution (to 1e-6 relative).
    n_starts, n_converged : int
    message : str
    solutions : list of dict
        The values each converged start reached.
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
    from ..model.linear import LinearModel

    lm = LinearModel.from_suspension(susp if pipe is None else susp.with_pipe(pipe))
    return lm.natural_frequency, lm.damping_ratio


def _free(suspension: Suspension, unknowns) -> list[FreeParameter]:
    """The unknowns as the fit's free parameters (unbounded; started at their first guess)."""
    space = suspension.parameters()
    out = []
    for u in unknowns:
        par = space[u.name]  # the one parameter space: an unknown name fails here, listing the valid ones
        log = par.log if u.positive is None else bool(u.positive)
        if not u.guesses:
            raise InputError(f"unknown {u.name}: give at least one guess")
        if log and min(u.guesses) <= 0:
            raise InputError(f"unknown {u.name}: guesses {u.guesses!r} must be > 0 (searched in log coordinates; "
                             "positive=False searches the value itself)")
        out.append(FreeParameter(u.name, par.unit, log, 0.0 if log else -math.inf, math.inf, float(u.guesses[0])))
    return out


def identify(suspension: Suspension, targets: list[ModalRecord], unknowns: list[Unknown], *,
             tolerance: float = 1e-9) -> IdentificationResult:
    """Identify ``unknowns`` so that the linear model matches the measured modes.

    Parameters
    ----------
    suspension : Suspension
        Mass-rig suspension with all pipes named in the targets; the unknowns' current values are
        ignored.
    targets : list of ModalRecord
        Two equations (f_n, xi) per target, each naming its pipe.
    unknowns : list of Unknown
        At most ``2 * len(targets)`` unknowns.
    tolerance : float
        Largest relative residual accepted for success.

    Returns
    -------
    IdentificationResult
    """
    if suspension.mass is None:
        raise InputError("identification from modes needs the mass rig: load.mass is not set")
    if not targets or not unknowns:
        raise InputError("identify needs at least one target and one unknown")
    if len(unknowns) > 2 * len(targets):
        raise InputError(f"{len(unknowns)} unknowns but only {2 * len(targets)} equations "
                         f"({len(targets)} targets x (f_n, xi)): the problem is underdetermined")
    free = _free(suspension, unknowns)
    problem = Problem(suspension, list(targets), free, "linear")
    W = Weighted(problem, np.ones(len(problem.groups)), _STEP)
    starts = list(itertools.product(*[[float(p.to_theta(g)) for g in u.guesses] for p, u in zip(free, unknowns)]))
    ends = [least_squares_solve(W, np.array(x0), tol=1e-15, max_nfev=2000) for x0 in starts]
    sols = [r.x for r in ends if np.max(np.abs(r.fun)) < tolerance]
    if sols:
        theta, success, msg = sols[0], True, "ok"
    else:
        theta = min(ends, key=lambda r: r.cost).x
        success, msg = False, f"no start reached max |relative residual| < {tolerance:g}"
    vals = np.array([[float(p.from_theta(t)) for p, t in zip(free, s)] for s in sols]) if sols \
        else np.zeros((0, len(free)))
    unique = bool(len(vals) > 0 and np.all(np.abs(vals - vals[0]) <= 1e-6 * np.abs(vals[0])))
    s = problem.suspension_at(theta)
    return IdentificationResult(
        suspension=s, values=problem.values(theta), targets=list(targets),
        achieved=[_mode(s, t.pipe) for t in targets], residuals=W.fun(theta), success=success,
        unique=unique, n_starts=len(starts), n_converged=len(sols), message=msg,
        solutions=[dict(zip([u.name for u in unknowns], row)) for row in vals])
