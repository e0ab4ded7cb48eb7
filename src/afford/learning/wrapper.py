"""Sequential forward selection with the project's linear SVM, fast (paper 7.1, sequentialfs).

The wrapper of the paper's Discussion: start with no feature; at each step add the candidate
whose addition gives the best cross-validated accuracy of a linear SVM on min-max scaled
features; stop after ``n_features`` steps. It is what scikit-learn's
``SequentialFeatureSelector(make_pipeline(MinMaxScaler(), LinearSVC(C=C, dual=False)),
direction="forward", cv=cv)`` computes, made fast for thousands of candidates:

* **One small exact solver.** ``LinearSVC(dual=False)`` minimises, over ``v = (w, b)``,
  ``0.5 |v|^2 + C sum_i max(0, 1 - y_i (w . x_i + b))^2`` (liblinear regularises the bias as a
  feature of constant value 1). A candidate model has at most ``n_features + 1`` columns, so a
  generalised Newton method with the full (d x d) Hessian and a backtracking line search,
  compiled with numba, reaches the optimum in a few iterations; it stops when a full step leaves
  the active set (the samples with ``y m < 1``) unchanged, where the piecewise quadratic's
  optimum is exact. liblinear stops at a relative gradient of 1e-4 instead, so their weights
  differ slightly; accuracies agree unless a test sample lies on the boundary
  (tests/learning/test_wrapper.py).
* **Folds computed once**, with the per-fold min-max scaling of every feature (the scaler is
  fitted on each training fold, as in the pipeline).
* **Warm starts.** Every candidate of a step starts from the fold's optimum on the features
  already selected (the candidate's weight 0): the active set barely moves, so 2-4 Newton steps.
* **Both cores.** The candidates x folds of a step run in one numba ``prange``.

Ties (candidates of equal mean accuracy) go to the lowest feature index, as in scikit-learn
(``max`` over the candidates in index order), and the mean over folds is taken by NumPy exactly
as ``cross_val_score(...).mean()``, so equal selections are expected, not only likely.
"""

from __future__ import annotations

import numbers

import numpy as np
from numba import njit, prange
from sklearn.base import BaseEstimator
from sklearn.feature_selection import SelectorMixin
from sklearn.model_selection import check_cv
from sklearn.utils import ClassifierTags
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

__all__ = ["SequentialForwardSelector", "fit_squared_hinge", "fold_accuracies", "fold_scaling"]

#: Newton iterations at most per fit (2-6 are usual from a warm start; the cap is a safeguard).
MAX_NEWTON = 100


@njit(cache=True)
def _cholesky_solve(H, g, p):
    """p = -H^-1 g for a symmetric positive definite H (its lower triangle is read)."""
    d = g.size
    L = np.empty((d, d))
    for a in range(d):
        for b in range(a + 1):
            s = H[a, b]
            for k in range(b):
                s -= L[a, k] * L[b, k]
            if a == b:
                L[a, a] = np.sqrt(s)
            else:
                L[a, b] = s / L[b, b]
    for a in range(d):
        s = -g[a]
        for k in range(a):
            s -= L[a, k] * p[k]
        p[a] = s / L[a, a]
    for a in range(d - 1, -1, -1):
        s = p[a]
        for k in range(a + 1, d):
            s -= L[k, a] * p[k]
        p[a] = s / L[a, a]


@njit(cache=True, inline="always")
def _backtrack(v, p, m, dm, y, C, f, slope, d, n):
    """Backtracking (Armijo) from the full Newton step ``p`` on the squared-hinge objective
    ``0.5 |v|^2 + C sum max(0, 1 - y m)^2``, margins ``m`` moving by ``dm`` per unit step:
    the step taken and the objective there."""
    step = 1.0
    while True:
        fn = 0.0
        for a in range(d):
            va = v[a] + step * p[a]
            fn += 0.5 * va * va
        for i in range(n):
            r = 1.0 - y[i] * (m[i] + step * dm[i])
            if r > 0.0:
                fn += C * r * r
        if fn <= f + 1e-4 * step * slope or step < 1e-12:
            return step, fn
        step *= 0.5


