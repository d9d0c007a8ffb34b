"""SUNDIALS CVODE through ctypes: the shared libraries scikit-sundae ships, loaded once.

The compiled marching engine (:mod:`airspring.solvers.compiled_march`) drives CVODE from Python
with one ctypes call per output point, and CVODE calls the right-hand side, Jacobian and root
function as numba ``cfunc`` callbacks (:mod:`airspring.solvers.cvode_callbacks`): no Python per
evaluation. The callbacks reach the data of CVODE's ``N_Vector`` and dense ``SUNMatrix`` through
``N_VGetArrayPointer`` and ``SUNDenseMatrix_Data``, called by symbol from the compiled code
(:func:`nv_data`, :func:`dense_data`: numba intrinsics), so they are cached on disk by numba like
the assembly (a ctypes function pointer in the compiled code would be an address of this process
and void the cache).

The C API is that of SUNDIALS 7 as built into scikit-sundae's wheel (``sunrealtype`` double,
``sunindextype`` 32-bit int: ``sksundae/c_config.pxi``). :func:`load` returns None, with
:data:`WHY` saying why, when the libraries are missing or are not that build; the engine then
uses scikit-sundae's Python callbacks.
"""

from __future__ import annotations

import ctypes
import glob
import os
from ctypes import POINTER, byref, c_double, c_int, c_long, c_void_p

__all__ = ["load", "nv_data", "dense_data", "offset", "as_pointer", "cvode", "WHY", "FLAG_NAMES"]

#: Why :func:`load` gave None (empty while it has not failed).
WHY = ""

#: CVODE's return flags by value (cvode/cvode.h, SUNDIALS 7).
FLAG_NAMES = {0: "CV_SUCCESS", 1: "CV_TSTOP_RETURN", 2: "CV_ROOT_RETURN", 99: "CV_WARNING",
              -1: "CV_TOO_MUCH_WORK", -2: "CV_TOO_MUCH_ACC", -3: "CV_ERR_FAILURE", -4: "CV_CONV_FAILURE",
              -5: "CV_LINIT_FAIL", -6: "CV_LSETUP_FAIL", -7: "CV_LSOLVE_FAIL", -8: "CV_RHSFUNC_FAIL",
              -9: "CV_FIRST_RHSFUNC_ERR", -10: "CV_REPTD_RHSFUNC_ERR", -11: "CV_UNREC_RHSFUNC_ERR",
              -12: "CV_RTFUNC_FAIL", -13: "CV_NLS_INIT_FAIL", -14: "CV_NLS_SETUP_FAIL",
              -15: "CV_CONSTR_FAIL", -16: "CV_NLS_FAIL", -20: "CV_MEM_FAIL", -21: "CV_MEM_NULL",
              -22: "CV_ILL_INPUT", -23: "CV_NO_MALLOC", -24: "CV_BAD_K", -25: "CV_BAD_T",
              -26: "CV_BAD_DKY", -27: "CV_TOO_CLOSE", -28: "CV_VECTOROP_ERR", -32: "CV_CONTEXT_ERR",
              -99: "CV_UNRECOGNIZED_ERR"}

CV_BDF, CV_NORMAL = 2, 1
CV_SUCCESS, CV_TSTOP_RETURN, CV_ROOT_RETURN, CV_TOO_MUCH_WORK = 0, 1, 2, -1

_LIBS = None

#: (library stem, functions: name -> (restype, argtypes))
_API = {
    "core": {"SUNContext_Create": (c_int, [c_int, POINTER(c_void_p)]),
             "SUNContext_Free": (c_int, [POINTER(c_void_p)]),
             "SUNContext_ClearErrHandlers": (c_int, [c_void_p]),
             "N_VDestroy": (None, [c_void_p]),
             "N_VGetArrayPointer": (c_void_p, [c_void_p]),
             "SUNMatDestroy": (None, [c_void_p]),
             "SUNLinSolFree": (c_int, [c_void_p])},
    "nvecserial": {"N_VNew_Serial": (c_void_p, [c_int, c_void_p])},
    "sunmatrixdense": {"SUNDenseMatrix": (c_void_p, [c_int, c_int, c_void_p]),
                       "SUNDenseMatrix_Data": (c_void_p, [c_void_p])},
    "sunlinsoldense": {"SUNLinSol_Dense": (c_void_p, [c_void_p, c_void_p, c_void_p])},
    "cvode": {"CVodeCreate": (c_void_p, [c_int, c_void_p]),
              "CVodeInit": (c_int, [c_void_p, c_void_p, c_double, c_void_p]),
              "CVodeReInit": (c_int, [c_void_p, c_double, c_void_p]),
              "CVodeSVtolerances": (c_int, [c_void_p, c_double, c_void_p]),
              "CVodeSetUserData": (c_int, [c_void_p, c_void_p]),
              "CVodeSetLinearSolver": (c_int, [c_void_p, c_void_p, c_void_p]),
              "CVodeSetJacFn": (c_int, [c_void_p, c_void_p]),
              "CVodeRootInit": (c_int, [c_void_p, c_int, c_void_p]),
              "CVodeSetMaxStep": (c_int, [c_void_p, c_double]),
              "CVodeSetMaxNumSteps": (c_int, [c_void_p, c_long]),
              "CVodeSetStopTime": (c_int, [c_void_p, c_double]),
              "CVode": (c_int, [c_void_p, c_double, c_void_p, POINTER(c_double), c_int]),
              "CVodeGetNumRhsEvals": (c_int, [c_void_p, POINTER(c_long)]),
              "CVodeGetNumSteps": (c_int, [c_void_p, POINTER(c_long)]),
              "CVodeGetNumJacEvals": (c_int, [c_void_p, POINTER(c_long)]),
              "CVodeGetNumLinSolvSetups": (c_int, [c_void_p, POINTER(c_long)]),
              "CVodeGetNumErrTestFails": (c_int, [c_void_p, POINTER(c_long)]),
              "CVodeGetNumNonlinSolvConvFails": (c_int, [c_void_p, POINTER(c_long)]),
              "CVodeFree": (None, [POINTER(c_void_p)])},
}


