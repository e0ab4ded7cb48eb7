"""What a navigation run achieved: distance, collisions, wrong predictions, pushes, coverage.

Definitions (docs/navigation.md):

- the *distance* is the body centre's path length over the steps that drive forward (not
  turns in place, not the recovery's back-off);
- a *collision* is an executed motion that failed in physics (blocked, tipped, fell, short of
  its target or off its line), the recovery included; split into *move failures* (behaviours
  and headings between two) and *recovery failures* (the recovery's turns and back-offs),
  each also per 100 m of distance;
- a *wrong prediction acted on* is a step on which the robot moved because its perception said
  the way was free (the model's predictions, or the avoider's free corridor) and the motion
  failed;
- a *pushed object* is a free object (ball, lying cylinder) that ended the run more than
  :data:`PUSHED_M` from where it started: moved out of the way;
- the *area covered* is the floor swept by the robot's footprint, counted on a grid of
  :data:`COVERAGE_CELL_M` cells;
- with a goal: whether it was reached, the steps it took, the *path length* (the body centre's
  whole path, back-offs and the skid of turns included) and the *SPL*, success weighted by path
  length (Anderson et al. 2018): ``reached * shortest / max(path, shortest)``, against the
  shortest collision-free path (:func:`afford.control.paths.shortest_path_m`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "COVERAGE_CELL_M",
    "PUSHED_M",
    "SUMMARY_KEYS",
    "CURVE_WINDOW_STEPS",
    "area_covered_m2",
    "failure_curve",
    "failures",
    "per_100m",
    "spl",
    "summarise",
]

#: A free object that ended this far (m, horizontally) from its start was pushed out of the way.
PUSHED_M = 0.10
#: Cell side (m) of the grid the covered area is counted on.
COVERAGE_CELL_M = 0.05

#: The numbers of :func:`summarise`, in order.
SUMMARY_KEYS = (
    "steps",
    "distance_m",
    "collisions",
    "collisions_per_100m",
    "move_failures",
    "move_failures_per_100m",
    "recovery_failures",
    "recovery_failures_per_100m",
    "wrong_predictions_acted_on",
    "nothing_afforded_steps",
    "pushed_objects",
    "area_covered_m2",
    "terminated",
    "final_pose",
    "goal",
    "goal_reached",
    "steps_to_goal",
    "path_length_m",
    "shortest_path_m",
    "spl",
)


def area_covered_m2(
    trajectories: Sequence[np.ndarray],
    footprint_m: tuple[float, float],
    *,
    cell_m: float = COVERAGE_CELL_M,
) -> float:
    """Floor area (m^2) swept by a rectangular footprint along body paths.

    Parameters
    ----------
    trajectories : sequence of (T, 3) arrays
        Body-centre x, y (m) and yaw (deg) at each control tick.
    footprint_m : (length, width)
        The robot's footprint (m), centred on the body centre.
    cell_m : float
        Grid cell side (m).
    """
    poses = [np.asarray(t, dtype=float).reshape(-1, 3) for t in trajectories if len(t)]
    if not poses:
        return 0.0
    pose = _thinned(np.concatenate(poses), cell_m / 4, 2.0)
    half_length, half_width = footprint_m[0] / 2, footprint_m[1] / 2
    # A cell counts when its centre lies inside the footprint at some pose: the cells around
    # each pose's own cell out to the footprint's half-diagonal are tested.
    reach = int(np.ceil(np.hypot(half_length, half_width) / cell_m)) + 1
    offsets = np.arange(-reach, reach + 1)
    du, dv = (a.ravel() for a in np.meshgrid(offsets, offsets))
    found = []
    for chunk in np.array_split(pose, max(1, len(pose) // 2000)):
        base_x = np.floor(chunk[:, 0:1] / cell_m)
        base_y = np.floor(chunk[:, 1:2] / cell_m)
        cx, cy = base_x + du, base_y + dv
        dx = (cx + 0.5) * cell_m - chunk[:, 0:1]
        dy = (cy + 0.5) * cell_m - chunk[:, 1:2]
        yaw = np.radians(chunk[:, 2:3])
        cos, sin = np.cos(yaw), np.sin(yaw)
        along, across = cos * dx + sin * dy, -sin * dx + cos * dy
        inside = (np.abs(along) <= half_length) & (np.abs(across) <= half_width)
        found.append(np.stack([cx[inside], cy[inside]], axis=1).astype(np.int64))
    cells = np.concatenate(found)
    return float(np.unique(cells, axis=0).shape[0] * cell_m * cell_m)


def _thinned(pose: np.ndarray, step_m: float, step_deg: float) -> np.ndarray:
    """The poses that moved ``step_m`` or turned ``step_deg`` from the last one kept (control
    ticks are ~1 cm apart: most add no cell)."""
    keep = [0]
    last = pose[0]
    for k in range(1, len(pose)):
        here = pose[k]
        turned = abs((here[2] - last[2] + 180.0) % 360.0 - 180.0)
        if turned >= step_deg or abs(here[0] - last[0]) + abs(here[1] - last[1]) >= step_m:
            keep.append(k)
            last = here
    keep.append(len(pose) - 1)
    return pose[np.unique(keep)]


def per_100m(count: int, distance_m: float) -> float | None:
    """``count`` per 100 m of ``distance_m`` (None before any distance)."""
    return None if distance_m <= 0 else 100.0 * count / distance_m


def failures(steps: Sequence[Any]) -> tuple[int, int]:
    """``(move failures, recovery failures)`` of ``steps``: the behaviours and headings that
    failed in physics, and the recovery's escapes that did."""
    moves = sum(1 for s in steps if not s.success and s.kind != "recovery")
    recoveries = sum(1 for s in steps if not s.success and s.kind == "recovery")
    return moves, recoveries


