"""Evaluating candidate designs: the objective and constraints of a spec at many (V_s, V_r) at once,
vectorised over masses x volumes x pipes x frequencies with the closed forms of
:mod:`airspring.model.linear` (|X/Y|_tr, eq. 40; the ideal-switching envelope; the road's
Wk-weighted a_w, :mod:`airspring.signals.comfort`, :mod:`airspring.signals.road`).

The closed forms hold for chamber laws that are functions of the density (isothermal, polytropic,
adiabatic). Each catalogue pipe enters them through its own flow law, linearized at the static
pressure of each mass: ``W = n R T G(s) / V_r`` with the law's small-signal conductance ``G(s)``
(:func:`airspring.model.linear.conductance_response`), i.e. eq. (24)'s ``W = n gamma C_r P / V_r``
with the equivalent ``C_r = G(s) / (gamma rho)`` (rho the static density). For the paper's eq. (13)
this is its C_r exactly; a law without states (``laminar``, ``pipe`` or ``orifice`` without
inertance) has a constant G; a pipe's air column (``inertance = true``) has
``G(s) = 1 / (R + s l / A_p)``, so W depends on the frequency and the transmissibility keeps the
Helmholtz mode. K = k(0) and K_S = k(infinity) do not depend on the pipe. For chamber laws with
states (heat transfer), or a flow law whose linearization is not a function of the pressure
difference, every design point is the linear model of
:meth:`airspring.model.linear.LinearModel.from_suspension` instead (the core's linearization),
with ``K = k(0)`` and ``K_S = k(infinity)`` in eqs. (31), (39) and (40): the same objective, point
by point (slower: one linearization per mass, volume pair and pipe)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..physics.chambers import chamber_index
from ..model.closed_forms import stiffness_ratio
from ..model.linear import (closed_forms_apply, conductance_response, stiffness_terms, transition_frequency,
                            transmissibility, transmissibility_at_transition)
from ..model.suspension import Suspension
from .spec import DesignSpec

__all__ = ["Evaluator", "lexicographic_best", "paper_laws", "closed_forms", "REASONS", "LIMIT_RTOL"]

#: Infeasibility reasons (bits of :attr:`DesignResult.grid_reasons`).
REASONS = {1: "K <= 0 (unstable) at some mass", 2: "V_s vanishes inside the stroke (V_s(min_height) <= 0)",
           4: "f_tr below its lower limit at some mass", 8: "f_tr above its upper limit at some mass"}
#: Largest number of array elements (masses x volumes x pipes x frequencies) evaluated at once.
_CHUNK_ELEMENTS = 2_000_000
#: Relative tolerance of the limits (a value on a limit is inside).
LIMIT_RTOL = 1e-9


def paper_laws(spec: DesignSpec) -> bool:
    """Whether the spec's laws are the paper's (eq. 13 flow in every pipe of the catalogue; an
    isothermal or polytropic gas), as the laws declare it (their ``paper_law``): the closed forms
    are then the paper's own."""
    from ..physics.chambers import chamber_law

    return chamber_law(spec.base.gas.thermal).paper_law and all(p.flow_law_class().paper_law for p in spec.pipes)


def closed_forms(spec: DesignSpec) -> bool:
    """Whether the vectorised closed forms hold for the spec's laws: a chamber law that is a
    function of the density (no states), and every catalogue pipe's flow law linear in the
    pressure difference at rest (its conductance G(s), any law of the registry, with or without
    inertance)."""
    base = spec.base
    # the chamber law alone: the closed spring (a valve into the reservoir would need one)
    if not closed_forms_apply(Suspension(spring=base.spring, gas=base.gas, load=base.load)):
        return False
    if not all(p.flow_law_class().linear_conductance for p in spec.pipes):
        return False
    try:
        for p in spec.pipes:
            conductance_response(p, base.gas, base.static_pressure, np.array([0.0, 1j]))
    except InputError:
        return False
    return True


