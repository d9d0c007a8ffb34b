"""Property-based tests (hypothesis) of the command line's argument types (airspring.cli.args).

Any text given to a type -> a value (finite, inside its limit in airspring.checks.LIMITS) or an
argparse.ArgumentTypeError of one line; through the parser, an error is exit status 2 with one line
naming the option. No other exception, no hang (each example under a time limit).
"""

from __future__ import annotations

import argparse
import io
import math
from contextlib import redirect_stderr

import pytest

pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

from airspring import checks  # noqa: E402
from airspring.cli import args  # noqa: E402
from airspring.cli.commands import build_parser  # noqa: E402
from airspring.units import to_si  # noqa: E402

FAST = settings(deadline=2000, max_examples=100, suppress_health_check=[HealthCheck.too_slow], derandomize=True,
                database=None)

FRAGMENTS = ["1", "0", "-1", "1e308", "1e200", "1e-308", "1e400", "99999999999999999999", "9**9**9", "10**400",
             " ", "mm", "m", "Hz", "rpm", "s", "ms", "m/s", "km/h", "m^3/(Pa*s)", "L", "kg", "nan", "inf", "*", "/",
             "^", "**", "(", ")", ",", "+", "e", ".", "_", "0x1f", "1_0"]
TEXT = st.one_of(st.text(max_size=60), st.lists(st.sampled_from(FRAGMENTS), max_size=8).map("".join),
                 st.integers(-10**30, 10**30).map(str), st.floats().map(repr))

#: Each type, and the limit its values must be inside (None: a list checked element-wise).
TYPES = {
    "LENGTH": (args.LENGTH, "length"),
    "HEIGHT": (args.HEIGHT, "height"),
    "AMPLITUDE": (args.AMPLITUDE, "amplitude"),
    "TIME": (args.TIME, "time"),
    "DURATION": (args.DURATION, "duration"),
    "FREQ": (args.FREQ, "frequency"),
    "RESTRICTION": (args.RESTRICTION, "restriction"),
    "VELOCITY": (args.VELOCITY, "speed"),
    "POINTS": (args.POINTS, "points"),
    "positive_int": (args.positive_int, "points"),
    "whole_number(0)": (args.whole_number(0), "whole"),
    "frequency_list": (args.frequency_list, "frequency"),
}


def _inside(value, limit: str) -> bool:
    lim = checks.LIMITS[limit]
    return math.isfinite(value) and (lim.lo < value if lim.lo_open else lim.lo <= value) and value <= lim.hi


@pytest.fixture(scope="module", autouse=True)
def _registry_built():
    to_si("1 mm", "length")


@settings(FAST, max_examples=240)
@given(name=st.sampled_from(sorted(TYPES)), text=TEXT)
def test_any_text_to_a_type(time_limit, name, text):
    parse, limit = TYPES[name]
    try:
        with time_limit():
            value = parse(text)
    except argparse.ArgumentTypeError as exc:
        assert "\n" not in str(exc) and str(exc)
        return
    values = value if isinstance(value, list) else [value]
    assert values and all(_inside(v, limit) for v in values), (name, text, value)
    if limit in ("points", "whole"):
        assert all(type(v) is int for v in values)


OPTIONS = [("stiffness", "--points"), ("stiffness", "--frequencies"), ("stiffness", "--amplitude"),
           ("stiffness", "--restriction"), ("stiffness", "--fmin"), ("step", "--duration"), ("step", "--size"),
           ("carding", "--frequency"), ("strategy", "--seed"), ("strategy", "--speed"), ("amplitude", "--steps"),
           ("amplitude", "--amplitudes")]


@pytest.fixture(scope="module")
def parser():
    return build_parser()


@settings(FAST, max_examples=80)
@given(option=st.sampled_from(OPTIONS), text=TEXT.filter(lambda t: not t.startswith("-") and "\x00" not in t))
def test_any_text_to_an_option(time_limit, parser, option, text):
    command, flag = option
    stderr = io.StringIO()
    try:
        with time_limit(), redirect_stderr(stderr):
            ns = parser.parse_args([command, "nieto2008", flag, text])
    except SystemExit as exc:
        err = stderr.getvalue().strip().splitlines()
        assert exc.code == 2
        assert err and f"argument {flag}" in err[-1], err
        return
    assert getattr(ns, flag.lstrip("-").replace("-", "_")) is not None
