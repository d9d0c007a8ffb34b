"""The linear outputs say when they are the zero-amplitude limit; ``linear --amplitude`` is its own
result; modes are labelled by what they are (issue 17, "Numbers that mislead")."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from airspring.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BUS = EXAMPLES / "bus.toml"
QUARTER = EXAMPLES / "quarter_car.toml"
NOTE = "NOTE: the linear model is the zero-amplitude limit of the flow law 'pipe'"


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    assert code == 0, out.err
    return out.out


def _kinds(notes):
    return [n["kind"] for n in notes]


@pytest.mark.parametrize("argv", [["linear"], ["linear", "--mass", "1800kg,2200kg", "--mass-points", "2"],
                                  ["stiffness", "--model", "linear", "--points", "4"],
                                  ["transmissibility", "--model", "linear", "--points", "4"],
                                  ["step", "--model", "linear", "--duration", "2s"]])
def test_every_linear_output_says_it_is_the_zero_amplitude_limit(capsys, argv):
    text = run(capsys, argv[0], BUS, *argv[1:])
    assert text.startswith(NOTE) and "--amplitude" in text.splitlines()[0]
    data = json.loads(run(capsys, argv[0], BUS, *argv[1:], "--json"))
    notes = data["validity"]
    assert "small_amplitude_limit" in _kinds(notes)


def test_no_such_note_for_a_laminar_law(capsys):
    assert "zero-amplitude" not in run(capsys, "linear", "nieto2008")
    assert json.loads(run(capsys, "linear", "nieto2008", "--json"))["validity"] == []
    res = json.loads(run(capsys, "transmissibility", "nieto2008", "--model", "linear", "--points", "4", "--json"))
    assert "small_amplitude_limit" not in _kinds(res["validity"])


def test_linear_amplitude_is_the_equivalent_linearization(capsys):
    """It failed on the bus at 1 and 10 mm (harmonic balance on the mass rig at resonance)."""
    text = run(capsys, "linear", BUS, "--amplitude", "10mm")
    lin, eq = text.split("equivalent linearization at amplitude 10 mm")
    assert "f_n, body mode [Hz]" in lin and "not the zero-amplitude linear model" in eq
    assert "K_eq_n_per_m [N/m]" in eq and "damping_ratio [1]" in eq and "steady state" in eq
    row, = json.loads(run(capsys, "linear", BUS, "--amplitude", "1mm", "--json"))["pipes"].values()
    e = row["equivalent_linearization"]
    assert e["amplitude_m"] == pytest.approx(1e-3) and e["method"] in ("harmonic", "march")
    assert e["damping_ratio"] > 4 * row["damping_ratio"]  # 0.024 against the linear 0.0048


def test_quarter_car_labels_say_which_rig(capsys):
    text = run(capsys, "linear", QUARTER, "--pipe", "cr1e-8")
    assert "f_n, spring alone on the mass rig [Hz]" in text and "f_body, quarter car body mode [Hz]" in text
    assert "(wheel hop)" in text and "(body)" in text
    text = run(capsys, "linear", QUARTER, "--pipe", "cr1e-8", "--mass", "120kg")
    assert "f_n, spring on mass rig [Hz]" in text and "f_body, quarter car [Hz]" in text
    text = run(capsys, "step", QUARTER, "--pipe", "cr1e-8", "--model", "linear", "--duration", "2s")
    assert "f_n [Hz], quarter-car body mode" in text
    d = json.loads(run(capsys, "step", QUARTER, "--pipe", "cr1e-8", "--model", "linear", "--duration", "2s",
                       "--json"))
    assert d["mode"] == "quarter-car body mode"


@pytest.mark.parametrize("argv", [["linear", "--mass", "2000kg"], ["transmissibility", "--model", "linear",
                                                                   "--points", "4"]])
def test_the_note_reaches_the_user_when_a_file_is_written(capsys, tmp_path, argv):
    # with --csv the results table is printed too (issue 17), and the note with it
    out = tmp_path / "out.csv"
    code = main([argv[0], str(BUS), *argv[1:], "--csv", str(out)])
    cap = capsys.readouterr()
    assert code == 0 and out.exists()
    assert "NOTE: the linear model is the zero-amplitude limit" in cap.out + cap.err
