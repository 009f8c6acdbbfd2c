# stratexplain: `make reproduce` regenerates the paper's outputs, `make beyond` what goes beyond the
# paper (the robustness study, the Overcooked kitchens), `make test` runs the test suite.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
LAB_SETTINGS := $(VENV)/share/jupyter/lab/settings/overrides.json
PROFILE ?= paper
PORT ?= 8888
DB ?= analysis/output/study/study.sqlite
# Lab refuses to run as root unless told; a normal user does not need it.
ALLOW_ROOT := $(if $(filter 0,$(shell id -u)),--allow-root)

.PHONY: venv git-filter test test-slow test-all reproduce beyond all smoke lab study lint lock clean-output

venv: $(STAMP) $(LAB_SETTINGS) git-filter

# Notebook outputs never show up as changes: nbstripout (pinned in environment.lock) is the git
# filter of *.ipynb (.gitattributes); cell ids are kept, so committed notebooks stay as they are.
# Nothing to do outside a git checkout (an unpacked archive), or without nbstripout in the venv.
git-filter: $(STAMP)
	@if ! $(BIN)/python -c "import nbstripout" 2>/dev/null; then \
	    echo "nbstripout is not in $(VENV): notebook outputs are not stripped (make lock)"; \
	elif git rev-parse --git-dir >/dev/null 2>&1; then \
	    git config filter.nbstripout.clean '$(BIN)/python -m nbstripout --keep-id' && \
	    git config filter.nbstripout.smudge cat && \
	    git config filter.nbstripout.required true && \
	    git config diff.ipynb.textconv '$(BIN)/python -m nbstripout --keep-id -t'; \
	fi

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

# The default run leaves out the tests marked slow and runs on TEST_JOBS processes (pytest-xdist;
# a test file's tests stay on one process, so they share its fixtures); `make test-slow` runs the
# slow ones, `make test-all` every test in one process. CI (.ci/run) runs `test`, then `test-slow`.
TEST_JOBS ?= auto
test: venv
	$(BIN)/python -m pytest -m "not slow" -n $(TEST_JOBS) --dist loadfile

test-slow: venv
	$(BIN)/python -m pytest -m slow

test-all: venv
	$(BIN)/python -m pytest

# SCHEDULER=local:2 (or a dask scheduler's address) runs the notebooks on a dask cluster. The
# report (analysis/output/$(PROFILE)/index.html) is written even when a run failed.
reproduce: venv
	$(BIN)/python -m analysis.run --profile $(PROFILE) $(if $(SCHEDULER),--scheduler $(SCHEDULER)); \
	status=$$?; $(BIN)/python -m analysis.report --profile $(PROFILE) && exit $$status

# What goes beyond the paper: the robustness study over seeds 0-19 and the Overcooked kitchens,
# with its own report (analysis/output/beyond/index.html). SCHEDULER as for reproduce.
beyond: venv
	$(BIN)/python -m analysis.run --profile beyond $(if $(SCHEDULER),--scheduler $(SCHEDULER)); \
	status=$$?; $(BIN)/python -m analysis.report --profile beyond && exit $$status

# Both; the second runs even when the first had a failed notebook, and a failure fails the whole.
all: venv
	$(MAKE) reproduce; status=$$?; $(MAKE) beyond && exit $$status

smoke: venv
	$(BIN)/python -m analysis.run --profile smoke

# JupyterLab from the venv on 127.0.0.1 only, with a login token (in the link it prints); the
# notebooks open on the kernel "Python 3 (stratexplain)". PORT=N picks the port (the next free one
# when taken), LAB_ARGS passes more options (e.g. LAB_ARGS=--no-browser). Its server config saves
# the notebooks of notebooks/ without outputs, as committed (analysis/lab_save.py).
LAB_CONFIG := $(CURDIR)/analysis/jupyterlab/jupyter_server_config.py
lab: venv
	$(BIN)/jupyter lab --config=$(LAB_CONFIG) --ServerApp.ip=127.0.0.1 --ServerApp.port=$(PORT) \
	    --ServerApp.root_dir=. --LabApp.default_url=/lab/tree/notebooks $(ALLOW_ROOT) $(LAB_ARGS)

# The user-study app on 127.0.0.1:$(PORT), recording into the SQLite file $(DB).
study: venv
	mkdir -p $(dir $(DB))
	$(BIN)/python -m stratexplain.study.app --db $(DB) --port $(PORT)

lint: venv
	$(BIN)/ruff check stratexplain analysis tests notebooks

# Regenerate environment.lock from pyproject.toml (needs uv: `pip install uv`).
lock:
	uv pip compile pyproject.toml --extra dev --generate-hashes --universal --python-version 3.11 -o environment.lock

clean-output:
	rm -rf analysis/output
