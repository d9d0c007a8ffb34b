"""The physics of the air: the gas and its polytropic chamber law (:mod:`.gas`) and the flow
through the pipe between spring and reservoir, laminar Poiseuille restriction with its Reynolds
and Mach checks (:mod:`.flow`), the ISO 6358 orifice (:mod:`.orifice`). Pure functions and small
value objects, no model assembly.

The built-in law modules are imported here, so that their laws are in the registries whenever
any part of :mod:`airspring.physics` is (a config naming ``law = "orifice"`` finds it).
"""

from . import orifice  # noqa: F401  (registers the "orifice" flow law)
