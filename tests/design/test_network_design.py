"""The design search on a network (issue 21, item 4): chamber volumes and connection sizes as
continuous variables, the valve state as a discrete choice per operating case (the schedule).

Outside truth: the static stiffness of a closed network, ``K = K_AS + n P A kappa / V_open``
(eq. 29 with the volume behind the open valves; docs/guide/network.md), gives the volume a target
natural frequency needs; the crossing frequencies of the states' |T| say which state transmits
less on either side (below: the stiffer, above: the softer)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.strategy.stiffness import crossing_frequencies, valve_state_systems
from airspring.cli.commands import main
from airspring.design import design, load_design_spec, parse_design_spec
from airspring.design.network_spec import NetworkDesignSpec
from airspring.errors import ConfigError
from airspring.io.results import check_result_dict

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
MASS = (EXAMPLES / "three_chamber_mass.toml").as_posix()


def _spec(body: str) -> NetworkDesignSpec:
    spec = parse_design_spec(f'base = "{MASS}"\n' + body, source="test")
    assert isinstance(spec, NetworkDesignSpec)
    return spec


def _static_stiffness(s, open_volume: float) -> float:
    """``K = -p_g lambda + n P A kappa / V_open`` [N/m] of the spring of ``s``."""
    sp, pg = s.spring, s.load.pressure
    P = pg + s.gas.atmospheric_pressure
    return -pg * sp.area_slope + s.gas.polytropic_index * P * sp.area * sp.volume_slope / open_volume


def test_the_search_recovers_the_volume_of_a_target_natural_frequency():
    """f_n = 1.3 Hz at 2039 kg with the small chamber open: the closed form's volume, to 1e-6."""
    spec = _spec('[limits]\n"chambers.small.volume" = ["0.5 L", "4 L"]\n'
                 '[valves]\nswitch = ["valve_small", "valve_large"]\n'
                 '[[cases]]\nname = "comfort"\nnatural_frequency = "1.3 Hz"\n[search]\ngrid = 5\n')
    r = design(spec)
    s = spec.base
    M = s.load.mass
    K_t = M * (2 * math.pi * 1.3) ** 2
    sp, pg = s.spring, s.load.pressure
    nPAk = s.gas.polytropic_index * (pg + s.gas.atmospheric_pressure) * sp.area * sp.volume_slope
    v_small = nPAk / (K_t + pg * sp.area_slope) - sp.volume  # V_open = n P A kappa / (K - K_AS)
    assert 0.5e-3 < v_small < 4e-3
    assert r.values["chambers.small.volume"] == pytest.approx(v_small, rel=1e-6)
    assert r.schedule == ("valve_small",)
    assert r.objective < 1e-7
    # every state's K at the design against the closed form (the large chamber: 5 L)
    opened = {"closed": 0.0, "valve_small": v_small, "valve_large": 5e-3, "valve_small+valve_large": v_small + 5e-3}
    for k, state in enumerate(r.states):
        assert r.stiffness[0, k] == pytest.approx(_static_stiffness(s, sp.volume + opened[state]), rel=1e-6)


def test_a_stiffness_target_sizes_the_large_chamber():
    """K = 100 kN/m with the large chamber open alone (the small valve stays as the config has it:
    open): V_large from the closed form."""
    spec = _spec('[limits]\n"chambers.large.volume" = ["1 L", "12 L"]\n[valves]\nswitch = ["valve_large"]\n'
                 '[[cases]]\nstiffness = "100 kN/m"\n')
    r = design(spec)
    s = spec.base
    sp, pg = s.spring, s.load.pressure
    nPAk = s.gas.polytropic_index * (pg + s.gas.atmospheric_pressure) * sp.area * sp.volume_slope
    v_large = nPAk / (1e5 + pg * sp.area_slope) - sp.volume - 2e-3
    assert r.states == ("closed", "valve_large")
    assert r.schedule == ("valve_large",)
    assert r.values["chambers.large.volume"] == pytest.approx(v_large, rel=1e-6)


