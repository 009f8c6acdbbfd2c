"""Textual explanations of strategies: a text for each pair of consecutive landmarks.

Paper: Sec. IV-C.
Guide: docs/method.md.

Examples
--------
>>> import numpy as np
>>> from stratexplain.tasks import get_task
>>> ex = explain_states([np.array([2, 3, 0, 7, 5, 0]), np.array([1, 4, 0, 3, 8, 1])], get_task("maze"))
>>> ex.texts
('H moves up to upper button; R moves up and right, collecting upper jewel.',)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from stratexplain.landmarks import Landmark, StrategyLandmarks
from stratexplain.narration.backends import Backend, Turn, make_backend
from stratexplain.narration.narrator import word_count
from stratexplain.narration.prompts import game_description_prompt, has_words, landmark_prompt

__all__ = ["Explanation", "explain", "explain_states", "explanations_frame", "landmark_captions"]

FRAME_COLUMNS = [
    "strategy",
    "pair",
    "from_order",
    "to_order",
    "from_state",
    "to_state",
    "prompt",
    "text",
    "n_words",
    "backend",
    "model",
    "task",
]


def _state_text(state: np.ndarray) -> str:
    values = np.asarray(state, dtype=float)
    if np.array_equal(values, np.round(values)):
        return str([int(v) for v in values])
    return np.array2string(values, precision=3, separator=", ", max_line_width=10_000)


@dataclass(frozen=True, eq=False)
class Explanation:
    """The textual explanation of one strategy.

    Attributes
    ----------
    strategy : int
        The strategy cluster.
    landmarks : tuple of Landmark or None
        Its landmarks in temporal order (None entries when built from bare states).
    states : tuple of ndarray
        The landmark states.
    prompts : tuple of str
        The landmark description prompt of each consecutive pair.
    texts : tuple of str
        The backend's answer to each prompt.
    game_description : str
        The system prompt.
    backend : str
        The backend's name.
    model : str or None
        The model that wrote the text (None for the template narrator).
    task : str
        The task's name.
    """

    strategy: int
    landmarks: tuple[Landmark | None, ...]
    states: tuple[np.ndarray, ...]
    prompts: tuple[str, ...]
    texts: tuple[str, ...]
    game_description: str
    backend: str
    model: str | None
    task: str

    @property
    def orders(self) -> list[int]:
        """The landmarks' orders: 1-based positions when built from bare states, 0 for a start state
        put before the first landmark."""
        if all(lm is None for lm in self.landmarks):
            return list(range(1, len(self.landmarks) + 1))
        return [0 if lm is None else lm.order for lm in self.landmarks]

    @property
    def word_counts(self) -> list[int]:
        """Words of each text."""
        return [word_count(t) for t in self.texts]

    def __str__(self) -> str:
        lines = [
            f"Strategy {self.strategy} ({self.backend}{'' if self.model is None else ', ' + self.model}):"
        ]
        orders = self.orders
        for k, text in enumerate(self.texts):
            lines.append(f"  {orders[k]} -> {orders[k + 1]}: {text}")
        return "\n".join(lines)

    def to_frame(self) -> pd.DataFrame:
        """One row per landmark pair.

        Returns
        -------
        DataFrame
            Columns ``strategy``, ``pair`` (1-based), ``from_order``, ``to_order``, ``from_state``,
            ``to_state`` (the state vectors as text), ``prompt``, ``text``, ``n_words``,
            ``backend``, ``model``, ``task``.
        """
        orders = self.orders
        rows = [
            {
                "strategy": self.strategy,
                "pair": k + 1,
                "from_order": orders[k],
                "to_order": orders[k + 1],
                "from_state": _state_text(self.states[k]),
                "to_state": _state_text(self.states[k + 1]),
                "prompt": prompt,
                "text": text,
                "n_words": word_count(text),
                "backend": self.backend,
                "model": self.model if self.model is not None else "",
                "task": self.task,
            }
            for k, (prompt, text) in enumerate(zip(self.prompts, self.texts, strict=True))
        ]
        return pd.DataFrame(rows, columns=FRAME_COLUMNS)


def _task_name(task: Any) -> str:
    return str(getattr(task, "name", type(task).__name__))


def _conversation(
    states: Sequence[np.ndarray], task: Any, backend: Backend
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    prompts, texts, history = [], [], []
    for b, c in zip(states[:-1], states[1:], strict=True):
        prompt = landmark_prompt(task, b, c)
        text = backend.answer(task, tuple(history), Turn(prompt, b, c))
        prompts.append(prompt)
        texts.append(text)
        history.append((prompt, text))
    return tuple(prompts), tuple(texts)


def explain_states(
    states: Sequence[Any],
    task: Any,
    backend: str | Backend = "template",
    strategy: int = 0,
    landmarks: Sequence[Landmark] | None = None,
    **backend_options: Any,
) -> Explanation:
    """The explanation of one strategy from its landmark states (at least two) in order.

    Parameters
    ----------
    states : sequence of state vectors
        The landmark states, in temporal order.
    task : Task
        The task (its ``game_description``, ``describe_state`` and, for the template backend,
        ``narrate``).
    backend : str or Backend
        ``"template"`` (default) or ``"openai"``, or a backend object.
    strategy : int
        The strategy's label in the result.
    landmarks : sequence of Landmark, optional
        The landmarks the states belong to (kept in the result).
    **backend_options
        Passed to :func:`~stratexplain.narration.backends.make_backend`.

    Returns
    -------
    Explanation
    """
    engine = make_backend(backend, **backend_options)
    arrays = tuple(np.asarray(s) for s in states)
    if len(arrays) < 2:
        raise ValueError(
            f"states: got {len(arrays)} state(s); expected at least two landmarks to describe"
        )
    if landmarks is not None and len(landmarks) != len(arrays):
        raise ValueError(f"landmarks: got {len(landmarks)}; expected one per state ({len(arrays)})")
    prompts, texts = _conversation(arrays, task, engine)
    return Explanation(
        strategy=int(strategy),
        landmarks=tuple(landmarks) if landmarks is not None else (None,) * len(arrays),
        states=arrays,
        prompts=prompts,
        texts=texts,
        game_description=game_description_prompt(task),
        backend=engine.name,
        model=engine.model,
        task=_task_name(task),
    )


def explain(
    landmarks: StrategyLandmarks | Mapping[int, Sequence[Landmark]],
    task: Any,
    backend: str | Backend = "template",
    start: Any | None = None,
    **backend_options: Any,
) -> list[Explanation]:
    """The explanation of every strategy that has at least one landmark pair.

    Parameters
    ----------
    landmarks : StrategyLandmarks or mapping of strategy -> landmarks
        The strategy landmarks (:func:`~stratexplain.landmarks.find_landmarks`).
    task : Task
        The task whose words the prompts are made of.
    backend : str or Backend
        ``"template"`` (default, deterministic and offline) or ``"openai"`` (any
        OpenAI-compatible chat endpoint, with a response cache), or a backend object.
    start : state vector, optional
        A state to put before each strategy's first landmark (e.g. the initial state), unless
        that landmark already is that state.
    **backend_options
        Options of the backend (``model``, ``base_url``, ``cache``, ``offline``, ...).

    Returns
    -------
    list of Explanation
        In strategy order; a strategy with fewer than two states is left out.

    Examples
    --------
    >>> from stratexplain.clustering import cluster_strategies
    >>> from stratexplain.landmarks import find_landmarks
    >>> from stratexplain.tasks import get_task
    >>> maze = get_task("maze")
    >>> ds = maze.dataset(8, seed=0)
    >>> found = find_landmarks(ds, cluster_strategies(ds, k=4, k_range=range(2, 8)), n_state_clusters=4, min_coverage=1.0)
    >>> [ex.strategy for ex in explain(found, maze)]
    [0, 1, 2, 3]
    """
    engine = make_backend(backend, **backend_options)
    if isinstance(landmarks, StrategyLandmarks):
        per_strategy = {s: landmarks.for_strategy(s) for s in landmarks.strategies}
    elif isinstance(landmarks, Mapping):
        per_strategy = {int(s): list(v) for s, v in landmarks.items()}
    else:
        raise ValueError(
            f"landmarks: got {type(landmarks).__name__}; expected a StrategyLandmarks or a mapping "
            "strategy -> list of Landmark"
        )
    out = []
    for strategy in sorted(per_strategy):
        chosen: list[Landmark | None] = list(per_strategy[strategy])
        states = [np.asarray(lm.state) for lm in chosen if lm is not None]
        if start is not None and (not states or not np.array_equal(states[0], np.asarray(start))):
            states.insert(0, np.asarray(start))
            chosen.insert(0, None)
        if len(states) < 2:
            continue
        prompts, texts = _conversation(states, task, engine)
        out.append(
            Explanation(
                strategy=int(strategy),
                landmarks=tuple(chosen),
                states=tuple(states),
                prompts=prompts,
                texts=texts,
                game_description=game_description_prompt(task),
                backend=engine.name,
                model=engine.model,
                task=_task_name(task),
            )
        )
    return out


def explanations_frame(explanations: Sequence[Explanation]) -> pd.DataFrame:
    """All explanations' rows (:meth:`Explanation.to_frame`) in one table."""
    frames = [ex.to_frame() for ex in explanations]
    if not frames:
        return pd.DataFrame(columns=FRAME_COLUMNS)
    return pd.concat(frames, ignore_index=True)


