# cutbench — the README's two commands, `make demo` and `make test`, set everything up themselves.
#
# .venv is created on first use from Python 3.12 (pyenv, selected by .python-version;
# dolfinx 0.11 needs Python >= 3.12) and the project is installed into it, editable, with
# all its dependencies. The install is redone only when pyproject.toml changes.

SHELL := /bin/bash
VENV  := .venv
BIN   := $(VENV)/bin
STAMP := $(VENV)/.installed

# Python >= 3.12: pyenv's (honours .python-version), else python3.12 on PATH.
PYTHON312 ?= $(shell (pyenv which python 2>/dev/null || command -v python3.12) | head -n 1)

.PHONY: demo test lint bench venv clean

# The main job: the quick report (every study at the quick level, cached runs reused).
demo: $(STAMP)
	$(BIN)/cutbench validate --all
	$(BIN)/cutbench report --level quick --jobs 2

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check cutting sph fem studies tests benchmarks

bench: $(STAMP)
	$(BIN)/python -m benchmarks

venv: $(STAMP)

$(BIN)/python:
	@test -n "$(PYTHON312)" || { echo "error: Python 3.12 not found (pyenv or python3.12 on PATH)" >&2; exit 2; }
	@"$(PYTHON312)" -c 'import sys; sys.exit(sys.version_info < (3, 12))' || \
	  { echo "error: $(PYTHON312) is older than 3.12; dolfinx needs >= 3.12" >&2; exit 2; }
	"$(PYTHON312)" -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache
