"""Benchmark of one navigation decision as ``afford navigate`` makes it: scan, features, the
seven predictions, the failure memory, the surroundings' check of the recovery's escapes, the
choice.

Run: ``python bench/bench_navigation_decision.py [--model rooms] [--rooms 2] [--steps 30]
[--json]``

One core (``OMP_NUM_THREADS=1``, numba one thread). In ``office`` rooms (seeds 0, 1, ...) a
:class:`afford.sim.navigation.NavigationSim` is driven by the cautious controller through
:class:`afford.envs.rollout.ControllerPolicy`; each step is timed in parts, side by side on the
same scans: the scan (rays, noise, down-scaling), the policy's whole decision with the memory
and the surroundings (what ``afford navigate`` runs), and the same decision on perception alone
(``remember=False``: the model's ``predict_image`` and the controller). Prints a Markdown table of
medians and 90th percentiles (ms). The issue's target: a decision (scan, features, seven
predictions, choice) within 60 ms on one core.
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
from afford.control.policies import make_controller  # noqa: E402
from afford.envs.rollout import ControllerPolicy  # noqa: E402
from afford.envs.traverse import motion_action  # noqa: E402
from afford.io.models import load_model  # noqa: E402
from afford.sim.navigation import NavigationSim  # noqa: E402
from afford.sim.samplers import sample_scene  # noqa: E402


def _info(sim: NavigationSim, last: object) -> dict:
    pose = sim.pose()
    info = {"pose": [pose.x, pose.y, pose.z, pose.roll_deg, pose.pitch_deg, pose.yaw_deg]}
    if last is not None:
        info.update(
            success=last.success, rotate_deg=last.rotate_deg, drive_m=last.drive_m,
            reason=last.reason,
        )  # fmt: skip
    return info


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="rooms")
    parser.add_argument("--rooms", type=int, default=2)
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    model = load_model(args.model)
    parts: dict[str, list[float]] = {"scan": [], "decision": [], "perception alone": []}
    for room in range(args.rooms):
        sim = NavigationSim(sample_scene("office", seed=room), seed=room)
        full = ControllerPolicy(make_controller("cautious"), model)
        bare = ControllerPolicy(make_controller("cautious"), model, remember=False)
        full.reset(0)
        bare.reset(0)
        last = None
        for _ in range(args.steps):
            start = time.perf_counter()
            image = sim.scan()
            parts["scan"].append(time.perf_counter() - start)
            info = _info(sim, last)
            start = time.perf_counter()
            full(image, info, recovery_deg=140.0)
            parts["decision"].append(time.perf_counter() - start)
            start = time.perf_counter()
            bare(image, info, recovery_deg=140.0)
            parts["perception alone"].append(time.perf_counter() - start)
            decision = full.last["decision"]
            motion_action(decision.rotate_deg, decision.drive_m, recovery_deg=140.0)
            last = sim.execute(decision.rotate_deg, decision.drive_m)
            if sim.done:
                break
    # The first decision compiles numba's kernels: left out.
    ms = {k: 1000 * np.asarray(v[1:]) for k, v in parts.items()}
    total = ms["scan"] + ms["decision"]
    rows = {
        "scan (rays, noise, down-scaling)": ms["scan"],
        "decision: features, 7 predictions, memory, surroundings, choice": ms["decision"],
        "of it, perception alone (features, 7 predictions, choice)": ms["perception alone"],
        "**scan + decision**": total,
    }
    result = {
        "machine": platform.processor() or platform.machine(),
        "model": args.model,
        "rooms": args.rooms,
        "decisions": int(total.size),
        "median_ms": {k: float(np.median(v)) for k, v in rows.items()},
        "p90_ms": {k: float(np.percentile(v, 90)) for k, v in rows.items()},
        "versions": versions(),
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"{result['decisions']} decisions, model {args.model}, one core")
    print("| part | median (ms) | 90th percentile (ms) |")
    print("|---|---:|---:|")
    for key in rows:
        print(f"| {key} | {result['median_ms'][key]:.1f} | {result['p90_ms'][key]:.1f} |")


if __name__ == "__main__":
    main()
