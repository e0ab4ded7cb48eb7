"""Benchmark of real-sensor input (issue 13): a cloud to the range image, to seven predictions,
and a bag of clouds through ``afford predict``'s stream.

Run: ``python bench/bench_points.py [--points 100000] [--messages 300] [--repeat 30]``

One core (``OMP_NUM_THREADS=1``, numba one thread). Three clouds of ``--points`` points in the
sensor frame: a lidar-like ordered cloud (64 rings over +-30 deg, all round, 1-7 m), the same
shuffled, and a simulated clutter scan's raw returns (subsampled). For each:

* :func:`afford.sensors.clouds.range_image_from_points` (the raw grid, nearest return per raw pixel,
  the simulator's 2 x 2 mean; the coverage with the field of view inferred) against the obvious
  NumPy version side by side (``arccos`` / ``arctan2`` angles, ``floor`` to pixels,
  ``np.minimum.at`` for the nearest, a reshape-mean of the blocks, the coverage from the pixels'
  angles), which must give the same image;
* the cloud to seven predictions with coverage (``predict_image(coverage=)``) with the 0.2.0
  fixture model (20 features a behaviour) and with a model of the paper's size (n = 320 a
  behaviour, fit on random features: the union of selected features is what costs).

Medians and best of ``--repeat`` calls (ms). Then a bag (ROS 2 MCAP, by the tests' writers) of
``--messages`` such lidar clouds is streamed through the command's glue
(:func:`afford.commands.sensor_io.predict_bag`: read, decode, project, predict, one JSON line a
message): messages per second over the whole bag. The bag goes to a temporary folder
(~1.6 MB a message), removed after.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import shutil  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from afford.geometry import (  # noqa: E402
    SCANNER_TO_ROBOT,
    ScannerSpec,
    locate_points,
    pixel_tables,
    points,
)
from afford.io.models import read_model  # noqa: E402
from afford.sensors.clouds import range_image_from_points  # noqa: E402
from afford.sensors.frames import pixel_angles_deg  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPEC = ScannerSpec()


def lidar_cloud(n: int, rng: np.random.Generator) -> np.ndarray:
    """An ordered lidar-like cloud: 64 rings over +-30 deg, all round, ranges 1-7 m."""
    rings = 64
    az = np.radians(np.linspace(-180, 180, -(-n // rings), endpoint=False))
    el = np.radians(np.linspace(-30, 30, rings))
    a, e = np.meshgrid(az, el)
    r = rng.uniform(1.0, 7.0, a.shape)
    cloud = np.stack([r * np.cos(e) * np.cos(a), r * np.cos(e) * np.sin(a), r * np.sin(e)], -1)
    return cloud.reshape(-1, 3)[:n]


def simulated_cloud(n: int, rng: np.random.Generator) -> np.ndarray:
    """A clutter scene's raw scan, its returns as points in the sensor frame (n of them)."""
    from afford.sim import sample_scene
    from afford.sim.scanner import add_noise, cast_rays
    from afford.sim.world import World

    world = World(sample_scene("clutter", seed=3))
    raw = add_noise(cast_rays(world, SPEC), SPEC, np.random.default_rng(1))
    cloud = points(raw, SPEC)[raw < SPEC.max_range_m] @ SCANNER_TO_ROBOT.T
    keep = np.sort(rng.choice(len(cloud), size=min(n, len(cloud)), replace=False))
    return np.ascontiguousarray(cloud[keep])


