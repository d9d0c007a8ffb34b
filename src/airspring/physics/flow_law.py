"""The flow-law contract: what every law of the mass flow through a connection (a pipe, an
orifice) gives the model core, and the quantities of pipe flow the laws share.

:class:`FlowLaw` is the base of every flow law (its parameters, its envelope and advice, its
compiled form); ``mass_flow(p_up, p_down, q, T)`` returns a :class:`FlowEval`
``(mdot, d_up, d_down, d_q, d_T)`` and ``state_rates`` a :class:`StateEval`, and the model core
reads nothing else (a plug-in returning the old 4- or 5-tuple is adapted, with a
:class:`DeprecationWarning`). A pipe's geometry (:data:`DIAMETER`, :data:`LENGTH`,
:data:`RESTRICTION`) is a key of the laws that use it. Also here: the Poiseuille restriction
(Nieto et al. 2008, eq. 14), the pipe's Reynolds and Mach numbers and their limits. The built-in
laws are in :mod:`.flow` (and :mod:`.orifice`).
"""

from __future__ import annotations

import functools
import inspect
import math
import warnings
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .. import checks
from .registry import Law, Param

__all__ = [
    "FlowEval",
    "StateEval",
    "FlowLaw",
    "poiseuille_restriction",
    "reynolds_number",
    "mach_number",
    "LAMINAR_REYNOLDS_LIMIT",
    "INCOMPRESSIBLE_MACH_LIMIT",
    "DIAMETER",
    "LENGTH",
    "RESTRICTION",
    "GEOMETRY",
]

#: Reynolds number above which pipe flow is no longer reliably laminar [-].
LAMINAR_REYNOLDS_LIMIT = 2300.0
#: Mach number above which the incompressible pipe-flow assumption fails [-].
INCOMPRESSIBLE_MACH_LIMIT = 0.3


#: A pipe's geometry, keys of the laws that use it (declared in their :attr:`~FlowLaw.parameters`):
#: the inner diameter D [m], the length l [m] and the restriction coefficient C_r [m^3/(Pa s)].
DIAMETER = Param("length", None, "inner diameter D", optional=True, limit="diameter")
LENGTH = Param("length", None, "length l", optional=True, limit="pipe_length")
RESTRICTION = Param("restriction", None, "restriction coefficient C_r, instead of diameter and length",
                    optional=True, limit="restriction")
#: The geometry keys, in the order a config writes them (after the law's other keys).
GEOMETRY = ("diameter", "length", "restriction")


def poiseuille_restriction(diameter: float, length: float, viscosity: float) -> float:
    """Restriction coefficient of a laminar pipe, eq. (14).

    ``C_r = pi D^4 / (128 mu l)``.

    Parameters
    ----------
    diameter : float
        Pipe inner diameter D [m].
    length : float
        Pipe length l [m].
    viscosity : float
        Dynamic viscosity mu [Pa s].

    Returns
    -------
    float
        C_r [m^3/(Pa s)].
    """
    return math.pi * diameter**4 / (128.0 * viscosity * length)


def reynolds_number(mass_flow, diameter: float, viscosity: float):
    """Pipe Reynolds number ``Re = 4 |mdot| / (pi D mu)`` [-] (docs/theory.md section 4)."""
    return 4.0 * np.abs(mass_flow) / (math.pi * diameter * viscosity)


def mach_number(mass_flow, diameter: float, pressure, RT: float, gamma: float):
    """Pipe Mach number ``Ma = |mdot| / (rho A_p c)`` [-].

    The density ``rho = P/(R T)`` is taken at ``pressure`` [Pa] (the mean of the two chamber
    pressures), ``A_p = pi D^2/4`` and ``c = sqrt(gamma R T)``.
    """
    area = math.pi * diameter**2 / 4.0
    rho = pressure / RT
    return np.abs(mass_flow) / (rho * area * math.sqrt(gamma * RT))


