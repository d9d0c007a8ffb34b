"""The physics of the air: the gas and its polytropic chamber law (:mod:`.gas`) and the flow
through the pipe between spring and reservoir, laminar Poiseuille restriction with its Reynolds
and Mach checks (:mod:`.flow`). Pure functions and small value objects, no model assembly."""
