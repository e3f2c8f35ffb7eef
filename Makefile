# Two entry points for a fresh machine: `make reproduce` (install + the whole pipeline) and
# `make test` (install + the test suite, which also runs the quick configuration end to end).
VENV ?= .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install reproduce quick test lint dry-run benchmark

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[test]"
	touch $@

install: $(VENV)/.installed

reproduce: install
	$(BIN)/snakemake --cores 2

quick: install
	$(BIN)/snakemake --cores 2 --configfile config/quick.yaml

test: install
	$(BIN)/pytest

lint: install
	$(BIN)/snakemake --lint

dry-run: install
	$(BIN)/snakemake -n

benchmark: install
	$(BIN)/python benchmarks/simulator_realtime.py
	$(BIN)/python benchmarks/phase2_epoch.py
	$(BIN)/python benchmarks/online_latency.py
