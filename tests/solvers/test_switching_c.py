"""The switching run on the C-level CVODE path (``switch_c`` in solvers/switching_c.py): the same
CVODE calls as through scikit-sundae's Python callbacks, so the same numbers."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import airspring.solvers.compiled_march as cmarch
import airspring.solvers.switching as sw
import airspring.solvers.switching_c as swc
from airspring.control.controllers import FixedValve, KnownFrequency
from airspring.errors import SimulationError
from airspring.config import load_config
from airspring.signals.excitation import Chirp, SteppedSine, Step
from airspring.solvers.simulate import SolverOptions

QUARTER = Path(__file__).parents[2] / "examples" / "quarter_car.toml"


def _runs(s, ex, T, make_ctrl, monkeypatch, **kw):
    """``(C level, scikit-sundae)`` results of one switching run, and how often ``switch_c`` ran."""
    seen = []
    c = swc.switch_c

    def spy(*a, **k):
        seen.append(1)
        return c(*a, **k)

    monkeypatch.setattr(swc, "switch_c", spy)
    out = []
    for level in (True, False):
        monkeypatch.setattr(cmarch, "C_LEVEL", level)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out.append(sw.simulate_switching(s, ex, T, make_ctrl(), options=SolverOptions(rtol=1e-8), **kw))
    return out[0], out[1], len(seen)


@pytest.mark.parametrize("ex", [Chirp(5e-3, 1.0, 5.0, 3.0), SteppedSine(5e-3, (1.5, 2.0, 3.5), 1.0)],
                         ids=["chirp", "stepped"])
def test_c_switching_equals_the_python_callback_path(ex, monkeypatch):
    """The known-frequency rule through the transition (one switch; the stepped sine restarts at
    every dwell): states, valve, switch times, nfev and notes identical on both paths."""
    s = load_config("nieto2008")
    below, above = sw.strategy_pipes(s)
    a, b, c_runs = _runs(s, ex, 3.0, lambda: KnownFrequency(2.6, below, above, hysteresis=0.0, min_dwell=0.0),
                         monkeypatch)
    assert c_runs == 1
    assert a.switches == b.switches == 1 and a.switch_times == b.switch_times
    assert np.array_equal(a.result.states, b.result.states)
    assert np.array_equal(a.valve, b.valve)
    assert a.result.nfev == b.result.nfev
    assert a.result.validity == b.result.validity


def test_c_switching_with_an_ideal_step_and_the_quarter_car(monkeypatch):
    """An ideal step (no packed form: the input packed constant per segment) on the mass rig, and
    a stepped sine on the quarter car: the C path, the same numbers."""
    s = load_config("nieto2008")
    a, b, c_runs = _runs(s, Step(0.005, time=0.5), 1.0, lambda: FixedValve(s.pipes[0].name), monkeypatch)
    assert c_runs == 1 and np.array_equal(a.result.states, b.result.states) and a.result.nfev == b.result.nfev
    qc = load_config(QUARTER)
    below, above = sw.strategy_pipes(qc)
    a, b, c_runs = _runs(qc, SteppedSine(5e-3, (1.0, 3.0), 0.5), 1.0,
                         lambda: KnownFrequency(2.0, below, above, hysteresis=0.0, min_dwell=0.0), monkeypatch)
    assert c_runs == 1 and a.switches == 1
    assert np.array_equal(a.result.states, b.result.states) and np.array_equal(a.valve, b.valve)


def test_c_switching_out_of_the_stroke_says_so():
    """A 60 mm chirp past the stroke: the same error as before, from the C path."""
    s = load_config("nieto2008")
    below, above = sw.strategy_pipes(s)
    with pytest.raises(SimulationError, match=r"left the physical range"):
        sw.simulate_switching(s, Chirp(0.06, 1.0, 4.0, 3.0), 3.0, KnownFrequency(2.6, below, above), warn=False)


def test_a_stop_within_rounding_of_a_breakpoint_is_the_breakpoint():
    """A stepped sine of dwell 17/15 s: its 9th dwell ends at 10.199999999999999 s, the output time
    10.2 s is 2e-15 s later. CVODE cannot start a step that short (CV_TOO_CLOSE): the run failed
    there (``airspring strategy nieto2008 --fmin 1 --fmax 3 --duration 17s``, every run); the stop
    is now the restart's instant."""
    import airspring as air
    from airspring.control.controllers import FixedValve
    from airspring.signals.excitation import SteppedSine
    from airspring.solvers.switching import simulate_switching
    from airspring.solvers.switching_c import too_close

    assert too_close(9 * (17 / 15), 10.2) and not too_close(10.2, 10.2 + 1e-13)
    s = air.load_config("nieto2008")
    ex = SteppedSine(1.5e-3, tuple(np.geomspace(1.0, 3.0, 15)), 17 / 15)
    t = np.arange(int(10.5 * 200) + 1) / 200.0
    sw = simulate_switching(s, ex, 10.5, FixedValve(s.pipes[0].name), t_eval=t, warn=False)
    assert np.all(np.isfinite(sw.result.x)) and sw.result.t[-1] == 10.5
