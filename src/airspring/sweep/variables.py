"""The outputs of one sweep variant: which result variables a spec's analyses give, with their
dimensions (beyond the variant dimensions), units and descriptions."""

from __future__ import annotations

from dataclasses import dataclass

from .spec import FrequencyOptions, SweepSpec

__all__ = ["Variable", "LINEAR_VARS", "FREQUENCY_VARS", "variables", "shape"]


@dataclass(frozen=True)
class Variable:
    """A result variable: its name, dimensions beyond the variant dimensions, units and description."""

    name: str
    dims: tuple[str, ...]  # beyond the variant dimensions
    units: str
    long_name: str


#: The results of the linear model: (name, units, description).
LINEAR_VARS = (
    ("f_n", "Hz", "natural frequency of the linear model (its body mode on the mass rig, picked by participation; "
                  "NaN if overdamped)"),
    ("damping_ratio", "1", "damping ratio of the linear model (its body mode on the mass rig; NaN if overdamped)"),
    ("helmholtz_frequency", "Hz", "natural frequency of the linear model's air column (Helmholtz mode; NaN: none, "
                                  "or overdamped)"),
    ("f_transition", "Hz", "transition frequency of the linear model, eq. (39)"),
    ("transmissibility_at_transition", "1", "|X/Y| at the transition frequency, eq. (40)"),
    ("K", "N/m", "static stiffness K = K_AS + K_VSR, eq. (29)"),
    ("K_S", "N/m", "closed-spring stiffness K_S = K_AS + K_VS, eq. (28)"),
    ("theta", "1", "theta = sqrt(K_S/K), eq. (31)"),
    ("epsilon", "1", "epsilon, eq. (32)"),
)


#: The frequency analyses' results: key -> (units of the magnitude, what it is, what the phase is,
#: the name of the peak, its units, what it is the peak of). The peak of the transmissibility is of
#: its magnitude, that of the stiffness of its phase (the loss angle).
FREQUENCY_VARS = {
    "transmissibility": ("1", "transmissibility |X/Y|", "phase of X/Y", "peak", "1", "|X/Y|"),
    "stiffness": ("N/m", "dynamic stiffness |k|", "phase of k, the loss angle", "phase_peak", "degree", "phase of k"),
}


def _describe(opt: FrequencyOptions) -> str:
    return opt.model if opt.model == "linear" else f"nonlinear, amplitude {opt.amplitude * 1e3:g} mm"


def _frequency_variables(key: str, opt: FrequencyOptions) -> list[Variable]:
    """The four variables of a frequency analysis ``key`` (:data:`FREQUENCY_VARS`)."""
    units, what, phase, peak, peak_units, peak_of = FREQUENCY_VARS[key]
    d = _describe(opt)
    fd = ("pipe", f"{key}_frequency")
    return [Variable(f"{key}_magnitude", fd, units, f"{what} ({d})"),
            Variable(f"{key}_phase_deg", fd, "degree", f"{phase} ({d})"),
            Variable(f"{key}_{peak}", ("pipe",), peak_units, f"largest {peak_of} on the frequency grid ({d})"),
            Variable(f"{key}_{peak}_frequency", ("pipe",), "Hz", f"frequency of the largest {peak_of} on the grid ({d})")]


def variables(spec: SweepSpec) -> list[Variable]:
    """The result variables of the analyses ``spec`` selects, in a fixed order."""
    out = []
    if spec.linear:
        out += [Variable(n, ("pipe",), u, ln) for n, u, ln in LINEAR_VARS]
    for key in FREQUENCY_VARS:
        opt = getattr(spec, key)
        if opt is not None:
            out += _frequency_variables(key, opt)
    if spec.step is not None:
        d = f"{spec.step.model}, step {spec.step.size * 1e3:g} mm"
        out += [Variable("step_f_n", ("pipe",), "Hz", f"natural frequency by logarithmic decrement ({d})"),
                Variable("step_damping_ratio", ("pipe",), "1", f"damping ratio by logarithmic decrement ({d})"),
                Variable("step_x_final", ("pipe",), "m", f"static mass position after the step ({d})")]
    return out


def shape(spec: SweepSpec, var: Variable) -> tuple[int, ...]:
    """Shape of one variant's values of ``var`` (its ``dims``, sized by ``spec``)."""
    sizes = {"pipe": len(spec.pipes)}
    if spec.transmissibility is not None:
        sizes["transmissibility_frequency"] = spec.transmissibility.points
    if spec.stiffness is not None:
        sizes["stiffness_frequency"] = spec.stiffness.points
    return tuple(sizes[d] for d in var.dims)

