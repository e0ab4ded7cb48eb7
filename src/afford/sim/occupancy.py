"""The floor a scene's static things take from the robot: an occupancy grid for shortest paths.

Read from the compiled world, not from the scene's object kinds, so that every static geom the
physics holds counts, whatever it belongs to (walls, table legs, a chair's parts, shelf boards,
posts): a geom occupies a cell when it is welded to the world (free objects, the balls and lying
cylinders the robot may push aside, do not count), its vertical extent meets the robot's height
band, and the cell's centre lies inside the convex hull of its outline seen from above. Tilted
geoms are taken by the hull of their whole outline (a little more floor than they take at the
band's height: the reference path stays a lower bound only for upright parts, which is all the
samplers build).
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from afford.control.paths import OccupancyGrid
from afford.sim.robot import RobotSpec
from afford.sim.world import World

__all__ = ["BAND_M", "goal_shortest_path_m", "static_occupancy"]

#: The robot's height band (m above the floor): a static geom that reaches into it blocks the
#: body. From just above the wheels' ground clearance to the body's 0.48 m top plus the
#: avoider's 0.05 m margin, as :class:`afford.control.corridor.CorridorConfig`.
BAND_M = (0.05, 0.53)
#: Points on a round outline (cylinders, spheres, capsules) for its hull.
ROUND_POINTS = 24


def static_occupancy(
    scene: Any,
    *,
    cell_m: float = 0.05,
    band_m: tuple[float, float] = BAND_M,
    margin_m: float = 0.5,
    robot: RobotSpec | None = None,
) -> OccupancyGrid:
    """The cells of the scene's floor that static geoms in ``band_m`` occupy.

    Parameters
    ----------
    scene : afford.sim.scene.Scene
    cell_m : float
        The grid's cell side (m).
    band_m : (low, high)
        Heights (m) a geom must reach into to block the robot.
    margin_m : float
        Floor beyond the room's walls (or, without a room, beyond every geom and the robot's
        start) the grid also covers (m).
    robot : RobotSpec, optional
        The robot the world is built with (its own geoms never count: it moves, nothing of it
        is welded to the world).
    """
    world = World(scene, robot=robot)
    model, data = world.model, world.data
    mujoco.mj_forward(model, data)
    outlines = []
    for g in range(model.ngeom):
        body = int(model.geom_bodyid[g])
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        if int(model.body_weldid[body]) != 0:
            continue  # moves: the robot's own parts, a free object the robot may push
        points = _outline(model, data, g)
        low, high = points[:, 2].min(), points[:, 2].max()
        if high < band_m[0] or low > band_m[1]:
            continue
        outlines.append(points[:, :2])
    room = getattr(scene, "room", None)
    if room is not None:
        x0, x1, y0, y1 = room.outer_bounds()
    else:
        pose = world.pose()
        every = np.concatenate([*outlines, [[pose.x, pose.y]]]) if outlines else np.zeros((1, 2))
        x0, y0 = every.min(axis=0)
        x1, y1 = every.max(axis=0)
    x0, y0, x1, y1 = x0 - margin_m, y0 - margin_m, x1 + margin_m, y1 + margin_m
    cols = int(math.ceil((x1 - x0) / cell_m))
    rows = int(math.ceil((y1 - y0) / cell_m))
    grid = OccupancyGrid(np.zeros((rows, cols), dtype=bool), (float(x0), float(y0)), cell_m)
    xs, ys = grid.centres()
    for outline in outlines:
        _fill_hull(grid.occupied, xs, ys, _hull(outline), cell_m)
    return grid


def goal_shortest_path_m(
    scene: Any, goal: tuple[float, float], robot: RobotSpec, goal_radius_m: float
) -> float | None:
    """The shortest collision-free path (m) from the scene's start to within ``goal_radius_m``
    of ``goal``, for the robot's width among the static objects (None: none exists)."""
    from afford.control.paths import shortest_path_m

    start = getattr(scene, "start", None)
    start_xy = (0.0, 0.0) if start is None else (start.x, start.y)
    return shortest_path_m(
        static_occupancy(scene, robot=robot),
        start_xy,
        goal,
        clearance_m=robot.footprint_m[1] / 2,
        goal_radius_m=goal_radius_m,
    )


def _outline(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> np.ndarray:
    """(P, 3) world points whose hull is the geom (its corners, or rings of its round ends)."""
    kind = model.geom_type[g]
    size = model.geom_size[g]
    rotation = data.geom_xmat[g].reshape(3, 3)
    centre = data.geom_xpos[g]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        local = signs * size[:3]
    elif kind in (
        mujoco.mjtGeom.mjGEOM_CYLINDER,
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        mujoco.mjtGeom.mjGEOM_SPHERE,
    ):
        radius = size[0]
        half = 0.0 if kind == mujoco.mjtGeom.mjGEOM_SPHERE else size[1]
        angles = np.linspace(0, 2 * np.pi, ROUND_POINTS, endpoint=False)
        ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
        ends = [-half, half]
        if kind != mujoco.mjtGeom.mjGEOM_CYLINDER:
            ends = [-half - radius, -half, half, half + radius]  # round caps: their extremes
        local = np.concatenate([np.column_stack([ring, np.full(len(ring), z)]) for z in ends])
    else:
        # Meshes and the rest: their bounding box in the geom's frame.
        aabb = model.geom_aabb[g]
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        local = aabb[:3] + signs * aabb[3:]
    return centre + local @ rotation.T


def _hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (counter-clockwise, (K, 2)) of 2-D points (Andrew's monotone chain)."""
    unique = np.unique(np.round(points, 9), axis=0)
    if len(unique) < 3:
        return unique

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    lower: list[np.ndarray] = []
    for p in unique:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in unique[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _fill_hull(
    occupied: np.ndarray, xs: np.ndarray, ys: np.ndarray, hull: np.ndarray, cell_m: float
) -> None:
    """Mark the cells inside ``hull`` (and, for a hull thinner than a cell, the cells it
    crosses: a thin board or pole still blocks)."""
    low, high = hull.min(axis=0) - cell_m, hull.max(axis=0) + cell_m
    window = (xs >= low[0]) & (xs <= high[0]) & (ys >= low[1]) & (ys <= high[1])
    if not window.any():
        return
    px, py = xs[window], ys[window]
    # Inside a counter-clockwise convex polygon: left of every edge, within half a cell (so
    # that a part thinner than a cell marks the cells its outline passes through).
    inside = np.ones(px.shape, dtype=bool)
    slack = cell_m / 2
    for k in range(len(hull)):
        a, b = hull[k], hull[(k + 1) % len(hull)]
        edge = b - a
        length = math.hypot(*edge)
        if length == 0:
            continue
        inside &= (edge[0] * (py - a[1]) - edge[1] * (px - a[0])) / length >= -slack
    occupied[window] |= inside
