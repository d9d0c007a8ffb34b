"""The result protocol (airspring.io.results.Result): every result a user gets has to_dict() in the
one JSON shape (glossary keys, unit suffixes), to_csv(), plot() and table(); every command's --json
follows the same shape; docs/glossary.md is the glossary's table."""

from __future__ import annotations

import csv
import importlib
import inspect
import json
import pkgutil
from pathlib import Path

import numpy as np
import pytest

import airspring
from airspring.io.glossary import GLOSSARY, SUFFIXES, glossary_markdown
from airspring.io.results import Result, check_result_dict

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def test_glossary_page_is_the_glossary():
    """docs/glossary.md is generated from GLOSSARY (regenerate: python -c 'from airspring.io.glossary
    import glossary_markdown; print(glossary_markdown(), end="")' > docs/glossary.md)."""
    assert (ROOT / "docs" / "glossary.md").read_text() == glossary_markdown()


def test_every_glossary_key_ends_with_its_units_suffix():
    for key, q in GLOSSARY.items():
        assert q.unit in SUFFIXES or q.unit == "varies", (key, q.unit)
        if SUFFIXES.get(q.unit):
            assert key.endswith(SUFFIXES[q.unit]), key


def test_the_checker_refuses_the_old_shapes():
    """A list per pipe, a key without its unit, a key outside the glossary: each named."""
    assert check_result_dict([{"pipe": "a", "f_n": 1.0}])
    bad = {"result": "step", "units": {}, "pipes": {"a": {"f_n": 1.0, "x_final": 0.01}}}
    problems = check_result_dict(bad)
    assert any("'f_n'" in p for p in problems) and any("'x_final'" in p for p in problems)
    assert check_result_dict({"result": "step", "units": {"f_n_hz": "Hz"}, "pipes": {"a": {"f_n_hz": 1.0}}}) == []


# -- every result class -----------------------------------------------------------------------------
def _suspension(name="nieto2008"):
    from airspring.config import load_config

    return load_config(name)


def _frequency():
    from airspring import analysis

    return analysis.transmissibility(_suspension(), [1.0, 2.0, 3.0], model="linear")


def _carding():
    from airspring import analysis

    return analysis.carding(_suspension().with_pipe("cr1e-7"), [1.0], amplitude=2e-3)


def _step():
    from airspring import analysis

    return analysis.step_response(_suspension(), 5e-3, 1.0, model="linear", n_points=201)


def _amplitude():
    from airspring.analysis.amplitude import amplitude_dependence

    return amplitude_dependence(_suspension().with_pipe("cr1e-7"), [2e-3], [2e-3])


def _load_range():
    from airspring.analysis.load_range import load_range

    return load_range(_suspension(), [200.0, 300.0], points=3)


