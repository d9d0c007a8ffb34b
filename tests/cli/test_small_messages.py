"""Small messages of issue 17: a negative option value's hint, a missing orifice key's range and
example, a step on a design of negative static stiffness, the theory notes the code cites."""

import re
from pathlib import Path

import pytest

from airspring.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
CLOSED_MASS = (EXAMPLES / "car_closed.toml").read_text().replace('pressure = "7 bar"   # gauge', 'mass = "678 kg"')


def run(capsys, *args):
    with pytest.raises(SystemExit) as exc:  # argparse errors exit
        main([str(a) for a in args])
    return exc.value.code, capsys.readouterr().err


def call(capsys, *args):
    code = main([str(a) for a in args])
    return code, capsys.readouterr().err


def test_negative_value_hint(capsys):
    code, err = run(capsys, "level", EXAMPLES / "quarter_car.toml", "--load", "-50kg")
    assert code == 2 and "expected one argument" in err and "--load=-50kg" in err
    code, err = run(capsys, "step", "nieto2008", "--bump", "0.5m", "--size", "-5mm")
    assert code == 2 and "--size=-5mm" in err
    code, err = run(capsys, "level", EXAMPLES / "quarter_car.toml", "--load")  # no value at all: no hint
    assert code == 2 and "expected one argument" in err and "attached" not in err


def test_missing_orifice_key_has_range_and_example(capsys, tmp_path):
    cfg = tmp_path / "orifice.toml"
    cfg.write_text(CLOSED_MASS + '[reservoir]\nvolume = "5 L"\n[pipe]\nlaw = "orifice"\n'
                   'sonic_conductance = "1e-8 m^3/(s*Pa)"\n')
    code, err = call(capsys, "linear", cfg)
    assert code == 2 and re.search(r"needs pipe\.critical_pressure_ratio \(.*0 <= b < 1, e\.g\. "
                                   r"critical_pressure_ratio = 0\.3\)", err)


def test_step_names_negative_static_stiffness(capsys, tmp_path):
    cfg = tmp_path / "unstable.toml"
    cfg.write_text(CLOSED_MASS.replace('area_slope = "-0.02 m^2/m"', 'area_slope = "0.2 m^2/m"'))
    code, err = call(capsys, "step", cfg)
    assert code == 2 and "reduce the step size" not in err
    assert re.search(r"static stiffness K = K_AS \+ K_VSR = -9\d{4}(\.\d+)? N/m .*must be > 0.*K_AS = -p_g dA_s/dz = "
                     r"-140025 N/m \(gauge pressure 7\.001 bar, spring\.area_slope = 0\.2 m\^2/m", err)


def test_theory_citations_resolve():
    theory = (ROOT / "docs" / "theory.md").read_text()
    sections = {int(n) for n in re.findall(r"^## (\d+)\. ", theory, re.M)}
    assert sections == set(range(1, 12))
    texts = [p.read_text() for p in [ROOT / "README.md", *(ROOT / "docs").rglob("*.md"), *(ROOT / "src").rglob("*.py"),
                                   *(ROOT / "src").rglob("*.toml")]]
    assert not any("MODEL_NOTES" in t for t in texts)  # the repository does not hold it
    cited = set()
    for t in texts:
        for nums in re.findall(r"docs/theory\.md sections? ([\d, -]+\d)", t):
            for part in re.split(r", ?", nums):
                lo, _, hi = part.partition("-")
                cited.update(range(int(lo), int(hi or lo) + 1))
    assert cited and cited <= sections