class Evaluator:
    """The objective and constraints of a spec at many (V_s, V_r) at once.

    Arrays are laid out ``[mass, volume, pipe or pair, frequency]``; every equation comes from
    :mod:`airspring.model.linear`.
    """

    def __init__(self, spec: DesignSpec):
        self.spec = spec
        gas = spec.base.gas
        self.M = np.asarray(spec.masses, float)
        self.pg = spec.gauge_pressures()
        self.P = self.pg + gas.atmospheric_pressure
        self.cr = np.asarray(spec.restrictions, float)
        self.general = not closed_forms(spec)
        self._models: dict = {}
        self._conductances: dict = {}
        if not self.general:
            self.n = np.array([chamber_index(gas, float(P)) for P in self.P])
            # static density [kg/m^3] of each mass's pressure: the equivalent C_r = G / (gamma rho)
            from ..physics.chambers import chamber_law

            self.rho = np.array([chamber_law(gas.thermal).from_gas(gas, float(P)).mass(float(P), 1.0)
                                 for P in self.P])
            # pipes whose W does not depend on the frequency (flow laws without states)
            self.steady = all(not p.flow_law_class().state_names for p in spec.pipes)
        self.fe = spec.objective.envelope_frequency
        self.road = spec.objective.kind == "road"
        self.fr = self.wr = None
        if self.road:
            self._road_grid()

    # -- closed forms -------------------------------------------------------------------------
    def terms(self, Vs, Vr, restriction=0.0):
        """Stiffness terms, eqs. (25)-(29), broadcast: masses along axis 0 (the volumes and
        ``restriction`` carry a leading axis of length 1 for them). For laws beyond the paper's:
        ``K_AS`` and ``K_VS = K_S - K_AS`` (the closed spring's volume term, K_S = k(infinity)),
        shapes [mass, volume] (no restriction)."""
        sp, gas = self.spec.base.spring, self.spec.base.gas
        if self.general:
            _, K_S = self._general_stiffness(Vs, Vr)
            K_AS = -self.pg[:, None] * sp.area_slope + 0.0 * K_S
            return {"K_AS": K_AS, "K_VS": K_S - K_AS}
        shape = (-1,) + (1,) * (max(np.ndim(Vs), np.ndim(Vr), np.ndim(restriction)) - 1)
        return stiffness_terms(self.pg.reshape(shape), self.P.reshape(shape), sp.area, sp.area_slope,
                               Vs, sp.volume_slope, Vr, restriction, self.n.reshape(shape), gas.gamma)

    def restriction(self, f=None) -> np.ndarray:
        """The catalogue's equivalent C_r [m^3/(Pa s)] of eq. (24)'s W, ``G(s) / (gamma rho)`` at each
        mass's static pressure, shape [mass, pipe, frequency]: real with one frequency for flow laws
        without states (then ``f`` is not needed), complex at ``s = 2 pi j f`` (``f`` [Hz]) for
        laws with states (a pipe's air column). For the paper's eq. (13): its C_r."""
        gas = self.spec.base.gas
        f = np.zeros(1) if self.steady or f is None else np.asarray(f, float)
        key = f.tobytes()
        if key not in self._conductances:
            s = 2j * np.pi * f
            G = np.array([[conductance_response(p, gas, float(P), s) for p in self.spec.pipes] for P in self.P])
            cr = G / (gas.gamma * self.rho[:, None, None])
            self._conductances[key] = cr.real if self.steady else cr
        return self._conductances[key]

    # -- any laws: one linear model per point ---------------------------------------------------
    def model(self, Vs: float, Vr: float, mass: int, pipe: int):
        """The linear model of mass ``mass`` and catalogue pipe ``pipe`` (indices) at the volumes
        [m^3] (cached); None where it is unstable (K <= 0)."""
        key = (float(Vs), float(Vr), int(mass), int(pipe))
        if key not in self._models:
            from ..errors import InputError
            from ..model.linear import LinearModel

            s = self.spec.suspension(Vs, Vr, float(self.M[mass]), pipes=(self.spec.pipes[pipe],))
            try:
                self._models[key] = LinearModel.from_suspension(s)
            except InputError:
                self._models[key] = None
        return self._models[key]

    def _general_stiffness(self, Vs, Vr):
        """K, K_S [N/m], shapes [mass, volume], from the linear models (first pipe: k(0) and
        k(infinity) do not depend on the pipe)."""
        Vs, Vr = np.ravel(Vs), np.ravel(Vr)
        K = np.full((self.M.size, Vs.size), np.nan)
        K_S = np.full_like(K, np.nan)
        for i in range(self.M.size):
            for j in range(Vs.size):
                lm = self.model(Vs[j], Vr[j], i, 0)
                if lm is not None:
                    K[i, j], K_S[i, j] = lm.K, lm.K_S
        return K, K_S

    def transition(self, Vs, Vr):
        """theta [-], f_tr [Hz], |X/Y|_tr [-], K [N/m], K_S [N/m], shapes [mass, volume]."""
        if self.general:
            K, K_S = self._general_stiffness(Vs, Vr)
            t = {"K": K, "K_S": K_S}
        else:
            t = self.terms(np.asarray(Vs, float)[None, :], np.asarray(Vr, float)[None, :])
        with np.errstate(invalid="ignore", divide="ignore"):
            theta = stiffness_ratio(t["K_S"], t["K"])                              # eq. (31)
            omega_s = np.sqrt(t["K_S"] / self.M[:, None])
            f_tr = transition_frequency(omega_s, theta) / (2 * math.pi)            # eq. (39)
            T_tr = transmissibility_at_transition(theta)                            # eq. (40)
        return theta, f_tr, T_tr, t["K"], t["K_S"]

    def _transmissibility(self, Vs, Vr, f, pipes):
        """Complex X/Y, eq. (30), shape [mass, volume, pipe, frequency], for catalogue pipes ``pipes``."""
        if self.general:
            Vs, Vr, pipes = np.ravel(Vs), np.ravel(Vr), np.ravel(np.asarray(pipes, int))
            T = np.full((self.M.size, Vs.size, pipes.size, np.size(f)), np.nan + 0j)
            for i in range(self.M.size):
                for j in range(Vs.size):
                    for k, p in enumerate(pipes):
                        lm = self.model(Vs[j], Vr[j], i, p)
                        if lm is not None:
                            T[i, j, k] = lm.transmissibility(f)
            return T
        cr = self.restriction(f)[:, None, np.asarray(pipes, int), :]
        t = self.terms(np.asarray(Vs, float)[None, :, None, None], np.asarray(Vr, float)[None, :, None, None], cr)
        s = 2j * np.pi * np.asarray(f, float)
        M = self.M.reshape(-1, 1, 1, 1)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return transmissibility(s, M, t["K_AS"], t["K_VS"], t["K_VSR"], t["W"])

    def _road_grid(self) -> None:
        """Frequencies [Hz] and weights ``|W_k|^2 (2 pi f)^4 S_y`` of the a_w integral."""
        from ..signals.comfort import wk_response
        from ..signals.road import N_MAX, N_MIN, RoadExcitation

        obj = self.spec.objective
        road = RoadExcitation(obj.road_class, obj.speed, duration=1.0)
        lo, hi = N_MIN * obj.speed * (1 + 1e-12), N_MAX * obj.speed * (1 - 1e-12)
        # the resonances lie between f = sqrt(K/M)/2pi and f_s = sqrt(K_S/M)/2pi for every C_r;
        # both are monotonic in the volumes, so the corners of the box bound them
        corners = np.array([(a, b) for a in self.spec.spring_volume for b in self.spec.reservoir_volume])
        _, _, _, K, K_S = self.transition(corners[:, 0], corners[:, 1])
        with np.errstate(invalid="ignore"):
            f_all = np.sqrt(np.r_[K.ravel(), K_S.ravel()] / np.r_[np.repeat(self.M, 4), np.repeat(self.M, 4)])
        f_all = f_all[np.isfinite(f_all)] / (2 * math.pi)
        n_bg = max(obj.road_points // 4, 8)
        parts = [np.geomspace(lo, hi, n_bg)]
        if f_all.size:
            a, b = max(lo, f_all.min() / 1.25), min(hi, f_all.max() * 1.25)
            if a < b:
                parts.append(np.geomspace(a, b, obj.road_points - n_bg))
        f = np.unique(np.concatenate(parts))
        self.fr = f
        self.wr = np.abs(wk_response(f)) ** 2 * (2 * np.pi * f) ** 4 * road.psd_time(f)

    def _aw(self, Vs, Vr, pipes):
        """Wk-weighted r.m.s. acceleration a_w [m/s^2] on the road, shape [mass, volume, pipe]:
        ``sqrt(int |W_k|^2 (2 pi f)^4 |T|^2 S_y df)`` by the trapezoidal rule on :attr:`fr`."""
        T = self._transmissibility(Vs, Vr, self.fr, pipes)
        return np.sqrt(np.trapezoid(self.wr * np.abs(T) ** 2, self.fr, axis=-1))

    # -- objective and constraints ---------------------------------------------------------------
    def feasibility(self, Vs, Vr, K, f_tr) -> np.ndarray:
        """Bit mask of :data:`REASONS` per volume (0: feasible)."""
        vmin = self.spec.spring_volume_floor
        Vs = np.asarray(Vs, float)
        reasons = np.zeros(Vs.shape, np.int64)
        with np.errstate(invalid="ignore"):
            reasons |= np.where(np.any(~(K > 0), axis=0), 1, 0)
            if vmin is not None:
                reasons |= np.where(Vs - vmin <= 0, 2, 0)
            lim = self.spec.transition_frequency
            if lim is not None:
                bad = ~np.isfinite(f_tr)
                reasons |= np.where(np.any(bad | (f_tr < lim[0] * (1 - LIMIT_RTOL)), axis=0), 4, 0)
                reasons |= np.where(np.any(bad | (f_tr > lim[1] * (1 + LIMIT_RTOL)), axis=0), 8, 0)
        return reasons

    def violation(self, Vs, Vr, K, f_tr) -> np.ndarray:
        """A relative measure of how far each volume is outside the constraints (0: inside)."""
        vmin = self.spec.spring_volume_floor
        v = np.zeros(np.shape(Vs))
        with np.errstate(invalid="ignore"):
            v += np.where(np.any(~(K > 0), axis=0), 1.0, 0.0)
            if vmin is not None:
                v += np.maximum(0.0, 1.0 - np.asarray(Vs) / vmin) + np.where(np.asarray(Vs) <= vmin, 1e-3, 0.0)
            lim = self.spec.transition_frequency
            if lim is not None:
                f = np.where(np.isfinite(f_tr), f_tr, 0.0)
                v += np.max(np.maximum(0.0, lim[0] * (1 - LIMIT_RTOL) / f.clip(1e-300) - 1.0), axis=0)
                v += np.max(np.maximum(0.0, f / (lim[1] * (1 + LIMIT_RTOL)) - 1.0), axis=0)
        return v

    def evaluate(self, Vs, Vr, pipes=None, pairs=None) -> dict:
        """Everything at volumes ``Vs``, ``Vr`` [m^3] (1-D, same length).

        ``pipes``: indices into the catalogue (default all); ``pairs``: (a, b) positions into
        ``pipes`` (default all a < b). Returns ``theta, f_tr, T_tr, K, K_S`` [mass, volume],
        ``reasons`` [volume], ``envelope`` [mass, volume, pair] (RMS), ``aw`` [mass, volume, pipe]
        (road), ``primary``, ``secondary`` [volume, pair].
        """
        Vs, Vr = np.atleast_1d(np.asarray(Vs, float)), np.atleast_1d(np.asarray(Vr, float))
        pipes = np.arange(len(self.cr)) if pipes is None else np.asarray(pipes, int)
        if pairs is None:
            pairs = [(a, b) for a in range(len(pipes)) for b in range(a + 1, len(pipes))]
        pa, pb = np.array([p[0] for p in pairs], int), np.array([p[1] for p in pairs], int)
        theta, f_tr, T_tr, K, K_S = self.transition(Vs, Vr)
        reasons = self.feasibility(Vs, Vr, K, f_tr)
        nm, nv, npp = self.M.size, Vs.size, pipes.size
        envelope = np.empty((nm, nv, len(pairs)))
        aw = np.empty((nm, nv, npp)) if self.road else None
        nf = self.fe.size + (self.fr.size if self.road else 0)
        chunk = max(1, _CHUNK_ELEMENTS // (nm * npp * nf))
        lnf = np.log(self.fe)
        for start in range(0, nv, chunk):
            sl = slice(start, min(nv, start + chunk))
            mag = np.abs(self._transmissibility(Vs[sl], Vr[sl], self.fe, pipes))
            env = np.minimum(mag[:, :, pa, :], mag[:, :, pb, :])
            envelope[:, sl] = np.sqrt(np.trapezoid(env**2, lnf, axis=-1) / (lnf[-1] - lnf[0]))
            if self.road:
                aw[:, sl] = self._aw(Vs[sl], Vr[sl], pipes)
        ok = reasons == 0
        with np.errstate(invalid="ignore"):
            if self.road:
                per_mass = np.minimum(aw[:, :, pa], aw[:, :, pb])
                primary = np.max(per_mass, axis=0)
            else:
                primary = np.repeat(np.max(T_tr, axis=0)[:, None], len(pairs), axis=1)
            secondary = np.max(envelope, axis=0)
        primary = np.where(ok[:, None], primary, np.nan)
        secondary = np.where(ok[:, None], secondary, np.nan)
        return {"theta": theta, "f_tr": f_tr, "T_tr": T_tr, "K": K, "K_S": K_S, "reasons": reasons,
                "envelope": envelope, "aw": aw, "primary": primary, "secondary": secondary,
                "pipes": pipes, "pairs": pairs}

    def primary(self, Vs: float, Vr: float, pair: tuple[int, int]) -> tuple[float, float]:
        """(objective, violation) of one design with one pair (catalogue indices)."""
        theta, f_tr, T_tr, K, K_S = self.transition(np.array([Vs]), np.array([Vr]))
        viol = float(self.violation(np.array([Vs]), np.array([Vr]), K, f_tr)[0])
        if not self.road:
            return float(np.max(T_tr)), viol
        aw = self._aw(np.array([Vs]), np.array([Vr]), list(pair))[:, 0, :]
        value = float(np.max(np.min(aw, axis=1)))
        return (value if math.isfinite(value) else math.inf), viol


def lexicographic_best(primary: np.ndarray, secondary: np.ndarray) -> tuple[int, int]:
    """(volume, pair) index of the smallest primary; near-ties (1e-12 relative) by the secondary."""
    best = np.nanmin(primary)
    tie = np.isfinite(primary) & (primary <= best + 1e-12 * abs(best))
    sec = np.where(tie, np.where(np.isfinite(secondary), secondary, np.inf), np.inf)
    k = int(np.argmin(sec)) if np.isfinite(sec).any() else int(np.argmax(tie))
    return np.unravel_index(k, primary.shape)
