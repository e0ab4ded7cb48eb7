"""Per-behaviour models (paper Algorithm 2) and the seven-behaviour :class:`AffordanceModel`.

For each behaviour: min-max scaling, ReliefF selection (top ``n`` or a relevance threshold), a
linear SVM with cost ``C``. :func:`behaviour_pipeline` builds that as a scikit-learn ``Pipeline``;
:class:`AffordanceModel` fits seven of them and keeps only what prediction needs, as plain arrays
(scaler, selected indices, SVM weights and bias), so a model loaded from a file predicts exactly
as the fitted one did.

Solvers (``solver=``):

* ``"liblinear"`` (default): ``LinearSVC(dual=False)``, squared hinge loss solved in the primal.
  Measured here (FACTS and bench/bench_svm.py, docs/benchmarks.md): ~80 x faster than libsvm at
  4000 x 400, C = 250, with held-out accuracy within 1-2 points.
* ``"libsvm"``: ``SVC(kernel="linear")``, the paper's exact hinge-loss optimum (LIBSVM); minutes
  per behaviour at the paper's C and sizes.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.metrics import balanced_accuracy_score
from sklearn.model_selection import StratifiedKFold
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import MinMaxScaler
from sklearn.svm import SVC, LinearSVC

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, BEHAVIOUR_NAMES, N_BEHAVIOURS
from afford.errors import InputError
from afford.learning.relieff import (
    DEFAULT_N_ITERATIONS,
    DEFAULT_N_NEIGHBORS,
    ReliefF,
    selection_mask,
)

__all__ = [
    "BEHAVIOUR_ANGLES_DEG",
    "N_BEHAVIOURS",
    "FEATURE_GRID",
    "C_GRID",
    "AffordanceModel",
    "behaviour_pipeline",
    "behaviour_names",
    "search_behaviour",
    "check_features",
    "check_outcomes",
]


#: The Appendix's grid: number of relevant features n and SVM cost C.
FEATURE_GRID: tuple[int, ...] = (20, 40, 80, 160, 320, 640)
C_GRID: tuple[float, ...] = (1.0, 10.0, 100.0, 250.0, 500.0)

SOLVERS = ("liblinear", "libsvm")
DEFAULT_SOLVER = "liblinear"
#: The fixed setting of the paper's 5.1 (100-400 features, C 250-500): 320 features, C = 250.
DEFAULT_N_FEATURES = 320
DEFAULT_C = 250.0


def behaviour_names() -> list[str]:
    """Names of the seven behaviours, e.g. ``"turn+0"`` (as the dataset names them)."""
    return list(BEHAVIOUR_NAMES)


def _svm(solver: str, C: float):
    if solver == "liblinear":
        # Primal trust-region Newton on the squared hinge: converges where the dual hinge
        # stops at max_iter (FACTS), and is ~80 x faster than libsvm at these sizes.
        return LinearSVC(C=C, dual=False)
    if solver == "libsvm":
        return SVC(kernel="linear", C=C, cache_size=1000)
    raise InputError("solver", solver, f"must be one of {SOLVERS}")


def _check_C(C: object) -> float:
    if isinstance(C, bool) or not isinstance(C, int | float) or not np.isfinite(C) or C <= 0:
        raise InputError("C", C, "must be a finite positive number")
    return float(C)


def _check_n(n: object) -> int | None:
    if n is None:
        return None
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise InputError("n_features", n, "must be a positive integer")
    return int(n)


def behaviour_pipeline(
    *,
    n_features: int | None = DEFAULT_N_FEATURES,
    C: float = DEFAULT_C,
    threshold: float | None = None,
    solver: str = DEFAULT_SOLVER,
    n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
    n_neighbors: int = DEFAULT_N_NEIGHBORS,
    random_state: int | None = 0,
) -> Pipeline:
    """One behaviour's model: MinMaxScaler -> ReliefF selection -> linear SVM.

    Parameters
    ----------
    n_features : int or None
        Keep the ``n`` most relevant features (the paper: 100-400); None: use ``threshold``.
    C : float
        SVM cost (the paper: 250-500).
    threshold : float or None
        Keep features with ReliefF weight above this (with ``n_features``: both apply).
    solver : {"liblinear", "libsvm"}
        See the module docstring.
    n_iterations, n_neighbors, random_state
        Passed to :class:`ReliefF` (``m``, ``k``, seed).

    Returns
    -------
    sklearn.pipeline.Pipeline
        Steps ``"scale"``, ``"select"``, ``"svm"``.
    """
    return Pipeline(
        [
            ("scale", MinMaxScaler()),
            (
                "select",
                ReliefF(
                    n_iterations=n_iterations,
                    n_neighbors=n_neighbors,
                    n_features_to_select=_check_n(n_features),
                    threshold=threshold,
                    random_state=random_state,
                ),
            ),
            ("svm", _svm(solver, _check_C(C))),
        ]
    )


def check_features(X: Any, *, n_features: int | None = None, field: str = "features") -> np.ndarray:
    """Validate a feature matrix: 2-D, real, finite; returns it as a float array (no copy if so).

    Raises
    ------
    InputError
        Naming what is wrong.
    """
    X = np.asarray(X)
    if X.ndim == 1:
        raise InputError(field, X.shape, "must be 2-D (n_samples, n_features); reshape(1, -1)")
    if X.ndim != 2:
        raise InputError(field, X.shape, "must be 2-D (n_samples, n_features)")
    if not (np.issubdtype(X.dtype, np.floating) or np.issubdtype(X.dtype, np.integer)):
        raise InputError(field, str(X.dtype), "must be a real numeric array")
    if n_features is not None and X.shape[1] != n_features:
        raise InputError(field, X.shape, f"must have {n_features} features per row")
    if not np.isfinite(X).all():
        raise InputError(field, "NaN or infinity", "features must be finite")
    return X


def check_outcomes(Y: Any, n_samples: int, *, field: str = "outcomes") -> np.ndarray:
    """Validate an outcome matrix (N, 7) of 0/1 (or bool); returns it as int8 0/1."""
    Y = np.asarray(Y)
    if Y.ndim == 1:
        Y = Y.reshape(-1, 1)
    if Y.shape != (n_samples, N_BEHAVIOURS):
        raise InputError(field, Y.shape, f"must have shape ({n_samples}, {N_BEHAVIOURS})")
    if Y.dtype == bool:
        return Y.astype(np.int8)
    if not np.issubdtype(Y.dtype, np.integer) and not np.issubdtype(Y.dtype, np.floating):
        raise InputError(field, str(Y.dtype), "must be bool or 0/1 integers")
    bad = ~np.isin(Y, (0, 1))
    if bad.any():
        raise InputError(field, Y[bad][0].item(), "outcomes must be 0 (fail) or 1 (success)")
    return Y.astype(np.int8)


# -- hyper-parameter search ---------------------------------------------------------------------


def _folds(y: np.ndarray, cv: int, random_state: int | None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Stratified folds; fewer than ``cv`` when the minority class is smaller than ``cv``."""
    counts = np.bincount(y, minlength=2)
    n_splits = int(min(cv, counts.min()))
    if n_splits < 2:
        raise InputError("cv", cv, f"the minority class has {counts.min()} samples: too few")
    splitter = StratifiedKFold(n_splits=n_splits, shuffle=True, random_state=random_state)
    return list(splitter.split(np.zeros((y.size, 1)), y))


