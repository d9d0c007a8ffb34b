"""The quarter car on the engines: harmonic balance against time marching, a lifted tyre against
event-located integration that switches between contact and flight, the input-rate contract."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from airspring.errors import ValidityWarning
from airspring.config import load_config
from airspring.model.core import Model
from airspring.model.rigs import QuarterCarRig
from airspring.model.vehicle import Damper, Wheel
from airspring.signals.excitation import Sine, Step
from airspring.solvers.harmonic import harmonic_balance
from airspring.solvers.simulate import NonlinearModel, SolverOptions, integrate, simulate

EXAMPLE = Path(__file__).parents[2] / "examples" / "quarter_car.toml"
FOUR = load_config(EXAMPLE)
QC = FOUR.with_pipe("cr1e-6")


def _h1(v):
    return np.fft.rfft(v, axis=-1)[..., 1] / v.shape[-1]


CASES = [
    pytest.param(QC, id="example"),  # tyre stiffness and damping, linear damper, stops
    pytest.param(QC.replace(damper=Damper(velocity=(-1.0, -0.1, 0.1, 1.0), force=(-1000.0, -150.0, 150.0, 1000.0)),
                            wheel=Wheel(mass=35.0, tyre_stiffness=250e3)), id="table-damper-stiff-tyre"),
    pytest.param(FOUR.replace(damper=None, stops=None).with_pipe("cr1e-8"), id="no-damper"),
]


@pytest.mark.parametrize("sus", CASES)
@pytest.mark.parametrize("f", [1.5, 8.0])
def test_harmonic_balance_matches_time_marching(sus, f):
    """First harmonics of body displacement, travel and dynamic tyre load to 1e-6: time marching
    from the harmonic-balance state at t = 0 stays on the orbit (so no transient has to decay)."""
    a, M = 4e-3, 63
    sol = harmonic_balance([sus], [f], [a], rig="quarter", samples=M)
    assert sol.converged[0]
    model = NonlinearModel(sus, "quarter")
    T, P = 1.0 / f, 3
    t_eval = (P - 1) * T + np.arange(M) * T / M
    t, U, *_ = integrate(model, Sine(a, f), (0.0, P * T), sol.states[0][:, 0],
                         options=SolverOptions(rtol=1e-11, atol=1e-12), t_eval=t_eval)
    out = model.outputs(t, U, Sine(a, f))
    for hb, tm in ((sol.x[0], out["x"]), (sol.signals["travel"][0], out["signals"]["travel"]),
                   (sol.signals["tyre_force"][0], out["signals"]["tyre_force"])):
        assert abs(_h1(hb) - _h1(tm)) <= 1e-6 * abs(_h1(hb))
    assert np.all(out["signals"]["contact"])


class _Contact(QuarterCarRig):
    """The tyre always on the road (its force may pull): the contact model of the reference."""

    def tyre(self, ur, e, edot):
        raw = self.Ft0 + self.kt * (e - ur[2]) + self.ct * (edot - ur[3])
        return raw, 1.0 + 0.0 * raw


class _Flight(QuarterCarRig):
    """The wheel in flight: no tyre force."""

    def tyre(self, ur, e, edot):
        return 0.0 * ur[2], 0.0 * ur[2]


def _switching_reference(sus, ex, duration, t_eval):
    """Event-located integration: the contact model until the tyre force reaches 0, the flight
    model until the tyre meets the road again (its compression returns to 0), and so on; restarts
    at the excitation's breakpoints. Returns the states (n, n_t) at t_eval and the lift-off times."""
    models = {True: Model([sus], _Contact), False: Model([sus], _Flight)}
    rig = models[True].rig
    bps = sorted({0.0, duration, *ex.breakpoints(0.0, duration)})
    u = models[True].equilibrium()[0]
    on, lifts, pieces = True, [], []
    for a, b in zip(bps[:-1], bps[1:]):
        lo, hi = a + 1e-12, b - 1e-12
        t = a
        while t < b - 1e-12:
            m = models[on]

            def f(tt, y, m=m):
                c = min(max(tt, lo), hi)
                return m.evaluate(y[None], np.array([float(ex(c))]), edot=np.array([ex.rate(c, lo, hi)])).rates[0]

            def force(tt, y):
                c = min(max(tt, lo), hi)
                return float(rig.Ft0[0] + rig.kt[0] * (float(ex(c)) - y[2]) + rig.ct[0] * (ex.rate(c, lo, hi) - y[3]))

            force.terminal = True
            force.direction = -1 if on else 1
            sol = solve_ivp(f, (t, b), u, method="Radau", rtol=1e-11, atol=1e-12 * m.scales()[0],
                            events=[force], dense_output=True, max_step=2e-3)
            pieces.append((t, sol.t[-1], sol.sol))
            u, t = sol.y[:, -1].copy(), sol.t[-1]
            if sol.status == 1:
                if on:
                    lifts.append(t)
                on = not on
    U = np.empty((u.size, t_eval.size))
    for t0, t1, s in pieces:
        sel = (t_eval >= t0) & (t_eval <= t1)
        U[:, sel] = s(t_eval[sel])
    return U, lifts


