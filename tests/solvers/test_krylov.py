"""Harmonic balance by Newton-Krylov (issue 18 item 1): the laws whose harmonics decay
algebraically (the `pipe` law's turbulent friction G|G| with inertance, the orifice's turn at each
flow reversal, chambers with heat transfer) need hundreds of harmonics; the linear systems are then
solved by GMRES on matrix-free products (FFT), not dense LU.

Outside truth: dense linear algebra (numpy's solve, the dense collocation Jacobian) for the
pieces, and time marching (Radau, rtol 1e-10, an independent method) for the periodic solutions:
marched from the harmonic-balance state at t = 0, it must stay on it (a periodic solution of the
model) and give the same first harmonics to 1e-6.
"""

from __future__ import annotations

import numpy as np
import pytest

import airspring as air
from airspring.solvers import harmonic as hm
from airspring.solvers import krylov
from airspring.solvers.collocation import Collocation, spectral_derivative, spectral_differentiation
from airspring.solvers.harmonic import HarmonicOptions, harmonic_balance
from airspring.solvers.simulate import NonlinearModel, SolverOptions, integrate
from airspring.solvers.steady import first_harmonic
from airspring.signals.excitation import Sine
from airspring.model.core import Model



def _bus():
    from pathlib import Path

    return air.load_config(Path(__file__).parents[2] / "examples" / "bus.toml")


def _orifice():
    base = air.load_config("nieto2008")
    pipe = air.Pipe("valve", law="orifice", parameters={"sonic_conductance": 1e-9, "critical_pressure_ratio": 0.3})
    return base.replace(pipes=(pipe,))


def _heat():
    from airspring.paper.beyond import _variant

    return _variant("nieto2008-rig", "pipe_heat")


# --- the pieces ---------------------------------------------------------------------------------
def test_spectral_derivative_by_fft_equals_the_matrix():
    rng = np.random.default_rng(1)
    for N in (5, 25, 401):
        X = rng.standard_normal((3, N))
        assert np.allclose(spectral_derivative(X, N), X @ spectral_differentiation(N).T, rtol=0, atol=1e-10 * N)


def test_batched_gmres_solves_like_dense_lu():
    rng = np.random.default_rng(2)
    B, n = 5, 40
    A = np.eye(n)[None] * 3 + rng.standard_normal((B, n, n)) / np.sqrt(n)
    b = rng.standard_normal((B, n))
    d = np.diagonal(A, axis1=1, axis2=2)
    x = krylov.batched_gmres(lambda V: (A @ V[..., None])[..., 0], lambda V: V / d, b, rtol=1e-12, restart=15, restarts=20)
    assert np.allclose(x, np.linalg.solve(A, b[..., None])[..., 0], rtol=0, atol=1e-10)


@pytest.mark.parametrize("rig", ["mass", "stiffness"])
def test_matrix_free_product_equals_the_dense_jacobian(rig):
    s = _bus().variants()[0]
    if rig == "stiffness":
        s = s.without_mass()
    N = 31
    p = Collocation(Model([s, s], rig), 2 * np.pi * np.array([1.3, 4.0]), np.array([1.5e-3, 1.5e-3]))
    theta = 2 * np.pi * np.arange(N) / N
    e = p.amp[:, None] * np.sin(theta)[None, :]
    Y = p.initial(N) * 1.7  # away from the static state: the point Jacobians vary in time
    _, _, J = p.residual(Y, e, N, jacobian=True)
    _, _, Jr = p.residual(Y, e, N, blocks=True)
    V = np.random.default_rng(3).standard_normal(Y.shape)
    dense = (J @ V[..., None])[..., 0]
    assert np.allclose(p.jvp(Jr, V, N), dense, rtol=0, atol=1e-10 * np.max(np.abs(dense)))


def test_newton_krylov_finds_the_dense_newton_root():
    s = _bus().variants()[0]
    N = 49
    p = Collocation(Model([s], "mass"), 2 * np.pi * np.array([3.4]), np.array([1.5e-3]))
    e = p.amp[:, None] * np.sin(2 * np.pi * np.arange(N) / N)[None, :]
    Y0 = p.initial(N)
    Yd, okd, _ = hm._newton(p, e, N, Y0, HarmonicOptions())
    Yk, okk, _ = hm._newton(p, e, N, Y0, HarmonicOptions(), krylov=True)
    assert okd[0] and okk[0]
    assert np.max(np.abs(Yk - Yd)) <= 1e-9 * np.max(np.abs(Yd))


