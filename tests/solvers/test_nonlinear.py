"""The nonlinear model (airspring.nonlinear) and the excitations, tested against outside truth.

Every check compares with something the code does not compute itself: conservation of the air
mass recomputed from the output pressures, the static equilibrium, a finite-difference Jacobian,
the poles of eq. (30), the closed spring's f_n = sqrt(K_S/M)/(2 pi), the Reynolds number from its
definition, the analytic phase of a chirp and the solver's own convergence (docs/theory.md section 4, 5, 10).
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from airspring.analysis import static_equilibrium
from airspring.model.components import AirSpring, Load, Pipe, SpringTable
from airspring.config import load_config
from airspring.errors import InputError, SimulationError, ValidityWarning
from airspring.signals.excitation import Chirp, Sampled, Sine, Square, Step
from airspring.physics.gas import Gas
from airspring.model.linear import LinearModel
from airspring.solvers.simulate import NonlinearModel, SolverOptions, simulate
from airspring.model.suspension import Suspension

MASS_RIG = load_config("nieto2008")  # 120 kg, 1 bar, four pipes
STIFF_RIG = load_config("nieto2008-rig")  # 3 bar, no mass
PIPES = [p.name for p in MASS_RIG.pipes]
assert PIPES == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]  # the presets the brief names


def _zeros(duration: float) -> Sampled:
    """An excitation that is identically zero (a 'do nothing' input)."""
    return Sampled((0.0, duration), (0.0, 0.0), source="zeros")


def _closed(n: float = 1.0) -> Suspension:
    """The preset's spring alone (no reservoir, no pipe), with polytropic index n."""
    return Suspension(spring=MASS_RIG.spring, gas=Gas(polytropic_index=n), load=MASS_RIG.load)


def _tabulated(n: float = 1.0, rig: Suspension = MASS_RIG) -> Suspension:
    """The cr1e-6 suspension with a *curved* measured characterization instead of linear laws.

    A_s(z) = A0 + lambda dz + 0.8 dz^2 and V_s(z) = V0 + A0 dz + lambda dz^2 / 2 (dV/dz = A_s, the
    bellows identity), tabulated every 5 mm over the stroke; z0 = 130 mm is a knot, so A_s(z0) = A0
    and the mass rig's equilibrium p_g A_s(z0) = M g holds exactly as in the preset.
    """
    sp = rig.spring
    z = np.round(np.linspace(0.090, 0.175, 18), 12)
    dz = z - sp.height
    area = sp.area + sp.area_slope * dz + 0.8 * dz**2
    vol = sp.volume + sp.area * dz + 0.5 * sp.area_slope * dz**2
    table = SpringTable(tuple(z), tuple(area), tuple(vol), source="curved test table")
    spring = AirSpring(height=sp.height, table=table)
    v = rig.with_pipe("cr1e-6")
    return v.replace(spring=spring, gas=Gas(polytropic_index=n))


def _air_mass_from_outputs(sus: Suspension, res) -> np.ndarray:
    """(P_s V_s(z) + P_r V_r) / (R T) from the *output* pressures and heights (docs/theory.md section 10)."""
    vs = sus.spring.volume_at(res.z)
    m = res.ps * vs
    if not sus.is_closed:
        m = m + res.pr * sus.reservoir.volume
    return m / sus.gas.RT


# --- air mass conservation (docs/theory.md section 5, 10) ---------------------------------------------------
EXCITATIONS = {
    "step": Step(10e-3),
    "square": Square(5e-3, 1.0),  # four jumps of 5 mm in 2 s
    "ramp": Step(10e-3, time=0.1, rise_time=0.05),
}


