"""Lazy re-exports of a package's public names (PEP 562), so that importing the package loads none
of its heavy modules and ``package.X`` imports only the module that defines X."""

from __future__ import annotations

import importlib
from importlib.util import find_spec

__all__ = ["lazy_exports"]


def lazy_exports(package: str, namespace: dict, lazy: dict[str, str], public: list[str]):
    """The module-level ``__getattr__`` and ``__dir__`` of ``package`` (PEP 562).

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    namespace : dict
        Its ``globals()``: a name, once looked up, is cached there (later lookups do not come back).
    lazy : dict of str -> str
        Public name -> the module (relative to the package, e.g. ``".frequency"``) defining it.
    public : list of str
        The package's ``__all__``.

    A name not in ``lazy`` that is a submodule is imported and returned, as an eager import of the
    submodule would have bound it; anything else is an AttributeError.
    """

    def __getattr__(name: str):
        module = lazy.get(name)
        if module is None:
            if not name.startswith("_") and find_spec(f"{package}.{name}") is not None:
                return importlib.import_module(f".{name}", package)  # a submodule
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module, package), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(public))

    return __getattr__, __dir__
