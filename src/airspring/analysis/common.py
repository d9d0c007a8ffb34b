"""Helpers shared by the analyses: model and frequency checks."""

from __future__ import annotations

import numpy as np

from ..errors import InputError

MODELS = ("linear", "nonlinear")


def check_model(model: str) -> str:
    if model not in MODELS:
        raise InputError(f"model = {model!r}: must be 'linear' or 'nonlinear'")
    return model


def check_frequencies(frequencies) -> np.ndarray:
    f = np.atleast_1d(np.asarray(frequencies, float))
    if f.ndim != 1 or f.size == 0:
        raise InputError("frequencies: need at least one frequency")
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        bad = f[~(np.isfinite(f) & (f > 0))][0]
        raise InputError(f"frequency = {float(bad):g} Hz: must be > 0")
    return f


def response_frequency(suspension) -> float | None:
    """The frequency a time-domain run of ``suspension`` responds at [Hz]: the linear quarter
    car's body mode (``[wheel]``), else the linear mass rig's f_n; None without a sprung mass,
    for an overdamped mode, or where the linear model cannot be built. What the thermal check
    of a step, road or load step uses (:func:`airspring.diagnostics.validity.response_thermal_notes`)."""
    if suspension.mass is None:
        return None
    try:
        if suspension.is_quarter_car:
            from ..model.linear_quarter_car import QuarterCarLinear

            return QuarterCarLinear.from_suspension(suspension).body_frequency
        from ..model.linear import LinearModel

        return LinearModel.from_suspension(suspension).natural_frequency
    except InputError:
        return None
