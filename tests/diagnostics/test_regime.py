"""Validity that speaks (issue 9, item 4): every run's regime (peak Reynolds and Mach numbers,
time fraction choked, the pipe's Helmholtz frequency against the band), and notes that say which
law to use when a law's assumption fails."""

from __future__ import annotations

import math

import dataclasses

import numpy as np
import pytest

import airspring as air
from airspring.diagnostics.validity import (Regime, helmholtz_frequency, helmholtz_notes, regime, validity_notes)


def _piped(diameter=8e-3, length=0.5, law="nieto2008"):
    base = air.load_config("nieto2008")
    return base.replace(pipes=(air.Pipe("p8", diameter=diameter, length=length, law=law),))


def test_helmholtz_frequency_against_its_closed_form():
    s = _piped()
    A, l = math.pi * 0.008**2 / 4, 0.5
    RT = s.gas.gas_constant * s.gas.temperature
    want = math.sqrt(A / l * RT * (1 / s.spring.volume + 1 / s.reservoir.volume)) / (2 * math.pi)
    assert helmholtz_frequency(s) == pytest.approx(want, rel=1e-14)
    # the numbers: about 19-22 Hz for 8 mm x 0.5 m, 9-11 Hz for 8 mm x 2 m (isothermal)
    assert 15 < helmholtz_frequency(s) < 25
    assert helmholtz_frequency(_piped(length=2.0)) == pytest.approx(want / 2, rel=1e-14)
    assert helmholtz_frequency(air.load_config("nieto2008").replace(
        pipes=(air.Pipe("r", restriction=1e-8),))) is None


def test_air_column_inside_the_band_says_set_inertance():
    g = Regime("p", "laminar", helmholtz=20.0, band=(0.1, 25.0))
    (n,) = helmholtz_notes(g)
    assert n.kind == "helmholtz"
    assert n.message == ("the pipe's air column resonates at 20 Hz, inside the band [0.1 Hz, 25 Hz] in run 'p': "
                         "set inertance = true")
    assert "use law = \"pipe\"" in helmholtz_notes(Regime("p", "nieto2008", helmholtz=20.0, band=(0.1, 25.0)))[0].message
    assert helmholtz_notes(Regime("p", "pipe", helmholtz=20.0, band=(0.1, 25.0), inertance=True)) == []
    assert helmholtz_notes(Regime("p", "laminar", helmholtz=20.0, band=(0.1, 10.0))) == []
    assert helmholtz_notes(Regime("p", "laminar", helmholtz=20.0)) == []


def test_linear_response_over_the_papers_band_reports_the_helmholtz_mode():
    s = _piped()
    fr = air.transmissibility(s, np.geomspace(0.1, 25, 7), model="linear")
    (n,) = [n for n in fr.validity if n.kind == "helmholtz"]
    assert n.value == pytest.approx(helmholtz_frequency(s)) and "use law = \"pipe\"" in n.message
    d = fr.to_dict()["pipes"]["p8"]["regime"]
    assert d["helmholtz_hz"] == pytest.approx(helmholtz_frequency(s)) and d["band_hz"] == [0.1, 25.0]
    assert d["law"] == "nieto2008" and d["reynolds_peak"] is None and d["inertance"] is False


def test_turbulent_flow_on_a_laminar_law_says_use_pipe():
    spring = air.load_config("nieto2008").spring
    re = np.array([10.0, 1.1e4, 50.0])
    (n,) = validity_notes("p", spring, [spring.height], re, None, regime=Regime("p", "nieto2008"))
    assert n.kind == "reynolds"
    assert n.message.endswith("Reynolds number up to 11000 (> 2300) in run 'p': turbulent; use law = \"pipe\"")
    # the pipe law models turbulence: no note (its regime is still reported)
    assert validity_notes("p", spring, [spring.height], re, None, regime=Regime("p", "pipe")) == []
    # no regime known: the old note, without advice
    (old,) = validity_notes("p", spring, [spring.height], re, None)
    assert old.message.endswith("Reynolds number up to 11000 (> 2300) in run 'p'")


def test_fast_and_choking_flow_on_a_laminar_law():
    spring = air.load_config("nieto2008").spring
    (n,) = validity_notes("p", spring, [spring.height], None, np.array([0.6]), regime=Regime("p", "laminar"))
    assert "Mach number up to 0.600 (> 0.3)" in n.message and n.message.endswith('compressible; use law = "pipe"')
    (c,) = validity_notes("p", spring, [spring.height], None, np.array([0.9]), regime=Regime("p", "laminar"))
    assert 'chokes (Ma >= 1/sqrt(gamma) = 0.845, isothermal); use law = "pipe"' in c.message


