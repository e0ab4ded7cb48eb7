"""Benchmark of reading ROS bags (issue 13): PointCloud2 decoding and whole-bag throughput.

Run: ``python bench/bench_bags.py [--points 100000] [--messages 300]``

Decoding one cloud with :func:`afford.io.pointcloud2.decode_pointcloud2` against the obvious
NumPy version (a structured dtype over the whole buffer, stack, mask), side by side on the
same messages (three layouts); then a bag of ``--messages`` clouds is written in each storage
(ROS 2 sqlite3 and MCAP, ROS 1) by the tests' writers and iterated with
:func:`afford.io.bags.iter_sensor_messages` (read + deserialise + decode), twice. Needs
``pip install 'afford[sensors]'`` (rosbags). The bags go to a temporary folder (~480 MB each at
the defaults), removed after.
"""

from __future__ import annotations

import argparse
import platform
import shutil
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

# The tests' bag writers (tests/io/_bag_writers.py) make the bags.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "io"))

from _bag_writers import POINTCLOUD2, STORAGES, pointcloud2, typestore_for, write_bag  # noqa: E402

from afford.io.bags import iter_sensor_messages  # noqa: E402
from afford.io.pointcloud2 import decode_pointcloud2  # noqa: E402


def obvious(msg) -> np.ndarray:
    """The obvious NumPy decoding: a structured dtype over the whole buffer, stack, mask."""
    fields = {f.name: f for f in msg.fields}
    formats = {7: "f4", 8: "f8"}
    order = ">" if msg.is_bigendian else "<"
    dtype = np.dtype(
        {
            "names": ["x", "y", "z"],
            "formats": [order + formats[fields[c].datatype] for c in "xyz"],
            "offsets": [fields[c].offset for c in "xyz"],
            "itemsize": msg.point_step,
        }
    )
    rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.row_step)
    rows = rows[:, : msg.width * msg.point_step]
    array = np.ascontiguousarray(rows).view(dtype).reshape(-1)
    xyz = np.stack([array["x"], array["y"], array["z"]], axis=1).astype(np.float64)
    return xyz[np.isfinite(xyz).all(axis=1)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000)
    parser.add_argument("--messages", type=int, default=300)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    points = rng.uniform(-30, 30, size=(args.points, 3))
    holes = points.copy()
    holes[rng.random(args.points) < 0.2] = np.nan
    print(
        f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}"
    )
    print("| decode one cloud | afford (ms) | obvious NumPy (ms) | ratio |")
    print("|---|---:|---:|---:|")
    store = typestore_for("sqlite3")
    layouts = [
        ("float32 xyz + intensity, dense", points, {}),
        ("20 % NaN, point_step 32, organised", holes, {"height": 100, "point_step": 32}),
        ("float64, big endian", points, {"xyz": "f8", "big_endian": True}),
    ]
    for label, cloud, options in layouts:
        msg = pointcloud2(store, cloud, **options)
        assert np.array_equal(decode_pointcloud2(msg), obvious(msg))
        ours = min(timeit.repeat(lambda m=msg: decode_pointcloud2(m), number=20, repeat=7)) / 20
        plain = min(timeit.repeat(lambda m=msg: obvious(m), number=20, repeat=7)) / 20
        print(f"| {label} | {1e3 * ours:.2f} | {1e3 * plain:.2f} | {plain / ours:.1f} |")
    print()
    print("| storage | messages/s (pass 1) | messages/s (pass 2) |")
    print("|---|---:|---:|")
    root = Path(tempfile.mkdtemp(prefix="afford-bench-bags-"))
    try:
        for storage in STORAGES:
            store = typestore_for(storage)
            stamp = 1_700_000_000_000_000_000
            msg = pointcloud2(store, points, stamp_ns=stamp)
            bag = write_bag(
                root / storage,
                storage,
                (("/points", POINTCLOUD2, stamp + k, msg) for k in range(args.messages)),
            )
            rates = []
            for _ in range(2):
                start = time.perf_counter()
                count = sum(1 for _ in iter_sensor_messages(bag))
                rates.append(count / (time.perf_counter() - start))
            print(f"| {storage} | {rates[0]:.0f} | {rates[1]:.0f} |")
            shutil.rmtree(bag) if bag.is_dir() else bag.unlink()
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
