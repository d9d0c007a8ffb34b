"""Fitting a force law (issue 20 item 2): Berg's friction recovered from a quasi-static loop
record and from step records at two sizes, with intervals that cover the truth (coverage over
seeds in the acceptance run), and the comparison with and without [spring.friction] choosing
friction when the records have it and not when they do not.

The hidden design: a small closed car spring (200 mm, 1.6 L, 95 cm^2, isothermal) with Berg's
friction F_max = 100 N (1.5 % of the 6.4 kN load), x_2 = 1 mm. Its records are made by the
engines (the loop's periodic steady state, time marching of the steps) with seeded Gaussian
noise; every fit starts from a config 30-40 % off.
"""

import json
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from airspring.errors import InputError
from airspring.fit import LoopRecord, StepRecord, fit, read_record
from airspring.fit.compare import CLEAR_DELTA, compare_variants, without_element
from airspring.fit.model import periodic_loops
from airspring.config import parse_config

KEYS = ["spring.friction.max_force", "spring.friction.half_displacement"]
TRUTH = {"spring.friction.max_force": 100.0, "spring.friction.half_displacement": 1e-3}
GUESS = {"spring.friction.max_force": 130.0, "spring.friction.half_displacement": 1.4e-3}
CONFIG = """
[spring]
height = "200 mm"
volume = "1.6 L"
area = "95 cm^2"
area_slope = "-0.02 m^2/m"

[spring.friction]
law = "berg"
max_force = "{F} N"
half_displacement = "{x2} mm"

[load]
mass = "650 kg"
"""
#: The loop: 0.1 Hz (quasi-static), 5 mm, 48 samples, force noise [N].
LOOP = {"frequency": 0.1, "amplitude": 5e-3, "samples": 48, "noise": 0.5}
#: The steps: sizes [m], 1.2 s at 100 samples/s, displacement noise [m].
STEPS = {"sizes": (3e-3, 12e-3), "duration": 1.2, "samples": 121, "noise": 2e-5}


def design(values=TRUTH):
    text = CONFIG.format(F=values["spring.friction.max_force"], x2=values["spring.friction.half_displacement"] * 1e3)
    return parse_config(tomllib.loads(text), source="test design")


def loop_record(truth, seed, noise=LOOP["noise"]):
    """One period of the loop of ``truth`` at uniform phases, with noise of ``noise`` N."""
    ph = 2 * np.pi * np.arange(LOOP["samples"]) / LOOP["samples"]
    s = truth.without_mass()
    F = periodic_loops([s], LOOP["frequency"], LOOP["amplitude"], ph)[0]
    F = F + np.random.default_rng(seed).normal(0.0, noise, F.size)
    H = s.spring.height + LOOP["amplitude"] * np.sin(ph)
    return LoopRecord(H, F, ph, LOOP["frequency"], LOOP["amplitude"], source=f"loop seed {seed}")


def step_records(truth, seed):
    from airspring.signals.excitation import Step
    from airspring.solvers.simulate import simulate_batch

    t = np.linspace(0.0, STEPS["duration"], STEPS["samples"])
    rng = np.random.default_rng(1000 + seed)
    out = []
    for size in STEPS["sizes"]:
        (r,) = simulate_batch([truth], Step(size), STEPS["duration"], t_eval=t, warn=False)
        out.append(StepRecord(t, r.x + rng.normal(0.0, STEPS["noise"], t.size), size,
                              source=f"step {size * 1e3:g} mm seed {seed}"))
    return out


def covered(res):
    """Per key: whether the 95 % interval holds the truth."""
    u = res.uncertainty
    return {k: bool(u.ci_low[i] <= TRUTH[k] <= u.ci_high[i]) for i, k in enumerate(res.values)}


