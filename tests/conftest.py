"""Fixtures shared across the test rooms: the two presets of Nieto et al. (2008), loaded once."""

import pytest

from airspring.io.config import load_config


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
