"""airspring.fit (issue 11): records, recovery, coverage, Table 1, identifiability, nonlinear
records, variants, the CLI."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from airspring.errors import InputError
from airspring.fit import FitOptions, FrequencyRecord, ModalRecord, StepRecord, fit, read_record
from airspring.fit.compare import compare_results
from airspring.fit.records import harmonic_fit
from airspring.config import load_config, parse_config
from airspring.model.linear import LinearModel

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "identification"
NAMES = ["spring.volume", "reservoir.volume", "pipe.restriction"]


@pytest.fixture(scope="module")
def rig():
    return load_config("nieto2008-rig").with_pipe("cr1e-7")


def _stiffness(s, f):
    return LinearModel.from_suspension(s.without_mass()).stiffness(f)


def _noisy(k, rng, mag=0.01, phase_deg=0.5):
    return k * np.exp(mag * rng.standard_normal(k.size) + 1j * np.radians(phase_deg) * rng.standard_normal(k.size))


def test_noise_free_recovery_to_1e_6(rig):
    truth = {n: rig.parameter(n) for n in NAMES}
    f = np.geomspace(0.1, 25, 30)
    start = rig.with_parameter("spring.volume", truth["spring.volume"] * 1.5) \
        .with_parameter("reservoir.volume", truth["reservoir.volume"] * 0.7) \
        .with_parameter("pipe.restriction", truth["pipe.restriction"] * 3)
    res = fit(start, [FrequencyRecord("stiffness", f, _stiffness(rig, f))], NAMES)
    for n in NAMES:
        assert abs(res.values[n] / truth[n] - 1) < 1e-6
    assert res.jacobian_check < 1e-6
    out = res.to_dict()
    assert set(out) == {"result", "units", "pipes", "parameters", "correlation", "cost", "aic", "bic", "dof", "model",
                        "warnings"}
    assert set(out["parameters"]["spring.volume"]) == {"value", "stderr", "ci_low", "ci_high"}


def test_law_parameter_recovery_heat_transfer_and_pipe():
    """A law's keys are free parameters too: the pipe law's minor loss is not in the linear model,
    the thermal time constant of the heat-transfer law is."""
    s = load_config("nieto2008-rig").with_pipe("cr1e-7")
    import dataclasses

    s = s.replace(gas=dataclasses.replace(s.gas, thermal="heat_transfer"))
    s = s.with_parameter("spring.thermal_time_constant", 2.0).with_parameter("reservoir.thermal_time_constant", 5.0)
    f = np.geomspace(0.005, 25, 40)
    rec = FrequencyRecord("stiffness", f, _stiffness(s, f))
    start = s.with_parameter("spring.thermal_time_constant", 1.0)
    res = fit(start, [rec], ["spring.thermal_time_constant", "pipe.restriction"], options=FitOptions(starts=2))
    assert abs(res.values["spring.thermal_time_constant"] / 2.0 - 1) < 1e-6
    assert abs(res.values["pipe.restriction"] / s.parameter("pipe.restriction") - 1) < 1e-6


@pytest.mark.coverage
def test_coverage_of_95_percent_intervals(rig):
    truth = {n: rig.parameter(n) for n in NAMES}
    f = np.geomspace(0.1, 25, 20)
    k = _stiffness(rig, f)
    cover = dict.fromkeys(NAMES, 0)
    for seed in range(100):
        rec = FrequencyRecord("stiffness", f, _noisy(k, np.random.default_rng(seed)))
        res = fit(rig, [rec], NAMES, options=FitOptions(starts=1, profile=False))
        p = res.to_dict()["parameters"]
        for n in NAMES:
            cover[n] += p[n]["ci_low"] <= truth[n] <= p[n]["ci_high"]
    # seeds 0-99 of this design: 91, 94, 93 of 100
    assert all(c >= 90 for c in cover.values()), cover


def test_table1_reproduces_identification():
    from airspring.paper.identified import TABLE1, _unidentified_suspension, identify_rig

    today = identify_rig().values
    recs = [ModalRecord(r.model_fn, r.model_xi, pipe=r.label) for r in TABLE1]
    res = fit(_unidentified_suspension(), recs, list(today),
              bounds={"spring.volume": (2e-4, 5e-3), "spring.area_slope": (-0.3, 0.2),
                      "pipes.cr1e-5.restriction": (1e-9, 1e-5), "pipes.cr1e-8.restriction": (1e-11, 1e-7)})
    for n, v in today.items():
        assert abs(res.values[n] / v - 1) < 1e-6, (n, res.values[n], v)
    assert res.dof == 0 and any("dof = 0" in w for w in res.warnings)


def test_inseparable_pair_is_flagged_by_name(rig):
    f = np.geomspace(0.01, 0.1, 12)
    rec = FrequencyRecord("stiffness", f, _noisy(_stiffness(rig, f), np.random.default_rng(3)))
    res = fit(rig, [rec], ["spring.volume", "reservoir.volume"])
    flagged = [w for w in res.warnings if "spring.volume and reservoir.volume are not separable" in w]
    assert flagged and "add a stiffness sweep" in flagged[0]
    assert abs(res.uncertainty.correlation[0, 1]) > 0.95


def test_harmonic_fit_per_dwell():
    t = np.arange(0, 8, 0.01)
    fr = np.where(t < 4, 1.0, 2.0)
    u = 0.005 * np.sin(2 * np.pi * fr * t)
    y = 3.0 + 40.0 * np.cos(2 * np.pi * fr * t + 0.3)
    F, U, Y = harmonic_fit(t, u, y, fr)
    assert np.allclose(F, [1, 2])
    assert np.allclose(U, -0.005j) and np.allclose(Y, 40 * np.exp(0.3j))


def test_stepped_sine_series_fits_through_the_nonlinear_engine():
    rec = read_record("stiffness-series", str(EXAMPLES / "stiffness_series.csv"), "cr1e-7")[0]
    assert rec.frequency.size == 6 and abs(rec.amplitude - 5e-3) < 1e-4
    s = load_config("nieto2008-rig")
    truth = {n: s.parameter(n) for n in ("spring.volume", "pipes.cr1e-7.restriction")}
    res = fit(s.with_parameter("spring.volume", 1.1e-3), [rec], list(truth), model="nonlinear")
    p = res.to_dict()["parameters"]
    for n, v in truth.items():
        assert abs(p[n]["value"] / v - 1) < 5e-3
        assert p[n]["ci_low"] < v < p[n]["ci_high"] or abs(p[n]["value"] / v - 1) < 5 * p[n]["stderr"] / v


def test_step_record_fits_through_time_marching():
    rec = read_record("step", str(EXAMPLES / "step.csv"), "cr1e-7")[0]
    assert isinstance(rec, StepRecord) and rec.size == pytest.approx(0.01)
    rec = StepRecord(rec.time[:201], rec.x[:201], rec.size, pipe=rec.pipe, source=rec.source)  # the first second
    s = load_config("nieto2008")
    truth = s.parameter("pipes.cr1e-7.restriction")
    res = fit(s.with_parameter("pipes.cr1e-7.restriction", truth * 1.3), [rec], ["pipes.cr1e-7.restriction"],
              model="nonlinear")
    v = res.values["pipes.cr1e-7.restriction"]
    assert abs(v / truth - 1) < 0.02
    u = res.uncertainty
    assert u.ci_low[0] < v < u.ci_high[0]


def test_airspring_csv_is_a_record(tmp_path):
    out = tmp_path / "k.csv"
    from airspring.cli.commands import main

    assert main(["stiffness", "nieto2008-rig", "--model", "linear", "--points", "12", "--csv", str(out)]) == 0
    recs = read_record("stiffness", str(out))
    assert [r.pipe for r in recs] == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    s = load_config("nieto2008-rig")
    lm = LinearModel.from_suspension(s.with_pipe("cr1e-6").without_mass())
    assert np.allclose(recs[2].response, lm.stiffness(recs[2].frequency), rtol=1e-5)


@pytest.mark.parametrize("text, where", [
    ("frequency [Hz],magnitude [N/m],phase [deg]\n1,2e5,10\n2,abc,12\n", "line 3, column 'magnitude [N/m]'"),
    ("# amplitude = 5 mm\nfrequency [Hz],magnitude [kg],phase [deg]\n1,2e5,10\n", "column 'magnitude [kg]'"),
    ("frequency [Hz],magnitude [N/m],phase [deg]\n-1,2e5,10\n", "line 2, column 'frequency [Hz]'"),
    ("# amplitude = 5 parsecs per fortnight\nfrequency [Hz],magnitude [N/m],phase [deg]\n1,2e5,10\n", "line 1, amplitude"),
])
def test_bad_files_name_file_line_column(tmp_path, text, where):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError) as exc:
        read_record("stiffness", str(p))
    assert "bad.csv" in str(exc.value) and where in str(exc.value)


def test_record_spec_and_pipe_checks(tmp_path, rig):
    from airspring.fit.records import parse_record_spec

    assert parse_record_spec("stiffness@cr1e-7:a.csv") == ("stiffness", "cr1e-7", "a.csv")
    with pytest.raises(InputError, match="KIND one of"):
        parse_record_spec("bogus:a.csv")
    s = load_config("nieto2008-rig")
    f = np.geomspace(1, 2, 3)
    with pytest.raises(InputError, match="KIND@PIPE:PATH"):
        fit(s, [FrequencyRecord("stiffness", f, _stiffness(rig, f))], ["spring.volume"])


def test_variants_compared_by_aic(rig):
    """Records of the isothermal rig: the isothermal variant beats an adiabatic one clearly."""
    import dataclasses

    f = np.geomspace(0.1, 25, 25)
    rec = FrequencyRecord("stiffness", f, _noisy(_stiffness(rig, f), np.random.default_rng(5)))
    adiabatic = rig.replace(gas=dataclasses.replace(rig.gas, thermal="adiabatic", polytropic_index=rig.gas.gamma))
    a = fit(rig, [rec], ["pipe.restriction"])
    b = fit(adiabatic, [rec], ["pipe.restriction"])
    cmp = compare_results({"isothermal": a, "adiabatic": b})
    assert cmp.rows[0][0] == "isothermal" and "supports isothermal" in cmp.verdict


def test_cli_json_out_and_report(tmp_path):
    cmd = [sys.executable, "-W", "ignore", "-m", "airspring", "fit", "nieto2008-rig",
           f"stiffness@cr1e-7:{EXAMPLES / 'stiffness.csv'}", "--free", "spring.volume,pipes.cr1e-7.restriction",
           "--bounds", "spring.volume=0.3L:3L", "--out", str(tmp_path / "fitted.toml"), "--report", str(tmp_path / "rep"),
           "--json"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert set(d) == {"result", "units", "pipes", "parameters", "correlation", "cost", "aic", "bic", "dof", "model",
                      "warnings"}
    assert d["dof"] == 48
    import tomllib

    fitted = parse_config(tomllib.loads((tmp_path / "fitted.toml").read_text()))
    assert fitted.parameter("spring.volume") == d["parameters"]["spring.volume"]["value"]
    assert (tmp_path / "rep" / "report.md").exists() and (tmp_path / "rep" / "fit.png").exists()


def test_suspension_law_parameters():
    import dataclasses

    from airspring.model.components import Pipe

    s = load_config("nieto2008-rig")
    s = s.replace(gas=dataclasses.replace(s.gas, thermal="heat_transfer"), pipes=(Pipe(name="p", diameter=4e-3, length=1.0),))
    assert s.parameter("pipe.minor_loss") == 1.5 and s.kind_of("pipe.minor_loss") == "dimensionless"
    t = s.with_parameter("pipes.p.minor_loss", 2.0).with_parameter("spring.thermal_time_constant", 3.0)
    assert t.parameter("pipe.minor_loss") == 2.0 and t.parameter("spring.thermal_time_constant") == 3.0
    assert s.kind_of("spring.thermal_time_constant") == "time"
    with pytest.raises(InputError, match="not set"):
        s.parameter("spring.thermal_time_constant")


def _assert_collapsed(res, names):
    u = res.uncertainty
    assert any("reproduced exactly" in w for w in res.warnings)
    for i, n in enumerate(names):
        v = res.values[n]
        assert u.stderr[i] == 0 and u.ci_low[i] == v == u.ci_high[i]
        assert u.profile[n] == (v, v)


def test_noise_free_rig_record_collapses_the_intervals_instead_of_crashing():
    """Issue 17: V_s, lambda and C_r of a noise-free stiffness-rig record (pipe cr1e-8 of the
    four-pipe rig) raised ValueError in the profile (brentq with both ends above the threshold)."""
    s = load_config("nieto2008-rig")
    f = np.geomspace(0.1, 25, 40)
    rec = FrequencyRecord("stiffness", f, _stiffness(s.with_pipe("cr1e-8"), f), pipe="cr1e-8")
    names = ["spring.volume", "spring.area_slope", "pipes.cr1e-8.restriction"]
    res = fit(s, [rec], names)
    _assert_collapsed(res, names)
    assert res.to_dict()["parameters"]["spring.volume"]["stderr"] == 0


def test_noise_free_pipe_diameter_collapses_the_intervals():
    """Issue 17: ``pipe.diameter`` free on a noise-free record of the bus spring (pipe law)."""
    s = load_config(str(ROOT / "examples" / "bus.toml"))
    f = np.geomspace(0.1, 25, 10)
    rec = FrequencyRecord("stiffness", f, _stiffness(s, f))
    res = fit(s.with_parameter("pipe.diameter", 0.012), [rec], ["pipe.diameter"], options=FitOptions(starts=2))
    assert res.values["pipe.diameter"] == pytest.approx(0.01, rel=1e-8)
    _assert_collapsed(res, ["pipe.diameter"])


def test_profile_side_that_cannot_be_bracketed_is_undetermined_not_an_error():
    """The profile's inner end above the threshold (a re-minimised cost not reproducible at
    round-off) leaves that side undetermined with a note instead of raising brentq's ValueError."""
    from types import SimpleNamespace

    from airspring.fit.uncertainty import _profile

    class Offset:  # the cost never returns to the fit's: 0.5 everywhere against a fitted 0
        def fun(self, th):
            return np.array([1.0])

    q = SimpleNamespace(from_theta=lambda t: t)
    result = SimpleNamespace(theta=np.array([0.0]), cost=0.0, problem=SimpleNamespace(free=[q]))
    out, note = _profile(result, Offset(), np.array([-1.0]), np.array([1.0]), 0, 1e-3, 2.0, 1e-12, None)
    assert out == (None, None)
    assert "low side undetermined" in note and "high side undetermined" in note