def obvious(cloud: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The obvious NumPy version of the projection (no pose; coverage: pixels hit, and the
    pixels within the points' elevation band and azimuth range)."""
    spec = SPEC
    rows, cols = spec.raw_shape
    q = cloud @ SCANNER_TO_ROBOT  # sensor -> scanner frame
    finite = np.isfinite(q).all(axis=1) & (np.abs(q).sum(axis=1) > 0)
    q = q[finite]
    r = np.linalg.norm(q, axis=1)
    alpha = np.degrees(np.arccos(q[:, 2] / r))
    beta = np.degrees(np.arctan2(q[:, 1], q[:, 0]))
    u = (spec.alpha_span_deg - alpha) / (spec.alpha_span_deg / cols)
    w = (spec.beta_max_deg - beta) / (2 * spec.beta_max_deg / rows)
    inside = (u >= 0) & (u <= cols) & (w >= 0) & (w <= rows)
    c = np.minimum(u[inside].astype(np.int64), cols - 1)
    rr = np.minimum(w[inside].astype(np.int64), rows - 1)
    ranges = r[inside]
    raw = np.full(spec.raw_shape, spec.max_range_m)
    hit = ranges < spec.max_range_m
    np.minimum.at(raw, (rr[hit], c[hit]), ranges[hit])
    k = spec.downscale
    blocks = raw.reshape(rows // k, k, cols // k, k)
    returns = blocks < spec.max_range_m
    total = np.where(returns, blocks, 0.0).sum(axis=(1, 3))
    count = returns.sum(axis=(1, 3))
    image = np.where(count > 0, total / np.maximum(count, 1), spec.max_range_m).astype(np.float32)
    seen = np.zeros(spec.image_shape, bool)
    seen[rr // k, c // k] = True
    az, el = pixel_angles_deg(spec)
    band = (el >= el[seen].min()) & (el <= el[seen].max())
    band &= (az >= az[seen].min()) & (az <= az[seen].max())
    return image, seen | band


def locating(cloud: np.ndarray):
    """A call of the projection's first pass alone (the pixel of every point), no pose."""
    flat = np.ascontiguousarray(cloud, dtype=np.float64)
    rows = np.empty(len(flat), dtype=np.int32)
    cols = np.empty(len(flat), dtype=np.int32)
    ranges = np.empty(len(flat))
    tables = pixel_tables(SPEC, raw=True).arguments
    rotation = np.ascontiguousarray(SCANNER_TO_ROBOT.T)
    return lambda: locate_points(flat, rotation, np.zeros(3), *tables, rows, cols, ranges)


def timed(fn, repeat: int) -> tuple[float, float]:
    fn()  # warm up (numba's cache, the lookup tables)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times)) * 1e3, float(np.min(times)) * 1e3


def paper_sized_model(seed: int = 0):
    """A model with n = 320 features a behaviour, fit on random features (only its selected
    features' spread over the image matters here, not its accuracy)."""
    from afford.learning import AffordanceModel, LearningConfig

    rng = np.random.default_rng(seed)
    X = rng.random((80, 3900)).astype(np.float32)
    Y = rng.integers(0, 2, (80, 7))
    return AffordanceModel(LearningConfig(n_relevant=320, n_iterations=80)).fit(X, Y)


def bag_rate(n_messages: int, n_points: int, saved, rng: np.random.Generator) -> float:
    sys.path.insert(0, str(ROOT / "tests" / "io"))
    from _bag_writers import write_cloud_bag

    from afford.commands.sensor_io import predict_bag

    folder = Path(tempfile.mkdtemp(prefix="afford-bench-points-"))
    try:
        clouds = [lidar_cloud(n_points, rng).astype(np.float32) for _ in range(4)]
        bag = write_cloud_bag(
            folder / "run", [clouds[k % 4] for k in range(n_messages)], storage="mcap"
        )
        lines = []
        start = time.perf_counter()
        summary = predict_bag(
            saved,
            bag,
            topic=None,
            pose=None,
            intrinsics=None,
            fov=None,
            out=None,
            png=None,
            write_line=lines.append,
        )
        seconds = time.perf_counter() - start
        assert summary["n_messages"] == n_messages == len(lines)
        return n_messages / seconds
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000)
    parser.add_argument("--messages", type=int, default=300)
    parser.add_argument("--repeat", type=int, default=30)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    lidar = lidar_cloud(args.points, rng)
    clouds = {
        "lidar, ordered": lidar,
        "lidar, shuffled": lidar[rng.permutation(len(lidar))],
        "simulated raw scan": simulated_cloud(args.points, rng),
    }
    saved = read_model(ROOT / "tests" / "fixtures" / "v020" / "model20.npz")
    small = saved.model
    paper = paper_sized_model()
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    print(f"machine: {machine}, Python {platform.python_version()}; one core; ", end="")
    print(f"medians (best) of {args.repeat} calls, ms")
    print(
        f"union of selected features: fixture model {small.union_features_.size}, "
        f"paper-sized model {paper.union_features_.size}"
    )
    print()
    print(
        "| cloud (points) | afford: to range image | of which the pixel of every point | "
        "obvious NumPy | same image | afford: to 7 predictions (fixture / paper-sized model) |"
    )
    print("|---|---:|---:|---:|---|---:|")
    for name, cloud in clouds.items():
        ours = range_image_from_points(cloud)
        image, _ = obvious(cloud)
        same = np.array_equal(ours.image, image)
        t_ours = timed(lambda c=cloud: range_image_from_points(c), args.repeat)
        t_locate = timed(locating(cloud), args.repeat)
        t_obvious = timed(lambda c=cloud: obvious(c), max(3, args.repeat // 5))

        def predictions(model, c=cloud):
            p = range_image_from_points(c)
            return model.predict_image(p.image, coverage=p.coverage, return_margins=True)

        t_small = timed(lambda: predictions(small), args.repeat)
        t_paper = timed(lambda: predictions(paper), args.repeat)
        print(
            f"| {name} ({len(cloud)}) | {t_ours[0]:.2f} ({t_ours[1]:.2f}) | "
            f"{t_locate[0]:.2f} ({t_locate[1]:.2f}) | "
            f"{t_obvious[0]:.1f} ({t_obvious[1]:.1f}) | {'yes' if same else 'NO'} | "
            f"{t_small[0]:.2f} ({t_small[1]:.2f}) / {t_paper[0]:.2f} ({t_paper[1]:.2f}) |"
        )
    if args.messages:
        rate = bag_rate(args.messages, args.points, saved, rng)
        print()
        print(
            f"bag (ROS 2 MCAP) of {args.messages} lidar clouds of {args.points} points, "
            f"read + decode + project + predict (fixture model) + a JSON line: {rate:.1f} "
            "messages/s"
        )


if __name__ == "__main__":
    main()
