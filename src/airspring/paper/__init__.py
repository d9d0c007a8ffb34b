"""Nieto et al. (2008) itself: what the paper publishes and the rig identified from it, which
writes the presets (:mod:`.identified`; ``python -m airspring.paper`` regenerates them), and the
reproduction of its figures, Table 1 and a report (:mod:`.reproduce`)."""
