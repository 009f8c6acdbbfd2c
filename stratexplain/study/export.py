"""``python -m stratexplain.study.export DB -o study.csv``: the study data from the app's records.

Writes one row per participant and task in the schema that
:func:`~stratexplain.study.schema.load_study_data` reads (the measures of
:func:`~stratexplain.study.measures.study_measures`), checked with
:func:`~stratexplain.study.schema.validate_study_data` before it is written atomically.
``study_analysis.ipynb -p data study.csv`` analyses it.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from stratexplain._io import atomic_path
from stratexplain.study.db import DatabaseUnavailable, StudyDatabase
from stratexplain.study.measures import study_measures
from stratexplain.study.schema import validate_study_data

__all__ = ["export_study", "main"]


def export_study(
    db: StudyDatabase | str | os.PathLike, path: str | os.PathLike, finished_only: bool = False
) -> pd.DataFrame:
    """Write the study data of ``db`` to the CSV file ``path``; return it.

    Parameters
    ----------
    db : StudyDatabase, str or path
        The app's database (or its URL or file).
    path : str or path
        The CSV file written (atomically).
    finished_only : bool
        Keep only participants who finished the study.
    """
    if not isinstance(db, StudyDatabase):
        if "://" not in os.fspath(db) and not Path(db).is_file():
            raise ValueError(f"db: got {os.fspath(db)!r}; expected an existing study database")
        db = StudyDatabase(db, create=False)
    data = study_measures(db)
    if finished_only:
        data = data[data["finished"]].reset_index(drop=True)
    validate_study_data(data)
    with atomic_path(path) as tmp:
        data.to_csv(tmp, index=False)
    return data


def main(argv: Sequence[str] | None = None) -> int:
    """The command line."""
    p = argparse.ArgumentParser(
        prog="python -m stratexplain.study.export",
        description="Write the study data (one row per participant and task) from the app's database.",
    )
    p.add_argument("db", help="the study database (SQLite file or SQLAlchemy URL)")
    p.add_argument("-o", "--output", required=True, help="CSV file to write")
    p.add_argument("--finished-only", action="store_true", help="only participants who finished")
    args = p.parse_args(argv)
    try:
        data = export_study(args.db, args.output, finished_only=args.finished_only)
    except (ValueError, DatabaseUnavailable) as error:
        print(f"export: {error}", file=sys.stderr)
        return 2
    print(
        f"export: {len(data)} rows ({data['participant'].nunique()} participants, "
        f"{int(data['finished'].sum())} rows of finished participants) -> {args.output}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
