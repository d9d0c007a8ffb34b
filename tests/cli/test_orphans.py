"""A killed run leaves no process behind and writes nothing after it died (issue 8): reproduce
(its figure pool), strategy --workers 2 (its process pool) and sweep (a Dask LocalCluster), each
killed by SIGKILL while its workers run; then /proc is searched for any descendant still alive
and the output folder is watched for changes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc and PR_SET_PDEATHSIG: Linux")

SRC = Path(__file__).resolve().parents[2] / "src"


def _children() -> dict[int, list[int]]:
    kids: dict[int, list[int]] = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
        except OSError:
            continue
        ppid = int(stat[stat.rindex(")") + 2:].split()[1])
        kids.setdefault(ppid, []).append(int(d))
    return kids


def descendants(pid: int) -> set[int]:
    kids, out, todo = _children(), set(), [pid]
    while todo:
        for c in kids.get(todo.pop(), []):
            if c not in out:
                out.add(c)
                todo.append(c)
    return out


def alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


def snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*") if p.is_file()}


def kill_while_working(cmd: list[str], folder: Path, workers: int, cwd: Path, after: float = 1.5) -> None:
    """Start ``airspring cmd``, wait until it has ``workers`` descendants, let them work ``after``
    seconds, SIGKILL it; assert no descendant lives 3 s later (up to 20 s more on a loaded
    machine) and ``folder`` did not change after the kill."""
    env = dict(os.environ, PYTHONPATH=str(SRC), MPLBACKEND="Agg")
    env.pop("AIRSPRING_DEBUG", None)
    p = subprocess.Popen([sys.executable, "-m", "airspring", *cmd], cwd=cwd, env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seen: set[int] = set()
    try:
        deadline = time.monotonic() + 120
        while len(seen) < workers and p.poll() is None and time.monotonic() < deadline:
            seen |= descendants(p.pid)
            time.sleep(0.05)
        end = time.monotonic() + after
        while time.monotonic() < end and p.poll() is None:
            seen |= descendants(p.pid)
            time.sleep(0.05)
        assert p.poll() is None, f"{cmd} ended before it could be killed; make it longer"
        assert len(seen) >= workers, f"{cmd}: saw {len(seen)} worker(s), expected {workers}"
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        folder.mkdir(parents=True, exist_ok=True)
        before = snapshot(folder)
        time.sleep(3)
        # a worker notices its parent's death by polling: on a loaded machine give it up to 20 s
        # more (it must die, and write nothing meanwhile), never less than the 3 s above
        grace = time.monotonic() + 20.0
        while any(alive(q) for q in seen) and time.monotonic() < grace:
            time.sleep(0.2)
        survivors = sorted(q for q in seen if alive(q))
        assert not survivors, f"{cmd}: processes {survivors} outlived the killed run"
        assert snapshot(folder) == before, f"{cmd}: files in {folder} changed after the run was killed"
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
        for q in seen:  # never leave one behind, even when the test fails
            if alive(q):
                try:
                    os.kill(q, signal.SIGKILL)
                except ProcessLookupError:
                    pass


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="the figure pool needs two cores")
def test_killed_reproduce_leaves_no_worker_and_writes_nothing_after(tmp_path):
    out = tmp_path / "out"
    kill_while_working(["reproduce", str(out)], out, workers=2, cwd=tmp_path, after=2.0)


def test_killed_strategy_leaves_no_worker(tmp_path):
    out = tmp_path / "out"
    kill_while_working(["strategy", "nieto2008", "--excitation", "chirp", "--workers", "2",
                        "--csv", str(out / "m.csv")], out, workers=2, cwd=tmp_path)


SWEEP = """base = "nieto2008"
pipes = ["cr1e-5"]
[vary]
"reservoir.volume" = { range = ["0.5 L", "4 L"], spacing = "log" }
"pipe.restriction" = { range = ["1e-8 m^3/(Pa*s)", "3e-7 m^3/(Pa*s)"], spacing = "log" }
[sampling]
method = "lhs"
n = 400
seed = 0
[analyses]
transmissibility = { model = "nonlinear", fmin = "0.5 Hz", fmax = "7 Hz", points = 10, amplitude = "1.5 mm" }
"""


def test_killed_sweep_leaves_no_dask_worker_and_writes_nothing_after(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(SWEEP)
    out = tmp_path / "out"
    out.mkdir()
    kill_while_working(["sweep", str(spec), "--out", str(out / "r.nc"), "--workers", "2"], out,
                       workers=2, cwd=tmp_path, after=3.0)
