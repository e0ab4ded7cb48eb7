"""ReliefF feature weighting (paper Algorithm 3) as a scikit-learn feature selector.

The algorithm, for a training set of ``N`` samples with ``F`` features:

1. Normalise every feature to [0, 1] by its minimum and maximum over the training set. A constant
   feature has no range: its normalised value is 0 everywhere and its weight is exactly 0.
2. Draw ``m`` samples. For each, find its ``k`` nearest *hits* (same class) and ``k`` nearest
   *misses* (any other class) by Manhattan (L1) distance over all normalised features. A sample
   is never its own neighbour.
3. Update every weight: ``w_d += (mean over misses of |x_l[d] - x_miss[d]|
   - mean over hits of |x_l[d] - x_hit[d]|) / m``. With ``k`` hits and ``k`` misses this is
   Algorithm 3's update with its ``1 / (m k)`` factor.

Choices the paper leaves open, and what this implementation does:

* **Sampling.** The ``m`` samples are drawn *without* replacement (a random permutation; when
  ``m > N``, successive permutations), seeded by ``random_state``. The paper says "select a random
  feature vector"; drawing without replacement is the same thing except that no sample is used
  twice before every sample has been used once, which only lowers the variance.
  ``n_iterations=None`` or ``"all"`` uses every sample exactly once, in order (``m = N``):
  skrebate's behaviour, and the least noisy estimate (bench/bench_relieff.py reports how many
  planted features each finds in its top 20).
* **Fewer than k neighbours.** When a class has fewer than ``k`` other members (or the other
  classes fewer than ``k`` together), all that exist are used and the mean is over those: the
  ``1/k`` becomes ``1/(number found)``, as in skrebate.
* **One class only.** There are no misses; the miss term is 0 and each weight is minus the mean
  hit difference (<= 0), so no feature counts as relevant under the default threshold. A
  ``UserWarning`` says so. No exception, no NaN.
* **More than two classes.** Misses are the ``k`` nearest samples of *any* other class, pooled,
  as Algorithm 3 reads ("execution results different from r"). Kononenko's prior-weighted
  per-class misses (skrebate's multiclass mode) are not used; the paper's problems are binary.
* **Ties** in distance are broken by the lower sample index. Distances are summed in float32
  (``precision="float32"``, the default: about 2 x faster than float64 here), so two neighbours
  whose distances differ by less than float32 rounding (~1e-7 relative) may swap;
  ``precision="float64"`` removes that. The weights themselves are always summed in float64 from
  the raw feature values.

Selection: ``n_features_to_select`` keeps the top ``n`` features by weight (at most all),
``threshold`` keeps those with weight above it, both together keep the top ``n`` of those above
the threshold, and neither keeps the features with positive weight (``threshold = 0``: a feature
that differs more between classes than within them).
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.feature_selection import SelectorMixin
from sklearn.utils import check_random_state
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, check_memory, validate_data

from afford.errors import InputError
from afford.learning import _relieff_kernels as kernels

__all__ = ["ReliefF", "relieff_weights", "selection_mask"]


def _check_int(name: str, value: object, *, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise InputError(name, value, f"must be an integer >= {minimum}")
    return int(value)


#: The paper's ReliefF settings (5.1): m = 1000 sampled instances, k = 10 nearest hits/misses.
DEFAULT_N_ITERATIONS = 1000
DEFAULT_N_NEIGHBORS = 10


def relieff_weights(
    X: np.ndarray,
    y: np.ndarray,
    *,
    n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
    n_neighbors: int = DEFAULT_N_NEIGHBORS,
    random_state: int | np.random.Generator | np.random.RandomState | None = None,
    precision: str = "float32",
) -> np.ndarray:
    """ReliefF weights of the features of ``X`` for labels ``y`` (see the module docstring).

    Parameters
    ----------
    X : (N, F) array of float
        Training features (any scale; normalised here). Finite values only.
    y : (N,) array
        Class labels (any hashable values; compared for equality only).
    n_iterations : int, "all" or None
        ``m``, the number of samples drawn; ``"all"``/``None`` uses every sample once (``m = N``).
    n_neighbors : int
        ``k``, nearest hits and nearest misses per drawn sample (10 in the paper).
    random_state : int, Generator, RandomState or None
        Seed of the draw (ignored when ``m = N`` with ``"all"``/``None``).
    precision : {"float32", "float64"}
        Arithmetic of the neighbour search's distances.

    Returns
    -------
    (F,) float64
        The weights, in [-1, 1]; 0 for constant features.
    """
    X = np.asarray(X)
    if X.dtype not in (np.float32, np.float64):
        X = X.astype(np.float64)
    X = np.ascontiguousarray(X)
    y = np.asarray(y)
    if X.ndim != 2 or y.shape != (X.shape[0],):
        raise InputError("X, y", (X.shape, y.shape), "need X of shape (N, F) and y of shape (N,)")
    n_samples = X.shape[0]
    if n_samples < 2:
        raise InputError("X", X.shape, "ReliefF needs at least 2 samples (got 1 sample)")
    if not np.isfinite(X).all():
        raise InputError("X", "non-finite", "features must be finite (no NaN or infinity)")
    k = _check_int("n_neighbors", n_neighbors, minimum=1)
    if precision not in ("float32", "float64"):
        raise InputError("precision", precision, "must be 'float32' or 'float64'")

    if n_iterations is None or (isinstance(n_iterations, str) and n_iterations == "all"):
        samples = np.arange(n_samples, dtype=np.int64)
    else:
        m = _check_int("n_iterations", n_iterations, minimum=1)
        rng = (
            check_random_state(random_state)
            if not isinstance(random_state, np.random.Generator)
            else random_state
        )
        # Without replacement: successive permutations, cut to m.
        rounds = -(-m // n_samples)
        samples = np.concatenate([rng.permutation(n_samples) for _ in range(rounds)])[:m]
        samples = samples.astype(np.int64)

    _, labels = np.unique(y, return_inverse=True)
    labels = labels.astype(np.int64).reshape(-1)
    if labels.max() == 0:
        warnings.warn(
            "ReliefF: only one class in y, so there are no misses; the weights are minus the "
            "within-class differences (<= 0) and carry no information on relevance",
            UserWarning,
            stacklevel=3,
        )

    lo = X.min(axis=0).astype(np.float64)
    span = X.max(axis=0).astype(np.float64) - lo
    span[~(span > 0.0)] = 0.0
    # Only the neighbour search reads the normalised copy; the weights use X itself.
    if precision == "float32":
        Xn = kernels.normalised_float32(X, lo, span)
    else:
        Xn = np.where(span > 0.0, (X - lo) / np.where(span > 0.0, span, 1.0), 0.0)
    hits, misses, n_hits, n_misses = kernels.nearest_hits_misses(Xn, labels, samples, k)
    return kernels.weight_update(X, span, samples, hits, misses, n_hits, n_misses)


class ReliefF(SelectorMixin, BaseEstimator):
    """ReliefF feature selection (Kononenko 1994; Ugur & Sahin 2010, Algorithm 3).

    Parameters
    ----------
    n_iterations : int, "all" or None, default 1000
        ``m``, samples drawn without replacement (the paper: 1000). ``"all"`` or ``None``: every
        sample once, ``m = N`` (skrebate's behaviour; least noise).
    n_neighbors : int, default 10
        ``k``, nearest hits and nearest misses per sample (the paper: 10).
    n_features_to_select : int or None, default None
        Keep the ``n`` highest-weighted features (at most all of them).
    threshold : float or None, default None
        Keep features whose weight is above this. With neither set: ``threshold = 0``.
    random_state : int, RandomState or None, default None
        Seed of the draw of the ``m`` samples.
    precision : {"float32", "float64"}, default "float32"
        Arithmetic of the neighbour search's distances (weights are always float64).
    memory : str, joblib.Memory or None, default None
        Cache the weights on disk, keyed on the data and the settings above (not on
        ``n_features_to_select`` or ``threshold``): a grid search over ``n`` then computes
        them once per fold (:func:`afford.learning.search.grid_search`).

    Attributes
    ----------
    feature_importances_ : (F,) float64
        The ReliefF weights, in [-1, 1].
    ranking_ : (F,) int64
        Feature indices, highest weight first (ties: lower index first).
    classes_ : ndarray
        The class labels seen.
    n_features_in_ : int
        Number of features seen in ``fit``.

    Notes
    -----
    See the module docstring for sampling, ties, small and one-class data. Time: one pass of the
    distance loop costs ``m * N * F`` operations; ~1.5 s for ``m = 1000`` at ``N = 5000``,
    ``F = 3900`` on 2 cores (numba, parallel over blocks of samples).
    """

    def __init__(
        self,
        n_iterations: int | str | None = DEFAULT_N_ITERATIONS,
        n_neighbors: int = DEFAULT_N_NEIGHBORS,
        n_features_to_select: int | None = None,
        threshold: float | None = None,
        random_state: int | np.random.RandomState | None = None,
        precision: str = "float32",
        memory: str | object | None = None,
    ) -> None:
        self.n_iterations = n_iterations
        self.n_neighbors = n_neighbors
        self.n_features_to_select = n_features_to_select
        self.threshold = threshold
        self.random_state = random_state
        self.precision = precision
        self.memory = memory

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        return tags

    def fit(self, X: np.ndarray, y: np.ndarray) -> ReliefF:
        """Compute the feature weights.

        Parameters
        ----------
        X : (N, F) array of float
            Training features.
        y : (N,) array
            Class labels.

        Returns
        -------
        self
        """
        X, y = validate_data(
            self, X, y, dtype=[np.float64, np.float32], ensure_min_samples=2, y_numeric=False
        )
        check_classification_targets(y)
        if self.n_features_to_select is not None:
            _check_int("n_features_to_select", self.n_features_to_select, minimum=1)
        if self.threshold is not None and not np.isfinite(self.threshold):
            raise InputError("threshold", self.threshold, "must be a finite number")
        self.classes_ = np.unique(y)
        weights = check_memory(self.memory).cache(relieff_weights)
        self.feature_importances_ = weights(
            X,
            y,
            n_iterations=self.n_iterations,
            n_neighbors=self.n_neighbors,
            random_state=self.random_state,
            precision=self.precision,
        )
        self.ranking_ = np.argsort(-self.feature_importances_, kind="stable").astype(np.int64)
        return self

    def _get_support_mask(self) -> np.ndarray:
        check_is_fitted(self, "feature_importances_")
        return selection_mask(
            self.feature_importances_, self.ranking_, self.n_features_to_select, self.threshold
        )


def selection_mask(
    weights: np.ndarray,
    ranking: np.ndarray,
    n_features_to_select: int | None,
    threshold: float | None,
) -> np.ndarray:
    """Which features a ReliefF selector keeps (see :class:`ReliefF`).

    Parameters
    ----------
    weights : (F,) float
        ReliefF weights.
    ranking : (F,) int
        Feature indices, best first (``ReliefF.ranking_``).
    n_features_to_select : int or None
        Keep at most this many, the best first.
    threshold : float or None
        Keep only features whose weight is above it; with neither set, 0.

    Returns
    -------
    (F,) bool
    """
    if threshold is None and n_features_to_select is None:
        threshold = 0.0
    mask = np.ones(weights.shape, dtype=bool) if threshold is None else weights > threshold
    if n_features_to_select is not None:
        top = np.zeros(weights.shape, dtype=bool)
        ranked = ranking[mask[ranking]]
        top[ranked[:n_features_to_select]] = True
        mask = top
    return mask