@pytest.mark.parametrize("kind", sorted(EXCITATIONS))
@pytest.mark.parametrize("pipe", PIPES)
def test_air_mass_conserved(pipe, kind):
    sus = MASS_RIG.with_pipe(pipe)
    res = simulate(sus, EXCITATIONS[kind], 2.0, n_points=801)
    # the initial air mass follows from the static state alone: P0 (V_s(z0) + V_r) / (R T)
    m0 = sus.static_pressure * (sus.spring.volume + sus.reservoir.volume) / sus.gas.RT
    # 1e-9 relative is the requirement of docs/theory.md section 5; with q = m R T as states the model
    # conserves the sum to rounding (a few 1e-15), so 1e-9 leaves a wide margin yet fails at once
    # if a volume jump is integrated as a pressure state (which loses ~1e-3 at a 10 mm step).
    assert np.max(np.abs(res.air_mass / m0 - 1.0)) < 1e-9
    # recomputed from the reported pressures and heights: checks P = q / V as well
    assert np.max(np.abs(_air_mass_from_outputs(sus, res) / m0 - 1.0)) < 1e-9
    # the excitation really moved the spring (else the test could not fail)
    assert np.ptp(res.z) > 4e-3


@pytest.mark.parametrize("n", [1.0, 1.4])
def test_closed_spring_keeps_its_air(n):
    sus = _closed(n)
    res = simulate(sus, Step(10e-3), 1.0, n_points=401)
    assert np.ptp(res.z) > 5e-3
    # closed spring: P V^n is constant (isothermal n = 1: the air mass), to rounding (1e-12
    # relative is ~1e4 ulp: room for the power and the division, far below any physical effect)
    q = res.ps * sus.spring.volume_at(res.z) ** n
    assert np.max(np.abs(q / q[0] - 1.0)) < 1e-12
    # the air mass state is that of the static state, P0 V0 / (R T), whatever n
    m0 = sus.static_pressure * sus.spring.volume / sus.gas.RT
    assert np.max(np.abs(res.air_mass / m0 - 1.0)) < 1e-12


# --- static equilibrium --------------------------------------------------------------------------
def _equilibrium_cases():
    cases = [(MASS_RIG.with_pipe(p), "mass", p) for p in PIPES]
    cases += [(STIFF_RIG.with_pipe(p), "stiffness", f"rig-{p}") for p in PIPES]
    cases += [(_closed(), "mass", "closed"), (_closed(1.4), "stiffness", "closed-n1.4"),
              (_tabulated(), "mass", "table"), (_tabulated(1.3, STIFF_RIG), "stiffness", "rig-table-n1.3")]
    return [pytest.param(s, r, id=i) for s, r, i in cases]


@pytest.mark.parametrize("sus, rig", _equilibrium_cases())
def test_rhs_vanishes_at_equilibrium(sus, rig):
    model = NonlinearModel(sus, rig)
    u = model.equilibrium()
    du = model.rhs(0.0, u, 0.0)
    scales = model.scales()
    # each derivative over its state's scale is a rate [1/s]; at equilibrium only rounding is left:
    # the force balance (P_s - p_atm) A_s / M - g cancels two terms of ~10 m/s^2 (a few ulp), and
    # P_s = q_s / V_s equals P_r to an ulp, so the flow term is ~1e-16 of W ~ 10/s. 1e-11 per
    # second is far above rounding and far below any real imbalance (0.1 % of g is 0.6 / s here).
    assert np.all(np.abs(du / scales) < 1e-11), du
    if rig == "mass":
        assert du[0] == 0.0  # v = 0 exactly
        # the force balance against the physics, not the code: p_g A_s(z0) = M g
        assert math.isclose(sus.gauge_pressure * sus.spring.area, sus.mass * sus.load.gravity, rel_tol=1e-12)


@pytest.mark.acceptance
@pytest.mark.parametrize("pipe", PIPES)
def test_zero_input_stays_at_rest(pipe):
    res = simulate(MASS_RIG.with_pipe(pipe), _zeros(2.0), 2.0, n_points=201)
    # the brief's bound: a stationary point must not drift (1e-12 m = a billionth of a millimetre)
    assert np.max(np.abs(res.x)) <= 1e-12
    assert np.max(np.abs(res.ps / res.ps[0] - 1.0)) <= 1e-12


def test_zero_input_stiffness_rig_force_constant():
    sus = STIFF_RIG.with_pipe("cr1e-5")
    res = simulate(sus, _zeros(1.0), 1.0, rig="stiffness", n_points=101)
    # static force p_g A_s(z0) = 3 bar * 117.72 cm^2; rounding-level agreement (1e-12 relative)
    assert np.allclose(res.force, sus.gauge_pressure * sus.spring.area, rtol=1e-12, atol=0)


