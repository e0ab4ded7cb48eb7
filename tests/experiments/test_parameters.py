"""``parameters`` (the Appendix, Figures 16-18): the pieces on hand-made arrays, then end to end
at quick scale on the shared hanging and clutter datasets, its numbers recomputed here."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _report_numbers import missing_numbers
from sklearn.model_selection import StratifiedKFold
from sklearn.preprocessing import MinMaxScaler
from sklearn.svm import LinearSVC

from afford.errors import InputError
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import APPENDIX_FINDINGS
from afford.experiments.parameters import (
    ENVIRONMENTS,
    GO_FORWARD,
    SIZES,
    best_per_behaviour,
    cv_rows,
    figure16_rows,
    figure18_rows,
    findings,
    n_values,
    spread_rows,
)
from afford.experiments.representations import (
    CONFIGS,
    OVERLAP,
    compute_features,
    config_features,
    feature_config,
    representations,
)
from afford.experiments.runner import run_experiment
from afford.geometry import ScannerSpec
from afford.io.datasets import open_dataset
from afford.learning.relieff import ReliefF
from afford.perception import FeatureConfig, extract_features, grid_layout

# -- the pieces -------------------------------------------------------------------------------


def test_n_values_are_the_grid_capped_by_the_feature_count():
    grid = [5, 20, 80, 320]
    assert n_values(grid, 39) == [5, 20, 39]
    assert n_values(grid, 156) == [5, 20, 80, 156]
    assert n_values(grid, 320) == [5, 20, 80, 320]
    assert n_values(grid, 3900) == [5, 20, 80, 320]
    assert n_values([5, 10], 3) == [3]


def test_the_representations_and_their_feature_counts():
    rows = {r["config"]: r for r in representations()}
    assert list(rows) == ["1x1", "2x2", "5x5", "10x10", "20x20", "5x5 overlap"]
    counts = {c: r["features"] for c, r in rows.items()}
    assert counts == {
        "1x1": 39,
        "2x2": 156,
        "5x5": 975,
        "10x10": 3900,
        "20x20": 15600,
        "5x5 overlap": 3900,
    }
    for name, r in rows.items():
        config = feature_config(name)
        # The layout's own cells, 39 features each (3 distance + 2 x 18 bins).
        assert (
            r["cells"] == len(grid_layout(config).cell_pixels) == r["layers"] * r["grid_size"] ** 2
        )
        assert r["features"] == 39 * r["cells"] == config.vector_length
    assert rows[OVERLAP]["layers"] == 4 and feature_config(OVERLAP) == FeatureConfig()


def test_compute_features_equals_extract_features_and_skips_undone_episodes():
    rng = np.random.default_rng(3)
    images = rng.uniform(0.5, 7.5, (5, 360, 360)).astype(np.float32)
    images[1, :100] = 8.0  # no return there
    done = np.array([True, True, False, True, True])
    configs = [feature_config("2x2"), feature_config("10x10")]
    got = compute_features(images, done, configs, ScannerSpec(), block=2)
    for config, array in zip(configs, got, strict=True):
        assert array.shape == (4, config.vector_length) and array.dtype == np.float32
        for row, k in enumerate(np.flatnonzero(done)):
            assert np.array_equal(array[row], extract_features(images[k], feature_config=config))


def _rows(table: dict[tuple[str, str, str, int], float]) -> list[dict]:
    return [
        {
            "environment": e,
            "config": c,
            "behaviour": b,
            "n": n,
            "C": 250.0,
            "accuracy": a,
            "balanced_accuracy": a,
        }
        for (e, c, b, n), a in table.items()
    ]


def test_best_median_worst_and_the_best_n_on_hand_made_scores():
    table = {}
    for config in CONFIGS:
        for b, behaviour in enumerate(["a", "b", GO_FORWARD]):
            for n in (5, 20):
                table["boxes", config, behaviour, n] = 0.6 + 0.1 * b + (0.05 if n == 20 else 0)
    table["boxes", "2x2", "a", 20] = 0.6  # a tie with n = 5: the fewer features win
    rows = _rows(table)
    fig16 = figure16_rows(rows)
    one = next(r for r in fig16 if r["config"] == "1x1" and r["n"] == 20)
    assert (one["best"], one["median"], one["worst"]) == pytest.approx((0.85, 0.75, 0.65))
    assert one["best_behaviour"] == GO_FORWARD and one["worst_behaviour"] == "a"
    assert one["go_forward"] == pytest.approx(0.85)
    best = best_per_behaviour(rows)
    tie = next(r for r in best if r["config"] == "2x2" and r["behaviour"] == "a")
    assert (tie["n"], tie["accuracy"]) == (5, 0.6)
    spread = {r["config"]: r for r in spread_rows(best)}
    assert spread["1x1"]["range"] == pytest.approx(0.2)
    assert spread["1x1"]["worst"] == pytest.approx(0.65) and spread["1x1"]["behaviours"] == 3
    fig18 = figure18_rows(rows)
    assert {(r["behaviour"], r["n"]) for r in fig18["best_n"]} == {
        ("a", 20),
        ("b", 20),
        (GO_FORWARD, 20),
    }
    assert fig18["mean_best_n"] == {"boxes": 20.0}
    assert [r["mean_accuracy"] for r in fig18["mean"]] == pytest.approx([0.7, 0.75])


def _findings(overlap_worst: float, simple_best_n: int) -> dict[str, bool]:
    """findings() on scores where 10x10 is best at the median, each behaviour has another best
    single layer, and the overlap's worst behaviour is ``overlap_worst``."""
    table = {}
    for env in ENVIRONMENTS:
        for config in CONFIGS:
            base = {"10x10": 0.85, "5x5": 0.82}.get(config, 0.75)
            for b, behaviour in enumerate(["a", "b", "c"]):
                table[env, config, behaviour, 20] = base + 0.02 * b
        table[env, "1x1", "a", 20] = 0.95  # 1x1 best for a, 10x10 for the others
        table[env, OVERLAP, "a", 20] = overlap_worst
        table[env, OVERLAP, "b", 20] = table[env, OVERLAP, "c", 20] = 0.9
    table["simple", OVERLAP, "b", simple_best_n] = 0.99
    rows = _rows(table)
    best = best_per_behaviour(rows)
    fig18 = figure18_rows(rows)
    out = findings(figure16_rows(rows), best, spread_rows(best), fig18["mean_best_n"])
    assert [f["key"] for f in out] == list(APPENDIX_FINDINGS)
    return {f["key"]: f["holds"] for f in out}


