PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test acceptance bench docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/airspring reproduce

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q -m "not acceptance"

# the long end-to-end runs (truck commands, browser, marching references): CI runs them after `make test`
acceptance: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q -m acceptance

# the documentation (docs/, Sphinx + MyST): warnings are errors; open docs/_build/html/index.html
DOCS_STAMP := $(VENV)/.installed-docs

$(DOCS_STAMP): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test,docs]"
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	MPLBACKEND=Agg $(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html

clean:
	rm -rf $(VENV) out build src/*.egg-info docs/_build docs/api/generated docs/api/modules.rst

# the code before issue 18 (the baseline of benchmarks 9c, 10, 11): a clone at that commit with its own venv
BASE := build/base
BASE_COMMIT := 1906c10
$(BASE)/.venv/.installed:
	rm -rf $(BASE) && git clone -q . $(BASE) && git -C $(BASE) checkout -q --detach $(BASE_COMMIT)
	python3 -m venv $(BASE)/.venv && $(BASE)/.venv/bin/python -m pip install --quiet -e $(BASE)
	touch $@

bench: $(STAMP) $(BASE)/.venv/.installed
	AIRSPRING_BENCH_BASE=$(BASE) $(BIN)/python benchmarks/bench.py
