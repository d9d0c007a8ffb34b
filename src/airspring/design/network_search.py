"""The design search on a network: the sizes of its chambers and connections, and the valve
schedule, "which valve state for which operating case".

Each valve state of the network (every open/closed combination of the switched valves,
:func:`airspring.solvers.switching.network_positions`) is a linear suspension of its own
(:func:`airspring.analysis.strategy.stiffness.valve_state_systems`: the core's linearization, on
the mass rig for the transmissibility ``T = X/Y`` and on the stiffness rig for the static stiffness
``K``, which for a closed network is ``K_AS + n P A kappa / V_open``, eq. 29 with the volume behind
the open valves). For design values ``x`` each case ``c`` and state ``s`` have an objective
``J[c, s](x)``:

- ``frequency = f``: ``|T_s(f)|``;
- ``band = [f1, f2]``: ``sqrt(mean |T_s|^2)`` over ``points`` log-spaced frequencies;
- ``natural_frequency = f_t``: ``|f_n / f_t - 1|`` with ``f_n = sqrt(K_s / M) / (2 pi)`` [Hz]
  (the undamped mode of the static stiffness and the case's mass M);
- ``stiffness = K_t``: ``|K_s / K_t - 1|``.

The schedule picks for each case the state of least ``J`` (a discrete choice per case: for a
frequency case the state of the lower envelope of the states' ``|T|`` there,
:func:`~airspring.analysis.strategy.stiffness.lower_envelope`: below a crossing frequency
:func:`~airspring.analysis.strategy.stiffness.crossing_frequencies` the stiffer state, above it
the softer one), and the search minimises ``max_c min_s J[c, s](x)`` (or the sum over the cases)
over the continuous variables: a grid in normalised coordinates (each variable on its parameter's
log or linear scale), then Nelder-Mead from the best grid point (scipy's, bounded, as the
two-volume design's refinement; infeasible points rejected, so the result is feasible and never
worse than the grid's best). A progress bar on a terminal counts the evaluations.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time

import numpy as np

from ..errors import InputError
from .network_spec import NetworkDesignSpec, MAX_GRID
from .spec import InfeasibleDesignError

__all__ = ["NetworkEvaluator", "network_design"]

#: Errors of a design point that make it infeasible (a value the model refuses, a singular system).
_POINT_ERRORS = (InputError, ValueError, ArithmeticError, np.linalg.LinAlgError)


class NetworkEvaluator:
    """The objectives ``J[case, state]`` of a network spec at design values (see the module
    docstring), and the static stiffness of every state."""

    def __init__(self, spec: NetworkDesignSpec) -> None:
        self.spec = spec
        self.positions = spec.positions
        self.states = tuple(self.positions)
        self.masses = spec.masses
        self.transmits = any(c.transmits for c in spec.cases)
        self.targets = any(not c.transmits for c in spec.cases)
        self.evaluations = 0

    def systems(self, values: dict, mass: float, rig: str = "mass") -> dict:
        """``{state: LinearSystem}`` of the design ``values`` at ``mass`` [kg] on ``rig``."""
        from ..analysis.strategy.stiffness import valve_state_systems

        return valve_state_systems(self.spec.suspension(values, mass), self.positions, rig)

    def stiffness(self, values: dict) -> np.ndarray:
        """Static stiffness K [N/m] of every state at every mass, shape (n_masses, n_states)."""
        out = np.empty((len(self.masses), len(self.states)))
        for i, m in enumerate(self.masses):
            sys = self.systems(values, m, "stiffness")
            out[i] = [sys[s].dc_gain() for s in self.states]
        return out

    def objectives(self, values: dict) -> np.ndarray:
        """``J[case, state]`` at design ``values`` [SI]; ``inf`` where a state is unstable (a
        pole in the right half-plane, K <= 0).

        Raises
        ------
        InputError, ValueError
            Where the model refuses the design (a volume that vanishes inside the stroke...).
        """
        self.evaluations += 1
        spec = self.spec
        J = np.full((len(spec.cases), len(self.states)), np.inf)
        K = self.stiffness(values) if self.targets else None
        for i, m in enumerate(self.masses):
            T = self.systems(values, m, "mass") if self.transmits else None
            stable = None if T is None else [_stable(T[s]) for s in self.states]
            for c, case in enumerate(spec.cases):
                if case.mass != m:
                    continue
                for k, s in enumerate(self.states):
                    if case.transmits:
                        if not stable[k]:
                            continue
                        f = (np.array([case.frequency]) if case.kind == "frequency"
                             else np.geomspace(case.band[0], case.band[1], spec.points))
                        mag = np.abs(np.asarray(T[s].frequency_response(f), complex).reshape(-1))
                        J[c, k] = float(np.sqrt(np.mean(mag ** 2)))
                    elif K[i, k] > 0:
                        value = (math.sqrt(K[i, k] / m) / (2 * math.pi) if case.kind == "natural_frequency"
                                 else K[i, k])
                        J[c, k] = abs(value / case.target - 1.0)
        return np.where(np.isfinite(J), J, np.inf)

    def total(self, J: np.ndarray) -> float:
        """The search's objective: ``max`` (or ``sum``) over the cases of ``min`` over the states."""
        best = J.min(axis=1)
        return float(best.max() if self.spec.combine == "max" else best.sum())


