"""The result of a design: the recommendation, how it was found, and its outputs (a dict for JSON,
the TOML config of the recommended suspension, the Markdown report, the chart)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..io.results import result_dict, write_table
from ..config.toml_writer import suspension_to_toml
from ..model.components import Pipe
from ..model.linear import LinearModel
from ..model.suspension import Suspension
from .evaluate import Evaluator
from .report import design_report, masses_text, span
from .spec import DesignSpec

__all__ = ["DesignResult"]


@dataclass(frozen=True, eq=False)
class DesignResult:
    """The recommended design and how it was found.

    Attributes
    ----------
    spec : DesignSpec
    spring_volume, reservoir_volume : float
        Recommended V_s, V_r [m^3].
    pipe_below, pipe_above : Pipe
        The pair: the smaller-C_r pipe (used below f_tr) and the larger (above).
    restriction_below, restriction_above : float
        Their C_r [m^3/(Pa s)].
    objective : float
        Worst case over the masses: |X/Y|_tr [-] ("transition") or a_w [m/s^2] ("road").
    envelope_rms : float
        Worst case over the masses of the ideal-switching envelope RMS over the band [-].
    worst_mass : float
        The mass [kg] where the objective is worst.
    masses, gauge_pressure : ndarray
        [kg], [Pa].
    theta, transition_frequency, transmissibility_at_transition : ndarray
        Per mass: theta [-], f_tr [Hz], |X/Y|_tr [-] (eqs. 31, 39, 40).
    envelope_by_mass : ndarray
        Envelope RMS per mass [-].
    aw_by_mass : ndarray or None
        Road: a_w [m/s^2] per mass and pipe of the pair, shape (n_masses, 2).
    road_pipe : tuple of str or None
        Road: the pipe the ideal rule uses at each mass.
    grid_spring_volume, grid_reservoir_volume : ndarray
        Grid axes [m^3].
    grid_objective, grid_secondary : ndarray
        Objective and envelope RMS on the grid, shape (n_Vs, n_Vr, n_pairs); NaN where infeasible.
    grid_reasons : ndarray of int
        Infeasibility bits (:data:`~airspring.design.evaluate.REASONS`) per grid point, shape (n_Vs, n_Vr); 0 feasible.
    grid_transition_frequency : ndarray
        (min, max) over masses of f_tr on the grid [Hz], shape (n_Vs, n_Vr, 2).
    pairs : list of (int, int)
        The pairs of the grid's last axis (indices into ``spec.pipes``).
    grid_best : dict
        The best grid point: spring_volume, reservoir_volume, pair, objective, envelope_rms.
    refinement : dict
        method, success, message, nfev, improved (bool), start and end objective.
    frequency : ndarray or None
        Road: the frequencies of the a_w integral [Hz].
    runtime : float
        Wall time of :func:`design` [s].
    tradeoff : Tradeoff or None
        A quarter-car spec with ``[objectives]``: the comfort / road-holding / travel trade-off
        (:mod:`airspring.design.tradeoff`); None otherwise.
    """

    spec: DesignSpec
    spring_volume: float
    reservoir_volume: float
    pipe_below: Pipe
    pipe_above: Pipe
    restriction_below: float
    restriction_above: float
    objective: float
    envelope_rms: float
    worst_mass: float
    masses: np.ndarray
    gauge_pressure: np.ndarray
    theta: np.ndarray
    transition_frequency: np.ndarray
    transmissibility_at_transition: np.ndarray
    envelope_by_mass: np.ndarray
    aw_by_mass: np.ndarray | None
    road_pipe: tuple[str, ...] | None
    grid_spring_volume: np.ndarray
    grid_reservoir_volume: np.ndarray
    grid_objective: np.ndarray
    grid_secondary: np.ndarray
    grid_reasons: np.ndarray
    grid_transition_frequency: np.ndarray
    pairs: list
    grid_best: dict
    refinement: dict
    frequency: np.ndarray | None
    runtime: float
    tradeoff: object = None

    # -- derived -------------------------------------------------------------------------------
    @property
    def kind(self) -> str:
        return self.spec.objective.kind

    @property
    def worst_index(self) -> int:
        return int(np.argmin(np.abs(self.masses - self.worst_mass)))

    @property
    def pair_index(self) -> int:
        """Index of the recommended pair in :attr:`pairs`."""
        names = [p.name for p in self.spec.pipes]
        return self.pairs.index((names.index(self.pipe_below.name), names.index(self.pipe_above.name)))

    def suspension(self, mass: float | None = None) -> Suspension:
        """The recommended suspension with both pipes, at ``mass`` [kg] (default the worst case)."""
        return self.spec.suspension(self.spring_volume, self.reservoir_volume,
                                    self.worst_mass if mass is None else mass,
                                    pipes=(self.pipe_below, self.pipe_above))

    def linear_models(self, mass: float | None = None) -> tuple[LinearModel, LinearModel]:
        """The linear models of the two pipes (below, above) at ``mass`` [kg]."""
        s = self.suspension(mass)
        return tuple(LinearModel.from_suspension(v) for v in s.variants())

    def binding(self) -> list[dict]:
        """The limits the recommendation sits on, with the objective's slope if each were relaxed.

        Each entry: ``limit`` (e.g. ``"limits.reservoir_volume"``), ``side`` ("low"/"high"),
        ``value`` [SI], and for the volume limits ``slope``: d(objective)/d(ln V) just outside
        (negative: relaxing the limit would still improve the design).
        """
        spec, out = self.spec, []
        ev = Evaluator(spec)
        pair = self.pairs[self.pair_index]
        for key, name, v in (("spring_volume", "V_s", self.spring_volume),
                             ("reservoir_volume", "V_r", self.reservoir_volume)):
            lo, hi = getattr(spec, key)
            for side, bound, sign in (("low", lo, -1.0), ("high", hi, 1.0)):
                if abs(v / bound - 1.0) < 1e-6:
                    h = 1e-4
                    vout = v * math.exp(sign * h)
                    args = (vout, self.reservoir_volume) if key == "spring_volume" else (self.spring_volume, vout)
                    f1, viol = ev.primary(*args, pair)
                    slope = (f1 - self.objective) / h
                    out.append({"limit": f"limits.{key}", "name": name, "side": side, "value": bound,
                                "slope": slope, "outside_feasible": viol == 0.0})
        vmin = spec.spring_volume_floor
        if vmin is not None:
            if self.spring_volume <= vmin * (1 + 1e-3):
                out.append({"limit": "spring stroke", "name": "V_s", "side": "low", "value": vmin, "slope": None,
                            "outside_feasible": False})
        if spec.transition_frequency is not None:
            lo, hi = spec.transition_frequency
            f = self.transition_frequency
            if f.min() <= lo * (1 + 1e-3):
                out.append({"limit": "limits.transition_frequency", "name": "f_tr", "side": "low", "value": lo,
                            "slope": None, "mass": float(self.masses[np.argmin(f)])})
            if f.max() >= hi * (1 - 1e-3):
                out.append({"limit": "limits.transition_frequency", "name": "f_tr", "side": "high", "value": hi,
                            "slope": None, "mass": float(self.masses[np.argmax(f)])})
        return out

    # -- output ----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The recommendation and its diagnostics (SI units, f in Hz; JSON-serialisable)."""
        def fl(a):
            return [None if not np.isfinite(x) else float(x) for x in np.ravel(a)]

        best_map = np.nanmin(np.where(np.isfinite(self.grid_objective), self.grid_objective, np.inf), axis=2)
        best_map = np.where(np.isfinite(best_map), best_map, np.nan)
        def pipe(role, p, restriction):
            return {"role": role, "law": p.law, "restriction_m3_per_pa_s": restriction, "diameter_m": p.diameter,
                    "length_m": p.length}

        pipes = {self.pipe_below.name: pipe("below", self.pipe_below, self.restriction_below)}
        pipes.setdefault(self.pipe_above.name, pipe("above", self.pipe_above, self.restriction_above))
        gb = self.grid_best
        ref = {k: v for k, v in self.refinement.items() if k not in ("start", "end")}
        ref.update(objective_start=self.refinement.get("start"), objective_end=self.refinement.get("end"))
        d = {
            "title": self.spec.title,
            "source": self.spec.source,
            "base": self.spec.base_source,
            "objective_kind": self.kind,
            "objective": float(self.objective),
            "objective_unit": "1" if self.kind == "transition" else "m/s^2",
            "envelope_rms": float(self.envelope_rms),
            "band_hz": list(self.spec.objective.band),
            "spring_volume_m3": float(self.spring_volume),
            "reservoir_volume_m3": float(self.reservoir_volume),
            "pipe_below": self.pipe_below.name,
            "pipe_above": self.pipe_above.name,
            "worst_mass_kg": float(self.worst_mass),
            "mass_kg": fl(self.masses),
            "gauge_pressure_pa": fl(self.gauge_pressure),
            "theta": fl(self.theta),
            "f_transition_hz": fl(self.transition_frequency),
            "transmissibility_at_transition": fl(self.transmissibility_at_transition),
            "envelope_rms_by_mass": fl(self.envelope_by_mass),
            "f_transition_range_hz": [float(self.transition_frequency.min()),
                                      float(self.transition_frequency.max())],
            "binding": [{("mass_kg" if k == "mass" else k): (None if isinstance(v, float) and not math.isfinite(v) else v)
                         for k, v in b.items()} for b in self.binding()],
            "grid": {
                "points": self.spec.grid, "spacing": self.spec.spacing,
                "spring_volume_m3": fl(self.grid_spring_volume),
                "reservoir_volume_m3": fl(self.grid_reservoir_volume),
                "best_objective": [fl(row) for row in best_map],
                "reasons": self.grid_reasons.tolist(),
                "n_infeasible": int(np.count_nonzero(self.grid_reasons)),
                "best": {"spring_volume_m3": gb["spring_volume"], "reservoir_volume_m3": gb["reservoir_volume"],
                         "pair": gb["pair"], "objective": gb["objective"], "envelope_rms": gb["envelope_rms"]},
            },
            "refinement": ref,
            "validity": [n.to_dict() for n in self.validity],
            "runtime_s": float(self.runtime),
        }
        if self.kind == "road":
            d["road"] = {"road_class": self.spec.objective.road_class, "speed_m_per_s": self.spec.objective.speed,
                         "comfort_by_mass_m_per_s2": [fl(r) for r in self.aw_by_mass], "pipe_by_mass": list(self.road_pipe)}
        if self.tradeoff is not None:
            d["tradeoff"] = {k: v for k, v in self.tradeoff.to_dict().items() if k not in ("result", "pipes")}
        return result_dict("design", pipes, **d)

    def to_csv(self, path) -> None:
        """Write the recommendation across the masses: ``mass_kg, gauge_pressure_pa, theta,
        f_transition_hz, transmissibility_at_transition, envelope_rms_by_mass``, atomically."""
        write_table(path, {"mass_kg": self.masses, "gauge_pressure_pa": self.gauge_pressure, "theta": self.theta,
                           "f_transition_hz": self.transition_frequency,
                           "transmissibility_at_transition": self.transmissibility_at_transition,
                           "envelope_rms_by_mass": self.envelope_by_mass})

    def table(self) -> str:
        """The text the command line prints (:meth:`report`, Markdown)."""
        return self.report().rstrip("\n")

    def to_toml(self) -> str:
        """The config of the recommended suspension (:meth:`suspension`): the base with the
        recommended volumes and the two pipes, loaded at the worst-case mass, written exactly
        (:func:`~airspring.config.toml_writer.suspension_to_toml`), with a comment on the design."""
        spec = self.spec
        lo, hi = self.transition_frequency.min(), self.transition_frequency.max()
        unit = "" if self.kind == "transition" else " m/s^2"
        comment = "\n".join([
            "airspring design for the switching strategy (Nieto et al. 2008, section 5)",
            f"spec: {spec.source}; base: {spec.base_source}; objective: {self.kind}",
            f"{masses_text(self.masses)}; worst case {self.objective:.6g}{unit} at {self.worst_mass:g} kg",
            f"f_tr = {span(lo, hi, '.4g', 'Hz')}{' over the masses' if self.masses.size > 1 else ''}; "
            f"switch to {self.pipe_above.name!r} above f_tr, "
            f"{self.pipe_below.name!r} below",
            "loaded at the worst-case mass; for another, change load.mass and delete load.pressure "
            "(then p_g = M g / A_s)",
        ])
        return suspension_to_toml(self.suspension(), comment=comment,
                                  title="design: " + (spec.title or spec.source))

    @property
    def validity(self) -> list:
        """Where the design was computed outside the model's validity
        (:class:`~airspring.diagnostics.validity.ValidityNote`): none, as the design runs the linear
        model only (closed forms, no flow or stroke along a run); the nonlinear check of a design
        is ``airspring strategy`` on its config."""
        return []

    def report(self) -> str:
        """A short Markdown text: the recommendation and why (binding limits, worst mass, f_tr, pair),
        and the quarter car's trade-off if the spec has ``[objectives]``."""
        text = design_report(self)
        return text if self.tradeoff is None else text + "\n" + self.tradeoff.report()

    def plot(self, path=None, *, title=None):
        """Design chart: the worst-case objective over (V_r, V_s) (best pair at each point;
        infeasible designs hatched, optimum marked), and f_tr, |X/Y|_tr (and a_w) against mass;
        for a spec with ``[objectives]`` the trade-off's Pareto front instead (:meth:`Tradeoff.plot`).

        Returns ``(fig, axes)``; saves a PNG (atomically) if ``path`` is given.
        """
        if self.tradeoff is not None:
            return self.tradeoff.plot(path, title=title)
        from ..plotting.design import plot_design

        return plot_design(self, path, title=title)

