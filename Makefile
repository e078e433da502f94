# sphval: verification and benchmark suite for SPH free-surface solvers.
# Every target sets itself up: a fresh clone needs only `make validate` or `make test`.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export OMP_WAIT_POLICY ?= passive
# One numba cache per user for make and plain sphval (reference_solver/numba_cache.py: default_cache_dir).
export NUMBA_CACHE_DIR ?= $(or $(XDG_CACHE_HOME),$(HOME)/.cache)/sphval/numba

.PHONY: help venv validate test test-smoke test-slow lint format nightly sensitivity bench peers-jax clean

## List the rules with what each does.
help:
	@awk '/^## /{sub(/^## /, ""); doc = doc (doc ? " " : "") $$0; next} \
	     /^[a-z-]+:/ && doc {split($$0, t, ":"); printf "  %-12s %s\n", t[1], doc} {doc = ""}' $(MAKEFILE_LIST)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

## Create .venv with the suite, its tests and ruff (every other rule does this itself).
venv: $(STAMP)

## Run every case over its default ladder with every solver and write reports/.
validate: $(STAMP)
	$(BIN)/sphval validate

# Test processes: one per core (pytest-xdist), a test file to a process, so that a file's module fixtures run once.
TEST_WORKERS ?= auto

## The default test tier (unit tests, doctests, smoke runs of every case); slow tests are deselected.
test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

## The smoke tier: every case with every available solver for a few steps at its coarsest resolution.
test-smoke: $(STAMP)
	$(BIN)/python -m pytest -q -m smoke

## The slow tier: each case at its default resolution, asserting its checks.
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

## The nightly study: deeper ladders and solver variants on Dask, with history and regression flags.
nightly: $(STAMP)
	$(BIN)/sphval nightly

## The planted-defect matrix: every fault of reference_solver.faults on every case, on Dask; writes
## reports/sensitivity/ and exits 1 when the control fails or a defect is unexpectedly missed.
sensitivity: $(STAMP)
	$(BIN)/sphval sensitivity

## Throughput of the reference solver against PySPH (installs the optional `peers` extra).
bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,peers]'
	$(BIN)/sphval bench

# JAX-SPH's own environment (.venv-jax): jax-sph 0.1.0 pins jax 0.4.29 and numpy < 2, which the main
# environment cannot hold; solvers/jax_sph.yaml runs its driver there, and `make validate` uses it when present.
JAX_VENV := .venv-jax
JAX_STAMP := $(JAX_VENV)/.installed

$(JAX_STAMP):
	test -x $(JAX_VENV)/bin/python || $(PYTHON) -m venv $(JAX_VENV)
	$(JAX_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(JAX_VENV)/bin/python -m pip install --quiet --ignore-requires-python --no-deps jax-sph==0.1.0
	$(JAX_VENV)/bin/python -m pip install --quiet jax==0.4.29 jaxlib==0.4.29 "numpy<2" omegaconf h5py \
		pandas absl-py pyvista meshio
	$(JAX_VENV)/bin/python -m pip install --quiet --no-deps jraph
	touch $(JAX_STAMP)

## Build JAX-SPH's own environment .venv-jax (optional; make validate uses it when present).
peers-jax: $(JAX_STAMP)

## ruff check and ruff format --check.
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

## Apply ruff's fixes and formatting.
format: $(STAMP)
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

## Remove the run folders and the caches.
clean:
	rm -rf reports/runs .pytest_cache .numba_cache