def test_lifted_tyre_against_contact_switching():
    """A 40 mm drop of the road in 10 ms: the wheel cannot follow, the tyre lifts; the engine
    (one model with the one-sided tyre law) against the event-located reference."""
    ex = Step(-0.04, time=0.05, rise_time=0.01)
    duration = 0.6
    t_eval = np.linspace(0.0, duration, 601)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = simulate(QC, ex, duration, rig="quarter", t_eval=t_eval,
                       options=SolverOptions(rtol=1e-10, atol=1e-11))
    U_ref, lifts = _switching_reference(QC, ex, duration, t_eval)
    assert lifts and 0.05 < lifts[0] < 0.06
    assert not np.all(res.signals["contact"])
    for i, name in enumerate(("x", "v", "x_w", "v_w")):
        ref = U_ref[i]
        assert np.max(np.abs(res.states[i] - ref)) <= 1e-5 * np.max(np.abs(ref)), name
    lift = [n for n in res.validity if n.kind == "lift"]
    assert len(lift) == 1 and "tyre leaves the road" in lift[0].message
    first = float(lift[0].at.split("t = ")[1].split(" s")[0])
    assert abs(first - lifts[0]) <= 1.5e-3  # the first output sample in flight
    assert any(issubclass(w.category, ValidityWarning) and "tyre leaves" in str(w.message) for w in caught)


def test_input_rate_contract():
    """``edot``: the rates' derivative against central differences; the damper makes the mass and
    stiffness rigs use it, the tyre's damping the quarter car; without either no part does."""
    for rig, sus in (("quarter", QC), ("mass", QC.replace(wheel=None)), ("stiffness", QC.without_mass())):
        m = Model([sus], rig)
        assert m.uses_input_rate
        u = m.equilibrium() * (1 + 1e-3 * np.arange(m.n))
        e, ed, h = np.array([1e-3]), np.array([0.1]), 1e-6
        ev = m.evaluate(u, e, edot=ed, jacobian=True)
        fd = (m.evaluate(u, e, edot=ed + h).rates - m.evaluate(u, e, edot=ed - h).rates) / (2 * h)
        assert np.allclose(ev.input_rate_jacobian, fd, rtol=1e-6, atol=1e-8 * np.max(np.abs(fd)))
    plain = QC.replace(damper=None, wheel=Wheel(mass=20.0, tyre_stiffness=150e3))
    assert not Model([plain], "quarter").uses_input_rate
    assert Model([plain], "quarter").evaluate(Model([plain], "quarter").equilibrium(), np.zeros(1),
                                              jacobian=True).input_rate_jacobian is None


def test_no_parts_results_unchanged():
    """A suspension without vehicle parts: edot changes nothing and the signals say so."""
    s = load_config("nieto2008").with_pipe("cr1e-6")
    m = Model([s], "mass")
    u = m.equilibrium() * 1.001
    a = m.evaluate(u, np.array([1e-3]), jacobian=True)
    b = m.evaluate(u, np.array([1e-3]), edot=np.array([5.0]), jacobian=True)
    assert np.array_equal(a.rates, b.rates) and np.array_equal(a.jacobian, b.jacobian)
    assert a.input_rate_jacobian is None and not m.uses_input_rate
    assert np.array_equal(a.signals["force"], a.signals["air_force"])