def _level():
    from airspring.analysis.load_step import level

    return level(_suspension(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-7"), 100.0, 2.0, warn=False)


def _road():
    from airspring.analysis.quarter_car import road_run

    return road_run(_suspension(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-7"), "C", 20.0, 1.0)


def _linear():
    from airspring.model.linear_quarter_car import linear_result

    return linear_result(_suspension())


def _linear_model():
    from airspring.model.linear import LinearModel

    return LinearModel.from_suspension(_suspension().with_pipe("cr1e-7"))


def _quarter_linear():
    from airspring.model.linear_quarter_car import QuarterCarLinear

    return QuarterCarLinear.from_suspension(_suspension(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-7"))


def _general_linear():
    from airspring.model.linear import LinearModel

    return LinearModel.from_suspension(_suspension(EXAMPLES / "bus.toml").variants()[0])  # no closed form


def _simulation():
    from airspring.signals.excitation import Sine
    from airspring.solvers.simulate import simulate

    return simulate(_suspension().with_pipe("cr1e-7"), Sine(1e-3, 2.0), 0.5)


def _switching():
    from airspring.control.controllers import KnownFrequency
    from airspring.signals.excitation import SteppedSine
    from airspring.solvers.switching import simulate_switching

    s = _suspension()
    return simulate_switching(s, SteppedSine(1e-3, (2.0, 3.0), 0.25), 0.5, KnownFrequency(2.54, "cr1e-8", "cr1e-5"), warn=False)


def _characterization():
    from airspring.characterization import characterize

    return characterize(EXAMPLES / "characterization" / "area_test.csv", EXAMPLES / "characterization" / "volume_test.csv")


def _identification():
    from airspring.paper.identified import identify_rig

    return identify_rig()


def _design():
    from airspring.design import design, load_design_spec

    return design(load_design_spec(_design_spec()))


def _network_design():
    from airspring.design import design, parse_design_spec

    base = (EXAMPLES / "three_chamber_mass.toml").as_posix()
    return design(parse_design_spec(f'base = "{base}"\n[limits]\n"chambers.small.volume" = ["1 L", "3 L"]\n'
                                    '[[cases]]\nfrequency = "0.7 Hz"\n[[cases]]\nnatural_frequency = "1.3 Hz"\n'
                                    '[search]\ngrid = 3\nrefine = false\n'))


def _design_spec():
    import tempfile

    d = Path(tempfile.mkdtemp())
    spec = d / "design.toml"
    spec.write_text('base = "nieto2008"\n[mass]\nvalues = ["100 kg", "140 kg"]\n[limits]\n'
                    'spring_volume = ["0.6 L", "1 L"]\nreservoir_volume = ["1 L", "3 L"]\n'
                    '[objective]\nkind = "transition"\npoints = 20\n[search]\ngrid = 3\nrefine = false\n')
    return spec


def _fit():
    from airspring import analysis
    from airspring.fit.records import read_records
    from airspring.fit.solve import fit
    import tempfile

    s = _suspension("nieto2008-rig")
    f = np.geomspace(0.2, 20, 12)
    k = analysis.dynamic_stiffness(s.with_pipe("cr1e-7"), f, model="linear").response[0]
    path = Path(tempfile.mkdtemp()) / "k.csv"
    path.write_text("frequency [Hz],magnitude [N/m],phase [deg]\n"
                    + "\n".join(f"{a:.10g},{abs(b):.10g},{np.degrees(np.angle(b)):.10g}" for a, b in zip(f, k)) + "\n")
    return fit(s, read_records([f"stiffness@cr1e-7:{path}"]), ["pipes.cr1e-7.restriction"])


def _vehicle():
    from airspring.analysis.vehicle import vehicle_report
    from airspring.config.vehicle_config import load_vehicle

    return vehicle_report(load_vehicle(EXAMPLES / "full_car.toml")[0])


CASES = {
    "FrequencyResponse": _frequency, "CardingResult": _carding, "StepResult": _step, "LoadRangeResult": _load_range,
    "AmplitudeResult": _amplitude,
    "LevelResult": _level, "RoadRun": _road, "LinearResult": _linear, "LinearModel": _linear_model,
    "QuarterCarLinear": _quarter_linear, "LinearModel (general)": _general_linear, "SimulationResult": _simulation,
    "SwitchingResult": _switching, "CharacterizationResult": _characterization,
    "IdentificationResult": _identification, "DesignResult": _design, "NetworkDesignResult": _network_design, "FitResult": _fit,
    "VehicleReport": _vehicle,
}
#: Result-like classes that are parts of another result, not returned to a user on their own.
PARTS = {"Result", "StrategyRun", "LevelRun", "HarmonicSolution", "FitResiduals"}


def _result_classes():
    """Every class of the package named *Result, and the linear models and RoadRun/Tradeoff."""
    found = set()
    for m in pkgutil.walk_packages(airspring.__path__, "airspring."):
        if m.name.endswith("__main__") or m.name.startswith(("airspring.explore", "airspring.sweep.worker")):
            continue
        try:
            mod = importlib.import_module(m.name)
        except ImportError:
            continue
        for name, obj in vars(mod).items():
            if inspect.isclass(obj) and obj.__module__ == mod.__name__ and name.endswith("Result"):
                found.add(name)
    return found


def test_every_result_class_is_checked():
    """A new *Result class is added to CASES (or PARTS, with why)."""
    missing = _result_classes() - set(CASES) - PARTS - {"StrategyResult"}  # StrategyResult: its own test below
    assert not missing, f"result classes not checked against the protocol: {sorted(missing)}"


def _check(res, tmp_path):
    assert isinstance(res, Result)
    d = json.loads(json.dumps(res.to_dict()))  # JSON-serialisable
    assert check_result_dict(d) == [], check_result_dict(d)
    path = tmp_path / "out.csv"
    res.to_csv(path)
    with open(path, newline="") as fh:
        head = next(r for r in csv.reader(fh) if r and not r[0].startswith("#"))
    assert head
    text = res.table()
    assert isinstance(text, str) and text.strip()
    png = tmp_path / "out.png"
    res.plot(png)
    assert png.stat().st_size > 0
    return d


@pytest.mark.parametrize("name", sorted(CASES))
def test_result_follows_the_protocol(name, tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = CASES[name]()
    assert type(res).__name__ == name.split(" (")[0]  # "LinearModel (general)": a second case of one class
    _check(res, tmp_path)


def test_tradeoff_follows_the_protocol(tmp_path):
    """The quarter car's trade-off (a design spec with [objectives]) and the design holding it."""
    from airspring.design import design, load_design_spec

    res = design(load_design_spec(EXAMPLES / "design" / "quarter_car.toml"))
    if res.tradeoff is None:
        pytest.skip("the example spec has no [objectives]")
    _check(res.tradeoff, tmp_path)
    _check(res, tmp_path)


# -- every command's --json -------------------------------------------------------------------------
def _fit_record(tmp_path):
    from airspring import analysis

    s = _suspension("nieto2008-rig")
    f = np.geomspace(0.2, 20, 12)
    k = analysis.dynamic_stiffness(s.with_pipe("cr1e-7"), f, model="linear").response[0]
    path = tmp_path / "k.csv"
    path.write_text("frequency [Hz],magnitude [N/m],phase [deg]\n"
                    + "\n".join(f"{a:.10g},{abs(b):.10g},{np.degrees(np.angle(b)):.10g}" for a, b in zip(f, k)) + "\n")
    return f"stiffness@cr1e-7:{path}"


COMMANDS = {
    "linear": ["linear", "nieto2008"],
    "linear-quarter": ["linear", str(EXAMPLES / "quarter_car.toml")],
    "linear-amplitude": ["linear", "nieto2008", "--pipe", "cr1e-7", "--amplitude", "1mm", "--frequency", "2"],
    "linear-mass": ["linear", "nieto2008", "--mass", "200kg,300kg", "--mass-points", "3"],
    "stiffness": ["stiffness", "nieto2008-rig", "--frequencies", "1,3", "--model", "linear"],
    "transmissibility": ["transmissibility", "nieto2008", "--frequencies", "1,3", "--model", "linear"],
    "transmissibility-quarter": ["transmissibility", str(EXAMPLES / "quarter_car.toml"), "--frequencies", "1,3",
                                 "--model", "linear"],
    "step": ["step", "nieto2008", "--model", "linear", "--duration", "1s"],
    "carding": ["carding", "nieto2008-rig", "--pipe", "cr1e-7", "--amplitude", "2mm"],
    "amplitude": ["amplitude", "nieto2008", "--pipe", "cr1e-7", "--steps", "2mm", "--amplitudes", "2mm"],
    "amplitude-no-mass": ["amplitude", "nieto2008-rig", "--pipe", "cr1e-7", "--amplitudes", "2mm"],
    "level": ["level", str(EXAMPLES / "quarter_car.toml"), "--pipe", "cr1e-7", "--load", "+100kg", "--duration", "2s"],
    "road": ["road", str(EXAMPLES / "quarter_car.toml"), "--duration", "1s"],
    "characterize": ["characterize", str(EXAMPLES / "characterization" / "area_test.csv"),
                     str(EXAMPLES / "characterization" / "volume_test.csv")],
    "design": ["design", "SPEC"],
    "fit": ["fit", "nieto2008-rig", "RECORD", "--free", "pipes.cr1e-7.restriction"],
    "vehicle": ["vehicle", str(EXAMPLES / "half_car.toml")],
}


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_command_prints_the_one_shape(name, tmp_path, capsys):
    from airspring.cli import main

    argv = [a.replace("SPEC", str(_design_spec())).replace("RECORD", _fit_record(tmp_path)) if a in ("SPEC", "RECORD")
            else a for a in COMMANDS[name]]
    assert main(argv + ["--json"]) == 0
    out = capsys.readouterr().out
    d = json.loads(out)
    assert check_result_dict(d) == [], check_result_dict(d)


@pytest.mark.acceptance
def test_strategy_prints_the_one_shape(capsys):
    from airspring.cli import main

    assert main(["strategy", "nieto2008", "--json", "--workers", "1", "--excitation", "chirp", "--duration", "4s"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert check_result_dict(d) == [], check_result_dict(d)
    assert set(d["pipes"]) >= {"switching", "oracle"}


def test_no_drawing_outside_plotting():
    """Figures are drawn in plotting/ only, and nothing sets a matplotlib backend (a library must not)."""
    src = ROOT / "src" / "airspring"
    offenders = []
    for path in src.rglob("*.py"):
        text = path.read_text()
        if "matplotlib.use(" in text or "pyplot" in text.replace("no pyplot", "").replace("pyplot state", ""):
            offenders.append(f"{path.relative_to(src)}: pyplot or a backend")
        if path.parent.name != "plotting" and ("from matplotlib" in text or "import matplotlib" in text):
            offenders.append(f"{path.relative_to(src)}: draws outside plotting/")
    assert not offenders, offenders
