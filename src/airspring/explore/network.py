"""The explorer on a network: a table of its valve states (every open/closed combination of its
valves, :func:`airspring.solvers.switching.network_positions`) with each state's static stiffness
and natural frequency, the design's own state marked, below the summary; and the open/closed
toggle of a connection's ``valve`` key (:data:`VALVE_STATES`). Every text from the design is
escaped (:mod:`.markup`)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..model.suspension import Suspension
from .markup import esc as _esc

__all__ = ["VALVE_STATES", "MAX_VALVES", "is_valve_key", "valve_active", "valve_toggle", "sync_toggles",
           "valve_states_html"]

#: The labels of a valve's toggle: the ``valve`` key's texts (a factor between is typed in its box).
VALVE_STATES = ("open", "closed")
#: The most valves whose states the table lists (2^n rows).
MAX_VALVES = 4


def is_valve_key(key: str) -> bool:
    """Whether ``key`` is a connection's valve (``connections.NAME.valve``)."""
    parts = key.split(".")
    return len(parts) == 3 and parts[0] == "connections" and parts[2] == "valve"


def valve_active(text: str) -> int | None:
    """The toggle's active button for a valve's text: 0 open (or empty: the default), 1 closed,
    None for an open factor (a proportional valve) or a text that is neither."""
    t = (text or "").strip().strip('"').lower()
    if t in ("", "open"):
        return 0
    if t == "closed":
        return 1
    return None


def valve_toggle(explorer, key: str, css: str):
    """The open/closed toggle (a Bokeh ``RadioButtonGroup``, CSS class ``css``) of the valve ``key``
    of ``explorer`` (:class:`~airspring.explore.app.Explorer`): a click writes "open" or "closed"
    into the key's box and the design takes it, as if typed."""
    from bokeh.models import RadioButtonGroup

    tog = RadioButtonGroup(labels=list(VALVE_STATES), active=valve_active(explorer.design.get(key, "")),
                           css_classes=[css], width=280)

    def clicked(attr, old, new):
        if explorer._quiet or new is None:
            return
        explorer._quiet = True
        try:
            explorer.inputs[key].value = VALVE_STATES[new]
        finally:
            explorer._quiet = False
        explorer.set_key(key, VALVE_STATES[new])

    tog.on_change("active", clicked)
    return tog


def sync_toggles(explorer) -> None:
    """Each valve toggle of ``explorer`` shows its box's text (no button active for an open factor)."""
    explorer._quiet = True
    try:
        for key, tog in getattr(explorer, "toggles", {}).items():
            active = valve_active(explorer.design.get(key, ""))
            if tog.active != active:
                tog.active = active
    finally:
        explorer._quiet = False


def valve_states_html(s: Suspension) -> str:
    """The valve states of a network as an escaped HTML table: each state's static stiffness K
    [N/m] (the stiffness rig's, :meth:`~airspring.model.linearize.LinearSystem.dc_gain`; for a closed
    network ``K_AS + n P A kappa / V_open``) and ``f_n = sqrt(K / M) / (2 pi)`` [Hz] with the load's
    mass; the design's own state marked. Empty without a network with connections; a note for more
    than :data:`MAX_VALVES` valves."""
    from ..analysis.strategy.stiffness import valve_state_systems
    from ..solvers.switching import network_positions

    net = s.network
    if net is None or not net.connections:
        return ""
    if len(net.connections) > MAX_VALVES:
        return (f"<p class='valve-states'>{_esc(len(net.connections))} valves: their "
                f"{_esc(2 ** len(net.connections))} states are not listed (at most {MAX_VALVES} valves)</p>")
    try:
        positions = network_positions(s)
        systems = valve_state_systems(s, positions, "stiffness")
    except (InputError, ValueError, np.linalg.LinAlgError) as exc:
        return f"<p class='valve-states'>valve states: {_esc(exc)}</p>"
    own = {c.name: c.open_factor for c in net.connections}
    mass = s.load.mass if s.load is not None else None
    rows = []
    for name, factors in positions.items():
        K = float(systems[name].dc_gain())
        fn = math.sqrt(K / mass) / (2 * math.pi) if mass and K > 0 else None
        mine = all(float(own[c]) == float(o) for c, o in factors.items())
        cls = " class='this-state'" if mine else ""
        rows.append(f"<tr data-state='{_esc(name)}'{cls}>"
                    f"<td>{_esc(name)}{' (this design)' if mine else ''}</td><td class='K'>{K:.6g}</td>"
                    f"<td>{'-' if fn is None else format(fn, '.4g')}</td></tr>")
    head = "<tr><th>valve state (valves open)</th><th>K [N/m]</th><th>f_n [Hz]</th></tr>"
    return f"<table class='valve-states'>{head}{''.join(rows)}</table>"
