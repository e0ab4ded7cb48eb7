"""Damaged chunks (bug 6): every array is checksummed, and a damaged chunk is one line naming it.

A flipped bit in a chunk file used to decode into wrong values (range images up to 8.000122 m
above the 8 m maximum range) that ``info --png`` drew and ``learn`` would have learnt from.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _compare import assert_same_arrays
from _explore_fakes import fake_episode

from afford.cli import main
from afford.data import explore, open_dataset
from afford.io.datasets import CorruptChunks

V020 = Path(__file__).parents[1] / "fixtures" / "v020" / "clutter4.zarr"
MODEL_V020 = V020.parent / "model20.npz"

#: The chunk file of episodes 2-3 (block 1 of 2) of each array, in 0.2.0's fixture run.
BLOCK_1 = {
    "range_images": "range_images/c/1/0/0",
    "features": "features/c/1/0",
    "outcomes": "outcomes/c/1/0",
}


def flip_a_byte(chunk: Path) -> None:
    """Flip one bit in the middle of a chunk file, as a failing disk or copy would."""
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0x01
    chunk.write_bytes(bytes(data))


def cli(capsys, *args: str) -> tuple[int, list[str]]:
    code = main(list(args))
    captured = capsys.readouterr()
    return code, (captured.out + captured.err).strip().splitlines()


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> Path:
    """0.2.0's fixture run (4 clutter episodes, seed 3, blocks of 2), written by this afford."""
    out = tmp_path_factory.mktemp("fresh") / "clutter4.zarr"
    code = main(
        ["explore", "--sampler", "clutter", "--episodes", "4", "--seed", "3",
         "--block-size", "2", "--out", str(out), "--workers", "1", "--json"]
    )  # fmt: skip
    assert code == 0
    return out


@pytest.fixture(scope="module")
def many_blocks(tmp_path_factory) -> Path:
    """32 fake episodes in blocks of one: many chunks per array, read concurrently by zarr."""
    out = tmp_path_factory.mktemp("many") / "fake.zarr"
    explore(
        sampler="clutter", episodes=32, seed=1, out=out, block_size=1, workers=1,
        episode_fn=fake_episode,
    )  # fmt: skip
    return out


def test_new_datasets_are_checksummed_and_hold_020s_values_bit_for_bit(fresh):
    assert_same_arrays(V020, fresh)  # only the codec chain changed, not one value
    assert open_dataset(fresh).checksummed
    assert not open_dataset(V020).checksummed  # 0.2.0 wrote none: it still opens and reads
    report = open_dataset(fresh).verify()
    assert report == {"checksummed": True, "chunks_read": 16, "corrupt": {}, "episodes": []}


@pytest.mark.parametrize("array", sorted(BLOCK_1))
def test_a_flipped_byte_is_one_line_naming_the_array_and_its_episodes(
    fresh, tmp_path, capsys, array
):
    path = tmp_path / "damaged.zarr"
    shutil.copytree(fresh, path)
    flip_a_byte(path / BLOCK_1[array])
    ds = open_dataset(path)
    with pytest.raises(CorruptChunks) as caught:
        np.asarray(ds.range_images[:] if array == "range_images" else getattr(ds, array))
    assert caught.value.array == array and caught.value.episodes == (2, 3)
    message = str(caught.value)
    assert f"array {array!r} cannot be read in episodes 2-3: a chunk fails its CRC32C" in message
    assert "\n" not in message
    # The episodes of the other block still read, and equal the fixture's.
    if array == "range_images":
        good = np.asarray(open_dataset(V020).range_images[0:2])
        np.testing.assert_array_equal(ds.range_images[0:2], good)
    # The full check lists it, with the episodes.
    report = ds.verify()
    assert report["corrupt"] == {array: [2, 3]} and report["episodes"] == [2, 3]
    code, lines = cli(capsys, "info", str(path), "--verify")
    assert code == 2 and len(lines) == 1
    assert f"damaged chunks of {array!r} in episodes 2-3" in lines[0]


def test_info_png_refuses_a_damaged_range_image_and_draws_nothing(fresh, tmp_path, capsys):
    path = tmp_path / "damaged.zarr"
    shutil.copytree(fresh, path)
    flip_a_byte(path / BLOCK_1["range_images"])
    png = tmp_path / "episodes.png"
    code, lines = cli(capsys, "info", str(path), "--png", str(png))
    assert code == 2 and len(lines) == 1, lines
    assert "'range_images' cannot be read in episodes 2-3: a chunk fails its CRC32C" in lines[0]
    assert not png.exists()


def test_info_without_verify_refuses_damaged_outcomes(fresh, tmp_path, capsys):
    path = tmp_path / "damaged.zarr"
    shutil.copytree(fresh, path)
    flip_a_byte(path / BLOCK_1["outcomes"])
    code, lines = cli(capsys, "info", str(path))
    assert code == 2 and len(lines) == 1 and "'outcomes'" in lines[0] and "2-3" in lines[0]


def test_learn_and_evaluate_refuse_damaged_features_naming_the_episode(
    many_blocks, tmp_path, capsys
):
    path = tmp_path / "damaged.zarr"
    shutil.copytree(many_blocks, path)
    flip_a_byte(path / "features" / "c" / "5" / "0")
    model = tmp_path / "model.npz"
    for args in (
        ("learn", str(path), "--out", str(model)),
        ("evaluate", str(MODEL_V020), str(path)),
    ):
        code, lines = cli(capsys, *args)
        assert code == 2 and len(lines) == 1, (args, lines)
        assert "array 'features' cannot be read in episode 5: a chunk fails its" in lines[0]
    assert not model.exists()


def test_a_damaged_read_leaves_no_asyncio_noise_behind(many_blocks, tmp_path):
    """zarr's other chunk reads of the failed read finish before the process exits."""
    path = tmp_path / "damaged.zarr"
    shutil.copytree(many_blocks, path)
    for block in (3, 7, 8, 9, 30):
        flip_a_byte(path / "range_images" / "c" / str(block) / "0" / "0")
    script = (
        "import sys\n"
        "from afford.data import open_dataset\n"
        "try:\n"
        f"    open_dataset({str(path)!r}).range_images[:]\n"
        "except Exception as error:\n"
        "    print(type(error).__name__, error)\n"
        "    sys.exit(2)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr == ""  # no "Task was destroyed but it is pending!"
    assert done.stdout.startswith("CorruptChunks dataset: is corrupt: array 'range_images'")
    assert "episodes 3, 7-9, 30" in done.stdout


def test_020s_dataset_verifies_as_decodable_but_not_checkable(capsys):
    report = open_dataset(V020).verify()
    assert report == {"checksummed": False, "chunks_read": 16, "corrupt": {}, "episodes": []}
    code, lines = cli(capsys, "info", str(V020), "--verify")
    assert code == 0
    assert "  integrity: 16 chunks read, all decode; not checkable: no checksums" in "\n".join(
        lines
    )
