"""The fit's cost (issue 18 item 3): parameter sets asked for again are not run again, the search
runs with one BLAS thread, a step record marches on the compiled engine, and the model at the
solution still says its validity notes."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from airspring.errors import ValidityWarning
from airspring.fit import FitOptions, ModalRecord, StepRecord, read_record
from airspring.fit.model import Problem, free_parameters
from airspring.fit.solve import fit_problem
from airspring.config import load_config
from airspring.model.linear import LinearModel

STEP = Path(__file__).resolve().parents[2] / "examples" / "identification" / "step.csv"


@pytest.fixture(scope="module")
def modal_problem():
    s = load_config("nieto2008").with_pipe("cr1e-7")
    lm = LinearModel.from_suspension(s)
    rec = ModalRecord(lm.natural_frequency * 1.01, lm.damping_ratio, pipe=None, source="modes")
    return lambda: Problem(s, [rec], free_parameters(s, ["spring.volume"]), "linear")


def _short_step(n=101):
    rec = read_record("step", str(STEP), "cr1e-7")[0]
    return StepRecord(rec.time[:n], rec.x[:n], rec.size, pipe=rec.pipe, source=rec.source)


def test_a_parameter_set_asked_for_again_is_not_run_again(modal_problem):
    P = modal_problem()
    th = P.start()
    a = P.residuals(th[None, :])
    sets = np.array([th, th + 0.01, th])
    b = P.residuals(sets)
    assert P.evaluations == 2 and P.requested == 4  # th once, th + 0.01 once
    np.testing.assert_array_equal(b[0], a[0])
    np.testing.assert_array_equal(b[2], a[0])
    assert not np.array_equal(b[1], a[0])
    c = P.residuals(th[None, :], memo=False)  # run again, whatever is kept
    assert P.evaluations == 3
    np.testing.assert_array_equal(c, a)


def test_the_kept_sets_are_bounded(modal_problem, monkeypatch):
    P = modal_problem()
    monkeypatch.setattr(Problem, "MEMO", 4)
    th = P.start()
    P.residuals(th + 0.001 * np.arange(10)[:, None])
    assert len(P._memo) == 4
    P.residuals(th[None, :])  # the first set was dropped: run again
    assert P.evaluations == 11


def test_the_search_runs_with_one_blas_thread(modal_problem, monkeypatch):
    from threadpoolctl import threadpool_info

    seen = []
    evaluate = Problem._evaluate

    def spy(self, thetas):
        seen.extend(i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas")
        return evaluate(self, thetas)

    monkeypatch.setattr(Problem, "_evaluate", spy)
    fit_problem(modal_problem(), FitOptions(starts=1, profile=False))
    assert seen and set(seen) == {1}


def test_a_step_record_marches_on_the_compiled_engine(monkeypatch):
    from airspring.solvers import compiled_march

    calls = []
    march = compiled_march.march_compiled

    def spy(*args, **kwargs):
        calls.append(1)
        return march(*args, **kwargs)

    monkeypatch.setattr(compiled_march, "march_compiled", spy)
    s = load_config("nieto2008")
    P = Problem(s, [_short_step()], free_parameters(s, ["pipes.cr1e-7.restriction"]), "nonlinear")
    th = P.start()
    r = P.residuals(np.array([th, th + 1e-3]))
    assert np.all(np.isfinite(r)) and np.all(np.abs(r) < 1e-3)  # metres: the record's own scale
    assert len(calls) == 2


def test_the_solution_says_its_notes_although_its_residuals_are_kept():
    s = load_config("nieto2008")
    P = Problem(s, [_short_step()], free_parameters(s, ["pipes.cr1e-7.restriction"]), "linear")
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        fit_problem(P, FitOptions(starts=1, profile=False))
    notes = [w for w in got if issubclass(w.category, ValidityWarning)]
    assert notes  # the isothermal reservoir at the step's frequency: said at the solution
    assert len({str(w.message) for w in notes}) == len(notes)
