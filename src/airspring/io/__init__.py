"""Files in and out: TOML configs and the built-in presets (:mod:`.config`, :mod:`.presets`), the
vehicle tables of a config (:mod:`.vehicle_config`), the one TOML writer of configs, the exact
inverse of the reader (:mod:`.toml_writer`), the shared helpers of sweep and design specs
(:mod:`.spec`, :mod:`.keys`), atomic writes and CSV reading (:mod:`.files`), the result protocol and result tables as CSV
(:mod:`.results`), the names and units of the reported quantities (:mod:`.glossary`) and tables as
text (:mod:`.tables`). Units are parsed here, at the edge."""
