"""Validity warnings on the command line: shown once, where the user reads the result.

A command's :class:`~airspring.errors.ValidityWarning`\\ s are held back while it runs. When its
printed output (a text table or report, JSON) carries the result's validity notes, they are not
repeated on stderr; when it prints nothing (a file to standard output, ``--csv -``), they are shown on stderr
then, one line a kind. Other warnings pass through unchanged.
"""

from __future__ import annotations

import warnings

from ..errors import ValidityWarning

__all__ = ["HeldValidity", "with_warnings"]


class HeldValidity:
    """Context manager holding back validity warnings; set ``shown = True`` once the command
    has printed the notes with its result."""

    def __init__(self) -> None:
        self.shown = False

    def __enter__(self) -> "HeldValidity":
        self._cm = warnings.catch_warnings(record=True)
        self._caught = self._cm.__enter__()
        warnings.simplefilter("always", ValidityWarning)
        return self

    def __exit__(self, *exc) -> bool:
        self._cm.__exit__(*exc)
        seen = set()
        for w in self._caught:
            if issubclass(w.category, ValidityWarning):
                if self.shown or str(w.message) in seen:
                    continue
                seen.add(str(w.message))
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        return False


def with_warnings(text: str, validity) -> str:
    """``text`` under the ``WARNING: computed outside the model's validity`` lines of
    ``validity`` (a list of :class:`~airspring.diagnostics.validity.ValidityNote`), one a kind."""
    from ..diagnostics.validity import warning_lines

    return "\n".join(warning_lines(validity) + [text])
