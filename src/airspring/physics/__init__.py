"""The physics of the air: the gas, its viscosity and the name of its chamber law (:mod:`.gas`);
the chamber laws, a chamber's pressure from its states (:mod:`.chambers`: isothermal, polytropic,
adiabatic, heat transfer); the flow-law contract (:mod:`.flow_law`: :class:`FlowLaw`, the :class:`FlowEval` record, the
pipe's Reynolds and Mach numbers) and the built-in flow laws through a connection (:mod:`.flow`: ``nieto2008``,
``laminar``, ``pipe`` and the air column's inertance), the numerics of compressible pipe flow
(:mod:`.pipe_flow`) and the ISO 6358 orifice (:mod:`.orifice`); the force-law contract (:mod:`.force_law`:
:class:`ForceLaw`, the :class:`ForceEval` record, the describing function) and the built-in force laws
beside the spring (:mod:`.force`: the damper, the stops and their registry; :mod:`.friction`: Berg's, Dahl's and the LuGre friction; :mod:`.rubber`: the
Maxwell and fractional rubber elements; :mod:`.emergency`: the emergency spring in series with the bellows;
:mod:`.hysteresis`: rate-independent laws as operators of the path,
Berg's exactly); the registries of named laws
(:mod:`.registry`) and the built-in laws' compiled kernels (:mod:`.kernels`, :mod:`.force_kernels`). Pure
functions and
small value objects, no model assembly.

The built-in law modules are imported here, so that their laws are in the registries whenever
any part of :mod:`airspring.physics` is (a config naming ``law = "orifice"`` finds it)."""

from . import force, orifice  # noqa: F401  (registers the "orifice" flow law and the force laws)
