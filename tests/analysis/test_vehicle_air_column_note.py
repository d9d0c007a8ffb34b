"""The linear vehicle's ``amplitude_mode`` note (airspring.diagnostics.linear_notes.air_column_notes):
a rail car whose corners' air columns (Helmholtz modes near 4.7 Hz, inside Wk's band) are damped by
the turbulent `pipe` law carries it, in the text and the JSON, with the modes' frequency and damping
ratio, the corners' travel and the seats' share of the Wk mean square near the modes; the same car
with the laminar law (the same linear vehicle: its conductance does not depend on the amplitude)
does not."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from airspring.analysis.vehicle import vehicle_report
from airspring.config.vehicle_config import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _report(path):
    vehicle, road = load_vehicle(path)
    return vehicle_report(vehicle, road["road_class"], road["speed"], road["duration"])


@pytest.fixture(scope="module")
def rail():
    return _report(EXAMPLES / "rail_car.toml")


@pytest.fixture(scope="module")
def laminar(tmp_path_factory):
    d = tmp_path_factory.mktemp("laminar_rail")
    shutil.copy(EXAMPLES / "rail_car.toml", d / "rail_car.toml")
    text = (EXAMPLES / "rail_corner.toml").read_text()
    (d / "rail_corner.toml").write_text(text.replace('length = "1.5 m"', 'length = "1.5 m"\nlaw = "laminar"\n'
                                                                        'inertance = true', 1))
    return _report(d / "rail_car.toml")


def test_rail_car_carries_the_air_column_note(rail):
    notes = [n for n in rail.validity if n.kind == "amplitude_mode"]
    assert len(notes) == 1
    n = notes[0]
    air = [m for m in rail.modes if m.name.startswith("pneumatic")]
    assert n.value == pytest.approx(min(m.frequency for m in air), rel=1e-12)
    assert 4.0 < n.value < 5.0
    assert "damping ratio 0.0307-0.0347" in n.message and "'pipe'" in n.message
    assert "floor_end" in n.message and "--march" in n.message
    assert "NOTE: " + n.message in rail.table()
    kinds = [d["kind"] for d in rail.to_dict()["validity"]]
    assert "amplitude_mode" in kinds


def test_laminar_corners_have_the_same_linear_car_and_no_note(rail, laminar):
    assert not [n for n in laminar.validity if n.kind in ("amplitude_mode", "small_amplitude_limit")]
    # the laminar law's linearization is the `pipe` law's zero-amplitude limit: the same modes
    for a, b in zip(rail.modes, laminar.modes):
        assert b.frequency == pytest.approx(a.frequency, rel=1e-9)
    assert laminar.run.seats()["floor_end"]["n_mv"] == pytest.approx(rail.run.seats()["floor_end"]["n_mv"], rel=1e-9)


def test_full_car_without_air_columns_has_no_note():
    rep = _report(EXAMPLES / "full_car.toml")
    assert not [n for n in rep.validity if n.kind == "amplitude_mode"]
