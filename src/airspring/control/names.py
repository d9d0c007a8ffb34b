"""The names the switching strategy's evaluation accepts: its excitation kinds and the controllers
of its switching run. Plain tuples with no imports, so the command line can offer them as choices
without loading the engines; :mod:`airspring.analysis.strategy` validates against the same ones."""

__all__ = ["KINDS", "CONTROLLERS"]

#: Excitation kinds of :func:`airspring.analysis.strategy.evaluate_strategy`.
KINDS = ("stepped", "chirp", "startstop", "road")
#: Controllers of the switching run: the known-frequency rule, the zero-crossing estimate, the PSD rule.
CONTROLLERS = ("known", "estimated", "psd")
