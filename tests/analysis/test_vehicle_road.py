"""A linear vehicle over an ISO 8608 road (airspring.analysis.vehicle_road): the inputs' delays and
coherence, against what they must give by hand.

- Wheelbase filtering: a symmetric half car at speed V does not heave at f = V/(2L) (front and rear
  out of phase) and does not pitch at f = V/L (in phase).
- A symmetric full car: heave sees the tracks' sum, roll their difference; with left/right
  coherence rho the heave PSD is 2 (1 + rho) G |d|^2 and the roll PSD 2 (1 - rho) G |c|^2, d and c
  the left corners' transfer functions with the rear's delay e^{-j w L/V} (to 1e-9).
- The seats' weighted r.m.s. are the integrals of the weighted PSDs; N_MV is EN 12299's formula.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.vehicle_road import input_spectrum, vehicle_road
from airspring.config.reader import load_config
from airspring.model.vehicle_linear import Body, Corner, Seat, Vehicle, VehicleLinear
from airspring.signals.comfort import weighting_response
from airspring.signals.road import isotropic_coherence, road_psd

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
V = 15.0


@pytest.fixture(scope="module")
def corner():
    return load_config(EXAMPLES / "quarter_car.toml").with_pipe("cr1e-6")


@pytest.fixture(scope="module")
def full(corner):
    cs = [Corner(n, x, y, corner, "left" if y > 0 else "right")
          for n, x, y in (("FL", 1.2, 0.7), ("FR", 1.2, -0.7), ("RL", -1.2, 0.7), ("RR", -1.2, -0.7))]
    return VehicleLinear.from_vehicle(Vehicle("full_car", Body(480.0, 600.0, 200.0), tuple(cs),
                                              (Seat("driver", 0.3, 0.35, 0.45),)))


def test_wheelbase_filtering(corner):
    L = 2.4
    v = Vehicle("half_car", Body(240.0, 300.0), (Corner("F", L / 2, 0.0, corner), Corner("R", -L / 2, 0.0, corner)))
    lin = VehicleLinear.from_vehicle(v)
    f = np.array([V / (2 * L), V / L])
    S = input_spectrum(v, f, "C", V)
    H = lin.frequency_response(f)
    psd = np.einsum("fpi,fij,fpj->fp", H, S, H.conj()).real
    h, p = lin.output_index("heave"), lin.output_index("pitch")
    G = road_psd(f / V, "C") / V
    scale = G[:, None] * np.abs(H).max(axis=2) ** 2  # one wheel's input alone
    assert psd[0, h] <= 1e-18 * scale[0, h] and psd[1, p] <= 1e-18 * scale[1, p]
    assert psd[0, p] > 1e-3 * scale[0, p] and psd[1, h] > 1e-3 * scale[1, h]


@pytest.mark.parametrize("coherence", ["isotropic", "none", "full"])
def test_full_car_heave_and_roll_psds_by_hand(full, coherence):
    """(1 + rho) and (1 - rho) of the two tracks in heave and roll; rho of ``coherence``: the
    isotropic surface's, 0 (independent tracks) or 1 (identical tracks: no roll input)."""
    run = vehicle_road(full, "C", V, n_frequencies=60, coherence=coherence)
    f = run.f
    G = road_psd(f / V, "C") / V
    rho = {"isotropic": isotropic_coherence(f / V, 1.4), "none": 0.0, "full": 1.0}[coherence]
    assert run.coherence == coherence
    H = full.frequency_response(f)
    delay = np.exp(-2j * np.pi * f * 2.4 / V)
    ci = {c.name: k for k, c in enumerate(full.vehicle.corners)}
    for out, sign in (("heave", 1.0), ("roll", -1.0)):
        row = H[:, full.output_index(out)]
        d = row[:, ci["FL"]] + row[:, ci["RL"]] * delay
        assert np.allclose(row[:, ci["FR"]], sign * row[:, ci["FL"]], rtol=1e-9)
        want = 2 * (1 + sign * rho) * G * np.abs(d) ** 2
        got = run.psd[:, full.output_index(out)]
        assert np.allclose(got, want, rtol=1e-9, atol=1e-12 * (4 * G * np.abs(d) ** 2).max())  # "full": no roll