# --- the evaluation records: one fixed contract for every flow law ----------------------------------
class FlowEval(NamedTuple):
    """What :meth:`FlowLaw.mass_flow` returns: the mass flow and its derivatives.

    Attributes
    ----------
    mdot : ndarray (B,) or float
        Mass flow from the upstream to the downstream chamber [kg/s].
    d_up, d_down : ndarray (B,) or float
        ``d mdot/d p_up``, ``d mdot/d p_down`` [kg/(s Pa)].
    d_q : tuple
        ``d mdot/d q``, one entry per state of the law (:attr:`FlowLaw.state_names`); the empty
        tuple ``()`` for a law without states (the one convention: never None).
    d_T : ndarray (B,), float or None
        ``d mdot/dT`` [kg/(s K)] when the law was given a temperature ``T``; None when it was not
        (``T = None``) or the law does not depend on temperature.
    """

    mdot: Any
    d_up: Any
    d_down: Any
    d_q: tuple = ()
    d_T: Any = None


class StateEval(NamedTuple):
    """What :meth:`FlowLaw.state_rates` returns: the rates of the law's own states and their
    derivatives, each a tuple over the states (``d_q`` a tuple of rows, ``d_q[i][j] = d r_i/d q_j``;
    ``d_T`` a tuple, or None without a temperature)."""

    rate: tuple
    d_up: tuple
    d_down: tuple
    d_q: tuple
    d_T: tuple | None = None


#: The contract, for the deprecation message of a law written to the old tuple one.
_CONTRACT = {"mass_flow": ("mass_flow(p_up, p_down, q, T) -> FlowEval(mdot, d_up, d_down, d_q, d_T)", FlowEval),
             "state_rates": ("state_rates(p_up, p_down, q, T) -> StateEval(rate, d_up, d_down, d_q, d_T)",
                             StateEval)}
_WARNED: set = set()


def _takes_temperature(f) -> bool:
    """Whether ``f(self, p_up, p_down, q, T)`` accepts ``T`` (a fifth positional argument)."""
    try:
        params = list(inspect.signature(f).parameters.values())
    except (TypeError, ValueError):
        return True
    if any(p.kind is p.VAR_POSITIONAL for p in params):
        return True
    return len([p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]) >= 5


def _deprecated(cls, method: str, what: str) -> None:
    if (cls, method) in _WARNED:
        return
    _WARNED.add((cls, method))
    warnings.warn(f"flow law {cls.name or cls.__qualname__!r} ({cls.__module__}.{cls.__qualname__}): {method} "
                  f"{what}; the contract is now {_CONTRACT[method][0]} (airspring.physics.flow); the old form "
                  "still works but is deprecated", DeprecationWarning, stacklevel=4)


def _upgrade(cls, method: str, out, takes_T: bool):
    """A result of the old tuple contract (4 items, or 5 with ``d/dT``; ``d/dq`` None for none) as
    the record of ``method``."""
    record = _CONTRACT[method][1]
    if isinstance(out, record):
        if not takes_T:
            _deprecated(cls, method, "takes no T")
        return out
    if not isinstance(out, tuple) or len(out) not in (4, 5):
        raise TypeError(f"flow law {cls.name or cls.__qualname__!r}: {method} returned {type(out).__name__}"
                        f"{f' of {len(out)} items' if isinstance(out, tuple) else ''}; must return "
                        f"{_CONTRACT[method][0]}")
    _deprecated(cls, method, f"returned a {len(out)}-tuple" + ("" if takes_T else " and takes no T"))
    d_q = () if out[3] is None else tuple(out[3])
    return record(out[0], out[1], out[2], d_q, out[4] if len(out) == 5 else None)


def _adapt(method: str, f):
    """``f`` (a plug-in law's :meth:`~FlowLaw.mass_flow` or :meth:`~FlowLaw.state_rates`) behind the
    fixed contract: called with ``T`` only if it takes it, its result a record (an old tuple
    upgraded, with a :class:`DeprecationWarning` that names the law and the contract)."""
    takes_T = _takes_temperature(f)

    @functools.wraps(f)
    def call(self, p_up, p_down, q=(), T=None):
        out = f(self, p_up, p_down, q, T) if takes_T else f(self, p_up, p_down, q)
        return out if type(out) is _CONTRACT[method][1] and takes_T else _upgrade(type(self), method, out, takes_T)

    call._contract_adapted = True
    return call


