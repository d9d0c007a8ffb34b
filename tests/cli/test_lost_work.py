"""Work lost or refused late (issue 17): a run that fails at some points writes the others and
exits 1 naming the failed ones; progress on stderr only; outputs checked before computing; the
results table printed with --csv/--plot too."""

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import airspring.analysis
import airspring.analysis.load_step
from airspring.cli import main
from airspring.solvers import steady

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CLOSED_MASS = (EXAMPLES / "car_closed.toml").read_text().replace('pressure = "7 bar"   # gauge', 'mass = "678 kg"')


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def closed_mass(tmp_path, monkeypatch):
    """The closed car spring on the mass rig (undamped), harmonic balance failing at 1.48 Hz as it
    does near the resonance."""
    path = tmp_path / "closed_mass.toml"
    path.write_text(CLOSED_MASS)
    real = steady.harmonic_balance

    def wrapped(variants, frequencies, *args, **kwargs):
        sol = real(variants, frequencies, *args, **kwargs)
        sol.converged[np.isclose(np.asarray(frequencies, float), 1.48)] = False
        return sol

    monkeypatch.setattr(steady, "harmonic_balance", wrapped)
    return path


# --- 1. a failed point loses nothing else ------------------------------------------------------
def test_failed_point_keeps_the_others(capsys, tmp_path, closed_mass):
    out_csv, png = tmp_path / "t.csv", tmp_path / "t.png"
    code, out, err = run(capsys, "transmissibility", closed_mass, "--frequencies", "1.2,1.48,2",
                         "--csv", out_csv, "--plot", png)
    assert code == 1
    assert "simulation failed at 1 of 3 points" in err and "pipe 'closed' at 1.48 Hz" in err and "undamped" in err
    assert f"wrote {out_csv}" in err and f"wrote {png}" in err and png.read_bytes()[:4] == b"\x89PNG"
    with open(out_csv, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows][::2] == ["ok", "ok"] and rows[1]["status"].startswith("failed: ")
    assert rows[1]["magnitude"] == "" and float(rows[0]["magnitude"]) > 1
    assert "failed" in out  # the table too
    code, out, err = run(capsys, "transmissibility", closed_mass, "--frequencies", "1.2,1.48,2", "--json")
    d = json.loads(out)  # valid JSON: null, not NaN
    assert code == 1 and d["pipes"]["closed"]["magnitude"][1] is None
    assert d["failures"] == [{"pipe": "closed", "frequency_hz": 1.48, "reason": d["failures"][0]["reason"]}]
    assert "undamped" in d["failures"][0]["reason"]


def test_carding_failed_loop(capsys, monkeypatch):
    from airspring.errors import SimulationError

    def failing(*args, **kwargs):
        raise SimulationError("no periodic steady state (made to fail)")

    real = steady.harmonic_balance

    def unconverged(*args, **kwargs):
        sol = real(*args, **kwargs)
        sol.converged[:] = False
        return sol

    monkeypatch.setattr(steady, "harmonic_balance", unconverged)
    monkeypatch.setattr(steady, "periodic_steady_state", failing)
    code, out, err = run(capsys, "carding", "nieto2008-rig", "--pipe", "cr1e-6")
    assert code == 1 and "airspring: simulation failed: no periodic steady state (made to fail)" in err
    assert out == ""  # nothing finished: nothing to show


# --- 2. progress on stderr, never on stdout ----------------------------------------------------
def test_progress_on_a_terminal_only(capsys, monkeypatch):
    args = ("stiffness", "nieto2008-rig", "--pipe", "cr1e-6", "--frequencies", "1,2,3", "--json")
    code, out, err = run(capsys, *args)
    assert code == 0 and "stiffness (nonlinear)" not in err  # not a terminal: no bar
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    code, out, err = run(capsys, *args)
    assert code == 0 and "stiffness (nonlinear)" in err and "/3 " in err
    assert "stiffness (nonlinear)" not in out and json.loads(out)["frequency_hz"] == [1.0, 2.0, 3.0]


