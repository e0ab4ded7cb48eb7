"""``furniture`` (5.4.2) end to end at quick scale: the clutter model (the session's shared
one) on fresh episodes of each family, every number recomputed from the datasets and the model
file, and the per-behaviour scores on hand-made arrays."""

from __future__ import annotations

import json

import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.experiments.furniture_transfer import FAMILIES, GO_FORWARD, SIZES, family_rows
from afford.experiments.paper import FURNITURE
from afford.experiments.runner import run_experiment
from afford.io.datasets import open_dataset
from afford.io.models import read_model


def test_family_rows_on_hand_made_outcomes():
    actual = np.array([[1, 1], [1, 0], [0, 0], [0, 0]], dtype=bool)
    predicted = np.array([[1, 1], [0, 1], [0, 1], [0, 1]], dtype=bool)
    first, second = family_rows(predicted, actual, ["a", "b"])
    assert first == {
        "name": "a",
        "accuracy": 0.75,
        "balanced_accuracy": 0.75,
        "traversable_share": 0.5,
        "predicted_share": 0.25,
    }
    assert second["accuracy"] == 0.25 and second["balanced_accuracy"] == 0.5
    only = family_rows(np.ones((3, 1), bool), np.ones((3, 1), bool), ["c"])[0]
    assert only["accuracy"] == 1.0 and only["balanced_accuracy"] is None


def test_furniture_quick_end_to_end(tmp_path, experiment_cache, quick_clutter_model):
    run_experiment(
        "furniture", scale="quick", seed=0, out=tmp_path, data_dir=experiment_cache, workers=2
    )
    folder = tmp_path / "furniture"
    results = json.loads((folder / "results.json").read_text())
    rows = results["rows"]
    assert [r["family"] for r in rows] == list(FAMILIES)
    # The model is the clutter experiment's, shared through the cache (the navigation
    # experiment's quick model is the same file).
    model = read_model(quick_clutter_model).model
    assert results["model"]["file"] == quick_clutter_model.name
    for r in rows:
        data = open_dataset(experiment_cache / "datasets" / r["dataset"])
        assert r["n"] == SIZES["quick"].test_per_family == int(data.done.sum())
        # Every episode holds one object of its family (a table or a chair), never seen in
        # training.
        for k in range(r["n"]):
            (obj,) = data.scene(k).objects
            assert obj.kind == ("chair" if r["family"] == "chair" else "table")
            if obj.kind == "table":
                assert obj.variant == r["family"].split("_")[0]
        actual = np.asarray(data.outcomes).astype(bool)
        predicted = np.asarray(model.predict(data.features)).astype(bool)
        forward = predicted[:, GO_FORWARD] == actual[:, GO_FORWARD]
        assert r["accuracy"] == pytest.approx(forward.mean())
        assert r["traversable_share"] == pytest.approx(actual[:, GO_FORWARD].mean())
        assert r["mean_accuracy"] == pytest.approx((predicted == actual).mean())
        assert r["baseline"] == max(r["traversable_share"], 1 - r["traversable_share"])
        assert r["paper_accuracy"] == FURNITURE[r["family"]]["accuracy"]
    assert results["headline"][0]["paper"] == 0.855
    assert (folder / "furniture.png").stat().st_size > 10_000
    report = (folder / "report.md").read_text()
    assert missing_numbers(report, results) == []
