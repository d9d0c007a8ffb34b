"""The (1 - cos) bump: the excitation, and the bump response on the mass rig and the quarter car."""

from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.errors import InputError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "quarter_car.toml"


def test_bump_excitation_and_its_rate():
    b = air.Bump(0.03, 0.5, 5.0, time=0.2)
    assert b.duration == pytest.approx(0.1)
    t = np.linspace(0.0, 0.5, 5001)
    y = b(t)
    assert y[t < 0.2].max() == 0.0 and y[t > 0.3].max() == 0.0
    assert y.max() == pytest.approx(0.03, rel=1e-6)
    assert float(b(0.25)) == pytest.approx(0.03)
    for tk in (0.21, 0.23, 0.25, 0.29):
        fd = (float(b(tk + 1e-7)) - float(b(tk - 1e-7))) / 2e-7
        assert b.rate(tk) == pytest.approx(fd, rel=1e-6)
    assert b.breakpoints(0.0, 1.0) == [0.2, pytest.approx(0.3)]
    with pytest.raises(InputError, match="bump height = 0"):
        air.Bump(0.0, 0.5, 5.0)
    with pytest.raises(InputError, match="speed"):
        air.Bump(0.01, 0.5, -1.0)


@pytest.mark.parametrize("config", ["nieto2008", str(EXAMPLE)])
def test_small_bump_nonlinear_tends_to_linear(config):
    """The nonlinear bump response of the mass rig and of the quarter car tends to the linear one
    as the height falls: its difference relative to the peak is about 1 % at 1 mm and falls in
    proportion to the height (the nonlinearity is second order: relative error ~ height)."""
    s = air.load_config(config).with_pipe("cr1e-6")
    rel = []
    for h in (1e-3, 0.25e-3):
        lin = air.bump_response(s, h, 0.5, 5.0, 2.0, model="linear", n_points=801)
        non = air.bump_response(s, h, 0.5, 5.0, 2.0, n_points=801)
        peak = np.max(np.abs(lin.x[0]))
        assert peak > 0.1 * h
        rel.append(np.max(np.abs(non.x[0] - lin.x[0])) / peak)
        assert lin.x_final[0] == 0.0 and non.x_final[0] == 0.0
    assert rel[0] < 0.02
    assert 2.5 < rel[0] / rel[1] < 6.0  # ~4 for a quarter of the height


def test_bump_needs_a_mass():
    with pytest.raises(InputError, match="sprung mass"):
        air.bump_response(air.load_config("nieto2008-rig"), 0.01)
