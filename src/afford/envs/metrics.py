"""What a navigation run achieved: distance, collisions, wrong predictions, pushes, coverage.

Definitions (docs/navigation.md):

- the *distance* is the body centre's path length over the steps that drive (not turns in place);
- a *collision* is an executed motion that failed in physics (blocked, tipped, fell, short of
  its target or off its line), the recovery turn included;
- a *wrong prediction acted on* is a step on which the robot moved because its perception said
  the way was free (the model's predictions, or the avoider's free corridor) and the motion
  failed;
- a *pushed object* is a free object (ball, lying cylinder) that ended the run more than
  :data:`PUSHED_M` from where it started: moved out of the way;
- the *area covered* is the floor swept by the robot's footprint, counted on a grid of
  :data:`COVERAGE_CELL_M` cells.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["COVERAGE_CELL_M", "PUSHED_M", "area_covered_m2", "summarise", "SUMMARY_KEYS"]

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
    "wrong_predictions_acted_on",
    "nothing_afforded_steps",
    "pushed_objects",
    "area_covered_m2",
    "terminated",
    "final_pose",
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


def summarise(run: Any, *, footprint_m: tuple[float, float]) -> dict[str, Any]:
    """The numbers of one :class:`~afford.envs.rollout.NavigationRun` (see the module).

    Returns
    -------
    dict
        :data:`SUMMARY_KEYS`: ``steps``, ``distance_m``, ``collisions``,
        ``collisions_per_100m`` (None before any distance), ``wrong_predictions_acted_on``
        (None for a controller that does not perceive), ``nothing_afforded_steps``,
        ``pushed_objects``, ``area_covered_m2``, ``terminated``, ``final_pose``; plus
        ``pushed`` (the names) and ``controller``, ``seed``.
    """
    steps = run.steps
    # Travel is what the driving motions covered: a turn in place shifts the body centre ~0.2 m
    # by skid steering, which would credit a robot that spins.
    distance = float(sum(s.distance_m for s in steps if s.drive_m > 0))
    collisions = sum(1 for s in steps if not s.success)
    perceives = run.controller not in ("random",)
    # Moves the controller chose because its view (predictions, free corridors, the oracle's
    # truth) said the way was free, and that failed; the random controller sees nothing.
    wrong = sum(1 for s in steps if not s.success and s.kind != "recovery")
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
        "collisions_per_100m": None if distance <= 0 else 100.0 * collisions / distance,
        "wrong_predictions_acted_on": wrong if perceives else None,
        "nothing_afforded_steps": sum(1 for s in steps if s.kind == "recovery"),
        "pushed_objects": len(pushed),
        "pushed": pushed,
        "area_covered_m2": area_covered_m2([s.trajectory for s in steps], footprint_m),
        "terminated": bool(run.terminated),
        "final_pose": final_pose,
    }
