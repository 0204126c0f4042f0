# Two commands take a fresh machine (Python 3.11 + pip) to a result:
#   make demo   -- the main job on the paper's parameters
#   make test   -- lint and the whole test suite
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test,video]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/reut critical --preset bigoni2020
	$(BIN)/reut reproduce --out out
	@echo "open out/report.html (the paper reproduced: numbers, figures, animations)"

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks

# every core, one test file per process at a time (its module fixtures made once)
test: $(STAMP) lint
	$(BIN)/python -m pytest -q -n auto --dist loadfile

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_linear.py
	$(BIN)/python benchmarks/bench_simulate.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_cycles.py
	$(BIN)/python benchmarks/bench_explore.py

clean:
	rm -rf $(VENV) out build src/*.egg-info
