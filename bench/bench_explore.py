"""Exploration speed: where an episode's time goes, and episodes/s by backend and workers.

Run: ``python bench/bench_explore.py [--episodes 48] [--profile 24] [--no-ray]``. Prints Markdown
tables (for docs/benchmarks.md, "## Exploration"):

1. a profile of the episode (scene sampling, world build + settle, ray casting, noise and
   down-scaling, the seven behaviours' physics, features, packing + writing), on one core;
2. the storage of range images: float16 against float32, bytes per episode and precision;
3. episodes/s of whole ``explore`` calls (start-up included) with 1 and 2 workers, local pool
   and Ray, on the same clutter setting, measured one after the other in this run.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _clock() -> float:
    return time.perf_counter()


def _clutter_run(n: int, params: dict, seed: int):
    """A clutter run of ``n`` episodes in one block, with the default configs."""
    from afford.data.runs import make_run_config

    return make_run_config(sampler="clutter", params=params, seed=seed, episodes=n, block_size=n)


def profile(n: int, params: dict) -> list[tuple[str, float]]:
    """Median milliseconds of each step of an episode, over ``n`` clutter episodes."""
    from afford.data import store
    from afford.data.records import EpisodeRecord, episode_seed, run_configs
    from afford.geometry import downscale
    from afford.perception import extract_features
    from afford.sim.execution import N_BEHAVIOURS, run_behaviour
    from afford.sim.samplers import sample_scene
    from afford.sim.scanner import add_noise, cast_rays
    from afford.sim.world import World

    run = _clutter_run(n, params, seed=0)
    robot, scanner, sim, feature_config = run_configs(run)
    steps: dict[str, list[float]] = {}
    records = []

    def add(name: str, start: float) -> float:
        now = _clock()
        steps.setdefault(name, []).append(1e3 * (now - start))
        return now

    for k in range(n):
        seed = episode_seed(run.seed, k)
        t = t0 = _clock()
        scene = sample_scene("clutter", seed=seed, params=params)
        t = add("sample scene", t)
        world = World(scene, robot=robot, sim=sim)
        t = add("build world (MjSpec, compile)", t)
        world.settle()
        t = add("settle", t)
        raw = cast_rays(world, scanner)
        t = add("ray casting (720 x 720)", t)
        rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
        image = downscale(add_noise(raw, scanner, rng), scanner)
        t = add("noise + 2 x 2 down-scale", t)
        success, effects = [], []
        for b in range(N_BEHAVIOURS):
            result = run_behaviour(world, b)
            success.append(result.success)
            effects.append(result.effect)
        t = add("seven behaviours (physics)", t)
        features = extract_features(image, config=feature_config, scanner=scanner)
        t = add("features", t)
        records.append(
            EpisodeRecord(
                index=k,
                episode_seed=seed,
                range_image=image,
                features=features,
                outcomes=np.array(success, dtype=np.int8),
                effects=np.array(effects, dtype=np.float32),
                scene_json=scene.to_json(),
            )
        )
        add("episode total (without writing)", t0)
    # Writing: one block of all n episodes, as a worker does, per episode; durably (fsync of
    # each file and its folder, as the workers write) and, beside it, with zarr's own store
    # (rename without fsync, as afford 0.2.0 wrote).
    import zarr

    tmp = Path(tempfile.mkdtemp(dir=Path.cwd()))  # the disk the datasets go to, not a tmpfs
    layout = store.Layout.from_record(records[0])
    for name, open_group in (
        ("pack + write, durable (per episode)", store.open_for_writing),
        ("pack + write, no fsync (0.2.0; per episode)", lambda p: zarr.open_group(p, mode="r+")),
    ):
        path = tmp / f"{len(steps)}.zarr"
        store.create_store(path, run, layout, store.make_attrs(run, layout, versions={}))
        group = open_group(str(path))
        t = _clock()
        store.write_block(group, run, store.pack_block(run, 0, records))
        steps[name] = [1e3 * (_clock() - t) / n]
    shutil.rmtree(tmp)
    # Skip the first episode's numbers (imports, JIT cache loading) where there are enough.
    return [(name, statistics.median(v[1:] if len(v) > 2 else v)) for name, v in steps.items()]


def storage(n: int, params: dict) -> list[tuple[str, str, str, str]]:
    """Bytes per episode and precision of range images stored as float16 and float32."""
    import zarr

    from afford.data.records import explore_episode
    from afford.perception import extract_features

    run = _clutter_run(n, params, seed=1)
    records = [explore_episode(k, run) for k in range(n)]
    images = np.stack([r.range_image for r in records])
    rows = []
    tmp = Path(tempfile.mkdtemp())
    bitshuffle = zarr.codecs.BloscCodec(cname="zstd", clevel=3, shuffle="bitshuffle")
    variants = [
        ("float16", "blosc zstd3 bitshuffle", bitshuffle),
        ("float32", "zstd (zarr default)", zarr.codecs.ZstdCodec(level=0)),
        ("float32", "blosc zstd3 bitshuffle (chosen)", bitshuffle),
    ]
    for dtype, name, codec in variants:
        path = tmp / f"{dtype}{len(rows)}.zarr"
        array = zarr.create_array(
            str(path),
            shape=images.shape,
            dtype=dtype,
            chunks=(16, *images.shape[1:]),
            compressors=codec,
        )
        t = _clock()
        array[:] = images.astype(dtype)
        write_ms = 1e3 * (_clock() - t) / n
        size = sum(
            f.stat().st_size for f in path.rglob("*") if f.is_file() and f.name != "zarr.json"
        )
        stored = np.asarray(array[:], dtype=np.float32)
        valid = images < 8.0
        error_mm = 1e3 * np.abs(stored - images)[valid].max()
        rows.append(
            (
                f"{dtype}, {name}",
                f"{size / n / 1e3:.0f} kB",
                f"{write_ms:.1f} ms",
                f"{error_mm:.2f} mm",
            )
        )
    # Features recomputed from the float16 images, against those of the float32 images,
    # relative to each feature's spread over the episodes.
    original = np.stack([r.features for r in records])
    again = np.stack(
        [extract_features(r.range_image.astype(np.float16).astype(np.float32)) for r in records]
    )
    spread = original.std(axis=0)
    varying = spread > 0
    relative = np.abs(again - original)[:, varying] / spread[varying]
    rows.append(
        (
            "features recomputed from float16 images: share of values that change",
            f"{100 * np.mean(again != original):.1f} %",
            "",
            "",
        )
    )
    rows.append(
        (
            "... their change / the feature's std over episodes: median, 99th pct, max",
            f"{np.median(relative):.3g}, {np.percentile(relative, 99):.3g}, {relative.max():.3g}",
            "",
            "",
        )
    )
    shutil.rmtree(tmp)
    return rows


def throughput(
    episodes: int, configs: list[tuple[str, int]]
) -> list[tuple[str, int, float, float, float | None, float]]:
    """Whole ``afford explore`` runs, each in a fresh process (start-up included).

    Returns per config: backend, workers, wall s, episodes/s, CPU s per episode (the process
    and its pool workers; None for Ray, whose workers are not our children), load average.
    """
    import json
    import resource
    import subprocess

    out = []
    tmp = Path(tempfile.mkdtemp())
    for backend, workers in configs:
        path = tmp / f"{backend}{workers}.zarr"
        load = os.getloadavg()[0]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = _clock()
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "afford.cli",
                "explore",
                "--sampler",
                "clutter",
                "--episodes",
                str(episodes),
                "--seed",
                "0",
                "--out",
                str(path),
                "--workers",
                str(workers),
                "--backend",
                backend,
                "--block-size",
                "8",
                "--json",
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        wall = _clock() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        summary = json.loads(done.stdout)
        out.append(
            (
                backend,
                workers,
                wall,
                summary["episodes_per_s"],
                None if backend == "ray" else cpu / episodes,
                load,
            )
        )
        shutil.rmtree(path)
    shutil.rmtree(tmp)
    return out


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return sys.platform


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=48, help="episodes per throughput run")
    parser.add_argument("--profile", type=int, default=24, help="episodes profiled")
    parser.add_argument("--no-ray", action="store_true")
    parser.add_argument("--only-throughput", action="store_true")
    args = parser.parse_args()
    load = os.getloadavg()
    print(
        f"Machine: {os.cpu_count()} cores ({cpu_model()}); load average before: "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}\n"
    )

    if not args.only_throughput:
        print(
            f"### Where an episode's time goes (clutter, up to 12 objects, median of "
            f"{args.profile} episodes, one core)\n"
        )
        from afford.data.backends import single_threaded

        with single_threaded():  # as in the workers: one BLAS thread
            rows = profile(args.profile, {})
        total = dict(rows)["episode total (without writing)"]
        print("| step | ms | share |\n| --- | ---: | ---: |")
        for name, ms in rows:
            share = "" if name.startswith("episode total") else f"{100 * ms / total:.0f} %"
            print(f"| {name} | {ms:.1f} | {share} |")

        print("\n### Range image storage (16 clutter episodes)\n")
        print("| dtype, compressor | per episode | write per episode | max error of a return |")
        print("| --- | ---: | ---: | ---: |")
        for row in storage(16, {}):
            print("| " + " | ".join(row) + " |")

    configs = [("local", 1), ("local", 2)]
    if not args.no_ray:
        configs += [("ray", 1), ("ray", 2)]
    print(f"\n### Throughput: {args.episodes} clutter episodes per run, whole `explore` calls\n")
    results = throughput(args.episodes, configs)
    base = results[0][2]
    print("| backend | workers | wall (s) | episodes/s | vs local x 1 | CPU s / episode | load |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for backend, workers, wall, rate, cpu, load in results:
        shown = "n/a" if cpu is None else f"{cpu:.3f}"
        print(
            f"| {backend} | {workers} | {wall:.1f} | {rate:.2f} | {base / wall:.2f} x "
            f"| {shown} | {load:.1f} |"
        )
    load = os.getloadavg()
    print(f"\nLoad average after: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
