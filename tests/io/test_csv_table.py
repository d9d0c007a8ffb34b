"""The one CSV reader (airspring.io.files.read_csv_table): columns by the first word of their
header or by position, units from the headers, line numbers in every message."""

import pytest

from airspring.errors import InputError
from airspring.io.files import read_csv_columns, read_csv_table


def write(tmp_path, text, name="t.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_columns_by_first_word_in_any_order_with_an_alternative(tmp_path):
    p = write(tmp_path, "# comment\n\npressure [bar],Area (cm^2),height [mm],extra\n2,117.7,130,x\n3,118,140,y\n")
    t = read_csv_table(p, {"height": "length", "pressure": "pressure", "force": "force"},
                       alternatives={"force": ("area", "area")})
    assert list(t.si) == ["height", "pressure", "area"]
    assert t.si["height"] == pytest.approx([0.13, 0.14]) and t.si["pressure"] == pytest.approx([2e5, 3e5])
    assert t.si["area"] == pytest.approx([117.7e-4, 118e-4]) and t.raw["height"].tolist() == [130, 140]
    assert t.lines.tolist() == [4, 5] and t.headers["area"] == "Area (cm^2)"


def test_positional_columns_and_the_list_form(tmp_path):
    p = write(tmp_path, "time [ms],y [mm]\n0,0\n100,2\n")
    t, y = read_csv_columns(p, ("time", "length"))
    assert t == pytest.approx([0.0, 0.1]) and y == pytest.approx([0.0, 2e-3])


@pytest.mark.parametrize("text, message", [
    ("height [mm],pressure [bar]\n90,2\n130,0\n", r"line 3, column 'pressure \[bar\]' = 0: must be > 0 \(a test\); 1 such"),
    ("height [mm],pressure [bar]\n90,2\n130,n/a\n", r"line 3, column 'pressure \[bar\]' = 'n/a': expected a number"),
    ("height [mm],pressure [bar]\n90,2\n130,inf\n", r"line 3, column 'pressure \[bar\]' = 'inf': must be finite"),
    ("height [mm],height [m],pressure [bar]\n90,1,2\n", r"2 columns start with 'height'"),
    ("height [mm],load [N]\n90,2\n", r"no 'pressure' column; expected a header such as 'pressure \[bar\]'"),
    ("height [mm],pressure [kg]\n90,2\n", r"column 'pressure \[kg\]': the unit is not a unit of pressure"),
    ("# only a comment\n", r"no header line; expected e.g. height \[mm\],pressure \[bar\]"),
    ("height [mm],pressure [bar]\n", r"needs at least 1 data row\(s\) below the header, got 0"),
])
def test_messages_name_the_file_line_and_column(tmp_path, text, message):
    p = write(tmp_path, text)
    with pytest.raises(InputError, match=r"t\.csv'?: " + message):
        read_csv_table(p, {"height": "length", "pressure": "pressure"}).require_positive("pressure", "a test")


def test_a_missing_file(tmp_path):
    with pytest.raises(InputError, match="nothere.csv.*cannot read"):
        read_csv_table(tmp_path / "nothere.csv", ("time", "length"))
