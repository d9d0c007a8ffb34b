"""The equivalent linear conductance of a pipe at a given amplitude (describing function).

A nonlinear flow law (turbulent friction, minor losses, an orifice; slightly even the paper's
``P_s^2 - P_r^2`` form) conducts differently at a large amplitude than at a small one. Its
*equivalent linear conductance* at an excitation amplitude a and frequency f is the ratio of the
first harmonics, in the periodic steady state from harmonic balance
(:func:`airspring.solvers.harmonic.harmonic_balance`), of the mass flow spring -> reservoir and of
the pressure difference across the pipe:

    G_eq = mdot_1 / (P_s - P_r)_1      [kg/(s Pa)]   (complex: a law with states, e.g. an air
                                                        column, has a phase)

Its small-signal value ``G_lin`` is the same ratio in the linear model (the core's linearization,
:func:`airspring.model.linearize.linearize`) at the same frequency; the two agree as a -> 0.
The rig is the mass rig when ``load.mass`` is set (default frequency: the linear model's natural
frequency, else its transition frequency) and the stiffness rig otherwise (default: the frequency
of the linear stiffness's largest loss angle, where the pipe works hardest).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, SimulationError
from ..model.suspension import Suspension

__all__ = ["equivalent_conductance"]


def _first_harmonic(samples: np.ndarray) -> complex:
    """The first Fourier coefficient of one period of samples (t = k T / N)."""
    N = samples.size
    return complex(np.sum(samples * np.exp(-2j * np.pi * np.arange(N) / N)) * 2.0 / N)


def _default_frequency(v: Suspension, rig: str) -> float:
    from ..model.linear import LinearModel

    lm = LinearModel.from_suspension(v)
    if rig == "mass":
        f = lm.natural_frequency or lm.transition_frequency
        if f:
            return float(f)
    grid = np.geomspace(1e-3, 1e3, 3001)
    k = lm.stiffness(grid) if rig == "stiffness" else lm.transmissibility(grid)
    return float(grid[np.argmax(np.abs(np.angle(k)))])


def equivalent_conductance(suspension: Suspension, amplitude: float, frequency: float | None = None,
                           *, options=None) -> list[dict]:
    """The equivalent linear conductance of every pipe of ``suspension`` at ``amplitude``.

    Parameters
    ----------
    suspension : Suspension
        One or several pipes (a closed spring has none: its row is all None).
    amplitude : float
        Excitation amplitude [m]: base (mass rig) or height (stiffness rig, no mass).
    frequency : float, optional
        [Hz]; default per pipe as in the module docstring.
    options : HarmonicOptions, optional

    Returns
    -------
    list of dict
        Per pipe: ``pipe``, ``rig``, ``frequency`` [Hz], ``amplitude`` [m], ``conductance``
        (|G_eq| [kg/(s Pa)]), ``phase_deg`` (of G_eq), ``linear_conductance`` (|G_lin|),
        ``linear_phase_deg``, ``ratio`` (|G_eq| / |G_lin| [-]) and ``pressure_amplitude`` (the first
        harmonic of P_s - P_r [Pa]).
    """
    from ..model.linear_general import signal_rows
    from ..model.linearize import linearize
    from ..solvers.harmonic import HarmonicOptions, harmonic_balance

    if not amplitude > 0:
        raise InputError(f"amplitude = {amplitude!r} m: must be > 0")
    if frequency is not None and not frequency > 0:
        raise InputError(f"frequency = {frequency!r} Hz: must be > 0")
    options = options or HarmonicOptions()
    rows = []
    for v in suspension.variants():
        rig = "mass" if v.mass is not None else "stiffness"
        row = {"pipe": v.name, "rig": rig, "frequency": None, "amplitude": float(amplitude), "conductance": None,
               "phase_deg": None, "linear_conductance": None, "linear_phase_deg": None, "ratio": None,
               "pressure_amplitude": None}
        if v.is_closed:
            rows.append(row)
            continue
        f = float(frequency) if frequency is not None else _default_frequency(v, rig)
        hb = harmonic_balance([v], [f], amplitude, rig=rig, options=options, samples=256)
        if not hb.converged[0]:
            raise SimulationError(f"pipe {v.name!r}: no periodic steady state by harmonic balance at "
                                  f"{f:.4g} Hz, amplitude {amplitude * 1e3:.4g} mm; reduce the amplitude")
        dp = _first_harmonic(hb.ps[0] - hb.pr[0])
        G = _first_harmonic(hb.mass_flow[0]) / dp
        sys = linearize(v, rig)
        C, D = signal_rows(v, sys, ("mass_flow", "ps", "pr"))
        s = 2j * math.pi * f
        X = np.linalg.solve(s * np.eye(sys.A.shape[0]) - sys.A, sys.B)[:, 0]
        H = C @ X + D
        G_lin = complex(H[0] / (H[1] - H[2]))
        row.update(frequency=f, conductance=abs(G), phase_deg=math.degrees(np.angle(G)),
                   linear_conductance=abs(G_lin), linear_phase_deg=math.degrees(np.angle(G_lin)),
                   ratio=abs(G) / abs(G_lin), pressure_amplitude=abs(dp))
        rows.append(row)
    return rows