@njit(cache=True, inline="always")
def _take_step(v, p, m, dm, y, step, active, d, n):
    """Move ``v`` by ``step * p`` and the margins ``m`` by ``step * dm``; whether it was a full
    step that left the active set (samples inside the margin, ``active``) unchanged."""
    same = step == 1.0
    for a in range(d):
        v[a] += step * p[a]
    for i in range(n):
        m[i] += step * dm[i]
        if same and ((1.0 - y[i] * m[i]) > 0.0) != active[i]:
            same = False
    return same


@njit(cache=True)
def _newton(D, y, C, v, max_iter):
    """Minimise 0.5 |v|^2 + C sum max(0, 1 - y (D v))^2 in place from ``v``; iterations used."""
    n, d = D.shape
    m = D @ v
    H = np.empty((d, d))
    g = np.empty(d)
    p = np.empty(d)
    active = np.zeros(n, np.bool_)
    for it in range(max_iter):
        # Gradient, Hessian and objective at v; active: the samples inside the margin.
        f = 0.0
        for a in range(d):
            g[a] = v[a]
            f += 0.5 * v[a] * v[a]
            for b in range(d):
                H[a, b] = 1.0 if a == b else 0.0
        for i in range(n):
            r = 1.0 - y[i] * m[i]
            active[i] = r > 0.0
            if r > 0.0:
                f += C * r * r
                s = -2.0 * C * y[i] * r
                for a in range(d):
                    da = D[i, a]
                    g[a] += s * da
                    t = 2.0 * C * da
                    for b in range(a + 1):
                        H[a, b] += t * D[i, b]
        gnorm = 0.0
        for a in range(d):
            gnorm += g[a] * g[a]
        if gnorm <= 1e-24 * (1.0 + f * f):
            return it
        # H = I + 2C X_A' X_A is symmetric positive definite.
        _cholesky_solve(H, g, p)
        dm = D @ p
        slope = 0.0
        for a in range(d):
            slope += g[a] * p[a]
        # Backtracking (Armijo) from the full Newton step.
        step, fn = _backtrack(v, p, m, dm, y, C, f, slope, d, n)
        # A full step with an unchanged active set solved the quadratic of that set: exact.
        if _take_step(v, p, m, dm, y, step, active, d, n) or fn >= f:
            return it + 1
    return max_iter


@njit(cache=True)
def _newton_candidate(Z, xc, y, C, v, H0, active0, max_iter):
    """:func:`_newton` on the columns ``[xc, Z]`` with Z's Hessian block shared.

    Z (n, e): the columns already selected and the bias, scaled; xc (n,): the candidate; v
    (e + 1,): the candidate's weight first, then Z's, updated in place. H0 (e, e): ``I + 2C
    Z_A' Z_A`` over the samples ``active0``; it is brought up to date by adding or removing
    only the samples whose activity changed, so an iteration costs O(n e), not O(n e^2).
    """
    n, e = Z.shape
    d = e + 1
    H = np.empty((d, d))
    Hs = H0.copy()
    inH = active0.copy()
    g = np.empty(d)
    p = np.empty(d)
    m = np.empty(n)
    dm = np.empty(n)
    for i in range(n):
        t = v[0] * xc[i]
        for a in range(e):
            t += Z[i, a] * v[a + 1]
        m[i] = t
    for it in range(max_iter):
        f = 0.0
        for a in range(d):
            g[a] = v[a]
            f += 0.5 * v[a] * v[a]
        hcc = 1.0
        for a in range(e):
            H[a + 1, 0] = 0.0
        for i in range(n):
            r = 1.0 - y[i] * m[i]
            act = r > 0.0
            if act != inH[i]:
                sign = 2.0 * C if act else -2.0 * C
                for a in range(e):
                    t = sign * Z[i, a]
                    for b in range(a + 1):
                        Hs[a, b] += t * Z[i, b]
                inH[i] = act
            if act:
                f += C * r * r
                s = -2.0 * C * y[i] * r
                xi = xc[i]
                g[0] += s * xi
                t = 2.0 * C * xi
                hcc += t * xi
                for a in range(e):
                    g[a + 1] += s * Z[i, a]
                    H[a + 1, 0] += t * Z[i, a]
        H[0, 0] = hcc
        for a in range(e):
            for b in range(a + 1):
                H[a + 1, b + 1] = Hs[a, b]
        gnorm = 0.0
        for a in range(d):
            gnorm += g[a] * g[a]
        if gnorm <= 1e-24 * (1.0 + f * f):
            return it
        _cholesky_solve(H, g, p)
        slope = 0.0
        for a in range(d):
            slope += g[a] * p[a]
        for i in range(n):
            t = p[0] * xc[i]
            for a in range(e):
                t += Z[i, a] * p[a + 1]
            dm[i] = t
        step, fn = _backtrack(v, p, m, dm, y, C, f, slope, d, n)
        if _take_step(v, p, m, dm, y, step, inH, d, n) or fn >= f:
            return it + 1
    return max_iter


