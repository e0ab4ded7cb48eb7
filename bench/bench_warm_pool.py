"""A run of short sweeps on a pool started per sweep (cold) or kept warm between them.

Run: ``python bench/bench_warm_pool.py [--sweeps 12] [--scenes 16] [--workers 2] [--repeats 2]``.
An experiment runs its sweeps one after another (``bodies`` at quick scale: a dozen, most of a
few seconds); each used to start its own spawned pool, whose workers import afford and MuJoCo
before their first scene. :func:`afford.data.warm.warm_pool` keeps the pool between calls. Both
ways run here side by side, alternating, the same sweeps (ramp scenes, the three forward
behaviours and a scan each): a cold sweep is one after :func:`close_warm_pool`. The results are
checked equal. Prints a Markdown table for docs/benchmarks.md ("Warm pool").
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_explore import cpu_model  # noqa: E402


def _scenes(n: int, offset: int):
    from afford.sim.scene import Ramp, Scene

    return [
        Scene(
            objects=(
                Ramp(
                    center=(1.0, 0.0),
                    width=1.2,
                    length=0.9,
                    slope_deg=4.0 + (k + offset) % 30,
                    yaw_deg=0.0,
                ),
            )
        )
        for k in range(n)
    ]


def _run(args: argparse.Namespace, warm: bool) -> tuple[float, list[float], list]:
    from afford.data.warm import close_warm_pool
    from afford.experiments.sweeps import simulate_scenes

    close_warm_pool()
    times, results = [], []
    for s in range(args.sweeps):
        if not warm:
            close_warm_pool()
        start = time.perf_counter()
        result = simulate_scenes(
            _scenes(args.scenes, s),
            seed=0,
            label=f"bench-warm-{s}",
            behaviours=(2, 3, 4),
            workers=args.workers,
        )
        times.append(time.perf_counter() - start)
        results.append(result)
    close_warm_pool()
    return sum(times), times, results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweeps", type=int, default=12)
    parser.add_argument("--scenes", type=int, default=16)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    totals: dict[str, list[float]] = {"cold": [], "warm": []}
    per_sweep: dict[str, list[float]] = {"cold": [], "warm": []}
    reference = None
    for _ in range(args.repeats):
        for mode in ("cold", "warm"):
            total, times, results = _run(args, warm=mode == "warm")
            totals[mode].append(total)
            per_sweep[mode].extend(times)
            if reference is None:
                reference = results
            for a, b in zip(reference, results, strict=True):
                assert np.array_equal(a.success, b.success) and np.array_equal(
                    a.features, b.features
                ), "a warm pool changed a sweep's result"
    cold = statistics.median(totals["cold"])
    print(
        f"{cpu_model()}, {args.workers} workers; "
        f"{args.sweeps} sweeps of {args.scenes} ramp scenes (3 behaviours and a scan each), "
        f"{args.repeats} runs of each, alternating; the results equal\n"
    )
    print("| pool | run of sweeps (median) | per sweep (median) | ratio to cold |")
    print("|---|---:|---:|---:|")
    for mode in ("cold", "warm"):
        total = statistics.median(totals[mode])
        print(
            f"| {mode} | {total:.2f} s | {statistics.median(per_sweep[mode]):.2f} s | "
            f"{total / cold:.2f} x |"
        )


if __name__ == "__main__":
    main()
