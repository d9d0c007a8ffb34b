"""Levelling per axle on the nonlinear vehicle: one levelling valve for the corners of an axle (issue 21).

Config (:func:`airspring.config.vehicle_config.parse_vehicle_config`)::

    [vehicle.levelling.rear]
    corners = ["RL", "RR"]     # the axle's corners: they must be in one linked group ([vehicle.links.*])
    into = "RL.spring"         # the chamber it fills and exhausts (default: the first corner's spring);
                               # any chamber of the group, "CORNER.CHAMBER"
    dead_band = "5 mm"         # any key of [levelling]; the ones left out are the first corner's
                               # [levelling] table's (all required keys when it has none)

The valve is :class:`~airspring.model.levelling_valve.LevellingValve` (its equations are documented
there), on the group's network (:func:`airspring.model.corner_group.corner_group`) with

* ``sensor`` the axle's springs: the sensed height error is the mean deflection
  ``e_h = sum_k (z_k - z0_k) / n`` of the n springs of the axle (a roll of the axle, one spring up
  and one down by the same amount, leaves it at 0 and opens no valve);
* ``into`` the chamber named (its air reaches the axle's other springs through the links).

The axle's corners must share one network: a valve fills one chamber, and only the links carry its
air to the other springs. A corner under an axle valve does not also run its own ``[levelling]``
valve (the linked group never does); an unlinked corner still runs its own with ``levelling``. One
valve per linked group (the model core holds one levelling valve).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import InputError

__all__ = ["AxleLevelling", "check_axles", "axle_valve"]


@dataclass(frozen=True)
class AxleLevelling:
    """One levelling valve for the corners of an axle.

    Attributes
    ----------
    name : str
        Its name (``[vehicle.levelling.NAME]``).
    corners : tuple of str
        The axle's corners (``("FL", "FR")``).
    levelling : Levelling
        The valve (:class:`airspring.model.vehicle.Levelling`); its ``into`` is the group's chamber
        (``"FL.spring"``), its ``sensor`` set from ``corners`` when the group is built.
    """

    name: str
    corners: tuple
    levelling: object

    def __post_init__(self) -> None:
        object.__setattr__(self, "corners", tuple(str(c) for c in self.corners))
        if len(self.corners) < 1 or len(set(self.corners)) != len(self.corners):
            raise InputError(f"vehicle.levelling.{self.name}.corners = {list(self.corners)!r}: must name one or "
                             "more distinct corners, e.g. [\"RL\", \"RR\"]")


def check_axles(vehicle, axles) -> dict:
    """Each axle valve's linked group: ``{axle name: group (list of corner names)}``; InputError
    naming the axle for an unknown corner, a corner under two valves, corners not in one linked
    group (link them), two valves in one group, or an ``into`` that is not one of the group's
    corners' chambers."""
    from .corner_group import link_groups

    names = [c.name for c in vehicle.corners]
    groups = link_groups(names, vehicle.links)
    owner: dict = {}
    out: dict = {}
    for a in axles:
        what = f"vehicle.levelling.{a.name}"
        for c in a.corners:
            if c not in names:
                raise InputError(f"{what}.corners: {c!r} is no corner; corners: {', '.join(names)}")
            if c in owner:
                raise InputError(f"{what}.corners: {c} is already under the valve vehicle.levelling.{owner[c]}: a "
                                 "corner has one levelling valve")
            owner[c] = a.name
        mine = [g for g in groups if set(g) & set(a.corners)]
        if len(mine) > 1 or len(a.corners) > 1 and len(mine[0]) < 2:
            parts = "; ".join("+".join(g) for g in mine)
            raise InputError(f"{what}: its corners {', '.join(a.corners)} are not in one linked group (they are in "
                             f"{parts}): one valve fills one chamber, and only links carry its air to the other "
                             f"springs; link them, e.g. [vehicle.links.{a.name}] from = \"{a.corners[0]}.spring\", "
                             f"to = \"{a.corners[-1]}.spring\" (a pipe), or give each corner its own [levelling]")
        g = mine[0]
        other = [b for b, gb in out.items() if gb == g]
        if other:
            raise InputError(f"{what}: its group {'+'.join(g)} already has the valve vehicle.levelling.{other[0]}: "
                             "one levelling valve per linked group")
        into = a.levelling.into
        head = into.split(".", 1)[0]
        if "." not in into or head not in g:
            raise InputError(f"{what}.into = {into!r}: must be a chamber of its group's corners, \"CORNER.CHAMBER\" "
                             f"(e.g. \"{a.corners[0]}.spring\"); corners of the group: {', '.join(g)}")
        out[a.name] = g
    return out


def axle_valve(axle, group_suspension, corner_suspensions: dict):
    """``group_suspension`` (the linked group's, :func:`~airspring.model.corner_group.corner_group`)
    with the axle's valve: its ``into`` the chamber named, its ``sensor`` the axle's springs (their
    mean deflection). ``corner_suspensions``: corner name -> its suspension (for its spring's name
    in its own network)."""
    from .levelling_valve import levelling_chamber

    sensor = tuple(f"{c}.{corner_suspensions[c].topology().spring}" for c in axle.corners)
    lv = replace(axle.levelling, sensor=sensor)
    s = group_suspension.replace(levelling=lv)
    try:
        levelling_chamber(s)
    except InputError as exc:
        raise InputError(f"vehicle.levelling.{axle.name}: {exc}") from None
    return s