def test_equilibrium_stationary_for_every_accepted_suspension():
    # (was a bug: equilibrium() used the configured p_g, not the pressure that carries M g)
    # p_g A_s(z0) and M g disagree by 0.4 %: Suspension accepts it (EQUILIBRIUM_TOLERANCE = 0.5 %)
    sus = MASS_RIG.with_pipe("cr1e-5").replace(load=Load(mass=120.0 * 1.004, pressure=1e5))
    model = NonlinearModel(sus)
    du = model.rhs(0.0, model.equilibrium(), 0.0)
    # same bound as test_rhs_vanishes_at_equilibrium (the bug gave du[1] = -0.004 g = -0.039 m/s^2)
    assert np.all(np.abs(du / model.scales()) < 1e-11), du


def test_mismatched_load_is_at_rest_and_settles_in_place():
    # with p_g A_s(z0) 0.4 % away from M g (accepted), the operating point is the one that carries
    # the mass, M g / A_s(z0): the model is at rest there, and static_equilibrium agrees with it
    sus = MASS_RIG.with_pipe("cr1e-5").replace(load=Load(mass=120.0 * 1.004, pressure=1e5))
    assert sus.gauge_pressure * sus.spring.area == pytest.approx(sus.mass * sus.load.gravity, rel=1e-12)
    assert abs(static_equilibrium(sus, 0.0)) <= 1e-12  # brentq's xtol is 1e-15 m
    res = simulate(sus, _zeros(2.0), 2.0, n_points=201)
    assert np.max(np.abs(res.x)) <= 1e-12  # as for the presets: no drift from rest


# --- the Jacobian --------------------------------------------------------------------------------
def _fd_jacobian(model: NonlinearModel, t: float, u: np.ndarray, e: float) -> np.ndarray:
    """Central differences with steps of 1e-6 of each state's scale."""
    h = 1e-6 * model.scales()
    J = np.empty((u.size, u.size))
    for k in range(u.size):
        up, um = u.copy(), u.copy()
        up[k] += h[k]
        um[k] -= h[k]
        J[:, k] = (model.rhs(t, up, e) - model.rhs(t, um, e)) / (2 * h[k])
    return J


def _perturbed(model: NonlinearModel) -> tuple[np.ndarray, float]:
    """A state away from equilibrium: mass moving, spring 1 % above and reservoir 0.5 % below
    static (so air flows), base at 1 mm."""
    u = model.equilibrium().copy()
    iq = len(model.core.rig.state_names)
    if model.rig in ("mass", "quarter"):
        u[0], u[1] = 3e-3, 0.05
    if model.rig == "quarter":
        u[2], u[3] = -1e-3, -0.2
    u[iq] *= 1.01
    if not model.closed:
        u[iq + 1] *= 0.995
    return u, 1e-3


QUARTER = load_config(Path(__file__).parents[2] / "examples" / "quarter_car.toml").with_pipe("cr1e-6")


def _vehicle(damper=None, stops=True, wheel=True, height=None):
    """The example quarter car with a damper (None: the example's; "table": a table,
    symmetric so that F_d(0) = 0 with no knot at 0, where central differences see the jump of F_d''),
    with or without stops and wheel, the stops at ``height`` (the perturbed state of
    :func:`_perturbed` presses a stop: 0.5 mm into it, inside the smoothing, or 1.5 mm)."""
    from airspring.model.vehicle import Damper

    s = QUARTER
    if damper == "table":
        s = s.replace(damper=Damper(velocity=(-1.0, -0.1, 0.1, 1.0), force=(-1000.0, -150.0, 150.0, 1000.0)))
    if not stops:
        s = s.replace(stops=None)
    if not wheel:
        s = s.replace(wheel=None)
    if height is not None:
        s = s.replace(spring=dataclasses.replace(s.spring, min_height=height[0], max_height=height[1]))
    return s