@njit(parallel=True, cache=True)
def _step_kernel(XT, y, candidates, train, n_train, test, n_test, lo, sc, C, Z, warm, H0, A0, out):
    """Correct test predictions ``out[c, k]`` of candidate ``c`` added in fold k.

    XT (F, N) raw features, one feature a row (a candidate's column is read contiguously);
    ``lo``, ``sc`` (K, F): fold k's min-max scaling ``(x - lo) * sc``;
    Z (K, N, e): the selected features scaled for fold k, then a column of ones; ``warm``
    (K, e): fold k's optimum on them; H0 (K, e, e) and A0 (K, n_train): its Hessian block and
    active training samples.
    """
    n_cand = candidates.size
    n_folds = lo.shape[0]
    e = Z.shape[2]
    for task in prange(n_cand * n_folds):
        c = task // n_folds
        k = task % n_folds
        j = candidates[c]
        nt = n_train[k]
        Zt = np.empty((nt, e))
        xc = np.empty(nt)
        yt = np.empty(nt)
        for r in range(nt):
            i = train[k, r]
            for a in range(e):
                Zt[r, a] = Z[k, i, a]
            xc[r] = (XT[j, i] - lo[k, j]) * sc[k, j]
            yt[r] = y[i]
        v = np.zeros(e + 1)
        for a in range(e):
            v[a + 1] = warm[k, a]
        _newton_candidate(Zt, xc, yt, C, v, H0[k], A0[k, :nt], MAX_NEWTON)
        correct = 0
        for r in range(n_test[k]):
            i = test[k, r]
            m = v[0] * (XT[j, i] - lo[k, j]) * sc[k, j]
            for a in range(e):
                m += v[a + 1] * Z[k, i, a]
            if (m > 0.0) == (y[i] > 0.0):
                correct += 1
        out[c, k] = correct


def fold_scaling(X: np.ndarray, splits: list) -> tuple[np.ndarray, np.ndarray]:
    """Each training fold's min-max scaling of every feature, as ``MinMaxScaler`` fits it.

    Returns
    -------
    lo, sc : (K, F) float64
        Scaled feature: ``(x - lo) * sc``; a constant feature has ``sc = 1``.
    """
    lo = np.stack([X[train].min(axis=0) for train, _ in splits]).astype(np.float64)
    hi = np.stack([X[train].max(axis=0) for train, _ in splits]).astype(np.float64)
    span = hi - lo
    sc = np.where(span > 0.0, 1.0 / np.where(span > 0.0, span, 1.0), 1.0)
    return lo, sc


