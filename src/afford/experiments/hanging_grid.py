"""One hanging box shifted over two planes around the robot (paper Figure 6): the grids, the
actual collision boundary, the critical points along it, and the robot's outline for pictures.

A grid places one 10 cm hanging cube at every position of a plane, one scene per position, and
runs go-forward (behaviour 3: turn+0, drive 0.70 m) in each under physics; the same sweep scans
each scene, so a model's prediction on the very scene can be set beside the outcome. Two planes:

* ``top``: longitudinal x lateral (x, y), with the box's centre at the chassis' mid-height
  (``ground_clearance_m + body_height_m / 2``), a height the body always meets;
* ``side``: longitudinal x vertical (x, z) at y = 0, the box's bottom from the floor up to
  1.5 x the robot's height.

The grids are placed relative to the robot's own dimensions (its footprint, height and the drive
distance), so a taller or wider body gets a grid as fair as the default's. Positions where the
box would overlap the robot's bounding box at the start are not simulated (no scene starts with
a box inside the body); they are drawn blank.

Outcomes come from the physics only; which position is simulated is decided by the start
overlap alone, never by where the body will go.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from afford.behaviours import DRIVE_DISTANCE_M

__all__ = [
    "BOX_SIZE_M",
    "GO_FORWARD",
    "PLANES",
    "Grid",
    "boundary_points",
    "grid_sweeps",
    "box_scene",
    "overlaps_robot",
    "plane_extent",
    "grid_to_json",
    "outcomes_to_json",
    "plane_arrays",
    "plane_points",
    "sweep_robot",
    "CRITICAL_POINTS",
    "critical_lines",
    "summarise_lines",
    "draw_robot",
]

#: The go-forward behaviour (turn+0, then drive 0.70 m).
GO_FORWARD = 3
#: The box: a cube of this side (the paper's boxes are 5-20 cm; 10 cm is mid-range, and larger
#: than the 3 cm steps so that neighbouring positions overlap and the boundary has no holes).
BOX_SIZE_M = 0.10
#: The two planes of Figure 6.
PLANES = ("top", "side")
#: A box this close to the robot's bounding box at the start is not placed (the hanging
#: sampler's own clearance is 2 cm; 1 cm keeps more positions beside the body).
START_MARGIN_M = 0.01
#: How far past the end of the drive the grid extends (beyond the go-forward depth).
BEYOND_DRIVE_M = 0.25
#: How far beyond the body's side the lateral grid extends (beyond the pass-through width).
BEYOND_SIDE_M = 0.20
#: The vertical grid reaches this multiple of the robot's height (beyond the drive-under height).
HEIGHT_FACTOR = 1.5


@dataclasses.dataclass(frozen=True, kw_only=True)
class Grid:
    """One plane of box positions and what the physics (and the scans) gave at each.

    Attributes
    ----------
    plane : {"top", "side"}
    step_m : float
        Spacing of the positions, metres.
    box_size_m : float
        Side of the cube, metres.
    fixed_m : float
        The coordinate held fixed: the box centre's z (top) or y (side), metres.
    x_m : (nx,) float64
        Box centre x of each column, metres.
    v_m : (nv,) float64
        Box centre y (top) or z (side) of each row, metres.
    placed : (nv, nx) bool
        Whether the position was simulated (False: the box would overlap the robot at the
        start).
    success : (nv, nx) bool
        Go-forward succeeded in the physics (False where not placed).
    features : (n_placed, F) float32
        The scan's features at each placed position, in row-major order of ``placed``.
    """

    plane: str
    step_m: float
    box_size_m: float
    fixed_m: float
    x_m: np.ndarray
    v_m: np.ndarray
    placed: np.ndarray
    success: np.ndarray
    features: np.ndarray

    def centres(self) -> np.ndarray:
        """(n_placed, 3) float64: the box centre (x, y, z) of each placed position, metres."""
        rows, cols = np.nonzero(self.placed)
        return plane_points(self.plane, self.x_m[cols], self.v_m[rows], self.fixed_m)

    def cells(self) -> np.ndarray:
        """(n_placed, 2) int: (row, column) of each placed position."""
        return np.argwhere(self.placed)

    def spread(self, values: np.ndarray) -> np.ndarray:
        """(nv, nx) float64 of per-placed-position ``values``, NaN where not placed."""
        out = np.full(self.placed.shape, np.nan)
        out[self.placed] = np.asarray(values, dtype=np.float64)
        return out


def plane_points(plane: str, x: Any, v: Any, fixed: float) -> np.ndarray:
    """(n, 3) box centres from in-plane coordinates ``x``, ``v`` (metres) of ``plane``."""
    x = np.asarray(x, dtype=np.float64).reshape(-1)
    v = np.asarray(v, dtype=np.float64).reshape(-1)
    other = np.full(x.shape, float(fixed))
    if plane == "top":
        return np.stack([x, v, other], axis=1)
    return np.stack([x, other, v], axis=1)


def plane_extent(robot: Any, plane: str, step_m: float) -> tuple[np.ndarray, np.ndarray, float]:
    """The grid of ``plane`` for ``robot``: column x, row v (box centres) and the fixed value.

    Parameters
    ----------
    robot : RobotSpec
    plane : {"top", "side"}
    step_m : float
        Spacing, metres.

    Returns
    -------
    x_m : (nx,) float64
        From the body's rear (-length / 2) to ``BEYOND_DRIVE_M`` past the end of the drive.
    v_m : (nv,) float64
        top: y symmetric about 0 (0 included) out to the box's inner edge ``BEYOND_SIDE_M``
        beyond the body's side; side: the box centre z, from the box on the floor up to its
        bottom at ``HEIGHT_FACTOR`` x the robot's height.
    fixed_m : float
        top: the box centre's z (the chassis' mid-height); side: y = 0.
    """
    length, width = robot.footprint_m
    s = BOX_SIZE_M
    x_end = length / 2 + DRIVE_DISTANCE_M + BEYOND_DRIVE_M
    x_m = -length / 2 + step_m * np.arange(int(math.floor((x_end + length / 2) / step_m)) + 1)
    if plane == "top":
        reach = width / 2 + s / 2 + BEYOND_SIDE_M
        k = int(math.floor(reach / step_m + 1e-9))
        v_m = step_m * np.arange(-k, k + 1)
        fixed = robot.ground_clearance_m + robot.body_height_m / 2
    elif plane == "side":
        top = HEIGHT_FACTOR * robot.height_m
        v_m = s / 2 + step_m * np.arange(int(math.floor(top / step_m + 1e-9)) + 1)
        fixed = 0.0
    else:
        raise ValueError(f"plane must be one of {PLANES}, got {plane!r}")
    return x_m.astype(np.float64), v_m.astype(np.float64), float(fixed)


def overlaps_robot(robot: Any, centres: np.ndarray, size_m: float = BOX_SIZE_M) -> np.ndarray:
    """(n,) bool: a cube of side ``size_m`` at ``centres`` (n, 3) comes within
    :data:`START_MARGIN_M` of the robot's bounding box at its start pose (body centre at the
    origin: x in +-length/2, y in +-width/2, z in [0, height])."""
    length, width = robot.footprint_m
    lo = np.array([-length / 2, -width / 2, 0.0]) - START_MARGIN_M
    hi = np.array([length / 2, width / 2, robot.height_m]) + START_MARGIN_M
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    box_lo, box_hi = centres - size_m / 2, centres + size_m / 2
    return np.all((box_hi > lo) & (box_lo < hi), axis=1)


def box_scene(centre: Any, *, name: str, size_m: float = BOX_SIZE_M) -> Any:
    """A scene of one hanging cube of side ``size_m`` centred at ``centre`` (x, y, z)."""
    from afford.sim.scene import HangingBox, Scene

    x, y, z = (round(float(c), 6) for c in centre)
    return Scene(objects=(HangingBox(center=(x, y, z), size=(size_m,) * 3),), name=name)


def sweep_robot(robot: Any) -> Any:
    """``robot`` as :meth:`ExperimentContext.sweep` keys it: None for the default body, so a
    sweep of the default robot is the same cached sweep whether it was named or not."""
    from afford.sim.robot import RobotSpec

    return None if robot is None or robot == RobotSpec() else robot


def grid_sweeps(ctx: Any, *, robot: Any = None, label: str, step_m: float) -> dict[str, Grid]:
    """Both planes' grids for ``robot``, simulated and scanned through ``ctx.sweep`` (cached).

    Parameters
    ----------
    ctx : ExperimentContext
    robot : RobotSpec, optional
        The body (default robot if omitted).
    label : str
        The sweeps' name prefix (``<label>-top``, ``<label>-side``): part of the scans' noise
        seeds and of the cache key, so callers that share a label share the sweeps.
    step_m : float
        Spacing of the positions, metres (the paper: 0.03).

    Returns
    -------
    dict
        ``{"top": Grid, "side": Grid}``.
    """
    from afford.sim.robot import RobotSpec

    if not (isinstance(step_m, int | float) and 0.005 <= float(step_m) <= 0.5):
        raise ValueError(f"step_m must be in [0.005, 0.5] m, got {step_m!r}")
    step_m = float(step_m)
    body = robot if robot is not None else RobotSpec()
    grids = {}
    for plane in PLANES:
        x_m, v_m, fixed = plane_extent(body, plane, step_m)
        vv, xx = np.meshgrid(v_m, x_m, indexing="ij")
        all_centres = plane_points(plane, xx, vv, fixed)
        placed = ~overlaps_robot(body, all_centres).reshape(vv.shape)
        centres = all_centres[placed.reshape(-1)]
        scenes = [
            box_scene(c, name=f"{label} {plane} box at {c[0]:.3f} {c[1]:.3f} {c[2]:.3f}")
            for c in centres
        ]
        result = ctx.sweep(
            f"{label}-{plane}", scenes, behaviours=(GO_FORWARD,), robot=sweep_robot(robot)
        )
        success = np.zeros(placed.shape, dtype=bool)
        success[placed] = result.success[:, GO_FORWARD]
        grids[plane] = Grid(
            plane=plane,
            step_m=step_m,
            box_size_m=BOX_SIZE_M,
            fixed_m=fixed,
            x_m=x_m,
            v_m=v_m,
            placed=placed,
            success=success,
            features=result.features,
        )
    return grids


def boundary_points(grid: Grid, afforded: np.ndarray | None = None) -> np.ndarray:
    """(m, 2) in-plane points (x, v) of a grid's collision boundary, metres.

    The midpoints between neighbouring placed positions (along x or along v) of which one is
    afforded and the other not: where the outcome changes, to half a step.

    Parameters
    ----------
    grid : Grid
    afforded : (nv, nx) bool, optional
        The outcome per position (default: the physics', ``grid.success``).
    """
    ok = grid.success if afforded is None else np.asarray(afforded, dtype=bool)
    points = []
    for axis in (0, 1):
        a = [slice(None), slice(None)]
        b = [slice(None), slice(None)]
        a[axis], b[axis] = slice(None, -1), slice(1, None)
        both = grid.placed[tuple(a)] & grid.placed[tuple(b)]
        change = both & (ok[tuple(a)] != ok[tuple(b)])
        rows, cols = np.nonzero(change)
        drow, dcol = (0.5, 0.0) if axis == 0 else (0.0, 0.5)
        v = np.interp(rows + drow, np.arange(grid.v_m.size), grid.v_m)
        x = np.interp(cols + dcol, np.arange(grid.x_m.size), grid.x_m)
        points.append(np.stack([x, v], axis=1))
    return np.concatenate(points) if points else np.zeros((0, 2))


def grid_to_json(grid: Grid, predicted: np.ndarray, margins: np.ndarray) -> dict[str, Any]:
    """A grid as JSON data: its axes, and per placed position its centre, cell, the physics'
    outcome, the model's prediction and margin, with their agreement.

    Parameters
    ----------
    grid : Grid
    predicted : (n_placed,) bool
        Go-forward predicted afforded at each placed position.
    margins : (n_placed,) float
        The classifier's margins (positive: afforded).
    """
    actual = grid.success[grid.placed]
    predicted = np.asarray(predicted, dtype=bool)
    return {
        "plane": grid.plane,
        "fixed": {"z_m" if grid.plane == "top" else "y_m": grid.fixed_m},
        "step_m": grid.step_m,
        "box_size_m": grid.box_size_m,
        "x_m": grid.x_m.round(6).tolist(),
        ("y_m" if grid.plane == "top" else "z_m"): grid.v_m.round(6).tolist(),
        "n_positions": int(grid.placed.size),
        "n_placed": int(actual.size),
        "n_actual_fail": int(np.sum(~actual)),
        "n_predicted_fail": int(np.sum(~predicted)),
        "agreement": float(np.mean(actual == predicted)) if actual.size else None,
        "false_afforded": int(np.sum(predicted & ~actual)),
        "false_blocked": int(np.sum(~predicted & actual)),
        "positions": grid.centres().round(6).tolist(),
        "cells": grid.cells().tolist(),
        "success": actual.tolist(),
        "predicted": predicted.tolist(),
        "margin": np.asarray(margins, dtype=np.float64).round(6).tolist(),
    }


def outcomes_to_json(grid: Grid) -> dict[str, Any]:
    """A grid's physics alone as JSON data (what a picture of its boundary needs): its axes,
    and per placed position its cell and go-forward's outcome, keyed as :func:`grid_to_json`.

    The axes keep every bit (JSON round-trips a float exactly): the boundary's contour drawn
    from axes rounded to 6 decimals moves some antialiased pixels, so a picture re-drawn from
    the results would differ from the one drawn from the grid.
    """
    return {
        "plane": grid.plane,
        "fixed": {"z_m" if grid.plane == "top" else "y_m": grid.fixed_m},
        "step_m": grid.step_m,
        "box_size_m": grid.box_size_m,
        "x_m": grid.x_m.tolist(),
        ("y_m" if grid.plane == "top" else "z_m"): grid.v_m.tolist(),
        "cells": grid.cells().tolist(),
        "success": grid.success[grid.placed].tolist(),
    }


def plane_arrays(grid: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Column x, row v, and the (nv, nx) actual and predicted outcomes (NaN: not placed, and
    every predicted one NaN when the grid holds no ``predicted``) of :func:`grid_to_json`'s or
    :func:`outcomes_to_json`'s data."""
    x = np.asarray(grid["x_m"])
    v = np.asarray(grid["y_m" if grid["plane"] == "top" else "z_m"])
    actual = np.full((v.size, x.size), np.nan)
    predicted = np.full((v.size, x.size), np.nan)
    cells = np.asarray(grid["cells"], dtype=int).reshape(-1, 2)
    actual[cells[:, 0], cells[:, 1]] = np.asarray(grid["success"], dtype=float)
    if "predicted" in grid:
        predicted[cells[:, 0], cells[:, 1]] = np.asarray(grid["predicted"], dtype=float)
    return x, v, actual, predicted


# -- critical points ------------------------------------------------------------------------

#: The critical points of Figure 6: name, the grid it is read from, and the body dimension it
#: scales with (as text).
CRITICAL_POINTS = (
    ("drive_under_height", "side", "robot.height_m (top of the scanner housing)"),
    ("pass_through_half_width", "top", "robot.footprint_m[1] / 2 (half the overall width)"),
    ("go_forward_depth", "side", "drive distance 0.70 m + robot.footprint_m[0] / 2 (its nose)"),
)


def body_dimension(robot: Any, name: str) -> float:
    """The body dimension (metres) that the critical point ``name`` scales with."""
    length, width = robot.footprint_m
    if name == "drive_under_height":
        return float(robot.height_m)
    if name == "pass_through_half_width":
        return float(width / 2)
    if name == "go_forward_depth":
        return float(DRIVE_DISTANCE_M + length / 2)
    raise ValueError(f"unknown critical point {name!r}")


def after_last_fail(coords: np.ndarray, ok: np.ndarray) -> float | None:
    """Along a line (``coords`` ascending, away from the body), the coordinate of the first
    position past the last one not afforded: from there on the behaviour is afforded at every
    position of the line. ``coords[0]`` when it is afforded everywhere; None when the farthest
    position is not afforded (the boundary lies beyond the grid)."""
    ok = np.asarray(ok, dtype=bool)
    if ok.size == 0 or not ok[-1]:
        return None
    fails = np.flatnonzero(~ok)
    return round(float(coords[0] if fails.size == 0 else coords[fails[-1] + 1]), 6)


def last_fail(coords: np.ndarray, ok: np.ndarray) -> float | None:
    """Along a line (``coords`` ascending), the coordinate of the farthest position not
    afforded; None when every position is afforded."""
    fails = np.flatnonzero(~np.asarray(ok, dtype=bool))
    return None if fails.size == 0 else round(float(coords[fails[-1]]), 6)


def critical_lines(
    grids: dict[str, Grid], afforded: dict[str, np.ndarray]
) -> dict[str, list[dict[str, Any]]]:
    """Per critical point, its value along every grid line the physics' boundary crosses.

    The lines are chosen by the physics alone (those with at least one position where
    go-forward fails), and the same lines are read for the prediction:

    * ``drive_under_height``: each column (x) of the side grid; the value is the lowest box
      bottom from which go-forward is afforded at every higher position of the column;
    * ``pass_through_half_width``: each column (x) of the top grid, each side (left, right)
      separately; the value is the smallest |y| of the box's inner edge from which go-forward
      is afforded at every position farther out;
    * ``go_forward_depth``: each row (box height) of the side grid; the value is the x of the
      box's near face at the farthest position where go-forward is not afforded.

    Parameters
    ----------
    grids : dict
        ``{"top": Grid, "side": Grid}``.
    afforded : dict
        ``{"top": (nv, nx) bool, "side": (nv, nx) bool}``: the prediction per position.

    Returns
    -------
    dict
        Per critical point a list of ``{"line", "at_m", "actual_m", "predicted_m"}``.
    """
    side, top = grids["side"], grids["top"]
    half = BOX_SIZE_M / 2
    out: dict[str, list[dict[str, Any]]] = {name: [] for name, _, _ in CRITICAL_POINTS}
    for j, x in enumerate(side.x_m):
        keep = side.placed[:, j]
        if np.all(side.success[keep, j]):
            continue
        bottoms = side.v_m[keep] - half
        out["drive_under_height"].append(
            {
                "line": "x",
                "at_m": round(float(x), 6),
                "actual_m": after_last_fail(bottoms, side.success[keep, j]),
                "predicted_m": after_last_fail(bottoms, afforded["side"][keep, j]),
            }
        )
    for j, x in enumerate(top.x_m):
        for sign, name in ((1.0, "left"), (-1.0, "right")):
            keep = top.placed[:, j] & (sign * top.v_m > 0)
            order = np.argsort(sign * top.v_m[keep])
            ok = top.success[keep, j][order]
            if np.all(ok):
                continue
            inner = (sign * top.v_m[keep])[order] - half
            out["pass_through_half_width"].append(
                {
                    "line": f"x {name}",
                    "at_m": round(float(x), 6),
                    "actual_m": after_last_fail(inner, ok),
                    "predicted_m": after_last_fail(inner, afforded["top"][keep, j][order]),
                }
            )
    for i, z in enumerate(side.v_m):
        keep = side.placed[i, :]
        if np.all(side.success[i, keep]):
            continue
        near = side.x_m[keep] - half
        out["go_forward_depth"].append(
            {
                "line": "z",
                "at_m": round(float(z - half), 6),
                "actual_m": last_fail(near, side.success[i, keep]),
                "predicted_m": last_fail(near, afforded["side"][i, keep]),
            }
        )
    return out


def summarise_lines(lines: list[dict[str, Any]], key: str) -> dict[str, Any]:
    """The median over lines of ``key`` (``"actual_m"`` or ``"predicted_m"``), the value that
    holds for every line (their maximum; None if one line has none) and the count without one."""
    values = [row[key] for row in lines if row[key] is not None]
    missing = len(lines) - len(values)
    return {
        "median": float(np.median(values)) if values else None,
        "all": float(max(values)) if values and not missing else None,
        "min": float(min(values)) if values else None,
        "n_undefined": missing,
    }


# -- the robot's outline ----------------------------------------------------------------------


def draw_robot(ax: Any, robot: Any, plane: str, *, dx: float = 0.0, **style: Any) -> None:
    """Draw the robot's outline on ``ax``: chassis, wheels and scanner housing.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    robot : RobotSpec
    plane : {"top", "side"}
        Seen from above (x, y) or from the side (x, z).
    dx : float
        Shift along x, metres (e.g. the drive distance: where go-forward ends).
    **style
        Patch style (default: black lines, no fill).
    """
    from matplotlib import patches

    style = {"fill": False, "edgecolor": "k", "linewidth": 1.0, **style}
    bl, bw, bh = robot.body_length_m, robot.body_width_m, robot.body_height_m
    hx, hy, hz = robot.scanner_housing_size_m
    r, ww = robot.wheel_radius_m, robot.wheel_width_m
    base = robot.ground_clearance_m
    if plane == "top":
        ax.add_patch(patches.Rectangle((dx - bl / 2, -bw / 2), bl, bw, **style))
        for wx in robot.wheel_x_m:
            for wy in (robot.track_m / 2, -robot.track_m / 2):
                ax.add_patch(patches.Rectangle((dx + wx - r, wy - ww / 2), 2 * r, ww, **style))
        sx = dx + robot.scanner_forward_m
        ax.add_patch(patches.Rectangle((sx - hx / 2, -hy / 2), hx, hy, **style))
    else:
        ax.add_patch(patches.Rectangle((dx - bl / 2, base), bl, bh, **style))
        for wx in robot.wheel_x_m:
            ax.add_patch(patches.Circle((dx + wx, r), r, **style))
        sx = dx + robot.scanner_forward_m
        ax.add_patch(patches.Rectangle((sx - hx / 2, base + bh), hx, hz, **style))
