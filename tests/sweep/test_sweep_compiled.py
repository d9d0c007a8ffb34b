"""A sweep with a time-domain objective (a step) marches on the compiled engine inside the Dask
workers, which load the compiled model from numba's disk cache instead of compiling it per worker
or per task (issue 18 item 3)."""

import textwrap

import numpy as np
import pytest

pytest.importorskip("xarray")
pytest.importorskip("dask.distributed")

import airspring.sweep as sweep  # noqa: E402
from airspring.sweep.chunk import run_chunk  # noqa: E402
from airspring.sweep.cluster import dask_client  # noqa: E402

SPEC = """
base = "nieto2008"
pipes = ["cr1e-7"]
[vary]
"reservoir.volume" = { values = ["1.5 L", "3 L"] }
[analyses]
step = { size = "10 mm", duration = "1 s", model = "nonlinear" }
"""


def _worker_engine():
    """What the worker ran: the compiled march's module loaded, and numba's cache hits and misses of
    the assembly's entry points (a miss is a compilation in this process)."""
    import sys

    asm = sys.modules.get("airspring.model.assembly")
    hits = misses = 0
    for name in ("evaluate", "evaluate_at", "height", "height_at"):
        st = getattr(getattr(asm, name, None), "stats", None)
        if st is not None:
            hits += sum(st.cache_hits.values())
            misses += sum(st.cache_misses.values())
    return {"compiled": "airspring.solvers.compiled_march" in sys.modules, "hits": hits, "misses": misses}


@pytest.mark.acceptance
def test_step_objective_marches_compiled_in_the_workers_from_the_disk_cache():
    spec = sweep.parse_spec(textwrap.dedent(SPEC))
    samples = spec.samples()
    serial = run_chunk(spec, np.arange(len(samples)), samples)  # also writes numba's cache if it is cold
    assert np.all(serial["status"] == 0)
    with dask_client(None, 1) as client:
        remote = client.submit(run_chunk, spec, np.arange(len(samples)), samples, pure=False).result()
        (engine,) = client.run(_worker_engine).values()
    assert engine["compiled"]
    assert engine["hits"] > 0 and engine["misses"] == 0  # loaded from the cache, not compiled
    for k in ("step_f_n", "step_damping_ratio", "step_x_final"):
        np.testing.assert_array_equal(remote[k], serial[k])  # the same engine, the same numbers
