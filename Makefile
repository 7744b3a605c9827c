# Two entry points for a fresh machine with only Python (>= 3.10) and make:
#   make demo   creates .venv, installs fracapprox, runs the main job on the paper's Example 1
#   make test   creates .venv, installs with dev extras, runs ruff and the whole test suite
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: sweep demo test lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip

$(VENV)/.installed: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install -e .
	touch $@

$(VENV)/.installed-dev: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install -e ".[dev]"
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/fracapprox demo --out fracapprox-out

lint: $(VENV)/.installed-dev
	$(BIN)/ruff check fracapprox tests benchmarks

# Two workers are the parallelism: one BLAS thread each (OpenBLAS threads on top of them
# oversubscribe two cores: 25-70 % more CPU measured). Whole modules go to a worker (their
# module fixtures computed once), the costliest first (tests/conftest.py). The slowest 15
# tests are printed. The 120-fit sweep of the paper's loops (marker sweep, about 8
# CPU-minutes) is left to .ci/run and `make sweep`.
test: $(VENV)/.installed-dev lint
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -n 2 --dist loadfile \
		--no-loadscope-reorder -q --durations=15 -m "not sweep"

sweep: $(VENV)/.installed-dev
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -n 2 -q -m sweep

bench: $(VENV)/.installed-dev
	MPLBACKEND=Agg $(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) fracapprox-out .pytest_cache
