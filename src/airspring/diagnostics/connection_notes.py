"""The flow notes of a network's connections along a run: each connection's Reynolds and Mach
numbers against its own flow law's assumptions (:func:`connection_notes`, on
:func:`airspring.diagnostics.validity.validity_notes`)."""

from __future__ import annotations

from .validity import Regime, pipe_flow_numbers, validity_notes

__all__ = ["connection_notes"]


def connection_notes(run: str, suspension, signals: dict, *, t=None, at: str = "") -> list:
    """The flow notes of a network's connections along a run (:func:`validity_notes`' Reynolds and
    Mach checks, each against its connection's own flow law, :attr:`FlowLaw.assumptions
    <airspring.physics.flow.FlowLaw.assumptions>`), one per connection and kind, ``at`` naming the
    connection.

    Parameters
    ----------
    run : str
    suspension : Suspension
        With a network (``[chambers.*]``, ``[connections.*]``).
    signals : dict
        The core's signals along the run (:meth:`airspring.model.core.Model.outputs`): the
        ``chamber_pressure_i`` [Pa] and ``connection_flow_k`` [kg/s].
    t : array_like, optional
        The samples' times [s].
    at : str
        Where the run is (e.g. the valve state), after the connection's name.

    A shut valve's connection carries no flow (its open factor 0 scales it): no note.
    """
    net = suspension.network
    if net is None:
        return []
    notes = []
    for k, ((a, b), conn) in enumerate(zip(net.ends(), net.connections)):
        q = signals.get(f"connection_flow_{k}")
        if q is None:
            continue
        re, ma = pipe_flow_numbers(conn.pipe, suspension.gas, q, signals[f"chamber_pressure_{a}"],
                                   signals[f"chamber_pressure_{b}"])
        if re is None:
            continue
        where = f"connection {conn.name!r}" + (f", {at}" if at else "")
        notes += validity_notes(run, suspension.spring, [], re, ma, t=t, at=where, regime=Regime(run, conn.pipe.law),
                                gamma=suspension.gas.gamma)
    return notes
