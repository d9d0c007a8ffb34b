"""A batch whose steady state fails at some points keeps the others (issue 17), and an undamped
system says why marching cannot settle instead of marching 400 periods in vain."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from airspring import analysis
from airspring.errors import FailureWarning, SimulationError
from airspring.config import load_config
from airspring.signals.excitation import Sine
from airspring.solvers import steady
from airspring.solvers.simulate import NonlinearModel
from airspring.solvers.steady import SteadyStateOptions, periodic_steady_state, slowest_mode, steady_states

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
#: the closed car spring (examples/car_closed.toml) on the mass rig: nothing damps it
CLOSED_MASS = (EXAMPLES / "car_closed.toml").read_text().replace('pressure = "7 bar"   # gauge', 'mass = "678 kg"')


@pytest.fixture(scope="module")
def closed_mass(tmp_path_factory):
    path = tmp_path_factory.mktemp("closed") / "closed_mass.toml"
    path.write_text(CLOSED_MASS)
    return load_config(path)


def hb_fails_at(monkeypatch, frequency):
    """Harmonic balance made to report no convergence at ``frequency`` [Hz] (as it does near the
    undamped resonance), whatever the engine can do there."""
    real = steady.harmonic_balance

    def wrapped(variants, frequencies, *args, **kwargs):
        sol = real(variants, frequencies, *args, **kwargs)
        sol.converged[np.isclose(np.asarray(frequencies, float), frequency)] = False
        return sol

    monkeypatch.setattr(steady, "harmonic_balance", wrapped)


def test_undamped_mode_found(closed_mass):
    f, zeta = slowest_mode(NonlinearModel(closed_mass.variants()[0], "mass"))
    assert 1.4 < f < 1.6 and zeta == 0.0
    damped = load_config("nieto2008").with_pipe("cr1e-6")
    assert slowest_mode(NonlinearModel(damped, "mass"))[1] > 1e-3


def test_undamped_march_fails_at_once_saying_why(closed_mass):
    # was: 400 periods marched (tens of seconds), then "no periodic steady state ... 400 periods"
    with pytest.raises(SimulationError, match=r"no periodic steady state at f = 1\.2 Hz .*the system is undamped "
                                              r"\(its mode at 1\.\d+ Hz has damping ratio 0.*never decays.*damper"):
        periodic_steady_state(closed_mass.variants()[0], Sine(1.5e-3, 1.2), options=SteadyStateOptions(method="march"))


def test_lightly_damped_march_says_how_many_periods():
    sus = load_config("nieto2008").with_pipe("cr1e-6")
    with pytest.raises(SimulationError, match=r"within 5 periods .*least damped mode .* needs about [\d.e+]+ periods"):
        periodic_steady_state(sus, Sine(1.5e-3, 2.5), options=SteadyStateOptions(method="march", max_periods=5))


def test_batch_records_failures(closed_mass, monkeypatch):
    hb_fails_at(monkeypatch, 1.48)
    f = [1.2, 1.48, 2.0]
    with pytest.raises(SimulationError, match="undamped"):  # the default: the first failure raises
        steady_states([closed_mass.variants()[0]], f, 1.5e-3, rig="mass")
    b = steady_states([closed_mass.variants()[0]], f, 1.5e-3, rig="mass", on_failure="record")
    assert b.ok.tolist() == [[True, False, True]]
    assert [(x.pipe, x.frequency) for x in b.failures] == [("closed", 1.48)] and "undamped" in b.failures[0].reason
    assert np.isnan(b.harmonics["x"][0, 1]) and np.all(np.isfinite(b.harmonics["x"][0, [0, 2]]))


def test_transmissibility_keeps_finished_points(closed_mass, monkeypatch):
    hb_fails_at(monkeypatch, 1.48)
    with pytest.warns(FailureWarning, match=r"transmissibility: 1 of 3 points failed"):
        r = analysis.transmissibility(closed_mass, [1.2, 1.48, 2.0], show_progress=False)
    assert np.isnan(r.response[0, 1]) and np.all(np.isfinite(r.response[0, [0, 2]]))
    assert r.failures[0].frequency == 1.48 and "undamped" in r.failures[0].reason
    d = r.to_dict()
    assert d["pipes"]["closed"]["magnitude"][1] is None and d["failures"][0]["frequency_hz"] == 1.48
    cols = r.columns()
    assert list(cols["status"][[0, 2]]) == ["ok", "ok"] and cols["status"][1].startswith("failed: no periodic")
    with pytest.raises(SimulationError, match="undamped"):
        analysis.transmissibility(closed_mass, [1.2, 1.48], show_progress=False, on_failure="raise")
    with pytest.raises(SimulationError, match=r"undamped.*\(and the other 1 points\)"):  # all failed: no result
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            analysis.transmissibility(closed_mass, [1.2, 1.48], show_progress=False,
                                      options=SteadyStateOptions(method="march"))


def test_carding_keeps_finished_loops(monkeypatch):
    sus = load_config("nieto2008-rig").with_pipe("cr1e-6")
    real = steady.periodic_steady_state

    def failing(suspension, excitation, **kwargs):
        if excitation.frequency == 3.0:
            raise SimulationError("no periodic steady state at f = 3 Hz (made to fail)")
        return real(suspension, excitation, **kwargs)

    monkeypatch.setattr(steady, "periodic_steady_state", failing)
    with pytest.warns(FailureWarning, match="carding: 1 of 2"):
        c = analysis.carding(sus, [1.0, 3.0], amplitude=1e-3, show_progress=False,
                             options=SteadyStateOptions(method="march"))
    assert np.isfinite(c.energy[0, 0]) and np.isnan(c.energy[0, 1])
    d = c.to_dict()
    (p,) = d["pipes"].values()
    assert p["energy_per_cycle_j"][0] is not None and p["energy_per_cycle_j"][1] is None
    assert list(p["failed"]) == ["3"] and "made to fail" in p["failed"]["3"]


def test_no_dynamics_needs_no_solver():
    # the closed spring on the stiffness rig has no state but its air mass: held, not marched
    sus = load_config(EXAMPLES / "car_closed.toml")
    r = analysis.dynamic_stiffness(sus, [0.5, 5.0], show_progress=False)
    assert r.periods.tolist() == [[0, 0]] and np.allclose(np.abs(r.response), np.abs(r.linear), rtol=1e-3)
