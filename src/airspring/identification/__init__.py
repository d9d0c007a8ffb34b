"""From measurements to model parameters: fitting A_s(z), V_s(z) to the area and volume tests of
section 2.1 (:mod:`.characterization`; its result in :mod:`.characterization_result`) and
identifying unknown parameters from modal targets by least squares (:mod:`.identify`)."""
