"""A fit says when its model cannot describe the record (issue 17, airspring.fit.adequacy):
structured residuals, residuals above the given noise, amplitude dependence; and it does not cry
wolf on records its model describes (fixed seeds; each test is at p = 1e-3 per channel)."""

import json
from pathlib import Path

import numpy as np
import pytest

from airspring.fit import FitOptions, FrequencyRecord, fit, read_record
from airspring.fit.adequacy import structure_tests
from airspring.config import load_config
from airspring.model.linear import LinearModel

ROOT = Path(__file__).resolve().parents[2]
BUS = ROOT / "examples" / "bus.toml"
RECORD = Path(__file__).parent / "data" / "bus_nonlinear_stiffness.csv"   # make_bus_record.py


@pytest.fixture(scope="module")
def rig():
    return load_config("nieto2008-rig").with_pipe("cr1e-7")


def _k(s, f):
    return LinearModel.from_suspension(s.without_mass()).stiffness(f)


def _noisy(k, rng, mag=0.01, phase_deg=0.5):
    return k * np.exp(mag * rng.standard_normal(k.size) + 1j * np.radians(phase_deg) * rng.standard_normal(k.size))


def test_structure_tests_tell_noise_from_a_pattern():
    rng = np.random.default_rng(1)
    for seed in range(20):
        assert min(structure_tests(np.random.default_rng(seed).standard_normal(40))[:3]) > 1e-3
    pattern = np.sin(np.linspace(0, 3, 40)) + 0.05 * rng.standard_normal(40)
    p_runs, p_r1, p_vn, r1 = structure_tests(pattern)
    assert p_runs < 1e-3 and p_r1 < 1e-3 and p_vn < 1e-3 and r1 > 0.8
    pattern[20] = 30.0  # one outlier (a misplaced resonance) hides the pattern from r1, not from V
    assert structure_tests(pattern)[2] < 1e-3


def test_nonlinear_bus_record_fitted_by_the_linear_model_warns():
    """The bus spring's 5 mm nonlinear record (turbulent pipe with inertance) fitted by the linear
    model: V_r comes out far from its 20 L with an interval that misses it; the fit must say so
    and suggest --model nonlinear."""
    rec = read_record("stiffness", str(RECORD))
    assert rec[0].amplitude == pytest.approx(5e-3)
    res = fit(load_config(BUS).with_parameter("reservoir.volume", 5e-3), rec, ["reservoir.volume"],
              options=FitOptions(starts=1, profile=False, reweight=2))
    vr, u = res.values["reservoir.volume"], res.uncertainty
    assert not 0.5 * 0.02 < vr < 2 * 0.02  # the linear model's answer is wrong...
    assert u.ci_high[0] < 0.02 or u.ci_low[0] > 0.02  # ...and its interval misses the truth
    warned = [w for w in res.model_warnings if "the residuals are not noise" in w]
    assert warned and "--model nonlinear" in warned[0] and warned[0] in res.warnings
    assert warned[0] in res.to_dict()["warnings"] and warned[0] in res.report()


def test_cli_says_it_on_stderr_and_in_the_json(tmp_path, capsys, rig):
    """A record the linear model cannot describe (the rig's sweep with a smooth 20 % bend):
    `airspring fit --json` puts the warning in the JSON's warnings and on stderr."""
    from airspring.cli.commands import main

    f = np.geomspace(0.1, 25, 20)
    k = _noisy(_k(rig, f), np.random.default_rng(2)) * (1 + 0.2 * np.sin(np.log(f / 0.1)))
    path = tmp_path / "bent.csv"
    path.write_text("frequency [Hz],magnitude [N/m],phase [deg]\n"
                    + "\n".join(f"{a:.8g},{abs(b):.8g},{np.degrees(np.angle(b)):.8g}" for a, b in zip(f, k)) + "\n")
    capsys.readouterr()
    assert main(["fit", "nieto2008-rig", f"stiffness@cr1e-7:{path}", "--free", "pipes.cr1e-7.restriction",
                 "--json"]) == 0
    out = capsys.readouterr()
    d = json.loads(out.out[out.out.index("{"):])
    assert any("the residuals are not noise" in w and "--model nonlinear" in w for w in d["warnings"])
    assert "airspring: warning: the residuals are not noise" in out.err


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_linear_record_fitted_by_the_linear_model_does_not_warn(rig, seed):
    f = np.geomspace(0.1, 25, 30)
    rec = FrequencyRecord("stiffness", f, _noisy(_k(rig, f), np.random.default_rng(seed)))
    res = fit(rig, [rec], ["spring.volume", "reservoir.volume", "pipe.restriction"],
              options=FitOptions(starts=1, profile=False))
    assert res.model_warnings == []


