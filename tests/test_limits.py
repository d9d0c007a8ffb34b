"""Regression tests of issue 8 (input hardening): each bad input of the issue is refused cleanly,
naming the key or option and what is allowed; nothing is evaluated, nothing hangs, no NaN.

Limits: airspring.checks.LIMITS (docs/limits.md). Grammar: airspring.units.to_si.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from airspring import checks
from airspring.cli import main
from airspring.errors import ConfigError, InputError, SimulationError, ValidityWarning
from airspring.config import load_config
from airspring.signals.excitation import Sine, Step
from airspring.solvers.simulate import simulate
from airspring.units import MAX_LENGTH, to_si

SPRING = """
[spring]
height = "130 mm"
area = "117.7 cm^2"
area_slope = "-0.134 m^2/m"
volume = "0.875 L"
[load]
pressure = "3 bar"
"""
PIPE = """
[reservoir]
volume = "1 L"
[pipe]
restriction = "1e-8 m^3/(Pa*s)"
"""


def config(tmp_path, text):
    path = tmp_path / "c.toml"
    path.write_text(text)
    return path


def fails(tmp_path, text) -> str:
    with pytest.raises(ConfigError) as info:
        load_config(config(tmp_path, text))
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def run(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    return code, capsys.readouterr().err


# --- extreme but parseable values: LinAlgError before -------------------------------------------
def test_restriction_1e308_in_a_config(tmp_path):
    msg = fails(tmp_path, SPRING + PIPE.replace('"1e-8 m^3/(Pa*s)"', '"1e308 m^3/(Pa*s)"'))
    assert msg.startswith("pipe.restriction = 1e+308 m^3/(Pa*s): must be in [1e-18 m^3/(Pa*s), 1 m^3/(Pa*s)]")


def test_volume_1e_308_litres(tmp_path):
    msg = fails(tmp_path, SPRING.replace('"0.875 L"', '"1e-308 L"'))
    assert msg.startswith("spring.volume = ") and "must be in [1e-06 m^3, 10 m^3]" in msg
    msg = fails(tmp_path, SPRING + PIPE.replace('"1 L"', '"1e-308 L"'))
    assert msg.startswith("reservoir.volume = ") and "[1e-06 m^3, 10 m^3]" in msg


def test_restriction_from_diameter_and_length_is_limited_too(tmp_path):
    # Poiseuille (eq. 14) for D = 1 m, l = 0.1 mm: C_r = pi D^4 / (128 mu l) ~ 1e7 m^3/(Pa*s)
    pipe = PIPE.replace('restriction = "1e-8 m^3/(Pa*s)"', 'diameter = "1 m"\nlength = "0.1 mm"')
    msg = fails(tmp_path, SPRING + pipe)
    assert "pipe.diameter = 1 m" in msg and "pipe.length = 0.0001 m" in msg and "C_r" in msg
    assert "must be in [1e-18 m^3/(Pa*s), 1 m^3/(Pa*s)]" in msg


def test_restriction_1e308_on_the_command_line(capsys):
    code, err = run(capsys, "stiffness", "nieto2008-rig", "--restriction", "1e308")
    assert code == 2 and "argument --restriction" in err and "[1e-18 m^3/(Pa*s), 1 m^3/(Pa*s)]" in err
    assert "Traceback" not in err and "LinAlgError" not in err


# --- OverflowError on 10**400, hangs on 9**9**9 and long strings --------------------------------
@pytest.mark.parametrize("text", ["10**400 mm", "9**9**9 mm", "2+3 mm", "1e308*10 mm", "(2) mm", "5 barr",
                                  "1" * 5000 + " mm", "1 " + "m*" * 3000 + "m"])
def test_no_expression_is_evaluated(tmp_path, time_limit, text):
    with time_limit(5):
        with pytest.raises(InputError, match="cannot read it as a quantity"):
            to_si(text, "length", name="spring.height")
        msg = fails(tmp_path, SPRING.replace('"130 mm"', f'"{text}"'))
    assert msg.startswith("spring.height = ") and len(msg) < 300


@pytest.mark.parametrize("text", ["10**400 mm", "9**9**9 mm", "1" * 5000 + " mm"])
def test_no_expression_is_evaluated_on_the_command_line(capsys, time_limit, text):
    with time_limit(5):
        code, err = run(capsys, "stiffness", "nieto2008-rig", "--amplitude", text)
    assert code == 2 and "argument --amplitude" in err and "cannot read it as a quantity" in err
    assert len(err) < 400


def test_length_limit():
    assert to_si("1" * (MAX_LENGTH - 3) + " mm", "length") > 0
    with pytest.raises(InputError, match=f"longer than {MAX_LENGTH} characters"):
        to_si("1" * (MAX_LENGTH - 2) + " mm", "length")


@pytest.mark.parametrize("value", ["1e400 mm", "-1e400 mm", 10**400, "inf mm", "1e300 km^4"])
def test_overflow_is_must_be_finite(value):
    kind = "dimensionless" if isinstance(value, int) else ("length" if "^4" not in value else "m^4")
    with pytest.raises(InputError, match="spring.height = .*: must be finite"):
        to_si(value, kind, name="spring.height")


@pytest.mark.parametrize("text, kind, expected", [
    ("2.5 dm^3/(s*bar)", "restriction", 2.5e-3 / 1e5), ("3e-7 kg/(s*Pa)", "kg/(s*Pa)", 3e-7),
    ("9.81 m/s**2", "acceleration", 9.81), ("2 µm", "length", 2e-6), ("1 N m", "N*m", 1.0),
    ("1 N*m^-1", "stiffness", 1.0), ("+.5 L", "volume", 5e-4), ("5.E2 mm", "length", 0.5),
])
def test_more_valid_forms(text, kind, expected):
    assert to_si(text, kind) == pytest.approx(expected, rel=1e-12)


# --- --points huge: ValueError: Maximum allowed size exceeded before ---------------------------
@pytest.mark.parametrize("points", ["99999999999999999999", "1000001", "0", "1e3", "-5"])
def test_points_out_of_range(capsys, points):
    code, err = run(capsys, "stiffness", "nieto2008-rig", "--points", points)
    assert code == 2 and "argument --points" in err and "must be a whole number in [1, 1000000]" in err


# --- NaN or inf in output with exit 0 before ---------------------------------------------------
@pytest.mark.parametrize("argv", [("stiffness", "nieto2008-rig", "--frequencies", "1e308", "--model", "linear"),
                                  ("transmissibility", "nieto2008", "--frequencies", "1e200"),
                                  ("stiffness", "nieto2008-rig", "--frequencies", "1,nan"),
                                  ("transmissibility", "nieto2008", "--fmax", "1e200 Hz")])
def test_frequencies_out_of_range(capsys, argv):
    code, err = run(capsys, *argv)
    assert code == 2 and ("[0.0001 Hz, 10000 Hz]" in err or "must be finite" in err)
    assert "nan" not in capsys.readouterr().out


def test_excitations_check_the_limits_too():
    with pytest.raises(InputError, match=r"frequency = 1e\+308 Hz: must be in \[0.0001 Hz, 10000 Hz\]"):
        Sine(1e-3, 1e308)
    with pytest.raises(InputError, match=r"amplitude = 0 m: must be > 0"):
        Sine(0.0, 1.0)


# --- the table itself --------------------------------------------------------------------------
def test_limits_cover_real_suspensions(mass_rig, stiffness_rig, tmp_path):
    # the presets, and a truck and a rail spring, pass; the extreme ends of each range pass
    load_config(Path(__file__).resolve().parents[1] / "examples" / "truck.toml")
    rail = SPRING.replace('"130 mm"', '"300 mm"').replace('"117.7 cm^2"', '"0.2 m^2"').replace(
        '"0.875 L"', '"60 L"').replace('"-0.134 m^2/m"', '"-1 m^2/m"') + PIPE.replace('"1 L"', '"200 L"')
    assert load_config(config(tmp_path, rail)).spring.area == pytest.approx(0.2)
    for name, lim in checks.LIMITS.items():
        for x in (lim.hi,) + (() if lim.lo_open else (lim.lo,)):
            check = checks.whole if isinstance(lim.hi, int) else checks.within
            assert check("x", x, name) == x


def test_within_messages():
    with pytest.raises(InputError, match=r"^reservoir.volume = -0.001 m\^3: must be > 0, within \[1e-06 m\^3"):
        checks.within("reservoir.volume", -1e-3, "volume")
    with pytest.raises(InputError, match=r"^load.mass = 1e\+07 kg: must be in \[0.001 kg, 1e\+06 kg\]"):
        checks.within("load.mass", 1e7, "mass")
    with pytest.raises(InputError, match=r"must be finite"):
        checks.within("load.mass", float("nan"), "mass")
    with pytest.raises(InputError, match=r"^n = '1e3': must be a whole number in \[1, 1000000\]"):
        checks.whole("n", "1e3", "points")


# --- a solver that fails says under which input ------------------------------------------------
def test_solver_failure_names_the_pipe_and_the_excitation(mass_rig):
    sus = mass_rig.with_pipe("cr1e-8")
    with pytest.raises(SimulationError) as info:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            simulate(sus, Step(80e-3), 1.0)
    msg = str(info.value)
    assert "pipe 'cr1e-8'" in msg and "under a Step excitation (size = 80 mm" in msg


def test_amplitude_options_use_the_amplitude_limits(capsys):
    from airspring.cli import main

    # 200 m is a length, but no excitation amplitude: the option's own limits apply (argparse: exit 2)
    for args in (["stiffness", "nieto2008-rig", "--amplitude", "200 m", "--frequencies", "1"],
                 ["carding", "nieto2008-rig", "--amplitude", "-5 mm"]):
        with pytest.raises(SystemExit) as exc:
            main(args)
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert "--amplitude" in err and "(0 m, 10 m]" in err
