"""Registries of named laws: what a config or the Python API may name, and nothing else.

A law is a class; a registry maps a name to it. Configs name registered laws only (a config never
imports or executes anything); a user adds a law from Python with :func:`register_flow_law` or
:func:`register_chamber_law`, or ships it in an installed package through the entry-point groups
``airspring.flow_laws`` and ``airspring.chamber_laws`` (each entry point names a law class; its
name in the registry is the entry point's name). Entry points are read once, on the first lookup
of a name that is not registered.

The pattern is scipy's ``solve_ivp(method=...)``: a name or the class itself.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import ClassVar, Generic, TypeVar

import numpy as np

from ..errors import InputError

__all__ = ["Param", "Law", "Compiled", "Registry", "stack_laws", "take_law", "key", "declared_keys", "parameter_keys", "key_fields"]

T = TypeVar("T", bound=type)


@dataclass(frozen=True)
class Param:
    """A parameter a law reads from a config table.

    Parameters
    ----------
    unit : str
        A quantity kind known to :mod:`airspring.units` (``"length"``, ``"restriction"``,
        ``"dimensionless"``...) or a unit expression (``"kg/(s*Pa)"``) whose SI form the value is
        converted to.
    default : float or None
        The SI value when the key is absent; None: the key is required (unless ``optional``).
    doc : str
        One line for messages and documentation.
    optional : bool
        With no default: the key may be absent (the law then does without it, e.g. a pipe given
        by its ``restriction`` has no ``length``).
    limit : str or None
        The :mod:`airspring.checks` limit the value must lie within (``"diameter"``,
        ``"pipe_length"``); None: none beyond the law's own checks (a component's key: its
        ``unit``, where that names a limit).
    example : str or None
        A value as written in a config (``"130 mm"``), for the message when a required key is
        missing; a component's key with an example is required (or required in some case: the
        component's table says when).
    log : bool or None
        Whether a fit or sweep moves the value on a log scale (the physics keeps it positive);
        None: decided from the limit and the value.
    """

    unit: str
    default: float | None = None
    doc: str = ""
    optional: bool = False
    limit: str | None = None
    example: str | None = None
    log: bool | None = None


_NO_DEFAULT = dataclasses.MISSING


def key(unit: str, default=_NO_DEFAULT, doc: str = "", *, example: str | None = None, limit: str | None = None,
        log: bool | None = None, name: str | None = None, parameter: bool = False, **field_kw):
    """A component's dataclass field that is a config key, declared once: the field and its
    :class:`Param` (as ``metadata["param"]``).

    Parameters
    ----------
    unit, doc, example, limit, log
        As :class:`Param`.
    default : object
        The field's default [SI] (None: the key may be absent); no default: the key is required
        (give an ``example``).
    name : str or None
        The config key when it is not the field's name (``spring.characterization`` is the field
        ``table``).
    parameter : bool
        A named parameter (``spring.volume``) that fits, sweeps and designs may vary
        (:meth:`airspring.model.suspension.Suspension.parameters`).
    **field_kw
        Passed to :func:`dataclasses.field` (``default_factory``...).

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class Tank:
    ...     volume: float = key("volume", doc="volume V", example="2 L")
    >>> declared_keys(Tank)["volume"].example
    '2 L'
    """
    si = None if default is _NO_DEFAULT or not isinstance(default, (int, float, str)) else default
    param = Param(unit, si, doc, optional=default is not _NO_DEFAULT and si is None and example is None, limit=limit,
                  example=example, log=log)
    metadata = {"param": param, "key": name, "parameter": parameter}
    if default is _NO_DEFAULT:
        return dataclasses.field(metadata=metadata, **field_kw)
    return dataclasses.field(default=default, metadata=metadata, **field_kw)


def declared_keys(cls) -> dict[str, Param]:
    """A component class's config keys (:func:`key`), in the order of its fields: key -> Param.

    A class may add keys that are not its own fields through a ``KEYS`` mapping (a pipe's
    geometry, declared by the flow laws), listed after the fields'."""
    out = {}
    for f in dataclasses.fields(cls):
        param = f.metadata.get("param")
        if param is not None:
            out[f.metadata.get("key") or f.name] = param
    out.update(getattr(cls, "KEYS", {}))
    return out


