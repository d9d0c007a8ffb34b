"""Fixtures shared across the test rooms: the two presets of Nieto et al. (2008), loaded once."""

import signal
from contextlib import contextmanager

import pytest

from airspring.config import load_config


@pytest.fixture(scope="session")
def mass_rig():
    """The preset ``nieto2008``: 120 kg at 1 bar, four pipes."""
    return load_config("nieto2008")


@pytest.fixture(scope="session")
def stiffness_rig():
    """The preset ``nieto2008-rig``: the stiffness rig, 3 bar, no mass, four pipes."""
    return load_config("nieto2008-rig")


@pytest.fixture(scope="session")
def single_pipe(mass_rig):
    """The mass rig with its largest-C_r pipe only (``cr1e-5``)."""
    return mass_rig.with_pipe("cr1e-5")


@contextmanager
def _time_limit(seconds: float = 5.0):
    """Raise TimeoutError instead of hanging (a SIGALRM after ``seconds``); hypothesis' deadline
    only measures an example after it returns, so a call that never returns is stopped this way."""
    def alarm(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@pytest.fixture(scope="session")
def time_limit():
    """A context manager factory: ``with time_limit(5): ...`` fails with TimeoutError after 5 s."""
    return _time_limit
