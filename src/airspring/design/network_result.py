"""The result of a network design: the sizes, the valve schedule (the state of each case) with each
case's objective, each state's stiffness and where it transmits least, and how the search went
(dict/JSON, CSV, the TOML config of the design, the Markdown report, the chart)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..io.results import number, result_dict, write_table
from ..io.tables import markdown_table
from ..units import format_si

__all__ = ["NetworkDesignResult"]


@dataclass(frozen=True, eq=False)
class NetworkDesignResult:
    """The recommended sizes and valve schedule of a network design.

    Attributes
    ----------
    spec : NetworkDesignSpec
    values : dict
        The design variables ``{name: value}`` [SI].
    states : tuple of str
        The valve states (:attr:`NetworkDesignSpec.positions`).
    schedule : tuple of str
        The state of each case (``spec.cases`` order).
    objectives : ndarray
        ``J[case, state]`` at the design [-] (inf: the state is unstable there).
    objective : float
        The search's objective, ``max`` (or sum) over the cases of the scheduled state's J [-].
    fixed : dict
        ``{state: objective}`` [-] if that one state served every case (no switching).
    stiffness : ndarray
        Static stiffness K [N/m] of each state at each of ``spec.masses``, shape (n_masses, n_states).
    crossings : list of dict
        Where two states' ``|T|`` cross at the design (:func:`~airspring.analysis.strategy.stiffness.crossing_frequencies`
        over ``spec.band``): ``{"mass": kg, "states": (a, b), "frequency": Hz}``.
    envelope : list of dict
        The bands where each state transmits least (:func:`~airspring.analysis.strategy.stiffness.lower_envelope`):
        ``{"mass": kg, "state": name, "band": (f_from, f_to)}`` [Hz].
    grid_best : dict
        The best start-grid point: ``values``, ``objective``.
    refinement : dict
        method, success, message, nfev, improved, start and end objective.
    grid_points, evaluations : int
        Start-grid points; design points evaluated in all.
    runtime : float
        Wall time [s].
    """

    spec: object
    values: dict
    states: tuple
    schedule: tuple
    objectives: np.ndarray
    objective: float
    fixed: dict
    stiffness: np.ndarray
    crossings: list
    envelope: list
    grid_best: dict
    refinement: dict
    grid_points: int
    evaluations: int
    runtime: float

    @classmethod
    def build(cls, spec, ev, values: dict, J: np.ndarray, **search) -> "NetworkDesignResult":
        """The result at the design ``values`` with objectives ``J`` (of evaluator ``ev``)."""
        from ..analysis.strategy.stiffness import crossing_frequencies, lower_envelope

        states = ev.states
        schedule = tuple(states[int(k)] for k in np.argmin(J, axis=1))
        combine = np.max if spec.combine == "max" else np.sum
        fixed = {s: float(combine(J[:, k])) for k, s in enumerate(states)}
        crossings, envelope = [], []
        f = np.geomspace(spec.band[0], spec.band[1], 400)
        masses = [m for m in spec.masses if any(c.transmits and c.mass == m for c in spec.cases)]
        for m in masses:
            sys = ev.systems(values, m, "mass")
            if len(sys) > 1:
                crossings += [{"mass": m, "states": (a, b), "frequency": fx}
                              for a, b, fx in crossing_frequencies(sys, band=spec.band, points=800)]
            names, _ = lower_envelope(f, sys)
            start = 0
            for i in range(1, f.size + 1):
                if i == f.size or names[i] != names[start]:
                    envelope.append({"mass": m, "state": str(names[start]), "band": (float(f[start]), float(f[i - 1]))})
                    start = i
        return cls(spec=spec, values=dict(values), states=states, schedule=schedule, objectives=J,
                   objective=ev.total(J), fixed=fixed, stiffness=ev.stiffness(values), crossings=crossings,
                   envelope=envelope, evaluations=ev.evaluations, **search)

    # -- derived -------------------------------------------------------------------------------
    @property
    def case_objective(self) -> np.ndarray:
        """The scheduled state's objective of each case [-]."""
        return self.objectives.min(axis=1)

    @property
    def best_fixed(self) -> str:
        """The state that alone (no switching) has the least objective."""
        return min(self.fixed, key=lambda s: self.fixed[s])

    @property
    def natural_frequency(self) -> np.ndarray:
        """``sqrt(K / M) / (2 pi)`` [Hz] of each state at each mass, shape (n_masses, n_states)."""
        M = np.array([np.nan if m is None else m for m in self.spec.masses], float)[:, None]
        return np.sqrt(np.clip(self.stiffness, 0.0, None) / M) / (2 * math.pi)

    def suspension(self, mass: float | None = None):
        """The base with the recommended sizes (its valves as the config gives them), at ``mass`` [kg]."""
        return self.spec.suspension(self.values, mass)

    def at_limits(self) -> list[str]:
        """The variables the design sits on a limit of (relative 1e-6 in the search's scale)."""
        out = []
        for v in self.spec.variables:
            x = self.values[v.name]
            for side, b in (("low", v.low), ("high", v.high)):
                if abs(x - b) <= 1e-6 * max(abs(b), abs(v.high - v.low)):
                    out.append(f"{v.name} ({side})")
        return out

    # -- output ----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The design, the schedule and the search (SI units, f in Hz; JSON-serialisable)."""
        spec = self.spec
        masses = list(spec.masses)
        pipes = {s: {"stiffness_n_per_m": [number(x) for x in self.stiffness[:, k]],
                     "f_n_hz": [number(x) for x in self.natural_frequency[:, k]],
                     "objective": number(self.fixed[s])} for k, s in enumerate(self.states)}
        cases = []
        for c, case in enumerate(spec.cases):
            d = {"name": case.name, "kind": case.kind, "mass_kg": case.mass}
            if case.kind == "frequency":
                d["frequency_hz"] = case.frequency
            elif case.kind == "band":
                d["band_hz"] = list(case.band)
            elif case.kind == "natural_frequency":
                d["target_f_n_hz"] = case.target
            else:
                d["target"] = {"stiffness_n_per_m": case.target}
            d.update(state=self.schedule[c], objective=number(self.case_objective[c]),
                     by_state=[{"state": s, "objective": number(self.objectives[c, k])}
                               for k, s in enumerate(self.states)])
            cases.append(d)
        ref = {k: v for k, v in self.refinement.items() if k not in ("start", "end")}
        ref.update(objective_start=number(self.refinement.get("start")), objective_end=number(self.refinement.get("end")))
        return result_dict(
            "design", pipes, title=spec.title, source=spec.source, base=spec.base_source, objective_kind="network",
            combine=spec.combine, objective=number(self.objective), values=dict(self.values),
            limits={"values": {v.name: [v.low, v.high] for v in spec.variables}}, at_limits=self.at_limits(),
            valves=list(spec.valves), states=list(self.states), mass_kg=masses, cases=cases,
            fixed={"state": self.best_fixed, "objective": number(self.fixed[self.best_fixed])},
            crossings=[{"mass_kg": x["mass"], "states": list(x["states"]), "frequency_hz": x["frequency"]}
                       for x in self.crossings],
            envelope=[{"mass_kg": e["mass"], "state": e["state"], "band_hz": list(e["band"])} for e in self.envelope],
            grid={"points": self.grid_points, "best": {"values": self.grid_best["values"],
                                                       "objective": number(self.grid_best["objective"])}},
            refinement=ref, nfev=self.evaluations, runtime_s=float(self.runtime))

    def to_csv(self, path) -> None:
        """Write the schedule, one row per case: ``case, kind, mass_kg, state, objective`` and each
        state's objective (``objective[STATE]``), atomically."""
        cols = {"case": [c.name for c in self.spec.cases], "kind": [c.kind for c in self.spec.cases],
                "mass_kg": np.array([np.nan if c.mass is None else c.mass for c in self.spec.cases]), "state": list(self.schedule),
                "objective": self.case_objective}
        for k, s in enumerate(self.states):
            cols[f"objective[{s}]"] = self.objectives[:, k]
        write_table(path, cols)

    def table(self) -> str:
        """The text the command line prints (:meth:`report`)."""
        return self.report().rstrip("\n")

    def to_toml(self) -> str:
        """The config of the designed network (the base with the recommended sizes, its valves as
        given), with the schedule as a comment."""
        from ..config.toml_writer import suspension_to_toml

        spec = self.spec
        comment = "\n".join([f"airspring design of a network; spec: {spec.source}; base: {spec.base_source}",
                             f"objective ({spec.combine} over the cases) {self.objective:.6g}",
                             "valve schedule: " + "; ".join(f"{c.name} ({c.describe()}): {s}"
                                                            for c, s in zip(spec.cases, self.schedule))])
        return suspension_to_toml(self.suspension(), comment=comment, title="design: " + (spec.title or spec.source))

    def report(self) -> str:
        """Markdown: the sizes, the schedule with each case's objective, the states' stiffness and
        bands, the search."""
        spec = self.spec
        lines = [f"# Network design: {spec.title or spec.source}", "",
                 f"Base `{spec.base_source}`; {len(self.states)} valve state{'s' if len(self.states) > 1 else ''} "
                 f"({'valves switched: ' + ', '.join(spec.valves) if spec.valves else 'the config valves, no switching'}); "
                 f"{len(spec.cases)} case{'s' if len(spec.cases) > 1 else ''}; objective: the "
                 f"{'worst case' if spec.combine == 'max' else 'sum'} over the cases of the scheduled state's. "
                 "Numbers from the core's linearization of each state (mass rig: T = X/Y; stiffness rig: K).", "",
                 "## Sizes", ""]
        rows = []
        for v in spec.variables:
            x = self.values[v.name]
            rows.append((f"`{v.name}`", _fmt(x, v.unit), f"{_fmt(v.low, v.unit)} - {_fmt(v.high, v.unit)}",
                         "yes" if any(a.startswith(v.name + " ") for a in self.at_limits()) else ""))
        lines += [markdown_table(rows, ("variable", "value", "range", "at a limit")), "", "## Valve schedule", ""]
        rows = []
        for c, case in enumerate(spec.cases):
            rows.append((case.name, _mass(case.mass), case.describe(), f"`{self.schedule[c]}`",
                         f"{self.case_objective[c]:.5g}", " ".join(f"{self.objectives[c, k]:.4g}"
                                                                    for k in range(len(self.states)))))
        lines += [markdown_table(rows, ("case", "mass", "asks", "state", "objective",
                                        "each state's (" + ", ".join(self.states) + ")")), ""]
        fx = self.best_fixed
        gain = "" if not self.fixed[fx] > 0 else f" ({100 * (1 - self.objective / self.fixed[fx]):.1f} % less with the schedule)"
        lines += [f"Objective {self.objective:.6g}; the best single state, `{fx}` for every case: "
                  f"{self.fixed[fx]:.6g}{gain}.", "", "## The valve states at the design", ""]
        rows = []
        for k, s in enumerate(self.states):
            rows.append((f"`{s}`",) + tuple(f"{self.stiffness[i, k] / 1e3:.5g} kN/m"
                                            + ("" if spec.masses[i] is None else f", {self.natural_frequency[i, k]:.4g} Hz")
                                            for i in range(len(spec.masses))))
        lines += [markdown_table(rows, ("state",) + tuple(f"K, f_n at {_mass(m)}" for m in spec.masses)), ""]
        if self.envelope:
            lines += ["Where each state transmits least (the lower envelope of the states' |T|, "
                      f"{spec.band[0]:g}-{spec.band[1]:g} Hz):", ""]
            rows = [(f"{e['mass']:g} kg", f"`{e['state']}`", f"{e['band'][0]:.4g}-{e['band'][1]:.4g} Hz")
                    for e in self.envelope]
            lines += [markdown_table(rows, ("mass", "state", "band")), ""]
            env_x = _envelope_crossings(self)
            if env_x:
                lines += ["It switches at the crossing frequencies " + ", ".join(env_x) + " (two undamped springs: "
                          "below their crossing the stiffer transmits less, above it the softer; with damping and "
                          "the connections' dynamics the linearization decides).", ""]
        ref = self.refinement
        lines += ["## Search", "",
                  f"Start grid of {self.grid_points} points (best {self.grid_best['objective']:.6g}); "
                  + (f"{ref['method']}: {ref['nfev']} evaluations, {ref['message']}, "
                     f"{'improved' if ref['improved'] else 'no improvement'} to {ref['end']:.6g}"
                     if ref["method"] else ref["message"])
                  + f"; {self.evaluations} design points in {self.runtime:.2f} s."
                  + (f" On a limit: {', '.join(self.at_limits())}." if self.at_limits() else ""), ""]
        return "\n".join(lines)

    def plot(self, path=None, *, title=None):
        """The design chart (:func:`airspring.plotting.network_design.plot_network_design`): each
        state's |T| with the cases and their scheduled states, and each state's K and f_n.
        Returns ``(fig, axes)``; saves a PNG (atomically) if ``path`` is given."""
        from ..plotting.network_design import plot_network_design

        return plot_network_design(self, path, title=title)


def _mass(m) -> str:
    """``"2039 kg"``, or the base's load where a case gives no mass."""
    return "the base's load" if m is None else f"{m:g} kg"


def _fmt(x: float, unit: str) -> str:
    """A value for the report: volumes in litres, lengths under 1 m in mm, else SI."""
    if unit == "volume":
        return f"{x * 1e3:.5g} L"
    if unit == "length" and abs(x) < 1.0:
        return f"{x * 1e3:.5g} mm"
    return format_si(x, unit)


def _envelope_crossings(r) -> list[str]:
    """The crossing frequencies where the lower envelope changes state, as text."""
    out = []
    for m in sorted({e["mass"] for e in r.envelope}):
        env = [e for e in r.envelope if e["mass"] == m]
        for a, b in zip(env, env[1:]):
            pair = {a["state"], b["state"]}
            near = [x for x in r.crossings if x["mass"] == m and set(x["states"]) == pair]
            if near:
                fx = min(near, key=lambda x: abs(x["frequency"] - b["band"][0]))["frequency"]
                out.append(f"{fx:.4g} Hz (`{a['state']}` -> `{b['state']}`"
                           + (f", {m:g} kg)" if len(r.spec.masses) > 1 else ")"))
    return out
