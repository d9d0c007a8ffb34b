"""The outputs of one sweep variant: which result variables a spec's analyses give, with their
dimensions (beyond the variant dimensions), units and descriptions."""

from __future__ import annotations

from dataclasses import dataclass

from .spec import FrequencyOptions, SweepSpec

__all__ = ["Variable", "LINEAR_VARS", "variables", "shape"]


@dataclass(frozen=True)
class Variable:
    """A result variable: its name, dimensions beyond the variant dimensions, units and description."""

    name: str
    dims: tuple[str, ...]  # beyond the variant dimensions
    units: str
    long_name: str


#: The results of the linear model: (name, units, description).
LINEAR_VARS = (
    ("f_n", "Hz", "natural frequency of the linear model (complex pole pair)"),
    ("damping_ratio", "1", "damping ratio of the linear model (complex pole pair)"),
    ("f_transition", "Hz", "transition frequency of the linear model, eq. (39)"),
    ("transmissibility_at_transition", "1", "|X/Y| at the transition frequency, eq. (40)"),
    ("K", "N/m", "static stiffness K = K_AS + K_VSR, eq. (29)"),
    ("K_S", "N/m", "closed-spring stiffness K_S = K_AS + K_VS, eq. (28)"),
    ("theta", "1", "theta = sqrt(K_S/K), eq. (31)"),
    ("epsilon", "1", "epsilon, eq. (32)"),
)


def _describe(opt: FrequencyOptions) -> str:
    return opt.model if opt.model == "linear" else f"nonlinear, amplitude {opt.amplitude * 1e3:g} mm"


def variables(spec: SweepSpec) -> list[Variable]:
    """The result variables of the analyses ``spec`` selects, in a fixed order."""
    out = []
    if spec.linear:
        out += [Variable(n, ("pipe",), u, ln) for n, u, ln in LINEAR_VARS]
    if spec.transmissibility is not None:
        d = _describe(spec.transmissibility)
        fd = ("pipe", "transmissibility_frequency")
        out += [Variable("transmissibility_magnitude", fd, "1", f"transmissibility |X/Y| ({d})"),
                Variable("transmissibility_phase_deg", fd, "degree", f"phase of X/Y ({d})"),
                Variable("transmissibility_peak", ("pipe",), "1", f"largest |X/Y| on the frequency grid ({d})"),
                Variable("transmissibility_peak_frequency", ("pipe",), "Hz",
                         f"frequency of the largest |X/Y| on the grid ({d})")]
    if spec.stiffness is not None:
        d = _describe(spec.stiffness)
        fd = ("pipe", "stiffness_frequency")
        out += [Variable("stiffness_magnitude", fd, "N/m", f"dynamic stiffness |k| ({d})"),
                Variable("stiffness_phase_deg", fd, "degree", f"phase of k, the loss angle ({d})"),
                Variable("stiffness_phase_peak", ("pipe",), "degree", f"largest phase of k on the frequency grid ({d})"),
                Variable("stiffness_phase_peak_frequency", ("pipe",), "Hz",
                         f"frequency of the largest phase of k on the grid ({d})")]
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