def cv_grid(
    X: np.ndarray,
    y: np.ndarray,
    *,
    selections: Sequence[tuple[int | None, float | None]],
    C_values: Sequence[float],
    cv: int = 5,
    solver: str = DEFAULT_SOLVER,
    n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
    n_neighbors: int = DEFAULT_N_NEIGHBORS,
    random_state: int | None = 0,
) -> dict[str, Any]:
    """Cross-validated scores of one behaviour over a grid of selections and costs.

    ReliefF is fitted once per fold and its ranking reused for every selection (the pipeline would
    refit it per grid point: same result, 30 x the cost).

    Parameters
    ----------
    X : (N, F) float
        Features.
    y : (N,) int 0/1
        Outcomes of one behaviour.
    selections : sequence of (n_features, threshold)
        Feature selections to try (as in :func:`selection_mask`).
    C_values : sequence of float
        Costs to try.
    cv : int
        Folds (stratified, shuffled with ``random_state``); fewer if the minority class is smaller.

    Returns
    -------
    dict
        ``accuracy`` and ``balanced_accuracy``: (folds, selections, costs) arrays;
        ``baseline``: (folds,) accuracy of predicting the training fold's majority class;
        ``n_selected``: (folds, selections) features used; ``n_splits``.
    """
    y = np.asarray(y).astype(np.int64)
    folds = _folds(y, cv, random_state)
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
            n_iterations=n_iterations, n_neighbors=n_neighbors, random_state=random_state
        ).fit(X_train, y[train])
        majority = int(np.bincount(y[train], minlength=2).argmax())
        baseline[f] = np.mean(y[test] == majority)
        for s, (n, threshold) in enumerate(selections):
            columns = np.flatnonzero(
                selection_mask(relief.feature_importances_, relief.ranking_, n, threshold)
            )
            n_selected[f, s] = columns.size
            for c, C in enumerate(C_values):
                if columns.size == 0:
                    predicted = np.full(test.size, majority)
                else:
                    svm = _svm(solver, C).fit(X_train[:, columns], y[train])
                    predicted = svm.predict(X_test[:, columns])
                accuracy[f, s, c] = np.mean(predicted == y[test])
                balanced[f, s, c] = _balanced(y[test], predicted)
    return {
        "accuracy": accuracy,
        "balanced_accuracy": balanced,
        "baseline": baseline,
        "n_selected": n_selected,
        "n_splits": len(folds),
    }


