"""The one Suspension -> TOML writer is the exact inverse of the config reader."""

from __future__ import annotations

import random
import tomllib

import numpy as np
import pytest

from airspring.errors import InputError
from airspring.config.reader import load_config, parse_config, spring_to_toml as legacy_spring_to_toml
from airspring.config.toml_writer import quantity_text, spring_to_toml, suspension_to_toml
from airspring.model.components import AirSpring, Load, Pipe, Reservoir, SpringTable
from airspring.model.suspension import Suspension
from airspring.physics.gas import Gas
from airspring.units import UNITS, to_si


def round_trip(s: Suspension, base_dir=None, **kw) -> Suspension:
    text = suspension_to_toml(s, **kw)
    return parse_config(tomllib.loads(text), base_dir=base_dir)


SPRING = AirSpring(height=0.25, area=1500 * 9.81 / 5e5, area_slope=-0.2, volume=3e-3)


def _constructed():
    out = {
        "closed, stiffness rig": Suspension(spring=SPRING, load=Load(pressure=5e5)),
        "closed, mass": Suspension(spring=SPRING, load=Load(mass=1500.0, pressure=5e5)),
        "one pipe D l": Suspension(spring=SPRING, load=Load(mass=1500.0, pressure=5e5), reservoir=Reservoir(20e-3),
                                   pipes=(Pipe(diameter=10e-3, length=1.0),)),
        "several pipes": Suspension(
            spring=AirSpring(height=0.1234567891234, area=1.1e-2, area_slope=0.0, volume=7.7e-4,
                             volume_slope=1.3e-2, min_height=0.1, max_height=0.2),
            load=Load(mass=1.1e-2 * 2.2e5 / 9.80665, pressure=2.2e5, gravity=9.80665),
            reservoir=Reservoir(1.0 / 3 * 1e-3),
            pipes=(Pipe("thin", diameter=2.7e-3, length=0.5), Pipe("given", restriction=3.3e-8),
                   Pipe("given+d", restriction=1.0 / 7 * 1e-6, diameter=4e-3), Pipe("pipe", restriction=1e-7),
                   Pipe("1.5 mm", diameter=1.5e-3, length=2.0))),
        "gas settings": Suspension(spring=SPRING, load=Load(pressure=4.321e5, gravity=9.8),
                                   gas=Gas(temperature=250.123, gamma=1.3, polytropic_index=1.2,
                                           gas_constant=296.8, viscosity=1.7e-5, atmospheric_pressure=95e3),
                                   reservoir=Reservoir(5e-3), pipes=(Pipe("a", restriction=2e-7),)),
        "only a max height": Suspension(spring=AirSpring(height=0.13, area=1e-2, area_slope=-0.1, volume=1e-3,
                                                         max_height=0.2), load=Load(pressure=1e5)),
    }
    rng = random.Random(20080313)
    for i in range(12):
        area, pg = rng.uniform(5e-3, 5e-2), rng.uniform(0.5e5, 8e5)
        height = rng.uniform(0.05, 0.4)
        spring = AirSpring(height=height, area=area, area_slope=rng.uniform(-0.05, 0.05),
                           volume=rng.uniform(0.5e-3, 5e-3),
                           volume_slope=area * rng.uniform(0.9, 1.1),
                           min_height=height * rng.uniform(0.9, 1.0) if i % 2 else None,
                           max_height=height * rng.uniform(1.0, 1.1) if i % 3 else None)
        mass = area * pg / 9.81 * rng.uniform(0.999, 1.001) if i % 2 else None
        out[f"random {i}"] = Suspension(
            spring=spring, load=Load(mass=mass, pressure=pg),
            gas=Gas(temperature=rng.uniform(250, 330), polytropic_index=rng.uniform(1.0, 1.4)),
            reservoir=Reservoir(rng.uniform(0.5e-3, 30e-3)),
            pipes=tuple(Pipe(f"p{j}", restriction=10 ** rng.uniform(-10, -5)) if j % 2 else
                        Pipe(f"p{j}", diameter=rng.uniform(1e-3, 12e-3), length=rng.uniform(0.2, 3))
                        for j in range(1 + i % 3)))
    return out


CONSTRUCTED = _constructed()


@pytest.mark.parametrize("name", ["nieto2008", "nieto2008-rig"])
def test_presets_round_trip(name):
    s = load_config(name)
    assert round_trip(s) == s
    for v in s.variants():
        assert round_trip(v) == v


@pytest.mark.parametrize("name", list(CONSTRUCTED))
def test_constructed_suspensions_round_trip(name):
    s = CONSTRUCTED[name]
    assert round_trip(s, comment="a\nb", title="t \"q\"", description="d") == s


def test_characterization_written_as_its_csv(tmp_path):
    (tmp_path / "tab.csv").write_text("height [mm],area [cm^2],volume [L]\n100,300,2.5\n200,290,3\n300,280,3.5\n")
    data = {"spring": {"height": "250 mm", "characterization": "tab.csv"}, "load": {"mass": "1500 kg"}}
    s = parse_config(data, base_dir=tmp_path)
    text = suspension_to_toml(s)
    assert 'characterization = "tab.csv"' in text and "area_slope" not in text
    assert parse_config(tomllib.loads(text), base_dir=tmp_path) == s
    # a table built in Python has no file to name
    table = SpringTable((0.1, 0.3), (0.03, 0.028), (2.5e-3, 3.5e-3))
    with pytest.raises(InputError, match="not read from a CSV"):
        suspension_to_toml(s.replace(spring=AirSpring(height=0.25, table=table)))


def test_notes_and_comment():
    s = CONSTRUCTED["several pipes"]
    text = suspension_to_toml(s, comment="top line", notes={"spring.volume": "measured",
                                                             "pipes.given.restriction": "from a test"})
    assert text.startswith("# top line\n")
    assert any(line.startswith("volume = ") and line.endswith("# measured") for line in text.splitlines())
    assert any(line.endswith("# from a test") for line in text.splitlines())
    assert round_trip(s) == s


def test_spring_alone_and_the_legacy_alias():
    text = spring_to_toml(SPRING, comment="fitted")
    assert text.startswith("# fitted\n[spring]\n")
    load = '[load]\npressure = "5 bar"\n'
    assert parse_config(tomllib.loads(text + load)).spring == SPRING
    old = legacy_spring_to_toml(SPRING.height, SPRING.area, SPRING.area_slope, SPRING.volume, SPRING.volume_slope,
                                comment="fitted")
    assert old == text


@pytest.mark.parametrize("kind", sorted(set(UNITS) - {"dimensionless"}))
def test_quantity_text_is_exact(kind):
    rng = np.random.default_rng(7)
    values = list(10.0 ** rng.uniform(-12, 7, 200)) + [0.13, 0.175, 2e-3, 1e5, 293.15, 1 / 3]
    if kind in ("area_slope", "volume_slope"):
        values += [-v for v in values[:50]] + [0.0]
    for v in values:
        text = quantity_text(float(v), kind)
        assert to_si(text, kind) == float(v), (v, text)


def test_quantity_text_prefers_readable_units():
    assert quantity_text(to_si("130 mm", "length"), "length") == "130 mm"
    assert quantity_text(to_si("2 L", "volume"), "volume") == "2 L"
    assert quantity_text(3e5, "pressure") == "3 bar"
    assert quantity_text(293.15, "temperature") == "20 degC"
    assert quantity_text(1.37202235e-07, "restriction") == "1.37202235e-07 m^3/(Pa*s)"
    # 0.175 is not what "175 mm" reads as: SI keeps it exact and short
    assert quantity_text(0.175, "length") == "0.175 m"
