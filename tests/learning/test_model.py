"""Per-behaviour pipelines, the seven-behaviour model, the search and the evaluation helpers."""

from __future__ import annotations

import numpy as np
import pytest
from _synthetic import planted_problem

from afford.errors import InputError
from afford.learning import (
    AffordanceModel,
    behaviour_pipeline,
    behaviour_scores,
    cross_validate,
    evaluate_model,
    evaluate_predictions,
    search_behaviour,
)


@pytest.fixture(scope="module")
def problem():
    return planted_problem(n_samples=700, n_features=80, noise=0.3, seed=11)


@pytest.fixture(scope="module")
def fitted(problem):
    X, Y, _ = problem
    return AffordanceModel(n_features=10, C=10.0, n_iterations=300).fit(X[:500], Y[:500])


def test_predicts_held_out_data_above_the_majority_baseline(problem, fitted):
    X, Y, _ = problem
    result = evaluate_model(fitted, X[500:], Y[500:])
    for row in result["behaviours"]:
        assert row["accuracy"] > row["baseline"] + 0.1, row
        assert row["balanced_accuracy"] > 0.7, row
    assert result["mean"]["accuracy"] > 0.8


def test_prediction_shapes_and_selected_features(problem, fitted):
    X, _, informative = problem
    predicted = fitted.predict(X[:9])
    margins = fitted.decision_function(X[:9])
    assert predicted.shape == (9, 7) and predicted.dtype == bool
    assert margins.shape == (9, 7) and margins.dtype == np.float64
    assert np.array_equal(predicted, margins > 0)
    assert len(fitted.selected_features_) == 7
    assert fitted.relevance_.shape == (7, 80)
    for b in range(7):
        assert set(informative[b]) <= set(fitted.selected_features_[b])
    assert np.array_equal(
        fitted.union_features_, np.unique(np.concatenate(fitted.selected_features_))
    )


def test_margins_equal_the_sklearn_pipeline(problem, fitted):
    X, Y, _ = problem
    for b in (0, 4):
        pipe = behaviour_pipeline(n_features=10, C=10.0, n_iterations=300).fit(
            X[:500].astype(np.float64), Y[:500, b]
        )
        np.testing.assert_allclose(
            fitted.decision_function(X[500:])[:, b],
            pipe.decision_function(X[500:].astype(np.float64)),
            rtol=0,
            atol=1e-10,
        )


def test_libsvm_solver_agrees_roughly(problem):
    X, Y, _ = problem
    model = AffordanceModel(n_features=10, C=1.0, solver="libsvm", n_iterations=200)
    model.fit(X[:300], Y[:300])
    lib = AffordanceModel(n_features=10, C=1.0, n_iterations=200).fit(X[:300], Y[:300])
    agree = np.mean(model.predict(X[500:]) == lib.predict(X[500:]))
    assert agree > 0.9


def test_constant_behaviour_predicts_its_only_outcome(problem):
    X, Y, _ = problem
    Y = Y.copy()
    Y[:, 2] = 1
    Y[:, 5] = 0
    model = AffordanceModel(n_features=5, n_iterations=100).fit(X[:200], Y[:200])
    predicted = model.predict(X[200:260])
    assert predicted[:, 2].all() and not predicted[:, 5].any()
    assert model.selected_features_[2].size == 0
    assert model.params_[2]["constant"]


def test_threshold_selection(problem):
    X, Y, _ = problem
    model = AffordanceModel(n_features=None, threshold=0.02, n_iterations=200).fit(X[:300], Y[:300])
    for b, selected in enumerate(model.selected_features_):
        assert np.all(model.relevance_[b, selected] > 0.02)
        assert np.all(np.delete(model.relevance_[b], selected) <= 0.02)


def test_bad_input_is_refused(problem, fitted):
    X, Y, _ = problem
    with pytest.raises(InputError):
        fitted.predict(X[:3, :10])
    with pytest.raises(InputError):
        fitted.predict(X[0])
    bad = X[:3].copy()
    bad[0, 0] = np.inf
    with pytest.raises(InputError):
        fitted.predict(bad)
    with pytest.raises(InputError, match="0 \\(fail\\) or 1"):
        AffordanceModel().fit(X[:20], np.full((20, 7), 2))
    with pytest.raises(InputError):
        AffordanceModel(C=-1).fit(X[:50], Y[:50])
    with pytest.raises(InputError):
        AffordanceModel(solver="sgd").fit(X[:50], Y[:50])
    with pytest.raises(InputError):
        AffordanceModel(n_features=[1, 2]).fit(X[:50], Y[:50])


def test_search_reuses_one_relieff_per_fold_and_reports_its_choice(problem, monkeypatch):
    X, Y, informative = problem
    from afford.learning import model as model_module

    fits = []
    original = model_module.ReliefF.fit

    def counting_fit(self, *args, **kwargs):
        fits.append(1)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(model_module.ReliefF, "fit", counting_fit)
    found = search_behaviour(
        X[:400], Y[:400, 1], n_grid=(2, 5, 40), C_grid=(1.0, 100.0), cv=3, n_iterations=100
    )
    assert len(fits) == 3  # once per fold, not once per grid point
    assert found["n_features"] in (2, 5, 40) and found["C"] in (1.0, 100.0)
    grid = np.array(found["grid"]["mean_accuracy"])
    assert grid.shape == (3, 2)
    assert found["cv"]["accuracy"] == grid.max()
    assert found["cv"]["n_splits"] == 3 and len(found["cv"]["fold_accuracy"]) == 3
    # With 5 planted features, 2 are too few.
    assert grid[0].max() < grid[1].max()


def test_cross_validate_reports_baselines(problem):
    X, Y, _ = problem
    Y = Y.copy()
    Y[:, 6] = 0
    result = cross_validate(X[:300], Y[:300], n_features=10, C=10.0, cv=3, n_iterations=100)
    rows = result["behaviours"]
    assert len(rows) == 7 and rows[6]["constant"] and rows[6]["accuracy"] is None
    for row in rows[:6]:
        assert row["n_splits"] == 3
        assert row["accuracy"] > row["baseline"]
        assert 0.0 <= row["balanced_accuracy"] <= 1.0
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
    both = evaluate_predictions(np.tile(y_true[:, None], 7), np.tile(y_pred[:, None], 7))
    assert both["mean"]["accuracy"] == pytest.approx(4 / 6)
