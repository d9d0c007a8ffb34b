"""The C-level CVODE path of the compiled engine (solvers/sundials.py, solvers/cvode_callbacks.py,
``_design_c`` in solvers/compiled_march.py): SUNDIALS calls numba cfunc callbacks, no Python per
evaluation. Checked against scikit-sundae's Python-callback path (the same solver: the same
numbers) and the scipy reference engine."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import airspring.solvers.compiled_march as cmarch
from airspring.errors import SimulationError
from airspring.config import load_config
from airspring.signals.excitation import Bump, Sine, Step
from airspring.signals.road import RoadExcitation
from airspring.solvers.simulate import SolverOptions, simulate

from test_compiled import suspension  # noqa: E402 (tests/solvers on sys.path, rootdir importmode)

QUARTER = Path(__file__).parents[2] / "examples" / "quarter_car.toml"
COMPILED = SolverOptions(engine="compiled")


@pytest.fixture
def paths(monkeypatch):
    """Which path each design took: counts of ``_design_c`` and ``_design_sksundae`` calls."""
    seen = {"c": 0, "py": 0}
    c, py = cmarch._design_c, cmarch._design_sksundae

    def c_(*a, **k):
        seen["c"] += 1
        return c(*a, **k)

    def py_(*a, **k):
        seen["py"] += 1
        return py(*a, **k)

    monkeypatch.setattr(cmarch, "_design_c", c_)
    monkeypatch.setattr(cmarch, "_design_sksundae", py_)
    return seen


def _both(run, monkeypatch):
    """``(C-level result, scikit-sundae result)`` of ``run()``."""
    a = run()
    monkeypatch.setattr(cmarch, "C_LEVEL", False)
    b = run()
    monkeypatch.setattr(cmarch, "C_LEVEL", True)
    return a, b


def test_the_c_engine_loads():
    lib, why = cmarch.engine_c()
    assert lib is not None, why


@pytest.mark.parametrize("pipe,gas", [("pipe-inertance", "isothermal"), ("orifice", "heat_transfer")])
def test_c_path_equals_the_python_callback_path_and_agrees_with_scipy(pipe, gas, paths, monkeypatch):
    """A 10 mm step (ideal: a constant input per segment) and a ramped one: the same solver, so
    the same numbers as through scikit-sundae's callbacks (to 1e-12), and within 1e-5 of a tight
    scipy reference; the recorded steps are the same."""
    s = suspension(pipe, gas, "linear", True)
    t = np.linspace(0.0, 0.2, 41)
    for ex in (Step(0.01, time=0.05), Step(0.01, time=0.05, rise_time=0.02)):
        run = lambda: simulate(s, ex, 0.2, t_eval=t, options=COMPILED, warn=False)  # noqa: E731
        a, b = _both(run, monkeypatch)
        assert np.max(np.abs(a.states - b.states) / np.max(np.abs(b.states), axis=1, keepdims=True)) < 1e-12
        assert a.nfev == b.nfev
        assert np.max(np.abs(a.air_mass / a.air_mass[0] - 1.0)) < 1e-12
    ref = simulate(s, ex, 0.2, t_eval=t, options=SolverOptions(engine="scipy", rtol=1e-10, atol=1e-12), warn=False)
    assert np.max(np.abs(a.x - ref.x)) < 1e-5 * np.max(np.abs(ref.x))
    assert paths["c"] == 2 and paths["py"] == 2


def test_quarter_car_road_on_the_c_path(paths, monkeypatch):
    """A spline road on the quarter car (a batch of 2 pipes with output times: no step record):
    the C path equals the Python-callback path and agrees with scipy."""
    qc = load_config(QUARTER)
    ex = RoadExcitation("C", 20.0, 0.3, seed=3, interpolation="quintic")
    t = np.linspace(0.0, 0.3, 61)
    from airspring.solvers.simulate import simulate_batch

    variants = qc.variants()[:2]
    run = lambda eng="compiled": simulate_batch(variants, ex, 0.3, rig="quarter", t_eval=t,  # noqa: E731
                                                options=SolverOptions(method="BDF", engine=eng), warn=False)
    a, b = _both(run, monkeypatch)
    ref = run("scipy")
    for ra, rb, rr in zip(a, b, ref):
        travel = rr.signals["travel"]
        assert np.max(np.abs(ra.signals["travel"] - rb.signals["travel"])) < 1e-12 * np.max(np.abs(travel))
        assert np.max(np.abs(ra.signals["travel"] - travel)) < 1e-5 * np.max(np.abs(travel))
    assert paths["c"] == 2 and paths["py"] == 2


def test_excitation_without_a_compiled_form_uses_the_python_callbacks(paths):
    """A road with linear interpolation has no compiled form: scikit-sundae's path; a bump has one."""
    s = suspension("nieto2008", "isothermal")
    road = RoadExcitation("C", 20.0, 0.3, seed=1)
    assert cmarch.pack_input(road) is None
    res = simulate(s, road, 0.3, n_points=21, options=COMPILED, warn=False)
    assert res.success and paths == {"c": 0, "py": 1}
    res = simulate(s, Bump(0.005, 0.2, 5.0), 0.4, n_points=21, options=COMPILED, warn=False)
    assert res.success and paths == {"c": 1, "py": 1}