def test_progress_per_harmonic_balance_call(monkeypatch):
    # a large run is solved in calls of HB_CHUNK problems, the bar moved after each
    from airspring.config import load_config

    monkeypatch.setattr(steady, "HB_CHUNK", 2)
    calls, seen = [], []
    real = steady.harmonic_balance

    def counted(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    class Bar:
        def update(self, n=1):
            seen.append(len(calls))

    monkeypatch.setattr(steady, "harmonic_balance", counted)
    steady.steady_states([load_config("nieto2008-rig").with_pipe("cr1e-6").without_mass()], [1.0, 2.0, 3.0, 4.0],
                         1e-3, rig="stiffness", bar=Bar())
    assert len(calls) == 2 and seen == [1, 1, 2, 2]


# --- 3. outputs checked before the computation -------------------------------------------------
def _not_called(*args, **kwargs):
    pytest.fail("the computation ran before the output was checked")


@pytest.mark.parametrize("option, value, message", [
    ("--plot", "k.jpgg", r"k.jpgg: cannot write a figure as 'jpgg'; give a name ending in one of .*\.png"),
    ("--csv", "{tmp}", r"cannot write: it is a folder"),
    ("--csv", "{file}/k.csv", r"is a file, not a folder"),
])
def test_outputs_refused_before_computing(capsys, tmp_path, monkeypatch, option, value, message):
    import re

    monkeypatch.setattr(airspring.analysis, "dynamic_stiffness", _not_called)
    (tmp_path / "f.txt").write_text("x")
    value = value.format(tmp=tmp_path, file=tmp_path / "f.txt")
    code, out, err = run(capsys, "stiffness", "nieto2008-rig", option, value)
    assert code == 2 and re.search(message, err) and out == ""


def test_every_command_checks_first(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(airspring.analysis, "step_response", _not_called)
    code, _, err = run(capsys, "step", "nieto2008", "--plot", tmp_path / "x.pngg")
    assert code == 2 and "cannot write a figure as 'pngg'" in err
    monkeypatch.setattr(airspring.analysis.load_step, "level", _not_called)
    code, _, err = run(capsys, "level", EXAMPLES / "quarter_car.toml", "--load", "+300kg", "--csv", tmp_path)
    assert code == 2 and "it is a folder" in err
    (tmp_path / "report").write_text("a file")  # fit --report is a folder
    code, _, err = run(capsys, "fit", "nieto2008-rig", f"stiffness:{tmp_path / 'none.csv'}", "--free", "spring.volume",
                       "--report", tmp_path / "report")
    assert code == 2 and "it is not a folder" in err


# --- 4. the results printed with the files -----------------------------------------------------
def test_step_and_transmissibility_print_with_files(capsys, tmp_path):
    code, out, err = run(capsys, "step", "nieto2008", "--pipe", "cr1e-6", "--model", "linear", "--csv", tmp_path / "s.csv")
    assert code == 0 and "f_n [Hz]" in out and "cr1e-6" in out and f"wrote {tmp_path / 's.csv'}" in err
    code, out, err = run(capsys, "transmissibility", "nieto2008", "--pipe", "cr1e-6", "--model", "linear",
                         "--points", "5", "--plot", tmp_path / "t.png")
    assert code == 0 and "cr1e-6 |X/Y|" in out and f"wrote {tmp_path / 't.png'}" in err
    code, out, err = run(capsys, "transmissibility", "nieto2008", "--pipe", "cr1e-6", "--model", "linear",
                         "--points", "5", "--csv", "-")
    assert code == 0 and out.startswith("pipe,frequency_hz") and "|X/Y|" not in out  # the CSV is the output


def test_level_prints_with_files(capsys, tmp_path, monkeypatch):
    class Fake:
        notes: list = []
        validity: list = []

        def table(self):
            return "re-levelled in 4.2 s"

        def to_csv(self, path):
            Path(path).write_text("t\n")

        def plot(self, path):
            pytest.fail("no --plot given")

    monkeypatch.setattr(airspring.analysis.load_step, "level", lambda *a, **k: Fake())
    code, out, err = run(capsys, "level", EXAMPLES / "quarter_car.toml", "--load", "+300kg", "--csv", tmp_path / "l.csv")
    assert code == 0 and "re-levelled in 4.2 s" in out and "wrote" in err


def test_step_failed_pipe_keeps_the_others(capsys, tmp_path, monkeypatch):
    # one pipe's run fails (as a step too large for the stiffest pipe does: the spring laws' range
    # left); the other three finish and are kept
    import airspring.analysis.step as step
    from airspring.errors import SimulationError

    real = step.simulate_batch

    def failing(variants, *args, **kwargs):
        if any(v.name == "cr1e-8" for v in variants):
            raise SimulationError("spring height z = 217.92 mm at t = 0.1373 s left the physical range (made up)")
        return real(variants, *args, **kwargs)

    monkeypatch.setattr(step, "simulate_batch", failing)
    out_csv = tmp_path / "s.csv"
    code, out, err = run(capsys, "step", "nieto2008", "--duration", "0.5s", "--json", "--csv", out_csv)
    assert code == 1 and "simulation failed at 1 of 4 pipes" in err and "pipe 'cr1e-8': spring height" in err
    d = json.loads(out)["pipes"]
    assert d["cr1e-8"]["x_final_m"] is None and "made up" in d["cr1e-8"]["failed"]
    assert d["cr1e-5"]["x_final_m"] == pytest.approx(0.01) and "failed" not in d["cr1e-5"]
    with open(out_csv, newline="") as fh:
        status = {r["pipe"]: r["status"] for r in csv.DictReader(fh)}
    assert status["cr1e-5"] == "ok" and status["cr1e-8"].startswith("failed: spring height")
