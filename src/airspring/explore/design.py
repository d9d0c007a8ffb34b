"""The design the explorer edits: a config as the TOML reader sees it, one text per key.

A design is a flat mapping ``"section.key" -> text`` (``"spring.height" -> "130 mm"``,
``"pipes.NAME.restriction" -> "1.4e-7 m^3/(Pa*s)"``); :func:`to_data` turns it into the nested
mapping :func:`airspring.config.reader.parse_config` reads, so a design is validated by the config
reader itself and its errors are the reader's messages. :func:`fields` lists every key a design can
have, generated from the schemas (:data:`airspring.config.reader.SCHEMA`, the laws' ``parameters`` from
the registries, :data:`airspring.config.vehicle.VEHICLE_SCHEMA`), which follow from the keys the
components declare (:func:`airspring.physics.registry.key`), with their doc lines. No Bokeh here: the browser app
(:mod:`.app`) is a view of these functions.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from urllib.parse import urlencode

from ..errors import ConfigError, InputError
from ..config.reader import COMPONENTS, SCHEMA, parse_config
from ..config.toml_writer import suspension_to_toml
from ..config.vehicle import VEHICLE_REQUIRED as _VEHICLE_REQUIRED
from ..config.vehicle import VEHICLE_SCHEMA
from ..model.suspension import Suspension
from ..model.vehicle import FORCE_SLOTS
from ..physics.chambers import chamber_law
from ..physics.flow import FLOW_LAWS, default_flow_law, flow_law
from ..physics.registry import declared_keys
from ..units import UNITS

#: A further spring's force-element tables ([chambers.NAME.damper]...).
_ELEMENT_TABLES = ("damper", "stops") + FORCE_SLOTS

__all__ = ["Field", "fields", "from_suspension", "to_data", "build", "error_key", "to_query", "from_query",
           "apply_link", "change", "tables", "add_table", "remove_table", "OPTIONAL_TABLES", "MAX_QUERY_KEYS",
           "MAX_VALUE_CHARS"]

#: Sections of :data:`SCHEMA` that are single tables (pipes are per name).
_TABLES = ("spring", "reservoir", "gas", "load")
#: The most keys a link may carry, and the longest value (longer ones are refused, not parsed).
MAX_QUERY_KEYS = 400
MAX_VALUE_CHARS = 200
#: Keys a design carries that are not quantities (a file name cannot be given in the browser).
_NOT_EDITABLE = {"characterization", "table"}
#: The tables a design may have or not: name -> what the page calls it (``reservoir`` comes with
#: its pipes: a reservoir without a pipe, or a pipe without a reservoir, is no config).
OPTIONAL_TABLES = {"reservoir": "[reservoir] + [pipe]", "wheel": "[wheel]", "damper": "[damper]", "stops": "[stops]",
                   "levelling": "[levelling]"}
#: The query argument of a link that removes tables of the starting design (``remove=stops``).
REMOVE = "remove"


@dataclass(frozen=True)
class Field:
    """One key of a design.

    Attributes
    ----------
    key : str
        ``"section.key"`` or ``"pipes.NAME.key"``.
    section : str
        ``"spring"``, ``"pipes.NAME"``, ...
    kind : str
        A quantity kind of :data:`airspring.units.UNITS`, ``"bool"``, ``"name"``, ``"path"`` or a
        law's unit expression.
    unit : str
        The SI unit shown beside the control (empty: dimensionless, a name or a boolean).
    default : object
        The default as written in a config (None: none, or required).
    doc : str
        One line: what the key is (a law's parameter: its ``doc``; a law's key: the law).
    """

    key: str
    section: str
    kind: str
    unit: str
    default: object = None
    doc: str = ""
    required: bool = False

    @property
    def name(self) -> str:
        """The key within its table."""
        return self.key[len(self.section) + 1:]


def _unit(kind: str) -> str:
    if kind in ("bool", "name", "names", "path", "dimensionless"):
        return ""
    return UNITS.get(kind, kind)


def _field(section: str, name: str, kind: str, default=None, doc: str = "", required: bool = False) -> Field:
    return Field(f"{section}.{name}", section, kind, _unit(kind), default, doc, required)


def _law_name(data: dict, section: str, key: str):
    sec = data.get(section) if "." not in section else data.get("pipes", {}).get(section.split(".", 1)[1])
    value = sec.get(key) if isinstance(sec, dict) else None
    return value if isinstance(value, str) else None


def fields(data: dict) -> list[Field]:
    """Every key a design of this shape can have, in the order of a written config.

    Parameters
    ----------
    data : dict
        The design as nested TOML data (:func:`to_data`): which pipes it has, which laws they
        name, which vehicle tables are present decide the keys of those tables.

    Returns
    -------
    list of Field
    """
    thermal = _law_name(data, "gas", "thermal")
    try:
        claw = chamber_law(thermal) if thermal else None
    except InputError:
        claw = None
    out: list[Field] = []
    for section in _TABLES:
        if section == "reservoir" and "reservoir" not in data:
            continue
        docs = declared_keys(COMPONENTS[section])
        for name, (kind, default) in SCHEMA[section].items():
            if name not in _NOT_EDITABLE:
                out.append(_field(section, name, kind, default, docs[name].doc))
        if claw is not None:
            own = claw.parameters if section == "gas" else claw.chamber_parameters if section != "load" else {}
            for name, p in own.items():
                out.append(_field(section, name, p.unit, p.default, f"{claw.name}: {p.doc}", p.default is None))
        if section == "reservoir":
            out.extend(_pipe_fields(data))
    if "reservoir" not in data:
        out.extend(_pipe_fields(data))
    out.extend(_network_fields(data, claw))
    for table, keys in VEHICLE_SCHEMA.items():
        if table in data:
            docs = declared_keys(COMPONENTS[table])
            out.extend(_field(table, name, kind, default, docs[name].doc,
                              required=f"{table}.{name}" in _VEHICLE_REQUIRED)
                       for name, (kind, default) in keys.items() if name not in _NOT_EDITABLE)
    return out


def _pipe_fields(data: dict) -> list[Field]:
    pipes = data.get("pipes") if isinstance(data.get("pipes"), dict) else {}
    sections = ["pipe"] if "pipe" in data else [f"pipes.{name}" for name in pipes]
    out = []
    for section in sections:
        sec = data["pipe"] if section == "pipe" else pipes[section.split(".", 1)[1]]
        for name, (kind, default) in SCHEMA["pipe"].items():
            out.append(_field(section, name, kind, default, "flow law: " + ", ".join(FLOW_LAWS.names())
                              if name == "law" else declared_keys(COMPONENTS["pipe"])[name].doc))
        given = _law_name(data, section, "law")
        try:
            law = flow_law(given if given else default_flow_law(isinstance(sec, dict) and "restriction" in sec))
        except InputError:
            continue
        for name, p in law.parameters.items():
            if name not in SCHEMA["pipe"]:  # the geometry keys are the table's fields above
                out.append(_field(section, name, p.unit, p.default, f"{law.name}: {p.doc}", p.default is None))
    return out


def _network_fields(data: dict, claw) -> list[Field]:
    """The keys of a network's ``[chambers.NAME]`` (a spring's: ``[spring]``'s; a volume's:
    ``volume`` and the chamber law's) and ``[connections.NAME]`` tables (``from``, ``to``,
    ``valve``, a pipe's keys and its flow law's)."""
    out: list[Field] = []
    chambers = data.get("chambers") if isinstance(data.get("chambers"), dict) else {}
    for name, sec in chambers.items():
        section, spring = f"chambers.{name}", isinstance(sec, dict) and sec.get("kind") == "spring"
        out.append(_field(section, "kind", "name", "volume", 'kind: "spring" (the keys of [spring]), "volume", '
                          '"supply" or "atmosphere" (boundary nodes)'))
        if isinstance(sec, dict) and sec.get("kind") in ("supply", "atmosphere"):  # a node: a supply's pressure
            if sec.get("kind") == "supply":
                out.append(_field(section, "pressure", "pressure", None, "the supply's gauge pressure", True))
            continue
        table = "spring" if spring else "reservoir"
        docs = declared_keys(COMPONENTS[table])
        for key, (kind, default) in SCHEMA[table].items():
            if key not in _NOT_EDITABLE:
                out.append(_field(section, key, kind, default, docs[key].doc))
        for key, p in (claw.chamber_parameters.items() if claw is not None else ()):
            out.append(_field(section, key, p.unit, p.default, f"{claw.name}: {p.doc}", p.default is None))
    connections = data.get("connections") if isinstance(data.get("connections"), dict) else {}
    pipe_docs = declared_keys(COMPONENTS["pipe"])
    for name, sec in connections.items():
        section = f"connections.{name}"
        out += [_field(section, "from", "name", None, "the chamber the mass flow leaves (positive from -> to)", True),
                _field(section, "to", "name", None, "the chamber it enters", True),
                _field(section, "valve", "name", "open", 'the valve: "open", "closed" or an open factor 0..1 '
                       "(scales the mass flow)")]
        for key, (kind, default) in SCHEMA["pipe"].items():
            out.append(_field(section, key, kind, default, "flow law: " + ", ".join(FLOW_LAWS.names())
                              if key == "law" else pipe_docs[key].doc))
        given = sec.get("law") if isinstance(sec, dict) and isinstance(sec.get("law"), str) else None
        try:
            law = flow_law(given if given else default_flow_law(isinstance(sec, dict) and "restriction" in sec))
        except InputError:
            continue
        for key, p in law.parameters.items():
            if key not in SCHEMA["pipe"]:
                out.append(_field(section, key, p.unit, p.default, f"{law.name}: {p.doc}", p.default is None))
    return out


def _text(value) -> str:
    """A TOML value as the text a control shows (a string without quotes)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):  # a list of names (levelling.sensor): separated by commas
        return ", ".join(_text(v) for v in value)
    return value if isinstance(value, str) else repr(value)


