"""``body-size`` (5.2.1, Figure 6) and ``boundary`` (7.2, Figure 15) end to end at quick scale.

Both run once (one shared cache folder, so ``boundary`` reuses ``body-size``'s dataset and grid
sweeps, as in ``afford reproduce``); the checks then rerun fresh scenes in the physics at the
reported critical points, compare them with the body's dimensions, and trace every number of
the reports back to ``results.json``.
"""

from __future__ import annotations

import json
import math

import matplotlib.image
import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.experiments.body_size import GRID_LABEL, SIZES, critical_points
from afford.experiments.context import ExperimentContext
from afford.experiments.hanging_grid import BOX_SIZE_M, GO_FORWARD, box_scene
from afford.experiments.runner import run_experiment
from afford.experiments.sweeps import simulate_scenes
from afford.sim.robot import RobotSpec

ROBOT = RobotSpec()
STEP = SIZES["quick"].step_m
HALF = BOX_SIZE_M / 2


@pytest.fixture(scope="module")
def runs(tmp_path_factory, experiment_cache):
    out = tmp_path_factory.mktemp("body-size")
    body = run_experiment("body-size", scale="quick", seed=0, out=out, data_dir=experiment_cache)
    boundary = run_experiment("boundary", scale="quick", seed=0, out=out, data_dir=experiment_cache)
    return out, body, boundary


def quick_context(tmp_path, experiment_cache, sizes=None):
    """An experiment context at quick scale, seed 0, on the module's shared cache."""
    return ExperimentContext(
        name="t",
        scale="quick",
        seed=0,
        folder=tmp_path,
        data_dir=experiment_cache,
        sizes={} if sizes is None else sizes,
    )


def _points(results):
    return {row["name"]: row for row in results["critical_points"]}


def _go_forward(centres):
    """Go-forward's outcome in the physics with one box at each of ``centres`` (fresh scenes,
    not the experiment's)."""
    scenes = [box_scene(c, name=f"test box {k}") for k, c in enumerate(centres)]
    result = simulate_scenes(
        scenes, seed=0, label="test", behaviours=(GO_FORWARD,), scan=False, workers=1
    )
    return result.success[:, GO_FORWARD].tolist()


def test_reports_and_figures_exist(runs):
    out, body, boundary = runs
    for name, figures in (
        ("body-size", ("accuracy.png", "figure6.png")),
        ("boundary", ("accuracy_vs_n.png", "setup.png")),
    ):
        folder = out / name
        assert (folder / "report.md").is_file() and (folder / "results.json").is_file()
        results = json.loads((folder / "results.json").read_text())
        assert results["figures"] == list(figures)
        for figure in figures:
            pixels = matplotlib.image.imread(folder / figure)
            # A drawn figure, not a blank canvas: many distinct colours.
            assert len(np.unique(pixels.reshape(-1, pixels.shape[-1]), axis=0)) > 20
        text = (folder / "report.md").read_text()
        for figure in figures:
            assert f"({figure})" in text


def test_accuracy_rows_are_the_learned_scores(runs):
    _, body, _ = runs
    rows = body["accuracy"]
    assert [r["name"] for r in rows][3] == "turn+0" and len(rows) == 7
    for r in rows:
        assert 0.0 <= r["baseline"] <= 1.0 and 0.0 <= r["balanced_accuracy"] <= 1.0
        # A learned classifier beats guessing the majority on most behaviours; at the least it
        # is not far below it (5-fold CV on 300 episodes).
        assert r["accuracy"] >= r["baseline"] - 0.05
    assert math.isclose(body["mean"]["accuracy"], np.mean([r["accuracy"] for r in rows]))


def test_drive_under_height_in_the_physics(runs):
    _, body, _ = runs
    height = _points(body)["drive_under_height"]["actual_m"]
    # A fresh column (x = 0.55 m lies between the grid's columns): a box whose bottom is 1 cm
    # above the reported height lets go-forward through; one whose bottom is a grid step lower
    # (the height is known to one step) blocks it.
    above, below = _go_forward(
        [(0.55, 0.0, height + 0.01 + HALF), (0.55, 0.0, height - STEP + HALF)]
    )
    assert above and not below


