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


def response_frequency(suspension) -> tuple[float | None, str]:
    """The frequency a time-domain run of ``suspension`` responds at [Hz] by its linear model, and
    what it is: the body mode's f_n (the linear quarter car's with ``[wheel]``, else the mass
    rig's; ``|s| / (2 pi)`` of its pole, picked by participation), or for an overdamped body mode
    ``1 / (2 pi tau)`` with tau the time constant of its slowest real pole (what the run settles
    with). ``(None, "")`` without a sprung mass or where the linear model cannot be built. What the
    thermal check of a step (when it does not oscillate), road or load step uses
    (:func:`airspring.diagnostics.validity.response_thermal_notes`)."""
    import math

    from ..model.linearize import mode_frequency, mode_real_poles, time_constants

    if suspension.mass is None:
        return None, ""
    try:
        if suspension.is_quarter_car:
            from ..model.linear_quarter_car import QuarterCarLinear

            system, what = QuarterCarLinear.from_suspension(suspension).system, "the linear quarter car's body mode"
        else:
            from ..model.linear import LinearModel

            lm = LinearModel.from_suspension(suspension)
            system, what = lm.system("mass"), "the linear mass-rig body mode"
    except InputError:
        return None, ""
    body = system.mode("body") if suspension.is_quarter_car else lm.body_pole
    f = mode_frequency(body)
    if f is not None:
        return f, f"{what}'s f_n"
    real = mode_real_poles(system.A, system.state_names, "body", body, system.basis, system.scales)
    if not real.size:
        return None, ""
    tau = float(time_constants(real)[0])
    return 1.0 / (2 * math.pi * tau), f"1/(2 pi tau) of {what}, overdamped with time constant tau = {tau:.3g} s"
