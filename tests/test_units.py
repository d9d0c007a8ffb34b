"""airspring.units.to_si: quantities with units to SI floats, and errors a person can act on.

Expected values are exact unit definitions (SI brochure, NIST SP 811): 1 bar = 1e5 Pa,
1 L = 1e-3 m^3, 1 inch = 0.0254 m, 1 psi = 6894.757293168361 Pa, degC = K - 273.15,
degF = 5/9 (F - 32) degC. Conversions are one or two float multiplications: 1e-12 relative.
"""

from __future__ import annotations

import pytest

from airspring.errors import InputError
from airspring.units import UNITS, format_litres, format_si, to_si

REL = 1e-12  # a couple of float multiplications through pint's factors


@pytest.mark.parametrize("text, kind, expected", [
    ("5mm", "length", 5e-3),
    ("130 mm", "length", 0.130),
    ("  130 mm  ", "length", 0.130),
    ("5.1 inch", "length", 5.1 * 0.0254),
    ("3 bar", "pressure", 3e5),
    ("1 atm", "pressure", 101325.0),
    ("14.5 psi", "pressure", 14.5 * 6894.757293168361),
    ("2 L", "volume", 2e-3),
    ("875 cm^3", "volume", 875e-6),
    ("117.7 cm^2", "area", 117.7e-4),
    ("20 degC", "temperature", 293.15),
    ("0 degC", "temperature", 273.15),
    ("68 degF", "temperature", 293.15),
    ("293.15 K", "temperature", 293.15),
    ("120 kg", "mass", 120.0),
    ("9.81 m/s^2", "acceleration", 9.81),
    ("1.81e-5 Pa*s", "viscosity", 1.81e-5),
    ("1 mPa*s", "viscosity", 1e-3),
    ("287.05 J/(kg*K)", "gas_constant", 287.05),
    ("1.4e-7 m^3/(Pa*s)", "restriction", 1.4e-7),
    ("1.4e-2 L/(bar*s)", "restriction", 1.4e-2 * 1e-3 / 1e5),
    ("-0.134 m^2/m", "area_slope", -0.134),
    ("117.72 cm^2", "volume_slope", 117.72e-4),  # m^3/m is an area: kappa = A_s
    ("45 kN/m", "stiffness", 45e3),
    ("1 kN/mm", "stiffness", 1e6),
    ("10 Hz", "frequency", 10.0),
    ("2 ms", "time", 2e-3),
])
def test_conversions(text, kind, expected):
    assert to_si(text, kind) == pytest.approx(expected, rel=REL)


@pytest.mark.parametrize("value, expected", [(1.4, 1.4), (2, 2.0), ("1.4", 1.4), ("50 %", 0.5),
                                             ("1 m/m", 1.0)])
def test_dimensionless_accepts_bare_numbers(value, expected):
    out = to_si(value, "dimensionless")
    assert isinstance(out, float) and out == pytest.approx(expected, rel=REL)


def test_returns_plain_float():
    assert type(to_si("130 mm", "length")) is float


@pytest.mark.parametrize("value", [5, 5.0, "5"])
def test_bare_number_for_dimensional_kind(value):
    with pytest.raises(InputError) as info:
        to_si(value, "length", name="spring.height")
    msg = str(info.value)
    assert msg.startswith("spring.height = ")
    assert "units" in msg and "5 mm" in msg and " m)" in msg  # the fix, and the SI unit


@pytest.mark.parametrize("text, kind, unit", [("2 kg", "volume", "m^3"), ("3 bar", "length", "m"),
                                              ("1 L/s", "volume", "m^3"), ("130 mm", "pressure", "Pa")])
def test_wrong_dimension(text, kind, unit):
    with pytest.raises(InputError) as info:
        to_si(text, kind, name="some.key")
    msg = str(info.value)
    assert msg.startswith(f"some.key = {text!r}") and unit in msg and kind in msg


