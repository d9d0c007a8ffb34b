"""The nonlinear model (Nieto et al. 2008, eq. 20, corrected per MODEL_NOTES 2, 4, 5).

States conserve air exactly through any input (MODEL_NOTES 5): the air masses ``m_s``, ``m_r`` of
spring and reservoir, with ``dm_s/dt = -mdot``, ``dm_r/dt = mdot``, so their sum is conserved term
by term, to rounding. A chamber's pressure is a function of its air mass and volume,
:func:`airspring.gas.chamber_pressure` (``P = m R T / V`` for the paper's isothermal n = 1): a step
of the base moves the spring's volume and its pressure follows exactly, with no air lost.

Two rigs (MODEL_NOTES 6):

* mass rig, states ``[x, v, m_s, m_r]``: sprung mass M on the spring, base displacement y(t),
  height ``z = z0 + x - y``, Newton ``M dv/dt = (P_s - p_atm) A_s(z) - M g`` (eqs. 1, 17; the
  force is algebraic in the states, so no derivative of the input is needed);
* stiffness rig, states ``[m_s, m_r]``: height driven, ``z = z0 + e(t)``; output the force
  ``F = (P_s - p_atm) A_s(z)``.

The pipe's mass flow is the flow law's (laminar: ``mdot = gamma C_r (P_s^2 - P_r^2) / (2 R T)``,
eq. 13 for the mass). A closed spring has no ``m_r`` state.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InputError, SimulationError, ValidityWarning
from ..signals.excitation import Excitation
from ..physics.gas import chamber_pressure
from ..physics.flow import (INCOMPRESSIBLE_MACH_LIMIT, LAMINAR_REYNOLDS_LIMIT, LaminarFlow, mach_number,
                   reynolds_number)
from ..model.suspension import Suspension

__all__ = ["NonlinearModel", "SimulationResult", "simulate", "SolverOptions"]

RIGS = ("mass", "stiffness")


@dataclass(frozen=True)
class SolverOptions:
    """Options of the time integration.

    Parameters
    ----------
    method : str
        A stiff-capable :func:`scipy.integrate.solve_ivp` method ("Radau", "BDF", "LSODA").
    rtol : float
        Relative tolerance [-].
    atol : float
        Absolute tolerance relative to each state's scale [-] (scales: 1 mm, 1 mm * omega_ref,
        and the static air mass of each chamber).
    max_step : float or None
        Largest step [s]; None: from the excitation.
    """

    method: str = "Radau"
    rtol: float = 1e-8
    atol: float = 1e-10
    max_step: float | None = None

    def __post_init__(self) -> None:
        if self.method not in ("Radau", "BDF", "LSODA"):
            raise InputError(f"method = {self.method!r}: must be a stiff solver, one of Radau, BDF, LSODA")
        if not 0 < self.rtol < 1:
            raise InputError(f"rtol = {self.rtol!r}: must be in (0, 1)")
        if not 0 < self.atol < 1:
            raise InputError(f"atol = {self.atol!r}: must be in (0, 1)")


class NonlinearModel:
    """Right-hand side, Jacobian and outputs of the nonlinear model for one single-pipe suspension.

    Parameters
    ----------
    suspension : Suspension
        A single pipe or a closed spring.
    rig : {"mass", "stiffness"}
        Mass rig (needs ``load.mass``) or stiffness rig (any mass is ignored).
    """

    def __init__(self, suspension: Suspension, rig: str = "mass") -> None:
        if rig not in RIGS:
            raise InputError(f"rig = {rig!r}: must be 'mass' or 'stiffness'")
        if rig == "mass" and suspension.mass is None:
            raise InputError("the mass rig needs a sprung mass: load.mass is not set")
        self.suspension = suspension
        self.rig = rig
        sp, gas = suspension.spring, suspension.gas
        self.n = gas.polytropic_index
        self.RT = gas.RT
        self.p_atm = gas.atmospheric_pressure
        self.P0 = suspension.static_pressure
        self.z0 = sp.height
        self.spring = sp
        self.closed = suspension.is_closed
        self.Vr = 0.0 if self.closed else suspension.reservoir.volume
        self.flow = None if self.closed else LaminarFlow(suspension.restriction, gas.gamma, gas.RT)
        self.M = suspension.mass if rig == "mass" else None
        self.g = suspension.load.gravity
        # static air masses [kg]
        self.ms0 = self.P0 * sp.volume / self.RT
        self.mr0 = self.P0 * self.Vr / self.RT if not self.closed else 0.0
        self._linear_laws = sp.table is None
        # names of the state vector
        chambers = ["m_s"] if self.closed else ["m_s", "m_r"]
        self.state_names = (["x", "v"] if rig == "mass" else []) + chambers
        self._iq = 2 if rig == "mass" else 0

    # -- spring laws (fast scalar path for linear laws) ------------------------------------
    def _laws(self, z):
        sp = self.spring
        if self._linear_laws:
            dz = z - self.z0
            return (sp.area + sp.area_slope * dz, sp.area_slope,
                    sp.volume + sp.volume_slope * dz, sp.volume_slope)
        return (float(sp.table.area_at(z)), float(sp.table.area_at(z, 1)),
                float(sp.table.volume_at(z)), float(sp.table.volume_at(z, 1)))

    # -- states ---------------------------------------------------------------------------
    def equilibrium(self) -> np.ndarray:
        """The static equilibrium state (x = 0, v = 0, static pressures at z0)."""
        u = [0.0, 0.0] if self.rig == "mass" else []
        u.append(self.ms0)
        if not self.closed:
            u.append(self.mr0)
        return np.array(u, float)

    def scales(self) -> np.ndarray:
        """Typical magnitude of each state, for absolute tolerances."""
        sc = []
        if self.rig == "mass":
            w = math.sqrt(max(self.suspension.static_pressure * self.spring.volume_slope
                              * self.spring.area / self.spring.volume, 1.0) / self.M)
            sc += [1e-3, 1e-3 * w]
        sc.append(self.ms0)
        if not self.closed:
            sc.append(self.mr0)
        return np.array(sc)

    def height_from(self, u, e: float) -> float:
        """Spring height z [m] from state u and excitation value e [m]."""
        if self.rig == "mass":
            return self.z0 + u[0] - e
        return self.z0 + e

    # -- dynamics -------------------------------------------------------------------------
    def rhs(self, t: float, u: np.ndarray, e: float) -> np.ndarray:
        """du/dt at time t [s], state u, excitation value e [m] (y or z - z0)."""
        n, iq = self.n, self._iq
        z = self.z0 + u[0] - e if self.rig == "mass" else self.z0 + e
        A, dA, V, dV = self._laws(z)
        Ps = chamber_pressure(u[iq], V, self.P0, self.RT, n)
        out = np.empty_like(u)
        if self.rig == "mass":
            out[0] = u[1]
            out[1] = ((Ps - self.p_atm) * A) / self.M - self.g
        if self.closed:
            out[iq] = 0.0
            return out
        Pr = chamber_pressure(u[iq + 1], self.Vr, self.P0, self.RT, n)
        mdot = self.flow.mass_flow(Ps, Pr)
        out[iq] = -mdot
        out[iq + 1] = mdot
        return out

    def jac(self, t: float, u: np.ndarray, e: float) -> np.ndarray:
        """Jacobian d(du/dt)/du."""
        n, iq = self.n, self._iq
        z = self.z0 + u[0] - e if self.rig == "mass" else self.z0 + e
        A, dA, V, dV = self._laws(z)
        Ps = chamber_pressure(u[iq], V, self.P0, self.RT, n)
        dPs_dx = -n * Ps * dV / V  # dP_s/dz at fixed mass
        dPs_dm = n * Ps / u[iq]
        m = len(u)
        J = np.zeros((m, m))
        if self.rig == "mass":
            J[0, 1] = 1.0
            J[1, 0] = (dPs_dx * A + (Ps - self.p_atm) * dA) / self.M
            J[1, iq] = dPs_dm * A / self.M
        if self.closed:
            return J
        Pr = chamber_pressure(u[iq + 1], self.Vr, self.P0, self.RT, n)
        dPr_dm = n * Pr / u[iq + 1]
        dm_dPs, dm_dPr = self.flow.derivatives(Ps, Pr)
        if self.rig == "mass":
            J[iq, 0] = -dm_dPs * dPs_dx
            J[iq + 1, 0] = dm_dPs * dPs_dx
        J[iq, iq] = -dm_dPs * dPs_dm
        J[iq, iq + 1] = -dm_dPr * dPr_dm
        J[iq + 1, iq] = dm_dPs * dPs_dm
        J[iq + 1, iq + 1] = dm_dPr * dPr_dm
        return J

    # -- outputs ---------------------------------------------------------------------------
    def outputs(self, t: np.ndarray, U: np.ndarray, excitation: Excitation) -> dict:
        """Physical signals along a trajectory (U has shape (n_states, n_times))."""
        n, iq = self.n, self._iq
        e = excitation(t)
        sp = self.spring
        if self.rig == "mass":
            x, v = U[0], U[1]
            z = self.z0 + x - e
            y = e
        else:
            x = v = None
            z = self.z0 + e
            y = None
        A = sp.area_at(z)
        V = sp.volume_at(z)
        Ps = chamber_pressure(U[iq], V, self.P0, self.RT, n)
        force = (Ps - self.p_atm) * A
        if self.closed:
            Pr = np.full_like(Ps, np.nan)
            air = U[iq].copy()
        else:
            Pr = chamber_pressure(U[iq + 1], self.Vr, self.P0, self.RT, n)
            air = U[iq] + U[iq + 1]
        mdot, re, ma = pipe_flow_numbers(self.suspension, Ps, Pr)
        return {"x": x, "v": v, "y": y, "z": z, "ps": Ps, "pr": Pr, "force": force,
                "mass_flow": mdot, "reynolds": re, "mach": ma, "air_mass": air}


@dataclass
class SimulationResult:
    """A time history of the nonlinear model.

    Attributes
    ----------
    t : ndarray
        Time [s].
    x, v : ndarray or None
        Absolute displacement [m] and velocity [m/s] of the mass (mass rig only).
    y : ndarray or None
        Base displacement [m] (mass rig).
    z : ndarray
        Spring height [m].
    ps, pr : ndarray
        Absolute pressures in spring and reservoir [Pa] (pr NaN for a closed spring).
    force : ndarray
        Spring force on its ends ``(P_s - p_atm) A_s`` [N].
    mass_flow : ndarray
        Mass flow spring -> reservoir [kg/s].
    reynolds, mach : ndarray or None
        Pipe Reynolds and Mach numbers; None when the pipe's diameter is unknown.
    air_mass : ndarray
        Total air mass [kg], conserved.
    states : ndarray
        Raw states (n_states, n_times).
    success : bool
    message : str
    nfev : int
        Right-hand-side evaluations.
    rig, name : str
    notes : list of str
        Validity notes (laminar flow, stroke), also issued as :class:`ValidityWarning`.
    """

    t: np.ndarray
    x: np.ndarray | None
    v: np.ndarray | None
    y: np.ndarray | None
    z: np.ndarray
    ps: np.ndarray
    pr: np.ndarray
    force: np.ndarray
    mass_flow: np.ndarray
    reynolds: np.ndarray | None
    mach: np.ndarray | None
    air_mass: np.ndarray
    states: np.ndarray
    success: bool
    message: str
    nfev: int
    rig: str
    name: str
    atmospheric_pressure: float = 101325.0
    notes: list[str] = field(default_factory=list)

    def to_csv(self, path) -> None:
        """Write ``time_s, [x_m, y_m,] z_m, ps_pa, pr_pa, force_n, mass_flow_kg_s`` atomically."""
        from ..io.results import write_table

        cols = {"time_s": self.t}
        if self.x is not None:
            cols["x_m"] = self.x
            cols["y_m"] = self.y
        cols.update({"z_m": self.z, "ps_pa": self.ps, "pr_pa": self.pr, "force_n": self.force,
                     "mass_flow_kg_s": self.mass_flow})
        write_table(path, cols)

    def plot(self, path=None, *, title: str | None = None):
        """Plot displacement (or height) and gauge pressures against time; returns (fig, axes) and
        saves to ``path`` if given."""
        from ..plotting.common import plot_simulation

        return plot_simulation(self, path=path, title=title)


def validity_notes(name: str, spring, z, reynolds=None, mach=None) -> list[str]:
    """Notes where a run leaves the model's validity: laminar (Re <= 2300) and slow (Ma <= 0.3)
    pipe flow (MODEL_NOTES 4), and the spring's stroke."""
    notes = []
    if reynolds is not None and np.size(reynolds):
        re_max = float(np.nanmax(reynolds))
        if re_max > LAMINAR_REYNOLDS_LIMIT:
            notes.append(f"pipe flow leaves the laminar model: Reynolds number up to {re_max:.0f} "
                         f"(> {LAMINAR_REYNOLDS_LIMIT:.0f}) in run {name!r}")
    if mach is not None and np.size(mach):
        ma_max = float(np.nanmax(mach))
        if ma_max > INCOMPRESSIBLE_MACH_LIMIT:
            notes.append(f"pipe flow leaves the incompressible model: Mach number up to {ma_max:.3f} "
                         f"(> {INCOMPRESSIBLE_MACH_LIMIT}) in run {name!r}")
    lo, hi = spring.stroke
    zmin, zmax = float(np.min(z)), float(np.max(z))
    if zmin < lo or zmax > hi:
        notes.append(f"spring height leaves the stroke: z from {zmin * 1e3:.2f} mm to {zmax * 1e3:.2f} mm, "
                     f"stroke is [{lo * 1e3:.1f} mm, {hi * 1e3:.1f} mm] in run {name!r}")
    return notes


