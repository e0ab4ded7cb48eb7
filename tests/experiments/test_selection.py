"""``selection`` (paper 7.1-7.2: Table 5, Figure 14, Table 6) end to end at quick scale, its
numbers recomputed here with scikit-learn and the physics."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _report_numbers import missing_numbers
from sklearn.model_selection import StratifiedKFold, cross_val_score

from afford.errors import InputError
from afford.experiments.runner import run_experiment
from afford.experiments.selection import FORWARD, TABLE6_N, svm, table6_scenes, ties_from
from afford.io.datasets import open_dataset
from afford.learning.wrapper import fold_accuracies
from afford.perception.layout import feature_name
from afford.sim.episode import run_episode


@pytest.fixture(scope="module")
def run(tmp_path_factory, experiment_cache):
    out = tmp_path_factory.mktemp("selection")
    run_experiment("selection", scale="quick", seed=0, out=out, data_dir=experiment_cache)
    folder = out / "selection"
    results = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    data = open_dataset(experiment_cache / "datasets" / results["dataset"])
    X = np.asarray(data.features[:], np.float32)
    y = (np.asarray(data.outcomes[:, FORWARD]) > 0).astype(np.int64)
    return folder, results, X, y


def test_report_figures_and_every_number_in_results(run):
    folder, results, _, _ = run
    report = (folder / "report.md").read_text(encoding="utf-8")
    assert missing_numbers(report, results) == []
    for name in ("figure14.png", "table6_scenes.png"):
        assert (folder / name).stat().st_size > 10_000
    assert results["sizes"]["steps"] == 20 and results["sizes"]["candidates"] == 3900


def test_table5_rows_name_distinct_features_with_their_relieff_ranks(run):
    _, results, X, _ = run
    rows = results["seqfs"]
    assert [r["rank"] for r in rows] == list(range(1, 21))
    assert len({r["index"] for r in rows}) == 20
    assert all(r["name"] == feature_name(r["index"]) for r in rows)
    assert all(1 <= r["relieff_rank"] <= X.shape[1] for r in rows)


def test_the_first_feature_is_the_single_best_by_cross_validation(run):
    _, results, X, y = run
    splits = list(StratifiedKFold(10).split(X, y))
    single = fold_accuracies(X, y, np.zeros(0, np.int64), np.arange(X.shape[1]), splits, 250.0)
    means = [row.mean() for row in single]
    first = results["seqfs"][0]["index"]
    assert first == int(np.argmax(means))
    # scikit-learn's own cross-validation agrees on the winner's accuracy.
    ref = cross_val_score(svm(250.0), X[:, [first]], y, cv=splits).mean()
    curve = {(r["method"], r["n"]): r["accuracy"] for r in results["curve"]}
    assert curve[("seqfs", 1)] == pytest.approx(ref, abs=1e-12) == max(means)


def test_the_relieff_curve_is_cross_val_score_of_the_top_n(run):
    from afford.experiments.selection import RELIEFF_CURVE_N, relieff_ranks

    _, results, X, y = run
    curve = {(r["method"], r["n"]): r["accuracy"] for r in results["curve"]}
    assert sorted(n for m, n in curve if m == "relieff") == list(RELIEFF_CURVE_N)
    assert sorted(n for m, n in curve if m == "seqfs") == list(range(1, 21))
    # ReliefF's ranks recomputed as the experiment does: the rows carry them, and the top n
    # give the curve (n = 3 by the wrapper's solver, n = 320 by scikit-learn in the run).
    ranks = relieff_ranks(X, y, 0)
    assert all(r["relieff_rank"] == ranks[r["index"]] for r in results["seqfs"])
    order = np.argsort(ranks, kind="stable")
    splits = list(StratifiedKFold(10).split(X, y))
    for n in (3, 320):
        ref = cross_val_score(svm(250.0), X[:, np.sort(order[:n])], y, cv=splits).mean()
        assert curve[("relieff", n)] == pytest.approx(ref, abs=1e-12)


def test_table6_is_every_classifier_on_every_setup_against_the_physics(run):
    _, results, _, _ = run
    scenes = table6_scenes()
    assert len(scenes) == 8 and len({s.name for s in scenes}) == 8
    names = [f"Seqfs({n})" for n in TABLE6_N["seqfs"]] + [
        f"ReliefF({n})" for n in TABLE6_N["relieff"]
    ]
    assert sorted({r["classifier"] for r in results["table6"]}) == sorted(names)
    assert len(results["table6"]) == 80
    truth = {t["setup"]: t["traversable"] for t in results["table6_truth"]}
    # The ground truth is the physics: a box ahead blocks, a lying cylinder across rolls away.
    for setup in (1, 5):
        episode = run_episode(scenes[setup - 1], seed=0, behaviours=(FORWARD,))
        assert truth[setup] == bool(episode.success[FORWARD])
    assert truth[1] is False and truth[5] is True


def test_ties_from_finds_where_the_selection_stopped_improving():
    assert ties_from([0.7, 0.8, 0.8, 0.8]) == 3
    assert ties_from([0.7, 0.8, 0.8, 0.9]) is None
    assert ties_from([0.7]) is None


def test_an_unknown_scale_is_refused(tmp_path):
    with pytest.raises(InputError):
        run_experiment("selection", scale="huge", seed=0, out=tmp_path, data_dir=tmp_path)