# --- the loop record ------------------------------------------------------------------------------
def test_loop_csv_phases_and_errors(tmp_path):
    """A loop CSV (height, force; one period without a time column, or with one): the phases
    follow the height's sine whatever the first sample's phase; no frequency is an error naming
    the fix."""
    N, a, z0, phi = 40, 5e-3, 0.2, 0.7
    ph = phi + 2 * np.pi * np.arange(N) / N
    F = 6600.0 + 40 * np.cos(ph)
    rows = "\n".join(f"{float((z0 + a * np.sin(p)) * 1e3)!r},{float(f)!r}" for p, f in zip(ph, F))
    path = tmp_path / "loop.csv"
    path.write_text(f"# frequency = 0.1 Hz\n# noise_force = 0.5 N\nheight [mm],force [N]\n{rows}\n")
    (rec,) = read_record("loop", str(path))
    assert rec.kind == "loop" and rec.rig == "stiffness" and rec.frequency == 0.1
    assert rec.amplitude == pytest.approx(a, rel=1e-9) and rec.noise == {"force": 0.5}
    assert np.allclose(np.angle(np.exp(1j * (rec.phase - ph))), 0.0, atol=1e-9)
    timed = tmp_path / "timed.csv"
    t = np.arange(2 * N) / (N * 0.1)
    timed.write_text("# frequency = 0.1 Hz\ntime [s],height [m],force [N]\n" + "\n".join(
        f"{float(tk)!r},{float(z0 + a * np.sin(2 * np.pi * 0.1 * tk + phi))!r},1.0" for tk in t) + "\n")
    (rec2,) = read_record("loop", str(timed))
    assert np.allclose(np.angle(np.exp(1j * (rec2.phase - (2 * np.pi * 0.1 * t + phi)))), 0.0, atol=1e-9)
    bare = tmp_path / "bare.csv"
    bare.write_text(f"height [mm],force [N]\n{rows}\n")
    with pytest.raises(InputError, match="# frequency = 0.1 Hz"):
        read_record("loop", str(bare))


def test_periodic_loops_agree_with_steady_state_march():
    """The fit's batched loop (:func:`periodic_loops`) is the stiffness rig's periodic steady
    state of :func:`steady_states` (time marching), to 1e-3 N of a 700 N loop."""
    from airspring.solvers.steady import SteadyStateOptions, steady_states

    s = design().without_mass()
    b = steady_states([s], [0.1], 5e-3, rig="stiffness", options=SteadyStateOptions(method="march", samples=32))
    ph = 2 * np.pi * np.arange(32) / 32
    F = periodic_loops([s], 0.1, 5e-3, ph)[0]
    assert np.max(np.abs(F - b.force[0, 0])) < 1e-3


@pytest.mark.parametrize("seed", [0, 1])
def test_loop_fit_recovers_berg_within_intervals(seed):
    """A noisy quasi-static loop recovers F_max and x_2 within their 95 % intervals."""
    res = fit(design(GUESS), [loop_record(design(), seed)], KEYS, model="nonlinear")
    assert all(covered(res).values()), (res.values, res.uncertainty.ci_low, res.uncertainty.ci_high)
    u = res.uncertainty
    assert u.stderr[0] / res.values[KEYS[0]] < 0.01  # the loop places F_max to under 1 %


def test_step_fit_recovers_berg_within_intervals():
    """Steps at 3 and 12 mm (damping falls with the size: friction) recover F_max and x_2
    within their 95 % intervals."""
    res = fit(design(GUESS), step_records(design(), 0), KEYS, model="nonlinear")
    assert all(covered(res).values()), (res.values, res.uncertainty.ci_low, res.uncertainty.ci_high)


def test_without_element_errors():
    s = design()
    assert without_element(s, "spring.friction").forces == ()
    with pytest.raises(InputError, match="spring.rubber.*spring.friction"):
        without_element(s, "spring.rubber")


def test_comparison_prefers_no_friction_for_records_without():
    """Records of the design without friction: the fit with friction finds nothing to gain (its
    two extra parameters buy less than AIC's and BIC's penalties), so the comparison does not
    choose friction."""
    clean = without_element(design(), "spring.friction")
    rec = loop_record(clean, 3)
    bounds = {KEYS[0]: (1e-2, 1e3), KEYS[1]: (1e-5, 1e-2)}
    res = fit(design(GUESS), [rec], KEYS, bounds=bounds, model="nonlinear")
    cmp = compare_variants(res, [("without spring.friction", without_element(design(GUESS), "spring.friction"))],
                           [rec], KEYS, [], "nonlinear")
    rows = {r[0]: r for r in cmp.rows}
    without, with_ = rows["without spring.friction"], rows[""] if "" in rows else rows["config"]
    assert without[5] < with_[5]  # BIC
    assert with_[4] - without[4] > -CLEAR_DELTA  # AIC does not clearly choose friction
    assert not cmp.verdict.startswith("the data supports config")


