"""Validity notes: structured, gathered per run and kind, one warning a kind (issue 8)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from airspring.analysis.frequency import refine_grid
from airspring.errors import ValidityWarning
from airspring.config import load_config
from airspring.model.linear import LinearModel
from airspring.diagnostics.validity import ValidityNote, gather, validity_notes, warn, warning_lines


class _Spring:
    stroke = (0.09, 0.175)


def test_notes_say_kind_worst_value_limit_and_where():
    t = np.linspace(0, 1, 5)
    re = np.array([10.0, 3000.0, 9000.0, 100.0, np.nan])
    ma = np.array([0.1, 0.2, 0.5, 0.1, 0.0])
    z = np.array([0.13, 0.08, 0.13, 0.18, 0.13])
    notes = validity_notes("wide", _Spring(), z, re, ma, t=t, at="2.5 Hz")
    assert [n.kind for n in notes] == ["reynolds", "mach", "stroke"]
    r, m, s = notes
    assert (r.value, r.limit, r.run, r.at) == (9000.0, 2300.0, "wide", "2.5 Hz, t = 0.5 s")
    assert m.value == 0.5 and m.limit == 0.3
    assert s.value == 0.08 and s.limit == 0.09 and s.span == (0.08, 0.18)  # 10 mm below beats 5 mm above
    assert "Reynolds number up to 9000 (> 2300) in run 'wide' at 2.5 Hz" in r.message
    d = r.to_dict()
    assert set(d) == {"kind", "value", "limit", "run", "at", "count", "message"} and d["message"] == r.message


def test_gathered_per_run_and_kind_worst_kept():
    notes = [ValidityNote("reynolds", v, 2300.0, run, f"{f} Hz") for run, v, f in
             [("a", 3000.0, 1), ("a", 9000.0, 2), ("b", 5000.0, 3), ("a", 4000.0, 4)]]
    per_run = gather(notes)
    assert [(n.run, n.value, n.count) for n in per_run] == [("a", 9000.0, 3), ("b", 5000.0, 1)]
    (one,) = gather(notes, by_run=False)
    assert (one.value, one.at, one.count) == (9000.0, "2 Hz", 4) and "(the worst of 4 runs)" in one.message
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        warn(notes)
    assert len(rec) == 1 and issubclass(rec[0].category, ValidityWarning)
    (line,) = warning_lines(notes)
    assert line.startswith("WARNING: computed outside the model's validity: pipe flow leaves the laminar model")


@pytest.mark.parametrize("config, points", [("examples/truck.toml", 8), ("examples/truck.toml", 60),
                                            ("nieto2008", 8), ("nieto2008", 60)])
def test_refined_grid_gets_the_peak_height(config, points):
    # 60 log points missed the paper's cr1e-8 peak by 2 % and the truck's by 92 %; 8 points by 35 % and 98 %
    path = f"{__file__.rsplit('/tests/', 1)[0]}/{config}" if config.endswith(".toml") else config
    lms = [LinearModel.from_suspension(v) for v in load_config(path).variants()]
    f = np.geomspace(0.5, 7.0, points)
    g = refine_grid(f, [lm.transmissibility for lm in lms])
    assert set(f) <= set(g) and g.size <= 2 * points
    fine = np.unique(np.concatenate([np.geomspace(0.5, 7.0, 100_000), g]))
    for lm in lms:
        peak = np.abs(lm.transmissibility(fine)).max()
        assert np.abs(lm.transmissibility(g)).max() == pytest.approx(peak, rel=5e-3)


def test_refine_keeps_a_smooth_curve_as_given():
    lm = LinearModel.from_suspension(load_config("nieto2008-rig").with_pipe("cr1e-6"))
    f = np.geomspace(0.1, 25, 60)
    assert np.array_equal(refine_grid(f, [lm.stiffness]), f)  # |k| has no peak and is smooth at 60 points
