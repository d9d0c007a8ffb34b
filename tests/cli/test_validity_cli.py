"""The command line on results outside the model's validity, and the messages of issue 8: warnings
gathered (one line a kind), carried in the result (text, JSON), amplitudes named, help shown."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import pytest

from airspring.cli import main
from airspring.cli.commands import build_parser

TRUCK = Path(__file__).resolve().parents[2] / "examples" / "truck.toml"
WARNING = "WARNING: computed outside the model's validity"


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_transmissibility_warns_once_in_the_result(capsys, tmp_path):
    # the truck's 10 mm x 1 m pipe with the paper's laminar law is turbulent at 7 of 8 frequencies:
    # it printed 7 warnings on stderr
    truck = tmp_path / "truck.toml"
    truck.write_text(TRUCK.read_text().replace("[pipe]\n", '[pipe]\nlaw = "nieto2008"\n'))
    code, out, err = run(capsys, "transmissibility", truck, "--points", "8")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith(WARNING) and "Reynolds number up to" in lines[0] and "Hz" in lines[0]
    # one line a kind (near the resonance of the refined grid the flow is fast too: Mach > 0.3)
    assert sum("Reynolds" in line for line in lines) == 1 and sum("Mach" in line for line in lines) <= 1
    assert "Reynolds" not in err and "RuntimeWarning" not in err  # shown once, with the result
    code, out, err = run(capsys, "transmissibility", truck, "--points", "8", "--json")
    note = json.loads(out)["validity"][0]
    assert note["kind"] == "reynolds" and note["limit"] == 2300 and note["value"] > 1e5 and note["run"] == "pipe"
    assert "Reynolds" not in err
    # a CSV written: the table is printed too, with its warnings (issue 17)
    code, out, err = run(capsys, "transmissibility", truck, "--points", "8", "--csv", tmp_path / "t.csv")
    assert code == 0 and sum("Reynolds" in line for line in out.splitlines()) == 1 and "Reynolds" not in err
    # nothing printed but the CSV on standard output: then stderr says it, once
    code, out, err = run(capsys, "transmissibility", truck, "--points", "8", "--csv", "-")
    assert code == 0 and out.startswith("pipe,frequency_hz,magnitude,phase_deg")
    assert len(re.findall(r"airspring: warning: .*Reynolds", err)) == 1


def test_step_far_outside_says_so_once(capsys, tmp_path):
    # Reynolds 6.6e7 and Mach 46: printed twice each (as warnings and as note: lines), and not in the result
    # (the paper's laminar law, eq. 13, far outside its range: the truck's pipe with law = "nieto2008";
    # its default law "pipe" limits the flow physically, issue 9)
    truck = tmp_path / "truck.toml"
    truck.write_text(TRUCK.read_text().replace("[pipe]\n", '[pipe]\nlaw = "nieto2008"\n'))
    TRUCK_ = truck
    code, out, err = run(capsys, "step", TRUCK_)
    assert code == 0, err
    head = out.splitlines()[:2]
    assert head[0].startswith(WARNING) and "Reynolds number up to 65" in head[0]
    assert head[1].startswith(WARNING) and "Mach number up to 45.9" in head[1]
    assert "note:" not in err and "Reynolds" not in err and "Mach" not in err
    code, out, err = run(capsys, "step", TRUCK_, "--json")
    d = json.loads(out)
    (pipe,) = d["pipes"].values()
    pipe = dict(pipe, validity=d["validity"])
    # and its isothermal chambers at the step's own frequency (issue 17)
    assert [n["kind"] for n in pipe["validity"]] == ["reynolds", "mach", "thermal"]
    assert pipe["validity"][1]["value"] > 45 and pipe["validity"][1]["limit"] == 0.3


def test_amplitude_out_of_range_is_named(capsys):
    code, _, err = run(capsys, "stiffness", "nieto2008", "--amplitude", "80mm", "--frequencies", "2.5")
    assert code == 2 and "amplitude = 80 mm drives the spring height to 50.00 mm" in err
    assert "physical range" in err and "reduce the amplitude" in err
    code, _, err = run(capsys, "carding", "nieto2008", "--amplitude", "80mm")
    assert code == 2 and "amplitude = 80 mm" in err
    code, _, err = run(capsys, "step", "nieto2008", "--pipe", "cr1e-5", "--size", "100mm", "--duration", "1s")
    assert code == 1 and "a step of 100 mm drives the spring height to 30.00 mm" in err and "reduce the step size" in err


def test_linear_prints_its_poles(capsys):
    code, out, _ = run(capsys, "linear", "nieto2008", "--pipe", "cr1e-8")
    assert code == 0
    poles = [line for line in out.splitlines() if line.strip().startswith("pole")]
    assert len(poles) == 3
    assert re.search(r"-1\.43916\+19\.1348j", poles[0]) and re.search(r"-3\.15147 \(pipe flow\)\s*$", poles[2])


def test_every_option_has_help_and_its_default():
    def walk(p):
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                for sp in a.choices.values():
                    yield from walk(sp)
            elif not isinstance(a, (argparse._HelpAction, argparse._VersionAction)):
                yield p.prog, a

    for prog, a in walk(build_parser()):
        name = "/".join(a.option_strings) or a.dest
        assert a.help, f"{prog} {name}: no help"
        if a.default not in (None, False) and a.option_strings and not isinstance(a.default, bool):
            assert "default" in a.help, f"{prog} {name}: default {a.default!r} not shown"
    helptext = build_parser()._subparsers._group_actions[0].choices["reproduce"].format_help()
    assert "out/nieto2008" in helptext


def test_explicit_frequencies_stay_as_given(capsys):
    code, out, _ = run(capsys, "transmissibility", "nieto2008", "--frequencies", "1,2.5,3", "--model", "linear",
                       "--json")
    assert code == 0 and json.loads(out)["frequency_hz"] == [1.0, 2.5, 3.0]
    code, out, _ = run(capsys, "transmissibility", "nieto2008", "--points", "8", "--model", "linear", "--json")
    f = json.loads(out)["frequency_hz"]
    assert 8 < len(f) <= 16 and f == sorted(f)  # refined near the peaks


def test_strategy_runs_name_their_notes_and_log_lines(capsys):
    from airspring.analysis.strategy.runs import progress_line as _progress_line
    from airspring.config import load_config
    from airspring.signals.excitation import Sine
    from airspring.control.controllers import FixedValve
    from airspring.solvers.switching import simulate_switching

    s = load_config("nieto2008")
    # 8 mm at the cr1e-8 resonance leaves the 90-175 mm stroke: the note names the run, not 'switching'
    sw = simulate_switching(s, Sine(8e-3, 3.0), 2.0, FixedValve("cr1e-8"), warn=False, name="oracle")
    assert sw.validity and all(n.run == "oracle" for n in sw.validity)
    assert all("in run 'oracle'" in n for n in sw.notes)
    on_done = _progress_line("strategy (stepped)", ["switching", "oracle"])
    on_done(1, (sw, 12.34, ""))
    on_done(0, (None, 1.0, "failed"))
    err = capsys.readouterr().err.splitlines()
    assert err == ["strategy (stepped): run 'oracle' done in 12.3 s (1/2)",
                   "strategy (stepped): run 'switching' failed after 1.0 s (2/2)"]
