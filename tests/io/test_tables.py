"""The one table layout: plain text (command line, strategy report) and Markdown (paper report)."""

import numpy as np

from airspring.cli.output import text_table as cli_text_table
from airspring.io.tables import markdown_table, text_table


def test_text_table_right_aligns_and_formats_floats():
    out = text_table([["cr1e-5", 2.2600001, 3], ["b", np.float32(0.5), "x"]], ["pipe", "f_n [Hz]", "n"])
    assert out.splitlines() == ["  pipe  f_n [Hz]  n",
                                "cr1e-5      2.26  3",
                                "     b       0.5  x"]
    assert cli_text_table is text_table  # the command line uses the same one


def test_markdown_table():
    out = markdown_table([["a|b", 1.0 / 3], ["c", "2 %"]], ["name", "value"])
    assert out == "| name | value |\n|---|---|\n| a\\|b | 0.333333 |\n| c | 2 % |\n"
