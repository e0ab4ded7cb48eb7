"""The multi-output model, the per-behaviour pipeline, the search and the evaluation helpers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _synthetic import planted_problem
from sklearn.base import clone, is_classifier

from afford.errors import InputError
from afford.learning import (
    AffordanceModel,
    LearningConfig,
    SearchConfig,
    behaviour_pipeline,
    behaviour_scores,
    cross_validate,
    evaluate_model,
    evaluate_predictions,
    grid_search,
    search_behaviour,
)

SMALL = LearningConfig(n_relevant=10, C=10.0, n_iterations=300)


@pytest.fixture(scope="module")
def problem():
    return planted_problem(n_samples=700, n_features=80, noise=0.3, seed=11)


@pytest.fixture(scope="module")
def fitted(problem):
    X, Y, _ = problem
    return AffordanceModel(SMALL).fit(X[:500], Y[:500])


def test_is_a_classifier_with_classes_and_a_score(problem, fitted):
    X, Y, _ = problem
    assert is_classifier(fitted)
    np.testing.assert_array_equal(fitted.classes_, [0, 1])
    assert fitted.n_features_in_ == 80 and fitted.n_outputs_ == 7
    predicted = fitted.predict(X[500:])
    per_behaviour = (predicted == Y[500:]).mean(axis=0)
    assert fitted.score(X[500:], Y[500:]) == pytest.approx(per_behaviour.mean())
    # A model that learned nothing would not reach this.
    assert fitted.score(X[500:], Y[500:]) > 0.8
    assert clone(fitted).get_params()["config"] == SMALL


def test_predicts_held_out_data_above_the_majority_baseline(problem, fitted):
    X, Y, _ = problem
    result = evaluate_model(fitted, X[500:], Y[500:])
    for row in result["behaviours"]:
        assert row["accuracy"] > row["baseline"] + 0.1, row
        assert row["balanced_accuracy"] > 0.7, row
    assert result["mean"]["accuracy"] > 0.8


def test_selects_the_planted_features(problem, fitted):
    X, _, informative = problem
    predicted = fitted.predict(X[:9])
    margins = fitted.decision_function(X[:9])
    np.testing.assert_array_equal(predicted, (margins > 0).astype(int))
    for b in range(7):
        assert set(informative[b]) <= set(fitted.selected_features_[b])
        noise = np.setdiff1d(np.arange(80), informative[b])
        assert fitted.relevance_[b, informative[b]].mean() > 3 * fitted.relevance_[b, noise].mean()
    np.testing.assert_array_equal(
        fitted.union_features_, np.unique(np.concatenate(fitted.selected_features_))
    )


def test_margins_equal_the_sklearn_pipeline(problem, fitted):
    X, Y, _ = problem
    for b in (0, 4):
        pipe = behaviour_pipeline(SMALL).fit(X[:500].astype(np.float64), Y[:500, b])
        np.testing.assert_array_equal(
            fitted.decision_function(X[500:])[:, b],
            pipe.decision_function(X[500:].astype(np.float64)),
        )


@pytest.mark.parametrize("k", [1, 3])
def test_any_number_of_behaviours(problem, fitted, k):
    X, Y, _ = problem
    model = AffordanceModel(SMALL).fit(X[:500], Y[:500, :k])
    np.testing.assert_array_equal(
        model.decision_function(X[500:]), fitted.decision_function(X[500:])[:, :k]
    )
    assert model.predict(X[500:]).shape == (200, k)
    one = AffordanceModel(SMALL).fit(X[:500], Y[:500, 2])
    assert one.predict(X[500:]).shape == (200,)
    np.testing.assert_array_equal(
        one.decision_function(X[500:]), fitted.decision_function(X[500:])[:, 2]
    )


def test_any_two_labels(problem, fitted):
    X, Y, _ = problem
    names = np.where(Y[:500, 3] == 1, "ok", "blocked")
    model = AffordanceModel(SMALL).fit(X[:500], names)
    np.testing.assert_array_equal(model.classes_, ["blocked", "ok"])
    expected = np.where(fitted.predict(X[500:])[:, 3] == 1, "ok", "blocked")
    np.testing.assert_array_equal(model.predict(X[500:]), expected)


def test_libsvm_solver_agrees_roughly(problem):
    X, Y, _ = problem
    config = LearningConfig(n_relevant=10, C=1.0, n_iterations=200)
    svm = AffordanceModel(dataclasses.replace(config, solver="libsvm")).fit(X[:300], Y[:300])
    lib = AffordanceModel(config).fit(X[:300], Y[:300])
    assert np.mean(svm.predict(X[500:]) == lib.predict(X[500:])) > 0.9


def test_constant_behaviour_predicts_its_only_outcome(problem):
    X, Y, _ = problem
    Y = Y.copy()
    Y[:, 2] = 1
    Y[:, 5] = 0
    model = AffordanceModel(LearningConfig(n_relevant=5, n_iterations=100)).fit(X[:200], Y[:200])
    predicted = model.predict(X[200:260])
    assert (predicted[:, 2] == 1).all() and (predicted[:, 5] == 0).all()
    assert model.behaviours_[2].constant and model.selected_features_[2].size == 0
    np.testing.assert_array_equal(model.classes_, [0, 1])  # "1 = success" even if never seen
    np.testing.assert_array_equal(model.class_counts_[5], [200, 0])


def test_threshold_selection(problem):
    X, Y, _ = problem
    config = LearningConfig(n_relevant=None, threshold=0.02, n_iterations=200)
    model = AffordanceModel(config).fit(X[:300], Y[:300])
    for b, selected in enumerate(model.selected_features_):
        assert selected.size > 0
        assert np.all(model.relevance_[b, selected] > 0.02)
        assert np.all(np.delete(model.relevance_[b], selected) <= 0.02)


def test_bad_input_is_refused(problem, fitted):
    X, Y, _ = problem
    with pytest.raises(InputError, match="80 features"):
        fitted.predict(X[:3, :10])
    with pytest.raises(InputError, match="Reshape"):
        fitted.predict(X[0])
    bad = X[:3].copy()
    bad[0, 0] = np.inf
    with pytest.raises(InputError, match="infinity"):
        fitted.predict(bad)
    with pytest.raises(InputError, match="Only binary"):
        AffordanceModel().fit(X[:20], np.arange(20) % 3)
    with pytest.raises(InputError, match="C: must be > 0"):
        LearningConfig(C=-1)
    with pytest.raises(InputError, match="solver"):
        LearningConfig(solver="sgd")
    with pytest.raises(InputError, match="n_relevant"):
        LearningConfig(n_relevant=0)


def test_search_reuses_one_relieff_per_fold_and_reports_its_choice(problem, monkeypatch):
    X, Y, _ = problem
    from afford.learning import search as search_module

    fits = []
    original = search_module.ReliefF.fit

    def counting_fit(self, *args, **kwargs):
        fits.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(search_module.ReliefF, "fit", counting_fit)
    found = search_behaviour(
        X[:400],
        Y[:400, 1],
        config=LearningConfig(n_iterations=100),
        search=SearchConfig(n_grid=(2, 5, 40), C_grid=(1.0, 100.0), cv=3),
    )
    assert len(fits) == 3  # once per fold, not once per grid point
    grid = np.array(found["grid"]["mean_accuracy"])
    assert grid.shape == (3, 2)
    assert found["cv"]["accuracy"] == grid.max()
    s, c = np.argwhere(grid == grid.max())[0]
    assert (found["n_relevant"], found["C"]) == ((2, 5, 40)[s], (1.0, 100.0)[c])
    assert found["cv"]["n_splits"] == 3 and len(found["cv"]["fold_accuracy"]) == 3
    # With 5 planted features, 2 are too few.
    assert grid[0].max() < grid[1].max()


def test_grid_search_cv_gives_the_same_scores_and_choice(problem, tmp_path):
    X, Y, _ = problem
    config = LearningConfig(n_iterations=100)
    search = SearchConfig(n_grid=(2, 5, 40), C_grid=(1.0, 100.0), cv=3)
    y = Y[:400, 1]
    found = search_behaviour(X[:400], y, config=config, search=search)
    searcher = grid_search(y, config=config, search=search, memory=str(tmp_path))
    searcher.fit(X[:400].astype(np.float64), y)
    mean = searcher.cv_results_["mean_test_accuracy"].reshape(3, 2)
    np.testing.assert_allclose(mean, found["grid"]["mean_accuracy"], rtol=0, atol=1e-12)
    chosen = searcher.best_params_
    assert (chosen["select__n_features_to_select"], chosen["svm__C"]) == (
        found["n_relevant"],
        found["C"],
    )
    balanced = searcher.cv_results_["mean_test_balanced_accuracy"][searcher.best_index_]
    assert balanced == pytest.approx(found["cv"]["balanced_accuracy"], abs=1e-12)


def test_search_inside_the_model_picks_per_behaviour(problem):
    X, Y, _ = problem
    search = SearchConfig(n_grid=(2, 5, 40), C_grid=(1.0, 100.0), cv=3)
    config = LearningConfig(n_iterations=100)
    model = AffordanceModel(config, search=search).fit(X[:400], Y[:400, :2])
    for b in range(2):
        found = search_behaviour(X[:400], Y[:400, b], config=config, search=search)
        assert model.searches_[b] == found
        used = model.behaviour_configs_[b]
        assert (used.n_relevant, used.C) == (found["n_relevant"], found["C"])
        assert model.selected_features_[b].size == found["n_relevant"]


def test_cross_validate_reports_baselines(problem):
    X, Y, _ = problem
    Y = Y.copy()
    Y[:, 6] = 0
    config = LearningConfig(n_relevant=10, C=10.0, n_iterations=100)
    result = cross_validate(X[:300], Y[:300], config=config, cv=3)
    rows = result["behaviours"]
    assert len(rows) == 7 and rows[6]["constant"] and rows[6]["accuracy"] is None
    for row in rows[:6]:
        assert row["n_splits"] == 3
        assert row["accuracy"] > row["baseline"]
        assert row["balanced_accuracy"] == pytest.approx(np.mean(row["fold_balanced_accuracy"]))
        assert row["balanced_accuracy"] > 0.6
    assert result["mean"]["accuracy"] == pytest.approx(np.mean([r["accuracy"] for r in rows[:6]]))


def test_behaviour_scores_by_hand():
    y_true = np.array([1, 1, 1, 0, 0, 1])
    y_pred = np.array([1, 0, 1, 0, 1, 1])
    scores = behaviour_scores(y_true, y_pred, majority=0)
    assert scores["confusion"] == [[1, 1], [1, 3]]
    assert scores["accuracy"] == pytest.approx(4 / 6)
    assert scores["balanced_accuracy"] == pytest.approx((1 / 2 + 3 / 4) / 2)
    assert scores["baseline"] == pytest.approx(2 / 6)
    assert behaviour_scores(y_true, y_pred)["baseline"] == pytest.approx(4 / 6)
    both = evaluate_predictions(np.tile(y_true[:, None], 3), np.tile(y_pred[:, None], 3))
    assert both["mean"]["accuracy"] == pytest.approx(4 / 6)
    assert [r["name"] for r in both["behaviours"]] == ["b0", "b1", "b2"]
