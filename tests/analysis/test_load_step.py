"""The levelling valve (model/levelling_valve.py) and the level run (analysis/load_step.py): it re-levels
after load steps up and down, keeps the exact air balance, its valves flow as ISO 6358 says, its
Jacobian is exact, and a suspension without it (or a model that leaves it out) is unchanged."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import airspring as air
from airspring.analysis.load_step import level, normal_litres
from airspring.cli import main
from airspring.errors import InputError
from airspring.model.core import Model
from airspring.model.levelling_valve import DEAD_TIME_STAGES, chain_step_fractions, opening
from airspring.physics.orifice import iso6358_mass_flow

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "quarter_car.toml"


@pytest.fixture(scope="module")
def car():
    return air.load_config(EXAMPLE).with_pipe("cr1e-6")


def _levelling(s, **changes):
    return s.replace(levelling=dataclasses.replace(s.levelling, **changes))


@pytest.fixture(scope="module")
def runs(car):
    """+30 kg and -20 kg on the example (lag), +30 kg with a dead time into the reservoir."""
    return {"up": level(car, 30.0, 12.0).runs[0], "down": level(car, -20.0, 12.0).runs[0],
            "dead": level(_levelling(car, delay_kind="dead_time", into="reservoir"), 30.0, 12.0).runs[0]}


@pytest.mark.parametrize("case", ["up", "down", "dead"])
def test_relevels_within_the_dead_band_with_the_exact_air_balance(runs, case):
    r = runs[case]
    assert r.relevelled and abs(r.height_error[-1]) <= r.dead_band
    assert 0.0 < r.relevel_time < 12.0
    assert np.all(np.abs(r.height_error[r.t > r.relevel_time + 1e-9]) <= r.dead_band * (1 + 1e-9))
    assert np.max(np.abs(r.height_error)) > r.dead_band  # it did leave the band first
    d = r.to_dict()
    assert abs(d["air_balance_error"]) <= 1e-9
    if case == "down":
        assert d["air_in_kg"] == 0.0 and d["air_out_kg"] > 0.0 and np.max(r.fill_opening) == 0.0
    else:
        assert d["air_out_kg"] == 0.0 and d["air_in_kg"] > 0.0 and np.max(r.exhaust_opening) == 0.0
        assert d["air_used_nl"] == pytest.approx(d["air_in_kg"] / 1.185e-3, rel=1e-12)
    # the balance holds all along, not only at the end
    change = r.air_mass - r.air_mass[0]
    assert np.max(np.abs(r.air_in - r.air_out - change)) <= 1e-9 * max(r.air_in[-1], r.air_out[-1])


@pytest.mark.parametrize("case", ["up", "down"])
def test_the_static_solution_after_levelling(runs, car, case):
    """At rest inside the dead band: p_g A_s(z) = M g; for the linear area law that is the
    pressure p_g = M g / A_s(z0) up to the area's change over the final height error."""
    r = runs[case]
    M, g = r.mass, car.load.gravity
    sp = car.spring
    p_final = r.to_dict()["final_pressure_pa"]
    z = r.z[-1]
    area = sp.area + sp.area_slope * (z - sp.height)
    assert p_final * area == pytest.approx(M * g, rel=1e-6)
    p_static = M * g / sp.area
    assert r.static_pressure == pytest.approx(p_static, rel=1e-12)
    assert abs(p_final / p_static - 1.0) <= abs(sp.area_slope) * r.dead_band / sp.area * 1.001


def test_overshoot_is_the_excursion_past_z0_on_the_other_side():
    t = np.linspace(0.0, 4.0, 5)
    run = air.analysis.load_step.LevelRun(
        pipe="p", load=1.0, mass=2.0, ride_height=0.1, dead_band=0.003, atmospheric_pressure=1e5, t=t,
        z=0.1 + np.array([0.0, -0.01, 0.002, -0.001, 0.0005]), ps=np.ones(5), pr=np.ones(5),
        sensed_height=np.zeros(5), fill_opening=np.zeros(5), exhaust_opening=np.zeros(5),
        fill_flow=np.zeros(5), exhaust_flow=np.zeros(5), air_in=np.zeros(5), air_out=np.zeros(5),
        air_mass=np.ones(5), static_pressure=1.0)
    assert run.overshoot == pytest.approx(0.002)
    # the last exit from the band: between t = 1 (10 mm out) and t = 2 (1 mm in)
    assert run.relevel_time == pytest.approx(1.0 + 7.0 / 8.0)


def _state(model, sensed):
    """A state away from equilibrium with the sensor's states at ``sensed`` [m]."""
    u = model.equilibrium()
    u[:, 0], u[:, 1] = -3.2e-3, 0.02
    u[:, 2] *= 1.01
    u[:, 3] *= 0.99
    lv = model.levelling
    u[:, lv.start:lv.start + lv.stages] = sensed
    u[:, lv.air_in], u[:, lv.air_in + 1] = 1e-4, 2e-5
    return u


