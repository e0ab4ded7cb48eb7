"""``learners`` (beyond the paper) end to end at quick scale, every score recomputed from the
dataset, the folds and the stored out-of-fold predictions; the learners on hand-made arrays."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _report_numbers import missing_numbers
from sklearn.metrics import balanced_accuracy_score
from sklearn.model_selection import cross_val_score

from afford.experiments.learners import (
    LEARNERS,
    SIZES,
    behaviour_splits,
    evaluate_behaviour,
    learner_summary,
    make_learner,
    single_thread,
    verdict,
)
from afford.experiments.registry import EXPERIMENTS
from afford.experiments.runner import run_experiment
from afford.io.datasets import open_dataset
from afford.learning import LearningConfig
from afford.learning.pipeline import behaviour_pipeline
from afford.learning.search import stratified_folds


@pytest.fixture(scope="module")
def run(tmp_path_factory, experiment_cache):
    out = tmp_path_factory.mktemp("learners")
    run_experiment("learners", scale="quick", seed=0, out=out, data_dir=experiment_cache)
    folder = out / "learners"
    results = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    data = open_dataset(experiment_cache / "datasets" / results["dataset"])
    done = data.done
    X = np.asarray(data.features[done], np.float64)
    Y = (np.asarray(data.outcomes[done]) > 0).astype(np.int64)
    return folder, results, X, Y, list(data.attrs["behaviour_names"])


def splits_of(y: np.ndarray, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    return list(stratified_folds(y, 5, seed).split(np.zeros((y.size, 1)), y))


def test_registered_after_selection():
    names = list(EXPERIMENTS)
    assert names.index("learners") > names.index("selection")


def test_report_figures_and_every_number_in_results(run):
    folder, results, X, _, names = run
    report = (folder / "report.md").read_text(encoding="utf-8")
    assert missing_numbers(report, results) == []
    for name in ("learners_accuracy.png", "learners_cost.png"):
        assert (folder / name).stat().st_size > 10_000
    assert results["episodes"] == X.shape[0] == SIZES["quick"].episodes
    assert results["features"] == X.shape[1] == 3900
    assert {(r["learner"], r["behaviour"]) for r in results["rows"]} == {
        (n, b) for n in LEARNERS for b in names
    }
    assert "wins" in report


def test_every_learner_was_scored_on_the_same_stratified_folds(run):
    _, results, _, Y, names = run
    fold_of = {r["behaviour"]: np.array([int(c) for c in r["fold"]]) for r in results["fold_of"]}
    assert sorted(fold_of) == sorted(names)
    for b, name in enumerate(names):
        # The folds are afford.learning's (those of the clutter experiment at seed 0).
        expected = np.zeros(Y.shape[0], np.int64)
        for f, (_, test) in enumerate(splits_of(Y[:, b])):
            expected[test] = f
        np.testing.assert_array_equal(fold_of[name], expected)
    rows = {(r["learner"], r["behaviour"]): r for r in results["rows"]}
    for p in results["predictions"]:
        predicted = np.array([int(c) for c in p["predicted"]])
        y = Y[:, names.index(p["behaviour"])]
        folds = fold_of[p["behaviour"]]
        assert predicted.shape == y.shape and set(np.unique(predicted)) <= {0, 1}
        row = rows[(p["learner"], p["behaviour"])]
        # Each fold's accuracy and balanced accuracy, recomputed on that fold's episodes.
        for f in range(5):
            test = folds == f
            assert row["fold_accuracy"][f] == pytest.approx(np.mean(predicted[test] == y[test]))
            assert row["fold_balanced_accuracy"][f] == pytest.approx(
                balanced_accuracy_score(y[test], predicted[test])
            )
        assert row["accuracy"] == pytest.approx(np.mean(row["fold_accuracy"]))
        assert 0.0 <= row["accuracy"] <= 1.0 and 0.0 <= row["balanced_accuracy"] <= 1.0
        assert row["fit_s"] > 0 and row["predict_ms_per_image"] > 0
        assert len(row["predict_s"]) == results["timing_images"]


def test_the_paper_learner_is_cross_val_score_of_the_project_pipeline(run):
    _, results, X, Y, names = run
    sizes = SIZES["quick"].sizes()
    b = names.index("turn+0")
    config = LearningConfig(n_relevant=sizes["n_relevant"], C=sizes["C"], random_state=0)
    with single_thread():
        ref = cross_val_score(behaviour_pipeline(config), X, Y[:, b], cv=splits_of(Y[:, b]))
    row = next(r for r in results["rows"] if r["learner"] == "paper" and r["behaviour"] == "turn+0")
    np.testing.assert_allclose(row["fold_accuracy"], ref, atol=1e-12)


def test_the_paper_learner_scores_what_the_clutter_experiment_scores(run, quick_clutter_model):
    # Seed 0: the clutter experiment's folds and ReliefF seed are the same (its model is the
    # quick clutter model the navigation tests share).
    _, results, *_ = run
    clutter = json.loads(quick_clutter_model.with_suffix(".json").read_text(encoding="utf-8"))
    ours = {r["behaviour"]: r for r in results["rows"] if r["learner"] == "paper"}
    for theirs in clutter["behaviours"]:
        assert ours[theirs["name"]]["accuracy"] == pytest.approx(theirs["accuracy"], abs=1e-12)
        assert ours[theirs["name"]]["balanced_accuracy"] == pytest.approx(
            theirs["balanced_accuracy"], abs=1e-12
        )


def test_summary_headline_and_verdict_follow_from_the_rows(run):
    _, results, *_ = run
    summary = {s["learner"]: s for s in results["summary"]}
    for name in LEARNERS:
        mine = [r for r in results["rows"] if r["learner"] == name]
        assert summary[name]["accuracy"] == pytest.approx(np.mean([r["accuracy"] for r in mine]))
        assert summary[name]["fit_s"] == pytest.approx(sum(r["fit_s"] for r in mine))
        per_image = np.sum([r["predict_s"] for r in mine], axis=0)
        assert summary[name]["predict_ms_per_image"] == pytest.approx(1e3 * np.median(per_image))
    best = max(summary.values(), key=lambda s: s["accuracy"])
    assert results["verdict"]["winner"] == best["learner"]
    head = {h["name"]: h for h in results["headline"]}
    assert head["paper mean accuracy"]["paper"] == 0.87
    assert head["paper mean accuracy"]["ours"] == summary["paper"]["accuracy"]


# -- hand-made arrays ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def separable():
    """200 samples of 12 features: four carry the outcome (0.2 or 0.8, +-0.05), eight are
    uniform noise."""
    rng = np.random.default_rng(5)
    y = np.arange(200) % 2
    X = rng.uniform(0, 1, (200, 12))
    X[:, :4] = 0.2 + 0.6 * y[:, None] + rng.uniform(-0.05, 0.05, (200, 4))
    return X, y


TOY = dict(SIZES["quick"].sizes(), n_relevant=4, mlp_max_iter=300, mlp_hidden=32)


@pytest.mark.parametrize("name", list(LEARNERS))
def test_every_learner_gets_a_separable_problem_right(separable, name):
    X, y = separable
    with single_thread():  # the boosting's OpenMP threads spin on a busy machine
        model = make_learner(name, TOY, seed=0).fit(X[:150], y[:150])
    assert np.array_equal(model.predict(X[150:]), y[150:])


def test_evaluate_behaviour_on_a_toy_problem(separable):
    X, y = separable
    splits = splits_of(y)
    factories = {n: (lambda n=n: make_learner(n, TOY, 0)) for n in ("paper", "hgb-all")}
    out = evaluate_behaviour(X, y, splits, factories, timing_rows=[0, 1, 2], repeats=2)
    majority = [np.mean(y[test] == np.bincount(y[train]).argmax()) for train, test in splits]
    assert out["fold_baseline"] == pytest.approx(majority)
    for scores in out["learners"].values():
        assert scores["fold_accuracy"] == [1.0] * 5
        assert scores["fold_balanced_accuracy"] == [1.0] * 5
        assert scores["predicted"] == "".join(map(str, y))
        assert len(scores["fit_s"]) == 5 and len(scores["predict_s"]) == 3


def test_summary_and_verdict_on_hand_made_rows():
    def row(learner, behaviour, accuracy, fit_s, predict_s):
        balanced = None if accuracy is None else accuracy - 0.1
        return {"learner": learner, "behaviour": behaviour, "accuracy": accuracy,
                "balanced_accuracy": balanced, "fit_s": fit_s,
                "predict_s": predict_s}  # fmt: skip

    rows = [
        row("paper", "a", 0.8, 1.0, [1e-3, 2e-3, 3e-3]),
        row("paper", "b", 0.6, 1.0, [1e-3, 1e-3, 1e-3]),
        row("paper", "c", None, None, []),
        row("hgb-all", "a", 0.9, 10.0, [1e-3, 1e-3, 1e-3]),
        row("hgb-all", "b", 0.6, 10.0, [1e-3, 1e-3, 1e-3]),
        row("hgb-all", "c", None, None, []),
    ]
    paper, hgb = learner_summary(rows, "paper"), learner_summary(rows, "hgb-all")
    assert paper["accuracy"] == pytest.approx(0.7) and paper["behaviours"] == 2
    assert paper["fit_s"] == 2.0 and paper["predict_ms_per_image"] == pytest.approx(3.0)
    assert hgb["accuracy"] == pytest.approx(0.75) and hgb["predict_ms_per_image"] == 2.0
    v = verdict([paper, hgb], rows)
    assert v["winner"] == "hgb-all" and v["gain"] == pytest.approx(0.05)
    assert v["fit_ratio"] == pytest.approx(10.0) and v["predict_ratio"] == pytest.approx(2 / 3)
    assert (v["behaviours_won"], v["behaviours_scored"]) == (1, 2)
    # hgb-all fits in 10 x the paper learner's time: too dear to be the cheap choice.
    assert v["cheap"] == "paper" and v["cheap_gain"] == 0.0
    assert learner_summary(rows, "mlp-all")["accuracy"] is None


def test_single_thread_restores_numba_and_unknown_learners_are_refused():
    import numba

    before = numba.get_num_threads()
    with single_thread():
        assert numba.get_num_threads() == 1
    assert numba.get_num_threads() == before
    with pytest.raises(KeyError):
        make_learner("forest", SIZES["quick"].sizes(), 0)


def test_behaviour_splits_are_the_stratified_folds_or_none():
    y = np.array([0, 1] * 10)
    splits = behaviour_splits(y, 5, 3)
    expected = list(stratified_folds(y, 5, 3).split(np.zeros((y.size, 1)), y))
    assert len(splits) == 5
    for (train, test), (train_e, test_e) in zip(splits, expected, strict=True):
        np.testing.assert_array_equal(train, train_e)
        np.testing.assert_array_equal(test, test_e)
    # One outcome, or a single example of the other: nothing to cross-validate.
    assert behaviour_splits(np.ones(20, np.int64), 5, 3) is None
    assert behaviour_splits(np.array([0] + [1] * 19), 5, 3) is None