def pipe_flow_numbers(suspension: Suspension, ps, pr):
    """Mass flow [kg/s], Reynolds and Mach numbers of the pipe flow for absolute pressures ps, pr;
    Reynolds and Mach are None when the pipe's diameter is unknown (or no pipe)."""
    pipe = suspension.pipe
    if pipe is None:
        return np.zeros_like(ps), None, None
    gas = suspension.gas
    mdot = LaminarFlow(suspension.restriction, gas.gamma, gas.RT).mass_flow(ps, pr)
    if pipe.diameter is None:
        return mdot, None, None
    re = reynolds_number(mdot, pipe.diameter, gas.mu)
    ma = mach_number(mdot, pipe.diameter, 0.5 * (ps + pr), gas.RT, gas.gamma)
    return mdot, re, ma


def integrate(model: NonlinearModel, excitation: Excitation, t_span: tuple[float, float], u0,
              *, options: SolverOptions = SolverOptions(), t_eval=None):
    """Integrate ``model`` from state ``u0`` over ``t_span`` [s], restarting at every breakpoint
    of the excitation.

    Returns ``(t, U, nfev, steps, u_end)``: the states U (n_states, n_t) at ``t_eval`` (or at the
    solver's steps), the right-hand-side evaluations, ``steps = (t_steps, U_steps)`` the states at
    every step the solver took (for validity checks between output samples), and the final state.

    Raises
    ------
    SimulationError
        If the solver fails, the solution becomes non-finite, or the spring height leaves the
        physical range of the spring laws (at a crossing, or at once after a jump of the input).
    """
    t0, t1 = map(float, t_span)
    bps = [t0] + list(excitation.breakpoints(t0, t1)) + [t1]
    scales = model.scales()
    atol = options.atol * scales
    max_step = options.max_step or excitation.max_step()
    lo_phys, hi_phys = model.spring.physical_range
    margin = 1e-6

    def outside(z, t):
        return SimulationError(
            f"spring height z = {z * 1e3:.2f} mm at t = {t:.4g} s left the physical range of the "
            f"spring laws [{lo_phys * 1e3:.2f} mm, {hi_phys * 1e3:.2f} mm] (volume or area would be <= 0); "
            "reduce the excitation or widen the characterization"
        )

    ts, Us, st, Ust = [], [], [], []
    nfev = 0
    u = np.asarray(u0, float)
    t_eval = None if t_eval is None else np.asarray(t_eval, float)
    for a, b in zip(bps[:-1], bps[1:]):
        if b <= a:
            continue
        # inside a segment the excitation is smooth: evaluate it strictly inside, so that a jump
        # at a breakpoint is never smeared into the neighbouring segment
        d = 1e-10 * (b - a)
        lo_t, hi_t = a + d, b - d

        def ex(t, _lo=lo_t, _hi=hi_t):
            return float(excitation(min(max(t, _lo), _hi)))

        z_start = model.height_from(u, ex(a))
        if not (lo_phys + margin < z_start < hi_phys - margin):
            raise outside(z_start, a)

        def f(t, uu):
            return model.rhs(t, uu, ex(t))

        def jac(t, uu):
            return model.jac(t, uu, ex(t))

        def ev_low(t, uu):
            return model.height_from(uu, ex(t)) - (lo_phys + margin)

        def ev_high(t, uu):
            return (hi_phys - margin) - model.height_from(uu, ex(t))

        ev_low.terminal = ev_high.terminal = True
        events = [ev_low] + ([ev_high] if math.isfinite(hi_phys) else [])
        try:
            sol = solve_ivp(f, (a, b), u, method=options.method, rtol=options.rtol, atol=atol,
                            max_step=min(max_step, b - a), events=events, dense_output=True, jac=jac)
        except (ValueError, ZeroDivisionError, FloatingPointError) as exc:
            raise SimulationError(f"the solver failed at t in [{a:.6g}, {b:.6g}] s: {exc}") from None
        nfev += sol.nfev
        if sol.status == 1:
            te = float(np.concatenate([e for e in sol.t_events if len(e)])[0])
            ue = np.concatenate([e for e in sol.y_events if len(e)])[0]
            raise outside(float(model.height_from(ue, ex(te))), te)
        if not sol.success:
            raise SimulationError(f"the solver failed at t = {sol.t[-1]:.6g} s: {sol.message}")
        if not np.all(np.isfinite(sol.y)):
            raise SimulationError(f"the solution became non-finite before t = {b:.6g} s")
        u = sol.y[:, -1].copy()
        st.append(sol.t)
        Ust.append(sol.y)
        if t_eval is not None:
            last = b == t1
            keep = t_eval[(t_eval >= a) & ((t_eval <= b) if last else (t_eval < b))]
            if keep.size:
                ts.append(keep)
                Us.append(np.atleast_2d(sol.sol(keep)).reshape(len(u), -1))
        else:
            ts.append(sol.t)
            Us.append(sol.y)
    t = np.concatenate(ts) if ts else np.array([])
    U = np.concatenate(Us, axis=1) if Us else np.zeros((len(u), 0))
    steps = (np.concatenate(st), np.concatenate(Ust, axis=1))
    return t, U, nfev, steps, u


