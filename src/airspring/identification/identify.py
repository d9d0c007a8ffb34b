"""Deprecated: :mod:`airspring.fit.identification` (a target is a :class:`~airspring.fit.records.ModalRecord`)."""

from ..fit.identification import IdentificationResult, Unknown, identify
from ..fit.records import ModalRecord

__all__ = ["ModalTarget", "Unknown", "IdentificationResult", "identify", "set_parameter", "get_parameter"]


def ModalTarget(pipe: str, natural_frequency: float, damping_ratio: float) -> ModalRecord:  # noqa: N802
    """Deprecated: ``ModalRecord(natural_frequency, damping_ratio, pipe=pipe)`` (f_n [Hz], xi [-])."""
    return ModalRecord(natural_frequency, damping_ratio, pipe=pipe)


def get_parameter(suspension, name: str) -> float:
    """Deprecated: :meth:`Suspension.parameter <airspring.model.suspension.Suspension.parameter>`."""
    return suspension.parameter(name)


def set_parameter(suspension, name: str, value: float):
    """Deprecated: :meth:`Suspension.with_parameter <airspring.model.suspension.Suspension.with_parameter>`."""
    return suspension.with_parameter(name, value)
