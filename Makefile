# Two commands a user needs: `make demo` (the main job) and `make test`.
# Each creates .venv with Python 3.11 and installs the project into it with the extra it
# needs ([demo], [bench], [test], [dev] = test + ruff + mypy), when needed.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
STAMP := $(VENV)/.installed-stamp
INSTALL_INPUTS := setup.py pyproject.toml $(wildcard idl/*.idl)

.PHONY: demo test test-fast bench lint typecheck clean

$(VENV)/bin/python:
	$(PYTHON) -m venv $(VENV)

# .venv/.extra-NAME: the project installed (editable) with the extra NAME
$(VENV)/.extra-%: $(INSTALL_INPUTS) | $(VENV)/bin/python
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check -e '.[$*]'
	touch $@

# the test install under its historical name (`make .venv/.installed-stamp`)
$(STAMP): $(VENV)/.extra-test
	touch $@

demo: $(VENV)/.extra-demo
	$(VENV)/bin/rh-demo --out out/demo

test: $(STAMP)
	$(VENV)/bin/python -m pytest

# the pure tier only (tests/pure/: no omniORB, no processes; few Hypothesis examples), in seconds
test-fast: $(STAMP)
	$(VENV)/bin/python -m pytest tests/pure --hypothesis-profile=fast

bench: $(VENV)/.extra-bench
	$(VENV)/bin/python -m bench

# ruff (lint, import order) and mypy (strict on the modules [tool.mypy] names), pyproject.toml
lint: $(VENV)/.extra-dev
	$(VENV)/bin/ruff check .

typecheck: $(VENV)/.extra-dev
	$(VENV)/bin/mypy

clean:
	rm -rf $(VENV) rh_idl build *.egg-info out