def test_seat_measures(full):
    run = vehicle_road(full, "B", V, 120.0, n_frequencies=400)
    s = run.seats()["driver"]
    g = run.psd[:, full.output_index("a_z", "driver")]
    assert s["a_wz"] == pytest.approx(math.sqrt(np.trapezoid(g * np.abs(weighting_response(run.f, "k")) ** 2, run.f)))
    assert s["a_v"] == pytest.approx(math.sqrt(s["a_wx"] ** 2 + s["a_wy"] ** 2 + s["a_wz"] ** 2))
    assert s["n_mv"] == pytest.approx(6 * math.sqrt(s["a_xp95"] ** 2 + s["a_yp95"] ** 2 + s["a_zp95"] ** 2))
    assert s["a_zp95"] > s["a_zb"]  # the 95th percentile of the 5 s r.m.s. is above the r.m.s.
    assert s["vdv_z"] == pytest.approx((3 * 120.0) ** 0.25 * s["a_wz"])
    c = run.corners()
    assert c["FL"]["travel_rms"] == pytest.approx(c["FR"]["travel_rms"], rel=1e-9)
    _, seats, corners = run.measures()
    assert set(seats["driver"]) >= {"a_wz_wk_m_per_s2", "n_mv", "vdv_z_m_per_s1_75"}
    assert set(corners["RR"]) == {"travel_rms_m", "tyre_load_rms_n", "tyre_load_rms", "stop_probability",
                                  "tyre_lift_probability"}
    assert 0 < c["FL"]["lift_probability"] < 0.5 and 0 <= c["FL"]["stop_probability"] < 1


def test_time_domain_march_agrees_with_the_delayed_inputs(corner):
    """scipy's lsim of the half car's state space over a road of three cosines (the rear wheel on the
    front's profile a wheelbase later) settles to sum_k Re(H_F Y_k e^{j w x_F/V} + H_R Y_k e^{j w x_R/V})
    e^{j w t}: the frequency domain's delay convention, checked in the time domain (1e-4 of the
    amplitude after 8 s)."""
    from scipy.signal import lsim

    import dataclasses

    m_r = corner.mass * 1.0 / 1.4  # the rear's share of a body whose centre of gravity is 1.0 m behind the front axle
    g = corner.load.gravity
    load = dataclasses.replace(corner.load, mass=m_r, pressure=m_r * g / corner.spring.area)
    rear = corner.replace(load=load, damper=dataclasses.replace(corner.damper, coefficient=600.0))
    v = Vehicle("half_car", Body(corner.mass + m_r, 300.0), (Corner("F", 1.0, 0.0, corner), Corner("R", -1.4, 0.0, rear)))
    lin = VehicleLinear.from_vehicle(v)
    n = np.array([0.07, 0.21, 0.55])  # cycles/m
    amp, phi = np.array([8e-3, 3e-3, 1e-3]), np.array([0.3, 1.7, 4.0])
    x = np.array([c.x for c in v.corners])
    t = np.arange(0.0, 12.0, 1e-3)
    arg = 2 * np.pi * n[None, None, :] * (V * t[:, None, None] + x[None, :, None]) + phi
    y = (amp * np.cos(arg)).sum(axis=2)
    ydot = (-amp * 2 * np.pi * n * V * np.sin(arg)).sum(axis=2)
    h = lin.output_index("heave")
    # states z = X - B1 y remove dy/dt: dz/dt = A z + (A B1 + B0) y, heave = C z + (C B1 + D0) y
    Bz = lin.A @ lin.B1 + lin.B0
    Dz = lin.C[h] @ lin.B1 + lin.D0[h]
    _, out, _ = lsim((lin.A, Bz, lin.C[h:h + 1], Dz[None]), y, t)
    f = n * V
    H = lin.frequency_response(f)[:, h, :]  # (3, 2)
    steady = np.zeros_like(t)
    for k in range(3):
        Y = amp[k] * np.exp(1j * (2 * np.pi * n[k] * x + phi[k]))
        steady += np.real((H[k] * Y).sum() * np.exp(2j * np.pi * f[k] * t))
    late = t > 8.0
    assert np.max(np.abs(out[late] - steady[late])) < 1e-4 * amp.sum()
    assert ydot.shape == y.shape  # the rates are not needed in z's coordinates
