"""The Jupyter server's config for ``make lab``: notebooks under ``notebooks/`` are saved stripped.

Run All and save then leaves a committed notebook byte for byte as committed (see
``analysis/lab_save.py``); the executed copies under ``analysis/output/`` keep their outputs.

Guide: docs/jupyterlab.md.
"""

import sys
from pathlib import Path

# `jupyter lab` does not put the repository on sys.path; the hook lives in its `analysis` package.
REPO = str(Path(__file__).resolve().parents[2])
if REPO not in sys.path:
    sys.path.insert(0, REPO)

from analysis.lab_save import strip_outputs_on_save  # noqa: E402

c = get_config()  # noqa: F821 (defined by the config loader)
c.FileContentsManager.pre_save_hook = strip_outputs_on_save(["notebooks"])
