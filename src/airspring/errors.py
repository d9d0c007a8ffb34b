"""Exceptions and warnings raised by airspring.

Every error a user can cause names the offending thing, its value and what is allowed, e.g.
``pipe.diameter = -0.003 m: must be > 0``.
"""

from __future__ import annotations

__all__ = [
    "AirspringError",
    "InputError",
    "ConfigError",
    "SimulationError",
    "OutputError",
    "ValidityWarning",
    "FailureWarning",
]


class AirspringError(Exception):
    """Base class of every error raised by airspring."""


class InputError(AirspringError, ValueError):
    """A parameter, argument or file content is not acceptable (bad units, non-physical value)."""


class ConfigError(InputError):
    """A configuration file or preset is wrong: unknown key, wrong units, inconsistent values."""


class SimulationError(AirspringError, RuntimeError):
    """A simulation failed or left the model's domain (non-physical volume, solver failure,
    steady state not reached)."""


class ValidityWarning(UserWarning):
    """A run left the range where the model's assumptions hold (laminar pipe flow, stroke)."""


class OutputError(InputError):
    """A result cannot be written where asked (a folder, a read-only or missing place, a device
    that cannot take it); the message names the path the user gave."""


class FailureWarning(UserWarning):
    """Some points of a multi-point analysis failed (no verified steady state): the result holds
    the others, the failed ones NaN and listed in its ``failures``."""
