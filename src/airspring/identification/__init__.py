"""Deprecated alias of the two rooms that now hold its two jobs (importing it warns; it will be
removed): identification from modes is :mod:`airspring.fit.identification` (its old module
:mod:`.identify` re-exports it, with ``ModalTarget`` a maker of
:class:`~airspring.fit.records.ModalRecord`), characterization is :mod:`airspring.characterization`
(its old modules :mod:`.characterization` and :mod:`.characterization_result` re-export it)."""

import warnings

warnings.warn("airspring.identification is deprecated: identification from modes is airspring.fit.identify "
              "(ModalTarget is airspring.fit.ModalRecord), characterization is airspring.characterization",
              DeprecationWarning, stacklevel=2)
