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
