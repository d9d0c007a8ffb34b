"""The linear model of any combination of laws, with the interface of the paper's closed forms.

:class:`GeneralLinearModel` is what :meth:`airspring.model.linear.LinearModel.from_suspension`
returns where the closed forms (eqs. 21-40) do not apply: a flow law with states (a pipe's air
column, ``pipe.mdot``), a chamber law with states or one that is not a function of the density.
It is built from the core's linearization (:func:`airspring.model.linearize.linearize`) on both
rigs and answers what the callers ask of the closed forms:

* ``stiffness(f)``: the stiffness rig's ``k = -F/Z`` [N/m]; ``transmissibility(f)``: the mass
  rig's ``X/Y`` [-]; ``poles()`` of X/Y;
* ``K = k(0)`` (the static stiffness: slow enough for the pipe to equalize the pressures and any
  heat exchange to finish) and ``K_S = k(infinity)`` (the closed spring at the fastest gas law the
  chambers have, e.g. adiabatic with heat transfer); for the paper's laws these are eqs. (29) and
  (28). From them, as in the paper: ``theta = sqrt(K_S/K)`` (eq. 31), ``omega_s = sqrt(K_S/M)``,
  ``omega = sqrt(K/M)``, the transition frequency (eq. 39) and |X/Y| there (eq. 40), which for
  other laws are the paper's formulas evaluated with these K and K_S (where the X/Y curves of
  different pipes cross only approximately);
* ``natural_frequency``, ``damping_ratio``: the **body mode**, the complex pole pair in which the
  rig's states (x, v) take the largest part (participation factors); ``helmholtz_frequency``,
  ``helmholtz_damping_ratio``: the complex pair in which the connection's states (the pipe's air
  column) take the largest part, the Helmholtz resonance of the pipe's air between the volumes
  (None without such states);
* ``to_dict()``: the keys of the closed forms (None where a paper quantity, W, epsilon, K_VS,
  K_VSR, is undefined) plus ``helmholtz_frequency``, ``helmholtz_damping_ratio`` and
  ``model = "general"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .ratios import StiffnessRatios
from .linearize import (LinearSystem, MODE_STATES, linearize, mode_damping_ratio, mode_frequency,
                        mode_pole, participation_weights)
from .suspension import Suspension

__all__ = ["GeneralLinearModel", "signal_rows", "participation", "complex_pair"]


def signal_rows(suspension: Suspension, system: LinearSystem, names) -> tuple[np.ndarray, np.ndarray]:
    """Output rows of the core's signals ``names`` (e.g. ``"ps"``, ``"pr"``, ``"mass_flow"``) in
    the reduced coordinates of ``system``: ``signal - signal0 = C w + D e``.

    The core gives no gradient of its signals, so they are central differences of
    :meth:`airspring.model.core.Model.evaluate` in the scaled coordinates (step 1e-6 of a state's
    typical magnitude: error ~1e-10 relative).
    """
    from .core import Model

    core = Model([suspension if system.rig in ("mass", "quarter") else suspension.without_mass()], system.rig)
    u0 = core.equilibrium()[0]
    S = system.scales * system.basis.T  # (n_w, n): row k is the state direction of w_k
    h = 1e-6
    n_w = S.shape[0]
    U = np.concatenate([u0 + h * S, u0 - h * S, u0[None], u0[None], u0[None]])
    e = np.zeros(U.shape[0])
    e[2 * n_w + 1], e[2 * n_w + 2] = h, -h
    with np.errstate(all="ignore"):
        sig = core.take(np.zeros(U.shape[0], int)).evaluate(U, e).signals
    C = np.empty((len(names), n_w))
    D = np.empty(len(names))
    for i, name in enumerate(names):
        v = np.asarray(sig[name], float)
        C[i] = (v[:n_w] - v[n_w:2 * n_w]) / (2 * h)
        D[i] = (v[2 * n_w + 1] - v[2 * n_w + 2]) / (2 * h)
    return C, D


def participation(system: LinearSystem, prefixes) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``system`` and, per eigenvalue, the participation factor of the states whose
    names start with one of ``prefixes`` (:func:`airspring.model.linearize.participation_weights`)."""
    return participation_weights(system.A, system.state_names, prefixes, system.basis, system.scales)


def complex_pair(lam, weight, exclude: complex | None = None) -> complex | None:
    """The mode of largest ``weight`` other than ``exclude``
    (:func:`airspring.model.linearize.mode_pole`: a real pole for an overdamped mode); None if none."""
    return mode_pole(lam, weight, () if exclude is None else (exclude,))