def landmark_captions(
    landmarks: StrategyLandmarks,
    task: Any,
    backend: str | Backend = "template",
    first: str = "Where the strategies part",
    first_plain: str = "First landmark (no strategy-critical state)",
    **backend_options: Any,
) -> dict[int, list[str]]:
    """A caption per landmark of every strategy: the text of the step that led to it.

    The first landmark gets ``first`` when it is a strategy-critical state (``kind ==
    "critical"``) and ``first_plain`` otherwise; every later one the narration of the pair
    (previous landmark, this landmark). For a task that cannot be put into words (no
    ``game_description``/``describe_state``, or no ``narrate`` for the template backend) the
    captions are numbered ("Landmark 2", ...).

    Parameters
    ----------
    landmarks : StrategyLandmarks
    task : Task
    backend : str or Backend
        As for :func:`explain`; the template narrator by default.
    first : str
        The caption of a strategy's first landmark when it is its strategy-critical state.
    first_plain : str
        The caption of a strategy's first landmark when the strategy has no critical state.

    Returns
    -------
    dict of int to list of str
        One caption per landmark, in order.
    """
    engine = make_backend(backend, **backend_options)
    speaks = has_words(task) and (
        engine.name != "template" or callable(getattr(task, "narrate", None))
    )
    texts: dict[int, tuple[str, ...]] = {}
    if speaks:
        texts = {ex.strategy: ex.texts for ex in explain(landmarks, task, backend=engine)}
    captions: dict[int, list[str]] = {}
    for strategy in landmarks.strategies:
        chosen = landmarks.for_strategy(strategy)
        said = texts.get(strategy)
        if said is None:
            captions[strategy] = [f"Landmark {i + 1}" for i in range(len(chosen))]
        elif chosen:
            opening = first if chosen[0].kind == "critical" else first_plain
            captions[strategy] = [opening, *said]
        else:
            captions[strategy] = []
    return captions
