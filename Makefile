# Two entry points for a fresh machine: `make reproduce` (install + the whole pipeline) and
# `make test` (install + the test suite, which also runs the quick configuration end to end).
VENV ?= .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install reproduce quick test test-cluster lint dry-run benchmark pull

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

# the quick DAG through a single-node SLURM cluster started on this machine (root, apt-get; ~15 min)
test-cluster: install
	$(BIN)/pytest -m cluster tests/workflow/test_slurm.py

lint: install
	$(BIN)/snakemake --lint
	$(BIN)/ruff check .
	$(BIN)/ruff format --check src tests benchmarks workflow/scripts
	$(BIN)/lint-imports

dry-run: install
	$(BIN)/snakemake -n

# after a fresh clone: fetch the shared data and models, then mark them up to date (docs/sharing.md)
pull: install
	$(BIN)/dvc pull
	$(BIN)/snakemake --touch --cores 1 published

benchmark: install
	$(BIN)/python benchmarks/simulator_realtime.py
	$(BIN)/python benchmarks/phase2_epoch.py
	$(BIN)/python benchmarks/online_latency.py
	$(BIN)/python benchmarks/dvc_round_trip.py
