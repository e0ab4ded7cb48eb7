"""``generalisation`` end to end at quick scale (numbers recomputed from the datasets and the
models), its scores and clipped margins on hand-made arrays, and the false-afforded cost on
hand-made table scenes: raising it lowers the false "afforded"."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from afford.experiments.furniture_transfer import FAMILIES, GO_FORWARD
from afford.experiments.generalisation import (
    ACTIVE,
    PAPER_LEARNER,
    RECIPE,
    SIZES,
    TESTS,
    clipped_margins,
    depth_bands,
    scores,
)
from afford.experiments.runner import run_experiment
from afford.experiments.sweeps import simulate_scenes
from afford.io.datasets import open_dataset
from afford.io.models import read_model
from afford.learning import AffordanceModel, LearningConfig
from afford.sim.furniture import Table
from afford.sim.scene import Scene


def test_scores_on_hand_made_outcomes():
    actual = np.zeros((6, 7), dtype=bool)
    actual[:2, GO_FORWARD] = True  # two successes, four failures
    predicted = actual.copy()
    predicted[2, GO_FORWARD] = True  # one false afforded
    predicted[0, GO_FORWARD] = False  # one false not-afforded
    predicted[5, 0] = True  # an error of another behaviour
    got = scores(predicted, actual)
    assert got["confusion"] == [[3, 1], [1, 1]]
    assert got["go_forward"] == pytest.approx(4 / 6)
    assert got["false_afforded_rate"] == pytest.approx(1 / 4)
    assert got["mean_of_seven"] == pytest.approx(1 - 3 / 42)
    assert got["traversable_share"] == pytest.approx(2 / 6) and got["n"] == 6
    assert scores(np.ones((2, 7), bool), np.ones((2, 7), bool))["false_afforded_rate"] is None


def test_depth_bands_count_each_error_once():
    near = np.array([0.35, 0.5, 0.65, 0.89, 0.9, 1.4])
    actual = np.array([False, False, True, False, True, True])
    predicted = np.array([True, False, False, False, True, True])
    near_band, end_band, far_band = depth_bands(near, predicted, actual)
    assert (near_band["n"], near_band["errors"], near_band["false_afforded"]) == (2, 1, 1)
    assert (end_band["n"], end_band["errors"], end_band["false_not_afforded"]) == (2, 1, 1)
    assert end_band["traversable_share"] == 0.5 and end_band["to_m"] == 0.9
    assert (far_band["n"], far_band["errors"], far_band["to_m"]) == (2, 0, None)


def test_clipped_margins_clip_only_outside_the_training_range():
    rng = np.random.default_rng(0)
    X = rng.random((60, 30))
    Y = np.stack([(X[:, b] + X[:, b + 1] > 1).astype(np.int8) for b in range(7)], axis=1)
    Y[:, 6] = 1  # a constant behaviour
    model = AffordanceModel(LearningConfig(n_relevant=5, n_iterations="all")).fit(X, Y)
    inside = X[:10]
    np.testing.assert_allclose(clipped_margins(model, inside), model.decision_function(inside))
    beyond = X[:10] * 3.0 - 1.0  # far outside [min, max] of the training features
    clipped = clipped_margins(model, beyond)
    assert not np.allclose(clipped, model.decision_function(beyond))
    # Clipping the features to the training range first gives the plain margins.
    low, high = X.min(axis=0), X.max(axis=0)
    np.testing.assert_allclose(clipped, model.decision_function(np.clip(beyond, low, high)))
    assert np.all(clipped[:, 6] == 1.0)


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory, experiment_cache, quick_clutter_model):
    out = tmp_path_factory.mktemp("generalisation")
    run_experiment(
        "generalisation", scale="quick", seed=0, out=out, data_dir=experiment_cache, workers=2
    )
    folder = out / "generalisation"
    return json.loads((folder / "results.json").read_text()), folder


def test_generalisation_quick_end_to_end(quick_run, experiment_cache, quick_clutter_model):
    results, folder = quick_run
    sizes = SIZES["quick"].sizes()
    rows = {r["name"]: r for r in results["rows"]}
    assert {"clutter", PAPER_LEARNER, RECIPE, "clutter + simple"} <= set(rows)
    assert {r["study"] for r in rows.values()} == {
        "baseline",
        "training scenes",
        "amount of data",
        "class balance",
        "normalisation",
        "number of features",
        "stronger learner",
    }
    datasets = experiment_cache / "datasets"
    # The simple scenes hold simple objects only: never a table or a chair.
    simple = open_dataset(datasets / results["datasets"]["simple"])
    assert int(simple.done.sum()) == sizes["simple_episodes"] == rows[RECIPE]["n_train"]
    assert rows[PAPER_LEARNER]["n_train"] == sizes["simple_episodes"]
    kinds = {o.kind for k in range(sizes["simple_episodes"]) for o in simple.scene(k).objects}
    assert kinds <= {"box", "sphere", "cylinder", "hanging_box"} and "hanging_box" in kinds
    # Test sets: each family's episodes hold that family; clutter's are not the training ones.
    assert set(results["tests"]) == set(TESTS)
    assert results["tests"]["clutter"] != results["datasets"]["clutter"]
    for family in FAMILIES:
        data = open_dataset(datasets / results["tests"][family])
        assert int(data.done.sum()) == sizes["test_per_family"]
        assert data.scene(0).objects[0].kind == ("chair" if family == "chair" else "table")
    # The baseline's numbers, recomputed from its model file and the test datasets.
    model = read_model(quick_clutter_model).model
    for name in TESTS:
        data = open_dataset(datasets / results["tests"][name])
        actual = np.asarray(data.outcomes[data.done]).astype(bool)
        predicted = np.asarray(model.predict(data.features[data.done])).astype(bool)
        assert rows["clutter"]["tests"][name] == scores(predicted, actual)
    # Smaller subsets are the first episodes; every variant scored every test set.
    assert rows["clutter, 100 episodes"]["n_train"] == 100
    assert rows["clutter + simple"]["n_train"] == sizes["episodes"] + sizes["simple_episodes"]
    for row in rows.values():
        assert set(row["tests"]) == set(TESTS)
        for got in row["tests"].values():
            (tn, fp), (fn, tp) = got["confusion"]
            assert got["go_forward"] == pytest.approx((tn + tp) / (tn + fp + fn + tp))
    # The active simple run: as many simple episodes, its first round the random run's, its
    # summary what its dataset holds, its model fitted on it alone.
    active = open_dataset(datasets / results["datasets"]["simple-active"])
    assert results["active"]["dataset"] == results["datasets"]["simple-active"]
    assert active.attrs["exploration"]["strategy"] == "active"
    assert active.attrs["exploration"]["round"] == sizes["active_round"]
    assert int(active.done.sum()) == rows[ACTIVE]["n_train"] == sizes["simple_episodes"]
    first = sizes["active_round"]
    seeds = np.asarray(active.episode_seed), np.asarray(simple.episode_seed)
    assert np.array_equal(seeds[0][:first], seeds[1][:first])
    assert not np.array_equal(seeds[0][first:], seeds[1][first:])
    outcomes = np.asarray(active.outcomes[:]).astype(bool)[:, GO_FORWARD]
    assert results["active"]["go_forward_success_rate"] == pytest.approx(outcomes.mean())
    assert rows[ACTIVE]["study"] == "training scenes"
    assert "`simple, active exploration`: the same number" in (folder / "report.md").read_text()
    # The recipe is `afford learn --learner hgb`'s model of the simple episodes (its file in
    # the cache, BoostingConfig's defaults), and its row that model's scores.
    (recipe_file,) = (experiment_cache / "models").glob(f"{Path(simple.path).stem}-hgb-*.npz")
    saved = read_model(recipe_file)
    assert saved.provenance["learner"]["kind"] == "hgb"
    assert rows[RECIPE]["boosting"] == saved.provenance["learner"]["config"]
    for name in TESTS:
        data = open_dataset(datasets / results["tests"][name])
        actual = np.asarray(data.outcomes[data.done]).astype(bool)
        predicted = np.asarray(saved.model.predict(data.features[data.done])).astype(bool)
        assert rows[RECIPE]["tests"][name] == scores(predicted, actual)
    for name in ("clutter", PAPER_LEARNER, RECIPE, ACTIVE):
        for family in FAMILIES:
            bands = results["depth_bands"][name][family]
            assert sum(b["n"] for b in bands) == sizes["test_per_family"]
            (tn, fp), (fn, tp) = rows[name]["tests"][family]["confusion"]
            assert sum(b["errors"] for b in bands) == fp + fn
            assert sum(b["false_afforded"] for b in bands) == fp
    report = (folder / "report.md").read_text()
    assert "## Where the errors are" in report
    assert f"## The recipe (`{RECIPE}`) against the goal" in report
    assert f"With the paper's learner on the same scenes (`{PAPER_LEARNER}`):" in report
    assert (folder / "generalisation.png").stat().st_size > 10_000


def table_scenes() -> list[Scene]:
    """Tables whose top the 0.48 m body hits, 1 m ahead, turned three ways."""
    return [
        Scene(
            objects=(Table(center=(1.0, 0.0), height=h, top_size=(0.9, 0.7), yaw_deg=yaw),),
            name=f"table {h} m, {yaw} deg",
        )
        for h in (0.30, 0.38, 0.45)
        for yaw in (0.0, 30.0, 60.0)
    ]


def test_a_false_afforded_cost_lowers_false_afforded_on_table_scenes(quick_run, experiment_cache):
    results, _ = quick_run
    simple = open_dataset(experiment_cache / "datasets" / results["datasets"]["simple"])
    X = np.asarray(simple.features[simple.done])
    Y = np.asarray(simple.outcomes[simple.done]).astype(np.int8)
    sweep = simulate_scenes(
        table_scenes(), seed=0, label="cost", behaviours=(GO_FORWARD,), workers=1
    )
    failed = ~sweep.success[:, GO_FORWARD]
    assert failed.all()  # the physics: the body hits every one of these tables
    false_afforded, margins = [], []
    for cost in (1.0, 4.0, 16.0):
        # A soft margin (C = 0.01), where the classes overlap and the weight can act.
        config = LearningConfig(
            n_relevant=160, C=0.01, n_iterations="all", false_afforded_cost=cost
        )
        model = AffordanceModel(config).fit(X, Y)
        m = np.asarray(model.decision_function(sweep.features))[:, GO_FORWARD]
        false_afforded.append(int(np.sum(m > 0)))
        margins.append(float(m.sum()))
    assert false_afforded[0] > false_afforded[1] >= false_afforded[2]
    assert margins[0] > margins[1] > margins[2]
    # At cost 1 the SVM is the paper's, unweighted, exactly.
    plain = AffordanceModel(LearningConfig(n_relevant=160, C=0.01, n_iterations="all")).fit(X, Y)
    weighted = AffordanceModel(
        LearningConfig(n_relevant=160, C=0.01, n_iterations="all", false_afforded_cost=1.0)
    ).fit(X, Y)
    np.testing.assert_array_equal(
        plain.decision_function(sweep.features), weighted.decision_function(sweep.features)
    )


def _run_with(seed, rows):
    """A results.json of ``generalisation`` reduced to what the spread table reads."""
    families = ("wooden_table", "iron_table", "chair")

    def tests(go, mean, tn, fp):
        test = {"go_forward": go, "mean_of_seven": mean, "confusion": [[tn, fp], [0, 1]]}
        return {**{f: test for f in families}, "clutter": test}

    return {
        "seed": seed,
        "recipe": "simple",
        "rows": [{"name": name, "tests": tests(*values)} for name, values in rows.items()],
    }


def test_spread_lines_give_mean_std_and_each_seed_of_every_variant():
    from afford.experiments.generalisation import across_seeds
    from afford.experiments.generalisation_report import spread_lines

    runs = [
        _run_with(0, {"clutter": (0.60, 0.90, 1, 3), "simple": (0.80, 0.92, 3, 1)}),
        _run_with(1, {"clutter": (0.70, 0.80, 3, 1), "simple": (0.90, 0.96, 1, 0)}),
        _run_with(2, {"simple": (1.00, 1.00, 1, 0)}),  # "clutter" missing: its row is left out
    ]
    lines = spread_lines(runs[:2])
    assert lines[0].startswith("| variant | wooden table | iron table | chair |")
    # Pooled false afforded, clutter: 3 FP of 4 per family in seed 0, 1 of 4 in seed 1.
    assert lines[2] == (
        "| clutter | "
        + "65.0 ± 7.1 (60.0, 70.0) | " * 3
        + "85.0 ± 7.1 (90.0, 80.0) | 50.0 ± 35.4 (75.0, 25.0) |"
    )
    assert lines[3].startswith("| **simple (the recipe)** | 85.0 ± 7.1 (80.0, 90.0) |")
    three = spread_lines(runs)
    assert len(three) == 3 and three[2].startswith("| **simple (the recipe)** | 90.0 ± 10.0 ")
    assert "over seeds 0, 1, 2" in across_seeds(runs)


def test_an_active_round_leaving_fewer_than_two_rounds_is_an_input_error():
    import dataclasses

    from afford.errors import InputError

    quick = SIZES["quick"]
    with pytest.raises(InputError) as caught:
        dataclasses.replace(quick, active_round=quick.simple_episodes // 2 + 1)
    assert caught.value.field == "active_round"
    assert dataclasses.replace(quick, active_round=quick.simple_episodes // 2).active_round