def test_unit_for_dimensionless_kind():
    with pytest.raises(InputError, match="gas.gamma = '5 mm'"):
        to_si("5 mm", "dimensionless", name="gas.gamma")


@pytest.mark.parametrize("text", ["abc", "", "2 LL", "3 barr"])
def test_unreadable(text):
    with pytest.raises(InputError) as info:
        to_si(text, "volume", name="reservoir.volume")
    msg = str(info.value)
    assert msg.startswith(f"reservoir.volume = {text!r}") and "volume" in msg[len("reservoir.volume"):]
    assert "L" in msg or "m^3" in msg  # says which units are expected


@pytest.mark.parametrize("value", [True, False, None, [1], {"a": 1}])
def test_not_a_number_or_string(value):
    with pytest.raises(InputError, match="must be"):
        to_si(value, "length", name="k")
    with pytest.raises(InputError, match="must be"):
        to_si(value, "dimensionless", name="k")


def test_input_error_is_a_value_error():
    with pytest.raises(ValueError):
        to_si("2 kg", "volume")


def test_every_kind_converts_its_own_unit():
    for kind, unit in UNITS.items():
        text = f"2.5 {unit}" if unit else "2.5"
        assert to_si(text, kind) == pytest.approx(2.5, rel=REL), kind


def test_format_si():
    assert format_si(0.13, "length") == "0.13 m"
    assert format_si(1.5, "dimensionless") == "1.5"
    assert to_si(format_si(2.01325e5, "pressure"), "pressure") == pytest.approx(2.01325e5, rel=REL)


@pytest.mark.parametrize("text, expected", [("60 rpm", 1.0), ("6.283185307179586 rad/s", 1.0)])
def test_angular_rates_as_frequency(text, expected):
    # Either the exact conversion (1 rev/s = 1 Hz, 2 pi rad/s = 1 Hz) or a clear refusal is right;
    # a silent factor of 2 pi is not.
    try:
        value = to_si(text, "frequency", name="excitation.frequency")
    except InputError:
        return
    assert value == pytest.approx(expected, rel=REL)


@pytest.mark.parametrize("volume, text", [(5e-4, "0.5 L"), (4.709123e-4, "0.4709 L"), (4e-3, "4 L"),
                                          (2.912e-5, "0.02912 L")])
def test_format_litres(volume, text):
    assert format_litres(volume) == text


# --- the disk cache of pint's parsed definitions (start-up, issue 18 item 4) ----------------------------
_CONVERT = ("import json; from airspring.units import to_si; "
            "print(json.dumps([to_si(t, k) for t, k in [('130 mm', 'length'), ('3 bar', 'pressure'), "
            "('20 degC', 'temperature'), ('2 L', 'volume'), ('1e-7 m^3/(Pa*s)', 'm^3/(Pa*s)'), "
            "('5 Hz', 'frequency')]]))")


def _convert_with_cache(folder) -> list[float]:
    import json
    import os
    import subprocess
    import sys

    env = dict(os.environ, AIRSPRING_UNIT_CACHE=str(folder))
    out = subprocess.run([sys.executable, "-c", _CONVERT], capture_output=True, text=True, env=env, timeout=60)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_unit_cache_is_written_and_gives_the_same_values(tmp_path):
    plain = _convert_with_cache("off")
    assert _convert_with_cache(tmp_path / "c") == plain  # builds and writes the cache
    assert list((tmp_path / "c").glob("*.pickle"))
    assert _convert_with_cache(tmp_path / "c") == plain  # reads it


def test_a_broken_unit_cache_only_costs_time(tmp_path):
    plain = _convert_with_cache("off")
    _convert_with_cache(tmp_path)
    for f in tmp_path.glob("*.pickle"):  # a file cut short (a process killed while writing it)
        f.write_bytes(f.read_bytes()[:100])
    assert _convert_with_cache(tmp_path) == plain
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    assert _convert_with_cache(blocked) == plain  # a cache folder that cannot be made
