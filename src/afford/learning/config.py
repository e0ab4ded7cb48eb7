"""The learning settings (paper 4.3, 5.1 and the Appendix) as one frozen, validated dataclass.

:class:`LearningConfig` carries the seven hyper-parameters of one behaviour's model (how many
features ReliefF keeps, the SVM cost, the relevance threshold, the solver, ReliefF's ``m`` and
``k``, the seed) through the estimators, the search, the cross-validation, the model file and
the command line, so that none of them spells the seven out again.

Solvers (``solver=``):

* ``"liblinear"`` (default): ``LinearSVC(dual=False)``, squared hinge loss solved in the primal
  (trust-region Newton). bench/bench_svm.py (docs/benchmarks.md "SVM"): about 80 x faster than
  libsvm at 4000 x 320, C = 250, with held-out accuracy within 1-2 points; liblinear's dual
  solver stops at its iteration limit at these costs.
* ``"libsvm"``: ``SVC(kernel="linear")``, the paper's exact hinge-loss optimum (LIBSVM); minutes
  per behaviour at the paper's C and sizes.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field
from sklearn.svm import SVC, LinearSVC

from afford.errors import InputError
from afford.validation import Bool, Float, PositiveFloat, PositiveInt, frozen

__all__ = [
    "LearningConfig",
    "BoostingConfig",
    "LEARNERS",
    "HGB_MAX_ITER",
    "HGB_LEARNING_RATE",
    "FEATURE_GRID",
    "C_GRID",
    "MAX_ITERATIONS",
    "PAPER_ITERATIONS",
    "SOLVERS",
    "SearchConfig",
    "check_iterations",
    "make_svm",
    "max_iterations",
]

#: The Appendix's grid: number of relevant features n and SVM cost C.
FEATURE_GRID: tuple[int, ...] = (20, 40, 80, 160, 320, 640)
C_GRID: tuple[float, ...] = (1.0, 10.0, 100.0, 250.0, 500.0)
SOLVERS: tuple[str, ...] = ("liblinear", "libsvm")
#: The model kinds of ``afford learn --learner``: the paper's ReliefF + linear SVM, and
#: gradient-boosted trees on all features (:class:`BoostingConfig`).
LEARNERS: tuple[str, ...] = ("svm", "hgb")

#: scikit-learn's seeds are 32-bit: a larger one would fail only after the fit.
Seed = Annotated[int, Field(ge=0, lt=2**32, strict=True)]

#: ReliefF's m in the paper (5.1), and the default.
PAPER_ITERATIONS = 1000
#: ReliefF's m, at most, whatever the data: the most episodes an exploration dataset may hold
#: (``afford.data.preflight.MAX_EPISODES``). Each iteration is a nearest-neighbour search over
#: every training sample (N x F distances), so m is also bounded by the data,
#: :func:`max_iterations`.
MAX_ITERATIONS = 1_000_000
Iterations = Annotated[int, Field(ge=1, le=MAX_ITERATIONS, strict=True)]


@frozen
class LearningConfig:
    """The hyper-parameters of one behaviour's model (MinMax -> ReliefF -> linear SVM).

    Parameters
    ----------
    n_relevant : int or None, default 320
        Features ReliefF keeps, the most relevant first (the paper's 5.1: 100-400; Figure 14:
        87 % at 320). None: keep those above ``threshold``. At most all of them are kept.
    C : float, default 250
        SVM cost (the paper: 250-500).
    threshold : float or None, default None
        Keep only features whose ReliefF weight is above this (with ``n_relevant``: the top
        ``n_relevant`` of those). With neither set: weights above 0.
    solver : {"liblinear", "libsvm"}, default "liblinear"
        See the module docstring.
    n_iterations : int, "all" or None, default 1000
        ReliefF's ``m`` (the paper: 1000), 1..:data:`MAX_ITERATIONS`, and on ``N`` training
        samples at most :func:`max_iterations` ``(N)`` (:func:`check_iterations`); ``"all"``
        or None: every sample once.
    n_neighbors : int, default 10
        ReliefF's ``k``, nearest hits and misses per sample (the paper: 10).
    random_state : int in [0, 2**32) or None, default 0
        Seed of ReliefF's draws and of the cross-validation folds.
    false_afforded_cost : float, default 1
        Weight, in the SVM's loss, of an outcome of the negative class (``classes_[0]``: the
        behaviour failed) against one of the positive (afforded). Above 1 the SVM pays more for
        calling afforded what fails, the error that makes a robot crash, and so makes fewer of
        them, at the price of more false "not afforded" (docs/generalisation.md). 1: the
        paper's unweighted SVM, bit for bit.
    """

    n_relevant: PositiveInt | None = 320
    C: PositiveFloat = 250.0
    threshold: Float | None = None
    solver: Literal["liblinear", "libsvm"] = "liblinear"
    n_iterations: Iterations | Literal["all"] | None = PAPER_ITERATIONS
    n_neighbors: PositiveInt = 10
    random_state: Seed | None = 0
    false_afforded_cost: PositiveFloat = 1.0


def max_iterations(n_samples: int) -> int:
    """The most ReliefF iterations worth running on ``n_samples`` training samples.

    ReliefF draws the samples without replacement (afford.learning.relieff): after ``N`` draws
    every sample has been drawn once, and each further draw repeats one, adding time (a
    nearest-neighbour search over all ``N`` samples each) and no information. So m is at most
    ``N``, or the paper's 1000 (:data:`PAPER_ITERATIONS`) where ``N`` is smaller, so that the
    paper's setting runs on any dataset. 100,000 iterations on 300 episodes ran over 10 minutes.
    """
    return max(int(n_samples), PAPER_ITERATIONS)


def check_iterations(
    config: LearningConfig, n_samples: int, *, field: str = "n_iterations"
) -> None:
    """Refuse a ``config`` whose ReliefF iterations exceed :func:`max_iterations` of the data.

    Called before the fit, once the number of training samples is known.

    Raises
    ------
    InputError
        Naming ``field`` (``--iterations`` on the command line), the value and the limit.
    """
    m, limit = config.n_iterations, max_iterations(n_samples)
    if isinstance(m, int) and m > limit:
        raise InputError(
            field,
            m,
            f"must be at most {limit} on {n_samples} training episodes (their number or the "
            f"paper's {PAPER_ITERATIONS}, the larger: more only repeats ReliefF's draws; 'all' "
            "draws each once)",
        )


def make_svm(config: LearningConfig) -> LinearSVC | SVC:
    """The unfitted linear SVM of ``config`` (its ``solver``, ``C`` and
    ``false_afforded_cost``), for labels coded 0 (failed) and 1 (afforded)."""
    cost = config.false_afforded_cost
    # No class_weight at all at cost 1: the paper's SVM exactly, as before the option existed.
    weights = None if cost == 1.0 else {0: cost, 1: 1.0}
    if config.solver == "liblinear":
        # Primal trust-region Newton on the squared hinge: converges where the dual hinge
        # stops at max_iter, and is ~80 x faster than libsvm at these sizes (bench_svm.py).
        return LinearSVC(C=config.C, dual=False, class_weight=weights)
    return SVC(kernel="linear", C=config.C, cache_size=1000, class_weight=weights)


@frozen
class SearchConfig:
    """The hyper-parameter search of ``afford learn --search`` (paper 5.1, Appendix).

    Parameters
    ----------
    n_grid : tuple of int, default (20, 40, 80, 160, 320, 640)
        Numbers of relevant features to try.
    C_grid : tuple of float, default (1, 10, 100, 250, 500)
        SVM costs to try.
    cv : int >= 2, default 5
        Stratified folds (fewer for a behaviour whose rarer outcome has fewer examples).
    """

    n_grid: tuple[PositiveInt, ...] = FEATURE_GRID
    C_grid: tuple[PositiveFloat, ...] = C_GRID
    cv: Annotated[int, Field(ge=2, strict=True)] = 5

    def __post_init__(self) -> None:
        if not self.n_grid or not self.C_grid:
            raise InputError("search", (self.n_grid, self.C_grid), "grids must not be empty")


#: The boosting's most trees per behaviour and its learning rate: the ``learners``
#: experiment's ``hgb-all`` at paper scale, and ``afford learn --learner hgb``'s defaults.
HGB_MAX_ITER = 200
HGB_LEARNING_RATE = 0.1


@frozen
class BoostingConfig:
    """The hyper-parameters of one behaviour's gradient-boosted trees (``--learner hgb``).

    scikit-learn's ``HistGradientBoostingClassifier`` on all features (no scaling) or, with
    ``n_relevant``, on the paper's ReliefF selection of that many, with every setting written out,
    so that a model file records what was fitted whatever scikit-learn's defaults become. The
    defaults are the ``learners`` experiment's ``hgb-all`` (200 trees at most, learning rate 0.1,
    early stopping on a tenth of the training data after 10 rounds without a better loss) and
    scikit-learn 1.9's own.

    Parameters
    ----------
    max_iter : int, default 200
        Most boosting rounds (one tree each, binary outcomes).
    learning_rate : float in (0, 1], default 0.1
        Shrinkage of every tree's values.
    max_leaf_nodes : int >= 2, default 31
        Leaves per tree, at most.
    min_samples_leaf : int >= 1, default 20
        Training samples per leaf, at least.
    l2_regularization : float >= 0, default 0
        L2 penalty on the leaves' values.
    max_bins : int in [2, 255], default 255
        Histogram bins per feature.
    early_stopping : bool, default True
        Stop when the loss on ``validation_fraction`` of the training data (stratified) has
        not improved for ``n_iter_no_change`` rounds. A behaviour whose data cannot be split so
        (its held-out part would miss an outcome) is fitted without, and records so.
    validation_fraction : float in (0, 1), default 0.1
    n_iter_no_change : int >= 1, default 10
    random_state : int in [0, 2**32) or None, default 0
        Seed of the early-stopping split (and of the cross-validation folds).
    n_relevant : int >= 1 or None, default None
        Fit each behaviour's trees on its ``n_relevant`` most relevant features, those the
        paper's learner keeps at that n (min-max scaling, then ReliefF with
        :class:`LearningConfig`'s 1000 iterations, 10 neighbours and seed 0:
        :func:`afford.learning.pipeline.relevant_columns`); None: on every feature. The trees
        still read the features by their index in the full vector, so prediction and the
        model file are the same either way.
    n_models : int >= 1, default 1
        Average the log-odds of this many boosted models per behaviour, each fitted on the same
        data (and selection) but stopped early on its own validation split (seeds
        ``random_state``, ``random_state + 1``, ...): the early-stopping split is the trees'
        one source of randomness, and averaging over it lowers the variance of the margins
        (bench/bench_tree_models.py). Needs ``early_stopping`` (without it the models are the
        same). The averaged trees are stored as one model, their leaf values divided by
        ``n_models``, so prediction and the model file are unchanged.
    """

    max_iter: PositiveInt = HGB_MAX_ITER
    learning_rate: Annotated[float, Field(gt=0, le=1, strict=True, allow_inf_nan=False)] = (
        HGB_LEARNING_RATE
    )
    max_leaf_nodes: Annotated[int, Field(ge=2, strict=True)] = 31
    min_samples_leaf: PositiveInt = 20
    l2_regularization: Annotated[float, Field(ge=0, strict=True, allow_inf_nan=False)] = 0.0
    max_bins: Annotated[int, Field(ge=2, le=255, strict=True)] = 255
    early_stopping: Bool = True
    validation_fraction: Annotated[float, Field(gt=0, lt=1, strict=True)] = 0.1
    n_iter_no_change: PositiveInt = 10
    random_state: Seed | None = 0
    n_relevant: PositiveInt | None = None
    n_models: PositiveInt = 1

    def __post_init__(self) -> None:
        if self.n_models > 1 and not self.early_stopping:
            raise InputError(
                "n_models",
                self.n_models,
                "averages models stopped early on their own splits; it needs early_stopping "
                "(without it every model is the same)",
            )
