"""Controllers of the switching valve (:mod:`.controllers`): what a controller measures, the
paper's known-frequency rule, the zero-crossing frequency estimator and the PSD rule for
broadband input. The simulation that runs them is :mod:`airspring.solvers.switching`."""