def test_pass_through_width_in_the_physics(runs):
    _, body, _ = runs
    width = _points(body)["pass_through_half_width"]["actual_m"]
    z = ROBOT.ground_clearance_m + ROBOT.body_height_m / 2
    outside, inside, right = _go_forward(
        [
            (0.55, width + 0.01 + HALF, z),
            (0.55, width - STEP + HALF, z),
            (0.55, -width - 0.01 - HALF, z),
        ]
    )
    assert outside and right and not inside


def test_go_forward_depth_in_the_physics(runs):
    _, body, _ = runs
    depth = _points(body)["go_forward_depth"]["actual_m"]
    # The depth is the farthest near face where go-forward fails; a box a step and 1 cm
    # farther is past the end of the drive, one 1 cm nearer is hit (at a height the body meets
    # that no grid row used).
    z = ROBOT.ground_clearance_m + ROBOT.body_height_m / 2
    nearer, farther = _go_forward(
        [(depth - 0.01 + HALF, 0.0, z), (depth + STEP + 0.01 + HALF, 0.0, z)]
    )
    assert farther and not nearer


def test_critical_points_scale_with_the_body(runs):
    _, body, _ = runs
    points = _points(body)
    length, width = ROBOT.footprint_m
    # Why these bands: the grid reports the first position past the boundary, so an actual
    # value lies up to one step beyond the body's edge; soft contacts let a box graze the body
    # by a few millimetres (and a glancing touch of the side can still end within the success
    # tolerances), hence the few centimetres inside it; the depth is the nose after the drive
    # less up to a step (the last failing position) and a few centimetres (the drive stops on
    # the encoders' distance, and the stuck test stops it on contact).
    h = points["drive_under_height"]
    assert h["body_m"] == pytest.approx(ROBOT.height_m)
    assert ROBOT.height_m - 0.02 <= h["actual_m"] <= ROBOT.height_m + STEP + 1e-9
    w = points["pass_through_half_width"]
    assert w["body_m"] == pytest.approx(width / 2)
    assert width / 2 - 0.03 <= w["actual_m"] <= width / 2 + STEP + 1e-9
    d = points["go_forward_depth"]
    assert d["body_m"] == pytest.approx(0.70 + length / 2)
    assert 0.70 + length / 2 - STEP - 0.05 <= d["actual_m"] <= 0.70 + length / 2 + 0.02
    for row in points.values():
        assert row["actual_ratio"] == pytest.approx(row["actual_m"] / row["body_m"])
        assert row["n_lines"] >= 2 and row["resolution_m"] == STEP
        # The physics gives the same value on every line it crosses, within a step.
        values = [line["actual_m"] for line in row["lines"]]
        assert None not in values and max(values) - min(values) <= STEP + 1e-9


def test_grids_agree_with_their_predictions_and_recompute(runs, tmp_path, experiment_cache):
    out, body, _ = runs
    for plane in ("top", "side"):
        grid = body["grids"][plane]
        success, predicted = np.array(grid["success"]), np.array(grid["predicted"])
        assert len(grid["positions"]) == len(success) == grid["n_placed"] > 50
        assert grid["agreement"] == pytest.approx(np.mean(success == predicted))
        assert body["agreement"][plane] == grid["agreement"]
        # Both outcomes occur: the grid crosses the boundary.
        assert 0 < grid["n_actual_fail"] < grid["n_placed"]
        assert np.array_equal(predicted, np.array(grid["margin"]) > 0)
    # critical_points is the function the bodies experiment calls; from the cached sweeps and
    # the cached model it gives back the same numbers.
    ctx = quick_context(tmp_path, experiment_cache)
    learned = ctx.learned(ctx.dataset("hanging", 300), n_relevant=160, C=250.0)
    again = critical_points(
        ctx, model=learned.model, robot=RobotSpec(), label=GRID_LABEL, step_m=STEP
    )
    assert again["critical_points"] == json.loads(json.dumps(body["critical_points"]))


