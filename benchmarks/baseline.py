"""Where the code before issue 18 lives for the "before" runs of cases 9c, 10 and 11.

``$AIRSPRING_BENCH_BASE`` if set, else ``build/base`` in this checkout (``make bench`` builds it: a
clone of commit :data:`BASE_COMMIT` with its own venv), else ``/work/base`` (where the
measurements of benchmarks/results.md were made). Each case runs the same job there in a
subprocess and times only the computation.
"""

from __future__ import annotations

import os
from pathlib import Path

#: The last commit before issue 18's work (the "today's engine" of its ratios).
BASE_COMMIT = "1906c10"

ROOT = Path(__file__).resolve().parents[1]


def base_dir() -> Path:
    """The checkout of the code before issue 18 (with ``.venv`` in it), or SystemExit saying how to
    make one."""
    given = os.environ.get("AIRSPRING_BENCH_BASE")
    candidates = [Path(given)] if given else [ROOT / "build" / "base", Path("/work/base")]
    for d in candidates:
        if (d / ".venv" / "bin" / "python").exists():
            return d
    raise SystemExit(f"the code before issue 18 (commit {BASE_COMMIT}) is not at {candidates[0]}: run `make bench` "
                     "(it builds build/base with its venv) or set AIRSPRING_BENCH_BASE to such a checkout")


def base_python() -> str:
    """The Python of :func:`base_dir`'s venv."""
    return str(base_dir() / ".venv" / "bin" / "python")
