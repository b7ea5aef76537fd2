# The two quick-start commands: `make demo` (the main job) and `make test` (what CI runs).
# Each creates .venv and installs ps14 with what it needs on first use.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: demo test lint bench

# constraints.txt pins every package to the versions this commit was tested with, so that a fresh
# machine next month installs what passed today.
$(STAMP): pyproject.toml constraints.txt
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q -c constraints.txt -e '.[test,charts,compiled]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/ps14 demo

lint: $(STAMP)
	$(BIN)/ruff check ps14 tests benchmarks examples
	$(BIN)/mypy
	$(BIN)/lint-imports

test: lint
	$(BIN)/pytest -n auto --maxprocesses 4

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py
