"""The validity checks at every solver step (``make_result`` with ``steps``): the lean
:func:`airspring.solvers.simulate.step_numbers` gives the same notes as the full outputs over
the steps (what ``make_result`` evaluated before)."""

from __future__ import annotations

import numpy as np
import pytest

import airspring.solvers.simulate as sim
from airspring.signals.excitation import Step
from airspring.solvers.simulate import SolverOptions, simulate

from test_compiled import suspension  # noqa: E402 (tests/solvers on sys.path, rootdir importmode)


def _full(model, t, U, excitation):
    """What make_result computed at the steps before step_numbers: every output signal."""
    o = model.outputs(t, U, excitation)
    return o["z"], o["reynolds"], o["mach"]


@pytest.mark.parametrize("pipe,kinds", [("laminar", {"reynolds", "mach", "stroke"}), ("nieto2008", {"stroke"})])
@pytest.mark.parametrize("engine", ["compiled", "scipy"])
def test_step_checks_give_the_same_notes_as_the_full_outputs(pipe, kinds, engine, monkeypatch):
    """A 70 mm step on the mass rig leaves the stroke (and, through a 3 mm laminar pipe, the
    laminar and slow-flow limits), partly between output times: the same notes, values and times
    with the lean step checks as with every output signal evaluated at the steps."""
    s = suspension(pipe, "isothermal")
    run = lambda: simulate(s, Step(0.07, time=0.01), 0.3, n_points=7,  # noqa: E731
                           options=SolverOptions(engine=engine), warn=False)
    seen = []
    lean = sim.step_numbers

    def spy(model, t, U, excitation):
        seen.append(t.size)
        return lean(model, t, U, excitation)

    monkeypatch.setattr(sim, "step_numbers", spy)
    a = run()
    monkeypatch.setattr(sim, "step_numbers", _full)
    b = run()
    assert seen and seen[0] > 7  # the steps were checked
    assert a.validity == b.validity
    assert {n.kind for n in a.validity} == kinds
    # the worst values came from the steps, not only the 7 output samples
    z_out = np.concatenate([a.z])
    stroke = next(n for n in a.validity if n.kind == "stroke")
    assert stroke.span[0] < z_out.min() or stroke.span[1] > z_out.max()


def test_step_numbers_equal_the_outputs_at_the_steps():
    """z equal to the outputs' bit for bit; Re and Ma the outputs' where the diameter is known,
    None where it is not."""
    for pipe in ("laminar", "nieto2008"):
        s = suspension(pipe, "isothermal")
        model = sim.NonlinearModel(s)
        t = np.linspace(0.0, 0.3, 50)
        ex = Step(0.07, time=0.01)
        res = simulate(s, ex, 0.3, t_eval=t, options=SolverOptions(engine="scipy"), warn=False)
        z, re, ma = sim.step_numbers(model, t, res.states, ex)
        zf, ref, maf = _full(model, t, res.states, ex)
        assert np.array_equal(z, zf)
        if pipe == "laminar":
            assert np.array_equal(re, ref) and np.array_equal(ma, maf)
        else:
            assert re is None and ma is None and ref is None


def test_step_checks_on_the_quarter_car(monkeypatch):
    """The quarter car (z = z0 + x - x_w, no input): a 60 mm kerb hits the rebound stop, between
    output times; the same notes as with the full outputs at the steps."""
    from pathlib import Path

    from airspring.config import load_config

    qc = load_config(Path(__file__).parents[2] / "examples" / "quarter_car.toml").variants()[0]
    run = lambda: simulate(qc, Step(0.06, time=0.01, rise_time=0.01), 0.6, rig="quarter", n_points=7,  # noqa: E731
                           options=SolverOptions(engine="compiled"), warn=False)
    a = run()
    monkeypatch.setattr(sim, "step_numbers", _full)
    b = run()
    assert a.validity == b.validity
    assert "stop" in {n.kind for n in a.validity}


def test_step_numbers_on_the_stiffness_rig():
    """z = z0 + e there: the excitation evaluated at the steps, equal to the outputs' z."""
    from airspring.signals.excitation import Sine

    s = suspension("nieto2008", "isothermal")
    model = sim.NonlinearModel(s, "stiffness")
    t = np.linspace(0.0, 0.5, 40)
    ex = Sine(amplitude=0.02, frequency=2.0)
    res = simulate(s, ex, 0.5, t_eval=t, rig="stiffness", options=SolverOptions(engine="scipy"), warn=False)
    z = sim.step_numbers(model, t, res.states, ex)[0]
    assert np.array_equal(z, _full(model, t, res.states, ex)[0]) and np.ptp(z) > 0.03
