"""Benchmark of a sensor's own image (issue 25): a real-sized frame to seven predictions, and a
simulated scan per preset.

Run: ``python bench/bench_sensors.py [--repeat 30]``

One core (``OMP_NUM_THREADS=1``, numba one thread). For each lidar and camera preset:

* **frame -> 7 predictions**: a cloud of about 100,000 points (a simulated office scan with the
  sensor spinning all round at its real resolution: 64 beams x 1,600 columns for the 64-beam
  lidars, 16 x 6,300 for the VLP-16; for a camera, its image at 1280 x ... full resolution)
  put into the preset's own image (:func:`afford.sensors.sensor_images.sensor_image_from_points`)
  and seven predictions with coverage (``predict_image(coverage=)``) by a model of the paper's
  size (n = 320 features a behaviour, fit on random features of that sensor's layout: the
  union of selected features is what costs);
* beside it the same frame projected into the KURT3D's 360 x 360 image
  (:func:`afford.sensors.clouds.range_image_from_points`), the paper's sensor, in the same run;
* **simulated scan**: one noisy scan of the same office room
  (:func:`afford.sim.sensor_rays.scan_sensor`, a kept static copy) against the KURT3D's
  (:func:`afford.sim.scanner.scan`).

Medians (best) of ``--repeat`` calls, ms.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from afford.geometry import ScannerSpec  # noqa: E402
from afford.sensors import (  # noqa: E402
    PRESETS,
    DepthCameraSpec,
    read_sensor,
    sensor_directions,
)
from afford.sensors.clouds import range_image_from_points  # noqa: E402
from afford.sensors.sensor_images import sensor_image_from_points  # noqa: E402


def timed(fn, repeat: int) -> tuple[float, float]:
    fn()  # warm up (numba's cache, lookup tables)
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times)) * 1e3, float(np.min(times)) * 1e3


def paper_sized_model(sensor, seed: int = 0):
    """n = 320 features a behaviour over this sensor's feature layout, fit on random data."""
    from afford.learning import AffordanceModel, LearningConfig
    from afford.perception import FeatureConfig

    rng = np.random.default_rng(seed)
    X = rng.random((80, 3900)).astype(np.float32)
    Y = rng.integers(0, 2, (80, 7))
    config = FeatureConfig(image_shape=sensor.image_shape)
    return AffordanceModel(
        LearningConfig(n_relevant=320, n_iterations=80), feature_config=config, scanner=sensor
    ).fit(X, Y)


def full_frame(sensor, world, rng):
    """About 100,000 points of the office room in the sensor's frame: the lidar spun all round
    at its real resolution, the camera at its full resolution."""
    from afford.sim.sensor_rays import cast_sensor_rays

    if isinstance(sensor, DepthCameraSpec):
        scale = 100_000 / (sensor.width * sensor.height)
        k = float(np.sqrt(scale))
        spec = {**PRESETS[name_of(sensor)]}
        spec.update(
            width=round(sensor.width * k),
            height=round(sensor.height * k),
            fx=sensor.fx * k,
            fy=sensor.fy * k,
            cx=(sensor.cx + 0.5) * k - 0.5,
            cy=(sensor.cy + 0.5) * k - 0.5,
        )
    else:
        spec = {**PRESETS[name_of(sensor)], "horizontal_fov_deg": [-180, 180]}
        spec["columns"] = round(100_000 / sensor.beams)
    dense = read_sensor(spec)
    ranges = cast_sensor_rays(world, dense)
    ranges = ranges + rng.normal(0, 0.01, ranges.shape)
    cloud = sensor_directions(dense) * ranges[..., None]
    keep = ranges < dense.max_range_m
    return cloud[keep].astype(np.float32)


def name_of(sensor) -> str:
    return next(n for n in PRESETS if n != "kurt3d" and read_sensor(n) == sensor)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30)
    args = parser.parse_args()
    from afford.sim.samplers import sample_scene
    from afford.sim.scanner import StaticScene, scan
    from afford.sim.sensor_rays import scan_sensor
    from afford.sim.world import World

    rng = np.random.default_rng(0)
    world = World(sample_scene("office", seed=3))
    world.settle()
    static = StaticScene(world, closed_form_boxes=True)
    kurt = ScannerSpec()
    kurt_model = paper_sized_model(kurt)
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    print(f"machine: {machine}, Python {platform.python_version()}; one core; ", end="")
    print(f"medians (best) of {args.repeat} calls, ms")
    print(
        "| sensor | image | frame points | frame -> own image -> 7 predictions | "
        "same frame -> KURT3D image -> 7 predictions | simulated scan | KURT3D scan |"
    )
    print("|---|---|---:|---:|---:|---:|---:|")
    t_kurt_scan = timed(lambda: scan(world, kurt, rng=rng), max(3, args.repeat // 5))
    for name in PRESETS:
        if name == "kurt3d":
            continue
        sensor = read_sensor(name)
        model = paper_sized_model(sensor)
        cloud = full_frame(sensor, world, rng)

        def own(c=cloud, s=sensor, m=model):
            p = sensor_image_from_points(c, s)
            return m.predict_image(p.image, coverage=p.coverage)

        def paper(c=cloud):
            p = range_image_from_points(c, scanner=kurt)
            return kurt_model.predict_image(p.image, coverage=p.coverage)

        t_own, t_paper = timed(own, args.repeat), timed(paper, args.repeat)
        t_scan = timed(lambda s=sensor: scan_sensor(world, s, rng, static=static), args.repeat)
        rows, cols = sensor.image_shape
        print(
            f"| {name} | {rows} x {cols} | {len(cloud):,} | {t_own[0]:.2f} ({t_own[1]:.2f}) | "
            f"{t_paper[0]:.2f} ({t_paper[1]:.2f}) | {t_scan[0]:.1f} ({t_scan[1]:.1f}) | "
            f"{t_kurt_scan[0]:.1f} ({t_kurt_scan[1]:.1f}) |"
        )


if __name__ == "__main__":
    main()
