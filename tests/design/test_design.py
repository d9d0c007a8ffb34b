"""airspring.design (design for the switching strategy, Nieto et al. 2008 section 5) against outside truth.

- Brute force: nested Python loops over a small grid of (V_s, V_r), every pipe pair and every mass,
  each point built from the preset with ``Suspension.with_parameter`` and evaluated with
  ``LinearModel.from_suspension`` (``transmissibility_at_transition``, ``transition_frequency``,
  ``transmissibility``); it must give the same objective on every grid point, the same optimum and
  pair, and the refined optimum must be no worse and feasible.
- Eq. (40) with theta = sqrt(K_S/K) of the recommended design at the worst mass, by hand.
- The road objective's frequency-domain a_w against an adaptive quadrature of
  |Wk|^2 (2 pi f)^4 |T|^2 G_d(f/v)/v over the ISO 8608 band.

Tolerances: the vectorised closed forms and LinearModel evaluate the same formulas in another order
(a few ulps; 1e-10 relative). The a_w grid integral against quad: 1e-4 relative for a damping
ratio above 0.05 (the grid's log spacing in the resonance band is 6e-4; measured 1e-5).
"""

from __future__ import annotations

import argparse
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

from airspring.signals.comfort import wk_response
from airspring.model.components import Pipe
from airspring.config import load_config, parse_config
from airspring.cli.design import add_cli
from airspring.design import InfeasibleDesignError, design, load_design_spec, parse_design_spec
from airspring.errors import ConfigError, InputError
from airspring.model.linear import LinearModel
from airspring.signals.road import N_MAX, N_MIN, road_psd

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "design" / "mass_range.toml"

PIPES_TOML = """
[[pipes]]
name = "d2-l2m"
diameter = "2 mm"
length = "2 m"

[[pipes]]
name = "d4-l2m"
diameter = "4 mm"
length = "2 m"

[[pipes]]
name = "d8-l50cm"
diameter = "8 mm"
length = "0.5 m"
"""
PIPES_SI = (("d2-l2m", 2e-3, 2.0), ("d4-l2m", 4e-3, 2.0), ("d8-l50cm", 8e-3, 0.5))


def small_spec(*, limits: str = "", objective: str = 'kind = "transition"', grid: int = 4,
               spring_volume: str = '["0.5 L", "1.2 L"]', masses: str = '["80 kg", "140 kg", "200 kg"]',
               refine: str = "true") -> str:
    return f"""
base = "nieto2008"
[mass]
values = {masses}
[limits]
spring_volume = {spring_volume}
reservoir_volume = ["0.5 L", "4 L"]
pressure = ["0.5 bar", "6 bar"]
{limits}
{PIPES_TOML}
[objective]
{objective}
[search]
grid = {grid}
refine = {refine}
"""


# --- brute force, independent of airspring.design ----------------------------------------------
def point(base, vs, vr, mass, pipe):
    """The preset with V_s, V_r, the mass and one pipe, or None if the spring is not physical."""
    try:
        s = base.with_parameter("spring.volume", vs)
    except InputError:
        return None  # V_s(min_height) <= 0: not a spring over its stroke
    s = s.with_parameter("reservoir.volume", vr).with_parameter("load.mass", mass)
    name, d, l = pipe
    return s.replace(pipes=(Pipe(name=name, diameter=d, length=l, law="nieto2008"),))


def brute_force(masses, vs_axis, vr_axis, *, ftr=None, road=None, frequency=None):
    """Objective and envelope RMS on the grid, shape (n_Vs, n_Vr, n_pairs), NaN where infeasible."""
    base = load_config("nieto2008")
    pairs = [(i, j) for i in range(len(PIPES_SI)) for j in range(i + 1, len(PIPES_SI))]
    fe = np.geomspace(0.5, 7.0, 200)
    lnf = np.log(fe)
    primary = np.full((len(vs_axis), len(vr_axis), len(pairs)), np.nan)
    secondary = np.full_like(primary, np.nan)
    if road is not None:
        road_class, v = road
        weight = (np.abs(wk_response(frequency)) ** 2 * (2 * np.pi * frequency) ** 4
                  * road_psd(frequency / v, road_class) / v)
    for a, vs in enumerate(vs_axis):
        for b, vr in enumerate(vr_axis):
            models = {}
            feasible = True
            for mass in masses:
                for ip, pipe in enumerate(PIPES_SI):
                    s = point(base, vs, vr, mass, pipe)
                    if s is None:
                        feasible = False
                        break
                    models[mass, ip] = LinearModel.from_suspension(s)
                if not feasible:
                    break
                f_tr = models[mass, 0].transition_frequency
                if ftr is not None and not (ftr[0] * (1 - 1e-9) <= f_tr <= ftr[1] * (1 + 1e-9)):
                    feasible = False
                    break
            if not feasible:
                continue
            for k, (i, j) in enumerate(pairs):
                worst_obj, worst_env = -math.inf, -math.inf
                for mass in masses:
                    mi, mj = models[mass, i], models[mass, j]
                    env = np.minimum(np.abs(mi.transmissibility(fe)), np.abs(mj.transmissibility(fe)))
                    rms = math.sqrt(np.trapezoid(env**2, lnf) / (lnf[-1] - lnf[0]))
                    worst_env = max(worst_env, rms)
                    if road is None:
                        value = mi.transmissibility_at_transition
                    else:
                        aw = [math.sqrt(np.trapezoid(weight * np.abs(m.transmissibility(frequency)) ** 2, frequency))
                              for m in (mi, mj)]
                        value = min(aw)
                    worst_obj = max(worst_obj, value)
                primary[a, b, k], secondary[a, b, k] = worst_obj, worst_env
    return primary, secondary, pairs


