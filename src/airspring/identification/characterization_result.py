"""Deprecated: :mod:`airspring.characterization.result`."""

from ..characterization import result as _new
from ..characterization.result import *  # noqa: F401,F403

__all__ = list(_new.__all__)
