# limbkit: every target bootstraps .venv from environment.txt first (once; again only when it changes).
SHELL := /bin/bash
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(CURDIR)/$(VENV)/bin
STAMP := $(VENV)/.limbkit-installed
export PATH := $(BIN):$(PATH)
# Tests and notebooks share the 2 cores; keep BLAS from oversubscribing them.
export OMP_NUM_THREADS ?= 1
export MPLBACKEND ?= Agg

.PHONY: all setup data lint test test-fast reproduce lab bench clean-venv

all: test

setup: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip==26.3
	$(BIN)/python -m pip install --quiet --require-virtualenv -r environment.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name limbkit --display-name "Python (limbkit)" >/dev/null
	# Compile the estimators' numba kernels into numba's cache now, so a fresh process's first call loads them.
	$(BIN)/python -m limbkit.orientation.warmup
	@touch $(STAMP)

# data/raw is what 'limbkit simulate' produces, data/calibrated what 'limbkit calibrate' makes of it; the bulk of
# each is regenerated when it does not match its manifest (reruns skip what is unchanged).
data: $(STAMP)
	$(BIN)/limbkit simulate --out data/raw --manifest data/raw.manifest.tsv --if-needed
	$(BIN)/limbkit calibrate data/raw --out data/calibrated --manifest data/calibrated.manifest.tsv --quiet

# Two workers (pytest-xdist); a notebook's cells share one kernel, so each file stays on one worker.
PYTEST := $(BIN)/python -m pytest -p no:cacheprovider -n 2 --dist loadfile

# The rules the build enforces: lint and format (ruff), the layers and no cycles (import-linter, .importlinter),
# types on the agreed scope (mypy; the files are listed in pyproject.toml).
LINTED := limbkit tests benchmarks conftest.py
lint: $(STAMP)
	$(BIN)/ruff check $(LINTED)
	$(BIN)/ruff format --check $(LINTED)
	$(BIN)/lint-imports
	$(BIN)/mypy

test: data lint
	$(PYTEST) tests notebooks --nbval-lax

# The edit loop: every test not marked slow, no notebooks (no kernels to keep together: work stealing balances).
test-fast: data
	$(PYTEST) tests -m "not slow" -q --dist worksteal

reproduce: data
	$(BIN)/limbkit reproduce

lab: $(STAMP)
	$(BIN)/jupyter lab --notebook-dir=notebooks

bench: $(STAMP)
	@ls benchmarks/*.py >/dev/null 2>&1 || { echo "no benchmarks yet"; exit 0; }; \
	for b in benchmarks/*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean-venv:
	rm -rf $(VENV)