def _flatten(data: dict, prefix: str = "") -> dict[str, str]:
    out = {}
    for k, v in data.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = _text(v)
    return out


def from_suspension(suspension: Suspension) -> dict[str, str]:
    """The design of a suspension: every key :func:`suspension_to_toml` writes, as text, and every
    other key of its tables as an empty text (so a table with no key given, ``[stops]`` with its
    default stiffness, stays in the design: an empty text is a key not given of a table present)."""
    data = tomllib.loads(suspension_to_toml(suspension))
    return _complete(_flatten(data), data)


def _complete(design: dict[str, str], data: dict) -> dict[str, str]:
    """``design`` with an empty text for each key of its tables it lacks (:func:`fields`)."""
    out = dict(design)
    for f in fields(data):
        out.setdefault(f.key, "")
    return out


def _section(key: str) -> str:
    """The table of a key: ``"spring"``, ``"pipes.NAME"``, ``"pipe"``..."""
    return ".".join(_split(key)[:-1])


def tables(design: dict[str, str]) -> set[str]:
    """The optional tables (:data:`OPTIONAL_TABLES`) a design has."""
    sections = {_section(k) for k in design}
    return {t for t in OPTIONAL_TABLES if t in sections}


def _members(table: str, key: str) -> bool:
    """Whether ``key`` belongs to the optional table ``table`` (the reservoir's: its pipes too)."""
    sec = _section(key)
    if table == "reservoir":
        return sec in ("reservoir", "pipe") or sec.startswith("pipes.")
    return sec == table


