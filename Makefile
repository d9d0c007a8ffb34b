PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test acceptance bench clean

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

clean:
	rm -rf $(VENV) out build src/*.egg-info

bench: $(STAMP)
	$(BIN)/python benchmarks/bench.py
