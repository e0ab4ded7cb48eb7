"""Benchmark of one navigation step (paper 5.5): scan, prediction, one motion under physics.

Run: ``python bench/bench_navigation_step.py [--steps 40] [--rooms 2] [--clutter 10]
[--episodes 40] [--json]``

One core (``OMP_NUM_THREADS=1``, numba one thread). A small model is learned first, from
``--episodes`` exploration episodes in ``clutter`` scenes (the paper's settings: n = 320, C =
250); it predicts from the scans as the navigation's does. Then in each scene kind (robot-
centred 12-object ``clutter`` scenes, ``office`` rooms; seeds 0, 1, ..., the steps shared
among them) a :class:`afford.sim.navigation.NavigationSim` runs ``--steps`` steps of the
aggressive controller: each step scans, predicts the seven affordances (``predict_image``),
decides (``afford.control``) and executes the decision. Prints a Markdown table of medians
(ms): the step's parts, where the scan's time goes, the exploration's scan path (a fresh
static copy, every object cast with ``mj_multiRay``) on the same worlds, the oracle's trial of
the seven behaviours, and ``afford/Traverse-v0``'s steps per second in the first room.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from afford import versions  # noqa: E402
from afford.control import AggressiveController, Observation  # noqa: E402
from afford.geometry import ScannerSpec, downscale  # noqa: E402
from afford.learning import AffordanceModel, LearningConfig  # noqa: E402
from afford.perception import extract_features  # noqa: E402
from afford.sim.episode import run_episode  # noqa: E402
from afford.sim.navigation import NavigationSim  # noqa: E402
from afford.sim.samplers import sample_scene  # noqa: E402
from afford.sim.scanner import (  # noqa: E402
    StaticScene,
    add_noise,
    cast_boxes,
    cast_candidates,
    cast_rays,
    culled_candidates,
    floor_ranges,
)


def timed(fn, *args, **kwargs):
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - start


def learn_model(n_episodes: int, scanner: ScannerSpec) -> tuple[AffordanceModel, float]:
    """A model from ``n_episodes`` clutter episodes (features of their scans, the outcomes)."""
    start = time.perf_counter()
    features, outcomes = [], []
    for seed in range(n_episodes):
        episode = run_episode(sample_scene("clutter", seed=seed), seed=seed, scanner=scanner)
        features.append(extract_features(episode.range_image, scanner=scanner))
        outcomes.append(episode.success.astype(np.int8))
    X, Y = np.array(features), np.array(outcomes)
    # A behaviour that never failed (or never succeeded) in so few episodes gets one flipped
    # label, so every behaviour has two classes to separate.
    for b in range(Y.shape[1]):
        if Y[:, b].min() == Y[:, b].max():
            Y[0, b] = 1 - Y[0, b]
    config = LearningConfig(n_iterations=None)
    model = AffordanceModel(config, scanner=scanner).fit(X, Y)
    return model, time.perf_counter() - start


def scenes(kind: str, count: int) -> list:
    """``count`` scenes of the kind: 12-object clutter scenes (the robot leaves their objects
    behind within a few steps, so each gets few) or office rooms."""
    if kind == "office":
        return [sample_scene("office", seed=seed) for seed in range(count)]
    params = {"min_objects": 12, "max_objects": 12}
    return [sample_scene("clutter", seed=seed, params=params) for seed in range(count)]


def scan_parts(sim: NavigationSim, static: StaticScene, spec: ScannerSpec) -> dict[str, float]:
    """The navigation scan's parts on the current pose (seconds), and the exploration's path."""
    world = sim.world
    out = {}
    _, out["update the kept copy"] = timed(static.update, world)
    origin, rotation = world.scan_frame()
    frame = (static, origin, rotation, spec)
    mask, out["cull (bounds of the cast objects)"] = timed(culled_candidates, *frame)
    ranges, out["floor in closed form"] = timed(floor_ranges, *frame, mask)
    _, out["mj_multiRay on the candidates"] = timed(cast_candidates, *frame, mask, ranges)
    out["share of rays cast with mj_multiRay"] = float(mask.mean())
    _, out["boxes in closed form"] = timed(cast_boxes, *frame, ranges)
    raw = cast_rays(world, spec, static=static)
    noisy, out["range noise"] = timed(add_noise, raw, spec, np.random.default_rng(0))
    _, out["2 x 2 down-scaling"] = timed(downscale, noisy, spec)
    _, out["exploration's scan path (fresh copy, all mj_multiRay)"] = timed(cast_rays, world, spec)
    return out


def run_kind(kind: str, model, steps: int, n_scenes: int, spec: ScannerSpec) -> dict:
    controller = AggressiveController()
    order = (
        "step: total",
        "scan (noisy, 360 x 360)",
        "features + prediction (predict_image)",
        "controller decision",
        "execute the decision under physics",
        "  of it, a behaviour that succeeded",
        "  of it, a behaviour that failed",
        "  of it, a recovery",
    )
    rows: dict[str, list[float]] = {name: [] for name in order}
    outcomes: dict[str, int] = {}

    def add(name: str, value: float) -> None:
        rows.setdefault(name, []).append(value)

    chosen = scenes(kind, n_scenes)
    for scene in chosen:
        sim = NavigationSim(scene, scanner=spec, seed=0)
        static = StaticScene(sim.world, closed_form_boxes=True)
        # Warm up: numba kernels, the robot's self-view, the model.
        model.predict_image(sim.scan())
        for k in range(max(1, steps // len(chosen))):
            step_start = time.perf_counter()
            image, t_scan = timed(sim.scan)
            (afforded, margins), t_predict = timed(model.predict_image, image, return_margins=True)
            decision, t_decide = timed(
                controller.decide, Observation(afforded=afforded, margins=margins)
            )
            outcome, t_execute = timed(sim.execute, decision.rotate_deg, decision.drive_m)
            add("step: total", time.perf_counter() - step_start)
            add("scan (noisy, 360 x 360)", t_scan)
            add("features + prediction (predict_image)", t_predict)
            add("controller decision", t_decide)
            add("execute the decision under physics", t_execute)
            what = "a recovery" if decision.kind == "recovery" else "a behaviour"
            if decision.kind != "recovery":
                what += " that " + ("succeeded" if outcome.success else "failed")
            add(f"  of it, {what}", t_execute)
            outcomes[outcome.reason] = outcomes.get(outcome.reason, 0) + 1
            if k % 4 == 0:
                for name, value in scan_parts(sim, static, spec).items():
                    add(f"scan part: {name}", value)
                _, t_oracle = timed(sim.try_behaviours)
                add("oracle: the seven behaviours tried and undone", t_oracle)
            if outcome.terminal:
                break
    env_rate = env_steps_per_s(chosen[0], steps, spec) if kind == "office" else None
    if env_rate is not None:
        rows["TraverseEnv.step (execute + scan), steps/s"] = [env_rate]
    medians = {
        name: float(np.median(values)) * (1.0 if "share" in name or "/s" in name else 1000.0)
        for name, values in rows.items()
        if values
    }
    counts = {name: len(values) for name, values in rows.items()}
    return {"medians": medians, "counts": counts, "outcomes": outcomes}


def env_steps_per_s(scene, steps: int, spec: ScannerSpec) -> float | None:
    """Steps per second of ``afford/Traverse-v0`` in ``scene``, always going forward (a step:
    execute, then scan); None where the environment is not there."""
    try:
        import gymnasium as gym

        import afford  # noqa: F401  (registers the environment)

        env = gym.make("afford/Traverse-v0")
    except Exception:  # an optional extra: without it there is nothing to time
        return None
    env.reset(seed=0, options={"scene": scene})
    env.step(3)
    start, done = time.perf_counter(), 0
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(3)
        done += 1
        if terminated or truncated:
            env.reset(seed=0, options={"scene": scene})
    return done / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=40, help="steps per scene kind")
    parser.add_argument("--rooms", type=int, default=2, help="office rooms (steps shared)")
    parser.add_argument("--clutter", type=int, default=10, help="clutter scenes (steps shared)")
    parser.add_argument("--episodes", type=int, default=40, help="episodes to learn from")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    spec = ScannerSpec()
    model, t_learn = learn_model(args.episodes, spec)
    union = int(model.union_features_.size)
    counts = {"clutter": args.clutter, "office": args.rooms}
    results = {kind: run_kind(kind, model, args.steps, counts[kind], spec) for kind in counts}
    machine = f"{platform.processor() or platform.machine()}, {platform.python_version()}"
    report = {
        "machine": machine,
        "versions": versions(),
        "model": {"episodes": args.episodes, "union_features": union, "learn_s": t_learn},
        "results": results,
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return
    names = list(dict.fromkeys(n for r in results.values() for n in r["medians"]))
    print(
        f"model: {args.episodes} clutter episodes, {union} features used of 3900 "
        f"(learned in {t_learn:.1f} s); {machine}\n"
    )
    print("| median (one core) | clutter, 12 objects (ms) | office room (ms) |\n|---|---:|---:|")
    for name in names:
        cells = []
        for kind in ("clutter", "office"):
            value = results[kind]["medians"].get(name)
            count = results[kind]["counts"].get(name, 0)
            if value is None:
                cells.append("")
            elif "share" in name:
                cells.append(f"{100 * value:.1f} %")
            elif "/s" in name:
                cells.append(f"{value:.1f}")
            else:
                cells.append(f"{value:.1f} ({count})")
        print(f"| {name} | {cells[0]} | {cells[1]} |")
    for kind in ("clutter", "office"):
        print(f"\n{kind} outcomes: {results[kind]['outcomes']}")


if __name__ == "__main__":
    main()
