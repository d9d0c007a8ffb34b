"""Force elements beside the air spring, each modelled by a force law (:mod:`airspring.physics.force`).

They act along the spring's axis, between the same two points as the air spring (the stiffness
rig's force cell and its driven end; the mass rig's base and mass; the quarter car's body and
wheel), so the force the spring unit exerts is

``F = F_air + sum_e F_e(z, dz/dt, q_e)``

(:mod:`airspring.model.vehicle` for the signs: ``dz/dt`` > 0 in rebound; a damper's
``F_e = -F_d(dz/dt)`` opposes it). The elements of a suspension, in order: the damper
(``[damper]``: law ``"damper"`` or ``"damper_table"``), the stops (``[stops]``: ``"stops"``) and
the force elements of ``[spring.friction]`` and ``[spring.rubber]`` (any registered force law).
A law may own states (a friction force, a Maxwell branch's force); the model core holds them
after its other states, named ``"<slot>.<state>"`` (``"friction.F"``).

A network's further springs (:class:`~airspring.model.network.SpringChamber`) may carry their
own elements: each acts on its own spring, at that spring's height ``z_k`` and rate ``dz_k/dt``
(:meth:`airspring.model.rigs.Rig.spring_heights`), and adds to that spring's force ``F_k``; their
slots are prefixed by the chamber (``"FR.spring.damper"``, states ``"FR.spring.friction.F"``).

:func:`element_forces` is what the model core calls: the added force, its sparse gradient, the
states' rates and gradients, and the signals (``damper_force``, ``stop_force``,
``friction_force``...).
"""

from __future__ import annotations

import numpy as np

from ..physics.force import STOP_SMOOTHING, LinearDamper, Stops, TableDamper, damper_force, stop_force

__all__ = ["ForceElements", "STOP_SMOOTHING", "element_key", "element_laws", "spring_element_laws", "element_forces",
           "damper_force",
           "stop_force", "linear_elements"]


def element_laws(suspension) -> list[tuple[str, type, object]]:
    """``(slot, law class, element)`` of each force element of ``suspension``, in order."""
    out = []
    d = suspension.damper
    if d is not None:
        out.append(("damper", LinearDamper if d.is_linear else TableDamper, d))
    if suspension.stops is not None:
        out.append(("stops", Stops, suspension.stops))
    for f in getattr(suspension, "forces", ()):
        out.append((f.slot, f.law_class(), f))
    return out


def spring_element_laws(suspension) -> list[tuple[str, type, object, int, object]]:
    """``(slot, law class, element, spring, its suspension)`` of every force element of
    ``suspension``'s springs: the suspension's own (spring 0), then each further spring's
    (spring k of the network, its slots prefixed by its chamber's name,
    :meth:`~airspring.model.network.SpringChamber.elements_of`)."""
    out = [(slot, cls, el, 0, suspension) for slot, cls, el in element_laws(suspension)]
    if suspension.network is not None:
        for k, sp in enumerate(suspension.network.springs, 1):
            if sp.damper is None and sp.stops is None and not sp.forces:
                continue
            own = sp.elements_of(suspension)
            out += [(f"{sp.name}.{slot}", cls, el, k, own) for slot, cls, el in element_laws(own)]
    return out


def element_key(suspension) -> tuple:
    """What of the force elements must agree for designs to share a model: each element's slot,
    law class and spring."""
    return tuple((slot, cls, k) for slot, cls, _, k, _ in spring_element_laws(suspension))


class ForceElements:
    """The force elements of B designs of one structure (:func:`element_key`): one stacked law
    per element.

    Attributes
    ----------
    slots : list of str
        ``"damper"``, ``"stops"``, ``"friction"``, ``"rubber"`` (a further spring's prefixed by
        its chamber: ``"FR.spring.damper"``).
    laws : list of ForceLaw
        Each element's law, its parameters arrays (B,) (floats after :meth:`scalar`).
    springs : list of int
        The spring each element acts on (0 the first, k the network's further spring k).
    """

    def __init__(self, suspensions) -> None:
        per = [spring_element_laws(s) for s in suspensions]
        first = per[0]
        self.slots = [slot for slot, _, _, _, _ in first]
        self.springs = [k for _, _, _, k, _ in first]
        self.laws = [cls.stack([cls.from_element(p[i][2], p[i][4]) for p in per])
                     for i, (_, cls, _, _, _) in enumerate(first)]
        self.states: list[slice] = [slice(0, 0) for _ in self.laws]  # set by the model's layout

    @property
    def active(self) -> bool:
        return bool(self.laws)

    @property
    def uses_rate(self) -> bool:
        """True if an element's force or states depend on the extension velocity."""
        return any(law.uses_rate or law.state_names for law in self.laws)

    def law_of(self, cls):
        """The first element's law of class ``cls`` (exactly), or None."""
        return next((law for law in self.laws if type(law) is cls), None)

    def take(self, index) -> "ForceElements":
        new = object.__new__(ForceElements)
        new.slots, new.states, new.springs = self.slots, self.states, self.springs
        new.laws = [law.take(index) for law in self.laws]
        return new

    def scalar(self) -> "ForceElements":
        """This one-design part with float parameters."""
        from ..physics.force_law import first_design

        new = object.__new__(ForceElements)
        new.slots, new.states, new.springs = self.slots, self.states, self.springs
        new.laws = [first_design(law) for law in self.laws]
        return new


