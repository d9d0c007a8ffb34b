"""The linear vehicle at its corners' equivalent pipe resistance (``airspring vehicle --equivalent N``).

The linear vehicle (:mod:`airspring.model.vehicle_linear`) takes each corner's flow law at its
zero-amplitude limit. Where the law's conductance depends on the amplitude (``pipe``: turbulent
friction and minor losses, :attr:`~airspring.physics.flow.FlowLaw.amplitude_dependent`), this
replaces each such corner's pipe by the laminar pipe (law ``laminar``, the same inertance setting)
that has the **same inertance and k times the resistance**, k the ratio of the pipe's equivalent
resistance at the corner's travel to its linear one:

    k = Re(1/G_eq(A, f)) / Re(1/G_lin(f))                                     [-]

``G_eq``, ``G_lin`` [kg/(s Pa)] the pipe's equivalent and linear conductance on the stiffness rig
driven at the spring's travel ``A sin(2 pi f t)``
(:func:`airspring.analysis.conductance.equivalent_linearization`; with inertance ``1/G = R + j w L``,
so the resistance is the real part). Poiseuille's resistance goes as ``l / D^4`` and the air
column's inertance as ``l / D^2``, so the pipe of diameter ``D / sqrt(k)`` and length ``l / k`` has
the inertance of ``(D, l)`` and k times its laminar resistance (the ``laminar`` law of ``(D, l)``
is the ``pipe`` law's zero-amplitude limit: the same linear vehicle).

The travel: where the corner takes part in air-column modes inside Wk's band
(:func:`airspring.diagnostics.linear_notes.air_column_modes`), ``f`` their mean frequency and
``sigma`` the corner's travel r.m.s. within 20 % of them (from the linear run's PSD); otherwise
``f`` the frequency of the corner's largest loss angle and ``sigma`` its whole travel r.m.s. The
sine amplitude is ``A = (3 pi / 8) sqrt(8 / pi) sigma = 1.880 sigma``: the amplitude at which the
describing function of a quadratic loss, ``8 A / (3 pi)``, equals its Gaussian equivalent gain
``sqrt(8 / pi) sigma`` (T. K. Caughey, J. Acoust. Soc. Am. 35 (1963) 1706; A. Gelb and W. E. Vander
Velde, *Multiple-input describing functions*, 1968, ch. 2). The run is repeated with the new
corners, their travel taken again (``iterations`` times; k always from the original pipe).

A corner whose pipe is given by ``restriction`` (an orifice) or names no diameter and length is
refused with the reason; corners with amplitude-independent laws are left as they are.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import replace

import numpy as np

from ..errors import InputError

__all__ = ["equivalent_vehicle", "GAUSSIAN_SINE_AMPLITUDE", "AROUND"]

#: ``A / sigma`` [-]: the sine amplitude whose quadratic-loss describing function equals the
#: Gaussian equivalent gain of r.m.s. sigma, ``(3 pi / 8) sqrt(8 / pi)``.
GAUSSIAN_SINE_AMPLITUDE = (3 * math.pi / 8) * math.sqrt(8 / math.pi)
#: The air-column band: within this share of the modes' frequencies [-].
AROUND = 0.2


def _resistance_ratio(suspension, amplitude: float, frequency: float) -> tuple[float, dict]:
    """``(k, row)``: ``Re(1/G_eq)/Re(1/G_lin)`` of the corner's pipe at travel amplitude [m] and
    frequency [Hz] (:func:`~airspring.analysis.conductance.equivalent_linearization`'s row)."""
    from .conductance import equivalent_linearization

    row = equivalent_linearization(suspension, amplitude, frequency)[0]
    g = row["conductance"] * cmath.exp(1j * math.radians(row["phase_deg"]))
    gl = row["linear_conductance"] * cmath.exp(1j * math.radians(row["linear_phase_deg"]))
    k = (1 / g).real / (1 / gl).real
    if not (math.isfinite(k) and k > 0):
        raise InputError(f"pipe {suspension.name!r}: equivalent resistance ratio {k!r} at {amplitude * 1e3:.4g} mm, "
                         f"{frequency:.4g} Hz: must be a finite number > 0")
    return k, row


def _laminar_pipe(pipe, k: float):
    """The laminar pipe of ``pipe``'s inertance and k times its resistance: ``(D/sqrt(k), l/k)``."""
    from ..model.components import Pipe

    keys = {"inertance": float(dict(pipe.parameters).get("inertance", 0.0))}
    return Pipe(pipe.name, diameter=pipe.diameter / math.sqrt(k), length=pipe.length / k, law="laminar",
                parameters=keys)


def equivalent_vehicle(vehicle, run, modes) -> tuple[object, list]:
    """``(vehicle, rows)``: ``vehicle`` with each amplitude-dependent corner's pipe replaced by
    its equivalent laminar pipe at the travel of the linear ``run`` (and its ``modes``) (module
    docstring); per replaced corner a row ``corner``, ``frequency`` [Hz], ``travel_rms`` [m] (the
    sigma used), ``amplitude`` [m], ``resistance_ratio`` k [-], ``conductance_ratio``
    (``|G_eq|/|G_lin|``) [-]."""
    from ..diagnostics.linear_notes import air_column_modes
    from .conductance import default_frequency

    hits, lossy = air_column_modes(vehicle, modes)
    corners, rows = [], []
    for c in vehicle.corners:
        if c.name not in lossy:
            corners.append(c)
            continue
        pipe = c.suspension.pipe
        if pipe.diameter is None or pipe.length is None or pipe.restriction is not None:
            raise InputError(f"vehicle.corners.{c.name}: pipe {pipe.name!r} (law {pipe.law!r}) has no diameter and "
                             "length: the equivalent linearization needs them (an orifice or a restriction is not "
                             "supported); run the march (--march) instead")
        mine = [m for m in hits if any(g.startswith("spring ") and c.name in g[7:].split("+") and w > 0
                                       for g, w in m.participation.items())]
        g = run._psd("travel", c.name)
        if mine:
            f = float(np.mean([m.frequency for m in mine]))
            lo, hi = min(m.frequency for m in mine) * (1 - AROUND), max(m.frequency for m in mine) * (1 + AROUND)
            sigma = math.sqrt(float(np.trapezoid(np.where((run.f >= lo) & (run.f <= hi), g, 0.0), run.f)))
        else:
            from ..model.linear_quarter_car import air_spring_only

            f = default_frequency(air_spring_only(c.suspension).without_mass())
            sigma = math.sqrt(float(np.trapezoid(g, run.f)))
        amplitude = GAUSSIAN_SINE_AMPLITUDE * sigma
        if not amplitude > 0:  # no travel: the zero-amplitude limit is the answer
            corners.append(c)
            continue
        k, row = _resistance_ratio(c.suspension, amplitude, f)
        corners.append(replace(c, suspension=c.suspension.replace(pipes=(_laminar_pipe(pipe, k),))))
        rows.append({"corner": c.name, "frequency": f, "travel_rms": sigma, "amplitude": amplitude,
                     "resistance_ratio": k, "conductance_ratio": row["ratio"]})
    return replace(vehicle, corners=tuple(corners)), rows