JAC_CASES = [
    pytest.param(lambda: _vehicle(wheel=False), "mass", id="mass-damper-stops"),
    pytest.param(lambda: _vehicle("table", wheel=False, height=(0.09, 0.1305)), "mass", id="mass-table-beyond-smoothing"),
    pytest.param(lambda: _vehicle("table", wheel=False, height=(0.09, 0.1305)), "stiffness",
                 id="stiffness-table-in-stop"),
    pytest.param(lambda: _vehicle(height=(0.09, 0.1335)), "quarter", id="quarter-rebound-stop"),
    pytest.param(lambda: _vehicle("table"), "quarter", id="quarter-table"),
    pytest.param(lambda: MASS_RIG.with_pipe("cr1e-6"), "mass", id="mass-n1"),
    pytest.param(lambda: MASS_RIG.with_pipe("cr1e-6").replace(gas=Gas(polytropic_index=1.3)), "mass", id="mass-n1.3"),
    pytest.param(lambda: _tabulated(1.0), "mass", id="mass-table-n1"),
    pytest.param(lambda: _tabulated(1.3), "mass", id="mass-table-n1.3"),
    pytest.param(lambda: _closed(1.3), "mass", id="closed-n1.3"),
    pytest.param(lambda: STIFF_RIG.with_pipe("cr1e-5").replace(gas=Gas(polytropic_index=1.3)), "stiffness",
                 id="stiffness-n1.3"),
    pytest.param(lambda: _tabulated(1.0, STIFF_RIG), "stiffness", id="stiffness-table-n1"),
]


@pytest.mark.parametrize("where", ["equilibrium", "perturbed"])
@pytest.mark.parametrize("make, rig", JAC_CASES)
def test_jacobian_matches_finite_differences(make, rig, where):
    model = NonlinearModel(make(), rig)
    if where == "equilibrium":
        u, e = model.equilibrium(), 0.0
    else:
        u, e = _perturbed(model)
    J = model.jac(0.3, u, e)
    Jfd = _fd_jacobian(model, 0.3, u, e)
    # compare in scaled form (rates in 1/s) so that entries of different units are comparable
    sc = model.scales()
    Js, Jfs = J * sc[None, :] / sc[:, None], Jfd * sc[None, :] / sc[:, None]
    # central differences with h = 1e-6 of scale: truncation ~ (h/L)^2 ~ 1e-16 (L ~ 70 mm, the
    # volume's length scale); rounding ~ eps |f| / h ~ 1e-10 of the largest rate. A missing term of
    # the Jacobian (e.g. the (n-1) V^(n-2) one away from equilibrium) is >= 1e-3 of its entry.
    tol = 1e-7 * np.abs(Jfs) + 1e-8 * np.max(np.abs(Jfs))
    assert np.all(np.abs(Js - Jfs) <= tol), np.abs(Js - Jfs) / (np.abs(Jfs) + 1e-300)


def _pole_cases():
    out = [pytest.param(MASS_RIG.with_pipe(p), id=f"{p}-n1") for p in PIPES]
    out += [pytest.param(MASS_RIG.with_pipe(p).replace(gas=Gas(polytropic_index=1.3)), id=f"{p}-n1.3")
            for p in ("cr1e-8", "cr1e-5")]
    out.append(pytest.param(_closed(1.0), id="closed"))
    return out


@pytest.mark.parametrize("sus", _pole_cases())
def test_jacobian_at_equilibrium_gives_poles_of_eq30(sus):
    model = NonlinearModel(sus, "mass")
    ev = np.linalg.eigvals(model.jac(0.0, model.equilibrium(), 0.0))
    poles = LinearModel.from_suspension(sus).poles()
    scale = np.max(np.abs(poles))
    # one eigenvalue is zero: the total air (q_s + q_r, or q_s of a closed spring) is conserved
    i0 = int(np.argmin(np.abs(ev)))
    # 1e-8 relative (the brief); eigenvalues of a 4x4 matrix and cubic roots are good to ~1e-14
    assert abs(ev[i0]) < 1e-8 * scale
    rest = np.delete(ev, i0)
    assert rest.size == poles.size
    for p in poles:
        assert np.min(np.abs(rest - p)) < 1e-8 * abs(p), (rest, poles)


