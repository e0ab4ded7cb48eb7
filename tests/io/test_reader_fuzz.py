"""The readers fuzzed (issue 27): truncations, random header edits and flipped bytes of valid
files, read as ``afford convert`` reads them. No variant may end in anything but one
:class:`~afford.errors.InputError` line (or a range image, where the edit left a valid file).

PLY (ASCII, both binary orders), PCD (ASCII, binary, binary_compressed), depth PNG and NPY, and
ROS 1, ROS 2 (sqlite3) and MCAP bags. Seeded, so a failure names a variant that can be rerun.
"""

from __future__ import annotations

import random
import shutil
from pathlib import Path

import numpy as np
import pytest
from _bag_writers import (
    CAMERA_INFO,
    IMAGE,
    camera_info,
    depth_image,
    typestore_for,
    write_bag,
    write_cloud_bag,
)

from afford.commands.sensors import convert_command
from afford.errors import InputError

#: Tokens a header edit puts in: numbers, types, keywords, nothing.
TOKENS = (
    b"x", b"y", b"z", b"_", b"0", b"1", b"-1", b"3", b"4", b"8", b"99999999999", b"1e400",
    b"nan", b"F", b"U", b"I", b"float", b"double", b"uchar", b"list", b"vertex", b"element",
    b"property", b"DATA", b"SIZE", b"COUNT", b"ascii", b"binary", b"", b" ", b"\n",
)  # fmt: skip
POINTS = np.random.default_rng(0).normal(size=(40, 3)).astype(np.float32) + [2.0, 0.0, 0.0]


def cloud_files(folder: Path) -> dict[str, bytes]:
    """Valid PLY and PCD files of :data:`POINTS`, by name."""
    from plyfile import PlyData, PlyElement
    from pypcd4 import Encoding, PointCloud

    files = {}
    vertex = np.zeros(len(POINTS), [("x", "f4"), ("y", "f4"), ("z", "f4"), ("red", "u1")])
    vertex["x"], vertex["y"], vertex["z"] = POINTS.T
    for name, text, order in (("a", True, "="), ("le", False, "<"), ("be", False, ">")):
        PlyData([PlyElement.describe(vertex, "vertex")], text=text, byte_order=order).write(
            folder / "seed.ply"
        )
        files[f"{name}.ply"] = (folder / "seed.ply").read_bytes()
    compressible = POINTS.copy()
    compressible[:20] = 1.0  # pypcd4 writes data it cannot compress as binary
    intensity = np.arange(len(POINTS), dtype=np.float32)[:, None]
    for encoding in ("ascii", "binary", "binary_compressed"):
        cloud = PointCloud.from_xyzi_points(np.hstack([compressible, intensity]))
        cloud.save(folder / "seed.pcd", encoding=Encoding(encoding))
        files[f"{encoding}.pcd"] = (folder / "seed.pcd").read_bytes()
    return files


def header_end(blob: bytes) -> int:
    """Where a PLY's or PCD's header ends (after its end_header or DATA line)."""
    mark = blob.find(b"end_header")
    mark = blob.find(b"DATA") if mark < 0 else mark
    return blob.find(b"\n", mark) + 1


def spoil(blob: bytes, rng: random.Random, *, header: int) -> bytes:
    """``blob`` cut short, its header's words edited, or some of its bytes flipped."""
    data = bytearray(blob)
    roll = rng.random()
    if roll < 0.3:
        return bytes(data[: rng.randrange(len(data) + 1)])
    if roll < 0.75 and header > 0:
        words = bytes(data[:header]).split(b" ")
        for _ in range(rng.randint(1, 3)):
            i = rng.randrange(len(words))
            edit = rng.random()
            if edit < 0.4:
                words[i] = rng.choice(TOKENS)
            elif edit < 0.7:
                words.insert(i, rng.choice(TOKENS))
            elif len(words) > 1:
                del words[i]
        return b" ".join(words) + bytes(data[header:])
    for _ in range(rng.randint(1, 8)):
        i = rng.randrange(min(len(data), 512) if rng.random() < 0.6 else len(data))
        data[i] = rng.randrange(256)
    return bytes(data)


def read_as_convert(path: Path, out: Path, intrinsics: str | None = None) -> None:
    """Convert ``path``; fail the test on anything but success or one InputError line."""
    try:
        convert_command(path, out, intrinsics=intrinsics, overwrite=True)
    except InputError as error:
        assert "\n" not in str(error), str(error)


@pytest.mark.parametrize("seed", range(3))
def test_clouds_fuzzed_end_in_one_input_error(tmp_path, seed):
    rng = random.Random(seed)
    for name, blob in cloud_files(tmp_path).items():
        end = header_end(blob)
        for _ in range(60):
            path = tmp_path / f"v{name}"
            path.write_bytes(spoil(blob, rng, header=end))
            read_as_convert(path, tmp_path / "out.npy")


def test_depth_images_fuzzed_end_in_one_input_error(tmp_path):
    from PIL import Image

    depth = np.full((24, 32), 2000, np.uint16)
    Image.fromarray(depth).save(tmp_path / "seed.png")
    np.save(tmp_path / "seed.npy", depth)
    rng = random.Random(0)
    for suffix in (".png", ".npy"):
        blob = (tmp_path / f"seed{suffix}").read_bytes()
        for _ in range(80):
            path = tmp_path / f"v{suffix}"
            # The .npy header is its first 128 bytes, a PNG's chunks its first few dozen.
            path.write_bytes(spoil(blob, rng, header=0))
            read_as_convert(path, tmp_path / "out.npy", intrinsics="20,20,16,12")


def bags(folder: Path) -> dict[str, Path]:
    """Valid bags: clouds in ROS 1, ROS 2 sqlite3 and MCAP, and a depth topic in MCAP."""
    made = {
        storage: write_cloud_bag(folder / f"seed-{storage}", [POINTS, POINTS], storage=storage)
        for storage in ("ros1", "sqlite3", "mcap")
    }
    ts = typestore_for("mcap")
    depth = depth_image(ts, np.full((24, 32), 2000, np.uint16))
    info = camera_info(ts, 20, 20, 16, 12, width=32, height=24)
    made["depth mcap"] = write_bag(
        folder / "seed-depth",
        "mcap",
        [("/depth", IMAGE, 1, depth), ("/depth/camera_info", CAMERA_INFO, 1, info)],
    )
    return made


def test_bags_fuzzed_end_in_one_input_error(tmp_path):
    """A file of the bag (its storage file, a ROS 2 bag's metadata.yaml) spoiled each time."""
    rng = random.Random(0)
    for name, seed in bags(tmp_path).items():
        for trial in range(25):
            work = tmp_path / f"variant-{name.replace(' ', '-')}-{trial}{seed.suffix}"
            if seed.is_dir():
                shutil.copytree(seed, work)
            else:
                shutil.copy(seed, work)
            target = rng.choice([work] if work.is_file() else sorted(work.iterdir()))
            target.write_bytes(spoil(target.read_bytes(), rng, header=0))
            read_as_convert(work, tmp_path / "out.npy")
