"""The vehicle config ([vehicle], airspring.config.vehicle_config): the examples load, and every
mistake names its key, its value and what is allowed."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from airspring.config.vehicle_config import load_vehicle, parse_vehicle_config
from airspring.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_examples_load():
    v, road = load_vehicle(EXAMPLES / "full_car.toml")
    assert v.kind == "full_car" and [c.name for c in v.corners] == ["FL", "FR", "RL", "RR"]
    assert [c.track for c in v.corners] == ["left", "right", "left", "right"]
    assert v.corners[0].x == pytest.approx(1.2) and v.corners[2].x == pytest.approx(-1.2)
    assert v.corners[0].y == pytest.approx(0.7) and v.corners[1].y == pytest.approx(-0.7)
    assert [s.name for s in v.seats] == ["driver", "rear_right"]
    assert road == {"road_class": "B", "speed": 20.0, "duration": 300.0, "coherence": "isotropic"}
    h, _ = load_vehicle(EXAMPLES / "half_car.toml")
    assert h.kind == "half_car" and [c.suspension.name for c in h.corners] == ["cr1e-6", "cr1e-5"]
    r, road = load_vehicle(EXAMPLES / "rail_car.toml")  # a corner with one pipe needs no `pipe`
    assert r.corners[3].x == pytest.approx(-4.5) and road["road_class"] == "A"


def _doc(**changes):
    data = tomllib.loads((EXAMPLES / "half_car.toml").read_text())
    veh = data["vehicle"]
    for path, value in changes.items():
        node = veh
        *head, last = path.split("__")
        for k in head:
            node = node[k]
        if value is None:
            del node[last]
        else:
            node[last] = value
    return data


@pytest.mark.parametrize("changes, message", [
    ({"body__mass": None}, r"vehicle.body.mass is missing: give it with units, e.g. \"1000 kg\""),
    ({"body__mass": "240"}, r"vehicle.body.mass"),
    ({"body__masss": "1 kg"}, r"unknown key 'vehicle.body.masss' \(did you mean 'mass'\?\)"),
    ({"kind": "tram"}, r"vehicle.kind = 'tram': must be one of 'half_car', 'full_car'"),
    ({"front_axle": "3 m"}, r"vehicle.front_axle = 3 m: the centre of gravity must lie between the axles"),
    ({"track_width": "1.4 m"}, r"vehicle.track_width: a half_car has one track"),
    ({"corners__R": None}, r"a half_car needs \[vehicle.corners.R\]"),
    ({"corners__X": {"config": "quarter_car.toml"}}, r"unknown key 'vehicle.corners.X'"),
    ({"corners__F__pipe": None}, r"vehicle.corners.F: its spring has 4 pipes \(cr1e-8, cr1e-7, cr1e-6, cr1e-5\): choose one"),
    ({"corners__F__pipe": "cr9"}, r"vehicle.corners.F.pipe: pipe = 'cr9': no such pipe"),
    ({"corners__F__config": "nowhere.toml"}, r"vehicle.corners.F.config = 'nowhere.toml': .*no such file"),
    ({"body__mass": "300 kg"}, r"vehicle.body.mass = 300 kg: the corners carry 240 kg"),
    ({"seats__driver__w": "1 m"}, r"unknown key 'vehicle.seats.driver.w'"),
    ({"road__coherence": "partial"}, r"vehicle.road.coherence = 'partial': must be one of 'isotropic', 'none', 'full'"),
])
def test_errors_name_the_key(changes, message):
    with pytest.raises(ConfigError, match=message):
        parse_vehicle_config(_doc(**changes), base_dir=EXAMPLES)


def test_no_vehicle_table():
    with pytest.raises(ConfigError, match=r"no \[vehicle\] table"):
        parse_vehicle_config({"spring": {}})


def test_inline_corner_equals_the_file():
    inline = tomllib.loads((EXAMPLES / "quarter_car.toml").read_text())
    inline.pop("title")
    data = _doc(corners__F={**inline, "pipe": "cr1e-6"})
    v, _ = parse_vehicle_config(data, base_dir=EXAMPLES)
    ref, _ = parse_vehicle_config(_doc(), base_dir=EXAMPLES)
    assert v.corners[0].suspension == ref.corners[0].suspension
    with pytest.raises(ConfigError, match=r"vehicle.corners.F: config = 'quarter_car.toml' and inline tables \(spring\)"):
        parse_vehicle_config(_doc(corners__F__spring={"height": "1 m"}), base_dir=EXAMPLES)
