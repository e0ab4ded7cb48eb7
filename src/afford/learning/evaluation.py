"""Evaluation: cross-validated and held-out accuracy per behaviour, beside the baselines.

Traversability classes are unbalanced (most scenes let most behaviours through, or the
opposite), so every accuracy comes with the majority-class baseline (always predicting the
training data's more frequent outcome, ``DummyClassifier(strategy="most_frequent")``) and the
balanced accuracy (the mean of the recall of successes and of failures; 0.5 for any constant
predictor). Pure functions over arrays; outcomes are 0/1 (1 = success) per behaviour.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.metrics import accuracy_score, confusion_matrix

from afford.errors import InputError
from afford.learning.config import BoostingConfig, LearningConfig
from afford.learning.model import AffordanceModel, default_behaviour_names
from afford.learning.search import balanced_accuracy, cv_grid, cv_summary

__all__ = [
    "behaviour_scores",
    "boosted_fold",
    "evaluate_predictions",
    "evaluate_model",
    "cross_validate",
    "cross_validate_boosted",
    "summarise",
    "outcome_matrix",
]


def outcome_matrix(Y: Any, n_samples: int, *, field: str = "outcomes") -> np.ndarray:
    """Outcomes (n,) or (n, k) of 0/1 (or bool) as an (n, k) int64 matrix.

    Raises
    ------
    InputError
        Wrong number of rows, or values other than 0 and 1.
    """
    Y = np.asarray(Y)
    if Y.ndim == 1:
        Y = Y.reshape(-1, 1)
    if Y.ndim != 2 or Y.shape[0] != n_samples:
        raise InputError(field, Y.shape, f"must have {n_samples} rows (one per sample)")
    if Y.dtype.kind not in "biuf":
        raise InputError(field, str(Y.dtype), "must be bool or 0/1 numbers")
    bad = ~np.isin(Y, (0, 1))
    if bad.any():
        raise InputError(field, Y[bad][0].item(), "outcomes must be 0 (fail) or 1 (success)")
    return Y.astype(np.int64)


def behaviour_scores(
    y_true: np.ndarray, y_pred: np.ndarray, *, majority: int | None = None
) -> dict[str, Any]:
    """Accuracy, balanced accuracy, confusion and majority baseline of one behaviour.

    Parameters
    ----------
    y_true, y_pred : (n,) bool or 0/1
        Outcomes and predictions (1 = success).
    majority : 0, 1 or None
        The training data's majority outcome, for the baseline; None: the test data's own
        (an upper bound on any constant predictor).

    Returns
    -------
    dict
        ``n``, ``accuracy``, ``balanced_accuracy``, ``baseline``, ``success_rate`` and
        ``confusion``: 2 x 2 counts, rows = actual (0 fail, 1 success), columns = predicted.
    """
    y_true = np.asarray(y_true).astype(np.int64).reshape(-1)
    y_pred = np.asarray(y_pred).astype(np.int64).reshape(-1)
    if y_true.shape != y_pred.shape or y_true.size == 0:
        raise InputError("y_pred", y_pred.shape, f"must match y_true {y_true.shape}, non-empty")
    if majority is None:
        majority = int(np.bincount(y_true, minlength=2).argmax())
    return {
        "n": int(y_true.size),
        "accuracy": float(accuracy_score(y_true, y_pred)),
        "balanced_accuracy": balanced_accuracy(y_true, y_pred),
        "baseline": float(np.mean(y_true == majority)),
        "confusion": confusion_matrix(y_true, y_pred, labels=[0, 1]).tolist(),
        "success_rate": float(np.mean(y_true)),
    }


def evaluate_predictions(
    Y_true: np.ndarray,
    Y_pred: np.ndarray,
    *,
    majority: Sequence[int] | None = None,
    names: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Scores of every behaviour and their means.

    Parameters
    ----------
    Y_true, Y_pred : (n, k) bool or 0/1
    majority : sequence of k ints, optional
        Training majority outcome per behaviour (for the baseline).
    names : sequence of k str, optional
        Behaviour names (default :func:`afford.learning.default_behaviour_names`).

    Returns
    -------
    dict
        ``behaviours``: list of :func:`behaviour_scores` dicts (with ``behaviour`` and
        ``name``); ``mean``: means of accuracy, balanced accuracy and baseline.
    """
    Y_true = outcome_matrix(Y_true, np.asarray(Y_true).shape[0], field="Y_true")
    Y_pred = outcome_matrix(Y_pred, Y_true.shape[0], field="Y_pred")
    if Y_pred.shape != Y_true.shape:
        raise InputError("Y_pred", Y_pred.shape, f"must match Y_true {Y_true.shape}")
    k = Y_true.shape[1]
    names = list(names) if names is not None else default_behaviour_names(k)
    rows = []
    for b in range(k):
        row = behaviour_scores(
            Y_true[:, b], Y_pred[:, b], majority=None if majority is None else majority[b]
        )
        rows.append({"behaviour": b, "name": names[b], **row})
    return {"behaviours": rows, "mean": summarise(rows)}


