"""Suspension -> TOML: the one writer of configs, the exact inverse of :func:`~.reader.parse_config`.

``parse_config(tomllib.loads(suspension_to_toml(s))) == s`` for every suspension: each quantity is
written with the shortest ``repr`` of its float, in a readable unit (mm, cm^2, L, bar) when reading
it back gives the very same float, else in its SI unit (:data:`airspring.units.UNITS`). Every
field is written, defaults included, so a written config does not depend on the reader's defaults.

A measured characterization (:class:`~airspring.model.components.SpringTable`) is written as the
CSV path it was read from (its ``source``; a relative path resolves against the config's folder).
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping

from ..errors import InputError
from ..model.components import AirSpring, Load, Pipe
from ..model.suspension import Suspension
from ..physics.gas import Gas
from ..physics.chambers import chamber_law, default_chamber_law
from ..physics.flow import flow_law
from ..physics.registry import declared_keys, key_fields
from ..units import to_si, unit_of

__all__ = ["suspension_to_toml", "spring_to_toml", "quantity_text", "toml_key", "toml_string"]

#: Units tried, in order, before the SI unit of each kind; kept only where exact.
READABLE_UNITS: dict[str, tuple[str, ...]] = {
    "length": ("mm",),
    "area": ("cm^2",),
    "volume": ("L",),
    "volume_slope": ("cm^2",),
    "pressure": ("bar",),
    "temperature": ("degC",),
    "stiffness": ("kN/m",),
    "sonic_conductance": ("dm^3/(s*bar)",),
}


#: The spring's keys a measured characterization gives (not written beside it).
TABLE_GIVES = ("area", "area_slope", "volume", "volume_slope")


def _number(x: float) -> str:
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def _shortest(x: float):
    """Decimal texts of ``x`` with 1, 2, ... 17 significant digits (distinct, shortest first)."""
    seen = set()
    for digits in range(1, 18):
        text = _number(float(f"{x:.{digits}g}"))
        if text not in seen:
            seen.add(text)
            yield text


def _exact(value: float, kind: str, unit: str) -> str | None:
    """The shortest ``"number unit"`` that reads back as exactly ``value``, or None."""
    zero, one = to_si(f"0 {unit}", kind), to_si(f"1 {unit}", kind)
    scale = one - zero
    for number in _shortest((value - zero) / scale):
        # a cheap check first, then the reader itself decides
        text = f"{number} {unit}".strip()
        if abs(float(number) * scale + zero - value) <= 4e-16 * abs(value) and to_si(text, kind) == value:
            return text
    return None


def _digits(text: str) -> int:
    mantissa = text.split()[0].lstrip("-").split("e")[0]
    return len(mantissa.replace(".", "").strip("0")) or 1


def quantity_text(value: float, kind: str) -> str:
    """``value`` [SI] as a quantity string that :func:`~airspring.units.to_si` reads back exactly.

    The shortest number, in a readable unit (:data:`READABLE_UNITS`) when one reads back the very
    same float with no more digits than the SI unit needs, else in the SI unit.
    """
    value = float(value)
    si = _exact(value, kind, unit_of(kind))
    if si is None:  # pragma: no cover - SI is exact for every kind used
        raise InputError(f"{value!r} ({kind}): cannot be written exactly in {unit_of(kind)}")
    for unit in READABLE_UNITS.get(kind, ()):
        text = _exact(value, kind, unit)
        if text is not None and _digits(text) <= _digits(si):
            return text
    return si


def toml_string(text: str) -> str:
    """A TOML basic string (JSON escapes are valid TOML)."""
    return json.dumps(text, ensure_ascii=False)


def toml_key(name: str) -> str:
    """A TOML key: bare if it can be, quoted otherwise."""
    return name if re.fullmatch(r"[A-Za-z0-9_-]+", name) else toml_string(name)


def _line(key: str, value: str, notes: Mapping[str, str], path: str) -> str:
    note = notes.get(path)
    return f"{key} = {value}" + (f"  # {note}" if note else "")


def _quantities(section: str, pairs, notes: Mapping[str, str]) -> list[str]:
    """``key = "value unit"`` lines of ``(key, value, kind)`` triples, skipping None values."""
    out = []
    for key, value, kind in pairs:
        if value is None:
            continue
        if kind == "bool":
            text = "true" if value else "false"
        elif kind == "name":
            text = toml_string(value)
        elif kind == "names":
            if not value:
                continue
            text = "[" + ", ".join(toml_string(v) for v in value) + "]"
        else:
            text = repr(float(value)) if kind == "dimensionless" else toml_string(quantity_text(value, kind))
        out.append(_line(key, text, notes, f"{section}.{key}"))
    return out


def _declared(obj, skip=()) -> list[tuple]:
    """``(key, value, kind)`` of the quantities and names a component declares
    (:func:`~airspring.physics.registry.declared_keys`), in their order; paths and ``skip`` left out."""
    fields = key_fields(type(obj))
    return [(k, getattr(obj, fields.get(k, k)), p.unit) for k, p in declared_keys(type(obj)).items()
            if p.unit != "path" and k not in skip]


def _comment(comment: str | None) -> list[str]:
    return [f"# {c}".rstrip() for c in comment.splitlines()] if comment else []


def _spring_lines(spring: AirSpring, notes: Mapping[str, str]) -> list[str]:
    if spring.table is None:
        return ["[spring]"] + _quantities("spring", _declared(spring), notes)
    if spring.table.source == "table":
        raise InputError("spring.characterization: the spring's table was not read from a CSV file (source = "
                         "'table'); write it as CSV (height, area, volume) and build the table with "
                         "source = its path")
    # the table gives A_s(z) and V_s(z): the keys it replaces are not written; a chart's table
    # (airspring.characterization.chart.ChartTable) is written as spring.chart
    key = getattr(type(spring.table), "CONFIG_KEY", "characterization")
    return (["[spring]"] + _quantities("spring", _declared(spring, TABLE_GIVES), notes)
            + [_line(key, toml_string(spring.table.source), notes, f"spring.{key}")])


def spring_to_toml(spring: AirSpring, *, comment: str | None = None,
                   notes: Mapping[str, str] | None = None) -> str:
    """A ``[spring]`` section for ``spring``, exact (see :func:`suspension_to_toml`).

    Parameters
    ----------
    spring : AirSpring
    comment : str or None
        Written as ``#`` lines before the section.
    notes : mapping of str to str, optional
        Inline comments by key (``{"spring.volume": "identified"}``).
    """
    return "\n".join(_comment(comment) + _spring_lines(spring, notes or {})) + "\n"


def _law_lines(section: str, key: str, name: str | None, law: type, given, notes: Mapping[str, str]) -> list[str]:
    """``law = "name"`` (when named) and the law's own parameters in their declared units."""
    out = [] if name is None else [_line(key, toml_string(name), notes, f"{section}.{key}")]
    return out + _quantities(section, [(k, v, law.parameters[k].unit) for k, v in given], notes)


