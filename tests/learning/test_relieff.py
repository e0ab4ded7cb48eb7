"""ReliefF (Algorithm 3): relevance found, edge cases, sklearn conformance, skrebate equality."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from _synthetic import planted_problem
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford.errors import InputError
from afford.learning import ReliefF, relieff_weights


def brute_force_relieff(X: np.ndarray, y: np.ndarray, samples: np.ndarray, k: int) -> np.ndarray:
    """Algorithm 3 written out plainly in NumPy (float64 distances), as an independent oracle."""
    X = np.asarray(X, dtype=np.float64)
    lo, hi = X.min(axis=0), X.max(axis=0)
    span = hi - lo
    Xn = np.where(span > 0, (X - lo) / np.where(span > 0, span, 1), 0.0)
    weights = np.zeros(X.shape[1])
    for i in samples:
        dist = np.abs(Xn - Xn[i]).sum(axis=1)
        others = np.array([j for j in np.argsort(dist, kind="stable") if j != i])
        hits = [j for j in others if y[j] == y[i]][:k]
        misses = [j for j in others if y[j] != y[i]][:k]
        if hits:
            weights -= np.abs(Xn[hits] - Xn[i]).mean(axis=0)
        if misses:
            weights += np.abs(Xn[misses] - Xn[i]).mean(axis=0)
    return weights / len(samples)


def test_finds_planted_features_and_ranks_noise_last():
    X, Y, informative = planted_problem(n_samples=300, n_features=40, noise=0.2, seed=1)
    selector = ReliefF(n_iterations="all", n_features_to_select=5).fit(X, Y[:, 0])
    assert set(selector.ranking_[:5]) == set(informative[0])
    assert set(np.flatnonzero(selector.get_support())) == set(informative[0])
    # Features relevant to none of behaviour 0 sit below every planted one.
    weights = selector.feature_importances_
    noise = np.setdiff1d(np.arange(40), informative[0])
    assert weights[informative[0]].min() > weights[noise].max()
    assert selector.transform(X).shape == (300, 5)


def test_sampled_iterations_also_find_them():
    X, Y, informative = planted_problem(n_samples=400, n_features=40, noise=0.2, seed=2)
    selector = ReliefF(n_iterations=150, n_features_to_select=5, random_state=0).fit(X, Y[:, 3])
    assert set(selector.ranking_[:5]) == set(informative[3])


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_equals_brute_force_with_small_classes_and_multiclass(precision):
    rng = np.random.default_rng(3)
    X = rng.random((40, 9))
    X[:, 4] = 2.5  # constant: weight exactly 0
    y = np.array([0] * 30 + [1] * 4 + [2] * 6)  # class 1 has only 3 other members: fewer than k
    rng.shuffle(y)
    ours = relieff_weights(X, y, n_iterations="all", n_neighbors=10, precision=precision)
    expected = brute_force_relieff(X, y, np.arange(40), 10)
    np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-12)
    assert ours[4] == 0.0


def test_seeded_draw_matches_brute_force_on_the_same_samples():
    X, Y, _ = planted_problem(n_samples=60, n_features=12, seed=4)
    m = 25
    # The documented draw: a permutation from check_random_state(seed), cut to m.
    samples = np.random.RandomState(7).permutation(60)[:m]
    ours = relieff_weights(X, Y[:, 1], n_iterations=m, random_state=7)
    np.testing.assert_allclose(ours, brute_force_relieff(X, Y[:, 1], samples, 10), atol=1e-12)


def test_all_equals_m_equal_n_and_m_above_n_repeats_samples():
    X, Y, _ = planted_problem(n_samples=50, n_features=10, seed=5)
    every = relieff_weights(X, Y[:, 0], n_iterations="all")
    assert np.array_equal(every, relieff_weights(X, Y[:, 0], n_iterations=None))
    np.testing.assert_allclose(
        relieff_weights(X, Y[:, 0], n_iterations=50, random_state=1), every, atol=1e-12
    )
    # m = 2N: two permutations, each sample used twice: the same weights.
    np.testing.assert_allclose(
        relieff_weights(X, Y[:, 0], n_iterations=100, random_state=1), every, atol=1e-12
    )


def test_seeded_and_reproducible():
    X, Y, _ = planted_problem(n_samples=100, n_features=20, seed=6)
    a = ReliefF(n_iterations=30, random_state=3).fit(X, Y[:, 2]).feature_importances_
    b = ReliefF(n_iterations=30, random_state=3).fit(X, Y[:, 2]).feature_importances_
    c = ReliefF(n_iterations=30, random_state=4).fit(X, Y[:, 2]).feature_importances_
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_one_class_warns_and_gives_nonpositive_weights():
    X = np.random.default_rng(0).random((20, 6))
    with pytest.warns(UserWarning, match="one class"):
        selector = ReliefF(n_iterations="all").fit(X, np.ones(20, int))
    assert np.all(np.isfinite(selector.feature_importances_))
    assert np.all(selector.feature_importances_ <= 0)
    assert selector.get_support().sum() == 0  # nothing is relevant under the default threshold


def test_tiny_data_and_constant_features_give_finite_weights():
    X = np.array([[0.0, 1.0, 5.0], [1.0, 1.0, 5.0], [0.5, 1.0, 5.0]])
    selector = ReliefF(n_iterations="all", n_neighbors=10).fit(X, [0, 1, 0])
    w = selector.feature_importances_
    assert np.all(np.isfinite(w)) and w[1] == 0.0 and w[2] == 0.0
    with pytest.raises(ValueError, match="1 sample"):
        ReliefF().fit(X[:1], [0])


def test_selection_rules():
    X, Y, _ = planted_problem(n_samples=200, n_features=30, seed=8)
    base = ReliefF(n_iterations="all").fit(X, Y[:, 0])
    w = base.feature_importances_
    assert np.array_equal(base.get_support(), w > 0)
    above = ReliefF(n_iterations="all", threshold=0.01).fit(X, Y[:, 0])
    assert np.array_equal(above.get_support(), w > 0.01)
    both = ReliefF(n_iterations="all", threshold=0.01, n_features_to_select=2).fit(X, Y[:, 0])
    assert both.get_support().sum() == min(2, (w > 0.01).sum())
    many = ReliefF(n_iterations="all", n_features_to_select=1000).fit(X, Y[:, 0])
    assert many.get_support().all()


@pytest.mark.parametrize(
    "params",
    [
        {"n_iterations": 0},
        {"n_iterations": "some"},
        {"n_neighbors": 0},
        {"precision": "half"},
        {"n_features_to_select": 0},
    ],
)
def test_bad_parameters_raise_input_error(params):
    X, Y, _ = planted_problem(n_samples=20, n_features=5)
    with pytest.raises(InputError):
        ReliefF(**params).fit(X, Y[:, 0])


def test_non_finite_features_refused():
    X, Y, _ = planted_problem(n_samples=20, n_features=5)
    X[3, 2] = np.nan
    with pytest.raises(ValueError):
        ReliefF().fit(X, Y[:, 0])


@parametrize_with_checks(
    [ReliefF(random_state=0), ReliefF(n_iterations="all", n_features_to_select=2)]
)
def test_sklearn_conformance(estimator, check):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        check(estimator)


def test_equals_skrebate_with_every_sample_once():
    skrebate = pytest.importorskip("skrebate")
    rng = np.random.default_rng(2024)
    # Continuous random floats: every feature has N distinct values, so skrebate stays in its
    # 'continuous' mode (with <= 10 distinct values it would call a feature categorical).
    X = rng.random((120, 30))
    y = (X[:, 0] + 0.5 * X[:, 1] - X[:, 2] + 0.4 * rng.standard_normal(120) > 0.3).astype(int)
    reference = skrebate.ReliefF(n_neighbors=10, n_features_to_select=5).fit(X, y)
    assert reference.data_type == "continuous"
    for n_iterations in ("all", 120):
        ours = ReliefF(n_iterations=n_iterations, n_neighbors=10, random_state=0).fit(X, y)
        np.testing.assert_allclose(
            ours.feature_importances_, reference.feature_importances_, rtol=0, atol=1e-9
        )
        assert np.max(np.abs(ours.feature_importances_ - reference.feature_importances_)) <= 1e-9


def test_relevant_columns_are_the_pipelines_selection():
    """``relevant_columns`` gives, for each n, the columns the paper's pipeline keeps at n (the
    trees beside the SVM in ``boundary`` read the same features), and the informative ones
    rank first on a planted problem."""
    from _synthetic import planted_problem

    from afford.learning import LearningConfig
    from afford.learning.pipeline import BehaviourClassifier, relevant_columns

    X, Y, informative = planted_problem(n_samples=300, n_features=40, seed=3)
    y = Y[:, 2].astype(np.int64)
    config = LearningConfig(n_iterations=200, n_neighbors=5)
    columns = relevant_columns(X, y, config, [5, 12])
    for n in (5, 12):
        fitted = BehaviourClassifier(
            LearningConfig(n_iterations=200, n_neighbors=5, n_relevant=n)
        ).fit(X, y)
        np.testing.assert_array_equal(columns[n], fitted.model_.selected)
        assert columns[n].dtype == np.int64 and columns[n].size == n
    assert set(columns[5]) == set(informative[2])
