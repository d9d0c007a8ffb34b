"""Low-level helpers for the keys of TOML files, shared by configs (:mod:`.reader`) and specs
(:mod:`.spec`) without either importing the other; and the config schema of a component, derived
from the keys its dataclass declares (:func:`airspring.physics.registry.key`); and a law's own keys
of a table, read in SI (:func:`law_parameters`, for the reader, the vehicle tables and the design
spec alike)."""

from __future__ import annotations

import difflib
import functools

from ..errors import ConfigError, InputError
from ..units import to_si

__all__ = ["unknown_key", "build", "schema_of", "required_of", "written_default", "law_parameters", "si_value"]


def written_default(param):
    """A declared key's default as written in a config (``"20 degC"``; a number for a
    dimensionless key, the text of a name), or None."""
    if param.default is None or param.unit in ("name", "names", "path", "bool", "dimensionless"):
        return param.default
    from .toml_writer import quantity_text

    return quantity_text(param.default, param.unit)


@functools.lru_cache(maxsize=None)
def schema_of(cls) -> dict:
    """The schema of a component's table: key -> (kind of quantity, default as written), from the
    keys the class declares (:func:`~airspring.physics.registry.declared_keys`)."""
    from ..physics.registry import declared_keys

    return {k: (p.unit, written_default(p)) for k, p in declared_keys(cls).items()}


def required_of(cls) -> dict:
    """The required keys of a component's table (those declared with an example): ``"table.key"``
    -> (what it is, an example as written), for the message when one is missing."""
    from ..physics.registry import declared_keys

    return {f"{cls.SECTION}.{k}": (p.doc, p.example) for k, p in declared_keys(cls).items() if p.example is not None}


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


def si_value(raw, kind: str, name: str):
    """A config value ``raw`` of kind ``kind`` (a unit kind of :func:`airspring.units.to_si`, or
    ``"name"``: a string kept as it is; ``"names"``: a list of strings, or one of names separated by
    commas, as a tuple) in SI,
    its errors a :class:`ConfigError` naming ``name``."""
    if kind == "names":  # a list, or names separated by commas (an explorer control's text)
        raw = [x.strip() for x in raw.split(",") if x.strip()] if isinstance(raw, str) else raw
        if not isinstance(raw, (list, tuple)) or not all(isinstance(x, str) for x in raw):
            raise ConfigError(f"{name} = {raw!r}: must be a list of names (strings)")
        return tuple(raw)
    if kind == "name":
        if not isinstance(raw, str):
            raise ConfigError(f"{name} = {raw!r}: must be a string")
        return raw
    try:
        return to_si(raw, kind, name=name)
    except InputError as exc:
        raise ConfigError(str(exc)) from None


def law_parameters(sec: dict, section: str, law, keys=None) -> dict:
    """The law's own keys of a table (``keys``, default its :attr:`parameters`), in SI (units as
    the law declares them; a ``"bool"`` parameter is a TOML boolean, 1.0 or 0.0)."""
    keys = law.parameters if keys is None else keys
    out = {}
    for k, p in keys.items():
        if k not in sec:
            continue
        if p.unit == "bool":
            if not isinstance(sec[k], bool):
                raise ConfigError(f"{section}.{k} = {sec[k]!r}: must be true or false")
            out[k] = float(sec[k])
            continue
        try:
            out[k] = to_si(sec[k], p.unit, name=f"{section}.{k}")
        except InputError as exc:
            raise ConfigError(str(exc)) from None
    return out