@pytest.mark.parametrize("B", [1, 2])
@pytest.mark.parametrize("sensed", [-3.15e-3, -4e-3, 3.1e-3, 1e-3])
@pytest.mark.parametrize("kind, into", [("lag", "spring"), ("dead_time", "reservoir")])
def test_the_jacobian_is_exact(car, kind, into, sensed, B):
    s = _levelling(car, delay_kind=kind, into=into)
    m = Model([s] * B, "mass", levelling=True)
    u, e = _state(m, sensed), np.full(B, 1e-4)
    u[:, m.levelling.start] = sensed * 1.02  # the chain's first stage a little ahead
    ev = m.evaluate(u, e, jacobian=True)
    sc = m.scales()[0]
    cols = np.append(sc, 1e-3)
    J = np.column_stack([ev.jacobian[0], ev.input_jacobian[0]])
    Jfd = np.empty_like(J)
    for k in range(m.n + 1):
        h = 1e-6 * cols[k]
        up, um, ep, em = u.copy(), u.copy(), e.copy(), e.copy()
        if k < m.n:
            up[:, k] += h
            um[:, k] -= h
        else:
            ep, em = e + h, e - h
        Jfd[:, k] = (m.rhs(up, ep)[0] - m.rhs(um, em)[0]) / (2 * h)
    Js, Jfs = J * cols[None, :] / sc[:, None], Jfd * cols[None, :] / sc[:, None]
    assert np.all(np.abs(Js - Jfs) <= 1e-7 * np.abs(Jfs) + 1e-8 * np.max(np.abs(Jfs)))
    for c in m.invariants():  # the air balance is an invariant: c . f = 0 and c . J = 0
        assert abs(c @ ev.rates[0]) <= 1e-15 * np.max(np.abs(ev.rates[0]))
        assert np.all(np.abs(c @ ev.jacobian[0]) <= 1e-12 * np.max(np.abs(ev.jacobian[0])))


@pytest.mark.parametrize("supply_bar, sensed", [(8.0, -4e-3), (1.6, -4e-3), (8.0, 4e-3)])
def test_the_valves_flow_as_iso6358_says(car, supply_bar, sensed):
    """Fully open (beyond the dead band and its opening width), the fill (choked at 8 bar,
    subsonic at 1.6 bar) and the exhaust (subsonic into 1 atm) against the standard's formula."""
    s = _levelling(car, supply_pressure=supply_bar * 1e5)
    m = Model([s], "mass", levelling=True)
    u = _state(m, sensed)
    sig = m.evaluate(u, np.zeros(1)).signals
    lv, T = s.levelling, s.gas.temperature
    ps, p_atm = float(sig["ps"][0]), s.gas.atmospheric_pressure
    if sensed < 0:
        assert sig["fill_opening"][0] == 1.0 and sig["exhaust_opening"][0] == 0.0
        want = iso6358_mass_flow(lv.fill_conductance, lv.critical_pressure_ratio, 0.5, supply_bar * 1e5 + p_atm, ps, T)
        assert sig["fill_flow"][0] == pytest.approx(want, rel=1e-12)
    else:
        assert sig["exhaust_opening"][0] == 1.0 and sig["fill_opening"][0] == 0.0
        want = iso6358_mass_flow(lv.exhaust_conductance, lv.critical_pressure_ratio, 0.5, ps, p_atm, T)
        assert sig["exhaust_flow"][0] == pytest.approx(want, rel=1e-12)
    rates = m.evaluate(u, np.zeros(1)).rates[0]
    assert rates[m.levelling.air_in] == pytest.approx(float(sig["fill_flow"][0]), rel=1e-15)


def test_the_opening_is_smooth_and_closed_inside_the_band():
    x = np.linspace(-0.5, 1.5, 2001)
    o, do = opening(x)
    assert np.all(o[x <= 0] == 0) and np.all(o[x >= 1] == 1)
    assert np.all(np.diff(o) >= 0)
    # C1: the slope is the derivative (central differences, h = 1e-3: O(h) only at the kinks of
    # the second derivative) and continuous, 0 at both ends
    assert np.max(np.abs(np.gradient(o, x) - do)) < 2e-3
    assert opening(0.0)[1] == 0.0 and opening(1.0)[1] == 0.0
    assert opening(0.5) == (0.5, 1.5)


def test_the_dead_time_chain_has_the_documented_error():
    assert DEAD_TIME_STAGES == 6
    assert np.round(chain_step_fractions(), 2).tolist() == [0.53, 0.95, 1.55]


