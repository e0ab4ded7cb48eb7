"""Gradient-boosted trees per behaviour: the ``hgb`` model kind.

Beyond the paper: :class:`BoostedAffordanceModel` fits one scikit-learn
``HistGradientBoostingClassifier`` (:func:`make_hgb`, settings :class:`BoostingConfig`, the
``learners`` experiment's ``hgb-all``) per behaviour on all 3900 features, no scaling and no
selection (or, with ``n_relevant``, on the paper's ReliefF selection of that many, the trees then
made to read the full vector: :func:`on_columns`), and keeps its trees as plain arrays
(:class:`BoostedBehaviour`). Prediction walks those arrays in NumPy, adding the trees' values to the
baseline in scikit-learn's order, so the margins (log-odds of success) equal the fitted classifier's
``decision_function`` to the bit, and a model read from a file (:mod:`afford.io.models`, kind
``"hgb"``) predicts exactly as the fitted one did. A behaviour's ``selected`` features are those its
trees split on: ``predict_image`` computes only those (the union over the behaviours).

Prediction is the shared :class:`afford.learning.predictor.BehaviourPredictor`'s, so
``afford predict``, ``evaluate`` and ``navigate`` take either kind. Its hyper-parameters are
flat scikit-learn parameters, the fields of :class:`BoostingConfig`
(``BoostedAffordanceModel(max_iter=50)``); a ``BoostingConfig`` given first fills them
(:mod:`afford.learning.params`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data
from threadpoolctl import threadpool_limits

from afford.learning.config import HGB_LEARNING_RATE, HGB_MAX_ITER, BoostingConfig
from afford.learning.jobs import check_n_jobs, run_jobs
from afford.learning.params import ConfigParams
from afford.learning.pipeline import binary_labels, predict_labels
from afford.learning.predictor import BehaviourPredictor, data_error, shared_classes

__all__ = [
    "BoostedBehaviour",
    "BoostedBehaviourClassifier",
    "BoostedAffordanceModel",
    "boosted_from_arrays",
    "fit_classifiers",
    "fit_member",
    "MemberPlan",
    "can_stop_early",
    "make_hgb",
    "tree_arrays",
]

#: Rows walked through the trees at once in :meth:`BoostedBehaviour.margins` (bounds the
#: (rows, trees) index arrays to a few MB).
CHUNK_CELLS = 1 << 18


def make_hgb(config: BoostingConfig | None = None) -> HistGradientBoostingClassifier:
    """The unfitted ``HistGradientBoostingClassifier`` of ``config`` (the defaults if None).

    No categorical features and no depth limit (``max_leaf_nodes`` bounds a tree); the
    early-stopping score is the loss on the held-out part.
    """
    config = config or BoostingConfig()
    return HistGradientBoostingClassifier(
        learning_rate=config.learning_rate,
        max_iter=config.max_iter,
        max_leaf_nodes=config.max_leaf_nodes,
        max_depth=None,
        min_samples_leaf=config.min_samples_leaf,
        l2_regularization=config.l2_regularization,
        max_bins=config.max_bins,
        categorical_features=None,
        early_stopping=config.early_stopping,
        scoring="loss",
        validation_fraction=config.validation_fraction,
        n_iter_no_change=config.n_iter_no_change,
        random_state=config.random_state,
    )


def can_stop_early(counts: np.ndarray, fraction: float) -> bool:
    """Whether a stratified split of ``fraction`` held out exists for these class counts.

    scikit-learn's split needs both parts to hold each class, so at least 2 of the rarer one.

    Parameters
    ----------
    counts : (2,) int
        Training outcomes per class.
    fraction : float
        The held-out fraction (``validation_fraction``).
    """
    n = int(np.sum(counts))
    held_out = math.ceil(fraction * n)
    return int(np.min(counts)) >= 2 and held_out >= 2 and n - held_out >= 2


@dataclasses.dataclass(frozen=True, kw_only=True, eq=False)
class BoostedBehaviour:
    """One behaviour's boosted trees as arrays (what prediction and the model file need).

    The trees' nodes are concatenated: tree ``t`` holds nodes
    ``tree_offsets[t]:tree_offsets[t + 1]``, its root first; children are indexed within their
    tree and always after their parent (scikit-learn's pre-order).

    Parameters
    ----------
    tree_offsets : (T + 1,) int64
        Node offsets of the ``T`` trees (``T = 0``: a constant behaviour).
    feature : (M,) int64
        Split feature of each node (0 at a leaf).
    threshold : (M,) float64
        Split threshold: a row goes left where ``x[feature] <= threshold``.
    left, right : (M,) int64
        Children within the tree (0 at a leaf).
    leaf : (M,) bool
        Whether the node is a leaf.
    value : (M,) float64
        A leaf's contribution to the log-odds (the learning rate applied).
    baseline : float
        The log-odds before any tree (a constant behaviour: +1 success, -1 failure, as the SVM
        kind's constant models).
    """

    tree_offsets: np.ndarray
    feature: np.ndarray
    threshold: np.ndarray
    left: np.ndarray
    right: np.ndarray
    leaf: np.ndarray
    value: np.ndarray
    baseline: float

    @property
    def n_trees(self) -> int:
        """Number of trees (boosting rounds)."""
        return int(self.tree_offsets.size - 1)

    @functools.cached_property
    def selected(self) -> np.ndarray:
        """(n,) int64: the features some split reads, ascending."""
        return np.unique(self.feature[~self.leaf]).astype(np.int64)

    @property
    def constant(self) -> bool:
        """True when the model reads no feature (it predicts one outcome always)."""
        return self.selected.size == 0

    @functools.cached_property
    def _routes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """Roots (T,), absolute left and right children (M,) (a leaf its own child), and the
        most steps a walk takes (the largest tree's size bounds it: children follow parents)."""
        roots = self.tree_offsets[:-1]
        base = np.repeat(roots, np.diff(self.tree_offsets))
        own = np.arange(self.leaf.size)
        left = np.where(self.leaf, own, self.left + base)
        right = np.where(self.leaf, own, self.right + base)
        steps = int(np.diff(self.tree_offsets).max()) if self.n_trees else 0
        return roots, left, right, steps

    def margins(self, X: np.ndarray) -> np.ndarray:
        """(n,) float64 log-odds of success of the rows of ``X`` (n, F); positive: afforded.

        The trees' values are added to the baseline one tree after the other, in
        scikit-learn's order: ``decision_function`` of the fitted classifier, to the bit (the mean
        of several models' to rounding, where :func:`averaged` made one of them).
        """
        n = X.shape[0]
        if self.n_trees == 0:
            return np.full(n, self.baseline, dtype=np.float64)
        roots, left, right, steps = self._routes
        out = np.empty(n, dtype=np.float64)
        chunk = max(1, CHUNK_CELLS // self.n_trees)
        for start in range(0, n, chunk):
            rows = X[start : start + chunk]
            node = np.broadcast_to(roots, (rows.shape[0], roots.size)).copy()
            row = np.arange(rows.shape[0])[:, None]
            for _ in range(steps):
                if self.leaf[node].all():
                    break
                go_left = rows[row, self.feature[node]] <= self.threshold[node]
                node = np.where(go_left, left[node], right[node])
            terms = np.empty((rows.shape[0], roots.size + 1), dtype=np.float64)
            terms[:, 0] = self.baseline
            terms[:, 1:] = self.value[node]
            # accumulate adds sequentially: ((baseline + tree 0) + tree 1) + ...
            out[start : start + chunk] = np.add.accumulate(terms, axis=1)[:, -1]
        return out


def tree_arrays(hgb: HistGradientBoostingClassifier) -> BoostedBehaviour:
    """A fitted binary ``HistGradientBoostingClassifier``'s trees as a :class:`BoostedBehaviour`.

    Reads scikit-learn's predictors (``_predictors``, one tree per round for two classes) and
    baseline (``_baseline_prediction``): their node arrays hold raw-value thresholds, so the
    bins are not needed to predict.
    """
    trees = [round_[0].nodes for round_ in hgb._predictors]
    for round_ in hgb._predictors:
        if len(round_) != 1 or round_[0].nodes["is_categorical"].any():
            raise RuntimeError("expected one numerical tree per round (binary outcomes)")
    nodes = np.concatenate(trees)  # at least one round, even with early stopping
    sizes = [t.size for t in trees]
    return BoostedBehaviour(
        tree_offsets=np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
        feature=nodes["feature_idx"].astype(np.int64),
        threshold=nodes["num_threshold"].astype(np.float64),
        left=nodes["left"].astype(np.int64),
        right=nodes["right"].astype(np.int64),
        leaf=nodes["is_leaf"].astype(bool),
        value=nodes["value"].astype(np.float64),
        baseline=float(np.asarray(hgb._baseline_prediction).reshape(-1)[0]),
    )


def relevant_features(X: np.ndarray, codes: np.ndarray, n_relevant: int) -> np.ndarray:
    """(n,) int64 ascending: the columns of ``X`` the paper's learner keeps at ``n_relevant``
    (at most all of them), for :attr:`BoostingConfig.n_relevant`."""
    from afford.learning.config import LearningConfig
    from afford.learning.pipeline import relevant_columns

    n = min(int(n_relevant), X.shape[1])
    return relevant_columns(X, codes, LearningConfig(), [n])[n]


def on_columns(behaviour: BoostedBehaviour, columns: np.ndarray) -> BoostedBehaviour:
    """Trees fitted on ``X[:, columns]`` made to read the full feature vector: each split's
    feature index becomes the column it was (a leaf keeps 0). The margins are the same."""
    feature = np.where(behaviour.leaf, 0, np.asarray(columns, np.int64)[behaviour.feature])
    return dataclasses.replace(behaviour, feature=feature.astype(np.int64))


def averaged(members: Sequence[BoostedBehaviour]) -> BoostedBehaviour:
    """One :class:`BoostedBehaviour` whose margins are the mean of the ``members``' margins.

    The members' trees are concatenated in order, their leaf values divided by the number of
    members, and the baseline is the mean of theirs: ``baseline + sum of the values`` is then
    the mean of each member's log-odds (to rounding), in the arrays one model has, so that
    prediction and the model file need nothing new (:attr:`BoostingConfig.n_models`).
    """
    if len(members) == 1:
        return members[0]
    k = len(members)
    sizes = np.concatenate([np.diff(m.tree_offsets) for m in members])
    return BoostedBehaviour(
        tree_offsets=np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
        # children are indexed within their tree, so the trees' arrays concatenate unchanged
        feature=np.concatenate([m.feature for m in members]),
        threshold=np.concatenate([m.threshold for m in members]),
        left=np.concatenate([m.left for m in members]),
        right=np.concatenate([m.right for m in members]),
        leaf=np.concatenate([m.leaf for m in members]),
        value=np.concatenate([m.value for m in members]) / k,
        baseline=float(np.mean([m.baseline for m in members])),
    )


def member_seeds(config: BoostingConfig) -> list[int | None]:
    """The early-stopping seeds of the ``n_models`` averaged models: ``random_state`` and the
    next ones (wrapping at 2**32), or None for each where it is None."""
    if config.random_state is None:
        return [None] * config.n_models
    return [(config.random_state + i) % 2**32 for i in range(config.n_models)]


def constant_behaviour(success: bool) -> BoostedBehaviour:
    """The tree-less model of a behaviour with one outcome in training: margin +1 or -1."""
    empty_i, empty_f = np.zeros(0, np.int64), np.zeros(0, np.float64)
    return BoostedBehaviour(
        tree_offsets=np.zeros(1, np.int64),
        feature=empty_i,
        threshold=empty_f,
        left=empty_i,
        right=empty_i,
        leaf=np.zeros(0, bool),
        value=empty_f,
        baseline=1.0 if success else -1.0,
    )


@dataclasses.dataclass(frozen=True, eq=False)
class MemberPlan:
    """What is left of one behaviour's fit once its data are checked and its features chosen
    (:meth:`BoostedBehaviourClassifier.plan_fit`): the averaged members to fit.

    Attributes
    ----------
    config : BoostingConfig
        The settings the members use (``n_models`` of them).
    X : (N, n) float or None
        The features the trees see (ReliefF's columns, with ``n_relevant``); None for a
        behaviour of one outcome, which has no trees.
    codes : (N,) int64
        The outcomes as 0/1.
    columns : (n,) int64 or None
        ``X``'s columns in the full feature vector; None: all of them.
    """

    config: BoostingConfig
    X: np.ndarray | None
    codes: np.ndarray
    columns: np.ndarray | None

    def calls(self, n_threads: int | None) -> list[tuple]:
        """The arguments of :func:`fit_member` for each member (none without trees)."""
        if self.X is None:
            return []
        return [
            (self.config, seed, self.X, self.codes, n_threads) for seed in member_seeds(self.config)
        ]


def fit_member(
    config: BoostingConfig,
    seed: int | None,
    X: np.ndarray,
    codes: np.ndarray,
    n_threads: int | None,
) -> BoostedBehaviour:
    """One averaged member: :func:`make_hgb` of ``config`` with early-stopping seed ``seed``,
    fitted on ``X`` (N, n) and ``codes`` (N,) with ``n_threads`` OpenMP threads (the trees do
    not depend on the threads), as arrays."""
    with threadpool_limits(limits=n_threads, user_api="openmp"):
        hgb = make_hgb(dataclasses.replace(config, random_state=seed)).fit(X, codes)
    return tree_arrays(hgb)


class BoostedBehaviourClassifier(ClassifierMixin, BaseEstimator):
    """One behaviour's boosted trees (:func:`make_hgb`) as arrays; any two labels, or one.

    Parameters
    ----------
    config : BoostingConfig or None, default None (the defaults)
    n_threads : int or None, default None
        OpenMP threads of the fit (None: OpenMP's default).

    Attributes
    ----------
    model_ : BoostedBehaviour
    classes_ : (2,) or (1,) array
        See :func:`afford.learning.pipeline.binary_labels`.
    config_ : BoostingConfig
        The settings used (``early_stopping`` False where the data cannot be split for it).
    class_counts_ : (2,) int64
    n_features_in_ : int
    """

    def __init__(self, config: BoostingConfig | None = None, n_threads: int | None = None) -> None:
        self.config = config
        self.n_threads = n_threads

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        return tags

    def fit(self, X: np.ndarray, y: np.ndarray) -> BoostedBehaviourClassifier:
        """Fit on features ``X`` (N, F) and one behaviour's outcomes ``y`` (N,)."""
        plan = self.plan_fit(X, y)
        members = [fit_member(*call) for call in plan.calls(self.n_threads)]
        return self.finish_fit(plan, members)

    def plan_fit(self, X: np.ndarray, y: np.ndarray) -> MemberPlan:
        """Validate ``X`` and ``y``, set ``classes_``, ``class_counts_`` and ``config_``, and
        choose the features (ReliefF's, with ``n_relevant``): what is left to fit, the
        members (:func:`fit_member`, which may run elsewhere), then :meth:`finish_fit`."""
        config = self.config or BoostingConfig()
        X, y = validate_data(self, X, y, dtype=[np.float64, np.float32], ensure_min_samples=2)
        check_classification_targets(y)
        self.classes_, codes = binary_labels(y)
        self.class_counts_ = np.bincount(codes, minlength=2).astype(np.int64)
        if config.early_stopping and not can_stop_early(
            self.class_counts_, config.validation_fraction
        ):
            # Without a split to stop on, every averaged model would be the same: fit one.
            config = dataclasses.replace(config, early_stopping=False, n_models=1)
        self.config_ = config
        if np.unique(codes).size < 2:
            return MemberPlan(config=config, X=None, codes=codes, columns=None)
        columns = None
        if config.n_relevant is not None:
            columns = relevant_features(X, codes, config.n_relevant)
            X = X[:, columns]
        return MemberPlan(config=config, X=X, codes=codes, columns=columns)

    def finish_fit(
        self, plan: MemberPlan, members: Sequence[BoostedBehaviour]
    ) -> BoostedBehaviourClassifier:
        """Set ``model_`` from the members fitted for ``plan`` (:meth:`plan_fit`'s)."""
        if plan.X is None:
            self.model_ = constant_behaviour(bool(plan.codes[0] == 1))
            return self
        fitted = averaged(members)
        self.model_ = fitted if plan.columns is None else on_columns(fitted, plan.columns)
        return self

    def decision_function(self, X: np.ndarray) -> np.ndarray:
        """(n,) float64 log-odds; positive: ``classes_[1]`` (success)."""
        check_is_fitted(self, "model_")
        X = validate_data(self, X, reset=False, dtype=[np.float64, np.float32])
        return self.model_.margins(X)

    def predict(self, X: np.ndarray) -> np.ndarray:
        """(n,) labels from ``classes_``."""
        margins = self.decision_function(X)
        return predict_labels(self.classes_, margins)


def fit_classifiers(
    jobs: Sequence[tuple[BoostedBehaviourClassifier, np.ndarray, np.ndarray]], n_jobs: Any = None
) -> list[BoostedBehaviourClassifier]:
    """Fit each ``(classifier, X, y)`` of ``jobs``, their averaged members all at once on up to
    ``n_jobs`` processes (:func:`afford.learning.jobs.run_jobs`).

    One list of independent fits balances better than one job per classifier: 7 behaviours x 5
    members on 2 workers take 18 rounds of one member's fit, 7 jobs of five members 4 rounds of
    five (20). Each classifier is the same as fitted alone (``classifier.fit(X, y)``),
    whatever ``n_jobs``.

    Returns
    -------
    list of BoostedBehaviourClassifier
        The classifiers of ``jobs``, fitted, in order.
    """
    plans = [classifier.plan_fit(X, y) for classifier, X, y in jobs]
    calls = [
        plan.calls(classifier.n_threads)
        for plan, (classifier, _, _) in zip(plans, jobs, strict=True)
    ]
    members = iter(run_jobs(fit_member, [call for cs in calls for call in cs], n_jobs))
    for plan, cs, (classifier, _, _) in zip(plans, calls, jobs, strict=True):
        classifier.finish_fit(plan, [next(members) for _ in cs])
    return [classifier for classifier, _, _ in jobs]


class BoostedAffordanceModel(ConfigParams, BehaviourPredictor, ClassifierMixin, BaseEstimator):
    """Gradient-boosted trees per behaviour (on all features, or ReliefF's n most relevant), a
    multi-output classifier.

    The ``hgb`` model kind (``afford learn --learner hgb``): the prediction API of
    :class:`afford.learning.AffordanceModel` (``predict``, ``decision_function``, ``score``,
    ``predict_image``, ``known_behaviours``, ``perception_configs``), with log-odds as margins.

    Parameters
    ----------
    config : BoostingConfig or None, default None
        The hyper-parameters of every behaviour as one object (kept from afford 0.3): it fills
        the parameters below; one given beside it must agree with it or be left at its default
        (:mod:`afford.learning.params`).
    max_iter, learning_rate, max_leaf_nodes, min_samples_leaf, l2_regularization, max_bins, \
early_stopping, validation_fraction, n_iter_no_change, random_state, n_relevant, n_models
        The fields of :class:`BoostingConfig`, with its defaults (200 trees at most, learning
        rate 0.1, early stopping, every feature, one model), validated in ``fit``.
    feature_config : dict, FeatureConfig or None
        The perception settings of the features (for :meth:`predict_image`).
    scanner : dict, ScannerSpec or None
        The scanner that made the images (for :meth:`predict_image`).
    n_threads : int or None, default None
        OpenMP threads of the fits (None: OpenMP's default, every core). The trees do not
        depend on it; on a loaded machine one thread is often the faster.
    n_jobs : int or None, default None
        Processes the fits run on (:func:`afford.learning.jobs.run_jobs`: every behaviour's
        averaged members as one list; None: this one, -1: every core), each with one thread
        unless ``n_threads`` says otherwise. The trees do not depend on it.

    Attributes
    ----------
    config_ : BoostingConfig
        The settings fitted with (what the model file records as ``learning``).
    behaviours_ : list of BoostedBehaviour
        One per behaviour, in column order.
    classes_ : array, or a list of k arrays when the behaviours' classes differ
    single_output_ : bool
    behaviour_configs_ : tuple of BoostingConfig
        The settings each behaviour used.
    searches_ : list of None
        No search for this kind (kept for the prediction API's callers).
    class_counts_ : (k, 2) int64
    n_trees_, n_iter_ : (k,) int64
        Trees (boosting rounds) per behaviour, those of all ``n_models`` averaged models.
    n_features_in_ : int
    n_outputs_ : int
    """

    config_kind = BoostingConfig

    def __init__(
        self,
        config: BoostingConfig | None = None,
        feature_config: Any = None,
        scanner: Any = None,
        n_threads: int | None = None,
        n_jobs: int | None = None,
        *,
        max_iter: int = HGB_MAX_ITER,
        learning_rate: float = HGB_LEARNING_RATE,
        max_leaf_nodes: int = 31,
        min_samples_leaf: int = 20,
        l2_regularization: float = 0.0,
        max_bins: int = 255,
        early_stopping: bool = True,
        validation_fraction: float = 0.1,
        n_iter_no_change: int = 10,
        random_state: int | None = 0,
        n_relevant: int | None = None,
        n_models: int = 1,
    ) -> None:
        self._init_settings(
            config,
            {
                "max_iter": max_iter,
                "learning_rate": learning_rate,
                "max_leaf_nodes": max_leaf_nodes,
                "min_samples_leaf": min_samples_leaf,
                "l2_regularization": l2_regularization,
                "max_bins": max_bins,
                "early_stopping": early_stopping,
                "validation_fraction": validation_fraction,
                "n_iter_no_change": n_iter_no_change,
                "random_state": random_state,
                "n_relevant": n_relevant,
                "n_models": n_models,
            },
        )
        self.feature_config = feature_config
        self.scanner = scanner
        self.n_threads = n_threads
        self.n_jobs = n_jobs

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.classifier_tags.multi_class = False
        return tags

    def fit(self, X: np.ndarray, Y: np.ndarray) -> BoostedAffordanceModel:
        """Fit one boosted classifier per behaviour.

        Parameters
        ----------
        X : (N, F) float32 or float64
            Features (the paper's: F = 3900). Finite.
        Y : (N,) or (N, k)
            Outcomes per behaviour, usually 0/1 (1 = success); any two labels per column.

        Returns
        -------
        self

        Raises
        ------
        InputError
            A bad setting (naming the parameter), or bad data.
        """
        config = self.make_config()
        check_n_jobs(self.n_jobs)  # before ReliefF's selections, not after them
        try:
            X, Y = validate_data(
                self, X, Y, multi_output=True, dtype=[np.float64, np.float32], ensure_min_samples=2
            )
        except ValueError as error:
            raise data_error(error, "features", np.shape(X)) from None
        check_classification_targets(Y)
        single = Y.ndim == 1
        columns = Y.reshape(-1, 1) if single else Y
        fitted = fit_classifiers(
            [(BoostedBehaviourClassifier(config, self.n_threads), X, y) for y in columns.T],
            self.n_jobs,
        )
        self.config_ = config
        self.behaviours_ = [e.model_ for e in fitted]
        self.classes_ = shared_classes([e.classes_ for e in fitted], single_output=single)
        self.single_output_ = single
        self.behaviour_configs_ = tuple(e.config_ for e in fitted)
        self.searches_ = [None] * len(fitted)
        self.class_counts_ = np.stack([e.class_counts_ for e in fitted])
        self.n_outputs_ = len(fitted)
        return self

    @property
    def n_trees_(self) -> np.ndarray:
        """(k,) int64: trees per behaviour."""
        check_is_fitted(self, "behaviours_")
        return np.array([b.n_trees for b in self.behaviours_], dtype=np.int64)

    @property
    def n_iter_(self) -> np.ndarray:
        """(k,) int64: boosting rounds per behaviour, :attr:`n_trees_` under scikit-learn's
        name for what ``max_iter`` bounds (0 for a behaviour of one outcome)."""
        return self.n_trees_


def boosted_from_arrays(
    behaviours: Sequence[BoostedBehaviour],
    *,
    classes: Sequence[np.ndarray],
    single_output: bool,
    configs: Sequence[BoostingConfig],
    class_counts: np.ndarray,
    n_features: int,
    config: BoostingConfig | None = None,
    feature_config: Any = None,
    scanner: Any = None,
) -> BoostedAffordanceModel:
    """A fitted :class:`BoostedAffordanceModel` from its arrays (what a model file holds)."""
    model = BoostedAffordanceModel(config=config, feature_config=feature_config, scanner=scanner)
    model.config_ = config or BoostingConfig()
    model.behaviours_ = list(behaviours)
    model.classes_ = shared_classes(classes, single_output=single_output)
    model.single_output_ = single_output
    model.behaviour_configs_ = tuple(configs)
    model.searches_ = [None] * len(behaviours)
    model.class_counts_ = np.asarray(class_counts, dtype=np.int64)
    model.n_features_in_ = int(n_features)
    model.n_outputs_ = len(behaviours)
    return model