def test_cli_chooses_friction_for_records_with_it(tmp_path):
    """``airspring fit CONFIG loop:PATH --free KEYS --model nonlinear --without spring.friction``:
    one command that fits the friction and says it is needed (AIC and BIC). The file's first
    sample is at phase 0 (a regression: the compiled march refused an output at its start time)."""
    rec = loop_record(design(), 5)
    path = tmp_path / "loop.csv"
    path.write_text("# frequency = 0.1 Hz\nheight [m],force [N]\n"
                    + "\n".join(f"{float(h)!r},{float(f)!r}" for h, f in zip(rec.height, rec.force)) + "\n")
    cfg = tmp_path / "guess.toml"
    cfg.write_text(CONFIG.format(F=GUESS[KEYS[0]], x2=GUESS[KEYS[1]] * 1e3))
    out = subprocess.run([sys.executable, "-m", "airspring", "fit", str(cfg), f"loop:{path}", "--free", ",".join(KEYS),
                          "--model", "nonlinear", "--without", "spring.friction", "--json"],
                         check=True, capture_output=True, text=True)
    d = json.loads(out.stdout)
    p = d["parameters"]
    for k in KEYS:
        assert p[k]["ci_low"] <= TRUTH[k] <= p[k]["ci_high"]
    best, other = d["compare"]["variants"][:2]
    assert best["name"] == str(cfg) and other["name"] == "without spring.friction"
    assert other["delta_aic"] > CLEAR_DELTA and other["delta_bic"] > CLEAR_DELTA
    assert d["compare"]["verdict"].startswith(f"the data supports {cfg}")


@pytest.mark.acceptance
def test_loop_fit_coverage_over_20_seeds():
    """Coverage of the 95 % intervals over 20 seeds of the loop record: at least 17 of 20 per
    parameter. With intervals of the promised 95 %, 16 or fewer happen with probability 1.6 %
    (binomial); intervals of 80 % coverage would pass with probability 41 %, of 70 % with 11 %."""
    hits = {k: 0 for k in KEYS}
    for seed in range(20):
        res = fit(design(GUESS), [loop_record(design(), 100 + seed)], KEYS, model="nonlinear")
        for k, ok in covered(res).items():
            hits[k] += ok
    assert all(h >= 17 for h in hits.values()), hits


def test_fixed_variant_is_evaluated_with_its_noise_estimated():
    """A variant with none of the free parameters (the config without its friction) is evaluated
    as it is: its noise is the residuals' r.m.s. (maximum likelihood) and its AIC counts that one
    estimated noise, so its likelihood compares with a fit's; on a loop of the design without
    friction it reproduces the record to its noise."""
    from airspring.fit.compare import compare_results, evaluate_fixed

    clean = without_element(design(), "spring.friction")
    rec = loop_record(clean, 7, noise=0.5)
    res = evaluate_fixed(clean, [rec], "nonlinear", name="without")
    u = res.problem.residuals(np.zeros((1, 0)))[0]
    assert res.sigma[0] == pytest.approx(np.sqrt(np.mean(u**2)), rel=1e-12)
    assert 0.35 < res.sigma[0] < 0.65
    n = rec.force.size
    ll = -0.5 * n * (np.log(2 * np.pi * res.sigma[0] ** 2) + 1)
    assert res.aic == pytest.approx(-2 * ll + 2, rel=1e-12) and res.bic == pytest.approx(-2 * ll + np.log(n), rel=1e-12)
    worse = evaluate_fixed(design(), [rec], "nonlinear", name="with 100 N")
    cmp = compare_results({"without": res, "with 100 N": worse})
    assert cmp.rows[0][0] == "without" and cmp.verdict.startswith("the data supports without")