# --- long-run limit and the closed spring's frequency --------------------------------------------
@pytest.mark.parametrize("pipe", ["cr1e-5", "cr1e-8"])
def test_step_settles_at_static_equilibrium(pipe):
    sus = MASS_RIG.with_pipe(pipe)
    res = simulate(sus, Step(10e-3), 20.0, n_points=401)
    # slowest modes decay at >= 1.44 /s (Re of the poles): after 20 s the transient is 1e-2 m *
    # exp(-28.8) ~ 3e-15 m, so 1e-7 m (the brief) bounds the solver's error (rtol 1e-8) only
    assert abs(res.x[-1] - static_equilibrium(sus, 10e-3)) < 1e-7


def test_static_equilibrium_without_step_is_zero():
    for p in PIPES:
        # brentq with xtol = 1e-15 m: zero to that accuracy
        assert abs(static_equilibrium(MASS_RIG.with_pipe(p), 0.0)) <= 1e-12
    assert abs(static_equilibrium(_closed(1.4), 0.0)) <= 1e-12


@pytest.mark.parametrize("n", [1.0, 1.4])
def test_closed_spring_free_oscillation_frequency(n):
    sus = _closed(n)
    lm = LinearModel.from_suspension(sus)
    f_n = math.sqrt(lm.K_S / sus.mass) / (2 * math.pi)  # docs/theory.md section 10
    # and K_S from docs/theory.md section 1, independently: -p_g lambda + n P A_s kappa / V_s
    sp = sus.spring
    K_S = -sus.gauge_pressure * sp.area_slope + n * sus.static_pressure * sp.area * sp.volume_slope / sp.volume
    assert math.isclose(lm.K_S, K_S, rel_tol=1e-12)
    model = NonlinearModel(sus)
    u0 = model.equilibrium()
    u0[0] = 0.1e-3  # released 0.1 mm above equilibrium: a small sine
    res = simulate(sus, _zeros(5.0), 5.0, initial_state=u0, n_points=50001)
    x = res.x
    i = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]  # upward zero crossings
    tc = res.t[i] - x[i] * (res.t[i + 1] - res.t[i]) / (x[i + 1] - x[i])
    assert len(tc) >= 14
    f_meas = (len(tc) - 1) / (tc[-1] - tc[0])
    # nonlinear frequency shift ~ (a / (V_s/kappa))^2 = (0.1 mm / 74 mm)^2 ~ 2e-6; crossings
    # interpolated on 0.1 ms samples; measured 4e-7 and 6e-7. 1e-5 relative.
    assert f_meas == pytest.approx(f_n, rel=1e-5)
    # undamped: the amplitude stays (energy is conserved up to the solver's rtol)
    assert np.max(x[-5000:]) == pytest.approx(0.1e-3, rel=1e-3)


def test_polytropic_chamber_law_is_a_state_function():
    # airspring.gas.chamber_pressure: each chamber keeps P / rho^n = P0 / rho0^n, rho = m / V, with
    # the air masses as states, so the air is conserved for any n and P_s, P_r follow from
    # (m, V) alone. Check along a run at n = 1.3: P (V/m)^n constant in both chambers, and the
    # total mass constant. Solver noise ~1e-10 relative; bound 1e-9, while the old law
    # dP/dt = n (R T mdot_in - P dV/dt)/V drifts by (n - 1) x loop work, ~1e-4 here.
    sus = STIFF_RIG.with_pipe("cr1e-6").replace(gas=Gas(polytropic_index=1.3)).without_mass()
    f, periods = 3.0, 5
    res = simulate(sus, Sine(1e-3, f), periods / f, rig="stiffness", n_points=2001)
    n = 1.3
    Vs = sus.spring.volume_at(res.z)
    ms, mr = res.states
    inv_s = res.ps * (Vs / ms) ** n
    inv_r = res.pr * (sus.reservoir.volume / mr) ** n
    assert np.max(np.abs(inv_s / inv_s[0] - 1)) < 1e-9
    assert np.max(np.abs(inv_r / inv_s[0] - 1)) < 1e-9
    assert np.max(np.abs(res.air_mass / res.air_mass[0] - 1)) < 1e-12
    # and the pipe moved air (the invariants are not trivially constant)
    assert np.ptp(mr) / mr[0] > 1e-5


