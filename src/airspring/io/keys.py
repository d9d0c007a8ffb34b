"""Low-level helpers for the keys of TOML files, shared by configs (:mod:`.config`) and specs
(:mod:`.spec`) without either importing the other."""

from __future__ import annotations

import difflib

from ..errors import ConfigError

__all__ = ["unknown_key"]


def unknown_key(key: str, valid) -> ConfigError:
    """The error for an unknown key, with a did-you-mean suggestion."""
    near = difflib.get_close_matches(key.rsplit(".", 1)[-1], list(valid), n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    return ConfigError(f"unknown key {key!r}{hint}; valid keys: {', '.join(valid)}")