def test_stroke_exit_on_the_c_path(paths):
    """A sine on the stiffness rig past V_s(z) = 0 (z = 100 mm): the root stops CVODE at the
    crossing, the same SimulationError as the scipy engine's."""
    s = suspension("nieto2008", "isothermal")
    with pytest.raises(SimulationError, match="left the physical range") as err:
        simulate(s, Sine(amplitude=0.2, frequency=1.0), 1.0, rig="stiffness", options=COMPILED, warn=False)
    t_cross = 0.5 + np.arcsin((0.15 - 1e-6) / 0.2) / (2 * np.pi)
    assert err.value.outside["time"] == pytest.approx(t_cross, abs=1e-6)
    assert err.value.outside["height"] == pytest.approx(0.1, abs=1e-5)
    assert paths["c"] == 1
    # starting outside: the same error before CVODE runs
    with pytest.raises(SimulationError, match="left the physical range"):
        simulate(s, Step(-0.2), 0.1, rig="stiffness", options=COMPILED, warn=False)


@pytest.mark.parametrize("record", [True, False])
def test_cvode_failure_is_a_simulation_error_naming_the_flag(record, monkeypatch):
    """CVODE's negative flag (here CV_TOO_MUCH_WORK: the step limit, counted over the recording
    runs' chunks) becomes the engine's ``failed`` error with the flag's name."""
    monkeypatch.setattr(cmarch, "MAX_STEPS", 40)
    monkeypatch.setattr(cmarch, "RECORD_CHUNK", 15)
    s = suspension("pipe-inertance", "isothermal")
    t = np.linspace(0.0, 0.5, 11)
    from airspring.solvers.simulate import simulate_batch

    with pytest.raises(SimulationError, match="the solver failed at t = .*CV_TOO_MUCH_WORK"):
        if record:
            simulate(s, Step(0.01), 0.5, t_eval=t, options=COMPILED, warn=False)
        else:
            simulate_batch([s, s], Step(0.01), 0.5, t_eval=t, options=COMPILED, warn=False)


def test_step_record_over_chunks(monkeypatch):
    """The root function records every step's state into the buffer; over many small CVode calls
    (a chunk of 7 steps each, the record emptied when 20 rows are left) the run and its steps are
    those of one long call, and those of scikit-sundae's path."""
    s = suspension("pipe-inertance", "isothermal")
    t = np.linspace(0.0, 0.3, 7)
    ex = Step(0.01, time=0.02)
    from airspring.model.core import Model
    from airspring.solvers.simulate import march

    core = Model([s], "mass")

    def steps():
        _, U, _, (st, su), _ = march(core, [ex], (0.0, 0.3), core.equilibrium(), options=COMPILED, t_eval=t)
        return U, st, su

    U1, st1, su1 = steps()
    monkeypatch.setattr(cmarch, "RECORD_CHUNK", 7)
    monkeypatch.setattr(cmarch, "RECORD_SPARE", 20)
    U2, st2, su2 = steps()
    monkeypatch.setattr(cmarch, "C_LEVEL", False)
    U3, st3, su3 = steps()
    assert st1.size > 100 and su1.shape == (1, core.n, st1.size)
    assert np.array_equal(U1, U2) and np.array_equal(st1, st2) and np.array_equal(su1, su2)
    assert np.allclose(U1, U3, rtol=1e-12, atol=0) and np.array_equal(st1, st3)
    assert np.allclose(su1, su3, rtol=1e-12, atol=0)
    assert np.all(np.diff(st1) > 0) and st1[0] == 0.0


def test_many_short_runs():
    """200 integrations in a row (each makes and frees its SUNContext, vectors, matrix, linear
    solver and CVODE memory): no error, the same answer every time."""
    from airspring.model.core import Model
    from airspring.solvers.simulate import march

    s = suspension("nieto2008", "isothermal")
    core = Model([s], "mass")
    u0 = core.equilibrium()
    t = np.array([0.0, 0.01, 0.02])
    first = None
    for _ in range(200):
        _, U, nfev, _, _ = march(core, [Step(0.001)], (0.0, 0.02), u0, options=COMPILED, t_eval=t)
        first = U if first is None else first
        assert nfev > 0 and np.array_equal(U, first)


@pytest.mark.acceptance  # compiles the plug-in's assembly and its callbacks on a cold cache (minutes)
def test_plug_in_law_with_a_compiled_form_gets_c_level_callbacks(paths, monkeypatch):
    """A plug-in flow law with a compiled form: its own assembly and a generated callbacks module
    (in the cache directory), the C path, the numbers of the scikit-sundae path."""
    import airspring as air
    from airspring.model.compiled import CompiledModel
    from airspring.model.core import Model
    from test_compiled import FastLeak  # noqa: E402

    air.register_flow_law("test-cvode-fast-leak", FastLeak)
    try:
        s = load_config("nieto2008").replace(
            pipes=(air.Pipe("leak", law="test-cvode-fast-leak", parameters={"conductance": 3e-7}),))
        cb = cmarch.callbacks(CompiledModel(Model([s], "mass")).module)
        assert cb.__name__.startswith("airspring_cvode_") and cb.rhs.address
        t = np.linspace(0, 0.5, 51)
        a, b = _both(lambda: simulate(s, Step(1e-3), 0.5, t_eval=t, options=COMPILED, warn=False), monkeypatch)
        assert np.max(np.abs(a.x - b.x)) <= 1e-12 * np.max(np.abs(b.x))
        assert paths == {"c": 1, "py": 1}
    finally:
        air.FLOW_LAWS.unregister("test-cvode-fast-leak")


