"""The packaged ``general`` model: read by name wherever a model file is expected, a user's own
file of that name winning, and the default of ``afford navigate``."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np

from afford.cli import main
from afford.io.models import read_model
from afford.io.pretrained import GENERAL_DATASET_ID, PACKAGED_MODELS, model_path


def test_the_general_model_ships_and_was_learned_on_simple_scenes_only():
    path = model_path("general")
    assert path.is_file() and path.name == PACKAGED_MODELS["general"]
    saved = read_model("general")
    training = saved.provenance["training"]
    assert training["dataset_id"] == GENERAL_DATASET_ID and training["n_samples"] == 5000
    model = saved.model
    assert len(model.behaviours_) == 7
    assert all(b.selected.size == 320 for b in model.behaviours_)
    # It predicts on a range image of the paper's layout: the floor of an empty scene.
    from afford.sim import Scene
    from afford.sim.scanner import scan
    from afford.sim.world import World

    image = scan(World(Scene(objects=())), rng=np.random.default_rng(0))
    assert model.predict_image(image).shape == (7,)


def test_a_file_of_that_name_wins(tmp_path):
    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        assert model_path("general").parent.name == "pretrained"
        shutil.copy(model_path("general"), tmp_path / "general")
        assert str(model_path("general")) == "general"  # the user's own file
        assert str(model_path("model.npz")) == "model.npz"
    finally:
        os.chdir(here)


def test_navigate_perceives_with_the_general_model_by_default(tmp_path, capsys):
    out = tmp_path / "nav"
    argv = ["navigate", "--controller", "aggressive", "--room", "office", "--steps", "2"]
    assert main([*argv, "--out", str(out), "--json"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["config"]["model"] == "general"
    assert summary["config"]["model_training"]["dataset_id"] == GENERAL_DATASET_ID