def test_regime_of_a_run_peaks_and_pipe_choking():
    s = _piped(diameter=2.7e-3)
    P = s.static_pressure
    ps, pr = np.full(4, P), np.full(4, P)
    area, c = math.pi * 2.7e-3**2 / 4, math.sqrt(s.gas.gamma * s.gas.RT)
    rho = P / s.gas.RT
    mdot = rho * area * c * np.array([0.1, 0.5, 0.9, -0.95])  # Mach numbers 0.1 .. 0.95
    g = regime(s, mdot, ps, pr, band=(1.0, 5.0))
    assert g.mach == pytest.approx(0.95) and g.choked_fraction == 0.5  # 0.9 and 0.95 >= 0.845
    assert g.reynolds == pytest.approx(4 * abs(mdot[3]) / (math.pi * 2.7e-3 * s.gas.mu))
    d = g.to_dict()
    assert set(d) == {"law", "reynolds_peak", "mach_peak", "choked_fraction", "helmholtz_hz", "band_hz", "inertance",
                      "thermal", "tau_s", "tau_estimated", "omega_tau"}


def test_regime_of_an_orifice_choked_fraction():
    base = air.load_config("nieto2008")
    s = base.replace(pipes=(air.Pipe("v", law="orifice", parameters={"sonic_conductance": 2.5e-8,
                                                                      "critical_pressure_ratio": 0.4}),))
    ps = np.array([4e5, 4e5, 1.5e5, 1.7e5, 4e5])
    pr = np.array([1.5e5, 3e5, 4e5, 4e5, 4e5])  # ratios 0.375 (choked), 0.75, 0.375 (choked), 0.425, 1
    g = regime(s, np.zeros(5), ps, pr)
    assert g.law == "orifice" and g.choked_fraction == pytest.approx(0.4)
    assert g.reynolds is None and g.helmholtz is None


def test_a_nonlinear_response_carries_its_regime_in_json():
    s = _piped(diameter=2.7e-3, length=2.0)
    fr = air.transmissibility(s, [1.0, 2.0], amplitude=2e-3, show_progress=False)
    d = fr.to_dict()["pipes"]["p8"]["regime"]
    assert d["reynolds_peak"] > 2300 and d["mach_peak"] > 0 and d["band_hz"] == [1.0, 2.0]
    assert any("use law = \"pipe\"" in n["message"] for n in fr.to_dict()["validity"])


def test_a_step_carries_its_regime():
    s = _piped(diameter=2.7e-3, length=2.0)
    st = air.step_response(s, size=5e-3, duration=1.0)
    (row,) = st.to_dict()["pipes"].values()
    assert row["regime"]["reynolds_peak"] > 0 and row["regime"]["helmholtz_hz"] > 0


def test_thermal_time_constant_against_its_definition():
    # tau = m0 c_v / (h A_w) at the static state: estimated (isothermal law) with the heat_transfer
    # law's defaults, or the law's own
    from airspring.diagnostics.validity import thermal_time_constants
    from airspring.physics.chambers import DEFAULT_HEAT_TRANSFER_COEFFICIENT, default_wall_area

    s = air.load_config("nieto2008")
    tau, est = thermal_time_constants(s)
    g = s.gas
    m0 = s.static_pressure * s.reservoir.volume / g.RT
    want = m0 * g.gas_constant / (g.gamma - 1) / (DEFAULT_HEAT_TRANSFER_COEFFICIENT
                                                   * default_wall_area("reservoir", s.reservoir.volume))
    assert est and tau["reservoir"] == pytest.approx(want, rel=1e-12)
    ht = s.replace(gas=dataclasses.replace(g, thermal="heat_transfer"),
                   reservoir=dataclasses.replace(s.reservoir, thermal={"thermal_time_constant": 0.5}))
    tau, est = thermal_time_constants(ht)
    assert not est and tau["reservoir"] == 0.5


def test_isothermal_chambers_in_an_adiabatic_band_say_which_law():
    s = air.load_config("nieto2008")
    fr = air.transmissibility(s, np.geomspace(0.5, 7, 5), model="linear")
    (n,) = [n for n in fr.validity if n.kind == "thermal"][:1]
    assert n.value > 10 and 'use thermal = "adiabatic" or "heat_transfer"' in n.message
    assert "estimated for natural convection" in n.message
    d = fr.to_dict()["pipes"]["cr1e-8"]["regime"]
    assert d["thermal"] == "isothermal" and d["tau_estimated"] and set(d["omega_tau"]) == {"spring", "reservoir"}
    # with the chambers' heat exchange modelled there is no note
    ht = s.replace(gas=dataclasses.replace(s.gas, thermal="heat_transfer"))
    fr = air.transmissibility(ht, np.geomspace(0.5, 7, 5), model="linear")
    assert not [n for n in fr.validity if n.kind == "thermal"]
    # a band across the transition (tau of seconds, 0.01-1 Hz)
    fr = air.transmissibility(s, np.geomspace(0.01, 1, 5), model="linear")
    (n,) = [n for n in fr.validity if n.kind == "thermal"][:1]
    assert 'spans the isothermal-adiabatic transition: use thermal = "heat_transfer"' in n.message
