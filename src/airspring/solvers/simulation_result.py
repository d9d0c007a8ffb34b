"""The result of a time-marching run (:class:`SimulationResult`): the time history of the
nonlinear model's states and signals, its validity notes, and the result protocol's methods
(:mod:`airspring.io.results`). Re-exported by :mod:`.simulate`, which makes it. Also the output
times a segment of a run records (:func:`segment_outputs`), shared by every marching engine."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SimulationResult", "segment_outputs", "too_close", "segment_span", "span_outputs"]


@dataclass
class SimulationResult:
    """A time history of the nonlinear model.

    Attributes
    ----------
    t : ndarray
        Time [s].
    x, v : ndarray or None
        Absolute displacement [m] and velocity [m/s] of the mass (mass rig only).
    y : ndarray or None
        Base displacement [m] (mass rig).
    z : ndarray
        Spring height [m].
    ps, pr : ndarray
        Absolute pressures in spring and reservoir [Pa] (pr NaN for a closed spring).
    force : ndarray
        The spring unit's force on its ends [N]: the air spring's ``(P_s - p_atm) A_s``, less a
        damper's, plus the stops' (each in ``signals``).
    mass_flow : ndarray
        Mass flow spring -> reservoir [kg/s].
    reynolds, mach : ndarray or None
        Pipe Reynolds and Mach numbers; None when the pipe's diameter is unknown.
    air_mass : ndarray
        Total air mass [kg], conserved.
    states : ndarray
        Raw states (n_states, n_times), in the order of ``state_names``.
    success : bool
    message : str
    nfev : int
        Right-hand-side evaluations.
    rig, name : str
    notes : list of str
        Validity notes (laminar flow, stroke), also issued as :class:`ValidityWarning`: the
        messages of ``validity``.
    validity : list of ValidityNote
        Where the run left the model's validity, one note a kind
        (:mod:`airspring.diagnostics.validity`).
    regime : Regime or None
        The run's flow regime: peak Reynolds and Mach numbers, time fraction choked, the pipe's
        Helmholtz frequency (:func:`airspring.diagnostics.validity.regime`).
    state_names : list of str
    ts, tr : ndarray or None
        Air temperatures in spring and reservoir [K] (a chamber law with a temperature,
        ``heat_transfer``; tr NaN for a closed spring); None for the others.
    signals : dict of ndarray
        ``air_force``, ``damper_force``, ``stop_force`` [N], a force law's ``friction_force``,
        ``rubber_force`` [N] (resisting the motion, > 0 in rebound), and on the quarter car ``a`` (body
        acceleration [m/s^2]), ``x_w``, ``v_w`` (wheel), ``travel`` (z - z0 [m]), ``tyre_force``
        (dynamic tyre load F_t - F_t0 [N]), ``contact`` (bool), and with an emergency spring
        ``emergency_deflection`` (its deflection delta_e [m], :mod:`airspring.physics.emergency`).
    """

    t: np.ndarray
    x: np.ndarray | None
    v: np.ndarray | None
    y: np.ndarray | None
    z: np.ndarray
    ps: np.ndarray
    pr: np.ndarray
    force: np.ndarray
    mass_flow: np.ndarray
    reynolds: np.ndarray | None
    mach: np.ndarray | None
    air_mass: np.ndarray
    states: np.ndarray
    success: bool
    message: str
    nfev: int
    rig: str
    name: str
    atmospheric_pressure: float = 101325.0
    notes: list[str] = field(default_factory=list)
    state_names: list[str] = field(default_factory=list)
    validity: list = field(default_factory=list)
    ts: np.ndarray | None = None
    tr: np.ndarray | None = None
    regime: object = None
    signals: dict = field(default_factory=dict)

    def to_csv(self, path) -> None:
        """Write ``time_s, [x_m, y_m,] z_m, ps_pa, pr_pa, force_n, mass_flow_kg_per_s[, ts_k, tr_k]``
        atomically."""
        from ..io.results import write_table

        cols = {"time_s": self.t}
        if self.x is not None:
            cols["x_m"] = self.x
            cols["y_m"] = self.y
        cols.update({"z_m": self.z, "ps_pa": self.ps, "pr_pa": self.pr, "force_n": self.force,
                     "mass_flow_kg_per_s": self.mass_flow})
        if self.ts is not None:
            cols.update({"ts_k": self.ts, "tr_k": self.tr})
        write_table(path, cols)

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): the run under its name in
        ``pipes`` (``time_s``, ``z_m``, ``ps_pa``, ``pr_pa``, ``force_n``, ``mass_flow_kg_per_s``,
        ``air_mass_kg`` and on the mass rig ``x_m``, ``y_m``); ``rig``, ``success``, ``message``,
        ``nfev``, ``notes``, ``validity``."""
        from ..io.results import finite_list, result_dict
        from ..diagnostics.validity import notes_to_dicts

        d = {"time_s": finite_list(self.t)}
        if self.x is not None:
            d.update(x_m=finite_list(self.x), y_m=finite_list(self.y))
        d.update(z_m=finite_list(self.z), ps_pa=finite_list(self.ps), pr_pa=finite_list(self.pr),
                 force_n=finite_list(self.force), mass_flow_kg_per_s=finite_list(self.mass_flow),
                 air_mass_kg=finite_list(self.air_mass))
        return result_dict("simulation", {self.name or "run": d}, rig=self.rig, success=bool(self.success),
                           message=self.message, nfev=int(self.nfev), notes=list(self.notes),
                           validity=notes_to_dicts(self.validity))

    def table(self) -> str:
        """A summary: how the run ended, its span and the final state."""
        from ..io.tables import text_table

        rows = [["time [s]", float(self.t[0]), float(self.t[-1])], ["z [m]", float(self.z[0]), float(self.z[-1])],
                ["ps [Pa]", float(self.ps[0]), float(self.ps[-1])]]
        if self.x is not None:
            rows.insert(1, ["x [m]", float(self.x[0]), float(self.x[-1])])
        status = "ok" if self.success else f"failed: {self.message}"
        return f"{self.name or 'run'} ({self.rig} rig): {status}, {self.nfev} evaluations\n" + text_table(
            rows, ["quantity", "start", "end"])

    def plot(self, path=None, *, title: str | None = None):
        """Plot displacement (or height) and gauge pressures against time; returns (fig, axes) and
        saves to ``path`` if given."""
        from ..plotting import plot_simulation

        return plot_simulation(self, path=path, title=title)


