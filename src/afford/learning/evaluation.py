"""Evaluation: cross-validated and held-out accuracy per behaviour, beside the baselines.

Traversability classes are unbalanced (most scenes let most behaviours through, or the
opposite), so every accuracy comes with the majority-class baseline (always predicting the
training data's more frequent outcome) and the balanced accuracy (the mean of the recall of
successes and of failures; 0.5 for any constant predictor). Pure functions over arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.learning.model import (
    DEFAULT_C,
    DEFAULT_N_FEATURES,
    DEFAULT_SOLVER,
    N_BEHAVIOURS,
    AffordanceModel,
    _check_C,
    _check_n,
    _cv_summary,
    behaviour_names,
    check_features,
    check_outcomes,
    cv_grid,
)
from afford.learning.relieff import DEFAULT_N_ITERATIONS, DEFAULT_N_NEIGHBORS

__all__ = [
    "behaviour_scores",
    "evaluate_predictions",
    "evaluate_model",
    "cross_validate",
    "summarise",
]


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
    confusion = np.zeros((2, 2), np.int64)
    np.add.at(confusion, (y_true, y_pred), 1)
    recalls = [confusion[c, c] / confusion[c].sum() for c in (0, 1) if confusion[c].sum() > 0]
    if majority is None:
        majority = int(np.bincount(y_true, minlength=2).argmax())
    return {
        "n": int(y_true.size),
        "accuracy": float(np.mean(y_true == y_pred)),
        "balanced_accuracy": float(np.mean(recalls)),
        "baseline": float(np.mean(y_true == majority)),
        "confusion": confusion.tolist(),
        "success_rate": float(np.mean(y_true)),
    }


def evaluate_predictions(
    Y_true: np.ndarray,
    Y_pred: np.ndarray,
    *,
    majority: Sequence[int] | None = None,
    names: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Scores of all seven behaviours and their means.

    Parameters
    ----------
    Y_true, Y_pred : (n, 7) bool or 0/1
    majority : sequence of 7 ints, optional
        Training majority outcome per behaviour (for the baseline).
    names : sequence of 7 str, optional
        Behaviour names (default :func:`afford.learning.behaviour_names`).

    Returns
    -------
    dict
        ``behaviours``: list of :func:`behaviour_scores` dicts (with ``name``); ``mean``: means of
        accuracy, balanced accuracy and baseline over the behaviours.
    """
    Y_true = check_outcomes(Y_true, np.asarray(Y_true).shape[0], field="Y_true")
    Y_pred = check_outcomes(Y_pred, Y_true.shape[0], field="Y_pred")
    names = list(names) if names is not None else behaviour_names()
    rows = []
    for b in range(N_BEHAVIOURS):
        row = behaviour_scores(
            Y_true[:, b], Y_pred[:, b], majority=None if majority is None else majority[b]
        )
        rows.append({"behaviour": b, "name": names[b], **row})
    return {"behaviours": rows, "mean": summarise(rows)}


def summarise(rows: Sequence[dict[str, Any]]) -> dict[str, float | None]:
    """Means of ``accuracy``, ``balanced_accuracy`` and ``baseline`` over behaviour rows.

    Rows whose value is None (a constant behaviour) are left out; None if all are.
    """
    keys = ("accuracy", "balanced_accuracy", "baseline")
    out = {}
    for key in keys:
        values = [r[key] for r in rows if r.get(key) is not None]
        out[key] = float(np.mean(values)) if values else None
    return out


def evaluate_model(model: AffordanceModel, X: np.ndarray, Y: np.ndarray) -> dict[str, Any]:
    """Held-out scores of a fitted model on features ``X`` (n, F) and outcomes ``Y`` (n, 7).

    The baseline predicts the *training* data's majority outcome per behaviour (recorded in the
    model), so it is what a model that learned nothing would score here.
    """
    X = check_features(X, n_features=model.n_features_in_)
    Y = check_outcomes(Y, X.shape[0])
    metadata = getattr(model, "metadata_", None) or {}
    counts = (metadata.get("training") or {}).get("class_counts")
    majority = None if counts is None else [int(np.argmax(c)) for c in counts]
    names = metadata.get("behaviour_names")
    return evaluate_predictions(Y, model.predict(X), majority=majority, names=names)


def cross_validate(
    X: np.ndarray,
    Y: np.ndarray,
    *,
    n_features: int | Sequence[int | None] | None = DEFAULT_N_FEATURES,
    C: float | Sequence[float] = DEFAULT_C,
    threshold: float | None = None,
    cv: int = 5,
    solver: str = DEFAULT_SOLVER,
    n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
    n_neighbors: int = DEFAULT_N_NEIGHBORS,
    random_state: int | None = 0,
) -> dict[str, Any]:
    """Stratified k-fold cross-validated scores per behaviour (the paper's 5-fold protocol).

    Each fold refits the whole per-behaviour pipeline (scaling, ReliefF, SVM) on the training
    part only. The baseline of a fold predicts its training part's majority outcome.

    Parameters
    ----------
    X : (N, F) float
    Y : (N, 7) bool or 0/1
    n_features, C : one value or 7 values
        Per-behaviour settings (see :class:`AffordanceModel`).
    cv : int
        Folds (fewer for a behaviour whose minority class is smaller than ``cv``).

    Returns
    -------
    dict
        ``behaviours``: per behaviour ``name``, ``n_features``, ``C`` and the scores (``accuracy``
        and its fold std, ``balanced_accuracy``, ``baseline``, per-fold lists) and ``constant``
        (one outcome only); scores are None when the rarer outcome has fewer than 2 examples;
        ``mean`` over the scored behaviours.
    """
    X = check_features(X).astype(np.float64)
    Y = check_outcomes(Y, X.shape[0])
    n_list = _seven(n_features, "n_features")
    C_list = _seven(C, "C")
    names = behaviour_names()
    rows = []
    for b in range(N_BEHAVIOURS):
        y = Y[:, b].astype(np.int64)
        row: dict[str, Any] = {
            "behaviour": b,
            "name": names[b],
            "n_features": _check_n(n_list[b]),
            "C": _check_C(C_list[b]),
        }
        counts = np.bincount(y, minlength=2)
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
            y,
            selections=[(row["n_features"], threshold)],
            C_values=[row["C"]],
            cv=cv,
            solver=solver,
            n_iterations=n_iterations,
            n_neighbors=n_neighbors,
            random_state=random_state,
        )
        row.update({"constant": False, **_cv_summary(scores, 0, 0)})
        rows.append(row)
    return {"behaviours": rows, "mean": summarise(rows)}


def _seven(value: Any, name: str) -> list[Any]:
    if isinstance(value, Sequence) and not isinstance(value, str):
        if len(value) != N_BEHAVIOURS:
            raise InputError(name, value, f"must be one value or {N_BEHAVIOURS} values")
        return list(value)
    return [value] * N_BEHAVIOURS