def _balanced(y_true: np.ndarray, y_pred: np.ndarray) -> float:
    with warnings.catch_warnings():
        # A test fold with one class only: sklearn warns and averages the classes present.
        warnings.simplefilter("ignore")
        return float(balanced_accuracy_score(y_true, y_pred))


def search_behaviour(
    X: np.ndarray,
    y: np.ndarray,
    *,
    n_grid: Sequence[int] = FEATURE_GRID,
    C_grid: Sequence[float] = C_GRID,
    cv: int = 5,
    solver: str = DEFAULT_SOLVER,
    n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
    n_neighbors: int = DEFAULT_N_NEIGHBORS,
    random_state: int | None = 0,
) -> dict[str, Any]:
    """Choose ``n`` and ``C`` for one behaviour by cross-validated accuracy (paper 5.1, Appendix).

    The best mean accuracy wins; ties go to fewer features, then to the smaller cost.

    Returns
    -------
    dict (JSON-serialisable)
        ``n_features``, ``C``: chosen; ``cv``: the scores of the chosen setting (fold means and
        per-fold lists; optimistic by the choice among the grid); ``grid``: mean accuracy for
        every (n, C), as nested lists ``[n][C]``.
    """
    n_grid = [int(_check_n(n)) for n in n_grid]
    C_grid = [_check_C(C) for C in C_grid]
    scores = cv_grid(
        X,
        y,
        selections=[(n, None) for n in n_grid],
        C_values=C_grid,
        cv=cv,
        solver=solver,
        n_iterations=n_iterations,
        n_neighbors=n_neighbors,
        random_state=random_state,
    )
    mean = scores["accuracy"].mean(axis=0)
    best_value = mean.max()
    # First best in (n ascending, C ascending) order: fewer features, then smaller cost.
    order = sorted(
        ((s, c) for s in range(len(n_grid)) for c in range(len(C_grid))),
        key=lambda sc: (n_grid[sc[0]], C_grid[sc[1]]),
    )
    s, c = next(sc for sc in order if mean[sc] == best_value)
    return {
        "n_features": n_grid[s],
        "C": C_grid[c],
        "cv": _cv_summary(scores, s, c),
        "grid": {
            "n_features": n_grid,
            "C": C_grid,
            "mean_accuracy": mean.tolist(),
        },
    }


def _cv_summary(scores: dict[str, Any], s: int, c: int) -> dict[str, Any]:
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


def _names(names: Sequence[str] | None) -> list[str]:
    if names is None:
        return behaviour_names()
    names = [str(n) for n in names]
    if len(names) != N_BEHAVIOURS:
        raise InputError("behaviour_names", names, f"must name {N_BEHAVIOURS} behaviours")
    return names


# -- the seven-behaviour model -----------------------------------------------------------------


