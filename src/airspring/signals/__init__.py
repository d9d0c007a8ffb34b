"""Signals in and out of the suspension: base excitations (sine, step, chirp, stepped sine,
sampled; :mod:`.excitation`), ISO 8608 road profiles and the excitation of driving over them
(:mod:`.road`), the two tracks of a vehicle's road with their left/right coherence and each
corner's input (:mod:`.tracks`), and the ISO 2631-1 comfort weightings (:mod:`.comfort`)."""