def test_boundary_results(runs):
    _, body, boundary = runs
    rows = boundary["by_n"]
    assert [r["n"] for r in rows] == [20, 40, 80, 160, 320]
    assert boundary["n_boxes"] == boundary["inside"] + boundary["outside"] == 48
    # Both classes are present: the band straddles the boundary.
    assert boundary["inside"] > 0 and boundary["outside"] > 0
    success = np.concatenate([boundary["boxes"][p]["success"] for p in ("top", "side")])
    assert int(np.sum(~success)) == boundary["inside"]
    for plane in ("top", "side"):
        boxes = boundary["boxes"][plane]
        assert max(boxes["distance_m"]) <= boundary["band_m"] + 1e-9
    for r in rows:
        total = np.sum(r["confusion"])
        assert total == boundary["n_boxes"]
        assert r["accuracy"] == pytest.approx(np.trace(r["confusion"]) / total)
        assert r["false_afforded"] == r["confusion"][0][1]
    headline = {h["name"]: h for h in boundary["headline"]}
    assert headline["boundary accuracy, 20 features"]["paper"] == 0.65
    assert headline["boundary accuracy, 320 features"]["ours"] == rows[-1]["accuracy"]
    assert boundary["accuracy_change"] == pytest.approx(rows[-1]["accuracy"] - rows[0]["accuracy"])


def test_boundary_active_side(runs, experiment_cache):
    """The active side: an active hanging run of the same size, the same n, the same boxes."""
    from afford.io.datasets import open_dataset

    out, _, boundary = runs
    active = boundary["active"]
    assert active["settings"] == {
        "round_size": 150,
        "pool": 300,
        "reselect_every": 4,
        "scorer_n_relevant": 160,
    }
    assert "-active-" in active["dataset"] and active["dataset"] != boundary["dataset"]
    data = open_dataset(experiment_cache / "datasets" / active["dataset"])
    assert data.exploration["strategy"] == "active"
    done = np.asarray(data.done)
    assert int(done.sum()) == boundary["sizes"]["episodes"]
    assert active["success_rate"] == pytest.approx(np.asarray(data.outcomes)[done][:, 3].mean())
    assert [r["n"] for r in active["by_n"]] == [r["n"] for r in boundary["by_n"]]
    for r in active["by_n"]:
        errors = r["false_afforded"] + r["false_blocked"]
        assert r["accuracy"] == pytest.approx(1 - errors / boundary["n_boxes"])
    headline = {h["name"]: h for h in boundary["headline"]}
    head = headline["boundary accuracy, 320 features, active exploration"]
    assert head["ours"] == active["by_n"][-1]["accuracy"] and head["paper"] == 0.85
    report = (out / "boundary" / "report.md").read_text()
    assert "## Active exploration, side by side" in report
    # Boosted trees trained on each run, scored on the same boxes.
    trees = active["trees"]
    assert trees["learner"]["kind"] == "hgb"
    for side in ("random", "active"):
        t = trees[side]
        errors = t["false_afforded"] + t["false_blocked"]
        assert t["accuracy"] == pytest.approx(1 - errors / boundary["n_boxes"])
        assert headline[f"boundary accuracy, boosted trees, {side}"]["ours"] == t["accuracy"]
    assert "| trees trained on | accuracy |" in report
    # And on the n most relevant features, at each of the SVM's n.
    for side in ("random", "active"):
        rows = trees["by_n"][side]
        assert [r["n"] for r in rows] == [r["n"] for r in boundary["by_n"]]
        for r in rows:
            errors = r["false_afforded"] + r["false_blocked"]
            assert r["accuracy"] == pytest.approx(1 - errors / boundary["n_boxes"])
        name = f"boundary accuracy, 320 features, boosted trees, {side}"
        assert headline[name]["ours"] == rows[-1]["accuracy"] and headline[name]["paper"] == 0.85
    assert "| n | SVM, active | trees, random | trees, active |" in report


