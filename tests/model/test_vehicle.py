"""The vehicle components and their config tables: [wheel], [damper], [stops], [levelling]."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.errors import ConfigError, InputError
from airspring.config import parse_config
from airspring.config.toml_writer import suspension_to_toml
from airspring.model.vehicle import Damper, Levelling, Stops, Wheel

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "quarter_car.toml"


def _data():
    return tomllib.loads(EXAMPLE.read_text())


def test_example_reads_and_round_trips():
    s = air.load_config(EXAMPLE)
    assert s.is_quarter_car
    assert s.wheel == Wheel(mass=20.0, tyre_stiffness=150e3, tyre_damping=50.0)
    assert s.damper.coefficient == 300.0 and s.damper.is_linear
    assert s.levelling.into == "spring" and s.levelling.dead_band == pytest.approx(3e-3)
    # the default stop stiffness: 10 x 1.4 P A^2 / V
    P = s.static_pressure
    assert s.stop_stiffness == pytest.approx(14 * P * s.spring.area**2 / s.spring.volume, rel=1e-12)
    text = suspension_to_toml(s)
    assert parse_config(tomllib.loads(text)) == s
    assert 'fill_conductance = "0.05 dm^3/(s*bar)"' in text


def test_damper_table(tmp_path):
    csv = tmp_path / "damper.csv"
    csv.write_text("velocity [m/s],force [kN]\n-1,-0.5\n0,0\n0.2,0.4\n1,1.2\n")
    data = _data()
    data["damper"] = {"table": str(csv)}
    s = parse_config(data)
    assert s.damper.velocity == (-1.0, 0.0, 0.2, 1.0) and s.damper.force == (-500.0, 0.0, 400.0, 1200.0)
    assert parse_config(tomllib.loads(suspension_to_toml(s))) == s


@pytest.mark.parametrize("rows, message", [
    ("-1,-0.5\n0,0.1\n1,1\n", "zero velocity"),
    ("-1,0.5\n0,0\n1,1\n", "must not decrease"),
    ("0,0\n1,1\n", "span 0"),
    ("-1,-1\n1,1\n-0.5,0\n", "must increase"),
])
def test_damper_table_errors(tmp_path, rows, message):
    csv = tmp_path / "d.csv"
    csv.write_text("velocity [m/s],force [kN]\n" + rows)
    data = _data()
    data["damper"] = {"table": str(csv)}
    with pytest.raises(ConfigError, match=message):
        parse_config(data)


@pytest.mark.parametrize("table, key, value, message", [
    ("wheel", "mass", "-3 kg", "wheel.mass"),
    ("wheel", "tyre_stiffness", "200 kg", "wheel.tyre_stiffness"),
    ("wheel", "tyre_stifness", "200 kN/m", "did you mean 'tyre_stiffness'"),
    ("damper", "coefficient", "-1 N*s/m", "damper.coefficient"),
    ("stops", "stiffness", "0 N/m", "stops.stiffness"),
    ("levelling", "into", "tank", "levelling.into"),
    ("levelling", "critical_pressure_ratio", 1.2, "critical_pressure_ratio"),
    ("levelling", "dead_band", "0 mm", "levelling.dead_band"),
    ("levelling", "delay_kind", "pade", "delay_kind"),
])
def test_bad_values_name_the_key(table, key, value, message):
    data = _data()
    data[table][key] = value
    with pytest.raises(ConfigError, match=message):
        parse_config(data)


def test_missing_keys_and_needs():
    data = _data()
    del data["wheel"]["tyre_stiffness"]
    with pytest.raises(ConfigError, match="wheel.tyre_stiffness is missing"):
        parse_config(data)
    data = _data()
    del data["spring"]["max_height"]
    with pytest.raises(ConfigError, match=r"\[stops\] given but spring.max_height"):
        parse_config(data)
    data = _data()
    del data["load"]["mass"]
    data["spring"]["area"] = "117.72 cm^2"
    with pytest.raises(ConfigError, match=r"\[wheel\] given but load.mass"):
        parse_config(data)
    data = _data()
    data["damper"] = {}
    with pytest.raises(ConfigError, match="damper.coefficient"):
        parse_config(data)


def test_components_direct():
    with pytest.raises(InputError, match="not both or neither"):
        Damper()
    assert Stops().stiffness is None
    lv = Levelling(supply_pressure=8e5, fill_conductance=5e-10, exhaust_conductance=5e-10,
                   critical_pressure_ratio=0.4, dead_band=3e-3, delay=0.5)
    assert lv.delay_kind == "lag" and lv.into == "spring"


def test_named_parameters():
    s = air.load_config(EXAMPLE)
    assert s.parameter("wheel.tyre_stiffness") == 150e3
    assert s.with_parameter("damper.coefficient", 500.0).damper.coefficient == 500.0


def test_without_mass_drops_the_wheel():
    """The stiffness rig holds the spring unit alone: a quarter car's without_mass() has no wheel
    (it used to fail: [wheel] needs load.mass), and its linear model is the spring's with the
    damper's j w c beside it (as the nonlinear stiffness rig's; the closed forms used to drop it)."""
    s = air.load_config(EXAMPLE).with_pipe("cr1e-6")
    bare = s.without_mass()
    assert bare.mass is None and bare.wheel is None and bare.damper == s.damper
    k = air.LinearModel.from_suspension(bare).stiffness([1.0])
    k0 = air.LinearModel.from_suspension(s.replace(wheel=None, damper=None, stops=None, levelling=None)
                                         .without_mass()).stiffness([1.0])
    assert abs(k[0] / (k0[0] + 2j * np.pi * s.damper.coefficient) - 1) < 1e-12
