"""The fast sequential forward selection against scikit-learn's own, fit by fit."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.feature_selection import SequentialFeatureSelector
from sklearn.model_selection import StratifiedKFold, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import MinMaxScaler
from sklearn.svm import LinearSVC
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford.learning.wrapper import (
    SequentialForwardSelector,
    fit_squared_hinge,
    fold_accuracies,
    fold_scaling,
)

C = 250.0


def svm() -> object:
    return make_pipeline(MinMaxScaler(), LinearSVC(C=C, dual=False))


@pytest.fixture(scope="module")
def problem() -> tuple[np.ndarray, np.ndarray]:
    """A noisy linear problem: three informative features among 14, of different ranges."""
    rng = np.random.default_rng(3)
    X = rng.normal(size=(160, 14)) * rng.uniform(0.1, 20.0, size=14)
    z = X[:, 2] / X[:, 2].std() - X[:, 9] / X[:, 9].std() + 0.6 * X[:, 5] / X[:, 5].std()
    y = np.where(z + rng.normal(scale=1.0, size=160) > 0, 1, 0)
    return X.astype(np.float32), y


def plain_forward_selection(X, y, n_steps, cv):
    """The greedy loop spelled out: cross_val_score for every candidate at every step."""
    selected: list[int] = []
    for _ in range(n_steps):
        scores = {
            j: cross_val_score(svm(), X[:, sorted([*selected, j])], y, cv=cv).mean()
            for j in range(X.shape[1])
            if j not in selected
        }
        selected.append(max(scores, key=lambda j: scores[j]))
    return selected


def test_the_solver_is_linearsvc_at_its_optimum(problem):
    X, y = problem
    Xs = MinMaxScaler().fit_transform(X)
    coef, intercept = fit_squared_hinge(Xs, y, C)
    ref = LinearSVC(C=C, dual=False, tol=1e-12, max_iter=10_000).fit(Xs, y)
    np.testing.assert_allclose(coef, ref.coef_[0], rtol=1e-5, atol=1e-6)
    assert intercept == pytest.approx(ref.intercept_[0], rel=1e-5, abs=1e-6)


def test_fold_scaling_is_minmaxscaler_of_each_training_fold(problem):
    X, y = problem
    splits = list(StratifiedKFold(4).split(X, y))
    lo, sc = fold_scaling(X, splits)
    for k, (train, test) in enumerate(splits):
        scaler = MinMaxScaler().fit(X[train].astype(np.float64))
        np.testing.assert_allclose(
            (X[test] - lo[k]) * sc[k], scaler.transform(X[test].astype(np.float64)), atol=1e-12
        )


@pytest.mark.parametrize("selected", [[], [2], [9, 2, 11]])
def test_fold_accuracies_equal_cross_val_score_for_every_candidate(problem, selected):
    X, y = problem
    splits = list(StratifiedKFold(10).split(X, y))
    candidates = np.array([j for j in range(X.shape[1]) if j not in selected])
    acc = fold_accuracies(X, y, np.array(selected, np.int64), candidates, splits, C)
    for row, j in zip(acc, candidates, strict=True):
        ref = cross_val_score(svm(), X[:, sorted([*selected, j])], y, cv=splits)
        np.testing.assert_array_equal(row, ref)


def test_selection_equals_the_plain_loop_and_scikit_learns(problem):
    X, y = problem
    fast = SequentialForwardSelector(n_features=3, cv=5, C=C).fit(X, y)
    assert fast.selected_.tolist() == plain_forward_selection(X, y, 3, 5)
    ref = SequentialFeatureSelector(svm(), n_features_to_select=3, direction="forward", cv=5)
    ref.fit(X, y)
    np.testing.assert_array_equal(fast.get_support(), ref.get_support())
    # The mean accuracy of each step is that of the plain loop's model.
    last = cross_val_score(svm(), X[:, sorted(fast.selected_)], y, cv=5).mean()
    assert fast.scores_[-1] == last
    assert fast.fold_scores_.shape == (3, 5)


def test_the_first_feature_is_the_single_best_by_cross_validation(problem):
    X, y = problem
    fast = SequentialForwardSelector(n_features=1).fit(X, y)
    single = [cross_val_score(svm(), X[:, [j]], y, cv=10).mean() for j in range(X.shape[1])]
    assert fast.selected_[0] == int(np.argmax(single))
    assert fast.scores_[0] == max(single)
    # It is an informative one, and the informative three come first.
    top3 = SequentialForwardSelector(n_features=3).fit(X, y).selected_
    assert set(top3.tolist()) == {2, 5, 9}


def test_transform_keeps_the_selected_columns_and_labels_can_be_anything(problem):
    X, y = problem
    labels = np.where(y == 1, "ok", "blocked")
    fast = SequentialForwardSelector(n_features=3).fit(X, labels)
    same = SequentialForwardSelector(n_features=3).fit(X, y)
    # "ok" sorts after "blocked", so it is the positive class like 1.
    assert fast.selected_.tolist() == same.selected_.tolist()
    np.testing.assert_array_equal(fast.transform(X), X[:, np.sort(fast.selected_)])
    assert fast.get_support(indices=True).tolist() == sorted(fast.selected_.tolist())


def test_more_steps_than_features_selects_them_all_and_few_samples_use_fewer_folds():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(12, 3))
    y = np.array([0, 1] * 6)
    fast = SequentialForwardSelector(n_features=20, cv=10).fit(X, y)
    assert sorted(fast.selected_.tolist()) == [0, 1, 2]
    assert fast.fold_scores_.shape == (3, 6)


@pytest.mark.parametrize(
    ("params", "y"),
    [
        ({"n_features": 0}, [0, 1] * 10),
        ({"C": -1.0}, [0, 1] * 10),
        ({}, [0, 1, 2, 3] * 5),
    ],
)
def test_bad_settings_and_more_than_two_classes_raise(params, y):
    X = np.random.default_rng(1).normal(size=(20, 4))
    with pytest.raises(ValueError):
        SequentialForwardSelector(**params).fit(X, np.array(y))


@parametrize_with_checks([SequentialForwardSelector(n_features=2, cv=3)])
def test_sklearn_compatible_selector(estimator, check):
    check(estimator)
