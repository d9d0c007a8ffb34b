"""Levelling per axle on the nonlinear vehicle (airspring.model.axle_levelling, ``[vehicle.levelling.NAME]``),
against outside truth, on examples/full_car_levelling.toml (the linked full car, a valve per axle):

- a load change on the rear axle (its left spring and reservoir start with 7 % less air than the static
  state's: the state of a lighter load there) re-levels the axle: its mean deflection ends inside the dead
  band, the valve having filled the right spring and the link carried the air to the left one, which ends
  at the same pressure (the same air density, one chamber law) as the right;
- the air balance: each group's air change equals air in - air out to rounding;
- the sensor is the mean: a roll of the axle (left and right roads in opposition) deflects each spring
  beyond the dead band and opens no valve, where a valve sensing one spring opens;
- the Python composite and the compiled kernel give the same run;
- an axle whose corners are not linked is refused, naming the axle and saying to link them.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.vehicle_march import vehicle_march
from airspring.config.vehicle_config import load_vehicle, parse_vehicle_config
from airspring.errors import InputError
from airspring.io.results import check_result_dict
from airspring.model.vehicle_nonlinear import VehicleNonlinear
from airspring.signals.excitation import Sine

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FLAT = Sine(1e-9, 0.1)  # a flat road with a compiled form (1 nm)


@pytest.fixture(scope="module")
def car():
    return load_vehicle(EXAMPLES / "full_car_levelling.toml")[0]


def _lighter_rear_left(car, engine="compiled", factor=0.93):
    vn = VehicleNonlinear(car, levelling=True, engine=engine)
    X0 = vn.equilibrium()
    for i, n in enumerate(vn.state_names):
        if n in ("RL+RR.m_s", "RL+RR.m_RL.reservoir"):  # RL's spring (the group's first) and reservoir
            X0[i] *= factor
    return vn, X0


def _density(car, res, corner, mass):
    s = next(c.suspension for c in car.corners if c.name == corner).spring
    return mass / float(s.volume_at(s.height + res.corners[corner]["travel"][-1]))


def test_axle_valve_relevels_a_load_change(car):
    """Measured (10 s): the rear axle sags to a mean of -4.76 mm (dead band 3 mm), the valve fills
    0.128 g into RR.spring, the axle ends at -2.70 mm; the two rear springs' densities agree to
    1e-11 (3e-7 at 4 s, the link still passing air); the balance holds to 4e-15; the front valve
    passes no air."""
    vn, X0 = _lighter_rear_left(car)
    res = vehicle_march(car, duration=10.0, roads={c.name: FLAT for c in car.corners}, levelling=True, start=X0,
                        fs=20.0)
    assert res.stats["composite"] == "compiled"
    vm = res.valve_measures()
    rear, front = vm["rear"], vm["front"]
    assert rear["corners"] == ["RL", "RR"]
    sag = np.mean([res.corners[c]["travel"] for c in ("RL", "RR")], axis=0)
    assert np.min(sag) < -1.2 * rear["dead_band_m"]  # a real load change: well outside the dead band
    assert rear["air_in_kg"] > 0 and rear["air_out_kg"] == 0
    assert abs(rear["final_height_error_m"]) <= rear["dead_band_m"]  # re-levelled
    assert front["air_in_kg"] == 0 and front["air_out_kg"] == 0
    for d in vm.values():
        assert abs(d["air_balance_drift"]) < 1e-12
    i_rl, i_rr = vn.state_names.index("RL+RR.m_s"), vn.state_names.index("RL+RR.m_RR.spring")
    rho_l = _density(car, res, "RL", res.states[-1, i_rl])
    rho_r = _density(car, res, "RR", res.states[-1, i_rr])
    assert abs(rho_l - rho_r) < 1e-9 * rho_r  # the link has equalized the pressures
    assert rho_l > 1.01 * _density(car, res, "RL", X0[i_rl])  # ... after the left one started lighter
    d = json.loads(json.dumps(res.to_dict()))
    assert check_result_dict(d) == []
    assert d["levelling_valves"]["rear"]["air_in_kg"] == pytest.approx(rear["air_in_kg"])
    assert "levelling valves" in res.table()


def test_python_and_compiled_agree(car):
    for engine in ("python", "compiled"):
        vn, X0 = _lighter_rear_left(car, engine, factor=0.8)
        res = vehicle_march(car, duration=0.3, roads={c.name: FLAT for c in car.corners}, levelling=True,
                            start=X0, fs=20.0, engine=engine)
        if engine == "python":
            ref = res
            assert res.stats["composite"] == "python"
            assert res.valve_measures()["rear"]["air_in_kg"] > 0
    scale = np.max(np.abs(ref.states), axis=0) + 1e-30
    assert np.max(np.abs(res.states - ref.states) / scale) < 1e-6


def test_the_sensor_is_the_mean(car):
    """Roads in opposition left and right (10 mm at 1 Hz) roll the axles: each spring deflects
    4.1 mm, beyond the 3 mm dead band; their mean 0.015 mm: no valve opens. The same valve
    sensing one spring (corners = ["RL"]) opens. The sensor's delay is 10 ms here
    (a key of the axle table over the corner's [levelling])."""
    fast = replace(car, levelling=tuple(replace(a, levelling=replace(a.levelling, delay=0.01)) for a in car.levelling))
    L, R = Sine(0.01, 1.0), Sine(0.01, 1.0, math.pi)
    roads = {"FL": L, "RL": L, "FR": R, "RR": R}
    res = vehicle_march(fast, duration=1.5, roads=roads, levelling=True, fs=50.0)
    for c in ("RL", "RR"):
        assert np.max(np.abs(res.corners[c]["travel"])) > 1.2e-3 * 3
    for d in res.valve_measures().values():
        assert d["air_in_kg"] == 0.0 and d["air_out_kg"] == 0.0
    one = replace(fast, levelling=(replace(fast.levelling[1], corners=("RL",)),))
    res1 = vehicle_march(one, duration=1.5, roads=roads, levelling=True, fs=50.0)
    v = res1.valve_measures()["rear"]
    assert v["corners"] == ["RL"] and v["air_in_kg"] + v["air_out_kg"] > 0


def _data(**axle):
    import tomllib

    text = (EXAMPLES / "full_car_levelling.toml").read_text().replace('config = "quarter_car.toml"',
                                                                     f'config = "{EXAMPLES / "quarter_car.toml"}"')
    data = tomllib.loads(text)
    data["vehicle"]["levelling"] = axle
    return data


def test_keys_over_the_first_corners_levelling():
    v, _ = parse_vehicle_config(_data(rear={"corners": ["RL", "RR"], "dead_band": "5 mm"}))
    (a,) = v.levelling
    assert a.levelling.dead_band == pytest.approx(5e-3)
    assert a.levelling.delay == pytest.approx(0.5)  # quarter_car.toml's [levelling]
    assert a.levelling.into == "RL.spring"


@pytest.mark.parametrize("axle, words", [
    ({"corners": ["FL", "RL"]}, ["vehicle.levelling.bad", "not in one linked group", "link them"]),
    ({"corners": ["FL", "XX"]}, ["vehicle.levelling.bad.corners", "'XX'"]),
    ({"corners": ["RL", "RR"], "into": "FL.spring"}, ["vehicle.levelling.bad.into", "RL, RR"]),
    ({"corners": ["RL", "RR"], "sensor": ["RL"]}, ["vehicle.levelling.bad.sensor"]),
    ({"corners": "RL"}, ["vehicle.levelling.bad.corners", "list"]),
    ({"corners": ["RL", "RR"], "dead_band": "5 kg"}, ["vehicle.levelling.bad", "dead_band"]),
])
def test_bad_axles_are_refused(axle, words):
    with pytest.raises(InputError) as e:
        parse_vehicle_config(_data(bad=axle))
    for w in words:
        assert w in str(e.value)


def test_unlinked_axle_is_refused():
    car = load_vehicle(EXAMPLES / "full_car_levelling.toml")[0]
    with pytest.raises(InputError, match="vehicle.levelling.front: its corners FL, FR are not in one linked group"):
        replace(car, links=())


def test_jacobian_with_axle_valves_open(car):
    """The composite's exact Jacobian with both axle valves inside their openings (the sensed mean
    height 3.15 mm past the dead band, fill at the front, exhaust at the rear) against central
    differences (1e-6 of each row's scale), and the compiled kernel against the Python core
    (1e-10)."""
    vn = VehicleNonlinear(car, levelling=True, engine="python")
    vc = VehicleNonlinear(car, levelling=True, engine="compiled")
    X = vn.equilibrium()
    X[vn.iq] = 1e-4  # a little heave
    for tag, h in (("FL+FR", -3.15e-3), ("RL+RR", 3.15e-3)):
        X[vn.state_names.index(f"{tag}.level.h")] = h
    y, yd = np.zeros(4), np.zeros(4)
    r, J, _ = vn.evaluate(X, y, yd, jacobian=True)
    sc = vn.scales()
    Jfd = np.zeros_like(J)
    for j in range(vn.N):
        d = 1e-6 * sc[j]
        Xp, Xm = X.copy(), X.copy()
        Xp[j] += d
        Xm[j] -= d
        Jfd[:, j] = (vn.evaluate(Xp, y, yd)[0] - vn.evaluate(Xm, y, yd)[0]) / (2 * d)
    rows = np.maximum(np.max(np.abs(J) * sc[None, :], axis=1, keepdims=True), 1e-300)
    assert np.max(np.abs(J - Jfd) * sc[None, :] / rows) < 1e-6
    ia = [vn.state_names.index(f"{t}.level.air_{w}") for t in ("FL+FR", "RL+RR") for w in ("in", "out")]
    assert r[ia[0]] > 0 and r[ia[1]] == 0 and r[ia[2]] == 0 and r[ia[3]] > 0  # front fills, rear exhausts
    rc, Jc, _ = vc.evaluate(X, y, yd, jacobian=True)
    assert vc.engines == ("compiled", "compiled")
    assert np.max(np.abs(rc - r) / (np.abs(r) + sc)) < 1e-10
    assert np.max(np.abs(Jc - J) * sc[None, :] / rows) < 1e-10


def test_two_valves_on_one_corner_or_group_are_refused():
    v, _ = parse_vehicle_config(_data(a={"corners": ["RL", "RR"]}))
    with pytest.raises(InputError, match="vehicle.levelling.b.corners: RL is already under the valve "
                                         "vehicle.levelling.a"):
        parse_vehicle_config(_data(a={"corners": ["RL", "RR"]}, b={"corners": ["RL"]}))
    with pytest.raises(InputError, match="vehicle.levelling.b: its group RL\\+RR already has the valve"):
        parse_vehicle_config(_data(a={"corners": ["RL"]}, b={"corners": ["RR"]}))


def test_cli_reports_the_axle_valves(capsys):
    from airspring.cli import main

    assert main(["vehicle", str(EXAMPLES / "full_car_levelling.toml"), "--march", "0.2s", "--levelling",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["levelling"] is True and set(d["levelling_valves"]) == {"front", "rear"}
    assert d["levelling_valves"]["rear"]["corners"] == ["RL", "RR"]
    assert d["units"]["air_mass_drift"] == "1"


def test_without_levelling_the_axle_valves_are_left_out(car):
    vn = VehicleNonlinear(car, engine="python")
    assert not any(n.endswith("level.h") for n in vn.state_names)
    assert [g.valve for g in vn.groups] == ["", ""]
