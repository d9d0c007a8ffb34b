"""The compiled marching engine: SUNDIALS CVODE (BDF, dense direct solver) over the model core's
compiled right-hand side and Jacobian (:mod:`airspring.model.compiled`).

Chosen by measurement on the bus spring's 10 mm step (benchmarks/results.md, case 8): the same
equations as the Python core, the same exact air balance, the same restarts at the excitation's
breakpoints and the same stop when a spring height leaves the physical range (a CVODE root of
``min(z - lo, hi - z)``) as the scipy engine of :func:`airspring.solvers.simulate.march`. Each
design is integrated alone at the given tolerances (the scipy engine's batch shrinks them by
sqrt(B) to reach the same per-design error). ``steps`` are the states at which CVODE evaluated
the stroke-limit root function (every internal step, and the points of any root search), so the
validity checks of ``make_result`` see the run between output samples as on the scipy engine (for
one design; a batch's steps, on their own time grids, are not kept).

Two paths, the same solver and the same numbers (tests/solvers/test_cvode_c.py):

* **C level** (the default, :func:`_design_c`): SUNDIALS' own libraries (those scikit-sundae
  ships) driven through ctypes (:mod:`.sundials`), one call per output point; CVODE calls the
  right-hand side, the exact Jacobian and the root function as numba ``cfunc`` callbacks
  (:mod:`.cvode_callbacks`, over the assembly's kernels), with no Python per evaluation. The
  step record goes into a buffer in the callbacks' user data, emptied between CVode calls (of
  :data:`RECORD_CHUNK` steps each while recording).
* **scikit-sundae** (:func:`_design_sksundae`): a Python callback per evaluation; for an
  excitation without a compiled form (:func:`pack_input`), when SUNDIALS cannot be loaded through
  ctypes (:func:`engine_c` says why), or with :data:`C_LEVEL` False.
"""

from __future__ import annotations

import math

import numpy as np