def negative_stiffness(K: float, form: str, K_AS: float, gauge_pressure: float, area_slope: float) -> str:
    """The message of a design whose static stiffness ``K`` [N/m] (written ``K = form``) is not
    positive, and why: the area term ``K_AS = -p_g dA_s/dz`` [N/m] (gauge pressure [Pa], area
    slope [m^2/m]) against the air's ``K - K_AS``."""
    air = K - K_AS
    text = (f"static stiffness K = {form} = {K:.6g} N/m at the static height: must be > 0 for a stable "
            f"suspension (statically unstable: a displacement grows, whatever the step or amplitude)")
    if K_AS < 0:
        text += (f"; the area term K_AS = -p_g dA_s/dz = {K_AS:.6g} N/m (gauge pressure "
                 f"{gauge_pressure / 1e5:.4g} bar, spring.area_slope = {area_slope:.6g} m^2/m: an area that grows with the height) outweighs the "
                 f"air's {air:.6g} N/m; make spring.area_slope negative or smaller, or stiffen the air (a smaller "
                 "volume)")
    else:
        text += f" (K_AS = {K_AS:.6g} N/m from spring.area_slope = {area_slope:.6g} m^2/m, the air's {air:.6g} N/m)"
    return text



@dataclass(frozen=True)
class GeneralLinearModel(StiffnessRatios):
    """The linear model of one single-pipe suspension (or closed spring), any laws.

    Build it with :meth:`from_suspension`. Stiffnesses [N/m], frequencies omega [rad/s], f [Hz];
    ``mass`` None is the stiffness rig only (transmissibility, poles and the body mode undefined).
    """

    name: str
    mass: float | None
    closed: bool
    K_AS: float
    stiffness_system: LinearSystem
    mass_system: LinearSystem | None
    suspension: Suspension = field(repr=False, compare=False)

    @classmethod
    def from_suspension(cls, suspension: Suspension, *, pressure: float | None = None) -> "GeneralLinearModel":
        """Linearize ``suspension`` (a single pipe or closed) at its static point.

        Parameters
        ----------
        suspension : Suspension
        pressure : float, optional
            Static gauge pressure [Pa] to use instead of the suspension's.
        """
        if pressure is not None:
            from dataclasses import replace

            suspension = suspension.replace(load=replace(suspension.load, pressure=float(pressure)))
        stiff = linearize(suspension, "stiffness")
        massys = linearize(suspension, "mass") if suspension.mass is not None else None
        sp = suspension.spring
        new = cls(name=suspension.name, mass=suspension.mass, closed=suspension.is_closed,
                  K_AS=float(-suspension.gauge_pressure * sp.area_slope), stiffness_system=stiff,
                  mass_system=massys, suspension=suspension)
        if not new.K > 0:
            raise InputError(f"pipe {suspension.name!r}: "
                             + negative_stiffness(new.K, "k(0)", new.K_AS, suspension.gauge_pressure, sp.area_slope))
        return new

    # -- stiffnesses ------------------------------------------------------------------------------
    @property
    def K(self) -> float:
        """Static stiffness ``k(0) = D - C A^-1 B`` of the stiffness rig [N/m] (eq. 29 for the paper's laws)."""
        s = self.stiffness_system
        if s.A.shape[0] == 0:
            return float(s.D[0, 0])
        return float(s.D[0, 0] - (s.C @ np.linalg.solve(s.A, s.B))[0, 0])

    @property
    def K_S(self) -> float:
        """High-frequency stiffness ``k(infinity) = D`` [N/m] (the closed spring, eq. 28, for the paper's laws)."""
        return float(self.stiffness_system.D[0, 0])

    K_VS = K_VSR = W = None  # the paper's terms: undefined for general laws

    epsilon = None

    # -- transfer functions -----------------------------------------------------------------------
    def stiffness(self, frequency):
        """Complex dynamic stiffness k(j 2 pi f) = -F/Z [N/m] at frequencies f [Hz]."""
        return self.stiffness_system.frequency_response(frequency)

    def transmissibility(self, frequency):
        """Complex transmissibility X/Y at frequencies f [Hz]."""
        return self._need_mass("transmissibility").frequency_response(frequency)

    def poles(self) -> np.ndarray:
        """Poles of X/Y [rad/s], complex pairs first (largest |imaginary part| first)."""
        r = np.linalg.eigvals(self._need_mass("poles").A)
        return r[np.argsort(-np.abs(r.imag), kind="stable")]

    # -- modes ------------------------------------------------------------------------------------
    def _body(self):
        if self.mass_system is None:
            return None
        lam, w = participation(self.mass_system, MODE_STATES["body"])
        return mode_pole(lam, w)

    def _helmholtz(self):
        system = self.mass_system or self.stiffness_system
        if not any(n.startswith("pipe.") for n in system.state_names):
            return None
        lam, w = participation(system, MODE_STATES["air column (Helmholtz)"])
        return mode_pole(lam, w, (self._body(),))

    _f = staticmethod(mode_frequency)
    _xi = staticmethod(mode_damping_ratio)

    def pole_modes(self) -> list[str]:
        """What each of :meth:`poles` is (:func:`airspring.model.linearize.mode_names`): ``"body"``,
        ``"air column (Helmholtz)"``, ``"thermal"``, ``"pipe flow"``..."""
        from .linearize import label_poles

        s = self._need_mass("poles")
        picked = {"body": self._body(), "air column (Helmholtz)": self._helmholtz()}
        return label_poles(self.poles(), picked, s.A, s.state_names, s.basis, s.scales)

    @property
    def natural_frequency(self) -> float | None:
        """|s| / (2 pi) of the body mode [Hz] (picked by participation, never another mode's
        frequency); None if overdamped or without mass."""
        return self._f(self._body())

    @property
    def damping_ratio(self) -> float | None:
        """-Re(s) / |s| of the body mode [-]; None if overdamped or without mass."""
        return self._xi(self._body())

    @property
    def helmholtz_frequency(self) -> float | None:
        """|s| / (2 pi) of the pipe's air-column (Helmholtz) mode [Hz]; None if the laws have none."""
        return self._f(self._helmholtz())

    @property
    def helmholtz_damping_ratio(self) -> float | None:
        """-Re(s) / |s| of the Helmholtz mode [-]; None if the laws have none."""
        return self._xi(self._helmholtz())

    # -- state space ------------------------------------------------------------------------------
    def system(self, rig: str = "mass") -> LinearSystem:
        """The core's linearization on ``rig`` (reduced, scaled coordinates)."""
        if rig == "mass":
            return self._need_mass("the mass-rig state space")
        if rig == "stiffness":
            return self.stiffness_system
        raise InputError(f"rig = {rig!r}: must be 'mass' or 'stiffness'")

    def state_space(self, rig: str = "mass"):
        """(A, B, C, D): input y [m] and output x [m] (mass rig), or input z - z0 [m] and output
        -F [N] (stiffness rig); states: the core's, reduced and scaled (:class:`LinearSystem`)."""
        s = self.system(rig)
        return s.A, s.B, s.C, s.D

    def to_lti(self, rig: str = "mass"):
        """The model as a :class:`scipy.signal.StateSpace` system (see :meth:`state_space`)."""
        return self.system(rig).to_lti()

    def outputs(self, names, rig: str = "mass") -> tuple[np.ndarray, np.ndarray]:
        """Output rows ``(C, D)`` of the core's signals ``names`` (:func:`signal_rows`)."""
        return signal_rows(self.suspension, self.system(rig), names)

    # -- output -----------------------------------------------------------------------------------
    # -- the result protocol: one pipe's :class:`~airspring.model.linear_result.LinearResult` --
    def to_dict(self) -> dict:
        """The one JSON shape (:meth:`LinearResult.to_dict <airspring.model.linear_result.LinearResult.to_dict>`)."""
        from .linear_result import single

        return single(self).to_dict()

    def to_csv(self, path) -> None:
        """One row of quantities (:meth:`LinearResult.to_csv <airspring.model.linear_result.LinearResult.to_csv>`)."""
        from .linear_result import single

        single(self).to_csv(path)

    def table(self) -> str:
        """The quantities as text (:meth:`LinearResult.table <airspring.model.linear_result.LinearResult.table>`)."""
        from .linear_result import single

        return single(self).table()

    def plot(self, path=None, *, title=None):
        """The linear X/Y (:func:`airspring.plotting.runs.plot_linear`)."""
        from .linear_result import single

        return single(self).plot(path, title=title)

    def quantities(self) -> dict:
        """The keys of :meth:`LinearModel.to_dict` (None where undefined) and the Helmholtz mode."""
        def opt(x):
            return None if x is None or not math.isfinite(x) else float(x)

        poles = None if self.mass is None else [[float(p.real), float(p.imag)] for p in self.poles()]
        return {
            "pipe": self.name, "K_AS": self.K_AS, "K_VS": None, "K_VSR": None, "K_S": self.K_S, "K": self.K,
            "W": None, "theta": None if self.closed else self.theta, "epsilon": None,
            "omega_s": opt(self.omega_s), "omega": None if self.closed else opt(self.omega),
            "f_n": opt(self.natural_frequency), "damping_ratio": opt(self.damping_ratio),
            "f_transition": opt(self.transition_frequency),
            "transmissibility_at_transition": opt(self.transmissibility_at_transition),
            "poles": poles, "pole_modes": None if self.mass is None else self.pole_modes(),
            "helmholtz_frequency": opt(self.helmholtz_frequency),
            "helmholtz_damping_ratio": opt(self.helmholtz_damping_ratio),
            "model": "general",
        }

    def _need_mass(self, what: str) -> LinearSystem:
        if self.mass_system is None:
            raise InputError(f"{what} needs a sprung mass: load.mass is not set (stiffness rig)")
        return self.mass_system
