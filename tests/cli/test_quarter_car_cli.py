"""The quarter car on the command line: ``road`` and ``transmissibility`` of a config with [wheel]."""

import json
from pathlib import Path

import pytest

from airspring.cli import main

QC = str(Path(__file__).resolve().parents[2] / "examples" / "quarter_car.toml")


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.acceptance
def test_road_json(capsys):
    code, out, _ = run(capsys, "road", QC, "--road-class", "A", "--speed", "10m/s", "--duration", "1s", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["road_class"] == "A" and len(d["pipes"]) == 4
    row = d["pipes"]["cr1e-8"]
    assert {"comfort_m_per_s2", "travel_rms_m", "tyre_load_rms", "lift_time_s", "first_lift_s"} <= set(row)


def test_road_needs_a_wheel(capsys):
    code, _, err = run(capsys, "road", "nieto2008", "--duration", "1s")
    assert code == 2 and "[wheel]" in err


def test_transmissibility_of_a_quarter_car(capsys):
    code, out, _ = run(capsys, "transmissibility", QC, "--model", "linear", "--frequencies", "1,3", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["rig"] == "quarter"
    assert {"a_magnitude_per_s2", "travel_magnitude", "tyre_force_magnitude_n_per_m"} <= set(d["pipes"]["cr1e-6"])