def remove_table(design: dict[str, str], table: str) -> dict[str, str]:
    """The design without an optional table (``"reservoir"``: the reservoir and its pipes, a
    closed spring)."""
    if table not in OPTIONAL_TABLES:
        raise InputError(f"table {table!r}: not one that can be removed; choose one of {', '.join(OPTIONAL_TABLES)}")
    return {k: v for k, v in design.items() if not _members(table, k)}


def add_table(design: dict[str, str], table: str) -> dict[str, str]:
    """The design with an optional table added, each of its keys an empty text (defaults apply;
    a required key's message then names it beside its control). ``"reservoir"`` adds one pipe,
    ``[pipe]``, when the design has none."""
    if table not in OPTIONAL_TABLES:
        raise InputError(f"table {table!r}: not one that can be added; choose one of {', '.join(OPTIONAL_TABLES)}")
    if table in tables(design):
        return dict(design)
    try:
        data = to_data(design)
    except ConfigError:
        data = {}
    data[table] = {}
    if table == "reservoir" and "pipe" not in data and "pipes" not in data:
        data["pipe"] = {}
    out = dict(design)
    for f in fields(data):
        if _members(table, f.key):
            out.setdefault(f.key, "")
    return out


def _is_law_key(key: str) -> bool:
    sec, name = _section(key), _split(key)[-1]
    return (name == "law" and (sec == "pipe" or sec.startswith("pipes."))) or key == "gas.thermal"


