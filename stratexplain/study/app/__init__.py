"""The study app (paper Sec. VIII): consent, explanations, games with the robot, questionnaires.

Start it with ``python -m stratexplain.study.app --db study.db --port 8000`` and open
``http://127.0.0.1:8000/`` in a browser. See :mod:`~stratexplain.study.app.server` for the API,
:mod:`~stratexplain.study.app.explanations` for the cached explanations and
:mod:`stratexplain.study.db` for what is recorded.
"""

from stratexplain.study.app.explanations import ExplanationMedia, prepare_explanations
from stratexplain.study.app.server import StudyService, create_app

__all__ = ["ExplanationMedia", "StudyService", "create_app", "prepare_explanations"]
