# stratexplain: `make reproduce` regenerates the paper's outputs, `make test` runs the test suite.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
LAB_SETTINGS := $(VENV)/share/jupyter/lab/settings/overrides.json
PROFILE ?= paper

.PHONY: venv test reproduce smoke lab lint lock clean-output

venv: $(STAMP) $(LAB_SETTINGS)

# Rebuilt only when the lock or the package metadata changes.
$(STAMP): environment.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes --no-deps -r environment.lock
	$(BIN)/python -m pip check --disable-pip-version-check >/dev/null || $(BIN)/python -m pip check
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 --display-name "Python 3 (stratexplain)" >/dev/null
	touch $(STAMP)

# JupyterLab's settings for this venv (no news pop-up), from the committed file.
$(LAB_SETTINGS): analysis/jupyterlab/overrides.json $(STAMP)
	mkdir -p $(dir $@)
	cp $< $@

test: venv
	$(BIN)/python -m pytest

# SCHEDULER=local:2 (or a dask scheduler's address) runs the notebooks on a dask cluster. The
# report (analysis/output/$(PROFILE)/index.html) is written even when a run failed.
reproduce: venv
	$(BIN)/python -m analysis.run --profile $(PROFILE) $(if $(SCHEDULER),--scheduler $(SCHEDULER)); \
	status=$$?; $(BIN)/python -m analysis.report --profile $(PROFILE) && exit $$status

smoke: venv
	$(BIN)/python -m analysis.run --profile smoke

# JupyterLab from the venv, on this machine only; pick the kernel "Python 3 (stratexplain)".
lab: venv
	$(BIN)/jupyter lab --ServerApp.ip=127.0.0.1 --ServerApp.root_dir=. --LabApp.default_url=/lab/tree/notebooks

lint: venv
	$(BIN)/ruff check stratexplain analysis tests notebooks

# Regenerate environment.lock from pyproject.toml (needs uv: `pip install uv`).
lock:
	uv pip compile pyproject.toml --extra dev --generate-hashes --universal --python-version 3.11 -o environment.lock

clean-output:
	rm -rf analysis/output
