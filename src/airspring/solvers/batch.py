"""Batched time-domain simulation: many designs and excitations integrated together.

The right-hand side of the nonlinear model (:mod:`airspring.nonlinear`, same states and equations)
is evaluated for B designs at once with NumPy arrays, and the stacked system is integrated by one
stiff solver call with a sparse block-diagonal Jacobian. One call replaces B separate ones: the
Python overhead per step is paid once, not B times.

The solver controls the RMS of the scaled error over all 4B states; to keep each design's error
as small as when it is integrated alone, the tolerances are divided by sqrt(B).

Designs with a measured (tabulated) spring are integrated one by one with
:func:`airspring.nonlinear.simulate`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.integrate import solve_ivp

from ..errors import InputError, SimulationError
from ..signals.excitation import Excitation
from .simulate import NonlinearModel, SimulationResult, SolverOptions, make_result, simulate
from ..model.suspension import Suspension

__all__ = ["simulate_batch"]


class _Stack:
    """B mass-rig or stiffness-rig models with linear spring laws, states (B, 4) flattened:
    [x, v, m_s, m_r] (mass rig) or [m_s, m_r] (stiffness rig); a closed spring has a dummy m_r
    with no flow."""

    def __init__(self, models: list[NonlinearModel], excitations: list[Excitation]):
        self.models = models
        self.rig = models[0].rig
        self.B = len(models)
        self.m = 4 if self.rig == "mass" else 2
        col = lambda f: np.array([f(m) for m in models], float)  # noqa: E731
        sp = lambda m: m.spring  # noqa: E731
        self.z0 = col(lambda m: m.z0)
        self.A0 = col(lambda m: sp(m).area)
        self.lam = col(lambda m: sp(m).area_slope)
        self.V0 = col(lambda m: sp(m).volume)
        self.kap = col(lambda m: sp(m).volume_slope)
        self.n = col(lambda m: m.n)
        self.RT = col(lambda m: m.RT)
        self.patm = col(lambda m: m.p_atm)
        self.closed = np.array([m.closed for m in models])
        self.Vr = np.where(self.closed, 1.0, col(lambda m: m.Vr if not m.closed else 1.0))
        self.c = col(lambda m: 0.0 if m.closed else m.flow.coefficient)
        self.M = col(lambda m: m.M if m.M is not None else np.nan)
        self.P0 = col(lambda m: m.P0)
        self.g = col(lambda m: m.g)
        # distinct excitations, evaluated once each per call
        self.exc_list: list[Excitation] = []
        self.exc_index = np.empty(self.B, int)
        for b, e in enumerate(excitations):
            for k, known in enumerate(self.exc_list):
                if known is e or known == e:
                    self.exc_index[b] = k
                    break
            else:
                self.exc_list.append(e)
                self.exc_index[b] = len(self.exc_list) - 1
        self.lo = np.array([m.spring.physical_range[0] for m in models]) + 1e-6
        self.hi = np.array([m.spring.physical_range[1] for m in models]) - 1e-6
        iq = 2 if self.rig == "mass" else 0
        self.iq = iq

    def excitation(self, t, clip):
        vals = np.array([float(e(min(max(t, clip[0]), clip[1]))) for e in self.exc_list])
        return vals[self.exc_index]

    def unpack(self, y, e):
        U = y.reshape(self.B, self.m)
        if self.rig == "mass":
            z = self.z0 + U[:, 0] - e
        else:
            z = self.z0 + e
        return U, z

    def rhs(self, t, y, clip):
        e = self.excitation(t, clip)
        U, z = self.unpack(y, e)
        dz = z - self.z0
        A = self.A0 + self.lam * dz
        V = self.V0 + self.kap * dz
        iq = self.iq
        Ps = self.pressure(U[:, iq], V)
        Pr = self.pressure(U[:, iq + 1], self.Vr)
        mdot = self.c * (Ps * Ps - Pr * Pr)
        out = np.empty_like(U)
        if self.rig == "mass":
            out[:, 0] = U[:, 1]
            out[:, 1] = (Ps - self.patm) * A / self.M - self.g
        out[:, iq] = -mdot
        out[:, iq + 1] = mdot
        return out.ravel()

    def pressure(self, m, V):
        """:func:`airspring.gas.chamber_pressure`, vectorised over designs with their own n."""
        return self.P0 * (m * self.RT / (self.P0 * V)) ** self.n

    def jac(self, t, y, clip):
        e = self.excitation(t, clip)
        U, z = self.unpack(y, e)
        dz = z - self.z0
        A = self.A0 + self.lam * dz
        V = self.V0 + self.kap * dz
        iq, n = self.iq, self.n
        Ps = self.pressure(U[:, iq], V)
        Pr = self.pressure(U[:, iq + 1], self.Vr)
        dPs_dx = -n * Ps * self.kap / V
        dPs_dm = n * Ps / U[:, iq]
        dPr_dm = n * Pr / U[:, iq + 1]
        dm_dPs, dm_dPr = 2 * self.c * Ps, -2 * self.c * Pr
        m = self.m
        J = np.zeros((self.B, m, m))
        if self.rig == "mass":
            J[:, 0, 1] = 1.0
            J[:, 1, 0] = (dPs_dx * A + (Ps - self.patm) * self.lam) / self.M
            J[:, 1, iq] = dPs_dm * A / self.M
            J[:, iq, 0] = -dm_dPs * dPs_dx
            J[:, iq + 1, 0] = dm_dPs * dPs_dx
        J[:, iq, iq] = -dm_dPs * dPs_dm
        J[:, iq, iq + 1] = -dm_dPr * dPr_dm
        J[:, iq + 1, iq] = dm_dPs * dPs_dm
        J[:, iq + 1, iq + 1] = dm_dPr * dPr_dm
        if self.B <= 16:  # small: a dense LU is cheaper than a sparse one
            out = np.zeros((self.B * m, self.B * m))
            for b in range(self.B):
                out[b * m:(b + 1) * m, b * m:(b + 1) * m] = J[b]
            return out
        return sparse.block_diag(list(J), format="csc")

    def heights(self, t, y, clip):
        e = self.excitation(t, clip)
        return self.unpack(y, e)[1]


def simulate_batch(suspensions: list[Suspension], excitations, duration: float, *, rig: str = "mass",
                   t_eval=None, n_points: int = 2001, options: SolverOptions = SolverOptions(),
                   warn: bool = True) -> list[SimulationResult]:
    """Simulate several designs (and/or excitations) together, each from its static equilibrium.

    Parameters
    ----------
    suspensions : list of Suspension
        Single-pipe suspensions or closed springs.
    excitations : Excitation or list of Excitation
        One for all, or one per suspension.
    duration : float
        [s].
    rig : {"mass", "stiffness"}
    t_eval : array_like, optional
        Output times [s] (default ``n_points`` uniform points).
    options : SolverOptions
        Tolerances as for one design (scaled internally by 1/sqrt(B)).
    warn : bool

    Returns
    -------
    list of SimulationResult
        In the order of ``suspensions``; the same as :func:`airspring.nonlinear.simulate` gives
        for each, to the solver's tolerance.
    """
    B = len(suspensions)
    if B == 0:
        return []
    if isinstance(excitations, Excitation):
        excitations = [excitations] * B
    excitations = list(excitations)
    if len(excitations) != B:
        raise InputError(f"{len(excitations)} excitations for {B} suspensions: give one, or one each")
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration = {duration} s: must be > 0")
    t_eval = np.linspace(0.0, float(duration), int(n_points)) if t_eval is None else np.asarray(t_eval, float)
    models = [NonlinearModel(s, rig) for s in suspensions]
    tab = [i for i, s in enumerate(suspensions) if s.spring.table is not None]
    results: list[SimulationResult | None] = [None] * B
    for i in tab:
        results[i] = simulate(suspensions[i], excitations[i], duration, rig=rig, t_eval=t_eval,
                              options=options, warn=warn)
    idx = [i for i in range(B) if i not in tab]
    if not idx:
        return results
    st = _Stack([models[i] for i in idx], [excitations[i] for i in idx])
    Bs = st.B
    y0 = np.zeros((Bs, st.m))
    for k, i in enumerate(idx):
        u = models[i].equilibrium()
        y0[k, : len(u)] = u
        if models[i].closed:
            y0[k, -1] = 1.0  # dummy reservoir state (no flow)
    scales = np.ones((Bs, st.m))
    for k, i in enumerate(idx):
        sc = models[i].scales()
        scales[k, : len(sc)] = sc
    shrink = 1.0 / math.sqrt(Bs)
    atol = (options.atol * shrink * scales).ravel()
    rtol = options.rtol * shrink
    t1 = float(duration)
    bps = sorted({0.0, t1, *[p for e in st.exc_list for p in e.breakpoints(0.0, t1)]})
    max_step = options.max_step or min(e.max_step() for e in st.exc_list)
    y = y0.ravel()
    outs = []
    steps_t, steps_y = [], []
    nfev = 0
    for a, b in zip(bps[:-1], bps[1:]):
        d = 1e-10 * (b - a)
        clip = (a + d, b - d)
        z_start = st.heights(a, y, clip)
        bad = (z_start <= st.lo) | (z_start >= st.hi)
        if np.any(bad):
            k = int(np.argmax(bad))
            raise SimulationError(_outside(suspensions[idx[k]], z_start[k], a, st, k))

        def ev(t, yy, _c=clip):
            z = st.heights(t, yy, _c)
            return float(np.min(np.minimum(z - st.lo, st.hi - z)))

        ev.terminal = True
        try:
            sol = solve_ivp(lambda t, yy: st.rhs(t, yy, clip), (a, b), y, method=options.method,
                            rtol=rtol, atol=atol, max_step=min(max_step, b - a),
                            jac=(lambda t, yy: st.jac(t, yy, clip)), events=[ev], dense_output=True)
        except (ValueError, ZeroDivisionError, FloatingPointError) as exc:
            raise SimulationError(f"the solver failed at t in [{a:.6g}, {b:.6g}] s: {exc}") from None
        nfev += sol.nfev
        if sol.status == 1:
            te = float(sol.t_events[0][0])
            z = st.heights(te, sol.y_events[0][0], clip)
            k = int(np.argmin(np.minimum(z - st.lo, st.hi - z)))
            raise SimulationError(_outside(suspensions[idx[k]], z[k], te, st, k))
        if not sol.success or not np.all(np.isfinite(sol.y)):
            raise SimulationError(f"the solver failed at t = {sol.t[-1]:.6g} s: {sol.message}")
        keep = t_eval[(t_eval >= a) & ((t_eval <= b) if b == t1 else (t_eval < b))]
        if keep.size:
            outs.append((keep, sol.sol(keep)))
        steps_t.append(sol.t)
        steps_y.append(sol.y)
        y = sol.y[:, -1].copy()
    T = np.concatenate([o[0] for o in outs])
    Y = np.concatenate([o[1] for o in outs], axis=1).reshape(Bs, st.m, -1)
    ST = np.concatenate(steps_t)
    SY = np.concatenate(steps_y, axis=1).reshape(Bs, st.m, -1)
    for k, i in enumerate(idx):
        nst = len(models[i].state_names)
        res = make_result(models[i], excitations[i], T, Y[k, :nst], nfev // Bs, warn=warn,
                          steps=(ST, SY[k, :nst]))
        results[i] = res
    return results


def _outside(s: Suspension, z: float, t: float, st: _Stack, k: int) -> str:
    return (f"pipe {s.name!r}: spring height z = {z * 1e3:.2f} mm at t = {t:.4g} s left the physical range "
            f"of the spring laws [{st.lo[k] * 1e3:.2f} mm, {st.hi[k] * 1e3:.2f} mm] (volume or area would be "
            "<= 0); reduce the excitation or widen the characterization")
