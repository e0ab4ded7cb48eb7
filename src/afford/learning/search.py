"""Cross-validation of one behaviour over a grid of (n, C), and the search that picks from it.

Two ways to run the same search, with the same folds and the same scores:

* :func:`cv_grid` / :func:`search_behaviour` (what ``afford learn --search`` runs): per fold, one
  MinMaxScaler and one ReliefF on the training part; its ranking serves every ``n``, then the
  ``len(n_grid) * len(C_grid)`` SVMs.
* :func:`afford.learning.pipeline.grid_search`: scikit-learn's ``GridSearchCV`` over
  :func:`~afford.learning.pipeline.behaviour_pipeline` with a
  ReliefF that caches its weights (``memory``), so ReliefF also runs once per fold; but every grid
  point refits and reapplies the scaler and hashes the fold's data for the cache.
  bench/bench_learn.py times both side by side (docs/benchmarks.md "afford learn"); the first is
  the faster and is the one the command runs. Tests check that both give the same scores.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.dummy import DummyClassifier
from sklearn.metrics import balanced_accuracy_score
from sklearn.model_selection import StratifiedKFold
from sklearn.preprocessing import MinMaxScaler

from afford.errors import InputError
from afford.learning.config import LearningConfig, SearchConfig, make_svm
from afford.learning.relieff import ReliefF, selection_mask

__all__ = [
    "stratified_folds",
    "cv_grid",
    "cv_summary",
    "search_behaviour",
    "best_index",
]


def stratified_folds(y: np.ndarray, cv: int, random_state: int | None) -> StratifiedKFold:
    """Stratified, shuffled folds; fewer than ``cv`` when the rarer class has fewer samples.

    Raises
    ------
    InputError
        If the rarer class has fewer than 2 samples.
    """
    counts = np.bincount(np.asarray(y, dtype=np.int64), minlength=2)
    n_splits = int(min(cv, counts.min()))
    if n_splits < 2:
        raise InputError("cv", cv, f"the minority class has {counts.min()} samples: too few")
    return StratifiedKFold(n_splits=n_splits, shuffle=True, random_state=random_state)


def balanced_accuracy(y_true: np.ndarray, y_pred: np.ndarray) -> float:
    """scikit-learn's balanced accuracy; a test fold with one class only scores that class."""
    with warnings.catch_warnings():
        # One class in the fold: sklearn warns and averages the classes present.
        warnings.simplefilter("ignore")
        return float(balanced_accuracy_score(y_true, y_pred))


def cv_grid(
    X: np.ndarray,
    y: np.ndarray,
    *,
    config: LearningConfig,
    selections: Sequence[tuple[int | None, float | None]],
    C_values: Sequence[float],
    cv: int = 5,
) -> dict[str, Any]:
    """Cross-validated scores of one behaviour over a grid of selections and costs.

    ReliefF is fitted once per fold and its ranking reused for every selection (a pipeline per
    grid point would refit it: the same ranking at 30 x the cost).

    Parameters
    ----------
    X : (N, F) float64
        Features.
    y : (N,) int 0/1
        Outcomes of one behaviour.
    config : LearningConfig
        Solver, ReliefF's ``m``, ``k`` and the seed (of ReliefF and of the folds); its
        ``n_relevant``, ``C`` and ``threshold`` are replaced by the grid.
    selections : sequence of (n_relevant, threshold)
        Feature selections to try (as in :func:`afford.learning.relieff.selection_mask`).
    C_values : sequence of float
        Costs to try.
    cv : int
        Folds (stratified, shuffled with ``config.random_state``).

    Returns
    -------
    dict
        ``accuracy`` and ``balanced_accuracy``: (folds, selections, costs) arrays;
        ``baseline``: (folds,) accuracy of predicting the training fold's majority class
        (``DummyClassifier``); ``n_selected``: (folds, selections); ``n_splits``.
    """
    y = np.asarray(y).astype(np.int64)
    folds = list(stratified_folds(y, cv, config.random_state).split(np.zeros((y.size, 1)), y))
    shape = (len(folds), len(selections), len(C_values))
    accuracy = np.zeros(shape)
    balanced = np.zeros(shape)
    baseline = np.zeros(len(folds))
    n_selected = np.zeros(shape[:2], dtype=np.int64)
    for f, (train, test) in enumerate(folds):
        scaler = MinMaxScaler().fit(X[train])
        X_train = scaler.transform(X[train])
        X_test = scaler.transform(X[test])
        relief = ReliefF(
            n_iterations=config.n_iterations,
            n_neighbors=config.n_neighbors,
            random_state=config.random_state,
        ).fit(X_train, y[train])
        majority = DummyClassifier(strategy="most_frequent").fit(X_train[:, :1], y[train])
        baseline[f] = majority.score(X_test[:, :1], y[test])
        for s, (n, threshold) in enumerate(selections):
            columns = np.flatnonzero(
                selection_mask(relief.feature_importances_, relief.ranking_, n, threshold)
            )
            n_selected[f, s] = columns.size
            for c, C in enumerate(C_values):
                if columns.size == 0:
                    predicted = majority.predict(X_test[:, :1])
                else:
                    svm = make_svm(dataclasses.replace(config, C=C)).fit(
                        X_train[:, columns], y[train]
                    )
                    predicted = svm.predict(X_test[:, columns])
                accuracy[f, s, c] = np.mean(predicted == y[test])
                balanced[f, s, c] = balanced_accuracy(y[test], predicted)
    return {
        "accuracy": accuracy,
        "balanced_accuracy": balanced,
        "baseline": baseline,
        "n_selected": n_selected,
        "n_splits": len(folds),
    }


