"""The packaged ``general`` model: read by name wherever a model file is expected, a user's own
file of that name winning (``afford navigate``'s default: tests/envs/test_navigate_cli.py)."""

from __future__ import annotations

import os
import shutil

import numpy as np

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


def test_the_recipe_model_is_boosted_trees_on_the_same_simple_episodes():
    path = model_path("general-hgb")
    assert path.is_file() and path.name == PACKAGED_MODELS["general-hgb"]
    assert path.stat().st_size < 2_000_000  # 7 x 50-100 trees as arrays
    saved = read_model("general-hgb")
    assert saved.provenance["learner"]["kind"] == "hgb"
    linear = read_model("general")
    assert saved.provenance["training"] == linear.provenance["training"]
    assert saved.provenance["training"]["dataset_id"] == GENERAL_DATASET_ID
    model = saved.model
    assert len(model.behaviours_) == 7 and model.n_features_in_ == 3900
    from afford.sim import Scene
    from afford.sim.scanner import scan
    from afford.sim.world import World

    # The floor of an empty scene: every behaviour is afforded, as `general` says too.
    image = scan(World(Scene(objects=())), rng=np.random.default_rng(0))
    assert model.predict_image(image).tolist() == linear.model.predict_image(image).tolist()