@dataclasses.dataclass(frozen=True, kw_only=True)
class BehaviourModel:
    """What one behaviour's prediction needs, as arrays.

    Parameters
    ----------
    selected : (n,) int64
        Indices of the features used (ascending).
    coef : (n,) float64
        SVM weights on the scaled selected features.
    intercept : float
        SVM bias. A constant model (one class in training) has no features and bias +1 or -1.
    relevance : (F,) float64
        ReliefF weights of all features (zeros for a constant model).
    """

    selected: np.ndarray
    coef: np.ndarray
    intercept: float
    relevance: np.ndarray


class AffordanceModel(BaseEstimator):
    """Seven per-behaviour traversability models (paper Algorithm 2, Figure 5).

    Parameters
    ----------
    n_features : int, sequence of 7 ints, or None, default 320
        Relevant features per behaviour (the paper: 100-400; Figure 14: 87 % at 320).
        None: select by ``threshold``.
    C : float or sequence of 7 floats, default 250
        SVM cost (the paper: 250-500).
    threshold : float or None
        ReliefF relevance threshold (with ``n_features``: both apply).
    solver : {"liblinear", "libsvm"}, default "liblinear"
        See the module docstring.
    n_iterations : int, "all" or None, default 1000
        ReliefF's ``m`` (the paper: 1000).
    n_neighbors : int, default 10
        ReliefF's ``k``.
    random_state : int or None, default 0
        Seed of ReliefF's draws and of the cross-validation folds.

    Attributes
    ----------
    behaviours_ : list of BehaviourModel
        One per behaviour, in behaviour order.
    scaler_min_, scaler_scale_ : (F,) float64
        The min-max scaling: ``x * scale + min``.
    selected_features_ : list of (n_i,) int64
        Indices used by each behaviour.
    relevance_ : (7, F) float64
        ReliefF weights per behaviour.
    params_ : list of dict
        ``n_features`` and ``C`` used per behaviour.
    n_features_in_ : int
    metadata_ : dict
        Feature config, robot and scanner specs, training data, cv scores (what the file keeps).
    """

    def __init__(
        self,
        n_features: int | Sequence[int] | None = DEFAULT_N_FEATURES,
        C: float | Sequence[float] = DEFAULT_C,
        threshold: float | None = None,
        solver: str = DEFAULT_SOLVER,
        n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
        n_neighbors: int = DEFAULT_N_NEIGHBORS,
        random_state: int | None = 0,
    ) -> None:
        self.n_features = n_features
        self.C = C
        self.threshold = threshold
        self.solver = solver
        self.n_iterations = n_iterations
        self.n_neighbors = n_neighbors
        self.random_state = random_state

    # -- fitting ------------------------------------------------------------------------------

    def _per_behaviour(self, value: Any, name: str) -> list[Any]:
        if isinstance(value, Sequence) and not isinstance(value, str):
            if len(value) != N_BEHAVIOURS:
                raise InputError(name, value, f"must be one value or {N_BEHAVIOURS} values")
            return list(value)
        return [value] * N_BEHAVIOURS

    def fit(
        self,
        X: np.ndarray,
        Y: np.ndarray,
        *,
        feature_config: dict | None = None,
        robot: dict | None = None,
        scanner: dict | None = None,
        dataset_id: str | None = None,
        cv_scores: Sequence[dict | None] | None = None,
        search: Sequence[dict | None] | None = None,
        behaviour_names: Sequence[str] | None = None,
    ) -> AffordanceModel:
        """Fit the seven behaviours' models.

        Parameters
        ----------
        X : (N, F) float32 or float64
            Features (the paper: F = 3900).
        Y : (N, 7) bool or 0/1 int
            Outcomes, 1 = success (the behaviour's traversability is afforded).
        feature_config, robot, scanner : dict or config dataclass, optional
            Recorded in the model (and used by :meth:`predict_image`).
        dataset_id : str, optional
            The training dataset's id, recorded.
        cv_scores, search : sequence of 7 dicts, optional
            Cross-validation and search results to record with the model.
        behaviour_names : sequence of 7 str, optional
            The dataset's names of the behaviours (default: :func:`behaviour_names`).

        Returns
        -------
        self
        """
        from afford.config import to_dict

        # float64 throughout, so that the pipeline and the stored arrays agree to the bit.
        X = check_features(X).astype(np.float64)
        Y = check_outcomes(Y, X.shape[0])
        if X.shape[0] < 2:
            raise InputError("features", X.shape, "need at least 2 samples to learn from")
        n_list = [_check_n(n) for n in self._per_behaviour(self.n_features, "n_features")]
        C_list = [_check_C(C) for C in self._per_behaviour(self.C, "C")]
        if self.solver not in SOLVERS:
            raise InputError("solver", self.solver, f"must be one of {SOLVERS}")

        scaler = MinMaxScaler().fit(X)
        self.scaler_min_ = scaler.min_.astype(np.float64)
        self.scaler_scale_ = scaler.scale_.astype(np.float64)
        self.n_features_in_ = X.shape[1]
        behaviours = []
        params = []
        for b in range(N_BEHAVIOURS):
            y = Y[:, b].astype(np.int64)
            if np.unique(y).size < 2:
                # One outcome only: nothing to separate; predict it always.
                behaviours.append(
                    BehaviourModel(
                        selected=np.zeros(0, np.int64),
                        coef=np.zeros(0, np.float64),
                        intercept=1.0 if y[0] == 1 else -1.0,
                        relevance=np.zeros(X.shape[1], np.float64),
                    )
                )
                params.append({"n_features": n_list[b], "C": C_list[b], "constant": True})
                continue
            pipe = behaviour_pipeline(
                n_features=n_list[b],
                C=C_list[b],
                threshold=self.threshold,
                solver=self.solver,
                n_iterations=self.n_iterations,
                n_neighbors=self.n_neighbors,
                random_state=self.random_state,
            )
            pipe.fit(X, y)
            if not (
                np.array_equal(pipe["scale"].min_, scaler.min_)
                and np.array_equal(pipe["scale"].scale_, scaler.scale_)
            ):
                raise AssertionError("per-behaviour scalers differ from the shared one")
            selected = np.flatnonzero(pipe["select"].get_support()).astype(np.int64)
            svm = pipe["svm"]
            if selected.size == 0:
                raise InputError(
                    "threshold", self.threshold, f"selects no feature for behaviour {b}"
                )
            coef = np.asarray(svm.coef_, dtype=np.float64).reshape(-1)
            intercept = float(np.asarray(svm.intercept_).reshape(-1)[0])
            if list(svm.classes_) != [0, 1]:
                raise AssertionError(f"unexpected classes {svm.classes_}")
            behaviours.append(
                BehaviourModel(
                    selected=selected,
                    coef=coef,
                    intercept=intercept,
                    relevance=pipe["select"].feature_importances_.astype(np.float64),
                )
            )
            params.append({"n_features": n_list[b], "C": C_list[b], "constant": False})
        self.behaviours_ = behaviours
        self.params_ = params

        def plain(value: Any) -> Any:
            if value is None or isinstance(value, dict):
                return value
            return to_dict(value)

        counts = [np.bincount(Y[:, b], minlength=2).tolist() for b in range(N_BEHAVIOURS)]
        names = _names(behaviour_names)
        self.metadata_ = {
            "behaviour_names": names,
            "feature_config": plain(feature_config),
            "robot": plain(robot),
            "scanner": plain(scanner),
            "training": {
                "dataset_id": dataset_id,
                "n_samples": int(X.shape[0]),
                "class_counts": counts,  # per behaviour: [fails, successes]
            },
            "learning": {
                "solver": self.solver,
                "threshold": self.threshold,
                "n_iterations": self.n_iterations,
                "n_neighbors": self.n_neighbors,
                "random_state": self.random_state,
            },
            "cv": list(cv_scores) if cv_scores is not None else [None] * N_BEHAVIOURS,
            "search": list(search) if search is not None else [None] * N_BEHAVIOURS,
        }
        return self

    # -- prediction -----------------------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "behaviours_"):
            from sklearn.exceptions import NotFittedError

            raise NotFittedError("this AffordanceModel is not fitted yet; call fit or load_model")

    @property
    def selected_features_(self) -> list[np.ndarray]:
        self._check_fitted()
        return [b.selected for b in self.behaviours_]

    @property
    def relevance_(self) -> np.ndarray:
        self._check_fitted()
        return np.stack([b.relevance for b in self.behaviours_])

    @property
    def union_features_(self) -> np.ndarray:
        """(n,) int64: the features any behaviour uses, ascending (what an image must yield)."""
        self._check_fitted()
        return np.unique(np.concatenate([b.selected for b in self.behaviours_])).astype(np.int64)

    def decision_function(self, features: np.ndarray) -> np.ndarray:
        """SVM margins per behaviour.

        Parameters
        ----------
        features : (n, F) float
            Feature vectors (F = ``n_features_in_``).

        Returns
        -------
        (n, 7) float64
            Positive: the behaviour is predicted to succeed (traversable).
        """
        self._check_fitted()
        X = check_features(features, n_features=self.n_features_in_)
        margins = np.empty((X.shape[0], N_BEHAVIOURS), np.float64)
        for b, (idx, scale, offset, coef, intercept) in enumerate(self._linear_parts()):
            if idx.size == 0:
                margins[:, b] = intercept
                continue
            # Same operations, in the same order, as MinMaxScaler.transform then the SVM.
            scaled = X[:, idx].astype(np.float64)
            scaled *= scale
            scaled += offset
            margins[:, b] = scaled @ coef + intercept
        return margins

    def _linear_parts(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]]:
        """Per behaviour: indices, their scale and offset, weights, bias (cached; same values)."""
        key = (id(self.behaviours_), id(self.scaler_scale_), id(self.scaler_min_))
        cached = getattr(self, "_linear_cache", None)
        if cached is None or cached[0] != key:
            parts = [
                (
                    m.selected,
                    self.scaler_scale_[m.selected],
                    self.scaler_min_[m.selected],
                    m.coef,
                    m.intercept,
                )
                for m in self.behaviours_
            ]
            cached = (key, parts)
            self._linear_cache = cached
        return cached[1]

    def predict(self, features: np.ndarray) -> np.ndarray:
        """Afforded or not, per behaviour.

        Parameters
        ----------
        features : (n, F) float

        Returns
        -------
        (n, 7) bool
            True: the behaviour is predicted to succeed.
        """
        return self.decision_function(features) > 0.0

    def predict_image(
        self, range_image: np.ndarray, *, return_margins: bool = False
    ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Predict from a range image, computing only the features the model uses (paper 5.3).

        Calls ``afford.perception.extract_features(image, config=..., scanner=...,
        select=union_features_)`` with the feature config and scanner the model was trained with.

        Parameters
        ----------
        range_image : (H, W) float
            A processed range image in metres (360 x 360 by default).
        return_margins : bool
            Also return the margins.

        Returns
        -------
        (7,) bool, and (7,) float64 margins if asked
            Equal to ``predict(full_features)`` for the same image, exactly.
        """
        self._check_fitted()
        from afford import perception

        extract = getattr(perception, "extract_features", None)
        if extract is None:
            raise RuntimeError("afford.perception.extract_features is not available")
        config, scanner = self._perception_configs()
        union = self.union_features_
        values = np.asarray(extract(range_image, config=config, scanner=scanner, select=union))
        if values.shape != union.shape:
            raise AssertionError(f"extract_features returned shape {values.shape}")
        # Scatter into a full-length row so that prediction runs exactly the code of predict().
        full = np.zeros((1, self.n_features_in_), dtype=values.dtype)
        full[0, union] = values
        margins = self.decision_function(full)[0]
        predicted = margins > 0.0
        return (predicted, margins) if return_margins else predicted

    def _perception_configs(self) -> tuple[Any, Any]:
        """The recorded feature config and scanner spec as perception's dataclasses (or None)."""
        from afford import perception
        from afford.config import from_dict
        from afford.geometry import ScannerSpec

        meta = getattr(self, "metadata_", {}) or {}
        config = meta.get("feature_config")
        if config is not None:
            cls = getattr(perception, "FeatureConfig", None)
            config = from_dict(cls, config, where="model.feature_config") if cls else None
        scanner = meta.get("scanner")
        if scanner is not None:
            scanner = from_dict(ScannerSpec, scanner, where="model.scanner")
        return config, scanner
