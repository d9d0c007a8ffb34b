"""Carding diagram: the steady-state force-height loop of the stiffness rig (paper Figs. 4, 9).

For each pipe and frequency, one period of the periodic steady state under
``z = z0 + a sin(2 pi f t)``. Reported per loop: the energy dissipated per cycle
``E = -closed integral of F dz`` [J] (the work the actuator does on the air; the loop's area), the
first-harmonic stiffness ``|k| = |F1/Z1|`` [N/m] and the loss angle ``phi = arg(-F1/Z1)`` [deg].
For a linear spring ``E = pi a^2 |k| sin(phi)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import plotting
from ..errors import InputError
from ..model.linear import LinearModel
from ..io.results import finite_list, result_dict, stack_tables, write_table
from ..io.tables import text_table
from ..solvers.steady import SteadyStateOptions, check_on_failure, settle_failures, steady_states
from ..model.suspension import Suspension
from ..diagnostics.validity import notes_to_dicts
from ..parallel import progress_bar
from .common import check_frequencies

__all__ = ["CardingResult", "carding", "loop_energy"]


def loop_energy(height: np.ndarray, force: np.ndarray) -> float:
    """Energy dissipated per cycle ``-closed integral of F dz`` [J] of one closed period of samples
    (endpoint excluded; the trapezoidal rule over the closed loop)."""
    z = np.append(height, height[0])
    F = np.append(force, force[0])
    return float(-np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(z)))


@dataclass
class CardingResult:
    """Force-height loops per pipe and frequency.

    Attributes
    ----------
    pipes : list of str
    frequency : ndarray, shape (n_f,)
        [Hz].
    amplitude : float
        [m].
    height, force : ndarray, shape (n_pipes, n_f, n_samples)
        Spring height [m] and force [N] over one period.
    energy : ndarray, shape (n_pipes, n_f)
        Energy dissipated per cycle [J].
    stiffness : ndarray, shape (n_pipes, n_f)
        First-harmonic |k| [N/m].
    loss_angle : ndarray, shape (n_pipes, n_f)
        [deg].
    linear_stiffness : ndarray, complex, shape (n_pipes, n_f)
        The linear model's k at the same frequencies.
    notes : list of str
        The messages of ``validity``.
    validity : list of ValidityNote
        Where the loops were computed outside the model's validity, one note per pipe and kind.
    failures : list of PointFailure
        The (pipe, frequency) loops without a verified steady state: their values are NaN.
    """

    pipes: list
    frequency: np.ndarray
    amplitude: float
    height: np.ndarray
    force: np.ndarray
    energy: np.ndarray
    stiffness: np.ndarray
    loss_angle: np.ndarray
    linear_stiffness: np.ndarray
    notes: list = field(default_factory=list)
    validity: list = field(default_factory=list)
    failures: list = field(default_factory=list)

    def failure(self, pipe: str, frequency: float) -> str | None:
        """Why the loop of ``pipe`` at ``frequency`` [Hz] failed; None if it did not."""
        return next((x.reason for x in self.failures if x.pipe == pipe and x.frequency == float(frequency)), None)

    def columns(self) -> dict:
        """``pipe,height_m,force_n`` (with ``frequency_hz`` when several frequencies)."""
        tables = []
        for i, p in enumerate(self.pipes):
            for j, f in enumerate(self.frequency):
                t = {"pipe": p}
                if self.frequency.size > 1:
                    t["frequency_hz"] = float(f)
                t.update({"height_m": self.height[i, j], "force_n": self.force[i, j]})
                if self.failures:
                    why = self.failure(p, f)
                    t["status"] = "ok" if why is None else f"failed: {why}"
                tables.append(t)
        return stack_tables(tables)

    def to_csv(self, path) -> None:
        write_table(path, self.columns())

    def to_dict(self) -> dict:
        """The one JSON shape (:func:`~airspring.io.results.result_dict`): ``frequency_hz`` and
        ``amplitude_m`` at the top; per pipe ``energy_per_cycle_j``, ``stiffness_n_per_m``,
        ``loss_angle_deg`` (lists over ``frequency_hz``, null where the loop failed) and
        ``failed`` (frequency -> why) where any did; ``validity``, ``failures``."""
        pipes = {}
        for i, p in enumerate(self.pipes):
            d = {"energy_per_cycle_j": finite_list(self.energy[i]), "stiffness_n_per_m": finite_list(self.stiffness[i]),
                 "loss_angle_deg": finite_list(self.loss_angle[i])}
            failed = {f"{float(f):g}": self.failure(p, f) for f in self.frequency if self.failure(p, f) is not None}
            if failed:  # no steady state there: the values are null
                d["failed"] = failed
            pipes[p] = d
        return result_dict("carding", pipes, frequency_hz=self.frequency.tolist(), amplitude_m=float(self.amplitude),
                           notes=list(self.notes), validity=notes_to_dicts(self.validity),
                           failures=[x.to_dict() for x in self.failures])

    def table(self) -> str:
        """The text table: one row per pipe and frequency, energy per cycle, stiffness and loss
        angle (``failed`` where the loop failed)."""
        several = self.frequency.size > 1
        rows = []
        for i, p in enumerate(self.pipes):
            for j, f in enumerate(self.frequency):
                values = [self.energy[i, j], self.stiffness[i, j], self.loss_angle[i, j]]
                rows.append([p] + ([float(f)] if several else [])
                            + ["failed" if not np.isfinite(v) else float(v) for v in values])
        head = ["pipe"] + (["frequency [Hz]"] if several else []) + ["energy/cycle [J]", "stiffness [N/m]",
                                                                     "loss angle [deg]"]
        return text_table(rows, head)

    def plot(self, path=None, *, title: str | None = None):
        """Grid of loops: one row per pipe, one column per frequency (paper Fig. 4)."""
        return plotting.plot_carding(self, path=path, title=title)


def carding(suspension: Suspension, frequencies, *, amplitude: float = 5e-3,
            options: SteadyStateOptions = SteadyStateOptions(), show_progress: bool | None = None,
            on_failure: str = "record") -> CardingResult:
    """Carding diagrams of the stiffness rig (nonlinear model, periodic steady state).

    Parameters
    ----------
    suspension : Suspension
        One or several pipes; any sprung mass is unused.
    frequencies : float or array_like
        [Hz].
    amplitude : float
        Height amplitude a [m] (the paper: 5 mm).
    on_failure : {"record", "raise"}
        A loop without a verified steady state: kept NaN and listed in ``failures`` (default; a
        :class:`~airspring.errors.FailureWarning`, and :class:`~airspring.errors.SimulationError`
        if every loop fails), or raised at once.

    Returns
    -------
    CardingResult
    """
    f = check_frequencies(frequencies)
    check_on_failure(on_failure)
    if not amplitude > 0:
        raise InputError(f"amplitude = {amplitude!r} m: must be > 0")
    variants = [v.without_mass() for v in suspension.variants()]
    lms = [LinearModel.from_suspension(v) for v in variants]
    with progress_bar(len(variants) * f.size, "carding", show_progress) as bar:
        batch = steady_states(variants, f, amplitude, rig="stiffness", options=options,
                              bar=bar, on_failure=on_failure)
    settle_failures(batch.failures, len(variants) * f.size, "carding")
    H, F = batch.height, batch.force
    with np.errstate(invalid="ignore"):  # a failed loop: NaN
        E = np.array([[loop_energy(H[i, j], F[i, j]) for j in range(f.size)] for i in range(len(variants))])
    with np.errstate(invalid="ignore"):
        k = -batch.harmonics["force"] / batch.harmonics["z"]
    K, phi = np.abs(k), np.degrees(np.angle(k))
    KL = np.array([lm.stiffness(f) for lm in lms])
    return CardingResult(pipes=[v.name for v in variants], frequency=f, amplitude=amplitude, height=H,
                         force=F, energy=E, stiffness=K, loss_angle=phi, linear_stiffness=KL, notes=batch.notes,
                         validity=batch.validity, failures=batch.failures)
