"""The ``hgb`` model kind: boosted trees as arrays, predicting as scikit-learn does to the bit,
through the model file, the workflow and ``afford learn --learner hgb``."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from _synthetic import planted_problem
from test_workflow import datasets, range_image  # noqa: F401 (a fixture, shared)
from threadpoolctl import threadpool_limits

from afford import perception
from afford.cli import main
from afford.commands.learning import evaluate_command, learn_command
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.io.models import read_model, save_model
from afford.learning import BoostedAffordanceModel, BoostingConfig, learn
from afford.learning.boosting import BoostedBehaviourClassifier, can_stop_early, make_hgb
from afford.validation import to_dict

FEW = BoostingConfig(max_iter=15)


@pytest.fixture(scope="module")
def problem():
    X, Y, _ = planted_problem(n_samples=240, n_features=30, seed=7)
    return X, Y


@pytest.fixture(scope="module")
def boosted(problem):
    X, Y = problem
    return BoostedAffordanceModel(FEW, n_threads=1).fit(X, Y)


def test_the_numpy_trees_equal_sklearns_decision_function_to_the_bit(problem, boosted):
    X, Y = problem
    rng = np.random.default_rng(3)
    unseen = rng.random((50, X.shape[1])).astype(np.float32)
    for b, behaviour in enumerate(boosted.behaviours_):
        with threadpool_limits(limits=1, user_api="openmp"):
            reference = make_hgb(boosted.behaviour_configs_[b]).fit(X, Y[:, b])
        for rows in (X, unseen, unseen.astype(np.float64)):
            assert np.array_equal(behaviour.margins(rows), reference.decision_function(rows))
        assert behaviour.n_trees == reference.n_iter_
    assert np.array_equal(boosted.predict(X), (boosted.decision_function(X) > 0).astype(int))
    assert boosted.score(X, Y) > 0.8


def test_selected_features_are_those_the_trees_split_on(boosted):
    for behaviour in boosted.behaviours_:
        splits = behaviour.feature[~behaviour.leaf]
        assert np.array_equal(behaviour.selected, np.unique(splits))
    assert np.array_equal(
        boosted.union_features_, np.unique(np.concatenate(boosted.selected_features_))
    )


def test_on_the_relevant_features_the_trees_read_them_in_the_full_vector(problem):
    """With ``n_relevant`` each behaviour's trees are fitted on the paper's ReliefF selection
    (``relevant_columns``) and read the full feature vector: their margins are those of the
    same trees fitted on the selected columns, to the bit, and they split on nothing else."""
    from afford.learning import LearningConfig
    from afford.learning.pipeline import relevant_columns

    X, Y = problem
    config = BoostingConfig(max_iter=15, n_relevant=6)
    model = BoostedAffordanceModel(config, n_threads=1).fit(X, Y)
    unseen = np.random.default_rng(5).random((40, X.shape[1])).astype(np.float32)
    for b, behaviour in enumerate(model.behaviours_):
        columns = relevant_columns(X, Y[:, b], LearningConfig(), [6])[6]
        assert set(behaviour.selected) <= set(columns)
        with threadpool_limits(limits=1, user_api="openmp"):
            reference = make_hgb(config).fit(X[:, columns], Y[:, b])
        for rows in (X, unseen):
            assert np.array_equal(
                behaviour.margins(rows), reference.decision_function(rows[:, columns])
            )
    # More than the data has: every feature, as without a selection.
    every = BoostedAffordanceModel(max_iter=15, n_relevant=10**6, n_threads=1).fit(X, Y)
    plain = BoostedAffordanceModel(max_iter=15, n_threads=1).fit(X, Y)
    assert np.array_equal(every.decision_function(X), plain.decision_function(X))
    assert every.config_.n_relevant == 10**6 and plain.config_.n_relevant is None


def test_averaged_models_are_the_mean_of_models_stopped_on_their_own_splits(problem, tmp_path):
    """With ``n_models`` each behaviour's margins are the mean of that many models, each the
    single model of seed ``random_state + i`` (its own early-stopping split), stored as one set
    of trees that the model file keeps as it is."""
    X, Y = problem
    config = BoostingConfig(max_iter=30, n_iter_no_change=3, random_state=4, n_models=3)
    model = BoostedAffordanceModel(config, n_threads=1).fit(X, Y)
    unseen = np.random.default_rng(8).random((40, X.shape[1])).astype(np.float32)
    stopped = set()
    for b, behaviour in enumerate(model.behaviours_):
        singles = [
            BoostedBehaviourClassifier(
                BoostingConfig(max_iter=30, n_iter_no_change=3, random_state=s)
            )
            .fit(X, Y[:, b])
            .model_
            for s in (4, 5, 6)
        ]
        stopped.add(tuple(m.n_trees for m in singles))
        assert behaviour.n_trees == sum(m.n_trees for m in singles)
        for rows in (X, unseen):
            mean = np.mean([m.margins(rows) for m in singles], axis=0)
            np.testing.assert_allclose(behaviour.margins(rows), mean, rtol=0, atol=1e-12)
    # The splits differ, so the models do: averaging them is not one model three times.
    assert any(len(set(n)) > 1 for n in stopped)
    one = BoostedAffordanceModel(dataclasses.replace(config, n_models=1), n_threads=1).fit(X, Y)
    assert not np.array_equal(one.decision_function(X), model.decision_function(X))
    # With a selection the three models share it, and read the full vector.
    picked = BoostedAffordanceModel(dataclasses.replace(config, n_relevant=6), n_threads=1)
    picked.fit(X, Y)
    assert all(b.selected.size <= 6 for b in picked.behaviours_)
    saved = read_model(save_model(model, tmp_path / "avg.npz"))
    assert np.array_equal(saved.model.decision_function(unseen), model.decision_function(unseen))
    assert saved.provenance["learner"]["config"]["n_models"] == 3


def test_averaging_needs_early_stopping_and_is_dropped_where_it_cannot_stop():
    with pytest.raises(InputError, match="n_models"):
        BoostingConfig(n_models=2, early_stopping=False)
    X = np.random.default_rng(0).random((12, 4))
    y = np.array([0] + [1] * 11)
    fitted = BoostedBehaviourClassifier(BoostingConfig(max_iter=15, n_models=4)).fit(X, y)
    assert fitted.config_.early_stopping is False and fitted.config_.n_models == 1
    assert fitted.model_.n_trees == 15


def test_one_outcome_any_labels_and_one_column(problem):
    X, Y = problem
    Y = Y.astype(np.int64)
    Y[:, 2] = 1
    model = BoostedAffordanceModel(FEW, n_threads=1).fit(X, Y[:, :3])
    assert model.behaviours_[2].constant and model.behaviours_[2].n_trees == 0
    assert np.all(model.decision_function(X)[:, 2] == 1.0)
    labels = np.where(Y[:, 0] == 1, "ok", "blocked")
    single = BoostedAffordanceModel(FEW, n_threads=1).fit(X, labels)
    assert single.predict(X).shape == (X.shape[0],) and set(single.predict(X)) <= {"ok", "blocked"}


def test_early_stopping_is_dropped_and_recorded_where_the_data_cannot_be_split():
    assert can_stop_early(np.array([20, 20]), 0.1)
    assert not can_stop_early(np.array([1, 39]), 0.1)
    assert not can_stop_early(np.array([3, 3]), 0.1)  # a held-out part of one sample
    X = np.random.default_rng(0).random((12, 4))
    y = np.array([0] + [1] * 11)
    fitted = BoostedBehaviourClassifier(FEW, n_threads=1).fit(X, y)
    assert fitted.config_.early_stopping is False and fitted.model_.n_trees == 15


def test_a_saved_model_predicts_exactly_what_the_fitted_one_did(problem, boosted, tmp_path):
    X, _ = problem
    path = save_model(boosted, tmp_path / "hgb.npz")
    saved = read_model(path)
    assert isinstance(saved.model, BoostedAffordanceModel)
    assert saved.metadata["kind"] == "hgb" and saved.metadata["schema_version"] == 3
    assert saved.provenance["learner"] == {"kind": "hgb", "config": to_dict(FEW)}
    assert saved.model.behaviour_configs_ == boosted.behaviour_configs_
    assert np.array_equal(saved.model.decision_function(X), boosted.decision_function(X))
    assert np.array_equal(saved.model.predict(X), boosted.predict(X))
    assert np.array_equal(saved.model.n_trees_, boosted.n_trees_)


def test_predict_image_on_the_real_features_equals_the_full_prediction(tmp_path):
    X, Y, _ = planted_problem(n_samples=150, n_features=3900, seed=5)
    Y = Y[:, :2]  # two behaviours: scikit-learn bins the 3900 features in ~1 s per behaviour
    model = BoostedAffordanceModel(
        BoostingConfig(max_iter=5),
        feature_config=to_dict(perception.FeatureConfig()),
        scanner=to_dict(ScannerSpec()),
        n_threads=1,
    ).fit(X, Y)
    loaded = read_model(save_model(model, tmp_path / "image.npz")).model
    image = range_image(1)
    full = perception.extract_features(image)[None, :]
    afforded, margins = model.predict_image(image, return_margins=True)
    assert afforded.shape == margins.shape == (2,) and afforded.dtype == bool
    assert np.array_equal(margins, model.decision_function(full)[0])
    assert np.array_equal(afforded, margins > 0)
    assert np.array_equal(loaded.predict_image(image, return_margins=True)[1], margins)
    assert model.union_features_.size < 3900  # only the features some split reads


def test_learn_records_the_kind_and_cross_validates_on_the_svm_kinds_folds(problem):
    X, Y = problem
    result = learn(X, Y[:, :2], config=FEW, cv=3, names=["a", "b"], n_threads=1)
    assert isinstance(result.model, BoostedAffordanceModel)
    assert result.provenance["learner"] == {"kind": "hgb", "config": to_dict(FEW)}
    for b, row in enumerate(result.behaviours):
        assert row["C"] is None and row["n_trees"] == result.model.behaviours_[b].n_trees
        assert row["accuracy"] > row["baseline"]
        assert result.provenance["cv"][b]["n_splits"] == 3
    with pytest.raises(InputError, match="--search"):
        learn(X, Y, config=FEW, search=True)


def test_cli_learn_hgb_then_evaluate(datasets, tmp_path, capsys):  # noqa: F811
    train, test = datasets
    out = tmp_path / "hgb.npz"
    argv = ["learn", str(train), "--out", str(out), "--learner", "hgb", "--cv", "2"]
    with threadpool_limits(limits=1, user_api="openmp"):  # a shared machine's cores
        assert main([*argv, "--seed", "4", "--json"]) == 0
    learned = json.loads(capsys.readouterr().out)
    assert learned["learner"] == {"kind": "hgb", "config": to_dict(BoostingConfig(random_state=4))}
    saved = read_model(out)
    assert saved.provenance["learner"] == learned["learner"]
    assert saved.model.behaviour_configs_[0].random_state == 4
    assert main(["evaluate", str(out), str(test), "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)
    assert evaluated["behaviours"] == evaluate_command(out, test)["behaviours"]
    assert all(row["accuracy"] > row["baseline"] for row in evaluated["behaviours"])
    with threadpool_limits(limits=1, user_api="openmp"):
        assert main([*argv[:2], "--learner", "hgb", "--cv", "0", "--out", str(tmp_path / "t")]) == 0
    assert "trees" in capsys.readouterr().out
    # --tree-features: the trees on ReliefF's n most relevant features, recorded in the file.
    selected = tmp_path / "selected.npz"
    with threadpool_limits(limits=1, user_api="openmp"):
        assert (
            main(
                [
                    *argv[:2],
                    "--out",
                    str(selected),
                    "--learner",
                    "hgb",
                    "--cv",
                    "0",
                    "--tree-features",
                    "20",
                    "--tree-models",
                    "2",
                ]
            )
            == 0
        )
    assert "the mean of 2 models" in capsys.readouterr().out
    saved = read_model(selected)
    assert saved.provenance["learner"]["config"]["n_relevant"] == 20
    assert saved.provenance["learner"]["config"]["n_models"] == 2
    assert all(c.n_relevant == 20 for c in saved.model.behaviour_configs_)
    assert max(b.selected.size for b in saved.model.behaviours_) <= 20
    with pytest.raises(InputError, match="--search"):
        learn_command(train, tmp_path / "s.npz", config=FEW, search=True)


def test_the_svm_kind_records_its_kind_too(problem, tmp_path):
    X, Y = problem
    from afford.learning import AffordanceModel, LearningConfig

    config = LearningConfig(n_relevant=5, C=1.0, n_iterations=50)
    result = learn(X, Y[:, :2], config=config, cv=0)
    assert result.provenance["learner"] == {"kind": "svm", "config": to_dict(config)}
    assert isinstance(result.model, AffordanceModel) and "n_trees" not in result.behaviours[0]
    saved = read_model(save_model(result.model, tmp_path / "svm.npz"))
    assert saved.metadata["kind"] == "svm" and saved.metadata["schema_version"] == 2
    assert saved.provenance["learner"]["kind"] == "svm"


# -- on several processes -----------------------------------------------------------------------

#: Averaged members on a selection: every stage of a fit that may run on another process.
SPREAD = BoostingConfig(max_iter=15, n_models=3, n_relevant=12)


def _same_trees(a: BoostedAffordanceModel, b: BoostedAffordanceModel) -> bool:
    fields = [f.name for f in dataclasses.fields(a.behaviours_[0])]
    return all(
        np.array_equal(getattr(x, name), getattr(y, name))
        for x, y in zip(a.behaviours_, b.behaviours_, strict=True)
        for name in fields
    )


def test_two_processes_fit_the_same_trees_and_cross_validate_the_same_folds(problem):
    X, Y = problem
    here = BoostedAffordanceModel(SPREAD, n_threads=1).fit(X, Y)
    spread = BoostedAffordanceModel(SPREAD, n_threads=1, n_jobs=2).fit(X, Y)
    assert _same_trees(here, spread) and spread.behaviour_configs_ == here.behaviour_configs_
    assert np.array_equal(spread.class_counts_, here.class_counts_)
    assert np.array_equal(spread.decision_function(X), here.decision_function(X))
    # Each behaviour is the one its classifier fits alone, members and selection included.
    alone = BoostedBehaviourClassifier(SPREAD, n_threads=1).fit(X, Y[:, 2])
    assert np.array_equal(alone.model_.value, spread.behaviours_[2].value)
    one = learn(X, Y[:, :3], config=SPREAD, cv=3, n_threads=1)
    two = learn(X, Y[:, :3], config=SPREAD, cv=3, n_threads=1, n_jobs=2)
    assert two.behaviours == one.behaviours and two.provenance == one.provenance
    assert [row["n_trees"] for row in two.provenance["cv"]] == [
        row["n_trees"] for row in one.provenance["cv"]
    ]


def test_a_behaviour_of_one_outcome_beside_others_on_two_processes(problem):
    X, Y = problem
    Y = Y[:, :3].copy()
    Y[:, 1] = 1  # no trees to fit: the other behaviours' members keep their places
    here = BoostedAffordanceModel(SPREAD, n_threads=1).fit(X, Y)
    spread = BoostedAffordanceModel(SPREAD, n_threads=1, n_jobs=2).fit(X, Y)
    assert spread.behaviours_[1].n_trees == 0 and _same_trees(here, spread)


@pytest.mark.parametrize("n_jobs", [0, -2, 1.5, True, "2"])
def test_a_bad_n_jobs_is_refused_naming_it(problem, n_jobs):
    X, Y = problem
    with pytest.raises(InputError, match="n_jobs"):
        BoostedAffordanceModel(FEW, n_threads=1, n_jobs=n_jobs).fit(X, Y)


def test_cli_workers_applies_to_the_trees_only(datasets, tmp_path, capsys):  # noqa: F811
    train, _ = datasets
    out = tmp_path / "m.npz"
    for extra, why in (
        (["--learner", "hgb", "--workers", "0"], "--workers: must be a positive integer"),
        (["--workers", "2"], "applies to --learner hgb only"),
    ):
        assert main(["learn", str(train), "--out", str(out), *extra]) == 2
        err = capsys.readouterr().err
        assert why in err and len(err.strip().splitlines()) == 1
        assert not out.exists()
    argv = ["learn", str(train), "--out", str(out), "--learner", "hgb", "--cv", "2"]
    assert main([*argv, "--workers", "2", "--json"]) == 0
    two = json.loads(capsys.readouterr().out)
    assert main([*argv, "--workers", "1", "--json", "--out", str(tmp_path / "one.npz")]) == 0
    one = json.loads(capsys.readouterr().out)
    assert two["behaviours"] == one["behaviours"]
    assert np.array_equal(
        read_model(out).model.n_trees_, read_model(tmp_path / "one.npz").model.n_trees_
    )