# --- flow laws: the connection between two chambers -------------------------------------------------
class FlowLaw(Law):
    """Base class of a flow law: the mass flow through a connection between two chambers.

    A flow law is a small class whose instance attributes are its parameters, SI floats (or, when
    the model stacks a batch of designs, NumPy arrays of shape (B,); the methods must broadcast).
    The core calls :meth:`mass_flow` with the two chambers' absolute pressures, and, for a law that
    owns states (:attr:`state_names`, e.g. a pipe's air column), :meth:`state_rates`. Derivatives
    are analytic: the model's Jacobian is assembled from them.

    Subclass it, declare :attr:`parameters` (the keys a config's ``[pipe]`` table may give, with
    their units; :data:`DIAMETER` and :data:`LENGTH` if it uses the pipe's geometry), return a
    :class:`FlowEval` from :meth:`mass_flow`, declare what it assumes (:attr:`assumptions`,
    :meth:`advice`, :attr:`amplitude_dependent`, :attr:`linear_conductance`) and register it with
    :func:`register_flow_law`; see docs/developer/adding-a-law.md.
    """

    kind = "flow law"
    #: True if :meth:`mass_flow` and :meth:`state_rates` take ``T`` (the air's temperature [K]).
    uses_temperature: ClassVar[bool] = False
    #: True if the law takes a pipe given by its ``restriction`` alone.
    takes_restriction: ClassVar[bool] = False
    #: True if the law's conductance depends on the amplitude of the flow (turbulent friction,
    #: minor losses, an orifice, choking): its linearization is then only the zero-amplitude
    #: limit, and every linear result says so (``small_amplitude_limit`` note,
    #: :func:`airspring.diagnostics.linear_notes.small_amplitude_notes`). A law whose flow is linear in the
    #: pressure difference at any amplitude (the laminar laws) sets it False; the default is True,
    #: the safe side for a law that does not say.
    amplitude_dependent: ClassVar[bool] = True
    #: The regime the law assumes, by validity-note kind: ``{"reynolds": 2300, "mach": 0.3}``
    #: (laminar, slow flow); a run beyond a limit is a note (:mod:`airspring.diagnostics.validity`), with
    #: :meth:`advice`. A law that models a regime (``pipe``: every Reynolds number and choking;
    #: ``orifice``) leaves it out. The default is laminar and slow, the safe side for a law that
    #: does not say.
    assumptions: ClassVar[dict] = {"reynolds": LAMINAR_REYNOLDS_LIMIT, "mach": INCOMPRESSIBLE_MACH_LIMIT}
    #: True if the law's linearization at rest is a conductance of the pressure difference,
    #: ``G(s)`` (:func:`airspring.model.linear.conductance_response`): the closed-form linear
    #: formulas (eqs. 21-40 through ``W = n R T G / V_r``) and the design's vectorised path apply.
    #: False: the general linearization, point by point.
    linear_conductance: ClassVar[bool] = True
    #: True for the paper's own law (eq. 13): with it the closed forms are the paper's.
    paper_law: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        # a plug-in's mass_flow / state_rates behind the fixed contract (the built-in laws return
        # the records themselves)
        if cls.__module__.startswith("airspring."):
            return
        for method in ("mass_flow", "state_rates"):
            f = cls.__dict__.get(method)
            if f is not None and not getattr(f, "_contract_adapted", False):
                setattr(cls, method, _adapt(method, f))

    @classmethod
    def law_class(cls, pipe) -> type:
        """The class that models ``pipe``: ``cls`` itself, or a variant of it chosen by the pipe's
        parameters (``inertance = true`` adds the air column's state). Designs share a model only
        if their pipes' law classes agree."""
        return cls

    @classmethod
    def from_pipe(cls, pipe, gas) -> "FlowLaw":
        """The law of ``pipe`` (a :class:`~airspring.model.components.Pipe`) in ``gas``.

        The default passes the declared :attr:`parameters` from the pipe's ``parameters`` (or the
        declared defaults); a law that needs the pipe's geometry or the gas overrides it.
        """
        return cls.from_parameters(pipe.parameters)

    @classmethod
    def check_pipe(cls, pipe) -> None:
        """Raise :class:`InputError` if ``pipe`` lacks what the law needs (default: every declared
        parameter without a default is given, no other key, and each within its ``limit``)."""
        cls.check_parameters(pipe.parameters, pipe.key)
        for k, v in pipe.parameters:
            limit = cls.parameters[k].limit
            if limit is not None:
                checks.within(f"{pipe.key}.{k}", v, limit)

    # -- the law's declarations for diagnostics (airspring.diagnostics.validity) ----------------------
    @classmethod
    def advice(cls, kind: str, value: float, gamma: float = 1.4) -> str:
        """What to use instead when a run leaves the law's :attr:`assumptions` (``kind``
        ``"reynolds"`` or ``"mach"``, ``value`` the worst number, ``gamma`` the gas's ratio of
        specific heats); ``""``: nothing to advise (the default)."""
        return ""

    @classmethod
    def inertance_of(cls, pipe) -> bool:
        """Whether the law of ``pipe`` carries the air column's momentum: its ``inertance`` key, or
        the key's declared default (False for a law without the key)."""
        param = cls.parameters.get("inertance")
        if param is None:
            return False
        return bool(dict(pipe.parameters).get("inertance", param.default))

    @classmethod
    def helmholtz_advice(cls) -> str:
        """What to do when the pipe's air column resonates inside the band and the law has no
        inertance: set its ``inertance`` key, or use a law that has one."""
        if "inertance" in cls.parameters:
            return "set inertance = true"
        return (f'law {cls.name!r} has no inertance; use law = "pipe" (inertance on) or "laminar" with '
                "inertance = true")

    @classmethod
    def choked_fraction(cls, pipe, p_up, p_down) -> float | None:
        """The time fraction the connection is choked along a run of pressures ``p_up``,
        ``p_down`` [Pa], by the law's own criterion; None: the law has none (then the pipe's
        isothermal choking, ``Ma >= 1/sqrt(gamma)``, is reported where the diameter is known)."""
        return None

    def mass_flow(self, p_up, p_down, q=(), T=None) -> FlowEval:
        """Mass flow from the upstream to the downstream chamber and its derivatives.

        Parameters
        ----------
        p_up, p_down : ndarray (B,) or float
            Absolute pressures of the two chambers [Pa] (floats for a single design).
        q : tuple
            The law's own states, one component each (an empty tuple when it has none).
        T : ndarray (B,), float or None
            Temperature of the air in the connection [K] (laws with :attr:`uses_temperature`);
            None: the gas temperature the law was built with.

        Returns
        -------
        FlowEval
            ``(mdot [kg/s], d_up, d_down [kg/(s Pa)], d_q, d_T)``: ``d_q`` a tuple over the law's
            states (``()`` for none), ``d_T`` [kg/(s K)] None unless ``T`` was given. (A plug-in
            law returning the old 4- or 5-tuple still works, with a :class:`DeprecationWarning`.)
        """
        raise NotImplementedError

    def state_rates(self, p_up, p_down, q, T=None) -> StateEval:
        """Rates of the law's own states and their derivatives, a :class:`StateEval`:
        ``(rate, d_up, d_down, d_q, d_T)``, tuples over the states (``d_q`` a tuple of tuples, row
        by row; ``d_T`` None unless ``T`` [K] was given). Only for laws with :attr:`state_names`."""
        raise NotImplementedError

    def initial_state(self, p_up, p_down):
        """The law's own states at rest between equal pressures, (B, n_q) [SI]."""
        return np.zeros(np.shape(p_up) + (len(self.state_names),))

    def state_scales(self, p_up):
        """Typical magnitudes of the law's own states, (B, n_q), for tolerances and scaling."""
        return np.ones(np.shape(p_up) + (len(self.state_names),))