def test_the_schedule_picks_the_state_the_crossing_frequencies_say():
    """Cases on either side of the crossing of two states' |T|: the stiffer state below it, the
    softer above (the crossing computed independently at the design)."""
    spec = _spec('[limits]\n"connections.valve_large.diameter" = ["4 mm", "12 mm"]\n'
                 '[valves]\nswitch = ["valve_large"]\n'
                 '[[cases]]\nname = "low"\nfrequency = "0.7 Hz"\n'
                 '[[cases]]\nname = "high"\nband = ["2 Hz", "3 Hz"]\n[search]\ngrid = 3\nrefine = false\n')
    r = design(spec)
    sys = valve_state_systems(r.suspension(), spec.positions)
    crossings = crossing_frequencies(sys, band=(0.3, 10.0))
    assert crossings, "the two states' |T| cross"
    fx = crossings[0][2]
    assert 0.7 < fx < 2.0 and all(c[2] > 3.0 for c in crossings[1:])
    stiff = {st: sys_k for st, sys_k in zip(r.states, r.stiffness[0])}
    stiffer, softer = sorted(stiff, key=stiff.get, reverse=True)
    assert r.schedule == (stiffer, softer)
    assert stiffer == "closed"  # the large chamber shut: the stiffer state
    assert any(abs(x["frequency"] - fx) < 1e-9 * fx for x in r.crossings)


def test_the_four_states_schedule_and_what_switching_gains():
    """Three cases on the three-chamber spring: the lowest frequency takes the stiffest state
    (closed, below every crossing), the highest the envelope's; the schedule is no worse than the
    best single state."""
    spec = _spec('[limits]\n"chambers.large.volume" = ["2 L", "12 L"]\n'
                 '[[cases]]\nname = "swell"\nfrequency = "0.5 Hz"\n'
                 '[[cases]]\nname = "body"\nband = ["1 Hz", "1.6 Hz"]\n'
                 '[[cases]]\nname = "rough"\nfrequency = "3 Hz"\n[search]\ngrid = 3\nmax_evaluations = 40\n')
    r = design(spec)
    assert r.states == ("closed", "valve_small", "valve_large", "valve_small+valve_large")
    first = min(x["frequency"] for x in r.crossings)
    assert 0.5 < first and r.schedule[0] == "closed"
    env = [e for e in r.envelope if e["band"][0] <= 3.0 <= e["band"][1]]
    assert r.schedule[2] == env[0]["state"]
    assert r.objective <= min(r.fixed.values()) * (1 + 1e-12)
    assert r.objective == pytest.approx(max(r.case_objective))
    d = json.loads(json.dumps(r.to_dict()))
    assert check_result_dict(d) == []
    assert [c["state"] for c in d["cases"]] == list(r.schedule)


@pytest.mark.parametrize("body, needle", [
    ('"chambers.tiny.volume" = ["1 L", "2 L"]', "limits.chambers.tiny.volume: parameter 'chambers.tiny.volume': "
                                                "no such chamber; chambers: bellows, small, large"),
    ('"chambers.small.volume" = ["1 L", "20 m^3"]', "limits.chambers.small.volume = ['1 L', '20 m^3']: outside the "
                                                    "limits of chambers.small.volume, [1e-06 m^3, 10 m^3]"),
    ('"connections.valve_small.diameter" = ["0 mm", "5 mm"]', "limits.connections.valve_small.diameter"),
    ('"connections.nope.length" = ["1 m", "2 m"]', "no such connection; connections: valve_small, valve_large"),
    ('"chambers.small.colour" = ["1 L", "2 L"]', "not a key of chambers.small"),
    ('"chambers.small.volume" = ["2 L", "1 L"]', "need low < high"),
    ('"connections.valve_small.open" = [0.1, 0.9]', "valve 'valve_small' is switched by the schedule"),
    ('"load.mass" = ["1000 kg", "2000 kg"]', "the load is not a design variable"),
])
def test_bad_design_variables_name_the_key(body, needle):
    with pytest.raises(ConfigError) as exc:
        _spec(f"[limits]\n{body}\n[[cases]]\nfrequency = \"1 Hz\"\n")
    assert needle in str(exc.value)


