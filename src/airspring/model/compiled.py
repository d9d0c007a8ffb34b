"""The model core compiled: the right-hand side and dense Jacobian of one design in numba code.

The Python core (:meth:`airspring.model.core.Model.evaluate`) stays the reference; this is its
fast form for the time-marching engine ``"compiled"`` (:func:`airspring.solvers.simulate.march`).
It is assembled from the laws' compiled forms (:meth:`airspring.physics.registry.Law.compiled`:
numba kernels with fixed signatures and a packed parameter vector,
:mod:`airspring.physics.kernels`) by :mod:`airspring.model.assembly`, which serves all the
built-in laws (by code) and is compiled once and cached on disk by numba (``cache=True``): later
runs load machine code instead of compiling. For a plug-in law's kernels a copy of that module
bound to them is written into the cache directory and compiled once the same way.

On the compiled path (:func:`unsupported` says why a model is not):

* rigs: ``mass``, ``stiffness``, ``quarter`` (the quarter car, its one-sided tyre) and ``ports``
  (each spring of a network driven through its own states, :class:`~airspring.model.rigs.PortsRig`);
* a spring with linear ``A_s(z)``, ``V_s(z)`` or a characterization table (its PCHIP
  interpolants), closed, with one pipe to a reservoir, or in a network of chambers and connections
  (:mod:`airspring.model.network`); the levelling valve (its sensor lags,
  its two ISO 6358 valves' smooth openings, the air counters);
* every chamber and flow law with a compiled form: all the built-in ones (isothermal,
  polytropic, adiabatic, heat_transfer; nieto2008, laminar and pipe with or without inertance,
  orifice), and a plug-in law that defines :meth:`~airspring.physics.registry.Law.compiled`;
* every force law with a compiled form (:mod:`airspring.physics.force_kernels`): all the built-in
  ones (damper, damper_table, stops, kelvin_voigt, berg, dahl, lugre, maxwell, fractional), their
  states after all others, and a plug-in force law that defines
  :meth:`~airspring.physics.registry.Law.compiled` (kernels ``force`` and ``state_rates``).

Cache directory: ``$AIRSPRING_CACHE_DIR``, else ``$XDG_CACHE_HOME/airspring`` (``~/.cache``), else
the temporary directory when that is not writable.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["CompiledModel", "unsupported", "pack", "cache_dir", "load_generated"]

#: The interface methods whose override in a plug-in subclass voids an inherited compiled form.
_FLOW_METHODS = ("mass_flow", "state_rates", "_drive", "_coefficient", "_scales", "compiled")
_CHAMBER_METHODS = ("pressure", "temperature", "state_rates", "compiled")
_FORCE_METHODS = ("force", "state_rates", "compiled", "_delta", "_g", "_bdot", "_branches")
#: Codes of plug-in force laws in a generated assembly: this plus their index among the model's.
PLUGIN_FORCE = 100


def _compiled_form(law, methods):
    """The law's :class:`Compiled` form, or None when it has none or a subclass outside airspring
    overrides an interface method below the class that defines ``compiled``."""
    cls = type(law)
    mro = cls.__mro__
    owner = next((c for c in mro if "compiled" in c.__dict__), None)
    if owner is None:
        return None
    for c in mro[:mro.index(owner)]:
        if not c.__module__.startswith("airspring.") and any(m in c.__dict__ for m in methods):
            return None
    return law.compiled()


def _rig_codes() -> dict:
    """The rigs the kernel has (exactly these classes: a subclass may change the physics), by code."""
    from .rigs import MassRig, PortsRig, QuarterCarRig, StiffnessRig

    return {MassRig: 0.0, StiffnessRig: 1.0, QuarterCarRig: 2.0, PortsRig: 3.0}


_RIG_CODES = _rig_codes()


def unsupported(model) -> str | None:
    """Why ``model`` (:class:`~airspring.model.core.Model`) cannot use the compiled engine, or None."""
    if type(model.rig) not in _RIG_CODES:
        return f"rig {model.rig.name!r} (the compiled engine has the mass, stiffness and ports rigs and the quarter car)"
    if _compiled_form(model.chamber_laws[0], _CHAMBER_METHODS) is None:
        return f"chamber law {type(model.chamber_laws[0]).__name__} has no compiled form"
    forms = []
    for law, _, _ in model.connections:
        form = _compiled_form(law, _FLOW_METHODS)
        if form is None:
            return f"flow law {type(law).__name__} has no compiled form"
        forms.append(form)
    if any(not g.linear for g in model.spring_geometries):
        return "a further spring with a characterization table (the compiled engine has linear laws for them)"
    codes = _flow_codes(forms)
    if codes is None:
        return "connections with different flow laws, one of them a plug-in (a plug-in flow law serves all connections)"
    if len(set(codes)) > 1 and _codes(_kernels(_compiled_form(model.chamber_laws[0], _CHAMBER_METHODS),
                                             forms[0])) is None:
        return "connections with different flow laws and a plug-in chamber law (its assembly has one flow law)"
    for slot, law in zip(model.elements.slots, model.elements.laws):
        if _compiled_form(law, _FORCE_METHODS) is None:
            where = f"[spring.{slot}]" if slot in ("friction", "rubber") else f"[{slot}]"
            return f"force law {law.name!r} ({type(law).__name__}) of {where} has no compiled form"
    return None


def cache_dir() -> Path:
    """Where the generated assemblies (and numba's cache of them) live."""
    given = os.environ.get("AIRSPRING_CACHE_DIR")
    base = Path(given) if given else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "airspring"
    for d in (base / "compiled", Path(tempfile.gettempdir()) / f"airspring-{os.getuid()}" / "compiled"):
        try:
            d.mkdir(parents=True, exist_ok=True)
            if os.access(d, os.W_OK):
                return d
        except OSError:
            continue
    raise OSError(f"no writable cache directory for the compiled model (tried {base / 'compiled'})")


_MODULES: dict = {}
#: The kernel slots of the assembly, with their arguments after the law's code.
_SLOTS = {"chamber_pressure": "m, V, q, par, out", "chamber_temperature": "m, V, q, par, out",
          "chamber_state_rates": "m, V, q, power, par, out",
          "flow_mass_flow": "p_up, p_down, q, T, par, out", "flow_state_rates": "p_up, p_down, q, T, par, out"}


def _ref(fn) -> tuple[str, str]:
    py = getattr(fn, "py_func", fn)
    return py.__module__, py.__name__


def _codes(kernels: dict):
    """``(chamber code, flow code)`` when every kernel is a built-in one, else None."""
    from ..physics import kernels as k

    ch = (kernels["chamber_pressure"], kernels["chamber_temperature"], kernels["chamber_state_rates"])
    fl = (kernels["flow_mass_flow"], kernels["flow_state_rates"])
    if ch in k.BUILTIN_CHAMBER and fl in k.BUILTIN_FLOW:
        return k.BUILTIN_CHAMBER.index(ch), k.BUILTIN_FLOW.index(fl)
    return None


def _flow_codes(forms) -> list | None:
    """Each connection's flow-law code (its index in
    :data:`~airspring.physics.kernels.BUILTIN_FLOW`) when every one is built in; zeros when all share
    one plug-in's kernels (its generated assembly ignores the code); None for a mix."""
    from ..physics import kernels as k

    pairs = [(f.kernels["mass_flow"], f.kernels["state_rates"]) for f in forms]
    if all(p in k.BUILTIN_FLOW for p in pairs):
        return [k.BUILTIN_FLOW.index(p) for p in pairs]
    if len(set(pairs)) == 1:
        return [0] * len(pairs)
    return None


def force_codes(forms) -> tuple[list, list]:
    """``(codes, plug-ins)`` of the force elements' compiled forms: each element's code, its index
    in :data:`~airspring.physics.force_kernels.BUILTIN_FORCE` for a built-in law's kernels, else
    :data:`PLUGIN_FORCE` plus its index among the plug-ins ``[(force, state_rates)...]`` (one
    entry per distinct pair)."""
    from ..physics.force_kernels import BUILTIN_FORCE

    codes, plug = [], []
    for form in forms:
        pair = (form.kernels["force"], form.kernels["state_rates"])
        if pair in BUILTIN_FORCE:
            codes.append(BUILTIN_FORCE.index(pair))
            continue
        if pair not in plug:
            plug.append(pair)
        codes.append(PLUGIN_FORCE + plug.index(pair))
    return codes, plug


def _force_lines(plug) -> list:
    """The generated copy's force-law slots: the plug-ins' kernels by code, else the built-ins'."""
    lines = []
    for slot, k, builtin in (("force_force", 0, "builtin_force"), ("force_state_rates", 1, "builtin_force_state_rates")):
        lines += [f"from airspring.physics.force_kernels import {builtin} as _{slot}_builtin  # noqa: E402"]
        body = []
        for i, pair in enumerate(plug):
            m, f = _ref(pair[k])
            lines += [f"from {m} import {f} as _{slot}_{i}  # noqa: E402"]
            body += [f"    {'if' if i == 0 else 'elif'} code == {PLUGIN_FORCE + i}:",
                     f"        _{slot}_{i}(z, zd, q, par, out)"]
        body += (["    else:", f"        _{slot}_builtin(code, z, zd, q, par, out)"] if body
                 else [f"    _{slot}_builtin(code, z, zd, q, par, out)"])
        lines += ["", "", "@_jit", f"def {slot}(code, z, zd, q, par, out):", *body, "", ""]
    return lines


def _assembly(kernels: dict, plug=()):
    """The assembly module for the kernels ``{slot: dispatcher}`` and the plug-in force laws'
    kernels ``plug`` (:func:`force_codes`): :mod:`.assembly` itself for the built-in laws, else a
    copy of it bound to the given kernels (generated into :func:`cache_dir`, imported once per
    process)."""
    if _codes(kernels) is not None and not plug:
        from . import assembly as builtin

        return builtin
    refs = tuple(_ref(kernels[s]) for s in _SLOTS) + tuple(_ref(f) for pair in plug for f in pair)
    if refs in _MODULES:
        return _MODULES[refs]
    from . import assembly as template
    import numba

    src = inspect.getsource(template)
    head, rest = src.split("# --- kernels ---\n", 1)
    _, tail = rest.split("# --- end kernels ---\n", 1)
    lines = []
    for (slot, args), (m, f) in zip(_SLOTS.items(), refs):
        lines += [f"from {m} import {f} as _{slot}  # noqa: E402", "", "", "@_jit",
                  f"def {slot}(code, {args}):", f"    _{slot}({args})", "", ""]
    lines += _force_lines(plug)
    text = head + "# --- kernels ---\n" + "\n".join(lines) + "# --- end kernels ---\n" + tail
    # the name covers the template, the kernels' sources and numba's version: a change in any
    # makes a new file (numba's cache does not track the functions a cached one calls)
    h = hashlib.sha256(text.encode())
    h.update(numba.__version__.encode())
    for m in sorted({m for m, _ in refs} | {"airspring.physics.force_kernels", "airspring.model.levelling_kernel"}):
        try:
            h.update(inspect.getsource(sys.modules[m]).encode())
        except (KeyError, OSError, TypeError):
            h.update(m.encode())
    mod = load_generated(f"airspring_assembly_{h.hexdigest()[:16]}", text)
    _MODULES[refs] = mod
    return mod


def load_generated(name: str, text: str):
    """The module ``name`` of source ``text``, written (atomically) into :func:`cache_dir` if it is
    not there yet and imported from there, so that numba's ``cache=True`` caches its functions
    beside it. ``name`` must change with ``text`` (the callers hash it)."""
    path = cache_dir() / f"{name}.py"
    if not path.exists():
        from ..io.files import atomic_write

        with atomic_write(path) as f:
            f.write(text)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _table_block(geo) -> list:
    """The spring's characterization table of design 0 as its two PCHIP piecewise cubics (the
    ``PchipInterpolator`` objects of :class:`~airspring.model.components.SpringTable`):
    ``[m, breaks (m + 1), area coefficients (m x 4, highest power first), volume's]``; empty for
    linear laws."""
    if geo.linear:
        return []
    table = geo.springs[int(np.asarray(geo.index).reshape(-1)[0])].table
    if table is None:
        return []
    a, v = table._a, table._v
    m = a.x.size - 1
    return [float(m), *map(float, a.x), *map(float, a.c.T.ravel()), *map(float, v.c.T.ravel())]


def _levelling_block(model) -> list:
    """The levelling valve of design 0 (:class:`~airspring.model.levelling_valve.LevellingValve`):
    ``[stages, 1/(stage time constant), z0, dead band, opening width, supply pressure, p_atm,
    chamber, first state, fill orifice (7), exhaust orifice (7), number of sensed springs, then per
    sensed spring its index and ride height]``; empty without one."""
    lv = model.levelling
    if lv is None:
        return []
    f0 = lambda x: float(np.asarray(x, float).reshape(-1)[0])  # noqa: E731
    return ([float(lv.stages), f0(lv.rate), f0(lv.z0), f0(lv.dead_band), f0(lv.width), f0(lv.p_supply),
             f0(lv.p_atm), float(lv.chamber), float(lv.start)]
            + list(lv.fill.compiled().params) + list(lv.exhaust.compiled().params)
            + [float(len(lv.sensors))] + [x for k, z0 in zip(lv.sensors, lv.z0s) for x in (float(k), f0(z0))])


def _force_block(model, forms, codes) -> list:
    """The force elements' block of P (layout: :mod:`.assembly`) of their compiled ``forms`` and
    ``codes`` (:func:`force_codes`)."""
    el = model.elements
    ne = len(el.laws)
    mq = max([len(law.state_names) for law in el.laws] + [0])
    head, pars, o = [float(mq)], [], 1 + 6 * ne
    for law, sl, form, code, sp in zip(el.laws, el.states, forms, codes, el.springs):
        p = [float(x) for x in np.asarray(form.params, float).reshape(-1)]
        head += [float(code), float(sl.start), float(sl.stop - sl.start), float(o), float(len(p)), float(sp)]
        pars += p
        o += len(p)
    return head + pars


def _network_blocks(model, chamber_forms, flow_forms, fcodes, base) -> tuple[list, list]:
    """The chambers' and the connections' blocks of P (layout: :mod:`.assembly`) of design 0, the
    chambers' block starting at ``base``."""
    f0 = lambda x: float(np.asarray(x, float).reshape(-1)[0])  # noqa: E731
    L = model.layout
    nch = len(model.chamber_laws)
    head, pars, o = [], [], base + 4 * (nch + len(L.node_air))
    for i, form in enumerate(chamber_forms):
        p = [float(x) for x in form.params]
        V = model.fixed_volume[i]
        head += [float(L.chamber_mass[i]), float(o), float(len(p)), -1.0 - i if V is None else f0(V)]
        pars += p
        o += len(p)
    for k, j in enumerate(L.node_air):  # boundary nodes (model/nodes.py): volume slot 0, parameters [P, T]
        head += [float(j), float(o), 2.0, 0.0]
        pars += [f0(model.nodes.pressure[k]), f0(model.nodes.temperature[k])]
        o += 2
    chambers = head + pars
    base += len(chambers)
    head, pars, o = [], [], base + 9 * len(model.connections)
    for k, ((law, a, b), form, code) in enumerate(zip(model.connections, flow_forms, fcodes)):
        p = [float(x) for x in form.params]
        sl = L.connection_states[k]
        hot = bool(model.thermal) and bool(getattr(law, "uses_temperature", False))
        head += [float(a), float(b), float(code), float(sl.start), float(sl.stop - sl.start), float(o),
                 float(len(p)), f0(model.open[k]), float(hot)]
        pars += p
        o += len(p)
    return chambers, head + pars


def pack(model, chamber_forms, flow_forms, ccode=0, force_forms=None, fcodes=None) -> np.ndarray:
    """The packed parameter vector P of design 0 of ``model`` (layout: :mod:`.assembly`): its
    chambers' and connections' compiled forms, the chamber law's code; the force elements' compiled
    forms and codes (:func:`force_codes`) default to their laws'."""
    from .assembly import HEADER

    rig, geo, el = model.rig, model.geometry, model.elements
    f0 = lambda x: float(np.asarray(x, float).reshape(-1)[0])  # noqa: E731
    rig_block = rig.packed()
    geo_block = [f0(geo.z0), f0(geo.A0), f0(geo.lam), f0(geo.V0), f0(geo.kap)]
    if force_forms is None:
        force_forms = [_compiled_form(law, _FORCE_METHODS) for law in el.laws]
        fcodes = force_codes(force_forms)[0]
    elem = _force_block(model, force_forms, fcodes)
    claw = model.chamber_laws[0]
    thermal = bool(model.thermal)
    misc = [f0(model.p_atm), f0(model.blend), 0.0, f0(claw.cp) if thermal else 0.0, 0.0]
    base = HEADER + len(rig_block) + len(geo_block)
    chambers, links = _network_blocks(model, chamber_forms, flow_forms, _flow_codes(flow_forms), base)
    springs = [x for k, (g, pk) in enumerate(zip(model.spring_geometries, model.pattern), 1)
               for x in (f0(g.z0), f0(g.A0), f0(g.lam), f0(g.V0), f0(g.kap), f0(pk), float(k))]
    blocks = [rig_block, geo_block, chambers, links, springs, elem, misc, _table_block(geo), _levelling_block(model)]
    offs, o = [], HEADER
    for b in blocks:
        offs.append(o)
        o += len(b)
    extra = [float(offs[7]) if blocks[7] else 0.0, float(offs[8]) if blocks[8] else 0.0]
    offs = offs[:7]
    mqf = max([len(law.state_names) for law, _, _ in model.connections] + [0])
    head = [_RIG_CODES[type(rig)], float(len(model.chamber_laws) + len(model.layout.node_air)), float(thermal),
            float(len(model.connections)),
            float(len(el.laws)), float(el.uses_rate), float(len(claw.state_names)), float(mqf),
            *map(float, offs), float(model.n), float(ccode), float(len(model.spring_geometries)), *extra]
    assert len(head) == HEADER
    return np.array(head + [x for b in blocks for x in b], float)


def _kernels(chamber, flow) -> dict:
    """The kernel slots of an assembly for a chamber law's and a flow law's compiled forms (flow
    None: no connection)."""
    if flow is None:
        from ..physics import kernels as k

        kern = {"mass_flow": k.poiseuille_mass_flow, "state_rates": k.no_state_rates}
    else:
        kern = flow.kernels
    return {"chamber_pressure": chamber.kernels["pressure"], "chamber_temperature": chamber.kernels["temperature"],
            "chamber_state_rates": chamber.kernels["state_rates"],
            "flow_mass_flow": kern["mass_flow"], "flow_state_rates": kern["state_rates"]}


class CompiledModel:
    """Design 0 of a :class:`~airspring.model.core.Model` as compiled code.

    Parameters
    ----------
    model : Model
        A structure :func:`unsupported` accepts (else ValueError naming what is missing).

    Attributes
    ----------
    P : ndarray
        The packed parameters.
    n : int
        Number of states.
    """

    def __init__(self, model) -> None:
        why = unsupported(model)
        if why is not None:
            raise ValueError(f"the compiled engine does not support this model: {why}")
        chambers = [_compiled_form(law, _CHAMBER_METHODS) for law in model.chamber_laws]
        flows = [_compiled_form(law, _FLOW_METHODS) for law, _, _ in model.connections]
        kernels = _kernels(chambers[0], flows[0] if flows else None)
        forces = [_compiled_form(law, _FORCE_METHODS) for law in model.elements.laws]
        fcodes, plug = force_codes(forces)
        self.module = _assembly(kernels, plug)
        self.P = pack(model, chambers, flows, (_codes(kernels) or (0, 0))[0], forces, fcodes)
        self.n = model.n
        self._rates = np.zeros(self.n)
        self._J = np.zeros((self.n, self.n + 2))
        self.evaluate_kernel = self.module.evaluate
        self.height_kernel = self.module.height

    def evaluate(self, u, e: float, edot: float = 0.0, jacobian: bool = False):
        """``(rates (n,), J (n, n + 2) or None)`` at states u (n,), input e [m] and its rate
        edot [m/s]; J's last two columns are d/de and d/d(edot)."""
        rates = np.zeros(self.n)
        J = np.zeros((self.n, self.n + 2))
        self.evaluate_kernel(np.ascontiguousarray(u, float), float(e), float(edot), self.P, rates, J, jacobian)
        return rates, (J if jacobian else None)

    def height(self, u, e: float) -> float:
        """Spring height z [m]."""
        return float(self.height_kernel(np.ascontiguousarray(u, float), float(e), self.P))