def test_the_findings_are_rules_that_can_fail():
    good = _findings(overlap_worst=0.88, simple_best_n=320)
    assert good == dict.fromkeys(APPENDIX_FINDINGS, True) | {"overlap_more_evident": False}
    bad = _findings(overlap_worst=0.60, simple_best_n=5)
    assert bad["overlap_even_boxes"] is bad["overlap_even_simple"] is False
    assert bad["more_features_simple"] is False and bad["medium_best"] is True


def test_cv_rows_without_both_outcomes_has_no_scores():
    X = np.random.default_rng(0).random((12, 6))
    rows = cv_rows(X, np.ones(12), ns=[2, 6], C_grid=[1.0, 250.0], cv=3, n_iterations="all", seed=0)
    assert len(rows) == 4 and all(r["accuracy"] is None for r in rows)


def test_sizes_share_the_other_experiments_datasets():
    from afford.experiments import body_size, clutter

    for scale in ("quick", "paper"):
        assert SIZES[scale].boxes_episodes == body_size.SIZES[scale].episodes
        assert SIZES[scale].simple_episodes == clutter.SIZES[scale].episodes
    assert SIZES["quick"].boxes_episodes == 300 and SIZES["quick"].simple_episodes == 200
    assert SIZES["paper"].boxes_episodes == SIZES["paper"].simple_episodes == 5000


def test_an_unknown_scale_is_refused(tmp_path):
    with pytest.raises(InputError):
        run_experiment("parameters", scale="huge", out=tmp_path)


# -- end to end at quick scale ----------------------------------------------------------------


@pytest.fixture(scope="module")
def run(tmp_path_factory, experiment_cache):
    out = tmp_path_factory.mktemp("parameters")
    run_experiment("parameters", scale="quick", seed=0, out=out, data_dir=experiment_cache)
    folder = out / "parameters"
    results = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    ctx = ExperimentContext(
        name="parameters",
        scale="quick",
        seed=0,
        folder=out,
        data_dir=experiment_cache,
        sizes=SIZES["quick"].sizes(),
    )
    return folder, results, ctx


def test_report_figures_and_every_number_in_results(run):
    folder, results, _ = run
    report = (folder / "report.md").read_text(encoding="utf-8")
    assert missing_numbers(report, results) == []
    for name in ("figure16.png", "figure17.png", "figure18.png"):
        assert (folder / name).stat().st_size > 10_000
    assert results["sizes"] == SIZES["quick"].sizes()
    assert {r["config"]: r["features"] for r in results["representations"]} == {
        c: feature_config(c).vector_length for c in CONFIGS
    }


