# stratexplain: `make reproduce` regenerates the paper's outputs, `make test` runs the test suite.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PROFILE ?= paper

.PHONY: venv test reproduce smoke lint lock clean-output

venv: $(STAMP)

# Rebuilt only when the lock or the package metadata changes.
$(STAMP): environment.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes -r environment.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (stratexplain)" >/dev/null
	touch $(STAMP)

test: venv
	$(BIN)/python -m pytest

reproduce: venv
	$(BIN)/python -m analysis.run --profile $(PROFILE)

smoke: venv
	$(BIN)/python -m analysis.run --profile smoke

lint: venv
	$(BIN)/ruff check stratexplain analysis tests notebooks

# Regenerate environment.lock from pyproject.toml (needs uv: `pip install uv`).
lock:
	uv pip compile pyproject.toml --extra dev --generate-hashes --universal --python-version 3.11 -o environment.lock

clean-output:
	rm -rf analysis/output