def parameter_keys(cls) -> tuple[str, ...]:
    """The keys of ``cls`` that are named parameters (``key(..., parameter=True)``, and a class's
    ``PARAMETER_KEYS`` among its ``KEYS``)."""
    own = tuple(f.metadata.get("key") or f.name for f in dataclasses.fields(cls) if f.metadata.get("parameter"))
    return own + tuple(getattr(cls, "PARAMETER_KEYS", ()))


@functools.lru_cache(maxsize=None)
def key_fields(cls) -> dict[str, str]:
    """Config key -> the field of ``cls`` that holds it (where they differ: ``characterization`` ->
    ``table``)."""
    return {f.metadata.get("key") or f.name: f.name for f in dataclasses.fields(cls) if "param" in f.metadata}


@dataclass(frozen=True)
class Compiled:
    """The compiled form of one design's law (:meth:`Law.compiled`): numba kernels and the packed
    parameter vector they take.

    Parameters
    ----------
    kernels : dict of str -> numba dispatcher
        A flow law's ``mass_flow`` and ``state_rates``; a chamber law's ``pressure``,
        ``temperature`` and ``state_rates``, with the fixed signatures of
        :mod:`airspring.physics.kernels`; a force law's ``force`` and ``state_rates``
        (:mod:`airspring.physics.force_kernels`). Each must be a module-level ``numba.njit`` function
        (importable by its module and name: the engine imports it into the model's assembly).
    params : ndarray
        The law's parameters [SI], in the order its kernels read them.
    """

    kernels: dict
    params: np.ndarray


class Law:
    """What flow laws and chamber laws share: parameters declared with their units, instance
    attributes that are SI floats (arrays of shape (B,) in a batch), states the law may own.

    Attributes
    ----------
    name : str
        The registry name (set on registration).
    kind : str
        "flow law" or "chamber law", for messages.
    parameters : dict of str -> Param
        Config keys of the law (their SI values reach the constructor by name).
    state_names : tuple of str
        Names of the states the law owns.
    """

    name: ClassVar[str] = ""
    kind: ClassVar[str] = "law"
    parameters: ClassVar[dict[str, Param]] = {}
    state_names: ClassVar[tuple[str, ...]] = ()

    def __init__(self, **params: float) -> None:
        for k, v in params.items():
            object.__setattr__(self, k, v)

    @classmethod
    def from_parameters(cls, given) -> "Law":
        """The law from the declared :attr:`parameters`: ``given`` (name -> SI value) or the defaults."""
        given = dict(given)
        return cls(**{k: given.get(k, p.default) for k, p in cls.parameters.items()})

    @classmethod
    def check_parameters(cls, given, table: str) -> None:
        """Raise :class:`InputError` if ``given`` (name -> value, from the config table ``table``)
        has a key the law does not declare, or lacks one without a default."""
        given = dict(given)
        for k in given:
            if k not in cls.parameters:
                raise InputError(f"{table}.{k}: not a key of {cls.kind} {cls.name!r}; its keys: "
                                 f"{', '.join(sorted(cls.parameters)) or 'none'}")
        missing = [k for k, p in cls.parameters.items() if p.default is None and not p.optional and k not in given]
        if missing:
            docs = {m: f" ({cls.parameters[m].doc})" if cls.parameters[m].doc else "" for m in missing}
            raise InputError(f"{table}: {cls.kind} {cls.name!r} needs "
                             + "; ".join(f"{table}.{m}{docs[m]}" for m in missing))

    @classmethod
    def stack(cls, laws: list) -> "Law":
        """One law whose parameters are arrays over ``laws`` (all of this class), shape (B,)."""
        return stack_laws(cls, laws)

    def take(self, index) -> "Law":
        """The stacked law restricted (or repeated) to the designs ``index``."""
        return take_law(self, index)

    def compiled(self) -> "Compiled | None":
        """The law of design 0 as compiled kernels (:class:`Compiled`), or None: no compiled form,
        so models with this law march through the Python core (the ``scipy`` engine)."""
        return None

    def _floats(self, *names) -> np.ndarray:
        """Design 0's parameters ``names`` as a float vector (for :meth:`compiled`)."""
        return np.array([float(np.asarray(getattr(self, k), float).reshape(-1)[0]) for k in names])


