"""Benchmark of the simulated world: one scan, one behaviour, one episode, and where time goes.

Run: ``python bench/bench_sim.py [--episodes 10] [--json]``. Prints a Markdown table (one core,
one process). The scenes are 12-object clutter scenes from the ``clutter`` sampler.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from functools import partial

import mujoco
import numpy as np

from afford import versions
from afford.geometry import ScannerSpec, downscale
from afford.sim.build import world_spec
from afford.sim.execution import run_behaviour
from afford.sim.robot import RobotSpec
from afford.sim.samplers import sample_scene
from afford.sim.scanner import (
    StaticScene,
    add_noise,
    cast_candidates,
    cast_rays,
    culled_candidates,
    floor_ranges,
)
from afford.sim.settings import SimConfig
from afford.sim.world import World


def clutter_scenes(n: int) -> list:
    scenes, seed = [], 0
    while len(scenes) < n:
        scene = sample_scene("clutter", seed=seed, params={"min_objects": 12, "max_objects": 12})
        seed += 1
        if len(scene.objects) == 12:
            scenes.append(scene)
    return scenes


def best_of(fn, repeats: int = 5) -> float:
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    spec = ScannerSpec()
    scenes = clutter_scenes(args.episodes)

    # Scan: ours (culled: only rays that could meet an object go to mj_multiRay, in a static
    # copy of the scene) against one plain mj_multiRay call over every geom of the physics
    # model, side by side on the same worlds.
    scan_ours, scan_plain, noise_t, down_t = [], [], [], []
    frozen_t, cull_t, floor_t, cast_t, cast_share = [], [], [], [], []
    for scene in scenes[:5]:
        world = World(scene)
        world.settle()
        scan_ours.append(best_of(lambda w=world: cast_rays(w, spec)))
        scan_plain.append(best_of(lambda w=world: cast_rays(w, spec, method="plain")))
        # The culled caster's parts, one by one (functools.partial binds this world's values).
        origin, rotation = world.scan_frame()
        frozen_t.append(best_of(partial(StaticScene, world)))
        frozen = StaticScene(world)
        frame = (frozen, origin, rotation, spec)
        cull_t.append(best_of(partial(culled_candidates, *frame)))
        culled = culled_candidates(*frame)
        floor_t.append(best_of(lambda f=frame, m=culled: floor_ranges(*f, m.copy())))
        mask = culled.copy()
        ranges = floor_ranges(*frame, mask)
        cast_share.append(mask.mean())
        cast_t.append(best_of(lambda f=frame, m=mask, r=ranges: cast_candidates(*f, m, r.copy())))
        raw = cast_rays(world, spec)
        rng = np.random.default_rng(0)
        noise_t.append(best_of(lambda r=raw, g=rng: add_noise(r, spec, g)))
        down_t.append(best_of(lambda r=raw: downscale(r, spec)))

    # Building the world alone: the spec composed and compiled (no MjData, no settle).
    robot, sim = RobotSpec(), SimConfig()
    build_t = [best_of(partial(lambda s: world_spec(s, robot, sim).compile(), s)) for s in scenes]

    # Episodes: build + settle, scan, the seven behaviours.
    parts = {"build_settle": [], "scan": [], "behaviours": []}
    behaviour_times, sim_seconds, steps = [], 0.0, 0
    for scene in scenes:
        start = time.perf_counter()
        world = World(scene)
        world.settle()
        parts["build_settle"].append(time.perf_counter() - start)
        start = time.perf_counter()
        downscale(add_noise(cast_rays(world, spec), spec, np.random.default_rng(0)), spec)
        parts["scan"].append(time.perf_counter() - start)
        start = time.perf_counter()
        for index in range(7):
            t0 = time.perf_counter()
            result = run_behaviour(world, index)
            behaviour_times.append(time.perf_counter() - t0)
            sim_seconds += result.effect[-1]
        parts["behaviours"].append(time.perf_counter() - start)
    steps = sim_seconds / World(scenes[0]).sim.timestep_s
    episode = np.sum([np.mean(v) for v in parts.values()])
    physics_rate = steps / np.sum(parts["behaviours"])

    # Raw physics rate of a driving robot among 12 objects, no control loop.
    world = World(scenes[0])
    world.settle()
    world.set_wheel_speeds(0.5, 0.5)
    start = time.perf_counter()
    mujoco.mj_step(world.model, world.data, nstep=1000)
    raw_rate = 1000 / (time.perf_counter() - start)

    ms = 1000.0
    rows = [
        ("scan: 720 x 720 rays, ours (culled, static copy)", np.mean(scan_ours) * ms),
        ("scan: one mj_multiRay over all geoms (plain)", np.mean(scan_plain) * ms),
        ("scan: of ours, compiling the static copy", np.mean(frozen_t) * ms),
        ("scan: of ours, culling (bounding spheres and boxes)", np.mean(cull_t) * ms),
        ("scan: of ours, the floor in closed form", np.mean(floor_t) * ms),
        (
            f"scan: of ours, mj_multiRay on the {100 * np.mean(cast_share):.0f} % of rays left "
            f"(range {100 * min(cast_share):.0f}-{100 * max(cast_share):.0f} %)",
            np.mean(cast_t) * ms,
        ),
        ("scan: range noise", np.mean(noise_t) * ms),
        ("scan: 2 x 2 down-scaling", np.mean(down_t) * ms),
        ("one behaviour (mean of 7 x episodes)", np.mean(behaviour_times) * ms),
        ("episode: build + settle", np.mean(parts["build_settle"]) * ms),
        ("episode: of build + settle, the world spec built and compiled", np.mean(build_t) * ms),
        ("episode: scan (rays + noise + down-scale)", np.mean(parts["scan"]) * ms),
        ("episode: seven behaviours", np.mean(parts["behaviours"]) * ms),
        ("episode: total", episode * ms),
    ]
    machine = f"{platform.processor() or platform.machine()}, {platform.python_version()}"
    result = {
        "machine": machine,
        "versions": versions(),
        "episodes": len(scenes),
        "rows_ms": {name: round(value, 2) for name, value in rows},
        "scan_speedup_vs_plain": float(np.mean(scan_plain) / np.mean(scan_ours)),
        "simulated_s_per_episode": sim_seconds / len(scenes),
        "physics_steps_per_s_in_behaviours": physics_rate,
        "physics_steps_per_s_raw": raw_rate,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print("| what (12-object clutter, one core) | ms |\n|---|---:|")
    for name, value in rows:
        print(f"| {name} | {value:.1f} |")
    print(
        f"\nscan, ours vs plain: {result['scan_speedup_vs_plain']:.2f} x faster; "
        f"simulated time per episode {result['simulated_s_per_episode']:.1f} s; "
        f"physics {physics_rate:.0f} steps/s in the behaviours, {raw_rate:.0f} steps/s raw."
    )


if __name__ == "__main__":
    main()
