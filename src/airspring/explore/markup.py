"""The explorer's one way of putting text into HTML (a Div's or Paragraph's text, a table's cell).

Everything a design carries (pipe names, titles, values, notes, error messages) can come from a
link, so it is text, never markup: :func:`esc` escapes it. The page's own formatting (a bold
label, a coloured span, a line break) is built by :func:`tag` and :func:`join` from escaped parts
and marked :class:`Html`, the only strings :func:`esc` lets through unchanged. A string that is
not :class:`Html` is always escaped, so a note that happens to start with ``<b`` stays text.
"""

from __future__ import annotations

import html
import re

__all__ = ["Html", "esc", "tag", "join"]

_CLASS = re.compile(r"[A-Za-z0-9_-]+")


class Html(str):
    """HTML built by the page itself (its tags around escaped text), safe to insert as is."""

    __slots__ = ()


def esc(text) -> Html:
    """``text`` as HTML text: ``&``, ``<``, ``>``, ``"`` and ``'`` escaped (``None`` gives "");
    an :class:`Html` is returned unchanged."""
    if isinstance(text, Html):
        return text
    return Html(html.escape("" if text is None else str(text), quote=True))


def tag(name: str, text, cls: str | None = None) -> Html:
    """``<name class='cls'>text</name>`` with ``text`` escaped (``name`` and ``cls`` are the page's
    own: letters, digits, ``-`` and ``_`` only).

    Raises
    ------
    ValueError
        ``name`` or ``cls`` with any other character.
    """
    for what, value in (("tag name", name), ("class", cls)):
        if value is not None and not _CLASS.fullmatch(value):
            raise ValueError(f"{what} {value!r}: only letters, digits, '-' and '_' are allowed")
    attr = f" class='{cls}'" if cls else ""
    return Html(f"<{name}{attr}>{esc(text)}</{name}>")


def join(parts, sep: str = "<br>") -> Html:
    """The non-empty ``parts``, each escaped (unless :class:`Html`), joined by ``sep`` (markup)."""
    return Html(sep.join(esc(p) for p in parts if p))
