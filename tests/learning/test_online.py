"""Learning while driving: passive-aggressive updates of a linear model, one example at a time."""

from __future__ import annotations

import numpy as np
import pytest
from _synthetic import planted_problem

from afford.errors import InputError
from afford.learning import AffordanceModel, LearningConfig
from afford.learning.online import OnlineLearner

SMALL = LearningConfig(n_relevant=6, C=10.0, n_iterations=100)


@pytest.fixture(scope="module")
def fitted():
    X, Y, _ = planted_problem(n_samples=200, n_features=30, seed=3)
    return AffordanceModel(SMALL).fit(X, Y[:, :3]), X, Y[:, :3]


def test_a_wrong_example_moves_the_margin_towards_its_label_and_the_original_stays(fitted):
    model, X, Y = fitted
    before = model.decision_function(X).copy()
    learner = OnlineLearner(model, aggressiveness=10.0)
    # The example the model gets most wrong for behaviour 0.
    wrong = np.flatnonzero((before[:, 0] > 0) != (Y[:, 0] == 1))
    k = int(wrong[0]) if wrong.size else int(np.argmin(np.abs(before[:, 0])))
    label = bool(Y[k, 0] == 1)
    assert learner.learn(X[k], 0, label)
    after = learner.model.decision_function(X[k : k + 1])[0]
    sign = 1.0 if label else -1.0
    # PA-I with a large cap: the example now lies on its side at margin 1.
    assert sign * after[0] == pytest.approx(1.0)
    # The other behaviours and the original model are untouched.
    np.testing.assert_allclose(after[1:], before[k, 1:], rtol=1e-12)
    np.testing.assert_array_equal(model.decision_function(X), before)
    assert (learner.examples, learner.updates) == (1, 1)


def test_an_example_already_right_by_a_margin_changes_nothing(fitted):
    model, X, Y = fitted
    margins = model.decision_function(X)[:, 1]
    sure = np.flatnonzero(np.abs(margins) > 1.5)
    k = int(sure[0])
    learner = OnlineLearner(model)
    assert not learner.learn(X[k], 1, bool(margins[k] > 0))
    np.testing.assert_array_equal(learner.model.decision_function(X), model.decision_function(X))
    assert (learner.examples, learner.updates) == (1, 0)


def test_the_cap_limits_one_step(fitted):
    model, X, Y = fitted
    margins = model.decision_function(X)[:, 2]
    k = int(np.argmax(margins))
    small = OnlineLearner(model, aggressiveness=1e-4)
    small.learn(X[k], 2, False)  # surely afforded, labelled a failure
    moved = margins[k] - small.model.decision_function(X[k : k + 1])[0, 2]
    assert 0 < moved < margins[k] + 1


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), True, "0.1"])
def test_a_bad_aggressiveness_is_refused(fitted, bad):
    with pytest.raises(InputError, match="aggressiveness"):
        OnlineLearner(fitted[0], aggressiveness=bad)


def test_only_linear_models_learn_online():
    class Trees:
        behaviours_ = [object()]

    with pytest.raises(InputError, match="--learn-online.*svm"):
        OnlineLearner(Trees())


def test_features_of_the_wrong_length_are_refused(fitted):
    with pytest.raises(InputError, match="features"):
        OnlineLearner(fitted[0]).learn(np.zeros(5), 0, True)
