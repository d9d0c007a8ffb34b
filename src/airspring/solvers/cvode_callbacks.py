"""The CVODE callbacks of the compiled engine as numba ``cfunc``: right-hand side, dense Jacobian
and the stroke-limit root, called by SUNDIALS with no Python in between.

They evaluate the assembly's kernels (:func:`airspring.model.assembly.evaluate_at`,
:func:`~airspring.model.assembly.height_at`): no physics of their own. This file is a
template: :func:`airspring.solvers.compiled_march.callbacks` writes a copy of it into
:func:`airspring.model.compiled.cache_dir` whose import block (between the markers) names the
model's assembly (the built-in one or a plug-in law's), under a name that changes with the
assembly's source; each copy is compiled once and cached on disk by numba (``cache=True``).

``user_data`` points to one float64 buffer W: a header of :data:`HEADER` slots, then the
packed excitation X, the packed parameters P, scratch space and the step record::

    W[0] n (states)         W[1] offset of X      W[2] offset of P    W[3] length of P
    W[4] offset of scratch  W[5] lo [m]           W[6] hi [m]         W[7] 1: record the steps
    W[8] offset of record   W[9] record rows      W[10] rows seen     W[11] length of X

The root function ``g = min(z - lo, hi - z)`` (z the spring height) is evaluated by CVODE at
every internal step (and in a root search); with ``W[7] = 1`` each call appends its
``(t, u)`` as a row of ``n + 1`` values to the record (rows beyond ``W[9]`` are counted in
``W[10]``, not written: the driver empties the record between CVode calls).
"""

import numpy as np
from numba import carray, cfunc, njit, types

from airspring.solvers.sundials import as_pointer, cvode, dense_data, load, nv_data, offset

load()  # the SUNDIALS symbols the callbacks call, before they are compiled or loaded

# --- assembly ---
from airspring.model.assembly import evaluate_at, height_at  # noqa: E402
# --- end assembly ---

if __name__ == "airspring.solvers.cvode_callbacks":  # the template itself, imported (not a generated copy):
    # its numba cache is keyed by this file only; compiled against an older assembly or kernels, its
    # machine code (loaded into the process) broke the generated callbacks' runs after it (CVODE
    # convergence failures): drop it when they change (airspring.model.jit_cache.drop_stale_cache)
    from airspring.model.jit_cache import drop_stale_cache  # noqa: E402

    drop_stale_cache(("model/assembly.py", "physics/kernels.py", "physics/force_kernels.py", "model/stack_arrays.py",
                      "model/levelling_kernel.py", "solvers/sundials.py"), here=__file__)

#: Slots of the header of W.
HEADER = 12

_RHS = types.int32(types.float64, types.voidptr, types.voidptr, types.voidptr)
_JAC = types.int32(types.float64, types.voidptr, types.voidptr, types.voidptr, types.voidptr, types.voidptr,
                   types.voidptr, types.voidptr)
_ROOT = types.int32(types.float64, types.voidptr, types.CPointer(types.float64), types.voidptr)
_OPTS = dict(nopython=True, cache=True, error_model="numpy")


@cfunc(_RHS, **_OPTS)
def rhs(t, y, ydot, ud):
    """CVRhsFn: ``ydot = f(t, y)``."""
    H = carray(ud, HEADER, np.float64)
    n, oX, oP, nP, nX = int(H[0]), int(H[1]), int(H[2]), int(H[3]), int(H[11])
    oS = int(H[4])
    u = carray(nv_data(y), n, np.float64)
    r = carray(nv_data(ydot), n, np.float64)
    X = carray(offset(ud, 8 * oX), nX, np.float64)
    P = carray(offset(ud, 8 * oP), nP, np.float64)
    J = carray(offset(ud, 8 * oS), (n, n + 2), np.float64)
    evaluate_at(t, u, X, P, r, J, False)
    return 0


@cfunc(_JAC, **_OPTS)
def jac(t, y, fy, Jm, ud, tmp1, tmp2, tmp3):
    """CVLsJacFn: the exact Jacobian df/dy into the column-major dense matrix."""
    H = carray(ud, HEADER, np.float64)
    n, oX, oP, nP, nX = int(H[0]), int(H[1]), int(H[2]), int(H[3]), int(H[11])
    oS = int(H[4])
    u = carray(nv_data(y), n, np.float64)
    X = carray(offset(ud, 8 * oX), nX, np.float64)
    P = carray(offset(ud, 8 * oP), nP, np.float64)
    J = carray(offset(ud, 8 * oS), (n, n + 2), np.float64)
    r = carray(offset(ud, 8 * (oS + n * (n + 2))), n, np.float64)
    evaluate_at(t, u, X, P, r, J, True)
    D = carray(dense_data(Jm), n * n, np.float64)
    for j in range(n):
        for i in range(n):
            D[j * n + i] = J[i, j]
    return 0


@cfunc(_ROOT, **_OPTS)
def root(t, y, g, ud):
    """CVRootFn: ``g[0] = min(z - lo, hi - z)``; records ``(t, y)`` when asked."""
    H = carray(ud, HEADER, np.float64)
    n, oX, oP, nP, nX = int(H[0]), int(H[1]), int(H[2]), int(H[3]), int(H[11])
    u = carray(nv_data(y), n, np.float64)
    X = carray(offset(ud, 8 * oX), nX, np.float64)
    P = carray(offset(ud, 8 * oP), nP, np.float64)
    z = height_at(t, u, X, P)
    g[0] = min(z - H[5], H[6] - z)
    if H[7] > 0.0:
        k = int(H[10])
        if k < int(H[9]):
            R = carray(offset(ud, 8 * (int(H[8]) + k * (n + 1))), n + 1, np.float64)
            R[0] = t
            for i in range(n):
                R[i + 1] = u[i]
        H[10] = k + 1
    return 0


@njit(cache=True)
def outputs(mem, yvec, y, tret, span, m, T, Y, W, limit):
    """CVode in CV_NORMAL mode to ``span[m], span[m + 1], ...``, each output into ``T[m]``,
    ``Y[m]`` (``mem``, ``yvec``, ``y``: the CVODE memory, the state N_Vector and its data, ``tret``:
    a double, all as addresses). Returns ``(m, flag)`` at the end, at a flag other than CV_SUCCESS
    (not stored unless CV_TSTOP_RETURN), or once the step record holds more than ``limit`` rows
    (for the driver to empty it)."""
    n = Y.shape[1]
    yv = carray(as_pointer(y), n, np.float64)
    tr = carray(as_pointer(tret), 1, np.float64)
    while m < span.size:
        flag = cvode(mem, span[m], yvec, tret, 1)
        if flag < 0 or flag == 2:
            return m, flag
        T[m] = tr[0]
        for i in range(n):
            Y[m, i] = yv[i]
        m += 1
        if flag == 1 or (W[7] > 0.0 and W[10] > limit):
            return m, flag
    return m, 0
