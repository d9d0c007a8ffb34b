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


# -- the equivalent linearization (vehicle_report(..., equivalent=N), airspring vehicle --equivalent) --------


def _seats(rep):
    return {n: (d["a_wz"], d["n_mv"]) for n, d in rep.run.seats().items()}


def test_laminar_pipe_of_ratio_one_is_the_plain_linear_vehicle(rail):
    from dataclasses import replace

    from airspring.analysis.vehicle_equivalent import _laminar_pipe
    from airspring.analysis.vehicle_road import vehicle_road
    from airspring.model.vehicle_linear import VehicleLinear

    v = rail.linear.vehicle
    same = replace(v, corners=tuple(replace(c, suspension=c.suspension.replace(
        pipes=(_laminar_pipe(c.suspension.pipe, 1.0),))) for c in v.corners))
    run = vehicle_road(VehicleLinear.from_vehicle(same), rail.run.road_class, rail.run.speed, rail.run.duration)
    for n, d in run.seats().items():
        ref = rail.run.seats()[n]
        assert d["a_wz"] == pytest.approx(ref["a_wz"], rel=1e-9) and d["n_mv"] == pytest.approx(ref["n_mv"], rel=1e-9)


def test_tiny_road_gives_the_plain_linear_vehicle(rail):
    """The road scaled down 1e7 (band travel r.m.s. ~1e-10 m): the equivalent resistance tends to
    the linear one and the seats' Wk to the plain linear vehicle's (to 1e-6: harmonic balance of the
    describing function does not resolve amplitudes much below 1e-10 m, where k - 1 is ~5e-7)."""
    from dataclasses import replace

    from airspring.analysis.vehicle_equivalent import equivalent_vehicle
    from airspring.analysis.vehicle_road import vehicle_road
    from airspring.model.vehicle_linear import VehicleLinear

    s = 1e-14  # on the PSDs: 1e-7 on the amplitudes
    tiny = replace(rail.run, psd=rail.run.psd * s, rms=rail.run.rms * s ** 0.5)
    eq, rows = equivalent_vehicle(rail.linear.vehicle, tiny, rail.modes)
    assert len(rows) == 4 and all(abs(r["resistance_ratio"] - 1) < 1e-5 for r in rows)
    run = vehicle_road(VehicleLinear.from_vehicle(eq), rail.run.road_class, rail.run.speed, rail.run.duration)
    for n, d in run.seats().items():
        assert d["a_wz"] == pytest.approx(rail.run.seats()[n]["a_wz"], rel=1e-6)


def test_equivalent_closes_the_rail_cars_gap_to_the_march():
    """docs/full_car.md: the 302 s march gives Wk 0.189 and 0.365 m/s^2 (N_MV 1.25, 2.41); the
    linear vehicle 0.219 and 0.705 (1.55, 5.51); at the equivalent resistance 0.194 and 0.374."""
    vehicle, road = load_vehicle(EXAMPLES / "rail_car.toml")
    rep = vehicle_report(vehicle, road["road_class"], road["speed"], road["duration"], equivalent=2)
    wk = {n: d["a_wz"] for n, d in rep.run.seats().items()}
    assert 0.18 < wk["floor_centre"] < 0.20 and 0.35 < wk["floor_end"] < 0.40
    assert len(rep.equivalent) == 4 and all(r["resistance_ratio"] > 10 for r in rep.equivalent)
    assert not [n for n in rep.validity if n.kind in ("amplitude_mode", "small_amplitude_limit")]
    assert "equivalent linearization: corner FL" in rep.table() and rep.to_dict()["equivalent"][0]["corner"] == "FL"


def test_equivalent_leaves_laminar_corners_alone():
    vehicle, road = load_vehicle(EXAMPLES / "full_car.toml")
    plain = vehicle_report(vehicle, road["road_class"], road["speed"], road["duration"])
    eq = vehicle_report(vehicle, road["road_class"], road["speed"], road["duration"], equivalent=2)
    assert eq.equivalent == [] and _seats(eq) == _seats(plain)


def test_equivalent_refuses_a_bad_count(rail):
    from airspring.errors import InputError

    with pytest.raises(InputError, match="equivalent = -1"):
        vehicle_report(rail.linear.vehicle, "A", 30.0, 300.0, equivalent=-1)


def test_equivalent_refuses_an_orifice_corner_by_name(tmp_path):
    from airspring.errors import InputError

    shutil.copy(EXAMPLES / "rail_car.toml", tmp_path / "rail_car.toml")
    text = (EXAMPLES / "rail_corner.toml").read_text()
    (tmp_path / "rail_corner.toml").write_text(text.replace(
        'diameter = "10 mm"\nlength = "1.5 m"',
        'law = "orifice"\nsonic_conductance = "2.5 dm^3/(s*bar)"\ncritical_pressure_ratio = 0.3', 1))
    vehicle, road = load_vehicle(tmp_path / "rail_car.toml")
    with pytest.raises(InputError, match=r"vehicle.corners.FL: pipe 'pipe' \(law 'orifice'\) has no diameter"):
        vehicle_report(vehicle, road["road_class"], road["speed"], road["duration"], equivalent=1)