def _pipe_lines(header: str, section: str, pipe: Pipe, notes: Mapping[str, str]) -> list[str]:
    return ([header] + _law_lines(section, "law", pipe.law, flow_law(pipe.law), sorted(pipe.law_keys.items()), notes)
            + _quantities(section, _declared(pipe, ("law",)), notes))


def _gas_lines(gas: Gas, notes: Mapping[str, str]) -> list[str]:
    return ["[gas]"] + _quantities("gas", _declared(gas, ("thermal",)), notes) + _law_lines(
        "gas", "thermal", None if gas.thermal == default_chamber_law(gas.polytropic_index) else gas.thermal,
        chamber_law(gas.thermal), gas.parameters, notes)


def _load_lines(load: Load, notes: Mapping[str, str]) -> list[str]:
    return ["[load]"] + _quantities("load", _declared(load), notes)


def _vehicle_lines(s: Suspension, notes: Mapping[str, str]) -> list[str]:
    """``[wheel]``, ``[damper]``, ``[stops]``, ``[levelling]`` (those the suspension has)."""
    lines: list[str] = []
    if s.wheel is not None:
        lines += ["", "[wheel]"] + _quantities("wheel", _declared(s.wheel), notes)
    lines += _element_lines(s.damper, s.stops, (), "", notes)
    if s.levelling is not None:
        lines += ["", "[levelling]"] + _quantities("levelling", _declared(s.levelling), notes)
    return lines + _element_lines(None, None, s.forces, "", notes)


def _element_lines(damper, stops, forces, prefix: str, notes: Mapping[str, str]) -> list[str]:
    """The tables of force elements: ``[damper]``, ``[stops]``, ``[spring.friction]``... (a
    further spring's with ``prefix = "chambers.NAME."``: ``[chambers.NAME.damper]``,
    ``[chambers.NAME.friction]``)."""
    lines: list[str] = []
    if damper is not None:
        d = damper
        if d.is_linear:
            lines += ["", f"[{prefix}damper]"] + _quantities("damper", _declared(d), notes)
        else:
            if not d.source:
                raise InputError(f"{prefix}damper: a table not read from a CSV file cannot be written to a config")
            lines += ["", f"[{prefix}damper]", _line("table", toml_string(d.source), notes, f"{prefix}damper.table")]
    if stops is not None:
        lines += ["", f"[{prefix}stops]"] + _quantities("stops", _declared(stops), notes)
    for f in forces:
        from ..physics.force import force_law

        table = f"{prefix}{f.slot}" if prefix else f.key
        lines += ["", f"[{table}]"] + _law_lines(table, "law", f.law, force_law(f.law), sorted(f.given.items()), notes)
    return lines