@pytest.mark.parametrize("c_level", [True, False])
def test_every_output_time_is_kept_at_a_breakpoint_within_roundoff(c_level, monkeypatch):
    """A ramp ending at 0.05 + 0.01 = 0.060000000000000005 s, an output time at 0.06 s: CVODE
    returns the stop time for it (within roundoff), and the output is still kept; a segment with
    no output time inside (0.05 to 0.06 with outputs every 0.1 s) gives its ends only."""
    monkeypatch.setattr(cmarch, "C_LEVEL", c_level)
    s = suspension("nieto2008", "isothermal")
    ex = Step(0.01, time=0.05, rise_time=0.01)
    for t in (np.linspace(0.0, 0.2, 201), np.linspace(0.0, 0.2, 3)):
        res = simulate(s, ex, 0.2, t_eval=t, options=COMPILED, warn=False)
        assert res.t.size == t.size and np.allclose(res.t, t, rtol=0, atol=1e-15)


def test_callbacks_follow_the_assembly_source(monkeypatch):
    """numba's cache does not see a change in the functions a cached cfunc calls: the callbacks'
    module is named by the assembly's source (an edited assembly gives new callbacks, not stale
    machine code: the level run's valve was missing from stale callbacks once)."""
    import inspect

    from airspring.model import assembly

    name, text = cmarch._callbacks_source(assembly)
    assert name.startswith("airspring_cvode_") and "from airspring.model.assembly import evaluate_at" in text
    real = inspect.getsource
    monkeypatch.setattr(inspect, "getsource", lambda m: real(m) + ("# edited\n" if m is assembly else ""))
    assert cmarch._callbacks_source(assembly)[0] != name


def test_level_run_on_the_c_path(monkeypatch):
    """The levelling valve in the kernel: the C path gives the Python-callback path's run."""
    from airspring.analysis.load_step import level

    car = load_config(QUARTER).with_pipe("cr1e-6")
    run = lambda: level(car, 30.0, 2.0, n_points=201,  # noqa: E731
                        options=SolverOptions(rtol=1e-7, engine="compiled"), warn=False).runs[0]
    a, b = _both(run, monkeypatch)
    assert np.max(np.abs(a.z - b.z)) <= 1e-12 * np.ptp(b.z)


def _near_breakpoint_cases():
    """Output times (or the run's end) within rounding after a breakpoint the march restarts at."""
    from airspring.signals.excitation import SteppedSine

    t = np.linspace(0.0, 0.2, 41)
    stepped = SteppedSine(1.5e-3, (1.0, 2.0, 3.0), 1 / 3)  # np.linspace's 2/3 s: 1 ulp after the 2nd dwell's end
    return [(Step(0.01, time=0.05), 0.2, np.sort(np.r_[t, np.nextafter(0.05, 1.0)])),
            (Step(0.01, time=0.05, rise_time=0.02), 0.2, np.sort(np.r_[t, np.nextafter(0.07, 1.0)])),
            (Step(0.01, time=np.nextafter(0.2, 0.0)), 0.2, t),  # the run's end 1 ulp after the step
            (stepped, 0.8, np.linspace(0.0, 0.8, 31))]


@pytest.mark.parametrize("c_level", [True, False])
def test_an_output_within_rounding_of_a_breakpoint_is_the_breakpoint(c_level, monkeypatch):
    """The march restarts CVODE at each breakpoint; an output time (or the run's end) within
    rounding after one failed on both paths: "The output and initial times are too close to each
    other. (CVODE CV_TOO_CLOSE, -27)". That output is now the breakpoint's state (as in
    :func:`~airspring.solvers.switching_c.switch_c`), and the run agrees with scipy."""
    from airspring.solvers.switching_c import too_close

    monkeypatch.setattr(cmarch, "C_LEVEL", c_level)
    s = suspension("nieto2008", "isothermal")
    for ex, duration, t in _near_breakpoint_cases():
        bps = [b for b in ex.breakpoints(0.0, duration) if 0.0 < b < duration] + [duration]
        assert any(too_close(b, x) for b in bps for x in t if x > b)  # the case is one
        a = simulate(s, ex, duration, t_eval=t, options=COMPILED, warn=False)
        ref = simulate(s, ex, duration, t_eval=t, options=SolverOptions(engine="scipy", rtol=1e-10, atol=1e-12),
                       warn=False)
        assert np.array_equal(a.t, t)
        scale = max(np.max(np.abs(ref.x)), 1e-6)
        assert np.max(np.abs(a.x - ref.x)) < 1e-5 * scale