class _Lib:
    """The SUNDIALS functions as attributes (ctypes functions with their prototypes)."""


def _find(stem: str) -> str | None:
    import sksundae

    site = os.path.dirname(os.path.dirname(sksundae.__file__))
    hits = sorted(glob.glob(os.path.join(site, "scikit_sundae.libs", f"libsundials_{stem}-*.so*")))
    return hits[0] if hits else None


def _build_ok() -> str:
    """Why the installed scikit-sundae is not the build these prototypes describe, or ''."""
    import sksundae

    cfg = os.path.join(os.path.dirname(sksundae.__file__), "c_config.pxi")
    try:
        text = open(cfg).read()
    except OSError:
        return "sksundae/c_config.pxi not found (cannot check sunindextype)"
    if "ctypedef double sunrealtype" not in text or "ctypedef int sunindextype" not in text:
        return "scikit-sundae's SUNDIALS is not built with double sunrealtype and 32-bit sunindextype"
    return ""


def load():
    """The SUNDIALS libraries (a :class:`_Lib`), loaded once (core first, globally, so that the
    compiled callbacks resolve ``N_VGetArrayPointer`` and ``SUNDenseMatrix_Data`` by name), or
    None (then :data:`WHY` says why)."""
    global _LIBS, WHY
    if _LIBS is not None:
        return _LIBS or None
    lib = _Lib()
    try:
        why = _build_ok()
        if why:
            raise OSError(why)
        import llvmlite.binding as llvm

        for stem in ("core", "nvecserial", "sunmatrixdense", "sunlinsoldense", "cvode"):
            path = _find(stem)
            if path is None:
                raise OSError(f"libsundials_{stem} not found in scikit-sundae's wheel (scikit_sundae.libs/)")
            dll = ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
            if stem in ("core", "sunmatrixdense", "cvode"):
                llvm.load_library_permanently(path)
            for name, (res, args) in _API[stem].items():
                fn = getattr(dll, name)
                fn.restype, fn.argtypes = res, args
                setattr(lib, name, fn)
    except (OSError, AttributeError, ImportError) as exc:
        WHY = f"SUNDIALS libraries not usable through ctypes: {exc}"
        _LIBS = False
        return None
    _LIBS = lib
    return lib


def _intrinsics():
    from llvmlite import ir
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    i8p = ir.IntType(8).as_pointer()

    def _getter(symbol):
        @intrinsic
        def get(typingctx, obj):
            sig = types.voidptr(types.voidptr)

            def codegen(context, builder, signature, args):
                fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(i8p, [i8p]), symbol)
                return builder.call(fn, [args[0]])

            return sig, codegen

        return get

    @intrinsic
    def offset(typingctx, ptr, nbytes):
        """``(char *) ptr + nbytes`` as a void pointer."""
        sig = types.voidptr(types.voidptr, types.intp)

        def codegen(context, builder, signature, args):
            return builder.gep(args[0], [args[1]])

        return sig, codegen

    @intrinsic
    def as_pointer(typingctx, address):
        """An address (an integer) as a void pointer."""
        sig = types.voidptr(types.intp)

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], i8p)

        return sig, codegen

    @intrinsic
    def cvode(typingctx, mem, tout, y, tret, itask):
        """``CVode(mem, tout, y, tret, itask)`` (addresses as integers), by symbol."""
        sig = types.int32(types.intp, types.float64, types.intp, types.intp, types.int32)

        def codegen(context, builder, signature, args):
            dp = ir.DoubleType().as_pointer()
            fnty = ir.FunctionType(ir.IntType(32), [i8p, ir.DoubleType(), i8p, dp, ir.IntType(32)])
            fn = cgutils.get_or_insert_function(builder.module, fnty, "CVode")
            m, t, yy, tr, it = args
            return builder.call(fn, [builder.inttoptr(m, i8p), t, builder.inttoptr(yy, i8p),
                                     builder.inttoptr(tr, dp), it])

        return sig, codegen

    return _getter("N_VGetArrayPointer"), _getter("SUNDenseMatrix_Data"), offset, as_pointer, cvode


nv_data, dense_data, offset, as_pointer, cvode = _intrinsics()
cvode.__doc__ = "``CVode`` called from compiled code (the output loop of :func:`.cvode_callbacks.outputs`)."
nv_data.__doc__ = "The data pointer of a serial N_Vector (``N_VGetArrayPointer``), in compiled code."
dense_data.__doc__ = "The column-major data of a dense SUNMatrix (``SUNDenseMatrix_Data``), in compiled code."


def check(lib) -> str:
    """Why this process's SUNDIALS cannot serve the callbacks, or '' (a vector and a matrix made
    and their data pointers read back)."""
    ctx = c_void_p()
    if lib.SUNContext_Create(0, byref(ctx)) != 0:
        return "SUNContext_Create failed"
    v = m = None
    try:
        v = lib.N_VNew_Serial(3, ctx)
        m = lib.SUNDenseMatrix(3, 3, ctx)
        if not v or not m or not lib.N_VGetArrayPointer(v) or not lib.SUNDenseMatrix_Data(m):
            return "N_VNew_Serial or SUNDenseMatrix gave no data"
        return ""
    finally:
        if v:
            lib.N_VDestroy(v)
        if m:
            lib.SUNMatDestroy(m)
        lib.SUNContext_Free(byref(ctx))
