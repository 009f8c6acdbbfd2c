"""A behaviour-cloned model of the real teams' players, one per kitchen, and a cloned player in play.

A scikit-learn ``MLPClassifier`` predicts a player's next action from the state features seen from
that player (:func:`player_features`, optionally with its own last action and whether it moved,
:func:`history_features`), fitted on the kitchen's train-file trials and scored on its test-file
trials beside a majority-action baseline (:func:`evaluate_human_model`). :class:`ClonedHuman`
plays it, with the unsticking rule of Carroll et al. (2019)'s cloned agents.

Paper: Sec. VI (the simulated human the robot partners with).
Guide: docs/overcooked-partner.md.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import os
import pickle
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._io import atomic_path
from stratexplain._validation import check_choice, check_int
from stratexplain.tasks.overcooked.encoding import (
    AGENTS,
    ITEMS,
    PLAYER_FIELDS,
    encode_state,
    pot_status,
)
from stratexplain.tasks.overcooked.layouts import LAYOUTS, Layout
from stratexplain.tasks.overcooked.trials import load_trial, trial_keys

__all__ = [
    "N_ACTIONS",
    "UNSTUCK_STEPS",
    "ClonedHuman",
    "HumanModel",
    "evaluate_human_model",
    "fit_human_model",
    "player_features",
    "training_steps",
]

N_ACTIONS = 6
"""overcooked-ai's ``Action.ALL_ACTIONS``: north, south, east, west, stay, interact."""
UNSTUCK_STEPS = 3
"""Steps without a change of square and facing after which a cloned player takes a random move."""
_STAY = 4
_TERRAIN = ("X", "O", "D", "P", "S", " ")
_STATUS = ("empty", "filling", "cooking", "ready")
_W = len(PLAYER_FIELDS)


@functools.cache
def _eye(n: int) -> np.ndarray:
    return np.eye(n)


def _one_hot(values: np.ndarray, n: int) -> np.ndarray:
    # Codes are in range by construction (squares, facings, items, counts); called per step in
    # play, so no clipping: a code out of range raises an IndexError.
    return _eye(n)[values.astype(np.intp)]


def _player_block(v: np.ndarray, p: int, layout: Layout) -> list[np.ndarray]:
    x, y, o, held = (v[:, p * _W + i] for i in range(4))
    return [
        _one_hot(x, layout.width),
        _one_hot(y, layout.height),
        _one_hot(o, 4),
        _one_hot(held, len(ITEMS)),
    ]


def player_features(vectors: Any, layout: Layout, player: int) -> np.ndarray:
    """State vectors as features seen from one player (see the module's docstring).

    Parameters
    ----------
    vectors : array of shape (T, n)
        State vectors of ``layout``
        (:func:`~stratexplain.tasks.overcooked.encoding.state_columns`).
    layout : Layout
    player : int
        0 (Player 1) or 1 (Player 2).

    Returns
    -------
    ndarray of shape (T, F)
    """
    if player not in (0, 1):
        raise ValueError(f"player: got {player!r}; expected 0 or 1")
    v = np.atleast_2d(np.asarray(vectors, dtype=float))
    other = 1 - player
    blocks = [*_player_block(v, player, layout), *_player_block(v, other, layout)]
    blocks.append(
        np.c_[v[:, other * _W] - v[:, player * _W], v[:, other * _W + 1] - v[:, player * _W + 1]]
        / max(layout.width, layout.height)
    )
    base = len(AGENTS) * _W
    for j in range(len(layout.pots)):
        onions, ticks = v[:, base + 2 * j], v[:, base + 2 * j + 1]
        status = np.array(
            [_STATUS.index(pot_status(a, b)) for a, b in zip(onions, ticks, strict=True)]
        )
        blocks += [_one_hot(onions, 4), _one_hot(status, 4)]
    base += 2 * len(layout.pots)
    counters = v[:, base : base + len(layout.counters)]
    blocks += [_one_hot(counters[:, j], len(ITEMS)) for j in range(len(layout.counters))]
    # What is in front of the player: the square it would interact with.
    dx = np.array([0, 0, 1, -1])[v[:, player * _W + 2].astype(int)]
    dy = np.array([-1, 1, 0, 0])[v[:, player * _W + 2].astype(int)]
    fx, fy = v[:, player * _W] + dx, v[:, player * _W + 1] + dy
    terrain = np.array(
        [_TERRAIN.index(layout.terrain(int(a), int(b))) for a, b in zip(fx, fy, strict=True)]
    )
    index = {c: j for j, c in enumerate(layout.counters)}
    front = np.array(
        [
            counters[i, index[(int(a), int(b))]] if (int(a), int(b)) in index else 0
            for i, (a, b) in enumerate(zip(fx, fy, strict=True))
        ]
    )
    blocks += [_one_hot(terrain, len(_TERRAIN)), _one_hot(front, len(ITEMS))]
    blocks.append(np.full((len(v), 1), float(player)))
    return np.concatenate(blocks, axis=1)