def segment_outputs(t_eval, a: float, b: float, t_end: float) -> np.ndarray:
    """The output times of ``t_eval`` inside the segment ``[a, b)`` between breakpoints (``[a, b]``
    for the last segment, ``b == t_end``): each output time belongs to exactly one segment."""
    return t_eval[(t_eval >= a) & ((t_eval <= b) if b == t_end else (t_eval < b))]


def too_close(t0, t1):
    """True when CVODE cannot step from t0 to t1 > t0 [s] after a (re)start: their distance below
    its rounding, ``2 u max(|t0|, |t1|)`` with u the unit roundoff (CV_TOO_CLOSE). A stop that close
    to the restart (a stepped sine's dwell end ``9 * (17 / 15)`` s against the output time 10.2 s)
    is the restart's instant: the state there is the state at t0. Elementwise on arrays."""
    return np.asarray(t1) - t0 < 2.0 * np.finfo(float).eps * np.maximum(np.abs(t0), np.abs(t1))


def segment_span(keep, a: float, b: float) -> np.ndarray:
    """The times CVODE is asked for over the segment ``[a, b]`` restarted at a: a, the output times
    ``keep`` (:func:`segment_outputs`) and b, without those within rounding after a
    (:func:`too_close`: their state is a's); ``[a]`` alone when b itself is that close (nothing to
    integrate)."""
    span = np.unique(np.concatenate([[a], keep, [b]]))
    return span[(span == a) | ~too_close(a, span)]


def span_outputs(keep, a: float, T, Y):
    """``(t, Y_out)``: the states at the output times ``keep`` from the solved times ``T`` (with a,
    states ``Y`` by row): an output within rounding after a (:func:`segment_span`) takes a's state;
    an output not reached is left out."""
    keep = np.asarray(keep, float)
    T = np.asarray(T, float)
    target = np.where((keep > a) & too_close(a, keep), a, keep)
    present = np.isin(target, T)
    idx = np.searchsorted(T, target[present])
    return keep[present], np.asarray(Y)[idx]
