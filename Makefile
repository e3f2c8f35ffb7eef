# Two entry points for a fresh machine: `make reproduce` (install + the whole pipeline) and
# `make test` (install + the test suite, which also runs the quick configuration end to end).
# CONFIG=config/quick.yaml runs a target with another configuration (merged over config/config.yaml).
# The environment is the activated virtualenv if there is one, else .venv (VENV=... picks another).
VENV ?= $(or $(VIRTUAL_ENV),.venv)
BIN := $(VENV)/bin
CONFIG ?=
SMK_CONFIG := $(if $(CONFIG),--configfile $(CONFIG))
export MUJOCO_GL ?= egl

.PHONY: install reproduce quick recover test test-cluster lint dry-run benchmark benchmark-index readme publish pull twin-reference

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[test]"
	touch $@

install: $(VENV)/.installed

reproduce: install
	$(BIN)/snakemake --cores 2 $(SMK_CONFIG)

quick: install
	$(BIN)/snakemake --cores 2 --configfile config/quick.yaml

# after a run was killed (SIGKILL, power loss), once no Snakemake runs here: remove its stale lock, then
# go on, redoing the jobs it left incomplete (docs/cluster.md); TARGETS= names what the killed run was making
TARGETS ?=
recover: install
	$(BIN)/snakemake --unlock $(SMK_CONFIG)
	$(BIN)/snakemake --cores 2 --rerun-incomplete $(SMK_CONFIG) $(TARGETS)

# two workers (pytest-xdist); each builds the quick run it needs once (a session fixture)
test: install
	$(BIN)/pytest -n 2

# the quick DAG through a single-node SLURM cluster started on this machine (root, apt-get; ~15 min)
test-cluster: install
	$(BIN)/pytest -m cluster tests/workflow/test_slurm.py

lint: install
	$(BIN)/snakemake --lint
	$(BIN)/ruff check .
	$(BIN)/ruff format --check src tests benchmarks workflow/scripts
	$(BIN)/lint-imports

dry-run: install
	$(BIN)/snakemake -n $(SMK_CONFIG)

# share this run's data and models: pointers and manifest for git, then the files to the remote (docs/sharing.md)
publish: install
	$(BIN)/snakemake --cores 2 publish $(SMK_CONFIG)

# after a fresh clone: fetch the shared data and models, then mark them up to date (docs/sharing.md);
# the touch refuses when this clone's config or code differ from the published manifest
pull: install
	$(BIN)/dvc pull
	$(BIN)/snakemake --touch --cores 1 published $(SMK_CONFIG)

# the benchmarks into $(BENCH_OUT), then each beside its committed result in benchmarks/results
# (the ratios; copy a file there to record it, then `make benchmark-index`); dvc_round_trip needs data/raw/twin
BENCH_OUT ?= benchmarks/new
BENCHMARKS := simulator_realtime phase1_levers phase2_epoch gru_stack online_latency dvc_round_trip
# under the CPU code-path pins every workflow job runs with (xmodal.core.numerics), so that they time
# the kernels the workflow uses
PINNED = env $(shell $(BIN)/python -c "from xmodal.core.numerics import cpu_kernel_pins; print(' '.join(f'{k}=\"{v}\"' for k, v in cpu_kernel_pins().items()))")
benchmark: install
	mkdir -p $(BENCH_OUT)
	$(foreach b,$(BENCHMARKS),$(PINNED) $(BIN)/python benchmarks/$(b).py --out $(BENCH_OUT)/$(b).json &&) true
	$(BIN)/python benchmarks/compare.py $(foreach b,$(BENCHMARKS),$(BENCH_OUT)/$(b).json)

# benchmarks/README.md from the records in benchmarks/results (each checked against benchmarks/record.py)
benchmark-index: install
	$(BIN)/python benchmarks/index.py

# after paper/ was regenerated: copy its headline section into README.md (tests/test_readme.py checks it)
readme: install
	$(BIN)/python tests/helpers/readme.py

# after the run behind paper/: record its twin's digests as the reference later runs compare with
twin-reference: install
	cp results/twin/data_checks/twin_digests.json paper/twin-digests.json
