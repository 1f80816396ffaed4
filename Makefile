# Two commands a user needs: `make demo` (the main job) and `make test`.
# Each creates .venv with Python 3.11 and installs the project into it when needed.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
STAMP := $(VENV)/.installed-stamp

.PHONY: demo test test-fast bench clean

$(STAMP): setup.py pyproject.toml idl/ComToolCtrl.idl
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/rh-demo --out out/demo

test: $(STAMP)
	$(VENV)/bin/python -m pytest

# the pure tier only (tests/pure/: no omniORB, no processes), in seconds
test-fast: $(STAMP)
	$(VENV)/bin/python -m pytest tests/pure --hypothesis-profile=fast

bench: $(STAMP)
	$(VENV)/bin/python -m bench

clean:
	rm -rf $(VENV) rh_idl build *.egg-info out
