"""Ground utilities for files and tables, used by every room above: atomic writes and CSV reading
with units in the headers (:mod:`.files`), the result protocol and result tables as CSV
(:mod:`.results`), the names and units of the reported quantities (:mod:`.glossary`) and tables as
text (:mod:`.tables`). Reading configs into components is :mod:`airspring.config`'s job."""
