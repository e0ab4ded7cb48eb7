"""``afford learn A.zarr B.zarr``: several datasets learned from together (how the packaged
``rooms`` model is made: simple scenes and room episodes)."""

from __future__ import annotations

import json
import shutil

import pytest
import zarr
from test_workflow import SMALL, datasets  # noqa: F401 (a fixture, shared)

from afford.cli import main
from afford.commands.learning import learn_command, load_training_data, load_training_sets
from afford.errors import InputError
from afford.io.datasets import open_dataset
from afford.io.models import read_model


def test_two_datasets_are_learned_from_together(datasets, tmp_path, capsys):  # noqa: F811
    train, test = datasets
    one, two = load_training_data(train), load_training_data(test)
    joined = load_training_sets([train, test])
    assert joined["X"].shape[0] == one["X"].shape[0] + two["X"].shape[0]
    ids = [open_dataset(p).attrs["dataset_id"] for p in (train, test)]
    assert joined["attrs"]["dataset_id"] == "+".join(ids)
    out = tmp_path / "both.npz"
    code = main(
        [
            "learn",
            str(train),
            str(test),
            "--out",
            str(out),
            "--cv",
            "0",
            "--features",
            "6",
            "--C",
            "10",
            "--iterations",
            "100",
            "--json",
        ]
    )
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert result["dataset"] == [str(train), str(test)]
    assert result["n_samples"] == joined["X"].shape[0]
    assert read_model(out).provenance["training"]["dataset_id"] == "+".join(ids)
    # One dataset: as before, the path as a string.
    single = learn_command(train, tmp_path / "one.npz", config=SMALL, cv=0)
    assert single["dataset"] == str(train) and "+" not in single["dataset_id"]


def test_datasets_of_different_robots_are_refused_naming_the_second(datasets, tmp_path):  # noqa: F811
    train, test = datasets
    other = tmp_path / "other.zarr"
    shutil.copytree(test, other)
    group = zarr.open_group(str(other), mode="r+")
    robot = dict(group.attrs.get("robot") or {})
    group.attrs["robot"] = {**robot, "wheel_radius_m": 0.5}
    with pytest.raises(InputError, match="another robot.*other.zarr"):
        learn_command([train, other], tmp_path / "x.npz", config=SMALL, cv=0)
