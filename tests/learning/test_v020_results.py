"""Results equal afford 0.2.0's: same data, seed and settings give the same predictions, margins,
selected features, cross-validated accuracies and search choices (the SVM's weights and margins
to the last bits, which differ between CPU families).

``fixtures/v020_learning.json`` holds 0.2.0's outputs (its ``AffordanceModel``,
``cross_validate`` and ``search_behaviour``, run at commit 79b3cb9) on ``planted_problem``
data; the checksums of that data are in the file too, so a change of the generator shows up as
such and not as a change of results.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from _synthetic import planted_problem

from afford.learning import (
    AffordanceModel,
    LearningConfig,
    SearchConfig,
    cross_validate,
    search_behaviour,
)

EXPECTED = json.loads((Path(__file__).parent / "fixtures" / "v020_learning.json").read_text())


@pytest.fixture(scope="module")
def data():
    spec = EXPECTED["data"]
    X, Y, _ = planted_problem(**spec["planted_problem"])
    assert hashlib.sha256(X.tobytes()).hexdigest() == spec["sha256_X"]
    assert hashlib.sha256(Y.tobytes()).hexdigest() == spec["sha256_Y"]
    return X, Y


def config_of(params: dict) -> LearningConfig:
    """0.2.0's keyword arguments as a LearningConfig (``n_features`` is now ``n_relevant``)."""
    params = dict(params)
    if "n_features" in params:
        params["n_relevant"] = params.pop("n_features")
    return LearningConfig(**params)


@pytest.mark.parametrize("name", sorted(EXPECTED["models"]))
def test_models_equal_020(data, name):
    X, Y = data
    expected = EXPECTED["models"][name]
    Y = Y.copy()
    if name == "constant_5_6":
        Y[:, 6] = 1
        Y[:, 5] = 0
    start, stop = expected["train"]
    model = AffordanceModel(config_of(expected["params"])).fit(X[start:stop], Y[start:stop])
    held_out = X[180:]
    # The SVM's weights to the last bits only: the SVM solvers' floating-point sums differ in
    # them between CPU families (the fixtures are from an Intel Xeon; on an AMD EPYC the
    # weights and margins differ by up to 1.5e-10, every prediction and selection the same).
    np.testing.assert_allclose(
        model.decision_function(held_out), expected["decision"], rtol=1e-8, atol=1e-9
    )
    np.testing.assert_array_equal(model.predict(held_out), expected["predict"])
    for b, behaviour in enumerate(model.behaviours_):
        np.testing.assert_array_equal(behaviour.selected, expected["selected"][b])
        np.testing.assert_allclose(behaviour.coef, expected["coef"][b], rtol=1e-8, atol=1e-9)
        assert behaviour.intercept == pytest.approx(expected["intercept"][b], rel=1e-8, abs=1e-9)
        np.testing.assert_array_equal(behaviour.relevance, expected["relevance"][b])
    np.testing.assert_array_equal(model.scaler_min_, expected["scaler_min"])
    np.testing.assert_array_equal(model.scaler_scale_, expected["scaler_scale"])


def test_cross_validation_equals_020(data):
    X, Y = data
    expected = EXPECTED["cross_validate"]
    params = dict(expected["params"])
    cv = params.pop("cv")
    result = cross_validate(X, Y, config=config_of(params), cv=cv)
    assert result == expected["result"]


def test_cross_validation_with_a_constant_behaviour_equals_020(data):
    X, Y = data
    expected = EXPECTED["cross_validate_constant"]
    params = dict(expected["params"])
    rows, constant, cv = params.pop("rows"), params.pop("constant_behaviour"), params.pop("cv")
    Y = Y.copy()
    Y[:, constant] = 0
    result = cross_validate(X[:rows], Y[:rows], config=config_of(params), cv=cv)
    assert result == expected["result"]


@pytest.mark.parametrize("case", EXPECTED["search"], ids=lambda c: f"behaviour{c['behaviour']}")
def test_search_equals_020(data, case):
    X, Y = data
    params = case["params"]
    found = search_behaviour(
        X,
        Y[:, case["behaviour"]],
        config=LearningConfig(n_iterations=params["n_iterations"]),
        search=SearchConfig(n_grid=params["n_grid"], C_grid=params["C_grid"], cv=params["cv"]),
    )
    expected = dict(case["result"])
    expected["n_relevant"] = expected.pop("n_features")
    assert found == expected