# --- validity of the model's assumptions ---------------------------------------------------------
def test_turbulent_pipe_flow_warns_naming_reynolds():
    # a wide, short pipe (8 mm x 0.5 m: C_r = 1.1e-5 m^3/(Pa s)) and a 10 mm step drive a huge flow
    sus = MASS_RIG.replace(pipes=(Pipe(name="wide", diameter=8e-3, length=0.5, law="nieto2008"),))  # eq. 13
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res = simulate(sus, Step(10e-3), 0.5, n_points=501)
    msgs = [str(w.message) for w in rec if issubclass(w.category, ValidityWarning)]
    assert any(re.search(r"Reynolds number up to \d+ \(> 2300\) in run 'wide'", m) for m in msgs), msgs
    # this flow is also far from incompressible (Mach > 0.3), which is reported the same way
    assert any(re.search(r"Mach number up to [\d.]+ \(> 0.3\)", m) for m in msgs), msgs
    # Re from its definition, 4 |mdot| / (pi D mu) (docs/theory.md section 4)
    re_def = 4 * np.abs(res.mass_flow) / (math.pi * 8e-3 * sus.gas.mu)
    assert np.allclose(res.reynolds, re_def, rtol=1e-12, atol=0)
    assert re_def.max() > 2300
    assert any("Reynolds" in n for n in res.notes)


def test_laminar_pipe_flow_does_not_warn():
    # a thin long pipe (1 mm x 2 m) and a 2.5 mm step: Re ~ 1e3, Mach ~ 0.02
    sus = MASS_RIG.replace(pipes=(Pipe(name="thin", diameter=1e-3, length=2.0),))
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        res = simulate(sus, Step(2.5e-3), 0.5, n_points=501)
    assert 100 < res.reynolds.max() < 2300
    assert res.notes == []


def test_turbulent_flow_between_output_samples_warns():
    # docs/theory.md section 4: checked "along every simulation", not only at the output samples
    # Step at 0.55 s through a 4 mm x 1 m pipe: the flow peaks right after the step (Re ~ 2e4 for
    # 0.3 mm) and decays in ~6 ms, between the 0.1 s output samples (Re ~ 1e3 at the samples).
    sus = MASS_RIG.replace(pipes=(Pipe(name="mid", diameter=4e-3, length=1.0, law="nieto2008"),))
    with pytest.warns(ValidityWarning, match=r"Reynolds number up to \d+ \(> 2300\)"):
        res = simulate(sus, Step(0.3e-3, time=0.55), 1.0, n_points=11)
    assert res.reynolds.max() < 2300  # the samples alone would not show it


def test_leaving_the_stroke_warns():
    # 45 mm base step: z drops from 130 mm to 85 mm, below min_height = 90 mm, but stays physical
    sus = MASS_RIG.with_pipe("cr1e-8")
    with pytest.warns(ValidityWarning, match=r"spring height leaves the stroke") as rec:
        res = simulate(sus, Step(45e-3), 1.0, n_points=1001)
    msg = " ".join(str(w.message) for w in rec)
    assert "[90.0 mm, 175.0 mm]" in msg and "85.00 mm" in msg
    assert res.z.min() == pytest.approx(0.085, abs=1e-9)


def test_leaving_the_physical_range_during_a_run_raises():
    # 60 mm step: z = 70 mm at first (physical), the rebound drives it past A_s = 0 at 217.9 mm
    sus = MASS_RIG.with_pipe("cr1e-8")
    lo, hi = sus.spring.physical_range
    assert 0.070 > lo and hi < 0.22
    with pytest.raises(SimulationError, match=r"spring height z = [\d.]+ mm at t = .* left the physical range"):
        simulate(sus, Step(60e-3), 1.0)


