"""Fitting any named parameters of any model to measured records, with uncertainty and a choice
of physics: records (:mod:`.records`), the model side (:mod:`.model`), the solve (:mod:`.solve`),
intervals and identifiability (:mod:`.uncertainty`), whether the model can describe the records
(:mod:`.adequacy`), variants compared (:mod:`.compare`), the report (:mod:`.report`); and
identification from modes, the same machinery solved exactly from many starts (:mod:`.identification`).

The re-exports are lazy (PEP 562): the command line's parser reads the record kinds from
:mod:`.records` without importing the solve and the model side (start-up of every command)."""

from ..lazy import lazy_exports

#: Public name -> the module (relative to this package) that defines it.
_LAZY = {
    **dict.fromkeys(("FrequencyRecord", "ModalRecord", "StepRecord", "LoopRecord", "read_record", "read_records"),
                    ".records"),
    **dict.fromkeys(("FitOptions", "FitResult", "fit"), ".solve"),
    **dict.fromkeys(("IdentificationResult", "Unknown", "identify"), ".identification"),
}

__all__ = ["FrequencyRecord", "ModalRecord", "StepRecord", "LoopRecord", "read_record", "read_records", "FitOptions",
           "FitResult", "fit", "IdentificationResult", "Unknown", "identify"]

__getattr__, __dir__ = lazy_exports(__name__, globals(), _LAZY, __all__)
