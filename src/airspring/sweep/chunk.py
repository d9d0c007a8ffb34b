"""Evaluating variants of a sweep: one chunk of variants, as a Dask worker (or the serial loop)
runs it. A variant that fails (:class:`InputError`, :class:`SimulationError`) is recorded with
status 1, its message and NaNs; validity warnings become notes in its message."""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..errors import InputError, SimulationError, ValidityWarning
from ..model.suspension import Suspension
from .spec import SweepSpec
from .variables import FREQUENCY_VARS, LINEAR_VARS, shape, variables

__all__ = ["run_chunk"]


def _nan(x) -> float:
    return math.nan if x is None else float(x)


def _analyse(spec: SweepSpec, s: Suspension) -> dict[str, np.ndarray]:
    """Every selected analysis of one variant (all its pipes): name -> array."""
    from .. import analysis
    from ..model.linear import LinearModel

    out: dict[str, np.ndarray] = {}
    if spec.linear:
        rows = [LinearModel.from_suspension(v).quantities() for v in s.variants()]
        for name, _, _ in LINEAR_VARS:
            out[name] = np.array([_nan(r.get(name)) for r in rows])  # helmholtz_frequency: general laws only
    for key, fn in (("transmissibility", analysis.transmissibility), ("stiffness", analysis.dynamic_stiffness)):
        opt = getattr(spec, key)
        if opt is None:
            continue
        f = opt.frequencies
        res = fn(s, f, amplitude=opt.amplitude, model=opt.model, show_progress=False)
        mag, ph = res.magnitude, res.phase_deg
        out[f"{key}_magnitude"] = mag
        out[f"{key}_phase_deg"] = ph
        peak = FREQUENCY_VARS[key][3]  # the stiffness's peak is of its phase, the loss angle
        peak_of = ph if peak == "phase_peak" else mag
        j = np.argmax(peak_of, axis=1)
        out[f"{key}_{peak}"] = peak_of[np.arange(peak_of.shape[0]), j]
        out[f"{key}_{peak}_frequency"] = f[j]
    if spec.step is not None:
        res = analysis.step_response(s, spec.step.size, spec.step.duration, model=spec.step.model)
        out["step_f_n"] = np.asarray(res.f_n, float)
        out["step_damping_ratio"] = np.asarray(res.damping_ratio, float)
        out["step_x_final"] = np.asarray(res.x_final, float)
    return out


def _variant(spec: SweepSpec, values) -> tuple[dict[str, np.ndarray] | None, str]:
    """One variant: (outputs or None if it failed, message)."""
    notes: list[str] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ValidityWarning)
            s = spec.base
            for axis, v in zip(spec.axes, values):
                s = s.with_parameter(axis.name, float(v))
            out = _analyse(spec, s)
    except (InputError, SimulationError) as exc:
        return None, f"{type(exc).__name__}: {exc}"
    for w in caught:
        if issubclass(w.category, ValidityWarning):
            if str(w.message) not in notes:
                notes.append(str(w.message))
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return out, "; ".join(f"note: {n}" for n in notes)


def run_chunk(spec: SweepSpec, indices: np.ndarray, values: np.ndarray) -> dict[str, np.ndarray]:
    """Evaluate the variants ``indices`` (parameter rows ``values``); runs on a Dask worker.

    Returns arrays keyed ``index``, ``status`` (0 ok, 1 failed), ``message`` and one per output
    variable, each with a leading axis of len(indices).
    """
    outputs = variables(spec)
    m = len(indices)
    res = {v.name: np.full((m,) + shape(spec, v), np.nan) for v in outputs}
    status = np.zeros(m, np.int8)
    messages = []
    for i, row in enumerate(values):
        out, msg = _variant(spec, row)
        messages.append(msg)
        if out is None:
            status[i] = 1
            continue
        for v in outputs:
            res[v.name][i] = out[v.name]
    res["index"] = np.asarray(indices, np.int64)
    res["status"] = status
    res["message"] = np.array(messages, dtype=str)
    return res