def test_the_features_are_each_layouts_and_recomputed_from_the_range_images(run):
    _, results, ctx = run
    for env in ENVIRONMENTS:
        path = ctx.data_dir / "datasets" / results["datasets"][env]
        data = open_dataset(path)
        features = config_features(ctx, path, list(CONFIGS))
        done = np.flatnonzero(data.done)
        for config, X in features.items():
            assert X.shape == (done.size, feature_config(config).vector_length)
        # The dataset's own representation is read as stored ...
        assert np.array_equal(features[OVERLAP], np.asarray(data.features[:])[done])
        # ... and another, cached, equals the extraction from the stored range image.
        for k in (0, done.size - 1):
            image = np.asarray(data.range_images[int(done[k])])
            ref = extract_features(image, feature_config=feature_config("20x20"))
            assert np.array_equal(features["20x20"][k], ref)


def test_one_cell_recomputed_from_the_dataset(run):
    """boxes, 2x2, go-forward, n = 20: stratified shuffled folds, MinMax, ReliefF (m = every
    training episode), linear SVM, written out here step by step."""
    _, results, ctx = run
    sizes = SIZES["quick"].sizes()
    data = open_dataset(ctx.data_dir / "datasets" / results["datasets"]["boxes"])
    done = np.flatnonzero(data.done)
    X = np.stack(
        [
            extract_features(
                np.asarray(data.range_images[int(k)]), feature_config=feature_config("2x2")
            )
            for k in done
        ]
    )
    X = X.astype(np.float64)  # as the experiment learns
    b = data.behaviour_names.index(GO_FORWARD)
    y = (np.asarray(data.outcomes[:])[done, b] > 0).astype(np.int64)
    folds = StratifiedKFold(n_splits=sizes["cv"], shuffle=True, random_state=0).split(X, y)
    right = []
    for train, test in folds:
        scaler = MinMaxScaler().fit(X[train])
        Xtr, Xte = scaler.transform(X[train]), scaler.transform(X[test])
        relief = ReliefF(n_iterations="all", n_neighbors=10, random_state=0).fit(Xtr, y[train])
        cols = np.sort(relief.ranking_[:20])
        svm = LinearSVC(C=250.0, dual=False).fit(Xtr[:, cols], y[train])
        right.append(np.mean(svm.predict(Xte[:, cols]) == y[test]))
    (row,) = [
        r
        for r in results["accuracy"]
        if r["environment"] == "boxes"
        and r["config"] == "2x2"
        and r["behaviour"] == GO_FORWARD
        and r["n"] == 20
    ]
    assert row["accuracy"] == pytest.approx(np.mean(right), abs=1e-12)


def test_the_summaries_follow_from_the_scores(run):
    _, results, _ = run
    rows = results["accuracy"]
    assert {r["environment"] for r in rows} == set(ENVIRONMENTS)
    for r in results["figure16"]:
        assert r["best"] >= r["median"] >= r["worst"]
        assert r["worst"] <= r["go_forward"] <= r["best"]
        cell = [
            a["accuracy"]
            for a in rows
            if a["environment"] == "boxes" and a["config"] == r["config"] and a["n"] == r["n"]
        ]
        assert (r["best"], r["median"], r["worst"]) == (max(cell), np.median(cell), min(cell))
    assert len(results["figure17"]) == len(ENVIRONMENTS) * len(CONFIGS) * 7
    for r in results["figure17"]:
        mine = [
            a for a in rows if all(a[k] == r[k] for k in ("environment", "config", "behaviour"))
        ]
        assert r["accuracy"] == max(a["accuracy"] for a in mine)
        assert r["n"] == min(a["n"] for a in mine if a["accuracy"] == r["accuracy"])
    for r in results["figure18"]["best_n"]:
        curve = [
            a
            for a in rows
            if a["config"] == OVERLAP
            and a["environment"] == r["environment"]
            and a["behaviour"] == r["behaviour"]
        ]
        assert r["accuracy"] == max(a["accuracy"] for a in curve)
    # The first finding, recomputed: the best single layer by its best median is 5x5 or 10x10.
    medians = {
        c: max(r["median"] for r in results["figure16"] if r["config"] == c)
        for c in CONFIGS
        if c != OVERLAP
    }
    first = next(f for f in results["findings"] if f["key"] == "medium_best")
    assert first["holds"] == (max(medians, key=medians.get) in ("5x5", "10x10"))
    assert results["findings_holding"] == sum(f["holds"] for f in results["findings"])
    headline = {h["name"]: h["ours"] for h in results["headline"]}
    assert headline[f"boxes: best median accuracy, {OVERLAP}"] == max(
        r["median"] for r in results["figure16"] if r["config"] == OVERLAP
    )
