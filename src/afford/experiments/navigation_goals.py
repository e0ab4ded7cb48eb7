"""The ``navigation`` experiment's goal runs: the controllers drive to a goal in each office room,
and through a passage that only balls block.

A room's goal is drawn from the room's seed: a floor cell where the robot's width fits
(:func:`afford.control.paths.free_space` with a 0.1 m margin), at least ``min_distance_m`` from
the start in a straight line and reachable from it (a shortest collision-free path exists among
the static things). Every controller gets the same goal in the same room. The ball passage is a
hand-made room cut by a wall of fixed boxes whose one gap two balls block, the goal beyond: the
learned robots may push through (balls are traversable: the physics says so), the obstacle
avoider, to which a ball is a wall, has no way.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "GOAL_CONTROLLERS",
    "GOAL_MIN_DISTANCE_M",
    "ball_passage",
    "draw_goal",
    "goal_table",
    "passage_table",
    "run_goal",
]

#: The controllers driven to goals (random and oracle left out: random does not steer, the
#: oracle's seven trials a step are costly and bound only the aggressive architecture).
GOAL_CONTROLLERS = ("aggressive", "cautious", "avoid")
#: A room's goal lies at least this far from the start in a straight line (m).
GOAL_MIN_DISTANCE_M = 3.0
#: The ball passage's goal (m, its room frame).
PASSAGE_GOAL = (1.8, 0.0)


def ball_passage() -> Any:
    """A 5 x 4 m room cut across by a 0.6 m high wall of fixed boxes; its one 1 m gap is blocked
    by two balls (radius 0.12 m); the robot starts 1.8 m before the wall, facing the gap."""
    from afford.sim.room import Room, Start
    from afford.sim.scene import Box, Scene, Sphere

    wall = [Box(center=(0.0, y), size=(0.2, 1.5, 0.6)) for y in (-1.25, 1.25)]
    balls = [Sphere(center=(0.0, -0.2), radius=0.12), Sphere(center=(0.05, 0.22), radius=0.12)]
    return Scene(
        objects=(*wall, *balls),
        room=Room(size_m=(5.0, 4.0)),
        start=Start(x=-1.8, y=0.0, yaw_deg=0.0),
    )


def draw_goal(
    scene: Any, seed: int, *, min_distance_m: float = GOAL_MIN_DISTANCE_M, margin_m: float = 0.1
) -> tuple[tuple[float, float], float]:
    """A reachable goal in ``scene`` drawn from ``seed``, and its shortest path (m).

    Raises
    ------
    ValueError
        When no reachable cell lies ``min_distance_m`` from the start.
    """
    from afford.control.paths import free_space, goal_path_m, path_lengths_m
    from afford.envs.traverse import GOAL_RADIUS_M
    from afford.sim.occupancy import static_occupancy
    from afford.sim.robot import RobotSpec

    robot = RobotSpec()
    clearance = robot.footprint_m[1] / 2
    grid = static_occupancy(scene, robot=robot)
    free = free_space(grid, clearance + margin_m)
    xs, ys = grid.centres()
    start = (scene.start.x, scene.start.y)
    far = free & (np.hypot(xs - start[0], ys - start[1]) >= min_distance_m)
    candidates = np.flatnonzero(far)
    rng = np.random.default_rng(seed)
    # One Dijkstra from the start serves every candidate.
    lengths = path_lengths_m(grid, start, clearance_m=clearance)
    for cell in rng.permutation(candidates)[:50]:
        goal = (float(xs.flat[cell]), float(ys.flat[cell]))
        length = goal_path_m(grid, lengths, goal, goal_radius_m=GOAL_RADIUS_M)
        if length is not None:
            return goal, length
    raise ValueError(f"no reachable goal {min_distance_m} m from the start")


def run_goal(task: tuple[int, int, str, str | None, int, Any, bool]) -> dict[str, Any]:
    """One goal run: ``(room index, room seed, controller, model file, steps, scene or None,
    keep)``; its summary (with ``keep``, the run under ``"run"``). ``scene`` None: the office
    room of ``room seed``, its goal drawn from the same seed."""
    from afford.control.policies import make_controller
    from afford.envs.metrics import summarise
    from afford.envs.rollout import ControllerPolicy, run_navigation
    from afford.envs.traverse import TraverseEnv
    from afford.io.models import load_model
    from afford.sim.robot import RobotSpec

    room, room_seed, name, model_path, steps, scene, keep = task
    if scene is None:
        # The room the plain runs drive in: TraverseEnv draws it from the reset's seed.
        probe = TraverseEnv(max_steps=1)
        probe.reset(seed=room_seed)
        scene = probe.scene
        goal, shortest = draw_goal(scene, room_seed)
    else:
        from afford.envs.traverse import GOAL_RADIUS_M
        from afford.sim.occupancy import goal_shortest_path_m

        goal = PASSAGE_GOAL
        shortest = goal_shortest_path_m(scene, goal, RobotSpec(), GOAL_RADIUS_M)
    controller = make_controller(name, seed=room_seed)
    model = None if model_path is None else load_model(model_path)
    policy = ControllerPolicy(controller, model if "prediction" in controller.needs else None)
    env = TraverseEnv(scene=scene, max_steps=steps, actions="headings", goal=goal)
    run = run_navigation(env, policy, seed=room_seed, steps=steps)
    summary = summarise(run, footprint_m=env.robot.footprint_m, shortest_path_m=shortest)
    summary["room"] = room
    if keep:
        summary["run"] = run
    return summary


def goal_table(runs: list[dict[str, Any]]) -> tuple[str, dict[str, Any]]:
    """The goal runs per controller as a markdown table, and its numbers."""
    numbers: dict[str, Any] = {}
    lines = [
        "| to a goal (per room) | " + " | ".join(GOAL_CONTROLLERS) + " |",
        "|---|" + "---:|" * len(GOAL_CONTROLLERS),
    ]
    for name in GOAL_CONTROLLERS:
        mine = [r for r in runs if r["controller"] == name]
        reached = [r for r in mine if r["goal_reached"]]
        spl = [r["spl"] for r in mine if r["spl"] is not None]
        numbers[name] = {
            "rooms": len(mine),
            "reached": len(reached),
            "spl_mean": float(np.mean(spl)) if spl else None,
            "steps_to_goal_mean": (
                float(np.mean([r["steps_to_goal"] for r in reached])) if reached else None
            ),
            "move_failures": sum(r["move_failures"] for r in mine),
            "recovery_failures": sum(r["recovery_failures"] for r in mine),
        }

    def row(label: str, fmt: Any) -> str:
        return f"| {label} | " + " | ".join(fmt(numbers[n]) for n in GOAL_CONTROLLERS) + " |"

    lines += [
        row("goals reached", lambda v: f"{v['reached']} of {v['rooms']}"),
        row("SPL (mean)", lambda v: "-" if v["spl_mean"] is None else f"{v['spl_mean']:.2f}"),
        row(
            "steps to the goal (mean of those reached)",
            lambda v: "-" if v["steps_to_goal_mean"] is None else f"{v['steps_to_goal_mean']:.1f}",
        ),
        row("failed moves (all rooms)", lambda v: str(v["move_failures"])),
        row("failed recoveries (all rooms)", lambda v: str(v["recovery_failures"])),
    ]
    return "\n".join(lines), numbers


def passage_table(runs: list[dict[str, Any]]) -> tuple[str, dict[str, Any]]:
    """The ball passage per controller: reached, steps, SPL, balls pushed."""
    numbers = {
        r["controller"]: {
            "reached": bool(r["goal_reached"]),
            "steps": r["steps"],
            "spl": r["spl"],
            "pushed_objects": r["pushed_objects"],
        }
        for r in runs
    }
    lines = [
        "| the ball passage | " + " | ".join(GOAL_CONTROLLERS) + " |",
        "|---|" + "---:|" * len(GOAL_CONTROLLERS),
        "| goal reached | "
        + " | ".join("yes" if numbers[n]["reached"] else "no" for n in GOAL_CONTROLLERS)
        + " |",
        "| steps | " + " | ".join(str(numbers[n]["steps"]) for n in GOAL_CONTROLLERS) + " |",
        "| SPL | "
        + " | ".join(
            "-" if numbers[n]["spl"] is None else f"{numbers[n]['spl']:.2f}"
            for n in GOAL_CONTROLLERS
        )
        + " |",
        "| objects pushed aside | "
        + " | ".join(str(numbers[n]["pushed_objects"]) for n in GOAL_CONTROLLERS)
        + " |",
    ]
    return "\n".join(lines), numbers