def history_features(previous: Any, moved: Any) -> np.ndarray:
    """A player's recent past as features: its last action other than stay, and whether it moved.

    Parameters
    ----------
    previous : array of shape (T,)
        The player's last action other than stay before each step (index into
        ``Action.ALL_ACTIONS``; 4, stay, when it has not acted yet).
    moved : array of shape (T,)
        Whether that action changed the player's square.

    Returns
    -------
    ndarray of shape (T, 7)
        The action one-hot, then ``moved`` as 0 or 1.
    """
    previous = np.atleast_1d(np.asarray(previous))
    moved = np.atleast_1d(np.asarray(moved, dtype=float))
    if previous.shape != moved.shape or previous.ndim != 1:
        raise ValueError(
            f"previous, moved: got shapes {previous.shape} and {moved.shape}; expected two equal "
            "1-d shapes"
        )
    return np.c_[_one_hot(previous, N_ACTIONS), moved]


def recorded_history(states: Any, player: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`history_features`' inputs before each recorded step of a trial.

    Parameters
    ----------
    states : array of shape (T + 1, n)
        A trial's state vectors (the recorded action of each step in the player's ``action``
        column; the last state's is -1).
    player : int

    Returns
    -------
    previous, moved : ndarrays of shape (T,)
    """
    v = np.asarray(states, dtype=float)
    actions = v[:-1, player * _W + 4].astype(int)
    squares = v[:, player * _W : player * _W + 2]
    previous = np.full(len(actions), _STAY)
    moved = np.zeros(len(actions), dtype=bool)
    last, last_moved = _STAY, False
    for t, a in enumerate(actions):
        previous[t], moved[t] = last, last_moved
        if a != _STAY:
            last, last_moved = a, bool(np.any(squares[t + 1] != squares[t]))
    return previous, moved


def training_steps(
    layout: str, source: str, waits: bool = True, history: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Features and actions of every recorded step of a kitchen's trials of one file.

    Returns
    -------
    features : ndarray of shape (N, F)
        Both players' steps (:func:`player_features`), Player 1's first per trial.
    actions : ndarray of shape (N,)
        The action each player took (index into ``Action.ALL_ACTIONS``).

    With ``waits=False`` the steps where a player stayed are left out. With ``history=True``
    each row ends with the player's :func:`history_features` (computed over every step, waits
    included, before any is left out).
    """
    from stratexplain.tasks.overcooked.env import trial_layout_of

    name = check_choice("layout", layout, LAYOUTS)
    room = trial_layout_of(name)
    xs, ys = [], []
    for src, worker in trial_keys(name):
        if src != source:
            continue
        every = load_trial(name, src, worker).states
        states = every[:-1]
        for p in range(len(AGENTS)):
            x = player_features(states, room, p)
            if history:
                x = np.c_[x, history_features(*recorded_history(every, p))]
            xs.append(x)
            ys.append(states[:, p * _W + 4].astype(int))
    if not xs:
        raise ValueError(f"source: got {source!r}; expected a file with trials of {name!r}")
    x, y = np.concatenate(xs), np.concatenate(ys)
    if not waits:
        keep = y != _STAY
        x, y = x[keep], y[keep]
    return x, y


@dataclass(frozen=True, eq=False)
class HumanModel:
    """A fitted behaviour-cloned model of a kitchen's players.

    Attributes
    ----------
    layout : str
    classifier : MLPClassifier
        Fitted on :func:`training_steps` of the train file.
    majority : ndarray of shape (6,)
        The train steps' action frequencies (the majority baseline's probabilities).
    seed : int
    fit_seconds : float
        Time the fit took (0 when read from the cache... the time of the original fit).
    """

    layout: str
    classifier: Any
    majority: np.ndarray
    seed: int
    fit_seconds: float
    info: dict = field(default_factory=dict)

    def probabilities(self, features: np.ndarray) -> np.ndarray:
        """Action probabilities of shape (N, 6) (classes the fit never saw get 0)."""
        clf = self.classifier
        h = np.atleast_2d(features)
        # A forward pass in NumPy: scikit-learn's predict_proba costs ~50x more on one row.
        for i, (w, b) in enumerate(zip(clf.coefs_, clf.intercepts_, strict=True)):
            h = h @ w + b
            if i < len(clf.coefs_) - 1:
                h = np.maximum(h, 0.0)
        h = h - h.max(axis=1, keepdims=True)
        e = np.exp(h)
        p = e / e.sum(axis=1, keepdims=True)
        out = np.zeros((len(p), N_ACTIONS))
        out[:, clf.classes_.astype(int)] = p
        return out


def _source_digest() -> str:
    return hashlib.sha256(inspect.getsource(sys.modules[__name__]).encode()).hexdigest()[:12]


def fit_human_model(
    layout: str,
    seed: int = 0,
    hidden: tuple[int, ...] = (64,),
    max_iter: int = 40,
    waits: bool = True,
    cache_dir: str | os.PathLike | None = None,
    history: bool = False,
) -> HumanModel:
    """Fit (or read from ``cache_dir``) the behaviour-cloned model of a kitchen.

    Parameters
    ----------
    layout : str
    seed : int
        Seeds the network's initialisation, its batches and its validation split.
    hidden : tuple of int
        Hidden layer sizes.
    max_iter : int
        Epochs at most (training stops early when a 10% validation split stops improving).
    waits : bool
        Fit the steps where a player stayed too (True), or only the steps where it moved or
        interacted (False: in play the model then acts on every step).
    cache_dir : path-like, optional
        Where fitted models are kept (``human-<layout>-<hash>.pickle``, written atomically).
    history : bool
        Add the player's :func:`history_features` (its last action other than stay and whether
        it moved) to the state features.

    Returns
    -------
    HumanModel
    """
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.neural_network import MLPClassifier
    from threadpoolctl import threadpool_limits

    name = check_choice("layout", layout, LAYOUTS)
    seed = check_int("seed", seed, low=0)
    max_iter = check_int("max_iter", max_iter, low=1)
    if not hidden or not all(isinstance(h, int | np.integer) and h > 0 for h in hidden):
        raise ValueError(f"hidden: got {hidden!r}; expected a tuple of positive ints")
    for label, flag in (("waits", waits), ("history", history)):
        if not isinstance(flag, bool):
            raise TypeError(f"{label}: got {flag!r}; expected True or False")
    hidden = tuple(int(h) for h in hidden)
    key = repr((name, seed, hidden, max_iter, waits, history, _source_digest()))
    path = None
    if cache_dir is not None:
        digest = hashlib.sha256(key.encode()).hexdigest()[:16]
        path = Path(cache_dir) / f"human-{name}-{digest}.pickle"
        if path.is_file():
            try:
                with path.open("rb") as f:
                    model = pickle.load(f)
                if isinstance(model, HumanModel) and model.info.get("key") == key:
                    return model
            except (OSError, pickle.UnpicklingError, EOFError, AttributeError):
                pass
    x, y = training_steps(name, "train", waits=waits, history=history)
    start = time.perf_counter()
    clf = MLPClassifier(
        hidden_layer_sizes=hidden,
        max_iter=max_iter,
        early_stopping=True,
        validation_fraction=0.1,
        n_iter_no_change=5,
        random_state=seed,
    )
    # Reaching max_iter is a setting, not a fault: it is recorded (info["converged"]) instead of
    # warned about.
    # One BLAS thread: the matrices are small, and on a shared machine more threads than free
    # cores made the fit several times slower.
    with warnings.catch_warnings(record=True) as caught, threadpool_limits(1):
        warnings.simplefilter("always", ConvergenceWarning)
        clf.fit(x, y)
    converged = not any(issubclass(w.category, ConvergenceWarning) for w in caught)
    seconds = time.perf_counter() - start
    majority = np.bincount(y, minlength=N_ACTIONS) / len(y)
    model = HumanModel(
        layout=name,
        classifier=clf,
        majority=majority,
        seed=seed,
        fit_seconds=seconds,
        info={
            "key": key,
            "train_steps": len(y),
            "epochs": int(clf.n_iter_),
            "waits": waits,
            "history": history,
            "converged": converged,
        },
    )
    if path is not None:
        with atomic_path(path) as tmp, tmp.open("wb") as f:
            pickle.dump(model, f, pickle.HIGHEST_PROTOCOL)
    return model


def evaluate_human_model(model: HumanModel) -> pd.DataFrame:
    """Held-out action accuracy and mean log-likelihood on the test-file trials.

    Returns
    -------
    DataFrame
        Two rows, ``model`` ``"cloned"`` and ``"majority"``, with ``layout``, ``steps``,
        ``accuracy`` and ``log_likelihood`` (mean natural log-probability of the recorded action;
        probabilities are floored at 1e-6).
    """
    x, y = training_steps(
        model.layout,
        "test",
        waits=model.info.get("waits", True),
        history=model.info.get("history", False),
    )
    rows = []
    for name, p in (
        ("cloned", model.probabilities(x)),
        ("majority", np.tile(model.majority, (len(y), 1))),
    ):
        rows.append(
            {
                "layout": model.layout,
                "model": name,
                "steps": len(y),
                "accuracy": float(np.mean(p.argmax(axis=1) == y)),
                "log_likelihood": float(np.mean(np.log(np.maximum(p[np.arange(len(y)), y], 1e-6)))),
            }
        )
    return pd.DataFrame(rows)


UNSTUCK_RULES: tuple[str, ...] = ("remove", "random")
"""How a stuck cloned player gets out: ``"remove"`` samples from the model's distribution without
the actions it took while stuck (Carroll et al.'s behaviour-cloned agents), ``"random"`` takes a
uniformly random move."""
CHOICES: tuple[str, ...] = ("sample", "argmax")
"""How a cloned player picks its action from the model's distribution."""


class ClonedHuman:
    """A cloned player in play: acts from :class:`HumanModel`, unsticks after a few steps.

    Parameters
    ----------
    model : HumanModel
    player : int
        The index it plays (0 or 1).
    rng : numpy.random.Generator
    unstuck : str
        One of :data:`UNSTUCK_RULES`, applied when the player's square and facing have been the
        same for :data:`UNSTUCK_STEPS` steps.
    choice : str
        One of :data:`CHOICES`.
    """

    def __init__(
        self,
        model: HumanModel,
        player: int,
        rng: np.random.Generator,
        unstuck: str = "remove",
        choice: str = "sample",
    ) -> None:
        from stratexplain.tasks.overcooked.env import trial_layout_of

        if player not in (0, 1):
            raise ValueError(f"player: got {player!r}; expected 0 or 1")
        self.unstuck = check_choice("unstuck", unstuck, UNSTUCK_RULES)
        self.choice = check_choice("choice", choice, CHOICES)
        self.model, self.player, self.rng = model, player, rng
        self.layout = trial_layout_of(model.layout)
        self.history = bool(model.info.get("history", False))
        self._last: Any = None
        self._same = 0
        self._recent: list[int] = []  # the last UNSTUCK_STEPS actions
        self._previous, self._moved, self._from = _STAY, False, None
        self.unstuck_moves = 0

    def probabilities(self, state: Any) -> np.ndarray:
        """The model's action probabilities in an ``OvercookedState`` (given the player's past
        actions in this game when the model uses :func:`history_features`)."""
        vector = np.array([encode_state(state, (None, None), self.layout, 0)])
        x = player_features(vector, self.layout, self.player)
        if self.history:
            x = np.c_[x, history_features([self._previous], [self._moved])]
        return self.model.probabilities(x)[0]

    def action(self, state: Any) -> Any:
        """An overcooked-ai action for ``state``."""
        from overcooked_ai_py.mdp.actions import Action

        me = state.players[self.player]
        now = (me.position, me.orientation)
        if self._from is not None:  # what the last action (not a stay) did
            self._moved = me.position != self._from
            self._from = None
        self._same = self._same + 1 if now == self._last else 0
        self._last = now
        stuck = self._same >= UNSTUCK_STEPS
        if stuck and self.unstuck == "random":
            self._same = 0
            self.unstuck_moves += 1
            index = int(self.rng.integers(4))
        else:
            p = self.probabilities(state)
            if stuck:
                # The actions of the last steps, all taken from this square and facing, left it
                # unchanged: choose among the others.
                self.unstuck_moves += 1
                p = p.copy()
                p[self._recent] = 0.0
                if p.sum() <= 0:  # the model gives the other actions no weight
                    p[[a for a in range(4) if a not in self._recent]] = 1.0
            p = p / p.sum()
            if self.choice == "argmax":
                index = int(p.argmax())
            else:
                index = int(self.rng.choice(N_ACTIONS, p=p))
        self._recent = [*self._recent, index][-UNSTUCK_STEPS:]
        if index != _STAY:
            self._previous, self._from = index, me.position
        return Action.ALL_ACTIONS[index]
