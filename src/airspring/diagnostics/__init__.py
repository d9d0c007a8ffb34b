"""Run diagnostics: where a run leaves the model's validity.

The pipe flow's Reynolds and Mach numbers and the time it is choked, the pipe's Helmholtz
frequency against the excitation band, the chambers' thermal regime, the spring's stroke and the
body's lift, each found from what the laws declare and gathered into notes that results carry and
warnings issue (:mod:`.validity`; a network's connections' flow notes: :mod:`.connection_notes`); the notes of a linear result, its small-amplitude limit and an
overdamped body mode (:mod:`.linear_notes`); the message of an input that drives the spring out of the
range of its laws (:mod:`.out_of_range`). It stands on the physics alone: the model, the engines and the
analyses call it."""
