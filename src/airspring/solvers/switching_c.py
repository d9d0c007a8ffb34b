"""The switching run on the C-level CVODE engine (:func:`switch_c`): the loop of
:func:`airspring.solvers.switching._switch_compiled` with SUNDIALS calling the numba cfunc
callbacks of each valve position's assembly (:mod:`.compiled_march`, :mod:`.sundials`), no
Python per evaluation."""

from __future__ import annotations

import math

import numpy as np

from ..control.controllers import Measurement
from ..errors import SimulationError
from .simulation_result import too_close

__all__ = ["switch_c", "stop_schedule"]


def stop_schedule(t_eval, control_period: float, duration: float, bounds) -> list[tuple]:
    """The times a compiled switching loop stops at, in order, as ``(t, kind, i)``: the output
    times (kind 0, ``i`` the output's index; before a control instant at the same time), the
    control instants ``k * control_period`` (kind 1) and the excitation's breakpoints (kind 2:
    ``bounds`` without its last, the run's end)."""
    stops = [(float(te), 0, i) for i, te in enumerate(t_eval)]
    k = 1
    while k * control_period <= duration + 1e-12:
        stops.append((k * control_period, 1, 0))
        k += 1
    stops += [(b, 2, 0) for b in bounds[:-1]]
    stops.sort()
    return stops


def switch_c(lib, models, excitation, duration, controller, pos, control_period, t_eval, options, max_step, lo,
              hi, u, lower, bps, X):
    """:func:`~airspring.solvers.switching._switch_compiled` on the C-level engine: one CVODE instance per valve position
    (:class:`~airspring.solvers.compiled_march.Cvode` over the cfunc callbacks of its assembly,
    no root function: the height is checked at the stops, as on the Python-callback path),
    re-initialized from the state at a switch or a breakpoint, advanced in CV_NORMAL mode to each
    stop with the segment's stop time; the same calls, in the same order, as scikit-sundae's
    ``init_step`` and ``step`` there. ``X``: the packed excitation (None: an ideal step, its input
    packed constant per segment)."""
    from ..model.compiled import CompiledModel
    from .compiled_march import CVODE_TIGHTEN, MAX_STEPS, Cvode, flag_message, callbacks, scalar_input, user_data

    n = u.size
    cms = [CompiledModel(m.core) for m in models]
    e_of = scalar_input(excitation)[0]
    atol = options.atol * models[0].scales() * CVODE_TIGHTEN
    rtol = options.rtol * CVODE_TIGHTEN
    ms = max_step if math.isfinite(max_step) else 0.0
    tmp, Jbuf = np.empty(n), np.zeros((n, n + 2))
    steps_t, steps_u = [0.0], [u.copy()]
    bounds = sorted({b for b in bps if 0.0 < b < duration} | {duration})
    solvers: dict = {}  # position -> [Cvode, its W's excitation slice, RHS evaluations counted, W]
    nfev = 0

    def start(t0, y0, p):
        """(Re)start CVODE at t0 from y0 on position p, up to the next breakpoint."""
        t_bound = next((b for b in bounds if b > t0 + 1e-12), duration)
        d = 1e-10 * max(t_bound - t0, 1e-9)
        ca, cb_ = t0 + d, t_bound - d
        if p not in solvers:
            cb = callbacks(cms[p].module)
            W, Xw, _ = user_data(cb, n, cms[p].P, X, lo, hi)
            solvers[p] = [Cvode(lib, cb, n, W, t0, rtol, atol, roots=False), Xw, 0, W]
        sv, Xw = solvers[p][0], solvers[p][1]
        Xw[:] = 0.0
        if X is None:  # an ideal step: the input and its rate (0) constant over the segment
            Xw[:5] = [0.0, ca, cb_, 0.0, e_of(0.5 * (ca + cb_))]
        else:
            Xw[:X.size] = X
            Xw[1], Xw[2] = ca, cb_
        sv.restart(t0, np.asarray(y0, float), t_bound, ms, MAX_STEPS)
        solvers[p][2] = 0  # CVodeReInit sets CVODE's counters to 0
        return sv, Xw, t_bound

    def height(t, yy, Xw):
        return cms[pos].module.height_at(t, yy.copy(), Xw, cms[pos].P)

    stops = stop_schedule(t_eval, control_period, duration, bounds)
    U = np.empty((n, t_eval.size))
    valve = np.empty(t_eval.size, int)
    switch_times = []
    t_cur, y = 0.0, u.copy()
    try:
        solver, Xw, t_bound = start(t_cur, y, pos)
        fresh = True  # no step since the last (re)start (CVODE's first step has a least length)
        with np.errstate(all="ignore"):  # a failed trial step is the solver's to handle
            for tk, kind, i_out in stops:
                if tk > t_cur and not (fresh and too_close(t_cur, tk)):
                    flag, _ = solver.advance(min(tk, t_bound))
                    seen = solver.count("CVodeGetNumRhsEvals")
                    nfev += seen - solvers[pos][2]
                    solvers[pos][2] = seen
                    yk = solver.yv.copy()
                    ok = flag >= 0
                    # the height checked at every stop (a control instant at least), as the scipy loop at its steps
                    z_k = height(tk, yk, Xw) if ok else math.nan
                    if not ok or not (lo < z_k < hi) or not math.isfinite(float(np.sum(yk))):
                        z_k = height(t_cur, y, Xw) if math.isnan(z_k) else z_k
                        if not lo < z_k < hi:
                            raise SimulationError(f"spring height z = {z_k * 1e3:.2f} mm at t = {tk:.4g} s left the "
                                                  f"physical range of the spring laws [{lo * 1e3:.2f} mm, "
                                                  f"{hi * 1e3:.2f} mm]")
                        raise SimulationError(f"the solver failed at t in [{t_cur:.6g}, {tk:.6g}] s: "
                                              + (flag_message(flag) if not ok else "the solution became non-finite"))
                    y, t_cur, fresh = yk, tk, False
                    steps_t.append(tk)
                    steps_u.append(y)
                if kind == 0:
                    U[:, i_out] = y
                    valve[i_out] = pos
                elif kind == 1:
                    cm = cms[pos]
                    e = float(cm.module.excitation(tk, Xw)[0])  # the input in the kernel (clamped to the segment)
                    cm.module.evaluate_at(tk, y.copy(), Xw, cm.P, tmp, Jbuf, False)
                    m = Measurement(t=tk, base_displacement=e, mass_displacement=float(y[0]),
                                    mass_velocity=float(y[1]), mass_acceleration=float(tmp[1]),
                                    relative_displacement=float(y[0] - (e if lower is None else y[lower])))
                    new = int(controller.update(m))
                    if new != pos and tk < duration - 1e-12:  # (a decision at the run's end moves nothing)
                        pos = new
                        switch_times.append(tk)
                        steps_t.append(tk)
                        steps_u.append(y.copy())
                        solver, Xw, t_bound = start(tk, y, pos)
                        t_cur, fresh = tk, True
                elif tk >= t_bound - 1e-12 and tk < duration - 1e-12:  # a breakpoint: restart past it
                    solver, Xw, t_bound = start(tk, y, pos)
                    t_cur, fresh = tk, True
    finally:
        for sv in solvers.values():
            sv[0].close()
    return U, valve, switch_times, nfev, steps_t, steps_u
