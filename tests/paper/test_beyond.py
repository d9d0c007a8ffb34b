"""The section "Beyond the paper" of ``airspring reproduce`` (issue: real pipe flow, the pipe's air
column and heat transfer, item 5)."""

import csv
import math

import pytest

from airspring.config import load_config
from airspring.paper.beyond import PHYSICAL_PIPES, VARIANTS, _variant
from airspring.paper.identified import TABLE1
from airspring.paper.reproduce import reproduce
from airspring.physics.flow import poiseuille_restriction


def test_the_physical_pipes_are_the_corners_of_the_papers_range():
    # section 5: widths 2.7-8 mm, lengths 0.5-2 m; the labels 1e-8 and 1e-5 are, within a factor 4,
    # the Poiseuille C_r (eq. 14) of the most and the least restrictive corner
    mu = load_config("nieto2008").gas.mu
    (d1, l1), (d2, l2) = PHYSICAL_PIPES["cr1e-8"], PHYSICAL_PIPES["cr1e-5"]
    assert (d1, l1, d2, l2) == (2.7e-3, 2.0, 8e-3, 0.5)
    assert 1 < poiseuille_restriction(d1, l1, mu) / 1e-8 < 4
    assert 1 < poiseuille_restriction(d2, l2, mu) / 1e-5 < 1.2


def test_variants_carry_the_laws_they_name():
    laws = {key: _variant("nieto2008", key) for key, _ in VARIANTS}
    assert {p.law for p in laws["identified"].pipes} == {"nieto2008"}
    assert {p.law for p in laws["laminar"].pipes} == {"laminar"}
    assert {p.law for p in laws["pipe"].pipes} == {"pipe"}
    assert all(dict(p.parameters)["inertance"] == 1.0 for p in laws["pipe_heat"].pipes)
    assert laws["pipe_heat"].gas.thermal == "heat_transfer" and laws["pipe"].gas.thermal == "isothermal"
    # the identified variant is the preset's pipe, unchanged
    preset = load_config("nieto2008")
    assert laws["identified"].with_pipe("cr1e-8").pipe == preset.with_pipe("cr1e-8").pipe


@pytest.mark.acceptance
def test_reproduce_writes_the_section_with_its_figure(tmp_path):
    res = reproduce(tmp_path, points=8, beyond_points=6, verbose=False, parallel=False, show_progress=False)
    for name in ("fig_beyond.png", "beyond_table.csv", "beyond_stiffness.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    report = (tmp_path / "report.md").read_text()
    assert "## Beyond the paper" in report and "(fig_beyond.png)" in report
    assert len(res["files"]) == len([f for f in tmp_path.iterdir() if f.is_file()]) == 18
    rows = list(csv.DictReader((tmp_path / "beyond_table.csv").open()))
    assert len(rows) == 2 * len(VARIANTS)
    for r in rows:
        assert all(math.isfinite(float(r[k])) for k in ("f_n_10mm_hz", "damping_ratio_10mm", "f_n_2.5mm_hz"))
    # the identified presets give Table 1's linear model (their pipes were identified from it)
    for t in TABLE1:
        (r,) = [r for r in rows if r["variant"] == "identified" and r["pipe"] == t.label]
        assert float(r["linear_f_n_hz"]) == pytest.approx(t.model_fn, rel=5e-3)
        assert float(r["linear_damping_ratio"]) == pytest.approx(t.model_xi, rel=5e-3)
        assert float(r["experiment_f_n_hz"]) == t.experiment_fn
