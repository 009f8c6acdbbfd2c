"""``python -m stratexplain.study.app --db PATH --port N``: run the study app."""

from __future__ import annotations

import sys

from stratexplain.study.app.cli import main

if __name__ == "__main__":
    sys.exit(main())
