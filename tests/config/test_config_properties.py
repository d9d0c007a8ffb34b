"""Property-based tests (hypothesis) of the quantity parser and the config reader.

Properties: any text given as a quantity -> a finite float, or an InputError (no other exception,
no hang: each example has a deadline); any TOML document -> a Suspension with finite numbers, or a
ConfigError of one line; a random value in any real key of a valid config -> a Suspension with
finite numbers, or a ConfigError of one line naming that key. Bounded: about 500 examples in all.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import fields, is_dataclass
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

from airspring import checks  # noqa: E402
from airspring.errors import ConfigError, InputError  # noqa: E402
from airspring.config.reader import SCHEMA, TOP_LEVEL, parse_config  # noqa: E402
from airspring.model.suspension import Suspension  # noqa: E402
from airspring.units import MAX_LENGTH, UNITS, to_si  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: A per-example time limit that catches a hang (a string evaluated as an expression), not a
#: speed requirement: a parse takes well under a millisecond once pint's registry is built.
DEADLINE = 2000  # [ms]
FAST = settings(deadline=DEADLINE, max_examples=120, suppress_health_check=[HealthCheck.too_slow],
                derandomize=True, database=None)

UNIT_WORDS = ["mm", "m", "cm", "km", "inch", "L", "dm", "bar", "Pa", "kPa", "psi", "atm", "kg", "g", "degC",
              "degF", "K", "Hz", "rpm", "rad", "s", "ms", "min", "N", "J", "W", "%", "foo", "pc", "e", "pi",
              "nan", "inf", "µm", "m2", "_", "ℓ"]
OPERATORS = ["*", "/", "^", "**", "(", ")", " ", "+", "-", ".", ",", "e", "E", "=", "[", "]", "!", "\\", "\n"]
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.integers(min_value=-10**500, max_value=10**500).map(str),
                    st.sampled_from(["1", "0", "-0", ".5", "5.", "1e308", "1e400", "1e-400", "9**9**9", "10**400",
                                     "1_000", "0x10", "١٢", "NaN", "-inf", "infinity"]))
#: Strings built from the grammar's own fragments (numbers, unit names, operators, small and
#: large powers), to reach past the first character that random text fails on.
QUANTITY_LIKE = st.builds(lambda n, parts: n + "".join(parts), NUMBERS,
                          st.lists(st.one_of(st.sampled_from(UNIT_WORDS), st.sampled_from(OPERATORS),
                                             st.integers(-20, 20).map(str)), max_size=12))
ANY_TEXT = st.one_of(st.text(max_size=120), QUANTITY_LIKE,
                     st.integers(MAX_LENGTH - 5, 3 * MAX_LENGTH).map(lambda n: "1" * n + " mm"))
KINDS = sorted(UNITS) + ["kg/(s*Pa)", "m^3/(Pa*s)"]


@pytest.fixture(scope="module", autouse=True)
def _registry_built():
    """Build pint's registry before the first timed example."""
    to_si("1 mm", "length")


@FAST
@given(text=ANY_TEXT, kind=st.sampled_from(KINDS), bare=st.booleans())
def test_any_text_is_a_finite_float_or_input_error(time_limit, text, kind, bare):
    try:
        with time_limit():
            value = to_si(text, kind, name="some.key", bare=bare)
    except InputError as exc:
        msg = str(exc)
        assert msg.startswith("some.key = ") and "\n" not in msg and len(msg) < 300
        return
    assert type(value) is float and math.isfinite(value)
    assert len(text.strip()) <= MAX_LENGTH


@FAST
@given(value=st.one_of(st.integers(min_value=-10**500, max_value=10**500), st.floats(), st.booleans(), st.none(),
                       st.lists(st.integers(), max_size=2)), kind=st.sampled_from(KINDS))
def test_any_toml_value_is_a_finite_float_or_input_error(time_limit, value, kind):
    try:
        with time_limit():
            out = to_si(value, kind, name="k")
    except InputError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("k = ")
        return
    assert math.isfinite(out) and not UNITS.get(kind, kind)  # a bare number only without units


# --- the config reader ------------------------------------------------------------------------
def _truck() -> dict:
    return tomllib.loads((ROOT / "examples" / "truck.toml").read_text())


def _numbers(obj, where="s"):
    """Every float of a (nested) dataclass, with its path."""
    if is_dataclass(obj):
        for f in fields(obj):
            if f.name.startswith("_") or f.name == "table":
                continue
            yield from _numbers(getattr(obj, f.name), f"{where}.{f.name}")
    elif isinstance(obj, tuple):
        for i, x in enumerate(obj):
            yield from _numbers(x, f"{where}[{i}]")
    elif isinstance(obj, float):
        yield where, obj


def _assert_finite(s: Suspension) -> None:
    for where, x in _numbers(s):
        assert math.isfinite(x), where
    for v in s.variants():
        assert math.isfinite(v.restriction) and math.isfinite(v.static_pressure)


VALUES = st.one_of(
    ANY_TEXT,
    st.builds(lambda x, u: f"{x!r} {u}", st.floats(), st.sampled_from(list(UNITS.values()) + UNIT_WORDS)),
    st.integers(min_value=-10**400, max_value=10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
)
#: Keys the reader knows, and random ones; spring.characterization (a file to read) is left to the
#: file tests.
KEYS = st.one_of(st.sampled_from(sorted({k for sec in SCHEMA.values() for k in sec} - {"characterization"})),
                 st.text(max_size=12))
TABLES = st.dictionaries(KEYS, VALUES, max_size=6)
DOCUMENTS = st.dictionaries(
    st.one_of(st.sampled_from(sorted(TOP_LEVEL)), st.text(max_size=8)),
    st.one_of(TABLES, VALUES, st.dictionaries(st.text(min_size=1, max_size=6), TABLES, max_size=2)),
    max_size=6)


def _parses_or_one_line(data, time_limit) -> Suspension | None:
    try:
        with time_limit():
            s = parse_config(data, source="doc")
    except ConfigError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg, msg
        return None
    _assert_finite(s)
    return s


@settings(FAST, max_examples=120)
@given(data=DOCUMENTS)
def test_any_document_is_a_suspension_or_config_error(time_limit, data):
    _parses_or_one_line(data, time_limit)


@settings(FAST, max_examples=40)
@given(text=st.text(max_size=200))
def test_any_toml_text_is_a_suspension_or_config_error(time_limit, text):
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return
    _parses_or_one_line(data, time_limit)


REAL_KEYS = [(sec, k) for sec, keys in SCHEMA.items() for k in keys if k != "characterization"]


@settings(FAST, max_examples=200)
@given(key=st.sampled_from(REAL_KEYS), value=VALUES)
def test_any_value_in_a_real_key(time_limit, key, value):
    section, name = key
    data = _truck()
    data.setdefault(section, {})[name] = value
    try:
        with time_limit():
            s = parse_config(data, source="truck")
    except ConfigError as exc:
        msg = str(exc)
        assert "\n" not in msg, msg
        assert f"{section}.{name}" in msg or (section in msg and name in msg), msg
        return
    _assert_finite(s)


# --- docs/limits.md lists every limit as LIMITS has it ------------------------------------------
def test_limits_documented():
    doc = (ROOT / "docs" / "limits.md").read_text()
    for name, lim in checks.LIMITS.items():
        row = re.search(rf"^\| `{re.escape(name)}` \| (.+?) \|", doc, re.M)
        assert row, f"docs/limits.md has no row for {name}"
        assert row.group(1) == lim.text(), name