def _padded(indices: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    counts = np.array([ix.size for ix in indices], np.int64)
    table = np.zeros((len(indices), max(int(counts.max()), 1)), np.int64)
    for k, ix in enumerate(indices):
        table[k, : ix.size] = ix
    return table, counts


class _Folds:
    """The folds of one problem, computed once: indices and scalings as the kernels take them."""

    def __init__(self, X: np.ndarray, y: np.ndarray, splits: list, C: float) -> None:
        self.X = np.asarray(X, dtype=np.float64)
        # Feature-major: the kernel reads each candidate's values over all samples.
        self.XT = np.ascontiguousarray(self.X.T)
        self.y = np.where(y > 0, 1.0, -1.0)
        self.train, self.n_train = _padded([np.asarray(tr, np.int64) for tr, _ in splits])
        self.test, self.n_test = _padded([np.asarray(te, np.int64) for _, te in splits])
        self.lo, self.sc = fold_scaling(self.X, splits)
        self.C = float(C)

    def correct(self, selected: np.ndarray, candidates: np.ndarray) -> np.ndarray:
        """(c, K) int64 correct test predictions with ``selected`` plus each candidate."""
        K, N = self.lo.shape[0], self.X.shape[0]
        e = selected.size + 1
        # The selected columns, scaled per fold, and the bias: shared by every candidate.
        Z = np.ones((K, N, e))
        Z[:, :, :-1] = (self.X[:, selected][None] - self.lo[:, None, selected]) * self.sc[
            :, None, selected
        ]
        warm = np.zeros((K, e))
        H0 = np.zeros((K, e, e))
        A0 = np.zeros(self.train.shape, np.bool_)
        for k in range(K):
            rows = self.train[k, : self.n_train[k]]
            D, yk = Z[k, rows], self.y[rows]
            _newton(D, yk, self.C, warm[k], MAX_NEWTON)
            active = 1.0 - yk * (D @ warm[k]) > 0.0
            A0[k, : rows.size] = active
            H0[k] = np.eye(e) + 2.0 * self.C * (D[active].T @ D[active])
        out = np.zeros((candidates.size, K), np.int64)
        _step_kernel(
            self.XT, self.y, candidates, self.train, self.n_train, self.test, self.n_test,
            self.lo, self.sc, self.C, Z, warm, H0, A0, out,
        )  # fmt: skip
        return out


def fit_squared_hinge(X: np.ndarray, y: np.ndarray, C: float) -> tuple[np.ndarray, float]:
    """The exact optimum of ``LinearSVC(C=C, dual=False)`` on ``X`` as given (no scaling).

    Parameters
    ----------
    X : (n, d) float
    y : (n,) labels; positive: > 0
    C : float

    Returns
    -------
    coef : (d,) float64
    intercept : float
    """
    D = np.ones((X.shape[0], X.shape[1] + 1))
    D[:, :-1] = X
    v = np.zeros(X.shape[1] + 1)
    _newton(D, np.where(np.asarray(y) > 0, 1.0, -1.0), float(C), v, MAX_NEWTON)
    return v[:-1].copy(), float(v[-1])


def fold_accuracies(
    X: np.ndarray,
    y: np.ndarray,
    selected: np.ndarray,
    candidates: np.ndarray,
    splits: list,
    C: float,
) -> np.ndarray:
    """Per-fold test accuracy of the linear SVM on ``selected`` plus each candidate.

    Parameters
    ----------
    X : (N, F) float
    y : (N,) 0/1 or -1/+1 (positive: > 0)
    selected : (s,) int
        Features already in the model (any order).
    candidates : (c,) int
    splits : list of (train, test) index arrays, K of them
    C : float
        SVM cost.

    Returns
    -------
    (c, K) float64
        What ``cross_val_score(make_pipeline(MinMaxScaler(), LinearSVC(C=C, dual=False)),
        X[:, selected + [candidate]], y, cv=splits)`` returns for each candidate.
    """
    folds = _Folds(X, np.asarray(y), splits, C)
    selected = np.asarray(selected, np.int64)
    correct = folds.correct(selected, np.asarray(candidates, np.int64))
    return correct / folds.n_test


class SequentialForwardSelector(SelectorMixin, BaseEstimator):
    """Sequential forward selection by cross-validated linear-SVM accuracy (fast, numba).

    Parameters
    ----------
    n_features : int, default 20
        Steps (features selected); at most the number of features (fewer are then selected).
    cv : int or cross-validation splitter, default 10
        As in scikit-learn (an int: ``StratifiedKFold(cv)``, no shuffling), except that an int
        larger than the rarer outcome's count becomes that count (at least 2), as in
        :func:`afford.learning.search.stratified_folds`; the folds are computed once.
    C : float, default 250
        SVM cost (``LearningConfig.C``).

    Attributes
    ----------
    selected_ : (n_features,) int64
        The features in the order they were added (rank 1 first).
    scores_ : (n_features,) float64
        Mean cross-validated accuracy after each step.
    fold_scores_ : (n_features, K) float64
        The per-fold accuracies after each step.
    support_ : (F,) bool
        Mask of the selected features (``get_support``).
    classes_ : (2,) array
        The two labels (``classes_[1]`` is the positive one).
    n_features_in_ : int

    Notes
    -----
    Binary targets only (the paper's behaviours); more classes raise ``ValueError``. See the
    module docstring for the solver and the tie rule.
    """

    def __init__(self, n_features: int = 20, cv=10, C: float = 250.0) -> None:
        self.n_features = n_features
        self.cv = cv
        self.C = C

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        # Binary targets only: scikit-learn's checks then give it two classes.
        tags.classifier_tags = ClassifierTags(multi_class=False)
        return tags

    def fit(self, X: np.ndarray, y: np.ndarray) -> SequentialForwardSelector:
        """Select on features ``X`` (N, F) and binary outcomes ``y`` (N,)."""
        X, y = validate_data(self, X, y, dtype=[np.float64, np.float32], ensure_min_samples=2)
        check_classification_targets(y)
        if not isinstance(self.n_features, numbers.Integral) or self.n_features < 1:
            raise ValueError(f"n_features must be a positive integer, got {self.n_features!r}")
        if not isinstance(self.C, numbers.Real) or not self.C > 0:
            raise ValueError(f"C must be a positive number, got {self.C!r}")
        self.classes_ = np.unique(y)
        if self.classes_.size != 2:
            raise ValueError(f"binary targets only, got {self.classes_.size} classes")
        codes = (y == self.classes_[1]).astype(np.int64)
        cv = self.cv
        if isinstance(cv, numbers.Integral):
            # As afford.learning.search.stratified_folds: fewer folds when the rarer outcome
            # has fewer samples than ``cv`` (StratifiedKFold would refuse them).
            cv = max(2, min(int(cv), int(np.bincount(codes, minlength=2).min())))
        splits = list(check_cv(cv, codes, classifier=True).split(X, codes))
        folds = _Folds(X, codes, splits, self.C)
        n_steps = min(int(self.n_features), X.shape[1])
        selected = np.zeros(0, np.int64)
        remaining = np.ones(X.shape[1], bool)
        scores, fold_scores = [], []
        for _ in range(n_steps):
            candidates = np.flatnonzero(remaining).astype(np.int64)
            acc = folds.correct(selected, candidates) / folds.n_test
            # cross_val_score(...).mean() per candidate, the first best in index order wins.
            means = [row.mean() for row in acc]
            best = max(range(candidates.size), key=lambda c: means[c])
            selected = np.append(selected, candidates[best])
            remaining[candidates[best]] = False
            scores.append(means[best])
            fold_scores.append(acc[best])
        self.selected_ = selected
        self.scores_ = np.asarray(scores, np.float64)
        self.fold_scores_ = np.asarray(fold_scores, np.float64)
        self.support_ = ~remaining
        return self

    def _get_support_mask(self) -> np.ndarray:
        check_is_fitted(self, "support_")
        return self.support_
