"""``rooms``: the situations of behaviour cells from hand-made scenes, the breakdown on
hand-made arrays, the single-object situations, and the experiment end to end at quick scale
(every model number recomputed from the dataset and the packaged models)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from afford.behaviours import BEHAVIOUR_ANGLES_DEG
from afford.experiments.rooms import (
    DIMENSIONS,
    MODELS,
    ROOM_PARAMS,
    SIZES,
    breakdown,
    cell_situations,
    model_rows,
    office_kind,
)
from afford.experiments.rooms_situations import THINGS, situation_scenes, situation_scores
from afford.experiments.runner import run_experiment
from afford.io.datasets import open_dataset
from afford.io.models import read_model
from afford.io.pretrained import model_path
from afford.sim.room import Room, Start
from afford.sim.samplers import sample_scene
from afford.sim.scene import Scene, Sphere


def test_office_kinds_name_every_office_thing():
    kinds = set()
    for seed in range(3):
        kinds |= {office_kind(o) for o in sample_scene("office", seed=seed).objects}
    assert kinds == {
        "high table",
        "coffee table",
        "shelf",
        "chair",
        "box",
        "coat stand",
        "bin",
        "lying cylinder",
        "ball",
    }


def test_cell_situations_near_a_wall():
    # The robot 0.3 m from the +x wall's inside, a ball 0.5 m to its left.
    scene = Scene(
        room=Room(size_m=(4.0, 4.0)),
        start=Start(x=1.7, y=0.0, yaw_deg=0.0),
        objects=(Sphere(center=(1.7, 0.6), radius=0.1),),
    )
    cells = cell_situations(scene, BEHAVIOUR_ANGLES_DEG)
    assert set(cells) == set(DIMENSIONS)
    assert all(len(v) == 7 for v in cells.values())
    assert cells["wall"][3] == "in the path" and cells["path"][3] == "in the path"
    assert cells["kind"][3] == "wall" and cells["view"][3] == "ahead (< 45 deg)"
    assert cells["crowd"] == ["0-2"] * 7
    open_floor = cell_situations(Scene(), BEHAVIOUR_ANGLES_DEG)
    assert open_floor["path"] == [">= 0.6 m"] * 7
    assert open_floor["kind"] == ["nothing within 0.3 m"] * 7


def test_breakdown_and_model_rows_on_hand_made_arrays():
    labels = np.array([["a", "b"], ["a", "c"], ["b", "c"]])
    actual = np.array([[0, 1], [0, 1], [1, 0]], bool)
    predicted = np.array([[1, 1], [0, 0], [1, 1]], bool)
    rows = breakdown(labels, predicted, actual, order=("b", "a"))
    assert [r["band"] for r in rows] == ["b", "a", "c"]
    b, a, c = rows
    assert (b["cells"], b["errors"], b["traversable_share"]) == (2, 0, 1.0)
    assert b["false_afforded_rate"] is None
    assert (a["cells"], a["errors"], a["false_afforded"], a["false_afforded_rate"]) == (
        2,
        1,
        1,
        0.5,
    )
    assert (c["errors"], c["false_afforded"], c["false_not_afforded"]) == (2, 1, 1)
    assert c["behaviours"] == [{"cells": 0, "errors": 0}, {"cells": 2, "errors": 2}]
    first, second = model_rows(predicted, actual, ["x", "y"])
    assert first["accuracy"] == pytest.approx(2 / 3) and first["false_afforded_rate"] == 0.5
    assert second["false_afforded"] == 1 and second["false_not_afforded"] == 1


def test_situations_stand_clear_of_the_robot():
    scenes, names = situation_scenes()
    assert len(scenes) == 3 * len(THINGS) == 24
    assert names[2] == {"thing": "box", "placement": "aside"}
    from afford.sim.clearance import obstacles, quad_gaps

    body = np.array([[[0.215, 0.19], [-0.215, 0.19], [-0.215, -0.19], [0.215, -0.19]]])
    for scene in scenes:
        corners = np.stack([o.corners for o in obstacles(scene)])
        assert quad_gaps(corners, body).min() > 0.1, scene.name
    forward_only = np.zeros((2, 7), bool)
    forward_only[:, 3] = True
    scores = situation_scores(np.ones((2, 7), bool), forward_only)
    assert (scores["cells_right"], scores["forward_right"], scores["false_afforded"]) == (2, 2, 12)
    assert scores["wrong"][0] == [0, 1, 2, 4, 5, 6]


def test_rooms_quick_end_to_end(tmp_path, experiment_cache):
    run_experiment(
        "rooms", scale="quick", seed=0, out=tmp_path, data_dir=experiment_cache, workers=2
    )
    folder = tmp_path / "rooms"
    results = json.loads((folder / "results.json").read_text())
    sizes = SIZES["quick"].sizes()
    data = open_dataset(experiment_cache / "datasets" / results["dataset"])
    assert results["episodes"] == sizes["test_episodes"] == int(data.done.sum())
    assert results["room_params"] == ROOM_PARAMS and results["test_seed"] == 200
    assert data.scene(0).room is not None and data.scene(0).params["start_clearance_m"] == 0.35
    actual = np.asarray(data.outcomes).astype(bool)
    shipped = [m for m in MODELS if model_path(m).exists()]
    assert list(results["models"]) == shipped and "general" in shipped
    for name in shipped:
        r = results["models"][name]
        predicted = np.asarray(read_model(name).model.predict(data.features)).astype(bool)
        assert r["mean_accuracy"] == pytest.approx(np.mean(predicted == actual))
        for b, row in enumerate(r["behaviours"]):
            assert row["accuracy"] == pytest.approx(np.mean(predicted[:, b] == actual[:, b]))
        for dim, rows in r["breakdown"].items():
            assert sum(row["cells"] for row in rows) == actual.size, dim
            assert sum(row["errors"] for row in rows) == int(np.sum(predicted != actual))
        s = r["situations"]
        assert s["cells"] == 7 * 3 * sizes["situation_things"]
    assert (folder / "rooms.png").stat().st_size > 10_000
    report = (folder / "report.md").read_text()
    assert "## Errors by the gap from the behaviour's swept path" in report