def _network_lines(net, own, notes: Mapping[str, str]) -> list[str]:
    """The ``[chambers.*]`` and ``[connections.*]`` tables of a network (the first spring's table
    is written by the caller)."""
    lines = []
    for k in net.springs:
        sp = _spring_lines(k.spring, notes)
        lines += ([f"[chambers.{toml_key(k.name)}]", 'kind = "spring"'] + sp[1:] + own("spring", k.spring.thermal)
                  + ([f"pattern = {k.pattern!r}"] if k.pattern != 1.0 else []) + [""])
        elements = _element_lines(k.damper, k.stops, k.forces, f"chambers.{toml_key(k.name)}.", notes)
        lines += elements[1:] + ([""] if elements else [])
    for v in net.volumes:
        lines += ([f"[chambers.{toml_key(v.name)}]"] + _quantities("reservoir", [("volume", v.volume, "volume")], notes)
                  + own("reservoir", v.thermal) + [""])
    for b in net.nodes:
        lines += ([f"[chambers.{toml_key(b.name)}]", f"kind = {toml_string(b.kind)}"]
                  + _quantities(f"chambers.{b.name}", [("pressure", b.pressure, "pressure")], notes) + [""])
    for c in net.connections:
        lines += (_pipe_lines(f"[connections.{toml_key(c.name)}]", f"connections.{c.name}", c.pipe, notes)
                  + [f"from = {toml_string(c.source)}", f"to = {toml_string(c.target)}",
                     f"valve = {c.valve!r}" if isinstance(c.valve, float) else f"valve = {toml_string(c.valve)}", ""])
    return lines


def suspension_to_toml(suspension: Suspension, *, comment: str | None = None, title: str | None = None,
                       description: str | None = None, notes: Mapping[str, str] | None = None) -> str:
    """The config of ``suspension``: ``parse_config(tomllib.loads(text)) == suspension``.

    Parameters
    ----------
    suspension : Suspension
    comment : str or None
        Written as ``#`` lines at the top.
    title, description : str or None
        The config's ``title`` and ``description``.
    notes : mapping of str to str, optional
        Inline comments by key: ``"spring.volume"``, ``"pipes.NAME.restriction"`` (``"pipe.*"`` for
        a single pipe called ``pipe``), ``"load.mass"``...

    Returns
    -------
    str
        TOML text: every field, the spring's characterization as its CSV path.

    Raises
    ------
    InputError
        If the spring's table was not read from a CSV file.
    """
    notes = notes or {}
    lines = _comment(comment)
    if lines:
        lines.append("")
    for key, text in (("title", title), ("description", description)):
        if text is not None:
            lines.append(f"{key} = {toml_string(text)}")
    if title is not None or description is not None:
        lines.append("")
    s = suspension
    keys = chamber_law(s.gas.thermal).chamber_parameters

    def own(table, given):  # the chamber law's keys of a chamber's table
        return _quantities(table, [(k, v, keys[k].unit) for k, v in given], notes)

    net = s.network
    first = _spring_lines(s.spring, notes) + own("spring", s.spring.thermal) + [""]
    if net is not None and net.spring != "spring":  # the first spring as its named chamber
        first[:1] = [f"[chambers.{toml_key(net.spring)}]", 'kind = "spring"']
    lines += first
    lines += _network_lines(net, own, notes) if net is not None else []
    if s.reservoir is not None:
        lines += (["[reservoir]"] + _quantities("reservoir", [("volume", s.reservoir.volume, "volume")], notes)
                  + own("reservoir", s.reservoir.thermal) + [""])
    if len(s.pipes) == 1 and s.pipes[0].name == "pipe":
        lines += _pipe_lines("[pipe]", "pipe", s.pipes[0], notes) + [""]
    else:
        for p in s.pipes:
            lines += _pipe_lines(f"[pipes.{toml_key(p.name)}]", f"pipes.{p.name}", p, notes) + [""]
    lines += _gas_lines(s.gas, notes) + [""]
    lines += _load_lines(s.load, notes)
    lines += _vehicle_lines(s, notes)
    return "\n".join(lines) + "\n"