def best_of(primary, secondary):
    """Smallest primary; near-ties (1e-12 relative) by the smallest secondary."""
    best = np.nanmin(primary)
    cands = [idx for idx in np.ndindex(primary.shape)
             if np.isfinite(primary[idx]) and primary[idx] <= best + 1e-12 * abs(best)]
    return min(cands, key=lambda idx: secondary[idx])


@pytest.mark.parametrize("limits, spring_volume", [
    ("", '["0.5 L", "1.2 L"]'),
    ('transition_frequency = ["1 Hz", "2.5 Hz"]', '["0.5 L", "1.2 L"]'),   # the f_tr limit cuts the corner
    ("", '["0.3 L", "1.2 L"]'),                                            # V_s below the stroke's floor
], ids=["corner", "ftr-binding", "stroke"])
def test_transition_objective_equals_brute_force(limits, spring_volume):
    spec = parse_design_spec(small_spec(limits=limits, spring_volume=spring_volume, grid=5))
    res = design(spec)
    ftr = spec.transition_frequency
    primary, secondary, pairs = brute_force(spec.masses, res.grid_spring_volume, res.grid_reservoir_volume, ftr=ftr)
    assert res.pairs == pairs
    np.testing.assert_array_equal(np.isfinite(res.grid_objective), np.isfinite(primary))
    np.testing.assert_allclose(res.grid_objective, primary, rtol=1e-10)
    np.testing.assert_allclose(res.grid_secondary, secondary, rtol=1e-10)
    a, b, k = best_of(primary, secondary)
    assert res.grid_best["spring_volume"] == pytest.approx(res.grid_spring_volume[a], rel=1e-15)
    assert res.grid_best["reservoir_volume"] == pytest.approx(res.grid_reservoir_volume[b], rel=1e-15)
    assert res.grid_best["pair"] == [PIPES_SI[pairs[k][0]][0], PIPES_SI[pairs[k][1]][0]]
    assert res.grid_best["objective"] == pytest.approx(primary[a, b, k], rel=1e-12)
    # the refined design is no worse than the best grid point, and feasible (checked independently)
    assert res.objective <= res.grid_best["objective"] * (1 + 1e-12)
    base = load_config("nieto2008")
    worst = -math.inf
    for mass in spec.masses:
        s = point(base, res.spring_volume, res.reservoir_volume, mass, PIPES_SI[0])
        assert s is not None
        lm = LinearModel.from_suspension(s)
        if ftr is not None:
            assert ftr[0] * (1 - 1e-9) <= lm.transition_frequency <= ftr[1] * (1 + 1e-9)
        worst = max(worst, lm.transmissibility_at_transition)
    assert res.objective == pytest.approx(worst, rel=1e-10)
    # eq. (40) is the same for every pipe, and the extreme pair is best at every frequency (docs/theory.md section 9)
    assert (res.pipe_below.name, res.pipe_above.name) == ("d2-l2m", "d8-l50cm")


def test_ftr_limit_binds_and_refinement_improves():
    res = design(parse_design_spec(small_spec(limits='transition_frequency = ["1 Hz", "2.5 Hz"]', grid=5)))
    assert res.transition_frequency.max() == pytest.approx(2.5, rel=1e-3)   # active at the optimum
    assert res.transition_frequency.max() <= 2.5 * (1 + 1e-9)
    assert res.refinement["improved"] and res.objective < res.grid_best["objective"]
    assert any(b["limit"] == "limits.transition_frequency" and b["side"] == "high" for b in res.binding())
    assert res.reservoir_volume == pytest.approx(4e-3, rel=1e-9)             # V_r still at its limit