def test_without_the_valve_nothing_changes(car):
    """A model that leaves the valve out (every engine but the level run) is the suspension
    without [levelling]."""
    bare = car.replace(levelling=None)
    a, b = Model([car], "mass"), Model([bare], "mass")
    assert a.state_names == b.state_names == ("x", "v", "m_s", "m_r")
    u = _state(Model([car], "mass", levelling=True), -4e-3)[:, :4]
    ea, eb = a.evaluate(u, np.zeros(1), jacobian=True), b.evaluate(u, np.zeros(1), jacobian=True)
    assert np.array_equal(ea.rates, eb.rates) and np.array_equal(ea.jacobian, eb.jacobian)
    assert [c.tolist() for c in a.invariants()] == [c.tolist() for c in b.invariants()]


def test_normal_litres():
    assert normal_litres(1.185e-3) == pytest.approx(1.0, rel=1e-15)


# --- bad input ----------------------------------------------------------------------------------
def test_bad_input(car):
    with pytest.raises(InputError, match=r"no \[levelling\] table"):
        level(air.load_config("nieto2008").with_pipe("cr1e-5"), 30.0)
    with pytest.raises(InputError, match=r"sprung mass would be 120 kg -200 kg = -80 kg; it must stay > 0"):
        level(car, -200.0)
    with pytest.raises(InputError, match=r"supply_pressure = 1 bar \(gauge\) is not above the static pressure "
                                         r"1.25 bar \(gauge\) that 150 kg needs"):
        level(_levelling(car, supply_pressure=1e5), 30.0)
    for d in (0.0, -1.0, 1e6):
        with pytest.raises(InputError, match="duration"):
            level(car, 30.0, d)
    with pytest.raises(InputError, match=r"no levelling valve"):
        Model([car.replace(levelling=None)], "mass", levelling=True)


# --- the command line ---------------------------------------------------------------------------
def _run(capsys, *args):
    try:
        code = main(list(args))
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_json_keys_csv_and_plot(capsys, tmp_path):
    csv, png = tmp_path / "lv.csv", tmp_path / "lv.png"
    code, out, err = _run(capsys, "level", str(EXAMPLE), "--pipe", "cr1e-6", "--load", "+30 kg", "--duration", "8s",
                          "--json", "--csv", str(csv), "--plot", str(png))
    assert code == 0, err
    full = json.loads(out)
    (d,) = full["pipes"].values()
    for k in ("relevel_time_s", "overshoot_m", "final_height_error_m", "air_in_kg", "air_out_kg",
              "air_balance_error", "final_pressure_pa"):
        assert isinstance(d[k], float), k
    assert list(full["pipes"]) == ["cr1e-6"] and abs(d["air_balance_error"]) <= 1e-9
    assert csv.read_text().splitlines()[0].startswith("pipe,time_s,z_m,height_error_m")
    assert png.stat().st_size > 1000


def test_cli_warns_when_not_relevelled(capsys):
    code, out, err = _run(capsys, "level", str(EXAMPLE), "--pipe", "cr1e-6", "--load=-20kg", "--duration", "0.5s")
    assert code == 0
    assert "not re-levelled by the end of the run (t = 0.5 s)" in err and "give a longer duration" in err
    assert "relevel time [s]" in out


@pytest.mark.parametrize("args, message", [
    (["--load", "0 kg"], "a load change must be non-zero"),
    (["--load", "30 mm"], "--load"),
    (["--load", "-500 kg"], "it must stay > 0"),
    (["--load", "+30 kg", "--duration", "0s"], "--duration"),
])
def test_cli_errors(capsys, args, message):
    code, out, err = _run(capsys, "level", str(EXAMPLE), "--pipe", "cr1e-6", *args)
    assert code == 2 and message in err and out == ""


def test_cli_without_levelling(capsys):
    code, out, err = _run(capsys, "level", "nieto2008", "--load", "+30 kg")
    assert code == 2 and "no [levelling] table" in err


def test_a_load_beyond_the_stroke_says_so(car):
    with pytest.raises(air.errors.SimulationError, match=r"the load step of \+300 kg \(sprung mass 420 kg\) drove "
                                                         r"the spring height to .* before the valve could re-level"):
        level(car.replace(stops=None), 300.0, 5.0)


def test_with_stops_the_load_lands_on_the_bump_stop(car):
    """With [stops] the same step is caught by the bump stop (no error): the body rests on it
    (just below the stroke's lower limit) until re-levelled."""
    with pytest.warns(air.errors.ValidityWarning, match="not re-levelled"):
        res = level(car, 300.0, 5.0)
    r = res.runs[0]
    z_min = car.spring.min_height - car.spring.height
    assert not r.relevelled
    assert r.height_error.min() < z_min  # it hit the stop (the load falls on it: ~19 mm penetration at impact)
    assert abs(r.height_error[-1] - z_min) < 2e-3  # and rests on it