# --- against time marching ------------------------------------------------------------------------
def _check_by_marching(s, f, a, rig):
    """Harmonic balance at the defaults converges, and one period marched (Radau, rtol 1e-10) from
    its state at t = 0 closes on itself and has the same first harmonic of the primary output
    (1e-6): the period is a periodic solution of the model."""
    N = 256
    sol = harmonic_balance([s], [f], a, rig=rig, samples=N)
    assert sol.converged[0], (sol.harmonics[0], sol.error[0])
    key = "force" if rig == "stiffness" else "x"
    model, exc = NonlinearModel(s, rig), Sine(a, f)
    u0 = sol.states[0][:, 0]
    t, U, _, _, _ = integrate(model, exc, (0.0, 1.0 / f), u0, t_eval=np.arange(N + 1) / N / f,
                              options=SolverOptions(rtol=1e-10, atol=1e-12))
    h_m = first_harmonic(model.outputs(t[:N], U[:, :N], exc)[key])
    assert abs(first_harmonic(getattr(sol, key)[0]) - h_m) <= 1e-6 * abs(h_m)
    # and it closes on itself: HB promises first harmonics to 1e-6, the samples near the flow
    # reversals (where the harmonics decay algebraically) are a few times looser (4e-6 of the
    # pipe flow's range measured, heat-transfer chambers at 3 Hz)
    assert np.all(np.abs(U[:, N] - u0) <= 2e-5 * np.ptp(sol.states[0], axis=1) + 1e-12 * np.abs(u0))
    return sol


@pytest.mark.parametrize("f", [0.81, 2.68])
def test_bus_pipe_law_with_inertance_against_marching(f):
    # 0.81 and 2.68 Hz: 1e-6 needs 384 harmonics (before: declined at the cap of 192, marched)
    sol = _check_by_marching(_bus().variants()[0], f, 1.5e-3, "mass")
    assert sol.harmonics[0] > 192


def test_bus_stiffness_against_marching():
    # 1.23 Hz: 384 harmonics (before: declined at 192, first harmonics 4e-6 apart)
    sol = _check_by_marching(_bus().variants()[0].without_mass(), 1.23, 5e-3, "stiffness")
    assert sol.harmonics[0] > 192


def test_orifice_at_2_5_hz_against_marching():
    # the orifice's sharp turn at each flow reversal: 768 harmonics for 1e-6 (before: declined, marched)
    sol = _check_by_marching(_orifice(), 2.5, 1.5e-3, "mass")
    assert sol.harmonics[0] > 192


@pytest.mark.parametrize("pipe, f", [("cr1e-8", 3.0), ("cr1e-5", 20.0)])
def test_heat_transfer_chambers_against_marching(pipe, f):
    # the paper's rig with the Beyond section's physical pipes (2.7 mm x 2 m as cr1e-8, 8 mm x
    # 0.5 m as cr1e-5), `pipe` law with inertance, chambers with heat transfer
    v = {v.name: v for v in _heat().variants()}[pipe]
    _check_by_marching(v.without_mass(), f, 5e-3, "stiffness")


# --- the share of harmonic balance on a user's spring ------------------------------------------
def _share(kind, n):
    s = _bus()
    fn = air.dynamic_stiffness if kind == "stiffness" else air.transmissibility
    f = np.geomspace(0.1, 25, n) if kind == "stiffness" else np.geomspace(0.5, 7, n)
    r = fn(s, f, amplitude=5e-3 if kind == "stiffness" else 1.5e-3, show_progress=False)
    return float(np.mean(r.method == "harmonic"))


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_bus_transmissibility_by_harmonic_balance_on_a_coarse_grid():
    # 12 points: before, 5 of them fell back to time marching (minutes each)
    assert _share("transmissibility", 12) >= 0.95


@pytest.mark.acceptance
@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("kind", ["stiffness", "transmissibility"])
def test_bus_grid_by_harmonic_balance(kind):
    # the 60 points: >= 95 % by harmonic balance (measured: all 60)
    assert _share(kind, 60) >= 0.95


def test_linear_solver_option_is_checked():
    from airspring.errors import InputError

    with pytest.raises(InputError, match=r"linear_solver = 'lu': must be 'auto' or 'dense'"):
        HarmonicOptions(linear_solver="lu")
