"""The strategy evaluation on a network (:func:`evaluate_network`): the switching run between a
network's valve states (stiffness switching, :mod:`.stiffness`), its oracle and every fixed
state on one excitation, measured as the pipes' (:mod:`.measures`).

The valve states are the open/closed combinations of the valves that switch
(:func:`~airspring.solvers.switching.network_positions`; the three-chamber spring: ``closed``,
``valve_small``, ``valve_large``, ``valve_small+valve_large``), each a linear system of its own
(:func:`~.stiffness.valve_state_systems`, on the rig the runs use: the mass rig, or the quarter
car with ``[wheel]``, whose first output is the body's X/Y). Where the pipes' curves meet at one
transition point, the states' curves cross pairwise (:func:`~.stiffness.crossing_frequencies`) and
the rule follows their lower envelope, which changes state at its breaks
(:func:`~.stiffness.envelope_breaks`). The result's ``f_transition`` is the first break inside the
band (NaN when one state is least over the whole band), ``below``/``above`` the envelope's states
at the band's ends, and ``transmissibility_at_transition`` the envelope's ``|T|`` there.

The runs, all through :func:`~airspring.solvers.switching.simulate_switching` on the same
excitation:

* ``switching``: ``"known"`` (:class:`~airspring.control.envelope.EnvelopeKnownFrequency`, the
  envelope's state at the known frequency, 3 % hysteresis, 0.2 s dwell), ``"estimated"``
  (:class:`~airspring.control.envelope.EnvelopeZeroCrossing`) or ``"psd"``
  (:class:`~airspring.control.controllers.EnvelopePSDRule`: the least Wk-weighted energy of a
  running 4 s PSD, 5 % hysteresis, 0.5 s dwell);
* ``oracle``: the same rule with perfect knowledge and neither hysteresis nor dwell, as the
  pipes' oracle: on sine-type excitations the envelope's state at the true frequency at every
  instant; on roads :class:`~.oracle.TrueEnvelopePSDRule` (the exact ISO 8608 PSD of a generated
  road, decided once; a centred, non-causal window of any other road);
* every valve state as a fixed one (:class:`~airspring.control.controllers.FixedValve`).

Each run's total air mass is checked through its switches (the valves only move air between
chambers): without levelling, a relative change beyond 1e-9 is a note; ``air_balance`` holds
each run's change. The runs' validity notes are the switching engine's: the stroke, the stops and
the tyre's lift, and each open connection's Reynolds and Mach numbers against its own flow law
(:func:`~airspring.diagnostics.connection_notes.connection_notes`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ...control.controllers import EnvelopePSDRule, FixedValve
from ...control.envelope import EnvelopeKnownFrequency, EnvelopeZeroCrossing, envelope_state
from ...diagnostics.validity import warn as warn_validity
from ...errors import InputError
from ...solvers.switching import network_positions
from .measures import measure_run
from .options import SINE_KINDS
from .oracle import TrueEnvelopePSDRule
from .result import StrategyResult
from .runs import build_excitation as _build_excitation
from .runs import measure_runs, run_jobs
from .stiffness import crossing_frequencies, envelope_breaks, valve_state_systems

__all__ = ["evaluate_network", "AIR_BALANCE_TOLERANCE"]

#: The relative change of a run's total air mass [-] beyond which it is a note (rounding is ~1e-15).
AIR_BALANCE_TOLERANCE = 1e-9


def _states(suspension, valves) -> dict:
    if isinstance(valves, dict):
        positions = {str(k): dict(v) for k, v in valves.items()}
        if len(positions) < 2:
            raise InputError(f"valves = {valves!r}: give at least two valve states to switch between")
        return positions
    if isinstance(valves, str):
        valves = [v.strip() for v in valves.split(",") if v.strip()]
    return network_positions(suspension, valves)


def evaluate_network(suspension, excitation_kind: str, controller: str, road: dict, band, show_progress, options,
                     workers, valves, t_start: float) -> StrategyResult:
    """:func:`~.evaluate.evaluate_strategy` on a network (module docstring); its arguments
    checked there, ``road`` the excitation's keywords (``road_class``, ``speed``, ``duration``,
    ``amplitude``, ``seed``, ``road_csv``, ``road``), ``valves`` the valve states."""
    quarter = suspension.is_quarter_car
    rig = "quarter" if quarter else "mass"
    positions = _states(suspension, valves)
    for name in positions:
        if name in ("switching", "oracle"):
            raise InputError(f"valve state {name!r}: reserved for a run of the evaluation; rename the connection")
    systems = valve_state_systems(suspension, positions, rig)
    nyquist = 0.5 / options.control_period
    # the frequency rules' envelope over every frequency they may meet; the band's for the result
    wide = envelope_breaks(systems, (min(0.01, band[0] / 10), max(nyquist, band[1] * 10)))
    in_band = [b for b in wide if band[0] <= b[0] <= band[1]]
    crossings = crossing_frequencies(systems, band)
    one = None if wide else next(iter(systems))  # one state least everywhere: the valve never moves
    if in_band:
        f_tr, below, above = in_band[0][0], in_band[0][1], in_band[-1][2]
        t_tr = float(abs(systems[below].frequency_response(np.array([f_tr]))[0]))
    else:
        f_tr, t_tr = math.nan, math.nan
        below = above = one or envelope_state(wide, math.sqrt(band[0] * band[1]))

    excitation, T, info = _build_excitation(excitation_kind, band, road["duration"], road["amplitude"],
                                            road["road_class"], road["speed"], road["seed"], road["road_csv"],
                                            [b[0] for b in in_band], options, "quintic" if quarter else "linear",
                                            road["road"])
    if options.control_period > T:
        raise InputError(f"control_period = {options.control_period:g} s: longer than the run ({T:g} s)")
    n = int(math.floor(T * options.sample_rate + 1e-9)) + 1
    t_eval = np.arange(n) / options.sample_rate

    if controller == "known":
        rule = EnvelopeKnownFrequency(wide, state=one)
    elif controller == "estimated":
        rule = EnvelopeZeroCrossing(wide, state=one)
    else:
        rule = EnvelopePSDRule(systems)
    if excitation_kind in SINE_KINDS:
        oracle = EnvelopeKnownFrequency(wide, hysteresis=0.0, min_dwell=0.0, state=one)
        oracle_label = "envelope state at the known frequency, no hysteresis, no dwell"
    else:
        oracle = TrueEnvelopePSDRule(systems)
        oracle_label = ("envelope PSD rule on the true ISO 8608 PSD" if excitation.road_class is not None
                        else "envelope PSD rule on a centred (non-causal) window")
    labels = {"known": "envelope at the known frequency", "estimated": "envelope at the zero-crossing estimate",
              "psd": "running envelope PSD rule"}
    jobs = [("switching", "switching", labels[controller], rule), ("oracle", "oracle", oracle_label, oracle)]
    jobs += [(p, "passive", f"fixed valve state {p}", FixedValve(p)) for p in positions]
    outputs = run_jobs(jobs, suspension, excitation, T, options, t_eval, excitation_kind=excitation_kind, quarter=quarter,
                       workers=workers, show_progress=show_progress, desc=f"strategy ({excitation_kind}, network)",
                       positions=positions)

    runs, notes, validity, done = measure_runs(jobs, outputs, quarter, lambda name, kind, label, sw, elapsed: measure_run(
        name, kind, label, sw, elapsed, excitation, excitation_kind, band, f_tr, below, above, suspension, options,
        controller in ("known", "estimated")))
    air = {}
    for name, sw in done.items():
        m = np.asarray(sw.result.air_mass, float)
        air[name] = float(np.max(np.abs(m - m[0])) / m[0])
        if suspension.levelling is None and air[name] > AIR_BALANCE_TOLERANCE:
            notes.append(f"run {name!r}: the total air mass changed by {air[name]:.3g} (relative) through "
                         f"{sw.switches} switches; without levelling the valves only move air between chambers")
    warn_validity(validity, stacklevel=3)
    return StrategyResult(f_transition=float(f_tr), transmissibility_at_transition=t_tr, below=below, above=above,
                          excitation_kind=excitation_kind, controller=controller, excitation=excitation,
                          duration=float(T), band=band, runs=runs, notes=notes,
                          elapsed=time.perf_counter() - t_start, excitation_info=info, validity=validity,
                          states=tuple(positions), crossings=crossings, breaks=in_band, air_balance=air)
