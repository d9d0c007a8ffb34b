"""Where a run leaves the model's validity: pipe-flow regime and the spring's stroke.

The paper's pipe law assumes laminar (Re < 2300), slow (Ma < 0.3) flow and never checks it
(MODEL_NOTES 4); airspring computes both along every run where the pipe's diameter is known, and
checks the spring height against its stroke.
"""

from __future__ import annotations

import numpy as np

from ..physics.flow import INCOMPRESSIBLE_MACH_LIMIT, LAMINAR_REYNOLDS_LIMIT, mach_number, reynolds_number

__all__ = ["flow_numbers", "validity_notes"]


def flow_numbers(suspension, mass_flow, ps, pr):
    """Reynolds and Mach numbers of the pipe flow ``mass_flow`` [kg/s] between absolute pressures
    ``ps``, ``pr`` [Pa]; ``(None, None)`` when the pipe's diameter is unknown (or no pipe)."""
    pipe = suspension.pipe
    if pipe is None or pipe.diameter is None:
        return None, None
    gas = suspension.gas
    re = reynolds_number(mass_flow, pipe.diameter, gas.mu)
    ma = mach_number(mass_flow, pipe.diameter, 0.5 * (ps + pr), gas.RT, gas.gamma)
    return re, ma


def validity_notes(name: str, spring, z, reynolds=None, mach=None) -> list[str]:
    """Notes where a run leaves the model's validity: laminar (Re <= 2300) and slow (Ma <= 0.3)
    pipe flow (MODEL_NOTES 4), and the spring's stroke."""
    notes = []
    if reynolds is not None and np.size(reynolds):
        re_max = float(np.nanmax(reynolds))
        if re_max > LAMINAR_REYNOLDS_LIMIT:
            notes.append(f"pipe flow leaves the laminar model: Reynolds number up to {re_max:.0f} "
                         f"(> {LAMINAR_REYNOLDS_LIMIT:.0f}) in run {name!r}")
    if mach is not None and np.size(mach):
        ma_max = float(np.nanmax(mach))
        if ma_max > INCOMPRESSIBLE_MACH_LIMIT:
            notes.append(f"pipe flow leaves the incompressible model: Mach number up to {ma_max:.3f} "
                         f"(> {INCOMPRESSIBLE_MACH_LIMIT}) in run {name!r}")
    lo, hi = spring.stroke
    zmin, zmax = float(np.min(z)), float(np.max(z))
    if zmin < lo or zmax > hi:
        notes.append(f"spring height leaves the stroke: z from {zmin * 1e3:.2f} mm to {zmax * 1e3:.2f} mm, "
                     f"stroke is [{lo * 1e3:.1f} mm, {hi * 1e3:.1f} mm] in run {name!r}")
    return notes