def test_boundary_trees_on_the_relevant_features_recompute(runs, tmp_path, experiment_cache):
    """A trees cell of the n most relevant features, fitted again from the active run as
    ``afford learn --learner hgb --tree-features n --tree-models 5`` fits it (one ReliefF
    selection per n, the pipeline's own, tests/learning/test_relieff.py), scores the same on
    the boxes."""
    from afford.experiments import boundary as experiment
    from afford.experiments.boundary import boundary_boxes
    from afford.experiments.hanging_grid import grid_sweeps
    from afford.experiments.sweep_active import ACTIVE_TREES_MODELS
    from afford.io.datasets import open_dataset
    from afford.learning import BoostingConfig
    from afford.learning.boosting import BoostedBehaviourClassifier

    _, _, boundary = runs
    active = boundary["active"]
    data = open_dataset(experiment_cache / "datasets" / active["dataset"])
    done = np.asarray(data.done)
    X = np.asarray(data.features[:][done])
    y = np.asarray(data.outcomes[:][done])[:, GO_FORWARD].astype(np.int64)
    sizes = experiment.SIZES["quick"].sizes()
    ctx = quick_context(tmp_path, experiment_cache, sizes)
    grids = grid_sweeps(ctx, label=GRID_LABEL, step_m=sizes["grid_step_m"])
    _, F, truth, _ = boundary_boxes(ctx, grids, RobotSpec())
    config = BoostingConfig(n_relevant=320, n_models=5)
    assert ACTIVE_TREES_MODELS == 5 and active["trees"]["by_n_learner"]["config"]["n_models"] == 5
    # On every feature the trees are one model, afford learn --learner hgb's default.
    assert active["trees"]["learner"]["config"]["n_models"] == 1
    predicted = (
        BoostedBehaviourClassifier(config, n_threads=1).fit(X, y).predict(np.asarray(F)) == 1
    )
    cell = active["trees"]["by_n"]["active"][-1]
    assert cell["n"] == 320
    assert cell["false_afforded"] == int(np.sum(predicted & ~np.asarray(truth, dtype=bool)))
    assert cell["accuracy"] == pytest.approx(np.mean(predicted == np.asarray(truth, dtype=bool)))


def test_boundary_160_features_is_body_size_model(runs, tmp_path, experiment_cache):
    """The boundary's go-forward classifier at n = 160 is the same fit as body-size's model
    (one pipeline, one seed): on the grid's scans it predicts the same."""
    out, body, boundary = runs
    from afford.io.datasets import open_dataset
    from afford.learning import LearningConfig
    from afford.learning.pipeline import BehaviourClassifier

    ctx = quick_context(tmp_path, experiment_cache)
    path = ctx.dataset("hanging", 300)
    data = open_dataset(path)
    X = np.asarray(data.features[:][data.done])
    y = np.asarray(data.outcomes[:][data.done])[:, GO_FORWARD]
    classifier = BehaviourClassifier(LearningConfig(n_relevant=160, C=250.0)).fit(X, y)
    learned = ctx.learned(path, n_relevant=160, C=250.0)
    np.testing.assert_allclose(
        classifier.model_.coef, learned.model.behaviours_[GO_FORWARD].coef, rtol=1e-9
    )


# -- every number of the reports is in results.json --------------------------------------------


@pytest.mark.parametrize("name", ["body-size", "boundary"])
def test_every_reported_number_is_in_results(runs, name):
    out, _, _ = runs
    results = json.loads((out / name / "results.json").read_text())
    missing = missing_numbers((out / name / "report.md").read_text(), results)
    assert not missing, f"{name}: numbers in report.md not in results.json: {missing}"
