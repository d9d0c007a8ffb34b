"""Results of a strategy evaluation: :class:`StrategyRun` (one run and its metrics) and
:class:`StrategyResult` (all runs, the comparisons, JSON, CSV, a text report; the figure is drawn
by :func:`airspring.plotting.strategy.plot_strategy`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...io.results import result_dict
from ...io.tables import text_table
from ...diagnostics.validity import notes_to_dicts, warning_lines
from ...signals.excitation import Excitation
from ...solvers.switching import SwitchingResult

__all__ = ["METRICS", "QUARTER_CAR_METRICS", "METRIC_UNITS", "METRIC_KEYS", "StrategyRun", "StrategyResult"]

#: The metrics of every run, in the order of tables and :meth:`StrategyResult.to_dict`.
METRICS = ("rms_transmissibility", "peak_transmissibility", "wk_rms_acceleration", "rms_rattle",
           "max_rattle", "switches")
#: Units of the metrics, for tables.
METRIC_UNITS = {"rms_transmissibility": "-", "peak_transmissibility": "-", "wk_rms_acceleration": "m/s^2",
                "rms_rattle": "m", "max_rattle": "m", "switches": "-", "tyre_load_rms": "-", "lift_time": "s"}
#: The key of each metric in JSON, CSV headers and tables (:mod:`airspring.io.glossary`).
METRIC_KEYS = {"rms_transmissibility": "rms_transmissibility", "peak_transmissibility": "peak_transmissibility",
               "wk_rms_acceleration": "comfort_m_per_s2", "rms_rattle": "rms_rattle_m", "max_rattle": "max_rattle_m",
               "switches": "switches", "tyre_load_rms": "tyre_load_rms", "lift_time": "lift_time_s"}
#: The metrics a quarter car's runs add (road holding): RMS dynamic tyre load over the static tyre
#: load (M + m_w) g, and the time with the tyre off the road.
QUARTER_CAR_METRICS = ("tyre_load_rms", "lift_time")


@dataclass
class StrategyRun:
    """One run of a strategy evaluation and its metrics.

    Attributes
    ----------
    name : str
        ``"switching"``, ``"oracle"`` or a pipe name.
    kind : {"switching", "oracle", "passive"}
    controller : str
        What drove the valve.
    run : SwitchingResult or None
        The time history (``run.result``), valve positions and the controller's estimate.
    rms_transmissibility, peak_transmissibility : float
        Over the band [-] (see the module docstring).
    wk_rms_acceleration : float
        Wk-weighted RMS mass acceleration [m/s^2] (the body's on the quarter car).
    rms_rattle, max_rattle : float
        RMS and largest modulus of z - z0 [m] (the suspension travel x - x_w on the quarter car).
    switches : int
    frequency : ndarray
        Frequencies of the transmissibility [Hz]: the dwells (stepped) or the H1 bins in the band.
    transmissibility : ndarray of complex
        X/Y at ``frequency``.
    delays, switch_delays : list of float
        Estimator and switch delays [s] (switching run, sine-type excitations).
    elapsed : float
        Wall time of the simulation [s].
    success : bool
        False when the simulation failed (e.g. the spring left the physical range of its laws):
        then ``run`` is None, the metrics are NaN and ``message`` says why.
    message : str
    tyre_load_rms, lift_time : float or None
        The quarter car's (None on the mass rig): RMS dynamic tyre load over the static tyre
        load [-], time with the tyre off the road [s].
    first_lift : float or None
        When the tyre first left the road [s] (None: it never did, or the mass rig).
    """

    name: str
    kind: str
    controller: str
    run: SwitchingResult
    rms_transmissibility: float
    peak_transmissibility: float
    wk_rms_acceleration: float
    rms_rattle: float
    max_rattle: float
    switches: int
    frequency: np.ndarray
    transmissibility: np.ndarray
    delays: list = field(default_factory=list)
    switch_delays: list = field(default_factory=list)
    elapsed: float = 0.0
    success: bool = True
    message: str = ""
    tyre_load_rms: float | None = None
    lift_time: float | None = None
    first_lift: float | None = None

    @property
    def delay(self) -> float | None:
        """Mean estimator delay [s]; None where not measured."""
        return float(np.mean(self.delays)) if self.delays else None

    @property
    def switch_delay(self) -> float | None:
        """Mean delay from a true crossing of f_tr to the valve switching [s]; None if none."""
        return float(np.mean(self.switch_delays)) if self.switch_delays else None

    @property
    def metric_names(self) -> tuple:
        """:data:`METRICS`, and :data:`QUARTER_CAR_METRICS` for a quarter car's run."""
        return METRICS + (QUARTER_CAR_METRICS if self.tyre_load_rms is not None else ())

    def metrics(self) -> dict:
        """The metrics by name (:attr:`metric_names`)."""
        return {k: getattr(self, k) for k in self.metric_names}

    def to_dict(self) -> dict:
        """The run's metrics by their keys (:data:`METRIC_KEYS`), ``kind``, ``controller``,
        ``delay_s``, ``switch_delay_s``, ``elapsed_s``, ``success`` (and ``error`` if it failed)."""
        d = {"name": self.name}
        d.update({METRIC_KEYS[k]: _json_number(v) for k, v in self.metrics().items()})
        d.update({"kind": self.kind, "controller": self.controller, "delay_s": _json_number(self.delay),
                  "switch_delay_s": _json_number(self.switch_delay), "elapsed_s": round(self.elapsed, 3),
                  "success": self.success})
        if self.tyre_load_rms is not None:
            d["first_lift_s"] = _json_number(self.first_lift)
        if not self.success:
            d["error"] = self.message
        return d


def _ratio(a, b) -> float:
    """a / b, NaN where b is 0 (a tyre that never lifted)."""
    return a / b if b != 0 else math.nan


def _json_number(v):
    if v is None:
        return None
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return int(v)
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass
class StrategyResult:
    """The operating strategy evaluated on one excitation (:func:`evaluate_strategy`).

    Attributes
    ----------
    f_transition : float
        Transition frequency of the linear model [Hz], eq. (39).
    transmissibility_at_transition : float
        ``|X/Y|_tr`` [-], eq. (40).
    below, above : str
        Pipes used below and above f_tr (smallest and largest C_r).
    excitation_kind : str
    controller : str
        Controller of the switching run.
    excitation : Excitation
    duration : float
        [s].
    band : tuple of float
        [Hz].
    runs : list of StrategyRun
        ``switching``, ``oracle``, then every pipe passive, in the suspension's order.
    notes : list of str
        Runs that failed, and why.
    elapsed : float
        Wall time of the evaluation [s].
    validity : list of ValidityNote
        Where the runs left the model's validity (laminar flow, stroke), one note per run and
        kind, each named by the run that raised it (:mod:`airspring.diagnostics.validity`).
    states : tuple of str
        A network's valve states, the passive runs (:mod:`.network`); empty for pipes.
    crossings : list of (str, str, float)
        A network's: where each pair of states' ``|T|`` curves cross inside the band [Hz]
        (:func:`~.stiffness.crossing_frequencies`).
    breaks : list of (float, str, str)
        A network's: where the lower envelope of the states' ``|T|`` changes state inside the
        band, ``(f [Hz], state below, state above)`` (:func:`~.stiffness.envelope_breaks`).
    air_balance : dict
        A network's: each run's largest relative change of its total air mass [-].
    """

    f_transition: float
    transmissibility_at_transition: float
    below: str
    above: str
    excitation_kind: str
    controller: str
    excitation: Excitation
    duration: float
    band: tuple
    runs: list
    notes: list = field(default_factory=list)
    elapsed: float = 0.0
    excitation_info: dict = field(default_factory=dict)
    validity: list = field(default_factory=list)
    states: tuple = ()
    crossings: list = field(default_factory=list)
    breaks: list = field(default_factory=list)
    air_balance: dict = field(default_factory=dict)

    @property
    def network(self) -> bool:
        """True for a network's valve states (stiffness switching), False for pipes."""
        return bool(self.states)

    @property
    def metric_names(self) -> tuple:
        """:data:`METRICS`, and :data:`QUARTER_CAR_METRICS` when the runs are a quarter car's."""
        quarter = any(r.tyre_load_rms is not None for r in self.runs)
        return METRICS + (QUARTER_CAR_METRICS if quarter else ())

    def run(self, name: str) -> StrategyRun:
        """The run called ``name``."""
        for r in self.runs:
            if r.name == name:
                return r
        raise InputError(f"run {name!r}: none; runs are {', '.join(r.name for r in self.runs)}")

    @property
    def passive(self) -> list:
        """The passive runs."""
        return [r for r in self.runs if r.kind == "passive"]

    def best_passive(self, metric: str = "rms_transmissibility") -> StrategyRun | None:
        """The successful passive run with the smallest ``metric``; None if every one failed."""
        if metric not in self.metric_names:
            raise InputError(f"metric = {metric!r}: must be one of {', '.join(self.metric_names)}")
        ok = [r for r in self.passive if r.success]
        return min(ok, key=lambda r: getattr(r, metric)) if ok else None

    def improvement(self, metric: str = "rms_transmissibility", run: str = "switching") -> float:
        """``1 - metric(run) / metric(best passive run)`` [-]: > 0 where ``run`` does better
        (NaN where a run failed)."""
        best = self.best_passive(metric)
        if best is None:
            return math.nan
        return 1.0 - _ratio(getattr(self.run(run), metric), getattr(best, metric))

    def penalty(self, metric: str = "wk_rms_acceleration") -> float:
        """``metric(switching) / metric(oracle) - 1`` [-]: what the realisable controller loses
        against perfect knowledge."""
        names = tuple(m for m in self.metric_names if m != "switches")
        if metric not in names:
            raise InputError(f"metric = {metric!r}: must be one of {', '.join(names)}")
        return _ratio(getattr(self.run("switching"), metric), getattr(self.run("oracle"), metric)) - 1.0

    # -- output -------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): ``pipes`` holds the runs by
        name (``switching``, ``oracle``, each pipe passive; :meth:`StrategyRun.to_dict`); at the top
        ``f_transition_hz``, ``transmissibility_at_transition``, ``below``, ``above``,
        ``excitation``, ``controller``, ``duration_s``, ``band_hz``, ``best_passive``,
        ``improvement_vs_best_passive``, ``penalty_vs_oracle`` (by metric key), ``notes``,
        ``validity``, ``elapsed_s``. Non-finite numbers become null."""
        metrics = tuple(m for m in self.metric_names if m != "switches")
        runs = {r.name: {k: v for k, v in r.to_dict().items() if k != "name"} for r in self.runs}
        for name, change in self.air_balance.items():  # a network's
            runs[name]["air_mass_error"] = _json_number(change)
        return result_dict(
            "strategy", runs,
            f_transition_hz=_json_number(self.f_transition),
            transmissibility_at_transition=_json_number(self.transmissibility_at_transition),
            below=self.below,
            above=self.above,
            excitation=dict(self.excitation_info),
            controller=self.controller,
            duration_s=self.duration,
            band_hz=list(self.band),
            best_passive={METRIC_KEYS[m]: getattr(self.best_passive(m), "name", None) for m in metrics},
            improvement_vs_best_passive={METRIC_KEYS[m]: _json_number(self.improvement(m)) for m in metrics},
            penalty_vs_oracle={METRIC_KEYS[m]: _json_number(self.penalty(m)) for m in metrics},
            notes=list(self.notes),
            validity=notes_to_dicts(self.validity),
            elapsed_s=round(self.elapsed, 3),
            **(self._network_dict() if self.network else {}),
        )

    def _network_dict(self) -> dict:
        """A network's keys of :meth:`to_dict`: ``states``, ``crossings`` (``a``, ``b``,
        ``crossing_frequency_hz``), ``envelope_breaks`` (``crossing_frequency_hz``, ``below``,
        ``above``) and ``oracle_vs_best_passive`` (by metric key: ``1 - oracle / best fixed``, > 0
        where the oracle does better); each run's ``air_mass_error`` is in its object."""
        metrics = tuple(m for m in self.metric_names if m != "switches")
        return dict(states=list(self.states),
                    crossings=[{"a": a, "b": b, "crossing_frequency_hz": float(f)} for a, b, f in self.crossings],
                    envelope_breaks=[{"crossing_frequency_hz": float(f), "below": a, "above": b}
                                     for f, a, b in self.breaks],
                    oracle_vs_best_passive={METRIC_KEYS[m]: _json_number(self.improvement(m, "oracle"))
                                            for m in metrics})

    def table(self) -> str:
        """The text the command line prints (:meth:`report`)."""
        return self.report()

    def to_csv(self, path: str | Path) -> None:
        """Write the metrics table, one row per run (columns ``name``, ``kind``, the
        :data:`METRICS` in SI, ``delay_s``, ``switch_delay_s``), atomically."""
        from ...io.results import write_table

        cols = {"name": [r.name for r in self.runs], "kind": [r.kind for r in self.runs]}
        for m in self.metric_names:
            cols[METRIC_KEYS[m]] = np.array([getattr(r, m) for r in self.runs], dtype=float if m != "switches" else int)
        cols["delay_s"] = np.array([np.nan if r.delay is None else r.delay for r in self.runs])
        cols["switch_delay_s"] = np.array([np.nan if r.switch_delay is None else r.switch_delay for r in self.runs])
        write_table(path, cols)

    def report(self) -> str:
        """A readable summary: the transition point, the metrics table, the comparisons."""
        head = (f"strategy: {self.excitation_kind} excitation, {self.controller} controller, "
                f"{self.duration:.6g} s, band {self.band[0]:g}-{self.band[1]:g} Hz\n"
                + (self._network_head() if self.network else
                   f"transition: f_tr = {self.f_transition:.6g} Hz, |X/Y|_tr = "
                   f"{self.transmissibility_at_transition:.6g}; below: {self.below}, above: {self.above}"))
        names = self.metric_names
        header = ["run"] + [METRIC_KEYS[m] for m in names] + ["delay_s"]
        rows = [[r.name] + ([getattr(r, m) for m in names] if r.success else ["failed"] * len(names))
                + ["-" if r.delay is None else r.delay] for r in self.runs]
        lines = warning_lines(self.validity) + [head, text_table(rows, header)]
        for m in ("rms_transmissibility", "wk_rms_acceleration") + names[len(METRICS):len(METRICS) + 1]:
            best, imp, pen = self.best_passive(m), self.improvement(m), self.penalty(m)
            if best is None or not math.isfinite(imp):
                lines.append(f"{METRIC_KEYS[m]}: no comparison with the passive pipes (runs failed)")
                continue
            against = f"{100 * pen:+.1f} % against the oracle" if math.isfinite(pen) else "oracle failed"
            if self.network:
                orc = self.improvement(m, "oracle")
                lines.append(f"{METRIC_KEYS[m]}: switching {-100 * imp:+.1f} % against the best fixed state "
                             f"({best.name}), {against}; the oracle {-100 * orc:+.1f} % against the best fixed "
                             "state (negative: lower)")
                continue
            lines.append(f"{METRIC_KEYS[m]}: switching {-100 * imp:+.1f} % against the best passive pipe ({best.name}), "
                         f"{against} (negative: switching lower)")
        if self.network and self.air_balance:
            worst = max(self.air_balance, key=self.air_balance.get)
            lines.append(f"air mass: largest relative change {self.air_balance[worst]:.2g} (run {worst!r})")
        for n in self.notes:
            lines.append(f"note: {n}")
        return "\n".join(lines)

    def _network_head(self) -> str:
        """The report's lines on a network's valve states, envelope and crossings."""
        if self.breaks:
            env = "; ".join([f"{self.breaks[0][1]} below {self.breaks[0][0]:.6g} Hz"]
                            + [f"{b} above {f:.6g} Hz" for f, _, b in self.breaks])
            env += f"; |X/Y| at the first break {self.transmissibility_at_transition:.6g}"
        else:
            env = f"{self.below} least over the whole band"
        cross = ", ".join(f"{a}/{b} {f:.4g} Hz" for a, b, f in self.crossings) or "none in the band"
        return (f"valve states: {', '.join(self.states)}\nlower envelope: {env}\n"
                f"crossings: {cross}")

    def plot(self, path=None, *, title: str | None = None):
        """The figure of the evaluation (:func:`airspring.plotting.strategy.plot_strategy`): time
        histories of the switching run and the transmissibility of every run.

        Parameters
        ----------
        path : str or Path, optional
            Save the figure there (PNG unless the suffix says otherwise), atomically.
        title : str, optional
            Figure title (default: the excitation kind).

        Returns
        -------
        fig, axes
            The figure and its axes (displacement, deflection, valve, transmissibility).
        """
        from ...plotting.strategy import plot_strategy

        return plot_strategy(self, path, title=title)