#: Steps per window of :func:`failure_curve`.
CURVE_WINDOW_STEPS = 20


def failure_curve(steps: Sequence[Any], window_steps: int = CURVE_WINDOW_STEPS) -> list[dict]:
    """Failed moves and recoveries per 100 m in successive windows of ``window_steps`` steps:
    how the run's failures evolve (with learning while driving, whether they fall).

    Returns
    -------
    list of dict
        Per window: ``first_step``, ``last_step`` (0-based, inclusive), ``distance_m``,
        ``move_failures``, ``recovery_failures``, ``move_failures_per_100m`` and
        ``recovery_failures_per_100m`` (None for a window without travel).
    """
    curve = []
    for start in range(0, len(steps), window_steps):
        window = steps[start : start + window_steps]
        distance = float(sum(s.distance_m for s in window if s.drive_m > 0))
        moves, recoveries = failures(window)
        curve.append(
            {
                "first_step": start,
                "last_step": start + len(window) - 1,
                "distance_m": distance,
                "move_failures": moves,
                "recovery_failures": recoveries,
                "move_failures_per_100m": per_100m(moves, distance),
                "recovery_failures_per_100m": per_100m(recoveries, distance),
            }
        )
    return curve


def spl(reached: bool, path_length_m: float, shortest_m: float | None) -> float | None:
    """Success weighted by path length (Anderson et al. 2018) of one run: 0 when the goal was
    not reached, else ``shortest / max(path, shortest)``; None when no shortest path is known
    (the goal cannot be reached at all)."""
    if shortest_m is None:
        return None
    if not reached:
        return 0.0
    longest = max(path_length_m, shortest_m)
    return 1.0 if longest <= 0 else float(shortest_m / longest)


def summarise(
    run: Any, *, footprint_m: tuple[float, float], shortest_path_m: float | None = None
) -> dict[str, Any]:
    """The numbers of one :class:`~afford.envs.rollout.NavigationRun` (see the module).

    Parameters
    ----------
    run : NavigationRun
    footprint_m : (length, width)
        The robot's footprint (m), for the area covered.
    shortest_path_m : float, optional
        The shortest collision-free path to the run's goal (m), for the SPL.

    Returns
    -------
    dict
        :data:`SUMMARY_KEYS`: ``steps``, ``distance_m``, ``collisions``,
        ``collisions_per_100m`` (None before any distance), ``move_failures``,
        ``recovery_failures`` and each ``..._per_100m``, ``wrong_predictions_acted_on``
        (None for a controller that does not perceive), ``nothing_afforded_steps``,
        ``pushed_objects``, ``area_covered_m2``, ``terminated``, ``final_pose``, and for a
        goal (None without one) ``goal``, ``goal_reached``, ``steps_to_goal`` (None if not
        reached), ``path_length_m``, ``shortest_path_m``, ``spl``; plus ``pushed`` (the names)
        and ``controller``, ``seed``.
    """
    steps = run.steps
    # Travel is what the forward drives covered: a turn in place shifts the body centre ~0.2 m
    # by skid steering, which would credit a robot that spins, and a back-off goes back.
    distance = float(sum(s.distance_m for s in steps if s.drive_m > 0))
    move_failures, recovery_failures = failures(steps)
    collisions = move_failures + recovery_failures
    perceives = run.controller not in ("random",)
    pushed = sorted(
        name
        for name, start in run.initial_objects.items()
        if name in run.final_objects
        and math.hypot(*(np.asarray(run.final_objects[name])[:2] - np.asarray(start)[:2]))
        > PUSHED_M
    )
    if steps:
        final_pose = list(steps[-1].end_pose)
    else:
        final_pose = None
    return {
        "controller": run.controller,
        "seed": run.seed,
        "steps": len(steps),
        "distance_m": distance,
        "collisions": collisions,
        "collisions_per_100m": per_100m(collisions, distance),
        "move_failures": move_failures,
        "move_failures_per_100m": per_100m(move_failures, distance),
        "recovery_failures": recovery_failures,
        "recovery_failures_per_100m": per_100m(recovery_failures, distance),
        # The failed moves, the controller's view (predictions, free corridors, the oracle's
        # truth) having said the way was free; the random controller sees nothing.
        "wrong_predictions_acted_on": move_failures if perceives else None,
        "nothing_afforded_steps": sum(1 for s in steps if s.kind == "recovery"),
        "pushed_objects": len(pushed),
        "pushed": pushed,
        "area_covered_m2": area_covered_m2([s.trajectory for s in steps], footprint_m),
        "terminated": bool(run.terminated),
        "final_pose": final_pose,
        "failure_curve": failure_curve(steps),
        **_goal_numbers(run, shortest_path_m),
    }


def _goal_numbers(run: Any, shortest_m: float | None) -> dict[str, Any]:
    goal = getattr(run, "goal", None)
    if goal is None:
        return dict.fromkeys(
            ("goal", "goal_reached", "steps_to_goal", "path_length_m", "shortest_path_m", "spl")
        )
    reached = bool(run.goal_reached)
    path = float(sum(s.distance_m for s in run.steps))
    return {
        "goal": [float(goal[0]), float(goal[1])],
        "goal_reached": reached,
        "steps_to_goal": len(run.steps) if reached else None,
        "path_length_m": path,
        "shortest_path_m": shortest_m,
        "spl": spl(reached, path, shortest_m),
    }
