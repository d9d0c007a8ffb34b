"""Controllers of the switching valve (:mod:`.controllers`): what a controller measures, the
paper's known-frequency rule, the zero-crossing frequency estimator and the PSD rule for
broadband input; the rules that switch a network's valve states along the lower envelope of their
transmissibilities (:mod:`.envelope`); :mod:`.names` holds the names of the excitation kinds and controllers, importable
without the engines. The simulation that runs them is :mod:`airspring.solvers.switching`."""