def test_bad_valves_and_cases_name_the_key():
    ok = '[limits]\n"chambers.small.volume" = ["1 L", "3 L"]\n'
    with pytest.raises(ConfigError, match=r"valves.switch: 'valve_tiny': no such connection; connections: valve_small"):
        _spec(ok + '[valves]\nswitch = ["valve_tiny"]\n[[cases]]\nfrequency = "1 Hz"\n')
    with pytest.raises(ConfigError, match=r"\[\[cases\]\] is missing"):
        _spec(ok)
    with pytest.raises(ConfigError, match=r"cases\[0\] \(case1\): give exactly one of .* \(found frequency, band\)"):
        _spec(ok + '[[cases]]\nfrequency = "1 Hz"\nband = ["1 Hz", "2 Hz"]\n')
    with pytest.raises(ConfigError, match=r"\[mass\] belongs to the two-volume design.*\[\[cases\]\] mass ="):
        _spec(ok + '[mass]\nvalues = ["100 kg"]\n[[cases]]\nfrequency = "1 Hz"\n')
    with pytest.raises(ConfigError, match="has no network"):
        parse_design_spec('base = "nieto2008"\n[[cases]]\nfrequency = "1 Hz"\n')


def test_the_example_on_the_command_line(tmp_path, capsys):
    """``airspring design examples/design/three_chamber.toml``: the JSON's schedule, the config written."""
    out = tmp_path / "designed.toml"
    spec = load_design_spec(EXAMPLES / "design" / "three_chamber.toml")
    assert isinstance(spec, NetworkDesignSpec) and [c.name for c in spec.cases] == ["swell", "body", "rough"]
    assert main(["design", str(EXAMPLES / "design" / "three_chamber.toml"), "--json", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["objective_kind"] == "network" and [c["name"] for c in d["cases"]] == ["swell", "body", "rough"]
    assert d["cases"][0]["state"] == "closed"
    from airspring.config import load_config

    s = load_config(out)
    assert s.parameter("chambers.large.volume") == pytest.approx(d["values"]["chambers.large.volume"], rel=1e-9)
    assert np.isfinite(d["objective"])


def test_a_search_shows_its_progress(capsys):
    """The evaluations counted on stderr (a terminal's bar; asked for here)."""
    from airspring.design.network_search import network_design

    spec = _spec('[limits]\n"chambers.small.volume" = ["1 L", "3 L"]\n[[cases]]\nfrequency = "0.7 Hz"\n'
                 '[search]\ngrid = 3\nmax_evaluations = 10\n')
    r = network_design(spec, show_progress=True)
    err = capsys.readouterr().err
    assert "design" in err and "/13" in err  # 3 grid points + at most 10 Nelder-Mead evaluations
    assert r.evaluations >= 4


def test_a_base_without_a_mass_or_a_mass_rig_names_the_case():
    """The linked pair (load.pressure only, two springs: the stiffness rig only): a |T| case names
    what it needs; a stiffness case designs on the base's load (roll: 2 K_AS open, 2 K_S closed)."""
    base = (EXAMPLES / "linked_pair.toml").as_posix()
    head = f'base = "{base}"\n[limits]\n"connections.link.diameter" = ["1 mm", "8 mm"]\n[[cases]]\n'
    with pytest.raises(ConfigError, match=r"cases\[0\] \(case1\): frequency needs a sprung mass.*load.pressure only"):
        parse_design_spec(head + 'frequency = "1 Hz"\n')
    with pytest.raises(ConfigError, match=r"cases\[0\] \(case1\): \|T\| at 1 Hz needs the mass rig of the base: a network "
                                          r"of 2 springs"):
        parse_design_spec(head + 'frequency = "1 Hz"\nmass = "2000 kg"\n')
    r = design(parse_design_spec(head + 'stiffness = "60 kN/m"\n[search]\ngrid = 2\nrefine = false\n'))
    s = r.spec.base
    sp, pg = s.spring, s.load.pressure
    K_AS = -pg * sp.area_slope
    K_S = K_AS + s.gas.polytropic_index * (pg + s.gas.atmospheric_pressure) * sp.area * sp.volume_slope / sp.volume
    assert r.stiffness[0] == pytest.approx([2 * K_S, 2 * K_AS], rel=1e-6)
    assert r.schedule == ("link",) and r.objective == pytest.approx(abs(2 * K_AS / 6e4 - 1), rel=1e-6)
    assert check_result_dict(json.loads(json.dumps(r.to_dict()))) == []
