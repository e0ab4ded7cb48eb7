"""One behaviour's model (paper Algorithm 2): min-max scaling, ReliefF top-n, a linear SVM.

* :func:`behaviour_pipeline` builds it as a plain scikit-learn ``Pipeline``.
* :class:`BehaviourClassifier` is the same pipeline as a classifier that also handles what a
  behaviour's data can be: outcomes of one class only (it then predicts that class always, as a
  ``DummyClassifier`` would), any two labels, and the optional search of ``n`` and ``C``. After
  fitting it keeps only what prediction needs, as plain arrays (:class:`BehaviourModel`).
  :class:`afford.learning.AffordanceModel` fits one per behaviour (``MultiOutputClassifier``).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.model_selection import GridSearchCV
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import MinMaxScaler
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from afford.errors import InputError
from afford.learning.config import LearningConfig, SearchConfig, make_svm
from afford.learning.relieff import ReliefF, selection_mask
from afford.learning.search import best_index, search_behaviour, stratified_folds

__all__ = [
    "BehaviourModel",
    "BehaviourClassifier",
    "behaviour_pipeline",
    "binary_labels",
    "grid_search",
    "relevant_columns",
]


def behaviour_pipeline(config: LearningConfig | None = None, *, memory: Any = None) -> Pipeline:
    """One behaviour's model: MinMaxScaler -> ReliefF selection -> linear SVM.

    Parameters
    ----------
    config : LearningConfig, optional
        The settings (the paper's defaults if omitted).
    memory : str, joblib.Memory or None
        Passed to :class:`ReliefF` (cache its weights across a grid search).

    Returns
    -------
    sklearn.pipeline.Pipeline
        Steps ``"scale"``, ``"select"``, ``"svm"``.
    """
    config = config or LearningConfig()
    return Pipeline(
        [
            ("scale", MinMaxScaler()),
            (
                "select",
                ReliefF(
                    n_iterations=config.n_iterations,
                    n_neighbors=config.n_neighbors,
                    n_features_to_select=config.n_relevant,
                    threshold=config.threshold,
                    random_state=config.random_state,
                    memory=memory,
                ),
            ),
            ("svm", make_svm(config)),
        ]
    )


@dataclasses.dataclass(frozen=True, kw_only=True, eq=False)
class BehaviourModel:
    """What one behaviour's prediction needs, as arrays.

    Parameters
    ----------
    selected : (n,) int64
        Indices of the features used (ascending).
    scale, offset : (n,) float64
        The min-max scaling of those features: ``x * scale + offset``.
    coef : (n,) float64
        SVM weights on the scaled selected features.
    intercept : float
        SVM bias. A constant model (one class in training) has no features and bias +1 or -1.
    relevance : (F,) float64
        ReliefF weights of all features (zeros for a constant model).
    """

    selected: np.ndarray
    scale: np.ndarray
    offset: np.ndarray
    coef: np.ndarray
    intercept: float
    relevance: np.ndarray

    @property
    def constant(self) -> bool:
        """True when the model predicts one outcome always (no features)."""
        return self.selected.size == 0

    def margins(self, X: np.ndarray) -> np.ndarray:
        """(n,) float64 SVM margins of the rows of ``X`` (n, F); positive: the positive class."""
        if self.constant:
            return np.full(X.shape[0], self.intercept)
        # The operations, in the order, of MinMaxScaler.transform then the SVM: the margins are
        # those of the fitted pipeline to the bit.
        scaled = X[:, self.selected].astype(np.float64)
        scaled *= self.scale
        scaled += self.offset
        return scaled @ self.coef + self.intercept


def binary_labels(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The classes of one behaviour's outcomes and the outcomes as 0/1 codes.

    Outcomes that are all 0 or 1 (bool, int or float) have the classes ``[0, 1]`` (fail,
    success) even when one of them is absent, so that a behaviour that always succeeded still
    reads "1 = success". Any other labels: their sorted unique values (one or two).

    Returns
    -------
    classes : (2,) or (1,) array
    codes : (N,) int64
        Index of each outcome's class (1 = ``classes[1]``, the positive class).
    """
    values = np.unique(y)
    if values.size > 2:
        raise InputError(
            "outcomes",
            values[:5].tolist(),
            "Only binary classification is supported: at most 2 outcomes per behaviour",
        )
    if y.dtype.kind in "biuf" and np.isin(values, (0, 1)).all():
        classes = np.array([0, 1], dtype=y.dtype)
    else:
        classes = values
    return classes, np.searchsorted(classes, y).astype(np.int64)


class BehaviourClassifier(ClassifierMixin, BaseEstimator):
    """One behaviour's traversability classifier: :func:`behaviour_pipeline` as arrays.

    Parameters
    ----------
    config : LearningConfig or None, default None (the paper's settings)
        The hyper-parameters.
    search : SearchConfig or None, default None
        Choose ``n_relevant`` and ``C`` by cross-validation first
        (:func:`afford.learning.search.search_behaviour`); skipped when the rarer outcome has
        fewer than 2 examples.

    Attributes
    ----------
    model_ : BehaviourModel
    classes_ : (2,) or (1,) array
        See :func:`binary_labels`.
    config_ : LearningConfig
        The settings used (the search's choice, if any).
    search_ : dict or None
        The search's result (:func:`search_behaviour`), if it ran.
    scaler_min_, scaler_scale_ : (F,) float64
        The min-max scaling of all features: ``x * scale + min``.
    class_counts_ : (2,) int64
        Training outcomes per class code.
    n_features_in_ : int
    """

    def __init__(
        self, config: LearningConfig | None = None, search: SearchConfig | None = None
    ) -> None:
        self.config = config
        self.search = search

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        return tags

    def fit(self, X: np.ndarray, y: np.ndarray) -> BehaviourClassifier:
        """Fit on features ``X`` (N, F) and one behaviour's outcomes ``y`` (N,)."""
        config = self.config or LearningConfig()
        X, y = validate_data(self, X, y, dtype=[np.float64, np.float32], ensure_min_samples=2)
        check_classification_targets(y)
        self.classes_, codes = binary_labels(y)
        self.class_counts_ = np.bincount(codes, minlength=2).astype(np.int64)
        self.search_ = None
        if self.search is not None and self.class_counts_.min() >= 2:
            # On the features as given (float32 from a dataset), as afford 0.2.0 searched.
            self.search_ = search_behaviour(X, codes, config=config, search=self.search)
            config = dataclasses.replace(
                config, n_relevant=self.search_["n_relevant"], C=self.search_["C"]
            )
        self.config_ = config
        # float64 from here, so that the pipeline and the stored arrays agree to the bit.
        X = X.astype(np.float64, copy=False)
        if np.unique(codes).size < 2:
            # One outcome only: nothing to separate; predict it always.
            scaler = MinMaxScaler().fit(X)
            self.model_ = BehaviourModel(
                selected=np.zeros(0, np.int64),
                scale=np.zeros(0, np.float64),
                offset=np.zeros(0, np.float64),
                coef=np.zeros(0, np.float64),
                intercept=1.0 if codes[0] == 1 else -1.0,
                relevance=np.zeros(X.shape[1], np.float64),
            )
        else:
            pipe = behaviour_pipeline(config).fit(X, codes)
            scaler = pipe["scale"]
            selected = np.flatnonzero(pipe["select"].get_support()).astype(np.int64)
            if selected.size == 0:
                raise InputError("threshold", config.threshold, "selects no feature")
            self.model_ = BehaviourModel(
                selected=selected,
                scale=scaler.scale_[selected].astype(np.float64),
                offset=scaler.min_[selected].astype(np.float64),
                coef=np.asarray(pipe["svm"].coef_, dtype=np.float64).reshape(-1),
                intercept=float(np.asarray(pipe["svm"].intercept_).reshape(-1)[0]),
                relevance=pipe["select"].feature_importances_.astype(np.float64),
            )
        self.scaler_min_ = scaler.min_.astype(np.float64)
        self.scaler_scale_ = scaler.scale_.astype(np.float64)
        return self

    def decision_function(self, X: np.ndarray) -> np.ndarray:
        """(n,) float64 SVM margins; positive: ``classes_[1]`` (success)."""
        check_is_fitted(self, "model_")
        X = validate_data(self, X, reset=False, dtype=[np.float64, np.float32])
        return self.model_.margins(X)

    def predict(self, X: np.ndarray) -> np.ndarray:
        """(n,) labels from ``classes_``."""
        margins = self.decision_function(X)
        return predict_labels(self.classes_, margins)


def predict_labels(classes: np.ndarray, margins: np.ndarray) -> np.ndarray:
    """Labels of margins: ``classes[1]`` where positive, ``classes[0]`` otherwise."""
    if classes.size == 1:
        return np.full(margins.shape, classes[0], dtype=classes.dtype)
    return classes[(margins > 0.0).astype(np.intp)]


def grid_search(
    y: np.ndarray,
    *,
    config: LearningConfig | None = None,
    search: SearchConfig | None = None,
    memory: Any = None,
) -> GridSearchCV:
    """The search of :func:`~afford.learning.search.search_behaviour` as a ``GridSearchCV``.

    Over :func:`behaviour_pipeline` with ``n_relevant`` x ``C``, the folds of
    :func:`~afford.learning.search.stratified_folds` for ``y``, the scores ``accuracy`` and
    ``balanced_accuracy``, and the tie-breaking of ``search_behaviour`` as its ``refit`` rule.
    With ``memory`` (a directory or ``joblib.Memory``) ReliefF's weights are computed once per
    fold.

    Parameters
    ----------
    y : (N,) int 0/1
        The behaviour's outcomes (the folds depend on its class counts).
    config, search : LearningConfig, SearchConfig, optional
    memory : str, joblib.Memory or None

    Returns
    -------
    GridSearchCV
        Unfitted; ``fit(X, y)`` it. ``cv_results_["mean_test_accuracy"]``, reshaped to
        (len(n_grid), len(C_grid)), equals ``search_behaviour``'s ``grid``.
    """
    config = config or LearningConfig()
    search = search or SearchConfig()
    n_grid, C_grid = list(search.n_grid), list(search.C_grid)

    def refit(results: dict[str, Any]) -> int:
        mean = np.asarray(results["mean_test_accuracy"]).reshape(len(n_grid), len(C_grid))
        return best_index(mean, n_grid, C_grid)

    return GridSearchCV(
        behaviour_pipeline(config, memory=memory),
        # n outer, C inner: cv_results_ then run in search_behaviour's [n][C] order.
        {"select__n_features_to_select": n_grid, "svm__C": C_grid},
        scoring={"accuracy": "accuracy", "balanced_accuracy": "balanced_accuracy"},
        cv=stratified_folds(y, search.cv, config.random_state),
        refit=refit,
    )


def relevant_columns(
    X: np.ndarray, labels: np.ndarray, config: LearningConfig, ns: list[int]
) -> dict[int, np.ndarray]:
    """The columns the paper's pipeline keeps at each n: ReliefF (``config``'s iterations,
    neighbours and seed) on the min-max scaled features, its n most relevant.

    Parameters
    ----------
    X : (N, F) float
        Training features.
    labels : (N,) int
        One behaviour's outcomes.
    config : LearningConfig
    ns : list of int

    Returns
    -------
    dict
        Per n, the (n,) int64 ascending column indices: those of
        ``BehaviourClassifier(LearningConfig(n_relevant=n))`` fitted on the same data.
    """
    X = np.asarray(X, dtype=np.float64)
    relief = ReliefF(
        n_iterations=config.n_iterations,
        n_neighbors=config.n_neighbors,
        random_state=config.random_state,
    ).fit(MinMaxScaler().fit_transform(X), labels)
    return {
        n: np.flatnonzero(
            selection_mask(relief.feature_importances_, relief.ranking_, n, config.threshold)
        ).astype(np.int64)
        for n in ns
    }