def cv_summary(scores: dict[str, Any], s: int = 0, c: int = 0) -> dict[str, Any]:
    """The fold means and per-fold lists of grid point (``s``, ``c``) of :func:`cv_grid`."""
    acc = scores["accuracy"][:, s, c]
    bal = scores["balanced_accuracy"][:, s, c]
    return {
        "n_splits": scores["n_splits"],
        "accuracy": float(acc.mean()),
        "accuracy_std": float(acc.std()),
        "balanced_accuracy": float(bal.mean()),
        "baseline": float(scores["baseline"].mean()),
        "fold_accuracy": acc.tolist(),
        "fold_balanced_accuracy": bal.tolist(),
        "fold_baseline": scores["baseline"].tolist(),
        "n_selected": scores["n_selected"][:, s].tolist(),
    }


def best_index(mean_accuracy: np.ndarray, n_grid: Sequence[int], C_grid: Sequence[float]) -> int:
    """The flat (n, C) index of the best mean accuracy; ties: fewer features, then smaller C.

    ``mean_accuracy`` is (len(n_grid), len(C_grid)); the index is ``s * len(C_grid) + c``.
    """
    best = mean_accuracy.max()
    order = sorted(
        ((s, c) for s in range(len(n_grid)) for c in range(len(C_grid))),
        key=lambda sc: (n_grid[sc[0]], C_grid[sc[1]]),
    )
    s, c = next(sc for sc in order if mean_accuracy[sc] == best)
    return s * len(C_grid) + c


def search_behaviour(
    X: np.ndarray,
    y: np.ndarray,
    *,
    config: LearningConfig | None = None,
    search: SearchConfig | None = None,
) -> dict[str, Any]:
    """Choose ``n`` and ``C`` for one behaviour by cross-validated accuracy (paper 5.1, Appendix).

    The best mean accuracy wins; ties go to fewer features, then to the smaller cost.

    Parameters
    ----------
    X : (N, F) float64
    y : (N,) int 0/1
    config : LearningConfig, optional
        Everything but ``n_relevant`` and ``C`` (the defaults if omitted).
    search : SearchConfig, optional
        The grids and the folds (the Appendix's by default).

    Returns
    -------
    dict (JSON-serialisable)
        ``n_relevant``, ``C``: chosen; ``cv``: the scores of the chosen setting (fold means and
        per-fold lists; optimistic by the choice among the grid); ``grid``: mean accuracy for
        every (n, C), as nested lists ``[n][C]`` (with the grids as ``n_features`` and ``C``).
    """
    config = config or LearningConfig()
    search = search or SearchConfig()
    n_grid, C_grid = list(search.n_grid), list(search.C_grid)
    scores = cv_grid(
        X,
        y,
        config=config,
        selections=[(n, None) for n in n_grid],
        C_values=C_grid,
        cv=search.cv,
    )
    mean = scores["accuracy"].mean(axis=0)
    s, c = divmod(best_index(mean, n_grid, C_grid), len(C_grid))
    return {
        "n_relevant": n_grid[s],
        "C": C_grid[c],
        "cv": cv_summary(scores, s, c),
        "grid": {"n_features": n_grid, "C": C_grid, "mean_accuracy": mean.tolist()},
    }
