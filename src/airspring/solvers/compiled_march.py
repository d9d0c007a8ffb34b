"""The compiled marching engine: SUNDIALS CVODE (BDF, dense direct solver, scikit-sundae) over the
model core's compiled right-hand side and Jacobian (:mod:`airspring.model.compiled`).

Chosen by measurement on the bus spring's 10 mm step (benchmarks/results.md, case 8): the same
equations as the Python core, the same exact air balance, the same restarts at the excitation's
breakpoints and the same stop when a spring height leaves the physical range (a CVODE root of
``min(z - lo, hi - z)``) as the scipy engine of :func:`airspring.solvers.simulate.march`. Each
design is integrated alone at the given tolerances (the scipy engine's batch shrinks them by
sqrt(B) to reach the same per-design error). ``steps`` are the states at which CVODE evaluated
the stroke-limit root function (every internal step, and the points of any root search), so the
validity checks of ``make_result`` see the run between output samples as on the scipy engine (for
one design; a batch's steps, on their own time grids, are not kept).
"""

from __future__ import annotations

import math

import numpy as np

from ..signals.excitation import Sine, Step

__all__ = ["march_compiled", "scalar_input", "pack_input"]


def pack_input(ex, uses_rate: bool = True):
    """The excitation ``ex`` packed for the compiled kernel (:func:`airspring.model.assembly.excitation`,
    which gives the layout), or None when it has no compiled form (it is then evaluated in Python).

    Compiled: a :class:`~airspring.signals.excitation.Step` (ideal or ramped), a
    :class:`~airspring.signals.excitation.Sine`, and a :class:`~airspring.signals.road.RoadExcitation`
    interpolated by a spline (``"cubic"``, ``"quintic"``: its piecewise polynomial's breaks and
    coefficients). Exact classes only (a subclass may change the equations). The segment's
    clamp ``X[1], X[2]`` is set per segment by the caller.
    """
    from ..model import assembly as a
    from ..signals.road import RoadExcitation

    head = [0.0, -math.inf, math.inf, 1.0 if uses_rate else 0.0]
    if type(ex) is Step:
        if ex.rise_time == 0.0:
            return None  # constant between its breakpoints: packed per segment by the caller
        return np.array([a.INPUT_RAMP] + head[1:] + [float(ex.size), float(ex.time), float(ex.rise_time)])
    if type(ex) is Sine:
        w = 2 * np.pi * ex.frequency
        return np.array([a.INPUT_SINE] + head[1:] + [float(ex.amplitude), float(w), float(ex.phase)])
    if type(ex) is RoadExcitation and ex._spline is not None:
        sp, prof = ex._spline, ex.profile
        m, k = sp.breaks.size, sp.coeffs.shape[0] - 1
        return np.concatenate([[a.INPUT_SPLINE] + head[1:] + [float(ex.duration), float(ex.speed), float(prof.x[0]),
                                                              float(prof.height[0]), float(m), float(k)],
                               sp.breaks, sp.coeffs.T.ravel(), sp.slope_coeffs.T.ravel()]).astype(float)
    return a.pack_signal(ex, uses_rate)  # a stepped sine, chirp, run-up-down or bump; else None


def scalar_input(ex):
    """``(e(t), edot(t, lo, hi), constant)`` of an excitation: fast functions of a float time [s]
    (Python arithmetic for a step; the excitation's own methods for the others) and whether the
    input is constant between breakpoints (an ideal step)."""
    if isinstance(ex, Step):
        size, t0, rise = float(ex.size), float(ex.time), float(ex.rise_time)
        if rise == 0.0:
            return (lambda t: size if t >= t0 else 0.0), (lambda t, lo, hi: 0.0), True
        slope = size / rise
        return ((lambda t: size * min(max((t - t0) / rise, 0.0), 1.0)),
                (lambda t, lo, hi: slope if t0 <= t < t0 + rise else 0.0), False)
    return (lambda t: float(ex(t))), ex.rate, False


#: CVODE's tolerances are this factor of the options' rtol/atol: its variable-order BDF (order
#: <= 5) controls the local error more loosely than scipy's Radau IIA (order 5) at the same rtol
#: (on the bus step at rtol 1e-8: 1.8e-8 against 4e-10 from an rtol-1e-10 reference), so the
#: compiled engine is held to at least the reference engine's accuracy for the same options.
CVODE_TIGHTEN = 0.01


