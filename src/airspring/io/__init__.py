"""Files in and out: TOML configs and the built-in presets (:mod:`.config`, :mod:`.presets`),
the shared helpers of sweep and design specs (:mod:`.spec`, :mod:`.keys`), atomic writes and CSV
reading (:mod:`.files`), the spring's characterization tests (:mod:`.spring_tests`), the result protocol and result
tables (:mod:`.results`) and the names of the reported quantities (:mod:`.glossary`). Units are parsed here, at the edge."""
