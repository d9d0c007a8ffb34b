"""Parameter sweeps: the spec, results against the linear model's closed form, Latin hypercube
samples, Dask clusters, resume after a kill, design charts and the two commands.

Linear results are compared with hand formulas of the linear model (docs/theory.md section 1, 5; the same
closed forms as test_linear.py) evaluated here, so they agree to rounding: 1e-10 relative covers the
cubic's root finder. Linear runs on clusters must equal serial runs exactly (the same code on the
same floats).
The resume test slows every chunk down by a sleep in the killed process (not by slow physics), so
that it stays a test of the kill however fast the analyses become.
"""

from __future__ import annotations

import json
import logging
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

xr = pytest.importorskip("xarray")

from airspring.cli import commands as cli  # noqa: E402
from airspring.cli.sweep import add_cli as add_sweep_cli  # noqa: E402
import airspring.sweep as sweep  # noqa: E402
from airspring.sweep import run as sweep_run  # noqa: E402
from airspring.config import load_config  # noqa: E402
from airspring.errors import ConfigError, InputError  # noqa: E402
from airspring.model.linear import LinearModel  # noqa: E402

P_ATM = 101325.0  # [Pa]
GAMMA = 1.4

GRID = """
base = "nieto2008"
[vary]
"reservoir.volume" = { range = ["0.5 L", "4 L"], points = 4, spacing = "log" }
"spring.volume" = { values = ["0.7 L", "0.875 L", "1.1 L"] }
[analyses]
linear = true
transmissibility = { model = "linear", fmin = "0.5 Hz", fmax = "7 Hz", points = 9 }
"""


def spec_of(text: str, tmp_path=None) -> sweep.SweepSpec:
    return sweep.parse_spec(textwrap.dedent(text), base_dir=tmp_path)


def fails(text: str, tmp_path=None) -> str:
    with pytest.raises(ConfigError) as info:
        spec_of(text, tmp_path)
    return str(info.value)


def results_equal(a, b) -> None:
    """Same numbers, coordinates, statuses and messages (the run ids differ by design)."""
    xr.testing.assert_equal(a.drop_vars("computed_by_run"), b.drop_vars("computed_by_run"))


# --- the spec ---------------------------------------------------------------------------------
def test_spec_parses_units_spacing_and_defaults():
    s = spec_of(GRID + 'stiffness = true\nstep = { size = "5 mm" }\n')
    ax_r, ax_s = s.axes
    assert ax_r.name == "reservoir.volume" and ax_r.spacing == "log" and ax_r.units == "m^3"
    np.testing.assert_allclose(ax_r.values, np.geomspace(0.5e-3, 4e-3, 4), rtol=1e-12)
    assert ax_s.values == pytest.approx((0.7e-3, 0.875e-3, 1.1e-3), rel=1e-12)
    assert s.method == "grid" and s.shape == (4, 3) and s.n_variants == 12
    assert s.pipes == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    t, k, st = s.transmissibility, s.stiffness, s.step
    assert (t.model, t.points) == ("linear", 9) and (t.fmin, t.fmax) == pytest.approx((0.5, 7.0))
    assert (k.model, k.fmin, k.fmax, k.points) == ("nonlinear", pytest.approx(0.1), pytest.approx(25.0), 30)
    assert k.amplitude == pytest.approx(5e-3) and t.amplitude == pytest.approx(1.5e-3)
    assert (st.size, st.duration, st.model) == (pytest.approx(5e-3), pytest.approx(6.0), "nonlinear")
    assert s.nonlinear


def test_spec_unquoted_dotted_keys_pipes_and_relative_base(tmp_path):
    (tmp_path / "rig.toml").write_text(textwrap.dedent("""
        [spring]
        height = "130 mm"
        area_slope = "-0.134 m^2/m"
        volume = "0.875 L"
        min_height = "90 mm"
        max_height = "175 mm"
        [reservoir]
        volume = "2 L"
        [pipes.a]
        restriction = "1e-7 m^3/(Pa*s)"
        [pipes.b]
        restriction = "1e-8 m^3/(Pa*s)"
        [load]
        mass = "120 kg"
        pressure = "1 bar"
    """))
    s = spec_of("""
        base = "rig.toml"
        pipes = ["b"]
        [vary]
        pipes.b.restriction = { values = ["2e-8 m^3/(Pa*s)"] }
        load.mass = { range = ["100 kg", "140 kg"], points = 3 }
        [analyses]
        linear = true
    """, tmp_path)
    assert [a.name for a in s.axes] == ["pipes.b.restriction", "load.mass"]
    assert s.pipes == ["b"] and s.axes[1].values == pytest.approx((100.0, 120.0, 140.0))