def test_fast_ramp_into_zero_volume_raises_naming_height():
    # a 90 mm base ramp over 10 ms: the spring is crushed through V_s = 0 at z = 55.67 mm
    sus = MASS_RIG.with_pipe("cr1e-8")
    lo, _ = sus.spring.physical_range
    assert lo == pytest.approx(0.130 - sus.spring.volume / sus.spring.volume_slope, rel=1e-12)
    with pytest.raises(SimulationError, match=r"spring height z = 55\.67 mm at t = [\d.e-]+ s left the "
                       r"physical range .*volume or area would be <= 0"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            simulate(sus, Step(90e-3, rise_time=0.01), 1.0)


def test_step_into_negative_volume_raises_naming_height():
    # a jump of the input that lands outside the physical range at once (no crossing to detect)
    sus = MASS_RIG.with_pipe("cr1e-8")
    lo, _ = sus.spring.physical_range  # V_s = 0 at 55.7 mm
    assert 0.130 - 80e-3 < lo
    with pytest.raises(SimulationError, match=r"spring height z = 50\.00 mm at t = 0 s left the physical range"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ValidityWarning)
            simulate(sus, Step(80e-3), 1.0)


# --- excitations ---------------------------------------------------------------------------------
def test_step_values_and_breakpoints():
    ramp = Step(1e-3, time=0.2, rise_time=0.1)
    assert ramp.breakpoints(0.0, 1.0) == pytest.approx([0.2, 0.3], abs=1e-15)
    assert ramp.breakpoints(0.25, 1.0) == pytest.approx([0.3], abs=1e-15)  # only those inside
    assert ramp.breakpoints(0.0, 0.2) == []  # open interval
    assert np.allclose(ramp([0.0, 0.2, 0.25, 0.3, 0.5]), [0, 0, 0.5e-3, 1e-3, 1e-3], rtol=0, atol=1e-18)
    ideal = Step(-2e-3, time=0.2)
    assert ideal.breakpoints(0.0, 1.0) == [0.2]  # the two coinciding breakpoints count once
    assert list(ideal([0.1999, 0.2, 0.3])) == [0.0, -2e-3, -2e-3]
    assert Step(1e-3).breakpoints(0.0, 1.0) == []  # a jump at t0 is the initial condition
    with pytest.raises(InputError, match="size"):
        Step(0.0)
    with pytest.raises(InputError, match="rise_time"):
        Step(1e-3, rise_time=-1.0)


def test_square_values_and_breakpoints():
    sq = Square(3e-3, 2.0)  # high on [0, 0.25), low on [0.25, 0.5), ...
    t = np.array([0.0, 0.1, 0.2499, 0.25, 0.3, 0.4999, 0.5, 0.74, 0.76])
    assert list(sq(t)) == [3e-3, 3e-3, 3e-3, 0, 0, 0, 3e-3, 3e-3, 0]
    assert sq.breakpoints(0.0, 1.3) == pytest.approx([0.25, 0.5, 0.75, 1.0, 1.25], abs=1e-15)
    assert sq.breakpoints(0.25, 1.0) == pytest.approx([0.5, 0.75], abs=1e-15)
    assert sq.period == 0.5
    with pytest.raises(InputError, match="amplitude"):
        Square(0.0, 1.0)


@pytest.mark.parametrize("method", ["logarithmic", "linear"])
@pytest.mark.parametrize("f0, f1", [(0.5, 5.0), (6.0, 1.0)])
def test_chirp_frequency_and_continuity(method, f0, f1):
    T, a = 4.0, 2e-3
    c = Chirp(a, f0, f1, T, method=method)
    # instantaneous frequency, from the definitions of the two sweeps
    tt = np.linspace(0, T, 9)
    expect = f0 * (f1 / f0) ** (tt / T) if method == "logarithmic" else f0 + (f1 - f0) * tt / T
    assert np.allclose(c.frequency_at(tt), expect, rtol=1e-14)
    assert c.frequency_at(T + 3.0) == pytest.approx(f1, rel=1e-14)  # held after the sweep
    # the signal is a sin(2 pi integral of f): the phase integrated numerically from frequency_at
    t = np.linspace(0, T + 2.0, 600001)
    phase = 2 * np.pi * cumulative_trapezoid(c.frequency_at(t), t, initial=0.0)
    # trapezoid error ~ dt^2 f' T / 12 ~ 1e-11 rad over 6 s; 1e-9 of a is ~100x that
    assert np.max(np.abs(c(t) - a * np.sin(phase))) < 1e-9 * a
    # continuous in value and slope through the end of the sweep (no phase jump at t = T)
    e = 1e-7
    assert abs(c(T + e) - c(T - e)) < 2 * e * 2 * np.pi * max(f0, f1) * a * 1.01
    slope_before = (c(T - e) - c(T - 3 * e)) / (2 * e)
    slope_after = (c(T + 3 * e) - c(T + e)) / (2 * e)
    # slopes ~ 2 pi f1 a; over 4e-7 s they change by ~ (2 pi f1)^2 a 4e-7 ~ 1e-6 of themselves
    assert slope_after == pytest.approx(slope_before, rel=1e-4, abs=1e-9 * a)


def test_sampled_from_csv_with_units(tmp_path):
    p = tmp_path / "base.csv"
    p.write_text("# base displacement\ntime [ms],y [mm]\n0,0\n100,2\n200,1\n")
    s = Sampled.from_csv(p)
    assert s.time == pytest.approx((0.0, 0.1, 0.2), abs=1e-15)  # ms -> s
    assert s.displacement == pytest.approx((0.0, 2e-3, 1e-3), abs=1e-15)  # mm -> m
    assert float(s(0.15)) == pytest.approx(1.5e-3, abs=1e-15)  # linear interpolation
    assert float(s(5.0)) == pytest.approx(1e-3, abs=1e-15)  # held at the end
    p2 = tmp_path / "si.csv"
    p2.write_text("time [s],y [mm]\n0,0\n0.5,-3\n")
    assert Sampled.from_csv(p2).displacement == pytest.approx((0.0, -3e-3), abs=1e-15)


def test_sampled_from_csv_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],y [mm]\n0,0\n1,2\n0.5,1\n")
    with pytest.raises(InputError, match=r"time must increase strictly.*t = 0\.5 s after 1 s") as ei:
        Sampled.from_csv(bad)
    assert "bad.csv" in str(ei.value)
    dup = tmp_path / "dup.csv"
    dup.write_text("time [s],y [mm]\n0,0\n0,2\n")
    with pytest.raises(InputError, match="increase strictly"):
        Sampled.from_csv(dup)
    units = tmp_path / "units.csv"
    units.write_text("time [s],y [kg]\n0,0\n1,2\n")
    with pytest.raises(InputError, match=r"y \[kg\].*length"):
        Sampled.from_csv(units)
    with pytest.raises(InputError, match="cannot read"):
        Sampled.from_csv(tmp_path / "missing.csv")


