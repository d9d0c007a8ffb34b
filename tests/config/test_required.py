"""A config gives its own spring: no key of the hardware silently takes the paper's value.

Every missing key is a ConfigError naming it; a spring without stroke limits has none; only the
gas constants and gravity default.
"""

from __future__ import annotations

import math
import tomllib

import pytest

from airspring.errors import ConfigError, InputError
from airspring.config import parse_config
from airspring.model.components import AirSpring, Load
from airspring.model.suspension import Suspension

SPRING = {"height": "250 mm", "volume": "3 L", "area_slope": "-0.2 m^2/m"}


def config(spring: dict, load: dict | None = None) -> dict:
    load = {"mass": "1500 kg", "pressure": "5 bar"} if load is None else load
    return {"spring": dict(spring), "load": dict(load)}


def fails(data: dict) -> str:
    with pytest.raises(ConfigError) as info:
        parse_config(data)
    return str(info.value)


@pytest.mark.parametrize("key, example", [("height", '"130 mm"'), ("volume", '"0.875 L"'),
                                          ("area_slope", '"-0.134 m^2/m"')])
def test_each_missing_spring_key_is_named(key, example):
    spring = {k: v for k, v in SPRING.items() if k != key}
    msg = fails(config(spring))
    assert f"spring.{key} is missing" in msg and example in msg
    assert all(f"spring.{k} is missing" not in msg for k in SPRING if k != key)


def test_missing_volume_message():
    msg = fails(config({k: v for k, v in SPRING.items() if k != "volume"}))
    assert msg.startswith('spring.volume is missing: give the spring\'s volume at its static height, e.g. "0.875 L"')
    assert "spring.characterization" in msg  # the alternative


def test_no_spring_names_every_missing_key():
    msg = fails({"load": {"mass": "100 kg", "pressure": "1 bar"}})
    assert "spring.height is missing" in msg and "spring.volume is missing" in msg
    assert "spring.area_slope is missing" in msg


@pytest.mark.parametrize("load, spring_area, missing", [
    ({}, False, ["load.pressure", "spring.area"]),
    ({"pressure": "3 bar"}, False, ["spring.area"]),
    ({}, True, ["load.pressure"]),
])
def test_stiffness_rig_needs_pressure_and_area(load, spring_area, missing):
    spring = dict(SPRING, **({"area": "294.3 cm^2"} if spring_area else {}))
    msg = fails(config(spring, load))
    for key in missing:
        assert f"{key} is missing" in msg
    for key in {"load.pressure", "spring.area"} - set(missing):
        assert f"{key} is missing" not in msg
    assert "stiffness rig" in msg


def test_mass_alone_is_an_error():
    msg = fails(config(SPRING, {"mass": "1500 kg"}))
    assert "load.mass = '1500 kg' alone" in msg and "load.pressure" in msg and "spring.area" in msg


@pytest.mark.parametrize("load, spring_area", [({"mass": "1500 kg", "pressure": "5 bar"}, False),
                                               ({"mass": "1500 kg"}, True),
                                               ({"pressure": "5 bar"}, True)])
def test_two_of_mass_pressure_area_suffice(load, spring_area):
    spring = dict(SPRING, **({"area": "294.3 cm^2"} if spring_area else {}))
    s = parse_config(config(spring, load))
    assert s.spring.area == pytest.approx(1500 * 9.81 / 5e5, rel=1e-12)
    assert s.gauge_pressure == pytest.approx(5e5, rel=1e-12)


def test_no_stroke_limits_unless_given():
    s = parse_config(config(SPRING))
    assert s.spring.min_height is None and s.spring.max_height is None
    assert s.spring.stroke == (0.0, math.inf)
    # the newcomer's 250 mm spring is not measured against the paper's 90-175 mm stroke
    assert s.spring.height == pytest.approx(0.25, rel=1e-12)


def test_gas_and_gravity_keep_their_defaults():
    s = parse_config(config(SPRING))
    assert s.gas.temperature == pytest.approx(293.15) and s.gas.polytropic_index == 1.0
    assert s.load.gravity == 9.81


# --- the Python API -------------------------------------------------------------------------------
def test_airspring_requires_the_hardware_values():
    with pytest.raises(TypeError):
        AirSpring()  # no default height
    with pytest.raises(InputError, match=r"spring.area, spring.area_slope, spring.volume are missing"):
        AirSpring(height=0.13)
    with pytest.raises(InputError, match=r"^spring.volume is missing"):
        AirSpring(height=0.13, area=0.01, area_slope=-0.1)
    sp = AirSpring(height=0.13, area=0.01, area_slope=-0.1, volume=1e-3)
    assert sp.volume_slope == sp.area  # the bellows identity is the one default
    assert sp.min_height is None and sp.max_height is None


def test_load_and_suspension_have_no_paper_defaults():
    with pytest.raises(TypeError):
        Load(mass=120.0)  # no default pressure
    sp = AirSpring(height=0.13, area=0.01, area_slope=-0.1, volume=1e-3)
    with pytest.raises(TypeError):
        Suspension(spring=sp)  # no default load
    with pytest.raises(TypeError):
        Suspension()
    assert Suspension(spring=sp, load=Load(pressure=2e5)).gauge_pressure == 2e5


def test_characterization_needs_only_height(tmp_path):
    (tmp_path / "t.csv").write_text("height [mm],area [cm^2],volume [L]\n100,300,2.5\n300,280,3.5\n")
    data = tomllib.loads('[spring]\nheight = "250 mm"\ncharacterization = "t.csv"\n[load]\nmass = "1500 kg"\n')
    s = parse_config(data, base_dir=tmp_path)
    assert (s.spring.min_height, s.spring.max_height) == pytest.approx((0.1, 0.3))  # the table's range
    msg = fails({"spring": {"characterization": "t.csv"}, "load": {"mass": "1500 kg"}})
    assert "spring.height is missing" in msg and "spring.volume" not in msg
