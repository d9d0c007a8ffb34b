"""Where a run leaves the model's validity: pipe-flow regime and the spring's stroke.

The paper's pipe law assumes laminar (Re < 2300), slow (Ma < 0.3) flow and never checks it
(docs/theory.md section 4); airspring computes both along every run where the pipe's diameter is known, and
checks the spring height against its stroke.

Every run also has a :class:`Regime` (:func:`regime`): the peak Reynolds and Mach numbers of the
pipe flow, the time fraction choked (a pipe: isothermal choking, Ma >= 1/sqrt(gamma); an
orifice: P_down/P_up <= b), and the pipe's Helmholtz frequency against the excitation band. When
a law's assumption fails, the note says which law to use. Each law declares what it assumes and
what to advise (:attr:`FlowLaw.assumptions <airspring.physics.flow.FlowLaw.assumptions>`,
``advice``, ``helmholtz_advice``, ``inertance_of``, ``choked_fraction``;
:attr:`ChamberLaw.omega_tau_range <airspring.physics.chambers.ChamberLaw.omega_tau_range>`,
``thermal_advice``, ``fast_index``, ``models_heat_exchange``), and this module loops over those
declarations, naming no law: ``Re 1.1e4 > 2300`` on a laminar law: ``use law = "pipe"``; the air
column resonating inside the band on a law without inertance: ``set inertance = true``; chambers
whose thermal time constant tau puts ``w tau`` outside their law's range inside the band:
``use thermal = "heat_transfer"``. A law that models the regime raises no note for it; its
regime is reported.

A linear result of a pipe whose flow law's conductance depends on the amplitude (``pipe``,
``orifice``: :attr:`~airspring.physics.flow.FlowLaw.amplitude_dependent`) carries a
``small_amplitude_limit`` note (:func:`small_amplitude_notes`): it is the zero-amplitude limit; a
text output starts with ``NOTE:`` for it (:data:`NOTE_KINDS`).

A finding is a :class:`ValidityNote` (its kind, the worst value, the limit, and where: the run and
the time or frequency of the worst value). Notes of many runs or points are gathered per run and
kind (:func:`gather`, what a result carries) or per kind alone (:func:`gather` with
``by_run=False``, what is issued as one :class:`~airspring.errors.ValidityWarning` a kind,
:func:`warn`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ValidityWarning
from ..physics.chambers import chamber_law
from ..physics.flow import FlowLaw, flow_law, mach_number, reynolds_number
from .out_of_range import out_of_range, reraise_out_of_range  # noqa: F401  (public here too)

__all__ = ["ValidityNote", "KINDS", "Regime", "regime", "merge_regimes", "helmholtz_frequency", "flow_numbers",
           "validity_notes", "pipe_flow_numbers", "helmholtz_notes", "thermal_notes", "band_notes", "response_thermal_notes", "thermal_time_constants", "gather", "warn", "warning_lines", "notes_to_dicts", "out_of_range",
           "reraise_out_of_range"]

#: Kinds of notes, in the order they are reported.
KINDS = ("small_amplitude_limit", "amplitude_mode", "friction_tangent", "overdamped", "reynolds", "mach", "helmholtz", "thermal", "stroke", "stop", "lift")
#: Kinds that qualify a result rather than say it left the model's validity: a text output starts
#: with ``NOTE:`` for them (``WARNING: computed outside the model's validity`` for the others).
NOTE_KINDS = ("small_amplitude_limit", "amplitude_mode", "friction_tangent", "overdamped")


@dataclass(frozen=True)
class ValidityNote:
    """One way a run left the model's validity.

    Attributes
    ----------
    kind : {"small_amplitude_limit", "amplitude_mode", "friction_tangent", "overdamped", "reynolds", "mach", "helmholtz", "thermal", "stroke", "stop", "lift"}
        ``small_amplitude_limit``: a linear result of a pipe whose flow law's conductance depends
        on the amplitude (:attr:`~airspring.physics.flow.FlowLaw.amplitude_dependent`): it is the
        zero-amplitude limit (value and limit 0). ``amplitude_mode``: a linear vehicle whose air
        columns oscillate inside the comfort weighting's band, damped by such a law
        (:func:`~airspring.diagnostics.linear_notes.air_column_notes`; value the lowest mode's
        frequency [Hz], limit 0, band the weighting's). ``friction_tangent``: a linear result that takes a
        friction law at its tangent (:func:`~airspring.diagnostics.linear_notes.small_amplitude_notes`;
        value and limit 0). ``overdamped``: a linear model whose body mode
        has real poles (:func:`overdamped_notes`): no f_n or damping ratio; value its time
        constant [s], limit 0.
    value : float
        The worst value: the largest Reynolds or Mach number [-], the pipe's Helmholtz frequency
        [Hz], for the stroke the spring height furthest outside it [m], with stops the largest
        stop force [N], for a lifted tyre the time in flight [s].
    limit : float
        The limit crossed: 2300, 0.3, the top of the excitation band [Hz], or the stroke's end
        crossed [m].
    run : str
        The run (pipe) where the worst value is.
    at : str
        Where in that run: ``"t = 0.0123 s"``, ``"2.5 Hz"`` (or both, or empty).
    count : int
        Runs or points gathered into this note that left the validity the same way.
    span : (float, float) or None
        Stroke notes: the lowest and highest spring height of the runs gathered [m].
    stroke : (float, float) or None
        Stroke notes: the stroke [m].
    advice : str
        Which law to use instead (``'turbulent; use law = "pipe"'``), empty when none.
        ``regularized_march``: a steady state that harmonic balance with a force law's exact
        hysteresis operator did not resolve, marched with the law's regularized states instead;
        value the regularization's relative size (Berg: ``delta / x_2``), detail the law.
    band : (float, float) or None
        Helmholtz and thermal notes: the excitation band [Hz].
    detail : str
        Thermal notes: the chamber and its tau; overdamped notes: the mode (``"mass mode"``).
    frequency_of : str
        Thermal notes of a time-domain run: what its one frequency is (``"the step's oscillation,
        by log decrement"``, ``"the linear body mode"``...).
    poles : tuple or None
        Overdamped notes: the mode's real poles [1/s], slowest first.
    """

    kind: str
    value: float
    limit: float
    run: str
    at: str = ""
    count: int = 1
    span: tuple | None = None
    stroke: tuple | None = None
    advice: str = ""
    band: tuple | None = None
    detail: str = ""
    frequency_of: str = ""
    poles: tuple | None = None

    @property
    def excess(self) -> float:
        """How far outside: the ratio value/limit (flow) or the distance beyond the stroke [m]."""
        if self.kind == "stroke":
            return abs(self.value - self.limit)
        if self.kind in ("small_amplitude_limit", "amplitude_mode", "friction_tangent", "regularized_march"):
            return 1.0
        if self.kind in ("stop", "lift", "overdamped"):
            return self.value
        if self.kind == "helmholtz":
            return 1.0
        if self.kind == "thermal":
            return max(self.value / self.limit, self.limit / self.value)
        return self.value / self.limit

    @property
    def where(self) -> str:
        """``run 'pipe' at 2.5 Hz`` (and how many more runs or points, when gathered)."""
        w = f"in run {self.run!r}" + (f" at {self.at}" if self.at else "")
        if self.count > 1:
            w += f" (the worst of {self.count} runs)"
        return w

    @property
    def message(self) -> str:
        tail = f": {self.advice}" if self.advice else ""
        if self.kind == "small_amplitude_limit":
            more = f" and {self.count - 1} more pipe{'s' if self.count > 2 else ''}" if self.count > 1 else ""
            return (f"the linear model is the zero-amplitude limit of {self.detail} of pipe {self.run!r}{more}: its "
                    f"conductance depends on the amplitude (laminar at rest), so the linear damping and peak "
                    f"|X/Y| hold only as the amplitude tends to 0{tail}")
        if self.kind == "amplitude_mode":
            lo, hi = self.band
            return (f"the linear vehicle {self.run!r} has {self.detail}: these modes are inside the comfort "
                    f"weighting's band [{lo:.3g} Hz, {hi:.3g} Hz] and their damping is the least the flow law has "
                    f"(its losses grow with the flow), so the seats' weighted accelerations and N_MV near them are "
                    f"overstated at a real road's amplitude{tail}")
        if self.kind == "friction_tangent":
            return (f"the linear model of {self.run!r} takes {self.detail}: a friction force's equivalent stiffness "
                    f"and damping depend on the amplitude, so the linear f_n and damping hold only as the amplitude "
                    f"tends to 0{tail}")
        if self.kind == "regularized_march":
            return (f"harmonic balance with {self.detail} exact did not converge {self.where}: marched with its "
                    f"regularized states instead, within about {self.value:.2g} (relative) of the exact law{tail}")
        if self.kind == "overdamped":
            more = f" and {self.count - 1} more pipe{'s' if self.count > 2 else ''}" if self.count > 1 else ""
            poles = " and ".join(f"{p:.4g}" for p in self.poles)
            return (f"the {self.detail} of pipe {self.run!r}{more} is overdamped (real poles {poles} 1/s): it does "
                    f"not oscillate, so it has no natural frequency or damping ratio (none reported); it settles "
                    f"with time constant {self.value:.3g} s{tail}")
        if self.kind == "reynolds":
            return (f"pipe flow leaves the laminar model: Reynolds number up to {self.value:.0f} "
                    f"(> {self.limit:.0f}) {self.where}{tail}")
        if self.kind == "mach":
            return (f"pipe flow leaves the incompressible model: Mach number up to {self.value:.3f} "
                    f"(> {self.limit}) {self.where}{tail}")
        if self.kind == "helmholtz":
            lo, hi = self.band
            return (f"the pipe's air column resonates at {self.value:.3g} Hz, inside the band "
                    f"[{lo:.3g} Hz, {hi:.3g} Hz] {self.where}{tail}")
        if self.kind == "thermal":
            lo, hi = self.band
            if lo == hi:  # a time-domain run: at the response's own frequency
                of = f", {self.frequency_of}" if self.frequency_of else ""
                return (f"the chambers' heat exchange is not what their law assumes: w tau = {self.value:.3g} at "
                        f"{lo:.3g} Hz, the response's own frequency{of} ({self.detail}) {self.where}{tail}")
            rel = "up to" if self.value > self.limit else "down to"
            return (f"the chambers' heat exchange is not what their law assumes: w tau {rel} {self.value:.3g} "
                    f"in the band [{lo:.3g} Hz, {hi:.3g} Hz] ({self.detail}) {self.where}{tail}")
        if self.kind == "stop":
            (zmin, zmax), (lo, hi) = self.span, self.stroke
            which = "bump" if self.limit == lo else "rebound"
            return (f"the {which} stop was hit: stop force up to {self.value:.4g} N (z from {zmin * 1e3:.2f} mm to "
                    f"{zmax * 1e3:.2f} mm, stops at {lo * 1e3:.1f} mm and {hi * 1e3:.1f} mm) {self.where}")
        if self.kind == "lift":
            return f"the tyre leaves the road: {self.value:.4g} s in flight, first {self.where}"
        (zmin, zmax), (lo, hi) = self.span, self.stroke
        return (f"spring height leaves the stroke: z from {zmin * 1e3:.2f} mm to {zmax * 1e3:.2f} mm, "
                f"stroke is [{lo * 1e3:.1f} mm, {hi * 1e3:.1f} mm] {self.where}")

    def __str__(self) -> str:
        return self.message

    def to_dict(self) -> dict:
        """JSON-ready: ``kind, value, limit, run, at, count, message``."""
        return {"kind": self.kind, "value": float(self.value), "limit": float(self.limit), "run": self.run,
                "at": self.at, "count": int(self.count), "message": self.message}


def flow_numbers(suspension, mass_flow, ps, pr):
    """Reynolds and Mach numbers of the pipe flow ``mass_flow`` [kg/s] between absolute pressures
    ``ps``, ``pr`` [Pa]; ``(None, None)`` when the pipe's diameter is unknown (or no pipe)."""
    return pipe_flow_numbers(suspension.pipe, suspension.gas, mass_flow, ps, pr)


def pipe_flow_numbers(pipe, gas, mass_flow, p_a, p_b):
    """Reynolds and Mach numbers of the flow ``mass_flow`` [kg/s] through ``pipe`` (a
    :class:`~airspring.model.components.Pipe`: a suspension's pipe or a network connection's) between
    absolute pressures ``p_a``, ``p_b`` [Pa], the gas ``gas``: ``Re = 4 |mdot| / (pi d mu)``,
    ``Ma`` at the mean pressure (:func:`~airspring.physics.flow.reynolds_number`,
    :func:`~airspring.physics.flow.mach_number`); ``(None, None)`` when the diameter is unknown
    (or no pipe)."""
    if pipe is None or pipe.diameter is None:
        return None, None
    with np.errstate(over="ignore", invalid="ignore"):
        re = reynolds_number(mass_flow, pipe.diameter, gas.mu)
        ma = mach_number(mass_flow, pipe.diameter, 0.5 * (p_a + p_b), gas.RT, gas.gamma)
    return re, ma


def helmholtz_frequency(suspension) -> float | None:
    """The pipe's Helmholtz frequency [Hz], its air column (plug flow, inductance l/A_p) against
    the two volumes' stiffness: ``f_H = (1/2 pi) sqrt((A_p/l) n R T (1/V_s + 1/V_r))`` with n the
    chambers' index (1 isothermal, gamma adiabatic, the polytropic index); None without a pipe of
    known diameter and length, or a reservoir."""
    pipe, res = suspension.pipe, suspension.reservoir
    if pipe is None or pipe.diameter is None or pipe.length is None or res is None:
        return None
    gas = suspension.gas
    # the air column's frequencies are far above the chambers' thermal relaxation: heat_transfer
    # chambers are adiabatic there
    n = chamber_law(gas.thermal).fast_index(gas)
    area = math.pi * pipe.diameter**2 / 4.0
    k = area / pipe.length * n * gas.RT * (1.0 / suspension.spring.volume + 1.0 / res.volume)
    return math.sqrt(k) / (2.0 * math.pi)


def thermal_time_constants(suspension) -> tuple[dict, bool]:
    """The chambers' thermal time constants ``tau = m0 c_v / (h A_w)`` [s] at the static state,
    chamber table -> tau, and whether they are estimates.

    For ``heat_transfer`` chambers, the law's own (``thermal_time_constant``, or
    ``heat_transfer_coefficient`` and ``wall_area``); for the other laws an estimate with the
    ``heat_transfer`` law's defaults (natural convection, h = 10 W/(m^2 K), the wall area from the
    chamber's size: :func:`airspring.physics.chambers.default_wall_area`).
    """
    from ..physics.chambers import DEFAULT_HEAT_TRANSFER_COEFFICIENT

    gas = suspension.gas
    cv = gas.gas_constant / (gas.gamma - 1.0)
    estimated = not chamber_law(gas.thermal).models_heat_exchange
    out = {}
    for ch in suspension.chambers():
        given = {} if estimated else dict(ch.parameters)
        m0 = suspension.static_pressure * ch.volume / gas.RT
        if "thermal_time_constant" in given:
            out[ch.table] = float(given["thermal_time_constant"])
            continue
        h = given.get("heat_transfer_coefficient", DEFAULT_HEAT_TRANSFER_COEFFICIENT)
        out[ch.table] = m0 * cv / (h * given.get("wall_area", ch.wall_area))
    return out, estimated


@dataclass(frozen=True)
class Regime:
    """The flow regime of a run (or the worst over a design's runs): what the laws were asked.

    Attributes
    ----------
    run : str
    law : str
        The pipe's flow law (its registry name; ``""`` for a closed spring).
    reynolds, mach : float or None
        Peak Reynolds and Mach numbers of the pipe flow [-] (None: diameter unknown, or no flow run).
    choked_fraction : float or None
        Time fraction the connection is choked [-]: a pipe, Ma >= 1/sqrt(gamma) (isothermal
        choking); an orifice, P_down/P_up <= b.
    helmholtz : float or None
        The pipe's Helmholtz frequency [Hz] (:func:`helmholtz_frequency`).
    band : (float, float) or None
        The excitation band [Hz] (None: not a frequency response).
    inertance : bool
        Whether the law carries the air column's momentum.
    thermal : str
        The chamber law (``gas.thermal``).
    tau : dict
        The chambers' thermal time constants [s] (:func:`thermal_time_constants`).
    tau_estimated : bool
        True where tau is estimated (the chamber law has none of its own).
    """

    run: str
    law: str
    reynolds: float | None = None
    mach: float | None = None
    choked_fraction: float | None = None
    helmholtz: float | None = None
    band: tuple | None = None
    inertance: bool = False
    thermal: str = ""
    tau: dict | None = None
    tau_estimated: bool = True

    @property
    def omega_tau(self) -> dict | None:
        """``w tau`` at the band's ends, chamber -> (low, high) [-]; None without a band."""
        if self.band is None or not self.tau:
            return None
        return {k: (2 * math.pi * self.band[0] * t, 2 * math.pi * self.band[1] * t) for k, t in self.tau.items()}

    def to_dict(self) -> dict:
        """JSON-ready: ``law, reynolds_peak, mach_peak, choked_fraction, helmholtz_hz, band_hz,
        inertance, thermal, tau_s, tau_estimated, omega_tau``."""
        f = (lambda v: None if v is None or not math.isfinite(v) else float(v))
        return {"law": self.law, "reynolds_peak": f(self.reynolds), "mach_peak": f(self.mach),
                "choked_fraction": f(self.choked_fraction), "helmholtz_hz": f(self.helmholtz),
                "band_hz": None if self.band is None else [float(self.band[0]), float(self.band[1])],
                "inertance": bool(self.inertance), "thermal": self.thermal,
                "tau_s": None if self.tau is None else {k: float(v) for k, v in self.tau.items()},
                "tau_estimated": bool(self.tau_estimated),
                "omega_tau": None if self.omega_tau is None else {k: [float(a), float(b)]
                                                                  for k, (a, b) in self.omega_tau.items()}}


def regime(suspension, mass_flow=None, ps=None, pr=None, *, band=None, name: str | None = None) -> Regime:
    """The :class:`Regime` of a run of ``suspension``: its pipe flow ``mass_flow`` [kg/s] between
    absolute pressures ``ps``, ``pr`` [Pa] (samples equispaced in time; None: no flow run, only
    the Helmholtz frequency), ``band`` the excitation band [Hz]."""
    pipe = suspension.pipe
    name = suspension.name if name is None else name
    band = None if band is None else (float(band[0]), float(band[1]))
    tau, est = thermal_time_constants(suspension)
    th = {"thermal": suspension.gas.thermal, "tau": tau, "tau_estimated": est}
    if pipe is None:
        return Regime(name, "", band=band, **th)
    law = flow_law(pipe.law)
    re = ma = chk = None
    if mass_flow is not None:
        r, m = flow_numbers(suspension, mass_flow, ps, pr)
        if r is not None:
            re, ma = _worst(r)[1], _worst(m)[1]
            chk = float(np.mean(np.asarray(m) >= 1.0 / math.sqrt(suspension.gas.gamma)))
        own = law.choked_fraction(pipe, ps, pr)
        chk = chk if own is None else own
    return Regime(name, pipe.law, re, ma, chk, helmholtz_frequency(suspension), band, law.inertance_of(pipe), **th)


def merge_regimes(regimes) -> dict:
    """The worst regime per run (peaks and choked fraction the largest, bands joined): run -> Regime."""
    out: dict = {}
    for g in regimes:
        old = out.get(g.run)
        if old is None:
            out[g.run] = g
            continue

        def mx(a, b):
            return b if a is None else a if b is None else max(a, b)

        band = old.band if g.band is None else g.band if old.band is None else (
            min(old.band[0], g.band[0]), max(old.band[1], g.band[1]))
        out[g.run] = replace(old, reynolds=mx(old.reynolds, g.reynolds), mach=mx(old.mach, g.mach),
                             choked_fraction=mx(old.choked_fraction, g.choked_fraction), band=band)
    return out


def _flow_law(regime: Regime | None):
    """The flow-law class of ``regime``'s pipe; None without a regime or a pipe."""
    return None if regime is None or not regime.law else flow_law(regime.law)


def helmholtz_notes(regime: Regime | None, at: str = "") -> list:
    """The note of a pipe whose air column resonates inside ``regime``'s band, its law without
    inertance (none otherwise)."""
    if regime is None or regime.helmholtz is None or regime.band is None or regime.inertance:
        return []
    lo, hi = regime.band
    if not lo <= regime.helmholtz <= hi:
        return []
    advice = _flow_law(regime).helmholtz_advice()
    return [ValidityNote("helmholtz", regime.helmholtz, hi, regime.run, at, advice=advice, band=(lo, hi))]


def thermal_notes(regime: Regime | None, at: str = "") -> list:
    """The note of chambers whose law misses their heat exchange inside ``regime``'s band: ``w tau``
    outside the law's :attr:`~airspring.physics.chambers.ChamberLaw.omega_tau_range` somewhere in
    the band (an isothermal chamber where ``w tau > 1``: stiffer there, up to gamma times; an
    adiabatic one where ``w tau < 1``), with the law's ``thermal_advice``. None for a law without
    a range (``heat_transfer`` models the exchange; ``polytropic``: an index the user chose)."""
    wt = None if regime is None else regime.omega_tau
    law = chamber_law(regime.thermal) if wt else None
    if law is None or law.omega_tau_range is None:
        return []
    low, high = law.omega_tau_range
    how = "estimated for natural convection" if regime.tau_estimated else "given"
    one = regime.band[0] == regime.band[1]
    for worst, beyond in ((max(wt.items(), key=lambda kv: kv[1][1]), True),
                          (min(wt.items(), key=lambda kv: kv[1][0]), False)):
        chamber, (lo, hi) = worst
        tau = regime.tau[chamber]
        value, limit = (hi, high) if beyond else (lo, low)
        if (value > limit) if beyond else (value < limit):
            f = limit / (2 * math.pi * tau)
            return [ValidityNote("thermal", value, limit, regime.run, at, advice=law.thermal_advice(lo, hi, one),
                                 band=regime.band, detail=f"{chamber}: tau = {tau:.3g} s, {how}; {law.name} only "
                                                          f"{'below' if beyond else 'above'} about {f:.2g} Hz")]
    return []


def band_notes(regime: Regime | None, at: str = "") -> list:
    """The notes a frequency response's band raises: :func:`helmholtz_notes` and :func:`thermal_notes`."""
    return helmholtz_notes(regime, at) + thermal_notes(regime, at)


def response_thermal_notes(suspension, frequency, *, name: str | None = None, at: str = "",
                           frequency_of: str = "") -> list:
    """The :func:`thermal_notes` of a time-domain run (a step, a road, a load step) at the
    response's own ``frequency`` [Hz] (a step's measured oscillation, the linear model's body mode
    or, overdamped, ``1/(2 pi tau)`` of its time constant:
    :func:`airspring.analysis.common.response_frequency`; or a road's band as ``(low, high)``): its
    chambers checked by their law's declared :attr:`~airspring.physics.chambers.ChamberLaw.omega_tau_range`
    as a frequency response's are over its band (an isothermal chamber with ``w tau > 1`` there,
    an adiabatic one with ``w tau < 1``), the one criterion of every run. ``frequency_of``: what
    that frequency is, for the note's message. None (or a non-finite frequency): no note."""
    band = frequency if isinstance(frequency, tuple) else (frequency, frequency)
    if band[0] is None or band[1] is None or not (0 < band[0] <= band[1] < math.inf):
        return []
    notes = thermal_notes(regime(suspension, band=band, name=name), at)
    return [replace(n, frequency_of=frequency_of) for n in notes] if frequency_of else notes


def _at(t, k, at: str) -> str:
    parts = [at] if at else []
    if t is not None and np.size(t) > k:
        parts.append(f"t = {float(np.asarray(t)[k]):.4g} s")
    return ", ".join(parts)


def _worst(values):
    """Index and value of the largest finite entry, or (None, nan)."""
    v = np.asarray(values, float).ravel()
    ok = np.isfinite(v)
    if not ok.any():
        return None, math.nan
    k = int(np.argmax(np.where(ok, v, -np.inf)))
    return k, float(v[k])


def validity_notes(name: str, spring, z, reynolds=None, mach=None, *, t=None, at: str = "",
                   regime: Regime | None = None, gamma: float = 1.4, stop_force=None,
                   contact=None) -> list[ValidityNote]:
    """Where a run leaves the model's validity: laminar (Re <= 2300) and slow (Ma <= 0.3) pipe
    flow (docs/theory.md section 4), and the spring's stroke.

    Parameters
    ----------
    name : str
        The run.
    spring : AirSpring
    z : array_like
        Spring heights of the run [m].
    reynolds, mach : array_like or None
        Along the run (None: unknown).
    t : array_like, optional
        The times of the samples [s] (to say when the worst value is).
    at : str
        Where the run is (e.g. ``"2.5 Hz"``).
    regime : Regime, optional
        The run's regime (:func:`regime`): its law decides whether a Reynolds or Mach number
        beyond the limits is a note (laminar laws) and which law the note advises; its Helmholtz
        frequency inside its band, without inertance, is a note.
    gamma : float
        The gas's ratio of specific heats (the isothermal choking Mach number 1/sqrt(gamma)).
    stop_force : array_like, optional
        With stops: their force along the run [N]; a run beyond the stroke then hit a stop (a
        ``"stop"`` note with the largest stop force) instead of leaving the stroke.
    contact : array_like of bool, optional
        The quarter car's tyre contact at the times ``t`` (at the first samples of ``z``): where it
        is False, a ``"lift"`` note says when and for how long the tyre left the road.
    """
    notes = []
    law = _flow_law(regime)
    for kind, values in (("reynolds", reynolds), ("mach", mach)):
        limit = (FlowLaw if law is None else law).assumptions.get(kind)
        if limit is None or values is None or not np.size(values):
            continue  # the law models this regime (or no values)
        k, worst = _worst(values)
        if k is not None and worst > limit:
            advice = "" if law is None else law.advice(kind, worst, gamma)
            notes.append(ValidityNote(kind, worst, limit, name, _at(t, k, at), advice=advice))
    notes += helmholtz_notes(regime, at)
    lo, hi = spring.stroke
    z = np.asarray(z, float)
    if z.size:
        kmin, kmax = int(np.argmin(z)), int(np.argmax(z))
        zmin, zmax = float(z[kmin]), float(z[kmax])
        if zmin < lo or zmax > hi:
            low = (lo - zmin) >= (zmax - hi)
            k, value, limit = (kmin, zmin, lo) if low else (kmax, zmax, hi)
            kind = "stroke" if stop_force is None else "stop"
            if stop_force is not None:
                value = float(np.max(np.abs(stop_force), initial=0.0))
            notes.append(ValidityNote(kind, value, limit, name, _at(t, k, at), span=(zmin, zmax),
                                      stroke=(lo, hi)))
    notes += _lift_notes(name, contact, t, at)
    return notes


def _lift_notes(name, contact, t, at):
    """A ``"lift"`` note where the tyre lost contact: the first time and the time in flight."""
    if contact is None or t is None or np.all(contact):
        return []
    c = np.asarray(contact, bool)
    tt = np.asarray(t, float)[:c.size]
    order = np.argsort(tt, kind="stable")
    tt, c = tt[order], c[order]
    k = int(np.argmax(~c))
    dt = np.diff(tt, append=tt[-1])
    return [ValidityNote("lift", float(np.sum(dt[~c])), 0.0, name, _at(tt, k, at))]


def gather(notes, *, by_run: bool = True) -> list[ValidityNote]:
    """One note per run and kind (``by_run=False``: per kind), the worst kept, counts summed and
    stroke spans joined; in the order of :data:`KINDS`, then of the runs' first appearance."""
    out: dict = {}
    for n in notes:
        key = (n.kind, n.run) if by_run else n.kind
        old = out.get(key)
        if old is None:
            out[key] = n
            continue
        best = n if n.excess > old.excess else old
        span = None if n.span is None else (min(n.span[0], old.span[0]), max(n.span[1], old.span[1]))
        out[key] = replace(best, count=old.count + n.count, span=span)
    return sorted(out.values(), key=lambda n: KINDS.index(n.kind) if n.kind in KINDS else len(KINDS))


def warn(notes, stacklevel: int = 2) -> None:
    """Issue one :class:`ValidityWarning` a kind: the worst of ``notes`` and where."""
    for n in gather(notes, by_run=False):
        warnings.warn(n.message, ValidityWarning, stacklevel=stacklevel + 1)


def warning_lines(notes) -> list[str]:
    """The lines a text output or report starts with when ``notes`` is not empty: one per kind."""
    return [f"NOTE: {n.message}" if n.kind in NOTE_KINDS else
            f"WARNING: computed outside the model's validity: {n.message}" for n in gather(notes, by_run=False)]


def notes_to_dicts(notes, run: str | None = None) -> list[dict]:
    """``notes`` (of ``run`` only, if given) as JSON-ready dicts."""
    return [n.to_dict() for n in notes if run is None or n.run == run]