def test_sampled_from_csv_error_names_the_sample(tmp_path):
    # the offending value t = 0.5 s is the third sample (line 4 of the file): the message must point
    # at it, not at its predecessor (it used to say "row 3", the line of t = 1 s)
    bad = tmp_path / "bad.csv"
    bad.write_text("time [s],y [mm]\n0,0\n1,2\n0.5,1\n")
    with pytest.raises(InputError, match=r"sample 3 \(counting from 1\) has t = 0\.5 s"):
        Sampled.from_csv(bad)


def test_simulate_accepts_numpy_integer_duration():
    res = simulate(MASS_RIG.with_pipe("cr1e-6"), Step(1e-3), np.int64(1), n_points=11)
    assert res.t[-1] == 1.0


def test_simulate_rejects_bad_duration():
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(InputError, match=r"duration = \S+ s: must be .*> 0"):
            simulate(MASS_RIG.with_pipe("cr1e-6"), Step(1e-3), bad)


# --- the solver converges -----------------------------------------------------------------------
def test_step_response_converges_with_tolerance():
    sus = MASS_RIG.with_pipe("cr1e-8")
    t = np.linspace(0.0, 3.0, 601)
    x = {}
    for rtol in (1e-6, 1e-8, 1e-10):
        # atol (relative to the state scales) kept at rtol/100, the defaults' ratio
        res = simulate(sus, Step(10e-3), 3.0, t_eval=t, options=SolverOptions(rtol=rtol, atol=rtol * 1e-2))
        x[rtol] = res.x
    d6 = np.max(np.abs(x[1e-6] - x[1e-10]))
    d8 = np.max(np.abs(x[1e-8] - x[1e-10]))
    # Radau's error is about proportional to the tolerance: two decades of rtol should buy about
    # two decades of accuracy (measured 2.5e-9 -> 2.8e-11 m); ask for at least one.
    assert d8 < d6 / 10
    # and the default (1e-8) is accurate to 1e-8 m on a 10 mm step (1e-6 relative)
    assert d8 < 1e-8
    assert d6 > 0  # the tolerances did make a difference
