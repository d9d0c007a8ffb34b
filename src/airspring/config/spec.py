"""Helpers for the TOML specs of sweeps and designs (and config keys): every error is a
:class:`~airspring.errors.ConfigError` naming the key, the value and what is allowed."""

from __future__ import annotations

import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from ..errors import ConfigError, InputError
from ..model.suspension import Suspension
from ..units import to_si
from ..io.files import input_stat, read_text
from .keys import unknown_key

T = TypeVar("T")

__all__ = ["unknown_key", "check_keys", "quantity", "count", "choice", "resolve_base", "read_spec", "load_spec_file"]


def check_keys(table: dict, where: str, valid) -> None:
    """Raise :func:`unknown_key` for the first key of ``table`` not in ``valid``."""
    for k in table:
        if k not in valid:
            raise unknown_key(f"{where}.{k}" if where else k, valid)


def quantity(value, kind: str, key: str) -> float:
    """A quantity with units, in SI (:func:`airspring.units.to_si`), as a ConfigError on failure."""
    try:
        return to_si(value, kind, name=key)
    except InputError as exc:
        raise ConfigError(str(exc)) from None


def count(value, key: str, minimum: int = 1) -> int:
    """A whole number >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{key} = {value!r}: must be a whole number >= {minimum}")
    return value


def choice(value, key: str, choices) -> str:
    """One of ``choices``."""
    if value not in choices:
        raise ConfigError(f"{key} = {value!r}: must be one of {', '.join(repr(c) for c in choices)}")
    return value


def resolve_base(base, base_dir: Path | None) -> tuple[Suspension, str]:
    """The suspension of a spec's ``base`` (a preset name or a config path, relative to
    ``base_dir``) and its TOML text."""
    from .reader import list_presets, load_config, preset_text

    if not isinstance(base, str) or not base:
        raise ConfigError(f"base = {base!r}: must be a preset name ({', '.join(list_presets())}) "
                          "or the path of a config file")
    path = Path(base)
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    try:
        if input_stat(path, f"base = {base!r}") is not None:
            return load_config(path), read_text(path)
        if base in list_presets():
            return load_config(base), preset_text(base)
    except InputError as exc:
        raise ConfigError(f"base = {base!r}: {exc}") from None
    raise ConfigError(f"base = {base!r}: no such config file ({path}) or preset; presets: "
                      f"{', '.join(list_presets())}")


def read_spec(text: str, source: str, base_dir, top_keys) -> tuple[dict, Suspension, str]:
    """Parse a spec's TOML, check its top-level keys and its ``title`` (a string if given), and
    resolve its ``base``: returns ``(data, base suspension, base TOML text)``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML ({exc})") from None
    check_keys(data, "", top_keys)
    if "base" not in data:
        raise ConfigError(f"{source}: base is missing: give base = \"nieto2008\" (a preset) or a config file path")
    base, base_text = resolve_base(data["base"], None if base_dir is None else Path(base_dir))
    title = data.get("title", "")
    if not isinstance(title, str):
        raise ConfigError(f"title = {title!r}: must be a string")
    return data, base, base_text


def load_spec_file(path: str | Path, what: str, parse: Callable[..., T]) -> T:
    """Read the spec file ``path`` and parse it with ``parse(text, source=path, base_dir=its
    folder)`` (so a relative ``base`` path is taken from the spec's folder).

    Parameters
    ----------
    path : str or Path
    what : str
        The kind of spec, for the message (``"sweep spec"``).
    parse : callable
        ``parse_spec`` or ``parse_design_spec``.

    Raises
    ------
    ConfigError
        If the file cannot be read, or from ``parse``.
    """
    p = Path(path)
    try:
        text = read_text(p, label=f"{what} {str(path)!r}")
    except InputError as exc:
        raise ConfigError(str(exc)) from None
    return parse(text, source=str(path), base_dir=p.parent)