def _stable(system) -> bool:
    p = system.poles()
    if p.size == 0:
        return True
    return bool(np.max(p.real) <= 1e-9 * max(1.0, float(np.max(np.abs(p)))))


def _grid(spec: NetworkDesignSpec) -> np.ndarray:
    """Start points in normalised coordinates, ``grid`` per variable (fewer when ``grid^d`` would
    exceed :data:`MAX_GRID`), shape (n_points, n_variables)."""
    d = len(spec.variables)
    n = spec.grid
    while n > 2 and n ** d > MAX_GRID:
        n -= 1
    axis = np.linspace(0.0, 1.0, n)
    return np.array(list(itertools.product(axis, repeat=d)), float).reshape(-1, d)


def network_design(spec: NetworkDesignSpec, *, show_progress: bool | None = None):
    """The sizes and the valve schedule that minimise a network spec's objective.

    Parameters
    ----------
    spec : NetworkDesignSpec
    show_progress : bool or None
        A progress bar over the evaluations on stderr (None: only on a terminal).

    Returns
    -------
    NetworkDesignResult

    Raises
    ------
    InfeasibleDesignError
        If no point of the start grid is feasible (the message gives the first reason).
    """
    from scipy import optimize

    from ..parallel import progress_bar
    from .network_result import NetworkDesignResult

    started = time.perf_counter()
    ev = NetworkEvaluator(spec)
    grid = _grid(spec)
    budget = grid.shape[0] + (spec.max_evaluations if spec.refine else 0)
    reasons: list[str] = []

    def total(u, bar):
        bar.update(1)
        try:
            J = ev.objectives(spec.values(u))
        except _POINT_ERRORS as exc:
            reasons.append(str(exc))
            return math.inf, None
        value = ev.total(J)
        if not math.isfinite(value):
            reasons.append("every valve state of a case is unstable (K <= 0 or a pole in the right half-plane)")
        return value, J

    with progress_bar(budget, "design", show_progress, unit="design") as bar:
        values = np.array([total(u, bar)[0] for u in grid])
        if not np.any(np.isfinite(values)):
            raise InfeasibleDesignError(
                f"{spec.source}: no design of the {grid.shape[0]}-point start grid over "
                f"{', '.join(v.name for v in spec.variables)} is feasible; first reason: "
                f"{reasons[0] if reasons else 'unknown'}; narrow [limits]")
        ib = int(np.argmin(values))
        u_best, f_best = grid[ib].copy(), float(values[ib])
        grid_best = {"values": spec.values(u_best), "objective": f_best}
        refinement = {"method": None, "success": None, "message": "not refined (search.refine = false)", "nfev": 0,
                      "improved": False, "start": f_best, "end": f_best}
        if spec.refine:
            barrier = 1e6 * (1.0 + abs(f_best))

            def fun(u):
                value, _ = total(u, bar)
                return value if math.isfinite(value) else barrier

            d = grid.shape[1]
            step = 1.0 / max(round(grid.shape[0] ** (1.0 / d)) - 1, 1)
            simplex = [u_best]
            for k in range(d):
                e = np.zeros(d)
                e[k] = step if u_best[k] + step <= 1.0 else -step
                simplex.append(u_best + e)
            out = optimize.minimize(fun, u_best, method="Nelder-Mead", bounds=[(0.0, 1.0)] * d,
                                    options={"initial_simplex": np.array(simplex), "xatol": 1e-9,
                                             "fatol": 1e-13 * max(abs(f_best), 1e-300),
                                             "maxfev": spec.max_evaluations, "maxiter": spec.max_evaluations})
            u = np.clip(out.x, 0.0, 1.0)
            value, _ = total(u, bar)
            improved = math.isfinite(value) and value <= f_best
            refinement = {"method": "Nelder-Mead (bounded, normalised variables, infeasible points rejected)",
                          "success": bool(out.success), "message": str(out.message), "nfev": int(out.nfev),
                          "improved": bool(improved and value < f_best * (1 - 1e-12)), "start": f_best,
                          "end": float(value if improved else f_best)}
            if improved:
                u_best = u
    best = spec.values(u_best)
    J = ev.objectives(best)
    res = NetworkDesignResult.build(spec, ev, best, J, grid_best=grid_best, refinement=refinement,
                                    grid_points=int(grid.shape[0]), runtime=0.0)
    return dataclasses.replace(res, runtime=time.perf_counter() - started)
