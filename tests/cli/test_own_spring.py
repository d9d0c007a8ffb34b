"""The command line on configs of one's own spring: no stroke limits, a truck spring (examples/truck.toml)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from airspring.cli import main
from airspring.config import load_config
from airspring.config.toml_writer import suspension_to_toml

TRUCK = Path(__file__).resolve().parents[2] / "examples" / "truck.toml"


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def no_stroke(tmp_path_factory):
    """The paper's mass rig, one pipe, with no stroke limits."""
    s = load_config("nieto2008").with_pipe("cr1e-5")
    s = s.replace(spring=dataclasses.replace(s.spring, min_height=None, max_height=None))
    path = tmp_path_factory.mktemp("cfg") / "no_stroke.toml"
    path.write_text(suspension_to_toml(s))
    assert "min_height" not in path.read_text() and load_config(path) == s
    return path


@pytest.mark.parametrize("command", [["linear"], ["stiffness", "--points", "4"], ["stiffness", "--model", "linear"],
                                     ["transmissibility", "--points", "4"], ["step", "--duration", "2s"],
                                     ["carding"]])
def test_config_without_stroke_limits_runs(capsys, no_stroke, command):
    code, out, err = run(capsys, command[0], no_stroke, *command[1:])
    assert code == 0, err
    assert out.strip()


def test_truck_example_is_its_own_spring():
    s = load_config(TRUCK)
    assert s.spring.height == pytest.approx(0.25, rel=1e-12)
    assert s.spring.volume == pytest.approx(3e-3, rel=1e-12)
    assert s.spring.area == pytest.approx(1500 * 9.81 / 5e5, rel=1e-12)  # from 1500 kg at 5 bar gauge
    assert s.spring.min_height is None and s.spring.max_height is None
    assert s.reservoir.volume == pytest.approx(20e-3, rel=1e-12)
    assert (s.pipe.diameter, s.pipe.length) == pytest.approx((10e-3, 1.0))


@pytest.mark.parametrize("command", [["linear"], ["stiffness", "--model", "linear"],
                                     ["transmissibility", "--points", "8"], ["step"]])
@pytest.mark.acceptance
def test_truck_example_runs(capsys, command):
    code, out, err = run(capsys, command[0], TRUCK, *command[1:])  # warnings (turbulent pipe) allowed
    assert code == 0, err
    assert out.strip()
