"""Fitting any named parameters of any model to measured records, with uncertainty and a choice
of physics: records (:mod:`.records`), the model side (:mod:`.model`), the solve (:mod:`.solve`),
intervals and identifiability (:mod:`.uncertainty`), whether the model can describe the records
(:mod:`.adequacy`), variants compared (:mod:`.compare`), the report (:mod:`.report`)."""

from .records import FrequencyRecord, ModalRecord, StepRecord, read_record, read_records
from .solve import FitOptions, FitResult, fit

__all__ = ["FrequencyRecord", "ModalRecord", "StepRecord", "read_record", "read_records", "FitOptions",
           "FitResult", "fit"]