def summarise(rows: Sequence[dict[str, Any]]) -> dict[str, float | None]:
    """Means of ``accuracy``, ``balanced_accuracy`` and ``baseline`` over behaviour rows.

    Rows whose value is None (a constant behaviour) are left out; None if all are.
    """
    out = {}
    for key in ("accuracy", "balanced_accuracy", "baseline"):
        values = [r[key] for r in rows if r.get(key) is not None]
        out[key] = float(np.mean(values)) if values else None
    return out


def evaluate_model(
    model: AffordanceModel, X: np.ndarray, Y: np.ndarray, *, names: Sequence[str] | None = None
) -> dict[str, Any]:
    """Held-out scores of a fitted model on features ``X`` (n, F) and 0/1 outcomes ``Y``.

    The baseline predicts the *training* data's majority outcome per behaviour
    (``model.class_counts_``), so it is what a model that learned nothing would score here.
    """
    margins = np.asarray(model.decision_function(X)).reshape(np.shape(X)[0], -1)
    Y = outcome_matrix(Y, margins.shape[0])
    if Y.shape[1] != margins.shape[1]:
        raise InputError("outcomes", Y.shape, f"must have {margins.shape[1]} behaviours")
    majority = [int(np.argmax(c)) for c in model.class_counts_]
    return evaluate_predictions(Y, margins > 0.0, majority=majority, names=names)


