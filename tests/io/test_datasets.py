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


def test_episode_lists_are_short_ranges():
    from afford.io.integrity import describe_episodes

    assert describe_episodes([5]) == "episode 5"
    assert describe_episodes([9, 2, 3, 8, 15]) == "episodes 2-3, 8-9, 15"
    many = describe_episodes(range(0, 40, 2), most=3)
    assert many == "episodes 0, 2, 4, ... (20 episodes in all)"


def test_range_images_read_like_the_zarr_array_they_check():
    ds = open_dataset(V020)
    plain = zarr.open_group(str(V020), mode="r")["range_images"]
    assert ds.range_images.shape == plain.shape and ds.range_images.dtype == plain.dtype
    assert ds.range_images.chunks == plain.chunks
    np.testing.assert_array_equal(np.asarray(ds.range_images), plain[:])
    np.testing.assert_array_equal(ds.range_images[-1, 10:20], plain[3, 10:20])


def test_a_truncated_chunk_of_an_020_dataset_is_named_with_its_episodes(tmp_path):
    """0.2.0 wrote no checksums, but a chunk that no longer decodes is still one clear line."""
    from afford.io.integrity import CorruptChunks

    path = tmp_path / "old.zarr"
    shutil.copytree(V020, path)
    chunk = path / "range_images" / "c" / "0" / "0" / "0"
    chunk.write_bytes(chunk.read_bytes()[:100])
    ds = open_dataset(path)
    with pytest.raises(
        CorruptChunks, match=r"'range_images' cannot be read in episodes 0-1: a chunk"
    ):
        ds.range_images[1]
    np.testing.assert_array_equal(ds.range_images[2], open_dataset(V020).range_images[2])
    assert ds.verify()["corrupt"] == {"range_images": [0, 1]}


def test_a_deeply_nested_zarr_json_is_refused_in_one_line(tmp_path):
    folder = tmp_path / "deep.zarr"
    folder.mkdir()
    (folder / "zarr.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(InputError, match="nested too deeply") as error:
        open_dataset(folder)
    assert "\n" not in str(error.value)
