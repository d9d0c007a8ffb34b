"""The springs of the model core: their heights, laws and unit forces, and the rig's rates under them.

Part of :meth:`airspring.model.core.Model.evaluate` (its equations, in one place):

* each spring k of the network (the first, k = 0, then the further springs in chamber order) has
  its height ``z_k`` from the rig (:meth:`airspring.model.rigs.Rig.spring_heights`: the first
  spring's by the rig, the others ``z0_k + pattern_k (z - z0)``, or each by its own states on the
  ports rig) and its laws ``A_k(z_k)``, ``V_k(z_k)`` (:class:`airspring.model.geometry.Geometry`);
* its unit force ``F_k = (P_k - p_atm) A_k(z_k) + sum_e F_e(z_k, dz_k/dt, q_e)``: the gauge
  pressure on its area (docs/theory.md section 1) and the force elements attached to it
  (:func:`airspring.model.force_elements.element_forces`);
* the rig's states move under the generalized force ``F = sum_k pattern_k F_k`` (virtual work;
  ``pattern_0 = 1``), or, on a rig with :attr:`~airspring.model.rigs.Rig.per_spring`, under each
  ``F_k`` (the ports rig: ``dw_k/dt = F_k``).

Gradients are sparse ``{column: value}``, column n the input e and n + 1 its rate.
"""

from __future__ import annotations

from .force_elements import element_forces

__all__ = ["spring_units", "unit_forces"]


def _comb(*terms) -> dict:
    out: dict = {}
    for c, g in terms:
        for k, v in g.items():
            out[k] = out.get(k, 0.0) + c * v
    return out


def _further(parts) -> list:
    return [(g.z0, pk) for g, pk in zip(parts.spring_geometries, parts.pattern)]


def spring_units(parts, ur, e, r0: int, n: int) -> list:
    """Each spring's ``(z_k, gz_k, A_k, dA_k/dz_k, V_k, dV_k/dz_k)``: its height [m] and the
    height's gradient, its area [m^2] and volume [m^3] and their slopes."""
    out = []
    for k, (z, dur, de) in enumerate(parts.rig.spring_heights(ur, e, _further(parts))):
        gz = {r0 + j: c for j, c in dur.items()}
        gz[n] = de
        geo = parts.geometry if k == 0 else parts.spring_geometries[k - 1]
        A, dA, V, dV = geo.evaluate(z)
        out.append((z, gz, A, dA, V, dV))
    return out


def unit_forces(parts, units, P, gP, ur, cols, e, edot, r0: int, n: int, jacobian: bool, rates: list,
                grads: list):
    """The springs' unit forces and the rig's rates (into ``rates`` and ``grads``, with the force
    elements' states).

    Returns ``(F, F_air, gF, signals)``: the force the rig reports [N] (the generalized
    force; the first spring's on a per-spring rig), its air part and its gradient (None without
    ``jacobian``), and the signals of the first spring's elements (and on a per-spring rig each
    spring's unit force ``F_k`` as ``"F_0"``, ``"F_1"``...).
    """
    p_atm = parts.p_atm
    S = len(units)
    per = parts.rig.per_spring
    pattern = [1.0] + list(parts.pattern)
    airs, gairs = [], []
    for k, (z, gz, A, dA, V, dV) in enumerate(units):
        airs.append((P[k] - p_atm) * A)
        if jacobian:
            gairs.append(_comb((A, gP[k]), ((P[k] - p_atm) * dA, gz)))
    esig: dict = {}
    if parts.elements.active:
        dF, gdF, esig = element_forces(parts.elements, parts.rig, ur, cols, e, edot,
                                       [(u[0], u[1]) for u in units], _further(parts), r0, n, jacobian, rates, grads)
    else:
        dF, gdF = [0.0] * S, [{} for _ in range(S)]
    if per:
        Fs = [airs[k] + dF[k] for k in range(S)]
        gFs = [_comb((1.0, gairs[k]), (1.0, gdF[k])) for k in range(S)] if jacobian else None
        F, F_air, gF = Fs[0], airs[0], (gFs[0] if jacobian else None)
        esig = {**esig, **{f"F_{k}": Fs[k] for k in range(S)}}  # each spring's unit force [N]
        rr, dr_dur, dr_dF, dr_de, dr_ded = parts.rig.rates(ur, e, Fs, edot)
    else:  # the generalized force: F = sum_k pattern_k F_k, the air forces first (as before networks)
        F_air = airs[0]
        gF = gairs[0] if jacobian else None
        for k in range(1, S):
            F_air = F_air + pattern[k] * airs[k]
            if jacobian:
                gF = _comb((1.0, gF), (pattern[k], gairs[k]))
        F = F_air
        if parts.elements.active:
            F = F_air + sum((pattern[k] * dF[k] for k in range(1, S)), dF[0])
            if jacobian:
                gF = _comb((1.0, gF), *((pattern[k], gdF[k]) for k in range(S)))
        rr, dr_dur, dr_dF, dr_de, dr_ded = parts.rig.rates(ur, e, F, edot)
    for i in range(len(rr)):
        rates[r0 + i] = rr[i]
        if jacobian:
            g = (_comb(*((c, gFs[k]) for k, c in dr_dF[i].items())) if per else _comb((dr_dF[i], gF)))
            for j, c in dr_dur[i].items():
                g[r0 + j] = g.get(r0 + j, 0.0) + c
            for j, c in ((n, dr_de[i]), (n + 1, dr_ded[i])):
                g[j] = g.get(j, 0.0) + c
            grads[r0 + i] = g
    return F, F_air, gF, esig
