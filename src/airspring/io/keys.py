"""Low-level helpers for the keys of TOML files, shared by configs (:mod:`.config`) and specs
(:mod:`.spec`) without either importing the other."""

from __future__ import annotations

import difflib

from ..errors import ConfigError, InputError

__all__ = ["unknown_key", "build"]


def unknown_key(key: str, valid) -> ConfigError:
    """The error for an unknown key, with a did-you-mean suggestion."""
    near = difflib.get_close_matches(key.rsplit(".", 1)[-1], list(valid), n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    return ConfigError(f"unknown key {key!r}{hint}; valid keys: {', '.join(valid)}")


def build(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` (a component's constructor) with its :class:`InputError` raised as
    the :class:`ConfigError` of a config file (same message)."""
    try:
        return fn(*args, **kwargs)
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(str(exc)) from None
