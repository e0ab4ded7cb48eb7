"""The packaged ``rooms`` candidate: read by name, learned on ``simple`` and near-pose
``office`` episodes with ``general``'s learner and settings."""

from __future__ import annotations

from afford.io.models import read_model
from afford.io.pretrained import (
    GENERAL_DATASET_ID,
    PACKAGED_MODELS,
    ROOMS_DATASET_IDS,
    model_path,
)


def test_the_rooms_model_ships_with_its_training_data_recorded():
    path = model_path("rooms")
    assert path.is_file() and path.name == PACKAGED_MODELS["rooms"]
    assert path.stat().st_size < 2_000_000  # boosted trees: 7 x 50-100 trees as arrays
    saved = read_model("rooms")
    training = saved.provenance["training"]
    assert training["dataset_id"] == "+".join(ROOMS_DATASET_IDS)
    assert ROOMS_DATASET_IDS[0] == GENERAL_DATASET_ID and training["n_samples"] == 6500
    assert len(saved.model.behaviours_) == 7
    assert saved.provenance["learner"]["kind"] == "hgb"
    svm = read_model("rooms-svm")
    assert svm.provenance["learner"]["kind"] == "svm"
    assert svm.provenance["training"] == training | {
        "class_counts": svm.provenance["training"]["class_counts"]
    }
    assert all(b.selected.size == 320 for b in svm.model.behaviours_)
