"""The dataset format's reader (afford.io.datasets) on the dataset afford 0.2.0 wrote."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import zarr

from afford.errors import InputError
from afford.io.datasets import (
    FORMAT,
    SCHEMA_VERSION,
    Dataset,
    is_afford_dataset,
    open_dataset,
    open_group,
)

V020 = Path(__file__).parents[1] / "fixtures" / "v020" / "clutter4.zarr"


def test_the_020_dataset_opens_with_the_values_plain_zarr_reads():
    ds = open_dataset(V020)
    assert isinstance(ds, Dataset) and ds.attrs["afford_format"] == FORMAT
    assert ds.attrs["schema_version"] == SCHEMA_VERSION == 1
    group = zarr.open_group(str(V020), mode="r")
    for name in ("features", "outcomes", "effects", "episode_seed", "done"):
        np.testing.assert_array_equal(getattr(ds, name), group[name][:], err_msg=name)
    np.testing.assert_array_equal(ds.range_images[1:3], group["range_images"][1:3])
    assert ds.behaviour_names == [str(n) for n in group["behaviour"][:]]
    assert ds.scene_json(2) == str(group["scenes"][2])
    assert ds.scene(2).to_dict()["objects"] == json.loads(ds.scene_json(2))["objects"]


def test_the_020_dataset_gives_its_configs_back():
    from afford.config import to_dict

    ds = open_dataset(V020)
    configs = ds.configs()
    for name, attr in (
        ("robot", "robot"),
        ("scanner", "scanner"),
        ("sim", "sim"),
        ("features", "feature_config"),
    ):
        assert to_dict(configs[name]) == ds.attrs[attr], name


@pytest.mark.parametrize(("version", "words"), [(0, "old schema version 0"), (2, "version 2")])
def test_another_schema_version_is_refused_in_one_line_naming_it(tmp_path, version, words):
    path = tmp_path / "other.zarr"
    shutil.copytree(V020, path)
    meta = json.loads((path / "zarr.json").read_text())
    meta["attributes"]["schema_version"] = version
    (path / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(InputError) as error:
        open_dataset(path)
    message = str(error.value)
    assert words in message and f"reads {'up to ' if version > 1 else ''}1" in message
    assert "\n" not in message
    assert is_afford_dataset(path)  # still recognised, so --overwrite may replace it


def test_a_wrong_dtype_is_refused(tmp_path):
    path = tmp_path / "bad.zarr"
    shutil.copytree(V020, path)
    meta = json.loads((path / "outcomes" / "zarr.json").read_text())
    meta["data_type"] = "int16"
    meta["fill_value"] = -1
    (path / "outcomes" / "zarr.json").write_text(json.dumps(meta))
    with pytest.raises(InputError, match="'outcomes' has dtype int16, expected int8"):
        open_group(path)


def test_a_foreign_directory_is_not_a_dataset(tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    assert not is_afford_dataset(tmp_path)
    with pytest.raises(InputError, match="has no zarr.json"):
        open_dataset(tmp_path)
