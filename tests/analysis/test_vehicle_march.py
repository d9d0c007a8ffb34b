"""The nonlinear vehicle marched over a road (airspring.analysis.vehicle_march), against outside truth:

- a full car of four identical corners with the centre of gravity in the middle, the same road under
  every wheel at the same time, is four quarter cars: its heave, travel and tyre load equal the
  quarter car's road run (airspring.analysis.quarter_car.road_run) to the marching tolerance, and it
  neither pitches nor rolls (to rounding);
- with two identical tracks a symmetric car pitches (the rear wheels' road a wheelbase later) but does
  not roll; linked corners with their links closed are the unlinked car;
- on a rough road the tyres lift and the springs reach their stops, counted; each corner's air is
  conserved to rounding, the levelling valves' air counted;
- a spring leaving its laws' range stops the run, naming the corner, the time and the height;
- at small amplitude the seats' Wk r.m.s. is the linear vehicle's (airspring.analysis.vehicle_road)
  within 4 % (acceptance: a 20 s run; one sample of the road scatters by 2-3 %).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.vehicle_march import vehicle_march
from airspring.config.reader import load_config
from airspring.config.vehicle_config import load_vehicle
from airspring.errors import SimulationError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def car():
    return load_vehicle(EXAMPLES / "full_car.toml")[0]


def test_symmetric_full_car_is_the_quarter_car(car):
    """examples/full_car.toml: four quarter_car.toml corners (pipe cr1e-6), 480 kg = 4 x 120 kg, the
    centre of gravity in the middle. One road (class C, 20 m/s, seed 0) under all four wheels, no
    delay. Measured: heave 4e-10, travel 3e-9, tyre load 7e-9 of their largest values; pitch and
    roll 5e-17 rad (the Newton solves' rounding)."""
    import warnings

    from airspring.analysis.quarter_car import road_run

    from airspring.signals.road import RoadExcitation

    T = 1.0
    road = RoadExcitation("C", 20.0, T, seed=0, interpolation="quintic")  # the quarter car's road run's
    res = vehicle_march(car, "C", 20.0, T, roads={c.name: road for c in car.corners})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the quarter car's thermal note
        q = road_run(load_config(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-6"), "C", 20.0, T).results[0]
    assert np.array_equal(q.t, res.t)
    for mine, theirs in ((res.body["heave"], q.x), (res.corners["FL"]["travel"], q.signals["travel"]),
                         (res.corners["RR"]["tyre_force"], q.signals["tyre_force"])):
        assert np.max(np.abs(mine - theirs)) < 1e-6 * np.max(np.abs(theirs))
    for c in res.corners.values():  # all four alike
        assert np.allclose(c["travel"], res.corners["FL"]["travel"], rtol=0, atol=1e-12)
    assert np.max(np.abs(res.body["pitch"])) < 1e-14
    assert np.max(np.abs(res.body["roll"])) < 1e-14


def test_identical_tracks_pitch_but_do_not_roll(car):
    res = vehicle_march(car, "C", 20.0, 0.5, coherence="full")
    assert np.max(np.abs(res.body["pitch"])) > 1e-4
    assert np.max(np.abs(res.body["roll"])) < 1e-14


def test_closed_links_are_the_unlinked_car():
    """examples/full_car_linked.toml (left-right pipes per axle) with its links' valves closed: one
    network per axle on the ports rig, the same motion as four separate corners (to the march's
    tolerance); open, the axles' air is shared and conserved per axle."""
    from dataclasses import replace

    linked = load_vehicle(EXAMPLES / "full_car_linked.toml")[0]
    closed = replace(linked, links=tuple(replace(k, valve="closed") for k in linked.links))
    unlinked = replace(linked, links=())
    a = vehicle_march(closed, "C", 20.0, 0.5, seed=2)
    b = vehicle_march(unlinked, "C", 20.0, 0.5, seed=2)
    for d in ("heave", "pitch", "roll"):
        assert np.max(np.abs(a.body[d] - b.body[d])) < 1e-6 * np.max(np.abs(b.body[d]))
    c = vehicle_march(linked, "C", 20.0, 0.5, seed=2)
    assert len(c.air) == 2 and c.air_mass_drift() < 1e-12
    assert np.max(np.abs(c.body["roll"] - b.body["roll"])) > 1e-3 * np.max(np.abs(b.body["roll"]))


def test_rough_road_lifts_the_tyres_and_reaches_the_stops(car):
    """Class E at 20 m/s: the tyres leave the road and the springs reach their stops (both counted,
    not refused); every corner's air is conserved to rounding, the levelling valves' in and out counted."""
    res = vehicle_march(car, "E", 20.0, 1.0, discard=0.0, levelling=True)
    cm = res.corner_measures()
    assert all(d["tyre_lift_fraction"] > 0.0 and d["first_lift_s"] is not None for d in cm.values())
    assert any(d["stop_contact_fraction"] > 0.0 for d in cm.values())
    for name, d in cm.items():
        c = res.corners[name]
        assert d["tyre_lift_fraction"] == pytest.approx(np.mean(~c["contact"]))
        assert np.all(c["tyre_force"][~c["contact"]] == -res.static_tyre_load[name])  # in flight: no load
    assert res.air_mass_drift() < 1e-12
    assert len(res.air) == 4


def test_leaving_the_height_range_names_the_corner(car):
    with pytest.raises(SimulationError,
                       match=r"corner '(FL|FR|RL|RR)': spring height z = .* mm at t = .* s left the physical"):
        vehicle_march(car, "H", 20.0, 1.0)


def test_the_result_follows_the_protocol(car, tmp_path):
    import json

    from airspring.io.results import check_result_dict

    res = vehicle_march(load_vehicle(EXAMPLES / "half_car.toml")[0], "B", 20.0, 0.5)
    d = json.loads(json.dumps(res.to_dict()))
    assert check_result_dict(d) == []
    assert set(d["pipes"]) == {"F", "R"} and d["seats"]["driver"]["windows"] == 0
    res.write_series(tmp_path / "series.csv")
    head = (tmp_path / "series.csv").read_text().splitlines()[0].split(",")
    assert head[:3] == ["time_s", "heave_m", "pitch_deg"] and "tyre_force_R_n" in head


@pytest.mark.acceptance
def test_small_amplitude_matches_the_linear_vehicle(car):
    """Class A at 10 m/s for 20 s, the tracks with the isotropic coherence in both: the seats' Wk r.m.s.
    against the linear vehicle's (Gaussian, frequency domain) within 4 %. Measured, marched / linear
    (driver, rear right), seeds 0-4: 1.024/1.012, 1.018/1.034, 0.994/0.987, 1.013/0.997, 1.014/1.007:
    one 20 s sample of the road against its expectation (the 2 s left out, the digital Wk filter)."""
    from airspring.analysis.vehicle_road import vehicle_road
    from airspring.model.vehicle_linear import VehicleLinear

    res = vehicle_march(car, "A", 10.0, 20.0)
    lin = vehicle_road(VehicleLinear.from_vehicle(car), "A", 10.0, 20.0).seats()
    for name, d in res.seat_measures().items():
        assert d["a_wz_wk_m_per_s2"] == pytest.approx(lin[name]["a_wz"], rel=0.04)