def change(design: dict[str, str], key: str, text: str) -> dict[str, str]:
    """The design with ``key`` set to ``text``. A law's key (a pipe's ``law``, ``gas.thermal``)
    that names a known law (or is emptied: the default law) takes the table's keys to that law's:
    the keys the new law does not have are dropped, the ones it adds appear as empty texts (their
    defaults, or a required key's message). An unknown law keeps the keys (its error is shown)."""
    out = dict(design)
    out[key] = text
    if not _is_law_key(key):
        return out
    try:
        before = {f.key for f in fields(to_data(design))}
        data = to_data(out)
    except ConfigError:
        return out
    name = str(_value(text)) if text.strip() else None
    try:
        if name is not None:
            (chamber_law if key == "gas.thermal" else flow_law)(name)
    except InputError:
        return out
    after = fields(data)
    keys = {f.key for f in after}
    for k in before - keys:
        out.pop(k, None)
    for f in after:
        out.setdefault(f.key, "")
    return out


def _value(text: str):
    """A control's text as a TOML value: a number or boolean where it reads as one, else a string."""
    t = text.strip()
    if t.startswith('"') and t.endswith('"') and len(t) >= 2:
        return t[1:-1]
    if re.fullmatch(r"[+-]?(\d[\d_]*(\.\d*)?|\.\d+)([eE][+-]?\d+)?|true|false|[+-]?(inf|nan)", t):
        try:
            return tomllib.loads(f"v = {t}")["v"]
        except tomllib.TOMLDecodeError:
            pass
    return t


def _split(key: str) -> list[str]:
    """``"pipes.NAME.key"`` -> ``["pipes", "NAME", "key"]`` (a name may hold dots; so for
    ``chambers.NAME.key`` and ``connections.NAME.key``); else section, key."""
    for top in ("pipes", "chambers", "connections"):
        if key.startswith(top + "."):
            head, _, last = key[len(top) + 1:].rpartition(".")
            name, _, slot = head.rpartition(".")
            if top == "chambers" and name and slot in _ELEMENT_TABLES:  # a further spring's [chambers.NAME.damper]
                return [top, name, slot, last]
            return [top, head, last] if head else [top, last]
    parts = key.split(".")
    if len(parts) == 3 and parts[0] == "spring" and parts[1] in FORCE_SLOTS:  # spring.friction.key...
        return parts
    return key.split(".", 1) if "." in key else [key]


def to_data(design: dict[str, str]) -> dict:
    """The nested TOML data of a design; empty texts are keys not given.

    Raises
    ------
    ConfigError
        A key that does not name a table's key (``"spring"`` alone, or an empty part).
    """
    data: dict = {}
    for key, text in design.items():
        parts = _split(key)
        if len(parts) < 2 or not all(parts):
            raise ConfigError(f"{key!r}: not a config key; keys are section.key, e.g. spring.height, "
                              f"or pipes.NAME.key")
        node = data
        for p in parts[:-1]:
            child = node.setdefault(p, {})
            if not isinstance(child, dict):
                raise ConfigError(f"{key!r}: {'.'.join(parts[:-1])} is a value, not a table")
            node = child
        if parts[-1] in node and isinstance(node[parts[-1]], dict):
            raise ConfigError(f"{key!r}: {key} is a table, not a value")
        if text is None or not str(text).strip():
            continue
        node[parts[-1]] = _value(str(text))
    return data


def build(design: dict[str, str]) -> tuple[Suspension | None, str | None, str | None]:
    """The suspension of a design, validated by the config reader.

    Returns
    -------
    suspension : Suspension or None
        None when the design is invalid.
    message : str or None
        The config reader's message.
    key : str or None
        The key the message names (:func:`error_key`), to show it beside its control.
    """
    try:
        data = to_data(design)
        return parse_config(data, source="design"), None, None
    except (ConfigError, InputError) as exc:
        msg = str(exc)
        return None, msg, error_key(msg, design)
    except (ValueError, TypeError, OverflowError, ArithmeticError) as exc:  # a value no reader check caught
        msg = f"invalid design: {type(exc).__name__}: {exc}"
        return None, msg, error_key(msg, design)