def _plus(g: dict, c, grad: dict) -> None:
    for k, v in grad.items():
        g[k] = g.get(k, 0.0) + c * v


def element_forces(elements: ForceElements, rig, ur, cols, e, edot, zs, further, r0: int, n: int, jacobian: bool,
                   rates: list, grads: list):
    """The force the elements add to each spring's air force, ``sum F_e`` [N] per spring, and its
    sparse gradient (columns: states, n the input, n + 1 the input's rate); the rates of the
    elements' states into ``rates`` (and their gradients into ``grads``); and the signals (of the
    first spring's elements).

    ``zs`` holds each spring's ``(z_k, {column: dz_k/d column})``; ``further`` the further
    springs' ``(z0_k, pattern_k)`` (:meth:`airspring.model.rigs.Rig.spring_height_rates`).
    Returns ``(forces, gradients, signals)``, the first two lists over the springs.
    """
    S = len(zs)
    zds = [(0.0, {})] * S
    if elements.uses_rate:
        zds = []
        for zd, dzd_dur, dzd_dedot in rig.spring_height_rates(ur, e, edot, further):
            gzd = {r0 + j: c for j, c in dzd_dur.items()}
            gzd[n + 1] = gzd.get(n + 1, 0.0) + dzd_dedot
            zds.append((zd, gzd))
    F = [0.0] * S
    g: list[dict] = [{} for _ in range(S)]
    sig: dict = {}
    for law, sl, k in zip(elements.laws, elements.states, elements.springs):
        z, gz = zs[k]
        zd, gzd = zds[k]
        idx = range(sl.start, sl.stop)
        q = tuple(cols[j] for j in idx)
        ev = law.force(z, zd, q)
        F[k] = F[k] + ev.force
        if k == 0:
            sig[law.signal] = sig.get(law.signal, 0.0) + law.signal_sign * ev.force
        if jacobian:
            _plus(g[k], ev.d_z, gz)
            if gzd:
                _plus(g[k], ev.d_zd, gzd)
            for j, c in zip(idx, ev.d_q):
                g[k][j] = g[k].get(j, 0.0) + c
        if not law.state_names:
            continue
        st = law.state_rates(z, zd, q)
        for c, j in enumerate(idx):
            rates[j] = st.rate[c]
            if jacobian:
                gj: dict = {}
                _plus(gj, st.d_z[c], gz)
                if gzd:
                    _plus(gj, st.d_zd[c], gzd)
                for i, d in zip(idx, st.d_q[c]):
                    gj[i] = gj.get(i, 0.0) + d
                grads[j] = gj
    return F, g, sig


def linear_elements(suspension, amplitude: float | None = None, frequency: float = 1.0):
    """``suspension`` with each force element whose law is not linear (:attr:`ForceLaw.linear`
    False: friction) in ``[spring.friction]``/``[spring.rubber]`` (and a network's further
    springs' ``forces``) replaced by a ``"kelvin_voigt"``
    element: the law's tangent at rest (``amplitude`` None: the small-amplitude limit) or its
    equivalent at ``amplitude`` [m] and ``frequency`` [Hz] (:meth:`ForceLaw.equivalent`). Returns
    ``(suspension, [(slot, law, k, c, linear law)])`` (the replaced elements). At zero amplitude the element is
    the law's :meth:`~airspring.physics.force_law.ForceLaw.tangent_element` (a Kelvin-Voigt element
    of its tangent, or a linear law that keeps its linear states: Berg's viscous branch)."""
    from dataclasses import replace

    new, done = _linear_forces(suspension, suspension.forces, amplitude, frequency, "")
    springs, changed = [], False
    for sp in (suspension.network.springs if suspension.network is not None else ()):
        forces, d = _linear_forces(sp.elements_of(suspension), sp.forces, amplitude, frequency, f"{sp.name}.")
        springs.append(replace(sp, forces=forces) if d else sp)
        done += d
        changed = changed or bool(d)
    if not done:
        return suspension, []
    out = suspension.replace(forces=new)
    if changed:
        out = out.replace(network=replace(suspension.network, springs=tuple(springs)))
    return out, done


def _linear_forces(suspension, forces, amplitude, frequency, prefix: str):
    """:func:`linear_elements` of the force elements ``forces`` acting on ``suspension``'s spring:
    ``(new forces, [(slot, law, k, c, linear law)])``, the slots prefixed by ``prefix``."""
    from .vehicle import ForceElement

    new, done = [], []
    for f in forces:
        cls = f.law_class()
        if cls.linear:
            new.append(f)
            continue
        law = cls.from_element(f, suspension)
        if amplitude is None:
            k, c = law.tangent()
            name, keys = law.tangent_element()
        else:
            k, c = law.equivalent(amplitude, frequency)
            name, keys = "kelvin_voigt", {"stiffness": max(k, 0.0), "damping": max(c, 0.0)}
        done.append((prefix + f.slot, f.law, k, c, name))
        new.append(ForceElement(f.slot, name, tuple(keys.items())))
    return tuple(new), done