def march_compiled(core, excitations, t_span, u0, *, options, t_eval, outside, failed):
    """:func:`~airspring.solvers.simulate.march` on the compiled engine (same arguments and
    returns; ``outside(k, z, t)`` and ``failed(when, why)`` build its errors)."""
    from sksundae.cvode import CVODE

    from ..model.compiled import CompiledModel

    B, n = core.B, core.n
    t0, t1 = map(float, t_span)
    bps = sorted({t0, t1, *[p for ex in excitations for p in ex.breakpoints(t0, t1)]})
    t_eval = None if t_eval is None else np.asarray(t_eval, float)
    lo_all, hi_all = core.height_limits
    atol_all = options.atol * core.scales()
    uses_rate = core.uses_input_rate
    outs_t, outs_U, u_end = None, [], np.empty((B, n))
    step_t, step_y = [], []
    nfev = 0
    for k in range(B):
        one = core.take(np.array([k]))
        cm = CompiledModel(one)
        P, kern, height = cm.P, cm.evaluate_kernel, cm.height_kernel
        kern_at, height_at = cm.module.evaluate_at, cm.module.height_at
        ex = excitations[k]
        e_of, ed_of, constant = scalar_input(ex)
        X = pack_input(ex, uses_rate)
        z0 = float(one.rig.z0[0])
        rig_kind = one.rig.name
        lo, hi = float(lo_all[k]), float(hi_all[k])
        max_step = options.max_step or ex.max_step()
        buf, ebuf, rates_tmp, Jbuf = np.empty(n), np.empty(n), np.empty(n), np.zeros((n, n + 2))
        y = np.asarray(u0, float)[k].copy()
        ts, Us = [], []
        for a, b in zip(bps[:-1], bps[1:]):
            if b <= a:
                continue
            d = 1e-10 * (b - a)
            ca, cb = a + d, b - d

            Xs = None  # the excitation in compiled form over this segment, if it has one
            if constant:  # the input and its rate (0) are the same over the whole segment
                e_c = e_of(0.5 * (ca + cb))
                Xs = np.array([0.0, ca, cb, 0.0, e_c])

                def inputs(t, _e=e_c):
                    return _e, 0.0
            elif uses_rate:
                def inputs(t, _a=ca, _b=cb):
                    tt = min(max(t, _a), _b)
                    return e_of(tt), ed_of(tt, _a, _b)
            else:
                def inputs(t, _a=ca, _b=cb):
                    return e_of(min(max(t, _a), _b)), 0.0

            if Xs is None and X is not None:
                X[1], X[2] = ca, cb
                Xs = X
            z = height(y, inputs(a)[0], P)
            if not lo < z < hi:
                raise outside(k, z, a)

            if Xs is not None:  # one compiled call per evaluation: the input evaluated in the kernel
                def rhs(t, yy, yp):
                    buf[:] = yy
                    kern_at(t, buf, Xs, P, yp, Jbuf, False)

                def jac(t, yy, yp, JJ):
                    buf[:] = yy
                    kern_at(t, buf, Xs, P, rates_tmp, Jbuf, True)
                    JJ[:, :] = Jbuf[:, :n]

                def event(t, yy, g):
                    ebuf[:] = yy
                    zz = height_at(t, ebuf, Xs, P)
                    g[0] = min(zz - lo, hi - zz)
                    if k == 0:  # CVODE evaluates it at every step: the states there, for the validity checks
                        step_t.append(t)
                        step_y.append(yy.copy())
            else:
                def rhs(t, yy, yp):
                    e, ed = inputs(t)
                    buf[:] = yy
                    kern(buf, e, ed, P, yp, Jbuf, False)

                def jac(t, yy, yp, JJ):
                    e, ed = inputs(t)
                    buf[:] = yy
                    kern(buf, e, ed, P, rates_tmp, Jbuf, True)
                    JJ[:, :] = Jbuf[:, :n]

                def event(t, yy, g):  # the rig's height (Rig.height), in Python floats
                    zz = (z0 + yy[0] - inputs(t)[0] if rig_kind == "mass" else z0 + yy[0] - yy[2] if rig_kind == "quarter"
                          else z0 + inputs(t)[0])
                    g[0] = min(zz - lo, hi - zz)
                    if k == 0:  # CVODE evaluates it at every step: the states there, for the validity checks
                        step_t.append(t)
                        step_y.append(yy.copy())

            event.terminal = [True]
            if t_eval is None:
                span = np.array([a, b])
            else:
                keep = t_eval[(t_eval >= a) & ((t_eval <= b) if b == t1 else (t_eval < b))]
                span = np.unique(np.concatenate([[a], keep, [b]]))
            ms = min(max_step, b - a)
            solver = CVODE(rhs, method="BDF", rtol=options.rtol * CVODE_TIGHTEN, atol=atol_all[k] * CVODE_TIGHTEN, jacfn=jac, eventsfn=event,
                           num_events=1, max_step=0.0 if not math.isfinite(ms) else ms, max_num_steps=10**7)
            try:
                with np.errstate(all="ignore"):
                    sol = solver.solve(span, y)
            except (ValueError, ZeroDivisionError, FloatingPointError, RuntimeError) as exc:
                raise failed(f"t in [{a:.6g}, {b:.6g}] s", exc) from None
            nfev += int(sol.nfev)
            if sol.status == 2 and np.size(sol.t_events):
                te = float(np.ravel(sol.t_events)[0])
                ye = np.asarray(sol.y_events, float).reshape(-1, n)[0]
                raise outside(k, height(ye.copy(), inputs(te)[0], P), te)
            if not sol.success:
                raise failed(f"t = {float(sol.t[-1]):.6g} s", sol.message)
            tt, YY = np.asarray(sol.t, float), np.asarray(sol.y, float)
            if not np.all(np.isfinite(YY)):
                raise failed(f"t <= {b:.6g} s", "the solution became non-finite")
            if t_eval is None:
                ts.append(tt)
                Us.append(YY.T)
            else:
                sel = np.isin(span[:tt.size], keep)
                ts.append(tt[sel])
                Us.append(YY[sel].T)
            y = YY[-1].copy()
        t = np.concatenate(ts) if ts else np.array([])
        if outs_t is None:
            outs_t = t
        outs_U.append(np.concatenate(Us, axis=1) if Us else np.zeros((n, 0)))
        u_end[k] = y
    U = np.stack(outs_U)
    if B == 1 and step_t:
        st, idx = np.unique(np.asarray(step_t, float), return_index=True)
        steps = (st, np.asarray(step_y, float)[idx].T[None])
    else:
        steps = (np.array([]), np.zeros((B, n, 0)))
    return outs_t, U, nfev, steps, u_end