class Registry(Generic[T]):
    """Names -> law classes of one kind (flow laws or chamber laws).

    Parameters
    ----------
    kind : str
        "flow law" or "chamber law", for messages.
    group : str
        The entry-point group of installed packages' laws.
    base : type
        Every registered class must subclass it.
    """

    def __init__(self, kind: str, group: str, base: type) -> None:
        self.kind, self.group, self.base = kind, group, base
        self._laws: dict[str, type] = {}
        self._entry_points_read = False

    def register(self, name: str, cls: type | None = None, *, replace: bool = False):
        """Register ``cls`` under ``name``; usable as a decorator (``@register("name")``).

        Raises
        ------
        InputError
            If the name is taken (and ``replace`` is false) or ``cls`` is not a law class.
        """
        if not isinstance(name, str) or not name or not name.replace("-", "_").replace(".", "_").isidentifier():
            raise InputError(f"{self.kind} name {name!r}: must be a non-empty name of letters, digits, '_', '-'")

        def add(c: type) -> type:
            if not (isinstance(c, type) and issubclass(c, self.base)):
                raise InputError(f"{self.kind} {name!r}: {c!r} must be a subclass of {self.base.__name__}")
            if name in self._laws and self._laws[name] is not c and not replace:
                raise InputError(f"{self.kind} {name!r} is already registered ({self._laws[name].__name__}); "
                                 "pass replace=True to replace it")
            self._laws[name] = c
            if getattr(c, "name", None) in (None, "", self.base.name):
                c.name = name
            return c

        return add if cls is None else add(cls)

    def unregister(self, name: str) -> None:
        """Remove ``name`` (for tests and interactive work)."""
        self._laws.pop(name, None)

    def _read_entry_points(self) -> None:
        if self._entry_points_read:
            return
        self._entry_points_read = True
        from importlib.metadata import entry_points

        for ep in entry_points(group=self.group):
            if ep.name in self._laws:
                continue
            try:
                self.register(ep.name, ep.load())
            except Exception as exc:  # a broken plug-in must not break the built-in laws
                import warnings

                warnings.warn(f"{self.kind} {ep.name!r} from entry point {ep.value!r} not loaded: {exc}",
                              RuntimeWarning, stacklevel=2)

    def get(self, name: str | type) -> type:
        """The class registered as ``name`` (a registered class is returned as is)."""
        if isinstance(name, type) and issubclass(name, self.base):
            return name
        if not isinstance(name, str) or name not in self._laws:
            self._read_entry_points()
        try:
            return self._laws[name]
        except (KeyError, TypeError):
            raise InputError(f"{self.kind} {name!r}: not registered; registered: {', '.join(self.names())}") from None

    def names(self) -> list[str]:
        """The registered names, sorted."""
        self._read_entry_points()
        return sorted(self._laws)

    def __contains__(self, name: str) -> bool:
        try:
            self.get(name)
        except InputError:
            return False
        return True


def stack_laws(cls: type, laws: list):
    """One law of class ``cls`` whose parameters are arrays over ``laws`` (all of that class),
    shape (B,): how a batch of designs shares one evaluation."""
    if any(type(law) is not cls for law in laws):
        raise InputError(f"cannot stack laws of different classes: {sorted({type(x).__name__ for x in laws})}")
    new = object.__new__(cls)
    for k in vars(laws[0]):
        object.__setattr__(new, k, np.asarray([vars(law)[k] for law in laws], float))
    return new


def take_law(law, index):
    """The stacked ``law`` restricted (or repeated) to the designs ``index``."""
    new = object.__new__(type(law))
    for k, v in vars(law).items():
        object.__setattr__(new, k, np.asarray(v)[index] if np.ndim(v) else v)
    return new