from ..signals.excitation import Sine, Step
from .simulation_result import segment_outputs, segment_span, span_outputs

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
        sp = ex._spline
        m, k = sp.breaks.size, sp.coeffs.shape[0] - 1
        return np.concatenate([[a.INPUT_SPLINE] + head[1:] + [float(ex.duration), float(ex.speed), ex.start,
                                                              ex.start_height, float(m), float(k)],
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


#: The C-level engine (cfunc callbacks called by SUNDIALS) where it serves the run; False: every
#: run through scikit-sundae's Python callbacks (the engine before it, kept for excitations
#: without a compiled form and for comparison).
C_LEVEL = True



def march_compiled(core, excitations, t_span, u0, *, options, t_eval, outside, failed):
    """:func:`~airspring.solvers.simulate.march` on the compiled engine (same arguments and
    returns; ``outside(k, z, t)`` and ``failed(when, why)`` build its errors).

    Each design runs on the C-level engine (:func:`engine_c`) when its excitation has a compiled
    form (:func:`pack_input`, or an ideal step) and SUNDIALS loads through ctypes, else through
    scikit-sundae's Python callbacks (:func:`_design_sksundae`); both give the same numbers."""
    from ..model.compiled import CompiledModel

    B, n = core.B, core.n
    t0, t1 = map(float, t_span)
    bps = sorted({t0, t1, *[p for ex in excitations for p in ex.breakpoints(t0, t1)]})
    t_eval = None if t_eval is None else np.asarray(t_eval, float)
    lo_all, hi_all = core.height_limits
    atol_all = options.atol * core.scales()
    uses_rate = core.uses_input_rate
    lib = engine_c()[0] if C_LEVEL else None
    outs_t, outs_U, u_end = None, [], np.empty((B, n))
    steps = (np.array([]), np.zeros((B, n, 0)))
    nfev = 0
    for k in range(B):
        one = core.take(np.array([k]))
        cm = CompiledModel(one)
        ex = excitations[k]
        e_of, ed_of, constant = scalar_input(ex)
        X = pack_input(ex, uses_rate)
        lo, hi = float(lo_all[k]), float(hi_all[k])
        max_step = options.max_step or ex.max_step()
        y = np.asarray(u0, float)[k].copy()
        rtol, atol = options.rtol * CVODE_TIGHTEN, atol_all[k] * CVODE_TIGHTEN
        if lib is not None and (constant or X is not None):
            t, Uk, yk, nf, (st, sy) = _design_c(
                lib, cm, X, constant, e_of, bps, t_eval, y, lo=lo, hi=hi, rtol=rtol, atol=atol,
                max_step=max_step, record=B == 1, outside=lambda z, t, _k=k: outside(_k, z, t), failed=failed)
        else:
            t, Uk, yk, nf, (st, sy) = _design_sksundae(
                one, cm, k, ex, X, (e_of, ed_of, constant), bps, t_eval, y, lo=lo, hi=hi, rtol=rtol, atol=atol,
                max_step=max_step, uses_rate=uses_rate, record=B == 1, outside=outside, failed=failed)
        nfev += nf
        if outs_t is None:
            outs_t = t
        outs_U.append(Uk)
        u_end[k] = yk
        if B == 1 and st.size:
            st, idx = np.unique(st, return_index=True)
            steps = (st, sy[idx].T[None])
    return outs_t, np.stack(outs_U), nfev, steps, u_end


def _design_sksundae(one, cm, k, ex, X, scalar, bps, t_eval, y, *, lo, hi, rtol, atol, max_step, uses_rate,
                     record, outside, failed):
    """One design through scikit-sundae (a Python callback per evaluation):
    ``(t, U (n, T), y_end, nfev, (step_t, step_U))``."""
    from sksundae.cvode import CVODE

    n = cm.n
    P, kern, height = cm.P, cm.evaluate_kernel, cm.height_kernel
    kern_at, height_at = cm.module.evaluate_at, cm.module.height_at
    e_of, ed_of, constant = scalar
    z0 = float(one.rig.z0[0])
    deflection = one.rig.deflection  # z - z0 from the states and the input
    t1 = bps[-1]
    step_t, step_y = [], []
    nfev = 0
    buf, ebuf, rates_tmp, Jbuf = np.empty(n), np.empty(n), np.empty(n), np.zeros((n, n + 2))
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
        keep = np.array([a, b]) if t_eval is None else segment_outputs(t_eval, a, b, t1)
        span = segment_span(keep, a, b)
        if span.size == 1:  # b within rounding of a (CV_TOO_CLOSE): the state at b is a's
            t_k, Y_k = span_outputs(keep, a, [a], y[None])
            ts.append(t_k)
            Us.append(Y_k.T)
            continue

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
                if record:  # CVODE evaluates it at every step: the states there, for the validity checks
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
                zz = z0 + deflection(yy, inputs(t)[0])
                g[0] = min(zz - lo, hi - zz)
                if record:  # CVODE evaluates it at every step: the states there, for the validity checks
                    step_t.append(t)
                    step_y.append(yy.copy())

        event.terminal = [True]
        ms = min(max_step, b - a)
        solver = CVODE(rhs, method="BDF", rtol=rtol, atol=atol, jacfn=jac, eventsfn=event,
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
            # the requested times (CVODE may return a time within roundoff of one, e.g. at tstop);
            # for two times every step was returned
            # (an output within rounding after a: a's state, see segment_span)
            t_k, Y_k = span_outputs(keep, a, span[:tt.size] if span.size > 2 else tt, YY)
            ts.append(t_k)
            Us.append(Y_k.T)
        y = YY[-1].copy()
    t = np.concatenate(ts) if ts else np.array([])
    U = np.concatenate(Us, axis=1) if Us else np.zeros((n, 0))
    if step_t:
        return t, U, y, nfev, (np.asarray(step_t, float), np.asarray(step_y, float))
    return t, U, y, nfev, (np.array([]), np.zeros((0, n)))


#: The most internal steps of one segment between breakpoints (CVODE's ``mxstep``; the step
#: record's runs count them over CVode calls of :data:`RECORD_CHUNK` steps each).
MAX_STEPS = 10**7
#: Steps per CVode call while the steps are recorded (the record, of ``4 RECORD_SPARE`` rows, is
#: emptied between calls when fewer than ``RECORD_SPARE`` rows are left: one call's steps and the
#: points of a root search).
RECORD_CHUNK = 1000
RECORD_SPARE = RECORD_CHUNK + 1000


def engine_c():
    """``(lib, why)``: the SUNDIALS functions for the C-level engine (:func:`.sundials.load`), or
    None and why they cannot serve it."""
    from . import sundials

    lib = sundials.load()
    if lib is None:
        return None, sundials.WHY
    why = sundials.check(lib)
    if why:
        return None, why
    return lib, ""


_CALLBACKS: dict = {}
#: Counters of the C-level engine's runs in this process (CVODE's steps, right-hand-side and
#: Jacobian evaluations, linear-solver setups, error-test and Newton convergence failures), for
#: the benchmarks' cost per step.
STATS = {"steps": 0, "rhs": 0, "jac": 0, "setups": 0, "errfails": 0, "convfails": 0}


def callbacks(module):
    """The cfunc callbacks (a module with ``rhs``, ``jac``, ``root``, ``outputs``) for the assembly
    ``module`` (:func:`airspring.model.compiled._assembly`): a copy of :mod:`.cvode_callbacks`
    importing the kernels from ``module``, written into :func:`airspring.model.compiled.cache_dir`
    and compiled once (numba's cache). Its name hashes the callbacks' source, the assembly's and
    the kernels' sources and numba's version: numba's cache does not track the functions a cached
    one calls, so a changed assembly must give new callbacks, not the old machine code."""
    if module.__name__ in _CALLBACKS:
        return _CALLBACKS[module.__name__]
    from ..model.compiled import load_generated

    cb = load_generated(*_callbacks_source(module))
    _CALLBACKS[module.__name__] = cb
    return cb


def _callbacks_source(module):
    """``(module name, source)`` of the callbacks for the assembly ``module`` (:func:`callbacks`)."""
    import hashlib
    import importlib.util
    import inspect
    from pathlib import Path

    import numba

    from ..physics import force_kernels, kernels
    from . import sundials

    # the template's text, not the module (importing it would compile its cfuncs)
    src = Path(importlib.util.find_spec(f"{__package__}.cvode_callbacks").origin).read_text()
    head, rest = src.split("# --- assembly ---\n", 1)
    _, tail = rest.split("# --- end assembly ---\n", 1)
    text = (head + "# --- assembly ---\n" + f"from {module.__name__} import evaluate_at, height_at  # noqa: E402\n"
            + "# --- end assembly ---\n" + tail)
    h = hashlib.sha256(text.encode())
    h.update(numba.__version__.encode())
    from ..model import levelling_kernel, stack_arrays

    for m in (module, kernels, force_kernels, stack_arrays, levelling_kernel, sundials):
        try:
            h.update(inspect.getsource(m).encode())
        except (OSError, TypeError):
            h.update(m.__name__.encode())
    return f"airspring_cvode_{h.hexdigest()[:16]}", text


class Cvode:
    """One CVODE instance (BDF, dense direct solver, exact Jacobian, with ``roots`` the
    stroke-limit root) over the cfunc callbacks ``cb``, for states of size n; ``W`` is the
    user-data buffer (:func:`user_data`). Free it with :meth:`close` (also on error)."""

    def __init__(self, lib, cb, n, W, t0, rtol, atol, roots=True):
        import ctypes
        from ctypes import byref, c_double, c_long, c_void_p

        import numpy.ctypeslib as npc

        self.lib, self.W, self.n = lib, W, n
        self.ctx, self.y, self.atol, self.A, self.LS, self.mem = c_void_p(), None, None, None, None, c_void_p()
        self._t, self._l = c_double(), c_long()
        self._pt, self._pl = byref(self._t), byref(self._l)
        try:
            self._ok(lib.SUNContext_Create(0, byref(self.ctx)), "SUNContext_Create")
            lib.SUNContext_ClearErrHandlers(self.ctx)  # CVODE's flags are the errors: nothing printed
            self.y = self._new(lib.N_VNew_Serial(n, self.ctx), "N_VNew_Serial")
            self.atol = self._new(lib.N_VNew_Serial(n, self.ctx), "N_VNew_Serial")
            self.y_data = lib.N_VGetArrayPointer(self.y)
            self.yv = npc.as_array(ctypes_ptr(self.y_data), (n,))
            self.t_address = ctypes.addressof(self._t)
            npc.as_array(ctypes_ptr(lib.N_VGetArrayPointer(self.atol)), (n,))[:] = atol
            self.mem = c_void_p(self._new(lib.CVodeCreate(2, self.ctx), "CVodeCreate"))  # CV_BDF
            self._ok(lib.CVodeSetUserData(self.mem, W.ctypes.data), "CVodeSetUserData")
            self._ok(lib.CVodeInit(self.mem, cb.rhs.address, t0, self.y), "CVodeInit")
            self._ok(lib.CVodeSVtolerances(self.mem, rtol, self.atol), "CVodeSVtolerances")
            self.A = self._new(lib.SUNDenseMatrix(n, n, self.ctx), "SUNDenseMatrix")
            self.LS = self._new(lib.SUNLinSol_Dense(self.y, self.A, self.ctx), "SUNLinSol_Dense")
            self._ok(lib.CVodeSetLinearSolver(self.mem, self.LS, self.A), "CVodeSetLinearSolver")
            self._ok(lib.CVodeSetJacFn(self.mem, cb.jac.address), "CVodeSetJacFn")
            if roots:  # the stroke-limit root (and the step record)
                self._ok(lib.CVodeRootInit(self.mem, 1, cb.root.address), "CVodeRootInit")
        except BaseException:
            self.close()
            raise

    @staticmethod
    def _ok(flag, what):
        if flag < 0:
            from .sundials import FLAG_NAMES

            raise RuntimeError(f"{what} failed: {FLAG_NAMES.get(flag, 'flag')} ({flag})")

    @staticmethod
    def _new(ptr, what):
        if not ptr:
            raise MemoryError(f"{what} gave NULL")
        return ptr

    def restart(self, t0, y0, t_stop, max_step, max_steps):
        """CVodeReInit at ``(t0, y0)`` with the segment's stop time, largest step and steps per call."""
        lib, mem = self.lib, self.mem
        self.yv[:] = y0
        self._ok(lib.CVodeReInit(mem, t0, self.y), "CVodeReInit")
        self._ok(lib.CVodeSetMaxStep(mem, max_step), "CVodeSetMaxStep")
        self._ok(lib.CVodeSetMaxNumSteps(mem, max_steps), "CVodeSetMaxNumSteps")
        self._ok(lib.CVodeSetStopTime(mem, t_stop), "CVodeSetStopTime")

    def advance(self, tout, one_step=False):
        """``(flag, t)``: CVode towards ``tout``, in CV_NORMAL mode or CV_ONE_STEP (states in :attr:`yv`)."""
        flag = self.lib.CVode(self.mem, tout, self.y, self._pt, 2 if one_step else 1)
        return flag, self._t.value

    def count(self, name):
        getattr(self.lib, name)(self.mem, self._pl)
        return int(self._l.value)

    def close(self):
        from ctypes import byref

        lib = self.lib
        if self.mem:
            lib.CVodeFree(byref(self.mem))
            self.mem = None
        if self.LS:
            lib.SUNLinSolFree(self.LS)
            self.LS = None
        if self.A:
            lib.SUNMatDestroy(self.A)
            self.A = None
        for v in ("y", "atol"):
            if getattr(self, v):
                lib.N_VDestroy(getattr(self, v))
                setattr(self, v, None)
        if self.ctx:
            lib.SUNContext_Free(byref(self.ctx))
            self.ctx = None


def ctypes_ptr(address):
    import ctypes

    return ctypes.cast(address, ctypes.POINTER(ctypes.c_double))


def flag_message(flag: int) -> str:
    from .sundials import FLAG_NAMES

    name = FLAG_NAMES.get(flag, f"flag {flag}")
    try:
        from sksundae._cy_cvode import CVMESSAGES

        text = CVMESSAGES.get(flag)
    except ImportError:
        text = None
    return f"{text} (CVODE {name}, {flag})" if text else f"CVODE {name} ({flag})"


def user_data(cb, n, P, X, lo, hi, cap=0):
    """``(W, Xw, rec)``: the callbacks' user-data buffer (:mod:`.cvode_callbacks`) for states of
    size n, parameters P, room for the packed excitation X (None: an input constant per segment,
    5 slots), the height range ``(lo, hi)`` [m] and ``cap`` rows of step record (0: none); ``Xw``
    is its excitation's slice (set per segment), ``rec`` the record's rows (None without)."""
    HEADER = cb.HEADER
    nX = max(5, 0 if X is None else X.size)
    oX = HEADER
    oP = oX + nX
    oS = oP + P.size
    oR = oS + n * (n + 2) + n
    W = np.zeros(oR + cap * (n + 1))
    W[:HEADER] = [n, oX, oP, P.size, oS, lo, hi, 1.0 if cap else 0.0, oR, cap, 0.0, nX]
    W[oP:oP + P.size] = P
    return W, W[oX:oX + nX], (W[oR:].reshape(cap, n + 1) if cap else None)


def _design_c(lib, cm, X, constant, e_of, bps, t_eval, y, *, lo, hi, rtol, atol, max_step, record,
              outside, failed):
    """One design on the C-level engine: ``(t, U (n, T), y_end, nfev, (step_t, step_U))``."""
    n, P = cm.n, cm.P
    cb = callbacks(cm.module)
    HEADER = cb.HEADER
    cap = 4 * RECORD_SPARE if record else 0
    W, Xw, rec = user_data(cb, n, P, X, lo, hi, cap)
    step_parts = []

    def flush():
        seen = int(W[HEADER - 2])
        if seen:
            step_parts.append(rec[:min(seen, cap)].copy())  # (more than cap: not possible, see RECORD_SPARE)
            W[HEADER - 2] = 0.0

    t1 = bps[-1]
    ts, Us = [], []
    nfev = 0
    solver = Cvode(lib, cb, n, W, bps[0], rtol, atol)
    try:
        for a, b in zip(bps[:-1], bps[1:]):
            if b <= a:
                continue
            d = 1e-10 * (b - a)
            ca, cb_ = a + d, b - d
            Xw[:] = 0.0
            if constant:  # the input and its rate (0) are the same over the whole segment
                Xw[:5] = [0.0, ca, cb_, 0.0, e_of(0.5 * (ca + cb_))]
            else:
                Xw[:X.size] = X
                Xw[1], Xw[2] = ca, cb_
            z = cm.module.height_at(a, y, Xw, P)
            if not lo < z < hi:
                raise outside(z, a)
            keep = np.array([a, b]) if t_eval is None else segment_outputs(t_eval, a, b, t1)
            span = segment_span(keep, a, b)  # (without the times CVODE cannot reach from a)
            if span.size == 1:  # b within rounding of a (CV_TOO_CLOSE): the state at b is a's
                t_k, Y_k = span_outputs(keep, a, [a], y[None])
                ts.append(t_k)
                Us.append(Y_k.T)
                continue
            ms = min(max_step, b - a)
            solver.restart(a, y, b, ms if math.isfinite(ms) else 0.0, RECORD_CHUNK if record else MAX_STEPS)
            # two times: every internal step is an output (CV_ONE_STEP), as scikit-sundae's solve
            # gives for two times; else the output times (CV_NORMAL, interpolated)
            one_step = span.size == 2
            T = [a] if one_step else np.empty(span.size)
            Y = [y.copy()] if one_step else np.empty((span.size, n))
            if not one_step:
                T[0], Y[0] = a, y
            m = 1
            with np.errstate(all="ignore"):
                while True:
                    if one_step:
                        flag, tt = solver.advance(float(b), True)
                    else:  # the output loop in compiled code, back here for the record or a flag
                        m, flag = cb.outputs(solver.mem.value, solver.y, solver.y_data, solver.t_address, span, m, T, Y, W,
                                             cap - RECORD_SPARE)
                        tt = solver._t.value
                    if record and W[HEADER - 2] > cap - RECORD_SPARE:  # room for one more CVode call
                        flush()
                    if flag == -1 and record and solver.count("CVodeGetNumSteps") < MAX_STEPS:
                        continue  # CV_TOO_MUCH_WORK after a chunk of steps: go on
                    if flag == 2:  # CV_ROOT_RETURN: the height reached the end of its range
                        ye = solver.yv.copy()
                        raise outside(cm.module.height_at(tt, ye, Xw, P), tt)
                    if flag < 0:
                        raise failed(f"t = {tt:.6g} s", flag_message(flag))
                    if one_step:
                        if m > MAX_STEPS:
                            raise failed(f"t = {tt:.6g} s", flag_message(-1))
                        T.append(tt)
                        Y.append(solver.yv.copy())
                        m += 1
                    if flag == 1 or (not one_step and m == span.size):  # CV_TSTOP_RETURN: at b
                        break
            T, Y = (np.array(T), np.array(Y)) if one_step else (T[:m], Y[:m])
            nfev += solver.count("CVodeGetNumRhsEvals")  # CVodeReInit sets them to 0
            for key, name in (("steps", "CVodeGetNumSteps"), ("rhs", "CVodeGetNumRhsEvals"),
                              ("jac", "CVodeGetNumJacEvals"), ("setups", "CVodeGetNumLinSolvSetups"),
                              ("errfails", "CVodeGetNumErrTestFails"),
                              ("convfails", "CVodeGetNumNonlinSolvConvFails")):
                STATS[key] += solver.count(name)
            if not np.all(np.isfinite(Y)):
                raise failed(f"t <= {b:.6g} s", "the solution became non-finite")
            if t_eval is None:
                ts.append(T)
                Us.append(Y.T)
            else:
                t_k, Y_k = span_outputs(keep, a, T if one_step else span[:m], Y)  # (as above)
                ts.append(t_k)
                Us.append(Y_k.T)
            y = Y[-1].copy()
        if record:
            flush()
    finally:
        solver.close()
    t = np.concatenate(ts) if ts else np.array([])
    U = np.concatenate(Us, axis=1) if Us else np.zeros((n, 0))
    if step_parts:
        R = np.concatenate(step_parts)
        steps = (R[:, 0], R[:, 1:])
    else:
        steps = (np.array([]), np.zeros((0, n)))
    return t, U, y, nfev, steps