def simulate(suspension: Suspension, excitation: Excitation, duration: float, *,
             rig: str = "mass", t_eval=None, n_points: int = 2001, initial_state=None,
             options: SolverOptions = SolverOptions(), warn: bool = True) -> SimulationResult:
    """Simulate the nonlinear model from static equilibrium.

    Parameters
    ----------
    suspension : Suspension
        A single-pipe suspension or closed spring.
    excitation : Excitation
        Base displacement y(t) [m] (mass rig) or height change z(t) - z0 [m] (stiffness rig).
    duration : float
        Simulated time [s], from t = 0.
    rig : {"mass", "stiffness"}
    t_eval : array_like, optional
        Output times [s]; default ``n_points`` uniform points.
    initial_state : array_like, optional
        Start state (default: static equilibrium).
    options : SolverOptions
    warn : bool
        Issue :class:`ValidityWarning` when the run leaves laminar flow or the stroke.

    Returns
    -------
    SimulationResult
    """
    if not (isinstance(duration, numbers.Real) and duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration = {duration} s: must be a number > 0")
    model = NonlinearModel(suspension, rig)
    if t_eval is None:
        t_eval = np.linspace(0.0, float(duration), int(n_points))
    u0 = model.equilibrium() if initial_state is None else np.asarray(initial_state, float)
    t, U, nfev, steps, _ = integrate(model, excitation, (0.0, float(duration)), u0, options=options,
                                     t_eval=t_eval)
    return make_result(model, excitation, t, U, nfev, warn=warn, steps=steps)


def make_result(model: NonlinearModel, excitation: Excitation, t, U, nfev, *, warn=True,
                steps=None) -> SimulationResult:
    """Wrap states into a :class:`SimulationResult` and check validity, at the output times and,
    given ``steps = (t_steps, U_steps)``, at every solver step as well."""
    out = model.outputs(t, U, excitation)
    res = SimulationResult(t=t, states=U, success=True, message="ok", nfev=int(nfev), rig=model.rig,
                           name=model.suspension.name, atmospheric_pressure=model.p_atm, **out)
    z, re, ma = res.z, res.reynolds, res.mach
    if steps is not None and steps[0].size:
        o2 = model.outputs(steps[0], steps[1], excitation)
        z = np.concatenate([z, o2["z"]])
        if re is not None:
            re, ma = np.concatenate([re, o2["reynolds"]]), np.concatenate([ma, o2["mach"]])
    res.notes = validity_notes(res.name, model.spring, z, re, ma)
    if warn:
        for note in res.notes:
            warnings.warn(note, ValidityWarning, stacklevel=3)
    return res