def cross_validate(
    X: np.ndarray,
    Y: np.ndarray,
    *,
    config: LearningConfig | None = None,
    cv: int = 5,
    names: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Stratified k-fold cross-validated scores per behaviour (the paper's 5-fold protocol).

    Each fold refits the whole per-behaviour pipeline (scaling, ReliefF, SVM) on the training
    part only. The baseline of a fold predicts its training part's majority outcome.

    Parameters
    ----------
    X : (N, F) float
    Y : (N,) or (N, k) bool or 0/1
    config : LearningConfig, optional
        The settings of every behaviour (the paper's by default).
    cv : int
        Folds (fewer for a behaviour whose minority class is smaller than ``cv``).

    Returns
    -------
    dict
        ``behaviours``: per behaviour ``name``, ``n_features`` (ReliefF's n), ``C`` and the
        scores (``accuracy`` and its fold std, ``balanced_accuracy``, ``baseline``, per-fold
        lists) and ``constant`` (one outcome only); scores are None when the rarer outcome has
        fewer than 2 examples; ``mean`` over the scored behaviours.
    """
    config = config or LearningConfig()
    X = np.asarray(X, dtype=np.float64)
    Y = outcome_matrix(Y, X.shape[0])
    names = list(names) if names is not None else default_behaviour_names(Y.shape[1])
    rows = []
    for b in range(Y.shape[1]):
        row: dict[str, Any] = {
            "behaviour": b,
            "name": names[b],
            "n_features": config.n_relevant,
            "C": config.C,
        }
        counts = np.bincount(Y[:, b], minlength=2)
        if counts.min() < 2:
            # One outcome only (constant), or a single example of one: nothing to validate.
            row.update(
                {
                    "constant": bool(counts.min() == 0),
                    "accuracy": None,
                    "balanced_accuracy": None,
                    "baseline": None,
                }
            )
            rows.append(row)
            continue
        scores = cv_grid(
            X,
            Y[:, b],
            config=config,
            selections=[(config.n_relevant, config.threshold)],
            C_values=[config.C],
            cv=cv,
        )
        row.update({"constant": False, **cv_summary(scores)})
        rows.append(row)
    return {"behaviours": rows, "mean": summarise(rows)}


def cross_validate_boosted(
    X: np.ndarray,
    Y: np.ndarray,
    *,
    config: BoostingConfig | None = None,
    cv: int = 5,
    names: Sequence[str] | None = None,
    n_threads: int | None = None,
    n_jobs: int | None = None,
) -> dict[str, Any]:
    """:func:`cross_validate` for the ``hgb`` kind: boosted trees refitted on each fold.

    The folds are :func:`~afford.learning.search.stratified_folds` of each behaviour, seeded
    with ``config.random_state`` (the SVM kind's folds at the same seed); the baseline of a
    fold predicts its training part's majority outcome.

    Parameters
    ----------
    X : (N, F) float
    Y : (N,) or (N, k) bool or 0/1
    config : BoostingConfig, optional
    cv : int
        Folds (fewer for a behaviour whose rarer outcome has fewer examples).
    n_threads : int or None
        OpenMP threads of each fit (:class:`~afford.learning.BoostedAffordanceModel`).
    n_jobs : int or None
        Processes the folds' fits run on (:func:`afford.learning.jobs.run_jobs`; None: this
        one). The scores do not depend on it.

    Returns
    -------
    dict
        As :func:`cross_validate`'s, with ``n_trees`` (per fold) in place of ``n_features``
        and ``C``; ``n_selected``: the features the trees split on, per fold.
    """
    from afford.learning.jobs import check_n_jobs, run_jobs
    from afford.learning.search import stratified_folds

    check_n_jobs(n_jobs)  # before any fold's fit
    config = config or BoostingConfig()
    Y = outcome_matrix(Y, np.shape(X)[0])
    names = list(names) if names is not None else default_behaviour_names(Y.shape[1])
    rows, calls, owners = [], [], []
    for b in range(Y.shape[1]):
        y = Y[:, b]
        row: dict[str, Any] = {"behaviour": b, "name": names[b]}
        rows.append(row)
        counts = np.bincount(y, minlength=2)
        if counts.min() < 2:
            row.update(constant=bool(counts.min() == 0), accuracy=None, balanced_accuracy=None,
                       baseline=None)  # fmt: skip
            continue
        folds = list(stratified_folds(y, cv, config.random_state).split(np.zeros((y.size, 1)), y))
        # Every fold of every behaviour is one independent fit: one list, on n_jobs processes.
        calls += [(X, y, train, test, config, n_threads) for train, test in folds]
        owners += [b] * len(folds)
    scored = run_jobs(boosted_fold, calls, n_jobs)
    for b, row in enumerate(rows):
        folds = [score for owner, score in zip(owners, scored, strict=True) if owner == b]
        if not folds:
            continue
        accuracy, balanced, baseline, n_selected, n_trees = (
            list(v) for v in zip(*folds, strict=True)
        )
        row.update(
            {
                "constant": False,
                "n_splits": len(folds),
                "accuracy": float(np.mean(accuracy)),
                "accuracy_std": float(np.std(accuracy)),
                "balanced_accuracy": float(np.mean(balanced)),
                "baseline": float(np.mean(baseline)),
                "fold_accuracy": accuracy,
                "fold_balanced_accuracy": balanced,
                "fold_baseline": baseline,
                "n_selected": n_selected,
                "n_trees": n_trees,
            }
        )
    return {"behaviours": rows, "mean": summarise(rows)}


def boosted_fold(
    X: np.ndarray,
    y: np.ndarray,
    train: np.ndarray,
    test: np.ndarray,
    config: BoostingConfig,
    n_threads: int | None,
) -> tuple[float, float, float, int, int]:
    """One fold of :func:`cross_validate_boosted`: the trees fitted on ``train`` (indices into
    ``X`` (N, F) and ``y`` (N,) 0/1) and scored on ``test``.

    Returns
    -------
    tuple
        Accuracy, balanced accuracy, the baseline's accuracy (the training part's majority
        outcome), the features the trees split on, their trees.
    """
    from afford.learning.boosting import BoostedBehaviourClassifier

    fitted = BoostedBehaviourClassifier(config, n_threads=n_threads).fit(X[train], y[train])
    predicted = fitted.predict(X[test])
    majority = int(np.bincount(y[train], minlength=2).argmax())
    return (
        float(np.mean(predicted == y[test])),
        balanced_accuracy(y[test], predicted),
        float(np.mean(y[test] == majority)),
        int(fitted.model_.selected.size),
        fitted.model_.n_trees,
    )
