"""numba's on-disk cache kept coherent with the kernels a cached module compiles in.

numba keys a cached function by its own file's stamp only, not by the jitted functions of other
modules it calls and compiles into its machine code (:func:`drop_stale_cache`). Used by the
built-in assembly (:mod:`airspring.model.assembly`) and the CVODE callbacks' template
(:mod:`airspring.solvers.cvode_callbacks`).
"""

from __future__ import annotations

__all__ = ["drop_stale_cache"]


def drop_stale_cache(deps=("physics/kernels.py", "physics/force_kernels.py", "model/stack_arrays.py",
                           "model/levelling_kernel.py"), *, here) -> bool:
    """Remove numba's on-disk cache of the module ``here``'s functions when a module whose jitted
    functions they compile in (``deps``, relative to the package) has changed since it was written.

    numba keys a cached function by its own file's stamp only: an edit of the kernels alone would
    leave the module running their old machine code (seen: a new flow law dispatched to the old
    orifice). A stamp file beside the cache holds the digest of ``deps``; where it differs, the
    module's ``.nbi``/``.nbc`` files go and numba compiles anew. Only the in-tree cache
    (``__pycache__``) is handled: with ``NUMBA_CACHE_DIR`` set, clear that folder after editing the
    kernels. The generated assemblies and callbacks hash their kernels' sources in their names
    (:mod:`airspring.model.compiled`, :func:`airspring.solvers.compiled_march.callbacks`).
    ``here``: the module file whose cache this is (the package is its grandparent folder).
    Returns whether the cache was dropped."""
    import hashlib
    import os
    from pathlib import Path

    here = Path(here)
    root = here.parents[1]
    h = hashlib.sha256()
    for d in deps:
        try:
            h.update((root / d).read_bytes())
        except OSError:
            h.update(d.encode())
    digest = h.hexdigest()
    cache = here.parent / "__pycache__"
    stamp = cache / f"{here.stem}.kernels-digest"
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    for f in cache.glob(f"{here.stem}.*.nb[ic]"):
        try:
            f.unlink()
        except OSError:
            pass
    try:
        cache.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")
        tmp.write_text(digest)
        tmp.replace(stamp)
    except OSError:
        pass
    return True