def test_spec_hash_ignores_comments_not_content():
    a = spec_of(GRID)
    assert spec_of("# a comment\n" + GRID).hash == a.hash
    assert spec_of(GRID.replace("points = 9", "points = 10")).hash != a.hash


BASE = 'base = "nieto2008"\n'
LIN = '[analyses]\nlinear = true\n'
RV = '[vary]\n"reservoir.volume" = { values = ["2 L"] }\n'


@pytest.mark.parametrize("text, expected", [
    ('bse = "nieto2008"\n' + RV + LIN, ["unknown key 'bse'", "did you mean 'base'"]),
    (RV + LIN, ["base is missing"]),
    ('base = "nieto2009"\n' + RV + LIN, ["base = 'nieto2009'", "no such config file", "nieto2008-rig"]),
    (BASE + 'pipes = ["cr1e-9"]\n' + RV + LIN, ["pipes = ['cr1e-9']", "no pipe 'cr1e-9'", "cr1e-5"]),
    (BASE + LIN, ["[vary] is missing or empty"]),
    (BASE + '[vary]\n"spring.volumee" = { values = ["1 L"] }\n' + LIN,
     ["vary.spring.volumee", "unknown", "spring.volume"]),
    (BASE + '[vary]\n"pipes.wide.restriction" = { values = ["1e-7 m^3/(Pa*s)"] }\n' + LIN,
     ["vary.pipes.wide.restriction", "no pipe 'wide'", "cr1e-8"]),
    (BASE + '[vary]\n"spring.volume" = { values = ["1 m"] }\n' + LIN,
     ["vary.spring.volume.values[0] = '1 m'", "wrong units", "m^3"]),
    (BASE + '[vary]\n"spring.volume" = { values = [1.0] }\n' + LIN,
     ["vary.spring.volume.values[0] = 1.0", "give units"]),
    (BASE + '[vary]\n"spring.volume" = { values = ["1 L", "1000 cm^3"] }\n' + LIN, ["same value twice"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"], points = 0 }\n' + LIN,
     ["vary.spring.volume.points = 0", "whole number >= 1"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"], point = 3 }\n' + LIN,
     ["unknown key 'vary.spring.volume.point'", "did you mean 'points'"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"] }\n' + LIN, ["needs points = N"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["2 L", "1 L"], points = 3 }\n' + LIN, ["need low < high"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"], points = 3, spacing = "logarithmic" }\n' + LIN,
     ["vary.spring.volume.spacing = 'logarithmic'", "'linear', 'log'"]),
    (BASE + '[vary]\n"spring.area_slope" = { range = ["-0.2 m^2/m", "0.1 m^2/m"], points = 3, spacing = "log" }\n'
     + LIN, ["spacing = \"log\"", "must be > 0"]),
    (BASE + '[vary]\n"spring.volume" = { values = ["1 L"], range = ["1 L", "2 L"] }\n' + LIN, ["not both"]),
    (BASE + RV + '[sampling]\nmethod = "sobol"\n' + LIN,
     ["sampling.method = 'sobol'", "'grid', 'random', 'lhs'"]),
    (BASE + RV + '[sampling]\nmethod = "grid"\nn = 10\n' + LIN, ["sampling.n = 10", "only for method"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"] }\n[sampling]\nmethod = "lhs"\nn = 0\n' + LIN,
     ["sampling.n = 0", "whole number >= 1"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"] }\n[sampling]\nmethod = "lhs"\n' + LIN,
     ["sampling.n is missing"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"] }\n[sampling]\nmethod = "lhs"\nn = 4\nseed = -1\n'
     + LIN, ["sampling.seed = -1"]),
    (BASE + RV + '[sampling]\nmethod = "random"\nn = 4\n' + LIN, ["vary.reservoir.volume.values", "give range"]),
    (BASE + '[vary]\n"spring.volume" = { range = ["1 L", "2 L"], points = 3 }\n[sampling]\nmethod = "lhs"\nn = 4\n'
     + LIN, ["vary.spring.volume.points = 3", "sampling.n"]),
    (BASE + RV, ["[analyses] is missing"]),
    (BASE + RV + '[analyses]\nlinear = false\n', ["[analyses] selects nothing"]),
    (BASE + RV + '[analyses]\ntransmisibility = true\n',
     ["unknown key 'analyses.transmisibility'", "did you mean 'transmissibility'"]),
    (BASE + RV + '[analyses]\ntransmissibility = { freq_min = "1 Hz" }\n',
     ["unknown key 'analyses.transmissibility.freq_min'", "fmin"]),
    (BASE + RV + '[analyses]\nstiffness = { model = "exact" }\n',
     ["analyses.stiffness.model = 'exact'", "'nonlinear', 'linear'"]),
    (BASE + RV + '[analyses]\ntransmissibility = { points = 0 }\n', ["analyses.transmissibility.points = 0"]),
    (BASE + RV + '[analyses]\ntransmissibility = { fmin = "8 Hz" }\n', ["need 0 < fmin <= fmax"]),
    (BASE + RV + '[analyses]\ntransmissibility = { amplitude = "1.5 s" }\n',
     ["analyses.transmissibility.amplitude = '1.5 s'", "wrong units"]),
    (BASE + RV + '[analyses]\nstep = { duration = "0 s" }\n', ["analyses.step.duration", "must be > 0"]),
    (BASE + RV + '[analyses]\nlinear = "yes"\n', ["analyses.linear = 'yes'", "true or false"]),
    ('base = "nieto2008-rig"\n' + RV + '[analyses]\ntransmissibility = true\n',
     ["analyses.transmissibility", "sprung mass", "load.mass"]),
    ('base = "nieto2008"\n[vary\n', ["not valid TOML"]),
])
def test_spec_errors_name_key_value_and_what_is_allowed(text, expected):
    msg = fails(text)
    for part in expected:
        assert part in msg, f"{part!r} not in {msg!r}"


def test_load_spec_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        sweep.load_spec(tmp_path / "nope.toml")


# --- grid results against the closed form ------------------------------------------------------
def closed_form(s):
    """K [N/m] and the complex pole pair's f_n [Hz] of a single-pipe suspension, by hand:
    K_AS = -p_g lambda, K_VS = n P A kappa / V_s, K_VSR = n P A kappa / (V_s + V_r),
    W = n gamma C_r P / V_r and the cubic s^3 + a2 s^2 + a1 s + a0 of eq. (30)."""
    sp, M = s.spring, s.load.mass
    pg = s.load.pressure
    P = pg + P_ATM
    n = s.gas.polytropic_index
    Vr = s.reservoir.volume
    K_AS = -pg * sp.area_slope
    K_VS = n * P * sp.area * sp.volume_slope / sp.volume
    K_VSR = n * P * sp.area * sp.volume_slope / (sp.volume + Vr)
    W = n * GAMMA * s.pipe.restriction * P / Vr
    roots = np.roots([1.0, W * K_VS / K_VSR, (K_AS + K_VS) / M, W * K_VS / M * (1 + K_AS / K_VSR)])
    pair = roots[np.argmax(roots.imag)]
    return K_AS + K_VSR, abs(pair) / (2 * math.pi)


def test_grid_results_equal_the_linear_model_variant_by_variant():
    spec = spec_of(GRID)
    ds = sweep.run_sweep(spec, None, serial=True, progress=False)
    assert ds["f_n"].dims == ("reservoir.volume", "spring.volume", "pipe")
    assert ds["transmissibility_magnitude"].dims == ("reservoir.volume", "spring.volume", "pipe",
                                                     "transmissibility_frequency")
    np.testing.assert_allclose(ds["reservoir.volume"], np.geomspace(0.5e-3, 4e-3, 4), rtol=1e-12)
    np.testing.assert_allclose(ds["transmissibility_frequency"], np.geomspace(0.5, 7.0, 9), rtol=1e-12)
    assert list(ds["pipe"].values) == ["cr1e-8", "cr1e-7", "cr1e-6", "cr1e-5"]
    assert ds["reservoir.volume"].attrs["units"] == "m^3" and ds["spring.volume"].attrs["units"] == "m^3"
    assert ds["f_n"].attrs["units"] == "Hz" and ds["K"].attrs["units"] == "N/m"
    assert ds["transmissibility_phase_deg"].attrs["units"] == "degree"
    assert all("long_name" in ds[v].attrs for v in ds.data_vars)
    assert int(ds["status"].sum()) == 0 and ds.attrs["n_failed"] == 0
    assert ds.attrs["spec"] == textwrap.dedent(GRID) and ds.attrs["spec_hash"] == spec.hash
    assert ds.attrs["airspring_version"] and ds.attrs["created"]

    base = load_config("nieto2008")
    f = np.geomspace(0.5, 7.0, 9)
    for vr in ds["reservoir.volume"].values:
        for vs in ds["spring.volume"].values:
            for pipe in ds["pipe"].values:
                s = base.with_pipe(pipe).with_parameter("reservoir.volume", vr).with_parameter("spring.volume", vs)
                at = ds.sel({"reservoir.volume": vr, "spring.volume": vs, "pipe": pipe})
                K, fn = closed_form(s)
                assert float(at["f_n"]) == pytest.approx(fn, rel=1e-10)
                assert float(at["K"]) == pytest.approx(K, rel=1e-12)
                lm = LinearModel.from_suspension(s)
                assert float(at["damping_ratio"]) == pytest.approx(lm.damping_ratio, rel=1e-12)
                mag = np.abs(lm.transmissibility(f))
                np.testing.assert_allclose(at["transmissibility_magnitude"], mag, rtol=1e-12)
                assert float(at["transmissibility_peak"]) == pytest.approx(mag.max(), rel=1e-12)
                assert float(at["transmissibility_peak_frequency"]) == pytest.approx(f[np.argmax(mag)])


def test_a_failing_variant_is_recorded_and_the_sweep_goes_on():
    spec = spec_of("""
        base = "nieto2008"
        pipes = ["cr1e-5"]
        [vary]
        "spring.area_slope" = { values = ["-0.134 m^2/m", "0.13 m^2/m"] }
        [analyses]
        linear = true
    """)
    ds = sweep.run_sweep(spec, None, serial=True, progress=False)
    assert ds["status"].values.tolist() == [0, 1] and ds.attrs["n_failed"] == 1
    assert "static stiffness" in ds["message"].values[1] and ds["message"].values[0] == ""
    assert np.isfinite(ds["f_n"].values[0]).all() and np.isnan(ds["f_n"].values[1]).all()


def test_nonlinear_and_step_results_are_those_of_the_analysis_functions():
    spec = spec_of("""
        base = "nieto2008"
        pipes = ["cr1e-5"]
        [vary]
        "reservoir.volume" = { values = ["1.5 L", "3 L"] }
        [analyses]
        transmissibility = { model = "nonlinear", fmin = "1 Hz", fmax = "4 Hz", points = 3, amplitude = "1 mm" }
        stiffness = { model = "nonlinear", fmin = "0.5 Hz", fmax = "10 Hz", points = 3, amplitude = "4 mm" }
        step = { size = "5 mm", duration = "4 s", model = "linear" }
    """)
    ds = sweep.run_sweep(spec, None, serial=True, progress=False)
    assert ds.attrs["n_failed"] == 0, ds["message"].values
    from airspring import analysis

    for vr in ds["reservoir.volume"].values:
        s = load_config("nieto2008").with_pipe("cr1e-5").with_parameter("reservoir.volume", vr)
        at = ds.sel({"reservoir.volume": vr, "pipe": "cr1e-5"})
        t = analysis.transmissibility(s, [1.0, 2.0, 4.0], amplitude=1e-3, show_progress=False)
        np.testing.assert_allclose(at["transmissibility_magnitude"], t.magnitude[0], rtol=1e-12)
        k = analysis.dynamic_stiffness(s, np.geomspace(0.5, 10, 3), amplitude=4e-3, show_progress=False)
        np.testing.assert_allclose(at["stiffness_phase_deg"], k.phase_deg[0], rtol=1e-12)
        assert float(at["stiffness_phase_peak"]) == pytest.approx(k.phase_deg[0].max(), rel=1e-12)
        st = analysis.step_response(s, 5e-3, 4.0, model="linear")
        assert float(at["step_f_n"]) == pytest.approx(st.f_n[0], rel=1e-12)
        assert float(at["step_damping_ratio"]) == pytest.approx(st.damping_ratio[0], rel=1e-12)
    assert ds["stiffness_magnitude"].attrs["units"] == "N/m" and ds["step_f_n"].attrs["units"] == "Hz"
    assert "nonlinear, amplitude 1 mm" in ds["transmissibility_magnitude"].attrs["long_name"]


# --- random and Latin hypercube samples --------------------------------------------------------
LHS = """
base = "nieto2008"
pipes = ["cr1e-5"]
[vary]
"reservoir.volume" = { range = ["0.5 L", "4 L"], spacing = "log" }
"pipe.restriction" = { range = ["1e-8 m^3/(Pa*s)", "3e-7 m^3/(Pa*s)"], spacing = "log" }
"spring.volume" = { range = ["0.7 L", "1.1 L"] }
[sampling]
method = "METHOD"
n = NSAMPLES
seed = SEED
[analyses]
linear = true
"""


def lhs(method: str, n: int, seed: int) -> sweep.SweepSpec:
    return spec_of(LHS.replace("METHOD", method).replace("NSAMPLES", str(n)).replace("SEED", str(seed)))


def test_lhs_samples_hit_every_stratum_once_and_repeat_with_the_seed(single_pipe):
    n = 17
    spec = lhs("lhs", n, 3)
    x = spec.samples()
    assert x.shape == (n, 3)
    for k, axis in enumerate(spec.axes):
        if axis.spacing == "log":
            u = (np.log(x[:, k]) - math.log(axis.low)) / (math.log(axis.high) - math.log(axis.low))
        else:
            u = (x[:, k] - axis.low) / (axis.high - axis.low)
        assert sorted(np.floor(u * n).astype(int)) == list(range(n)), axis.name
    np.testing.assert_array_equal(x, lhs("lhs", n, 3).samples())
    assert not np.allclose(x, lhs("lhs", n, 4).samples())

    ds = sweep.run_sweep(spec, None, serial=True, progress=False)
    assert ds["f_n"].dims == ("variant", "pipe") and ds.sizes["variant"] == n
    np.testing.assert_array_equal(ds["pipe.restriction"].values, x[:, 1])
    assert ds["pipe.restriction"].dims == ("variant",) and ds["pipe.restriction"].attrs["units"] == "m^3/(Pa*s)"
    s = single_pipe
    for i in (0, n - 1):
        v = s
        for k, axis in enumerate(spec.axes):
            v = v.with_parameter(axis.name, x[i, k])
        assert float(ds["f_n"][i, 0]) == pytest.approx(closed_form(v)[1], rel=1e-10)


def test_random_samples_lie_in_the_range_and_repeat_with_the_seed():
    spec = lhs("random", 50, 0)
    x = spec.samples()
    for k, axis in enumerate(spec.axes):
        assert np.all((x[:, k] >= axis.low) & (x[:, k] <= axis.high))
    np.testing.assert_array_equal(x, lhs("random", 50, 0).samples())


# --- Dask -------------------------------------------------------------------------------------
SMALL = """
base = "nieto2008"
pipes = ["cr1e-8", "cr1e-5"]
[vary]
"reservoir.volume" = { range = ["0.5 L", "4 L"], points = 5, spacing = "log" }
"spring.area_slope" = { values = ["-0.2 m^2/m", "-0.134 m^2/m", "0 m^2/m", "0.13 m^2/m"] }
[analyses]
linear = true
transmissibility = { model = "linear", points = 5 }
"""


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    environ = dict(os.environ)  # the nannies change it for their children: keep it for the other tests
    try:
        with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
                                      scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                                      silence_logs=logging.ERROR) as c:
            yield c
    finally:
        for key in set(os.environ) - set(environ):
            del os.environ[key]
        os.environ.update(environ)


def test_existing_cluster_gives_the_serial_results(cluster):
    spec = spec_of(SMALL)
    serial = sweep.run_sweep(spec, None, serial=True, progress=False)
    assert serial.attrs["n_failed"] > 0  # the failures travel back from the workers too
    remote = sweep.run_sweep(spec, None, scheduler=cluster.scheduler_address, chunk=3, progress=False)
    results_equal(serial, remote)


def test_own_local_cluster_writes_the_file(tmp_path):
    spec = spec_of(SMALL)
    out = tmp_path / "small.nc"
    ds = sweep.run_sweep(spec, out, workers=2, progress=False)
    results_equal(ds, sweep.run_sweep(spec, None, serial=True, progress=False))
    assert not (tmp_path / "small.nc.parts").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.nc"]
    with xr.open_dataset(out, engine="h5netcdf") as back:
        xr.testing.assert_identical(back.load(), ds)


def test_bad_run_arguments():
    spec = spec_of(SMALL)
    with pytest.raises(InputError, match="choose one"):
        sweep.run_sweep(spec, None, serial=True, scheduler="tcp://127.0.0.1:1")
    with pytest.raises(InputError, match="workers = 2 is for the local cluster"):
        sweep.run_sweep(spec, None, scheduler="tcp://127.0.0.1:1", workers=2)
    with pytest.raises(InputError, match="chunk = 0"):
        sweep.run_sweep(spec, None, serial=True, chunk=0)


# --- resume -------------------------------------------------------------------------------------
SLOW = """
base = "nieto2008"
pipes = ["cr1e-8", "cr1e-5"]
[vary]
"reservoir.volume" = { values = ["1 L", "1.5 L", "2 L", "2.5 L", "3 L", "3.5 L", "4 L", "5 L"] }
[analyses]
linear = true
transmissibility = { model = "linear", points = 7 }
"""
#: Runs the sweep serially, one variant per chunk, each chunk 0.2 s slower than it is.
KILLED = """
import sys, time
from airspring.sweep import run
compute = run.run_chunk
def slow(*args):
    time.sleep(0.2)
    return compute(*args)
run.run_chunk = slow
run.run_sweep(sys.argv[1], sys.argv[2], serial=True, chunk=1, progress=False)
"""


def part_runs(parts_dir) -> dict[int, str]:
    out = {}
    for p in parts_dir.glob("part-*.npz"):
        with np.load(p) as z:
            out.update({int(i): str(r) for i, r in zip(z["index"], z["run"])})
    return out


def test_resume_after_sigkill_computes_only_the_missing_chunks(tmp_path):
    spec_path = tmp_path / "slow.toml"
    spec_path.write_text(textwrap.dedent(SLOW))
    out = tmp_path / "slow.nc"
    parts = tmp_path / "slow.nc.parts"
    proc = subprocess.Popen([sys.executable, "-c", KILLED, str(spec_path), str(out)], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while not list(parts.glob("part-*.npz")):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no chunk finished in 60 s"
            time.sleep(0.01)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists(), "a killed run left OUT behind"
    before = part_runs(parts)
    assert 0 < len(before) < 8, f"{len(before)} of 8 chunks done at the kill"
    manifest = json.loads((parts / "manifest.json").read_text())
    assert manifest["spec_hash"] == sweep.load_spec(spec_path).hash

    ds = sweep.run_sweep(spec_path, out, serial=True, chunk=1, progress=False)
    assert out.exists() and not parts.exists()
    old_run = set(before.values())
    assert len(old_run) == 1 and ds.attrs["run"] not in old_run
    by = ds["computed_by_run"].values
    for i in range(8):
        assert by[i] == (before[i] if i in before else ds.attrs["run"]), i
    assert ds.attrs["runs"].split(", ") == [*old_run, ds.attrs["run"]]
    assert int(ds["status"].sum()) == 0 and np.isfinite(ds["f_n"]).all()

    fresh = sweep.run_sweep(spec_path, None, serial=True, progress=False)
    results_equal(ds, fresh)
    with xr.open_dataset(out, engine="h5netcdf") as back:
        xr.testing.assert_identical(back.load(), ds)


def interrupted(spec, out, monkeypatch):
    """Run ``spec`` to ``out`` but stop before the NetCDF is written: every part is on disk."""
    def stop(ds, path):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(sweep_run, "write_netcdf", stop)
        with pytest.raises(KeyboardInterrupt):
            sweep.run_sweep(spec, out, serial=True, chunk=5, progress=False)
    assert not out.exists()


def test_rerun_loads_finished_parts_and_recomputes_damaged_ones(tmp_path, monkeypatch):
    spec, out = spec_of(SMALL), tmp_path / "r.nc"
    interrupted(spec, out, monkeypatch)
    files = sorted((tmp_path / "r.nc.parts").glob("part-*.npz"))
    assert len(files) == 4
    first = part_runs(tmp_path / "r.nc.parts")
    files[1].write_bytes(b"not an npz")  # damaged: its 5 variants are computed again
    ds = sweep.run_sweep(spec, out, serial=True, chunk=5, progress=False)
    by = ds["computed_by_run"].values.ravel()
    assert sum(by[i] == first[i] for i in first if not 5 <= i < 10) == 15
    assert all(by[i] == ds.attrs["run"] for i in range(5, 10))
    results_equal(ds, sweep.run_sweep(spec, None, serial=True, progress=False))


def test_other_spec_on_the_same_output_needs_restart(tmp_path, monkeypatch):
    a, out = spec_of(SMALL), tmp_path / "r.nc"
    interrupted(a, out, monkeypatch)
    b = spec_of(SMALL.replace("points = 5, spacing", "points = 3, spacing"))
    with pytest.raises(InputError, match="different sweep spec.*--restart"):
        sweep.run_sweep(b, out, serial=True, progress=False)
    assert (tmp_path / "r.nc.parts" / "manifest.json").exists()
    ds = sweep.run_sweep(b, out, serial=True, progress=False, restart=True)
    assert ds.sizes["reservoir.volume"] == 3 and ds.attrs["spec_hash"] == b.hash
    assert len(set(ds["computed_by_run"].values.ravel())) == 1
    assert out.exists() and not (tmp_path / "r.nc.parts").exists()


# --- design charts ------------------------------------------------------------------------------
def is_png(path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_design_chart_of_a_grid(tmp_path):
    ds = sweep.run_sweep(spec_of(SMALL), None, serial=True, progress=False)
    path = tmp_path / "grid.png"
    fig, ax = sweep.design_chart(ds, "f_n", "reservoir.volume", "spring.area_slope", pipe="cr1e-5", path=path)
    assert is_png(path)
    assert ax.get_xlabel() == "reservoir.volume [L]" and ax.get_ylabel() == "spring.area_slope [m^2/m]"
    assert ax.get_xscale() == "log" and "natural frequency of the linear model [Hz]" in fig.axes[-1].get_ylabel()
    fig, ax = sweep.design_chart(ds, "transmissibility_magnitude", "spring.area_slope", "reservoir.volume",
                                 pipe="cr1e-8", transmissibility_frequency=2.0, path=tmp_path / "t.png")
    assert is_png(tmp_path / "t.png") and "transmissibility_frequency = 1.871" in ax.get_title()  # nearest
    with pytest.raises(InputError, match="pipe"):
        sweep.design_chart(ds, "f_n", "reservoir.volume", "spring.area_slope")
    with pytest.raises(InputError, match="var = 'fn'"):
        sweep.design_chart(ds, "fn", "reservoir.volume", "spring.area_slope", pipe="cr1e-5")
    with pytest.raises(InputError, match="not a swept parameter"):
        sweep.design_chart(ds, "f_n", "reservoir.volume", "spring.volume", pipe="cr1e-5")


def test_design_chart_of_scattered_samples(tmp_path):
    ds = sweep.run_sweep(lhs("lhs", 20, 0), None, serial=True, progress=False)
    path = tmp_path / "lhs.png"
    fig, ax = sweep.design_chart(ds, "damping_ratio", "reservoir.volume", "pipe.restriction", path=path)
    assert is_png(path) and ax.get_ylabel() == "pipe.restriction [m^3/(Pa*s)]"
    assert "damping ratio of the linear model [-]" in fig.axes[-1].get_ylabel()


def tick_labels_overlap(fig, axis) -> bool:
    """True if two visible tick labels of ``axis`` overlap on the drawn figure."""
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in axis.get_ticklabels(which="both")
             if t.get_visible() and t.get_text()]
    return any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])


def test_design_chart_draws_engineers_units_and_readable_labels(tmp_path):
    """The issue: volumes were drawn in m^3 (0.0012), log ticks overlapped, and the colour bar
    showed the raw variable name."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    spec = spec_of("""
    base = "nieto2008"
    pipes = ["cr1e-5"]
    [vary]
    "reservoir.volume" = { range = ["0.5 L", "4 L"], points = 8, spacing = "log" }
    "spring.volume" = { range = ["0.6 L", "1.2 L"], points = 4 }
    "load.pressure" = { values = ["1 bar", "2 bar"] }
    [analyses]
    linear = true
    """)
    ds = sweep.run_sweep(spec, None, serial=True, progress=False)
    fig, ax = sweep.design_chart(ds, "transmissibility_at_transition", "reservoir.volume", "spring.volume",
                                 **{"load.pressure": 2e5})
    FigureCanvasAgg(fig)
    assert ax.get_xlabel() == "reservoir.volume [L]" and ax.get_ylabel() == "spring.volume [L]"
    assert fig.axes[-1].get_ylabel() == "|X/Y| at the transition frequency [-]"
    assert "load.pressure = 2 bar" in ax.get_title()
    lo, hi = ax.get_xlim()
    assert 0.4 < lo < 0.5 and 4 < hi < 5  # litres, not m^3
    assert 0.4 < ax.get_ylim()[0] < 0.6 and 1.2 < ax.get_ylim()[1] < 1.4  # cells centred on 0.6-1.2 L
    assert not tick_labels_overlap(fig, ax.xaxis) and not tick_labels_overlap(fig, ax.yaxis)
    shown = [t.get_text() for t in ax.xaxis.get_ticklabels() if t.get_visible() and t.get_text()
             and lo <= t.get_position()[0] <= hi]
    assert len(shown) >= 3 and "0.5" in shown and "1" in shown  # plain numbers, no minor labels


def test_design_chart_draws_the_restriction_with_scientific_ticks(tmp_path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    ds = sweep.run_sweep(lhs("lhs", 20, 0), None, serial=True, progress=False)
    fig, ax = sweep.design_chart(ds, "damping_ratio", "reservoir.volume", "pipe.restriction")
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    lo, hi = ax.get_ylim()
    labels = [t.get_text() for t in ax.yaxis.get_ticklabels() if t.get_text() and lo <= t.get_position()[1] <= hi]
    assert len(labels) >= 3 and all("10^{" in t for t in labels), labels
    assert not tick_labels_overlap(fig, ax.xaxis) and not tick_labels_overlap(fig, ax.yaxis)


def test_shown_units():
    from airspring.plotting.sweep import shown_unit

    assert shown_unit("m^3") == ("L", 1e3) and shown_unit("m") == ("mm", 1e3)
    assert shown_unit("Pa") == ("bar", 1e-5) and shown_unit("1") == ("-", 1.0)
    assert shown_unit("m^3/(Pa*s)") == ("m^3/(Pa*s)", 1.0) and shown_unit("Hz") == ("Hz", 1.0)


# --- the commands -------------------------------------------------------------------------------
def parser():
    ap = cli._Parser(prog="airspring")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=cli._Parser)
    add_sweep_cli(sub)
    return ap


def run_cli(argv) -> int:
    args = parser().parse_args(argv)
    return args.func(args)


def test_sweep_and_chart_commands(tmp_path, capsys):
    spec = tmp_path / "small.toml"
    spec.write_text(textwrap.dedent(SMALL))
    assert run_cli(["sweep", str(spec), "--serial"]) == 0
    line = capsys.readouterr().out.strip()
    with xr.open_dataset(tmp_path / "small.nc", engine="h5netcdf") as ds:
        failed = int(ds["status"].sum())
    assert failed > 0 and line.startswith(f"20 variants, {failed} failed, ")
    assert line.endswith(f" s: wrote {tmp_path / 'small.nc'}")
    png = tmp_path / "chart.png"
    assert run_cli(["chart", str(tmp_path / "small.nc"), "--var", "transmissibility_magnitude",
                    "--x", "reservoir.volume", "--y", "spring.area_slope", "--pipe", "cr1e-5",
                    "--select", "transmissibility_frequency=2 Hz", "--plot", str(png)]) == 0
    assert is_png(png)
    with pytest.raises(InputError, match="transmissibility_frequency"):
        run_cli(["chart", str(tmp_path / "small.nc"), "--var", "transmissibility_magnitude",
                 "--x", "reservoir.volume", "--y", "spring.area_slope", "--pipe", "cr1e-5", "--plot", str(png)])
    with pytest.raises(InputError, match="no such file"):
        run_cli(["chart", str(tmp_path / "none.nc"), "--var", "f_n", "--x", "a", "--y", "b", "--plot", str(png)])
    with pytest.raises(SystemExit) as info:
        run_cli(["sweep", str(spec), "--workers", "0"])
    assert info.value.code == 2
    with pytest.raises(SystemExit):
        run_cli(["sweep", str(spec), "--serial", "--scheduler", "tcp://127.0.0.1:1"])