def test_residuals_above_the_given_noise_warn(rig):
    f = np.geomspace(0.1, 25, 30)
    k = _noisy(_k(rig, f), np.random.default_rng(7))  # 1 % and 0.5 deg
    ok = fit(rig, [FrequencyRecord("stiffness", f, k, noise={"magnitude": 0.01, "phase": np.radians(0.5)})],
             ["pipe.restriction"])
    assert ok.model_warnings == []
    low = fit(rig, [FrequencyRecord("stiffness", f, k, noise={"magnitude": 0.002, "phase": np.radians(0.1)})],
              ["pipe.restriction"])
    assert any("larger than the records' given noise" in w and "times the given noise" in w for w in low.model_warnings)


def test_records_at_two_amplitudes_that_differ_warn(rig):
    """A linear system has one frequency response at every amplitude: two records that differ by a
    smooth 5 % (0.5 % noise) are amplitude dependent; two that differ by noise alone are not."""
    f = np.geomspace(0.1, 25, 30)
    rng = np.random.default_rng(3)
    k = _k(rig, f)
    a = FrequencyRecord("stiffness", f, _noisy(k, rng, 0.005, 0.2), amplitude=2e-3, source="a.csv")
    same = FrequencyRecord("stiffness", f, _noisy(k, rng, 0.005, 0.2), amplitude=10e-3, source="b.csv")
    bent = FrequencyRecord("stiffness", f, _noisy(k * (1 + 0.05 * np.log10(f / 0.1) / 2.4), rng, 0.005, 0.2),
                           amplitude=10e-3, source="c.csv")
    opts = FitOptions(starts=1)
    assert not any("amplitude" in w for w in fit(rig, [a, same], ["pipe.restriction"], options=opts).model_warnings)
    w = fit(rig, [a, bent], ["pipe.restriction"], options=opts).model_warnings
    assert any("a.csv and c.csv" in x and "depends on the amplitude" in x and "--model nonlinear" in x for x in w)


def test_step_records_of_two_sizes_that_differ_per_unit_step_warn():
    """Steps of 2.5 and 10 mm: a linear system's response per unit step is one curve."""
    from types import SimpleNamespace

    from airspring.fit import StepRecord
    from airspring.fit.adequacy import _amplitude_warnings

    t = np.linspace(0, 3, 301)
    unit = 1 - np.exp(-2 * t) * np.cos(15 * t)
    rng = np.random.default_rng(4)

    def rec(size, bend=0.0, name=""):
        x = size * unit * (1 + bend * t / 3) + 2e-5 * rng.standard_normal(t.size)
        return StepRecord(t, x, size, source=name)

    def warned(*recs):
        return _amplitude_warnings(SimpleNamespace(problem=SimpleNamespace(records=list(recs), model="linear")))

    assert warned(rec(2.5e-3, name="a"), rec(10e-3, name="b")) == []
    w = warned(rec(2.5e-3, name="a"), rec(10e-3, 0.05, name="c"))
    assert len(w) == 1 and "step responses per unit step at 2.5 and 10 mm" in w[0] and "--model nonlinear" in w[0]
