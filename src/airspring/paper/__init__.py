"""Nieto et al. (2008) itself: what the paper publishes and the rig identified from it, which
writes the presets (:mod:`.identified`; ``python -m airspring.paper`` regenerates them), the
reproduction of its figures, Table 1 and a report (:mod:`.reproduce`), and the report's section
"Beyond the paper": the same tests with physical pipes, real pipe flow and heat transfer
(:mod:`.beyond`)."""
