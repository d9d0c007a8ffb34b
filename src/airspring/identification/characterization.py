"""Deprecated: :mod:`airspring.characterization` (:mod:`airspring.characterization.curves`)."""

from ..characterization import curves as _new
from ..characterization.curves import *  # noqa: F401,F403

__all__ = list(_new.__all__)