def error_key(message: str, design: dict[str, str]) -> str | None:
    """The key of ``design`` that a message names first (the config reader starts its messages
    with the key), or None."""
    best, where = None, len(message) + 1
    for key in sorted(design, key=len, reverse=True):  # pipes.a.b before pipes.a
        m = re.search(r"(?<![\w.])" + re.escape(key) + r"(?![\w])", message)
        if m and m.start() < where:
            best, where = key, m.start()
    return best


def to_query(design: dict[str, str], base: dict[str, str] | None = None) -> str:
    """The design as a URL query string, so a link reopens it.

    Without ``base``: every non-empty key. With ``base`` (the starting design): only what differs
    from it, for :func:`apply_link` -- the keys whose text differs (an emptied key as ``key=``),
    and the optional tables the design lacks as ``remove=TABLE``.
    """
    if base is None:
        return urlencode([(k, v) for k, v in design.items() if v is not None and str(v).strip()])
    gone = sorted(tables(base) - tables(design))
    pairs = [(k, "" if v is None else str(v)) for k, v in design.items()
             if k not in base or str(base[k]) != str(v or "")]
    pairs += [(k, "") for k, v in base.items() if k not in design and str(v).strip()
              and not any(_members(t, k) for t in gone)]
    return urlencode(pairs + [(REMOVE, t) for t in gone])


def apply_link(base: dict[str, str], arguments: dict) -> tuple[dict[str, str], str | None]:
    """The design a link opens: the starting design ``base`` with the link's keys changed (a
    link's keys change only those keys; ``remove=TABLE`` removes an optional table first), then
    the keys of the tables it names completed (:func:`from_query` gives the keys and the message).
    An emptied key that no table of the result has is dropped (a key of a law the link changed)."""
    removed = arguments.get(REMOVE, arguments.get(REMOVE.encode(), []))
    keys, message = from_query({k: v for k, v in arguments.items() if k not in (REMOVE, REMOVE.encode())})
    design = dict(base)
    for raw in removed if isinstance(removed, (list, tuple)) else [removed]:
        name = raw.decode("utf-8", "replace") if isinstance(raw, bytes) else str(raw)
        if name in OPTIONAL_TABLES:
            design = remove_table(design, name)
        else:
            note = f"remove={name[:40]!r} (not an optional table: {', '.join(OPTIONAL_TABLES)}) was ignored"
            message = f"{message}; {note}" if message else f"the link's {note}"
    for k, v in keys.items():
        design = change(design, k, v) if _is_law_key(k) else {**design, k: v}
    try:
        data = to_data(design)
    except ConfigError:
        return design, message
    known = {f.key for f in fields(data)}
    design = {k: v for k, v in design.items() if k in known or str(v).strip()}
    return _complete(design, data), message


def from_query(arguments: dict) -> tuple[dict[str, str], str | None]:
    """A design from a request's query arguments (``{key: [bytes, ...]}``, as Tornado gives them).

    Returns
    -------
    design : dict
        The keys given (the last value of a repeated key); empty when the link carries none.
    message : str or None
        Why arguments were dropped (too many, too long, not UTF-8), or None.
    """
    design, dropped = {}, []
    for key, values in list(arguments.items())[:MAX_QUERY_KEYS]:
        raw = values[-1] if isinstance(values, (list, tuple)) and values else values
        try:
            text = raw.decode("utf-8") if isinstance(raw, bytes) else str(raw)
            name = key.decode("utf-8") if isinstance(key, bytes) else str(key)
        except UnicodeDecodeError:
            dropped.append("a value that is not UTF-8")
            continue
        if len(text) > MAX_VALUE_CHARS or len(name) > MAX_VALUE_CHARS:
            dropped.append(f"{name[:40]!r} (longer than {MAX_VALUE_CHARS} characters)")
            continue
        if "\x00" in text or "\x00" in name:
            dropped.append(f"{name[:40]!r} (a NUL character)")
            continue
        design[name] = text
    if len(arguments) > MAX_QUERY_KEYS:
        dropped.append(f"{len(arguments) - MAX_QUERY_KEYS} keys beyond the first {MAX_QUERY_KEYS}")
    return design, ("the link's " + "; ".join(dropped) + " were ignored") if dropped else None
