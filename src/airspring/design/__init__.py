"""Design for the switching strategy (Nieto et al. 2008, section 5): choose the spring and
reservoir volumes and a pipe pair over a mass range from a TOML spec. The code lives in
:mod:`.design`; its public names are re-exported here. Note that ``airspring.design.design`` is
therefore the function :func:`design`, not the submodule (use ``sys.modules`` or
``from airspring.design.design import ...`` for the module)."""

from .design import (OBJECTIVES, SPACINGS, DesignResult, DesignSpec, InfeasibleDesignError, ObjectiveOptions,
                     design, load_design_spec, parse_design_spec)

__all__ = ["DesignSpec", "ObjectiveOptions", "DesignResult", "InfeasibleDesignError", "load_design_spec",
           "parse_design_spec", "design", "OBJECTIVES", "SPACINGS"]
