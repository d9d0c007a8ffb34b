"""The package's process pool (:mod:`airspring.parallel`): ordered results, the serial path, the
default worker count, errors, and workers that die with their parent."""

import argparse
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import airspring
from airspring.errors import InputError
from airspring.parallel import available_cores, check_workers, run_parallel

SRC = str(Path(airspring.__file__).parent.parent)


def _square(x):
    return x * x


def _pid(_):
    return os.getpid()


def _fail(x):
    if x == 2:
        raise ValueError("task 2 fails")
    return x


def test_results_in_task_order():
    assert run_parallel(_square, range(7), workers=2) == [x * x for x in range(7)]
    assert run_parallel(_square, [], workers=2) == []


def test_one_worker_runs_in_this_process():
    assert run_parallel(_pid, range(3), workers=1) == [os.getpid()] * 3
    assert run_parallel(_pid, [0], workers=4) == [os.getpid()]  # a single task: no pool either


def test_workers_run_in_other_processes():
    pids = run_parallel(_pid, range(4), workers=2)
    assert os.getpid() not in pids and 1 <= len(set(pids)) <= 2


def test_default_workers_are_the_available_cores():
    assert check_workers(None) == available_cores() >= 1
    if hasattr(os, "sched_getaffinity"):
        assert available_cores() == len(os.sched_getaffinity(0))
    assert check_workers(3) == 3


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_bad_workers(bad):
    with pytest.raises(InputError, match=f"workers = {bad!r}"):
        run_parallel(_square, [1, 2], workers=bad)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_task_error_is_raised_here(workers):
    with pytest.raises(ValueError, match="task 2 fails"):
        run_parallel(_fail, range(5), workers=workers)


def test_progress_bar(capsys):
    assert run_parallel(_square, range(3), workers=1, progress=True, desc="squares") == [0, 1, 4]
    assert "squares" in capsys.readouterr().err


def test_strategy_cli_defaults_to_the_available_cores():
    from airspring.cli.strategy import add_cli

    ap = argparse.ArgumentParser(prog="airspring")
    sub = ap.add_subparsers(dest="command", required=True)
    add_cli(sub)
    assert ap.parse_args(["strategy", "nieto2008"]).workers is None
    assert ap.parse_args(["strategy", "nieto2008", "--workers", "3"]).workers == 3
    text = " ".join(sub.choices["strategy"].format_help().split())
    assert f"default: the cores available, {available_cores()} here" in text


SCRIPT = textwrap.dedent("""
    import os, sys, time
    from pathlib import Path

    from airspring.parallel import run_parallel


    def nap(arg):
        folder, seconds = arg
        Path(folder, str(os.getpid())).write_text("")
        time.sleep(seconds)
        return os.getpid()


    if __name__ == "__main__":
        run_parallel(nap, [(sys.argv[1], 60.0)] * 2, workers=2)
""")


def _alive(pid: int) -> bool:
    """Whether a process exists and is not a zombie (/proc where there is one)."""
    stat = Path(f"/proc/{pid}/stat")
    if Path("/proc/self").exists():
        try:
            state = stat.read_text().rpartition(")")[2].split()[0]
        except (FileNotFoundError, ProcessLookupError, IndexError):
            return False
        return state not in ("Z", "X")
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl(PR_SET_PDEATHSIG) is Linux only")
def test_workers_die_with_their_parent(tmp_path):
    script = tmp_path / "pool.py"
    script.write_text(SCRIPT)
    pids_dir = tmp_path / "pids"
    pids_dir.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    parent = subprocess.Popen([sys.executable, str(script), str(pids_dir)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while len(workers) < 2:
            if parent.poll() is not None:
                pytest.fail(f"the pool script exited ({parent.returncode}): {parent.stderr.read().decode()}")
            if time.monotonic() > deadline:
                pytest.fail("the workers did not start within 60 s")
            time.sleep(0.05)
            workers = [int(p.name) for p in pids_dir.iterdir()]
        assert all(_alive(pid) for pid in workers)
        parent.send_signal(signal.SIGKILL)
        parent.wait(10)
        deadline = time.monotonic() + 2.0
        while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        survivors = [pid for pid in workers if _alive(pid)]
        assert not survivors, f"workers {survivors} outlived their parent"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait(10)
        for pid in workers:  # only the workers this test started
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        parent.stderr.close()
