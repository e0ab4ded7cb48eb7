"""Experiment sweeps: where a sweep trial's time goes, and sweep throughput by workers.

Run: ``python bench/bench_sweeps.py [--trials 24]``. Prints Markdown tables (for
docs/benchmarks.md, "## Experiment sweeps"):

1. per scene family of the experiments (a hanging box, a ramp, a gap), the median milliseconds
   of each step of one sweep trial on one core: building the world from its MjSpec and
   compiling it, settling, the scan (ray casting with its static copy, noise, down-scaling), the
   3900 features, one behaviour (go forward) under physics. The first two are what "reuse one
   compiled world per scene family" could save;
2. trials/s of :func:`afford.experiments.sweeps.simulate_scenes` (all seven behaviours and a scan
   per scene) with 1 and 2 worker processes, one after the other in this run, start-up included.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def _families(n: int):
    from afford.sim.scene import Gap, HangingBox, Ramp, Scene

    return {
        "hanging box": [
            Scene(objects=(HangingBox(center=(0.4 + 0.03 * k, 0.0, 0.3), size=(0.1, 0.1, 0.1)),))
            for k in range(n)
        ],
        "ramp": [
            Scene(
                objects=(
                    Ramp(center=(1.0, 0.0), width=1.2, length=0.9, slope_deg=1 + k, yaw_deg=0.0),
                )
            )
            for k in range(n)
        ],
        "gap": [
            Scene(objects=(Gap(center=(0.6, 0.0), width=0.05 + 0.01 * k, depth=0.3, yaw_deg=0.0),))
            for k in range(n)
        ],
    }


def profile(n: int) -> list[tuple[str, list[float]]]:
    """Median ms of each step of a trial, per family."""
    from afford.data.backends import limit_threads
    from afford.geometry import ScannerSpec, downscale
    from afford.perception import extract_features
    from afford.sim.execution import run_behaviour
    from afford.sim.scanner import add_noise, cast_rays
    from afford.sim.world import World

    limit_threads()
    spec = ScannerSpec()
    rows = []
    for family, scenes in _families(n).items():
        steps: list[list[float]] = [[] for _ in range(5)]
        for k, scene in enumerate(scenes):
            t0 = time.perf_counter()
            world = World(scene)
            t1 = time.perf_counter()
            world.settle()
            t2 = time.perf_counter()
            raw = cast_rays(world, spec)
            image = downscale(add_noise(raw, spec, np.random.default_rng(k)), spec)
            t3 = time.perf_counter()
            extract_features(image)
            t4 = time.perf_counter()
            run_behaviour(world, 3)
            t5 = time.perf_counter()
            if k:  # the first trial pays the imports and numba's compilation
                for i, (a, b) in enumerate(((t0, t1), (t1, t2), (t2, t3), (t3, t4), (t4, t5))):
                    steps[i].append(1000 * (b - a))
        rows.append((family, [statistics.median(s) for s in steps]))
    return rows


def throughput(n: int) -> list[tuple[int, float]]:
    """Trials/s of simulate_scenes over ``n`` ramp scenes, by workers."""
    from afford.experiments.sweeps import simulate_scenes

    scenes = _families(n)["ramp"]
    out = []
    for workers in (1, 2):
        t0 = time.perf_counter()
        simulate_scenes(scenes, seed=0, label="bench", workers=workers)
        out.append((workers, n / (time.perf_counter() - t0)))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=24)
    args = parser.parse_args()
    names = ["build + compile", "settle", "scan", "features", "go forward"]
    print("| family | " + " | ".join(names) + " | build + settle share |")
    print("|---|" + "---:|" * (len(names) + 1))
    for family, medians in profile(args.trials):
        share = (medians[0] + medians[1]) / sum(medians)
        cells = " | ".join(f"{m:.1f} ms" for m in medians)
        print(f"| {family} | {cells} | {100 * share:.0f} % |")
    print()
    print("| workers | scenes/s (7 behaviours + scan each) |")
    print("|---:|---:|")
    for workers, rate in throughput(2 * args.trials):
        print(f"| {workers} | {rate:.2f} |")


if __name__ == "__main__":
    main()