def test_stroke_floor_is_a_constraint():
    res = design(parse_design_spec(small_spec(spring_volume='["0.3 L", "1.2 L"]', grid=5)))
    vmin = 117.72e-4 * (0.130 - 0.090)                                        # kappa (z0 - min_height)
    assert np.all((res.grid_reasons[res.grid_spring_volume <= vmin] & 2) != 0)
    assert np.all(res.grid_reasons[res.grid_spring_volume > vmin] == 0)
    assert vmin < res.spring_volume < vmin * 1.01                             # refined toward the floor


# --- the example: 80-200 kg ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def example():
    return design(EXAMPLE)


def test_example_design_and_chart(example, tmp_path):
    res = example
    spec = res.spec
    assert spec.masses[0] == 80 and spec.masses[-1] == 200 and len(spec.masses) == 9
    # theta grows with V_r and falls with V_s: the optimum of eq. (40) is the corner of the box
    assert res.spring_volume == pytest.approx(0.5e-3, rel=1e-9)
    assert res.reservoir_volume == pytest.approx(4e-3, rel=1e-9)
    assert (res.pipe_below.name, res.pipe_above.name) == ("d2-l2m", "d8-l50cm")
    # worst case at the heaviest mass: K_AS grows with p_g, the volume terms only with p_g + p_atm
    assert res.worst_mass == 200
    assert np.all(np.diff(res.transmissibility_at_transition) > 0)
    # eq. (40) by hand with theta = sqrt(K_S/K) of the recommended design at the worst mass
    base = load_config("nieto2008")
    lm = LinearModel.from_suspension(point(base, res.spring_volume, res.reservoir_volume, res.worst_mass,
                                           ("d8-l50cm", 8e-3, 0.5)))
    theta = math.sqrt(lm.K_S / lm.K)
    assert res.objective == pytest.approx((theta**2 + 1) / (theta**2 - 1), rel=1e-12)
    assert res.theta[res.worst_index] == pytest.approx(theta, rel=1e-12)
    # f_tr over the masses, eq. (39), against LinearModel at each mass
    f = [LinearModel.from_suspension(point(base, res.spring_volume, res.reservoir_volume, m, PIPES_SI[0]))
         .transition_frequency for m in spec.masses]
    np.testing.assert_allclose(res.transition_frequency, f, rtol=1e-12)
    assert spec.transition_frequency[0] <= min(f) and max(f) <= spec.transition_frequency[1]
    assert np.all((res.gauge_pressure >= 0.5e5) & (res.gauge_pressure <= 6e5))
    out = tmp_path / "chart.png"
    fig, axes = res.plot(out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    assert len(axes) == 3
    text = res.report()
    for needle in ("V_s at its lower limit", "V_r at its upper limit", "Worst mass 200 kg", "f_tr moves with the mass",
                   "d2-l2m", "d8-l50cm", "Trivial optimum"):
        assert needle in text


def test_to_toml_round_trip(example):
    res = example
    s = parse_config(tomllib.loads(res.to_toml()), source="design")
    assert [p.name for p in s.pipes] == [res.pipe_below.name, res.pipe_above.name]
    assert s.spring.volume == pytest.approx(res.spring_volume, rel=1e-9)
    assert s.reservoir.volume == pytest.approx(res.reservoir_volume, rel=1e-9)
    assert s.mass == res.worst_mass
    lm = LinearModel.from_suspension(s.with_pipe(res.pipe_above.name))
    assert lm.transmissibility_at_transition == pytest.approx(res.objective, rel=1e-8)
    d = json.loads(json.dumps(res.to_dict()))
    assert d["worst_mass_kg"] == 200 and d["pipe_above"] == "d8-l50cm" and "d8-l50cm" in d["pipes"]



def test_to_toml_reads_back_as_the_recommended_design(example, tmp_path):
    res = example
    path = tmp_path / "design.toml"
    path.write_text(res.to_toml())
    assert load_config(path) == res.suspension()
    assert tomllib.loads(path.read_text())["title"].startswith("design: ")

# --- infeasible specs and spec errors --------------------------------------------------------------
@pytest.mark.parametrize("limits, needles", [
    ('pressure = ["2 bar", "6 bar"]', ["limits.pressure", "80-200 kg need p_g = 0.6667-1.667 bar, below 2 bar",
                                       "no design is feasible"]),
    ('pressure = ["0.5 bar", "1 bar"]', ["limits.pressure", "140-200 kg", "above 1 bar"]),
    ('transition_frequency = ["5 Hz", "6 Hz"]', ["no design on the 4 x 4 grid", "f_tr below its lower limit",
                                                 "limits.transition_frequency"]),
])
def test_infeasible_spec_is_a_clear_error(limits, needles):
    text = small_spec(limits=limits).replace('pressure = ["0.5 bar", "6 bar"]\n' if "pressure" in limits else "@@", "")
    with pytest.raises(InfeasibleDesignError) as exc:
        design(parse_design_spec(text))
    for n in needles:
        assert n in str(exc.value)
    assert isinstance(exc.value, ConfigError)


@pytest.mark.parametrize("edit, needle", [
    (lambda t: t.replace('base = "nieto2008"', ""), "base is missing"),
    (lambda t: t.replace('base = "nieto2008"', 'base = "nowhere"'), "base = 'nowhere': no such config file"),
    (lambda t: "colour = 1\n" + t, "unknown key 'colour'"),
    (lambda t: t.replace('values = ["80 kg", "140 kg", "200 kg"]', 'range = ["80", "200 kg"]'),
     "mass.range[0] = '80': give units"),
    (lambda t: t.replace('values = ["80 kg", "140 kg", "200 kg"]', 'range = ["80 kg", "200 kg"]\npoints = 1'),
     "mass.points = 1: must be a whole number >= 2"),
    (lambda t: t.replace('spring_volume = ["0.5 L", "1.2 L"]', 'spring_volume = ["1.2 L", "0.5 L"]'),
     "limits.spring_volume = ['1.2 L', '0.5 L']: need low < high"),
    (lambda t: t.replace('spring_volume = ["0.5 L", "1.2 L"]', 'spring_volume = ["0.5 kg", "1.2 L"]'),
     "limits.spring_volume[0] = '0.5 kg': wrong units; expected a volume"),
    (lambda t: t.replace('reservoir_volume = ["0.5 L", "4 L"]', ""), "limits.reservoir_volume is missing"),
    (lambda t: t.replace('pressure = ["0.5 bar", "6 bar"]', 'presure = ["0.5 bar", "6 bar"]'),
     "unknown key 'limits.presure' (did you mean 'pressure'?)"),
    (lambda t: t.replace('kind = "transition"', 'kind = "comfort"'),
     "objective.kind = 'comfort': must be one of 'transition', 'road'"),
    (lambda t: t.replace('kind = "transition"', 'kind = "road"\nspeed = "20 m/s"'), "objective.road_class is missing"),
    (lambda t: t.replace('kind = "transition"', 'kind = "road"\nroad_class = "Z"\nspeed = "20 m/s"'),
     "objective.road_class = 'Z': must be one of A, B, C"),
    (lambda t: t.replace('kind = "transition"', 'kind = "road"\nroad_class = "C"\nspeed = "-3 m/s"'),
     "objective.speed = '-3 m/s': must be > 0"),
    (lambda t: t.replace('kind = "transition"', 'kind = "transition"\nspeed = "20 m/s"'),
     "unknown key 'objective.speed'"),
    (lambda t: t.replace("grid = 4", "grid = 1"), "search.grid = 1: must be a whole number >= 2"),
    (lambda t: t.replace("grid = 4", 'grid = 4\nspacing = "cubic"'), "search.spacing = 'cubic': must be one of 'log'"),
    (lambda t: t.replace('name = "d4-l2m"', 'name = "d2-l2m"'), "pipes[1].name = 'd2-l2m': pipe names must be unique"),
    (lambda t: t.replace('diameter = "4 mm"\nlength = "2 m"', 'diameter = "4 mm"'),
     "pipes[1] (d4-l2m): pipes.d4-l2m: needs diameter and length, or restriction"),
    (lambda t: t.replace('diameter = "4 mm"', 'diameter = "-4 mm"'), "pipes[1] (d4-l2m): pipes.d4-l2m.diameter"),
    (lambda t: t.split("[[pipes]]")[0] + "[[pipes]]" + t.split("[[pipes]]")[1] + t[t.index("[objective]"):],
     "the catalogue has 1 pipe; the switching strategy needs at least 2"),
])
def test_spec_errors_name_key_value_and_allowed(edit, needle):
    text = edit(small_spec())
    with pytest.raises(ConfigError) as exc:
        parse_design_spec(text)
    assert needle in str(exc.value)


def test_default_catalogue_is_the_base_pipes():
    text = small_spec().split("[[pipes]]")[0] + small_spec()[small_spec().index("[objective]"):]
    spec = parse_design_spec(text)
    assert [p.name for p in spec.pipes] == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    assert list(spec.restrictions) == sorted(spec.restrictions)


# --- the road objective ---------------------------------------------------------------------------
ROAD = 'kind = "road"\nroad_class = "C"\nspeed = "20 m/s"\nroad_points = {points}'


def test_road_objective_equals_brute_force():
    spec = parse_design_spec(small_spec(objective=ROAD.format(points=400), grid=3, refine="false"))
    res = design(spec)
    primary, secondary, pairs = brute_force(spec.masses, res.grid_spring_volume, res.grid_reservoir_volume,
                                            road=("C", 20.0), frequency=res.frequency)
    np.testing.assert_allclose(res.grid_objective, primary, rtol=1e-10)
    np.testing.assert_allclose(res.grid_secondary, secondary, rtol=1e-10)
    a, b, k = best_of(primary, secondary)
    assert (res.spring_volume, res.reservoir_volume) == (res.grid_spring_volume[a], res.grid_reservoir_volume[b])
    assert [res.pipe_below.name, res.pipe_above.name] == [PIPES_SI[pairs[k][0]][0], PIPES_SI[pairs[k][1]][0]]


def test_road_aw_agrees_with_direct_integral(tmp_path):
    res = design(parse_design_spec(small_spec(objective=ROAD.format(points=2000), grid=3)))
    assert res.objective <= res.grid_best["objective"] * (1 + 1e-12)
    k = res.worst_index
    used = res.road_pipe[k]
    pipe = next(p for p in PIPES_SI if p[0] == used)
    lm = LinearModel.from_suspension(point(load_config("nieto2008"), res.spring_volume, res.reservoir_volume,
                                           res.masses[k], pipe))
    assert lm.damping_ratio > 0.05
    v = 20.0

    def integrand(f):
        return (abs(complex(wk_response(f))) ** 2 * (2 * math.pi * f) ** 4
                * abs(complex(lm.transmissibility(f))) ** 2 * road_psd(f / v, "C") / v)

    value, err = integrate.quad(integrand, N_MIN * v, N_MAX * v, points=[lm.natural_frequency], limit=500,
                                epsrel=1e-10)
    assert res.objective == pytest.approx(math.sqrt(value), rel=1e-4)
    assert res.aw_by_mass[k].min() == res.objective
    fig, axes = res.plot(tmp_path / "road.png")
    assert len(axes) == 4 and (tmp_path / "road.png").stat().st_size > 10_000
    assert "a_w" in res.report()


# --- the command --------------------------------------------------------------------------------------
def test_cli(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(small_spec())
    parser = argparse.ArgumentParser(prog="airspring")
    add_cli(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["design", str(spec), "--json", "--plot", str(tmp_path / "c.png"),
                              "--out", str(tmp_path / "d.toml"), "--report", str(tmp_path / "r.md")])
    assert args.func(args) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["objective_kind"] == "transition" and d["spring_volume_m3"] == pytest.approx(0.5e-3)
    assert (tmp_path / "c.png").exists() and (tmp_path / "r.md").read_text().startswith("# Design")
    s = load_config(tmp_path / "d.toml")
    assert s.reservoir.volume == pytest.approx(4e-3)
    with pytest.raises(ConfigError, match="cannot read"):
        load_design_spec(tmp_path / "missing.toml")


# --- one mass: single values, not a range (issue 17) ------------------------------------------
@pytest.mark.parametrize("objective", ['kind = "transition"', 'kind = "road"\nroad_class = "C"\nspeed = "20 m/s"'])
def test_one_mass_report_states_single_values(objective):
    import re

    res = design(parse_design_spec(small_spec(masses='["120 kg"]', objective=objective)))
    text = res.report() + res.to_toml()
    # "rises from 1.755 at 120 kg to 1.755 at 120 kg", "goes 1 -> 1 bar", "2.49-2.49 Hz" read as ranges
    assert not re.search(r"from \S+ (Hz )?at 120 kg to", text)
    assert not re.search(r"(\S+) -> \1\b", text) and not re.search(r"\b(\d[\d.]*)-\1 (Hz|kg)", text)
    assert "mass 120 kg" in text and "(1 points)" not in text
    if "transition" in objective:
        assert "One mass, 120 kg" in text and f"f_tr at 120 kg.** f_tr = f_s sqrt(2/(theta^2+1)) = " in text
    with pytest.raises(InfeasibleDesignError, match=r"the mass 120 kg needs p_g = 1 bar, below 2 bar"):
        design(parse_design_spec(small_spec(masses='["120 kg"]', objective=objective).replace(
            'pressure = ["0.5 bar", "6 bar"]', 'pressure = ["2 bar", "6 bar"]')))
