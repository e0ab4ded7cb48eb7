"""How near things stand to a behaviour's path, from a scene's geometry alone.

For *measuring* where a model errs (the ``rooms`` experiment): never a label (labels are what
the robot achieved in the physics) nor a feature (the model sees only its scan). No MuJoCo.

Every object (and every wall of a room) becomes a set of boxes standing on or above the floor
(:func:`obstacles`: tables and chairs by their parts, so that a high table's top is not an
obstacle but its legs are). A behaviour's path is what the robot's footprint sweeps: turning in
place from 0 to the behaviour's angle, then driving straight (:func:`swept_pieces`). The gap
between an obstacle and a path is the least distance between their footprints on the floor,
0 where they overlap (:func:`quad_gaps`).

Frame: the scene's world frame (metres, yaw in degrees counter-clockwise) for obstacles; the
robot's body frame (origin on the floor under the body centre, x forward, y left) for paths.
:func:`to_body` maps world points into the body frame of a scene's start pose.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from afford.behaviours import DRIVE_DISTANCE_M
from afford.sim.footprint import footprint_corners, rotate
from afford.sim.room import ROBOT_FOOTPRINT_M

__all__ = [
    "Obstacle",
    "SCANNER_FORWARD_M",
    "obstacles",
    "path_gaps",
    "quad_gaps",
    "scan_bearing_deg",
    "swept_pieces",
    "to_body",
]

#: How far ahead of the body centre the scanner's origin lies, metres (the robot's
#: ``scan_origin`` site): it sees the half-space in front of it.
SCANNER_FORWARD_M = 0.14


@dataclasses.dataclass(frozen=True)
class Obstacle:
    """One box of a scene, as its footprint on the floor and its height range.

    Attributes
    ----------
    index : int
        The scene object it belongs to (its index in ``scene.objects``), or -1 for a wall.
    part : str
        ``"object"`` for a one-box object, the part's name (``"leg0"``, ``"top"``, ...) for a
        table or chair, ``"wall0"``..``"wall3"`` for a wall.
    corners : (4, 2) float ndarray
        The footprint's corners, world frame, metres.
    z_range : tuple of 2 float
        Lowest and highest point above the floor, metres.
    """

    index: int
    part: str
    corners: np.ndarray
    z_range: tuple[float, float]


def _box_corners(center: Sequence[float], size: Sequence[float], yaw_deg: float) -> np.ndarray:
    """(4, 2) footprint corners of a box of full extents ``size`` about ``center``."""
    out = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        dx, dy = rotate(sx * size[0] / 2, sy * size[1] / 2, yaw_deg)
        out.append((center[0] + dx, center[1] + dy))
    return np.asarray(out, dtype=float)


def _object_boxes(obj: Any) -> list[tuple[str, np.ndarray, tuple[float, float]]]:
    """``(part, corners, z_range)`` of each box of one scene object (none for a ramp or a gap,
    which are ground, not obstacles)."""
    kind = obj.kind
    if kind in ("table", "chair"):
        return [
            (
                p.name,
                _box_corners(p.center, p.size, p.yaw_deg),
                (p.center[2] - p.size[2] / 2, p.center[2] + p.size[2] / 2),
            )
            for p in obj.parts()
        ]
    if kind == "box":
        z = (0.0, float(obj.size[2]))
    elif kind == "hanging_box":
        z = (obj.center[2] - obj.size[2] / 2, obj.center[2] + obj.size[2] / 2)
    elif kind == "sphere" or (kind == "cylinder" and obj.lying):
        z = (0.0, 2.0 * obj.radius)
    elif kind == "cylinder":
        z = (0.0, float(obj.length))
    else:
        return []
    return [("object", np.asarray(footprint_corners(obj), dtype=float), z)]


def obstacles(scene: Any, *, below_m: float = 0.48) -> list[Obstacle]:
    """The boxes of ``scene`` (objects by their parts, then the room's walls) whose lowest
    point is below ``below_m`` metres (default: the robot's 0.48 m height), so that only what
    the body could meet is kept.

    Parameters
    ----------
    scene : afford.sim.scene.Scene
    below_m : float
        Height, metres.

    Returns
    -------
    list of Obstacle
    """
    out = []
    for index, obj in enumerate(scene.objects):
        for part, corners, z in _object_boxes(obj):
            if z[0] < below_m:
                out.append(Obstacle(index, part, corners, (float(z[0]), float(z[1]))))
    if scene.room is not None:
        for wall in scene.room.walls():
            corners = _box_corners(wall.center, wall.size, wall.yaw_deg)
            out.append(Obstacle(-1, wall.name, corners, (0.0, float(wall.size[2]))))
    return out


def to_body(points: np.ndarray, start: Any) -> np.ndarray:
    """World points ``(..., 2)`` in the body frame of ``start`` (a :class:`~afford.sim.room.
    Start`, or None: the robot at the origin facing +x), metres."""
    points = np.asarray(points, dtype=float)
    if start is None:
        return points.copy()
    c, s = math.cos(math.radians(start.yaw_deg)), math.sin(math.radians(start.yaw_deg))
    dx, dy = points[..., 0] - start.x, points[..., 1] - start.y
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)


def swept_pieces(
    angle_deg: float,
    *,
    drive_m: float = DRIVE_DISTANCE_M,
    footprint_m: tuple[float, float] = ROBOT_FOOTPRINT_M,
    step_deg: float = 5.0,
) -> np.ndarray:
    """The area a behaviour's footprint sweeps, as rectangles in the body frame.

    The footprint turned in place at every ``step_deg`` from 0 to ``angle_deg`` (the turn),
    then one rectangle from where it stands to ``drive_m`` further along the new heading (the
    drive).

    Returns
    -------
    (k, 4, 2) float ndarray
        Corners, metres, body frame.
    """
    length, width = footprint_m
    steps = math.ceil(abs(angle_deg) / step_deg)
    turns = np.linspace(0.0, angle_deg, steps + 1)
    pieces = [_box_corners((0.0, 0.0), (length, width), float(t)) for t in turns]
    dx, dy = rotate(drive_m / 2, 0.0, angle_deg)
    pieces.append(_box_corners((dx, dy), (length + drive_m, width), angle_deg))
    return np.stack(pieces)


def _segment_distances(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """(m, k) least distance from each of the 4 corners of ``points[i]`` to each edge of
    ``quads[j]``; ``points`` (m, 4, 2), ``quads`` (k, 4, 2)."""
    a = quads[None, :, None, :, :]  # edges' starts (1, k, 1, 4, 2)
    b = np.roll(quads, -1, axis=1)[None, :, None, :, :]
    p = points[:, None, :, None, :]  # (m, 1, 4, 1, 2)
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-18), 0, 1)
    nearest = a + t[..., None] * ab
    return np.sqrt(np.sum((p - nearest) ** 2, axis=-1)).min(axis=(2, 3))


def _separated(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """(m, k) whether an edge normal of ``first[i]`` separates it from ``second[j]``."""
    edges = np.roll(first, -1, axis=1) - first  # (m, 4, 2)
    normals = np.stack([-edges[..., 1], edges[..., 0]], axis=-1)  # (m, 4, 2)
    own = np.einsum("mvd,mad->mav", first, normals)  # (m, 4 axes, 4 vertices)
    other = np.einsum("kvd,mad->mkav", second, normals)  # (m, k, 4 axes, 4 vertices)
    lo, hi = own.min(axis=-1)[:, None], own.max(axis=-1)[:, None]
    apart = (other.max(axis=-1) < lo) | (other.min(axis=-1) > hi)
    return apart.any(axis=-1)


def quad_gaps(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Least distance between convex quadrilaterals, 0 where they overlap.

    Parameters
    ----------
    first : (m, 4, 2) float
    second : (k, 4, 2) float
        Corners in order around each quadrilateral, metres.

    Returns
    -------
    (m, k) float ndarray
        Metres.
    """
    first, second = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    gaps = np.minimum(_segment_distances(first, second), _segment_distances(second, first).T)
    apart = _separated(first, second) | _separated(second, first).T
    return np.where(apart, gaps, 0.0)


def path_gaps(
    scene: Any,
    angles_deg: Sequence[float],
    *,
    below_m: float = 0.48,
    reach_m: float = 2.5,
) -> tuple[list[Obstacle], np.ndarray]:
    """Each obstacle's gap to each behaviour's path from the scene's start pose.

    Parameters
    ----------
    scene : afford.sim.scene.Scene
        Its ``start`` is the robot's pose (None: at the origin facing +x).
    angles_deg : sequence of float
        The behaviours' turns, degrees.
    below_m : float
        Only boxes whose lowest point is below this height count (:func:`obstacles`), metres.
    reach_m : float
        Obstacles whose every corner lies farther than this from the body centre are left out
        (a wall is kept whenever any of it comes within ``reach_m``), metres.

    Returns
    -------
    kept : list of Obstacle
    gaps : (len(kept), len(angles_deg)) float ndarray
        Metres, 0 where the obstacle overlaps the path.
    """
    kept, corners = [], []
    for ob in obstacles(scene, below_m=below_m):
        body = to_body(ob.corners, scene.start)
        near = quad_gaps(body[None], _box_corners((0, 0), (2 * reach_m, 2 * reach_m), 0)[None])
        if near[0, 0] == 0.0:
            kept.append(ob)
            corners.append(body)
    gaps = np.full((len(kept), len(angles_deg)), np.inf)
    if kept:
        stacked = np.stack(corners)
        for j, angle in enumerate(angles_deg):
            gaps[:, j] = quad_gaps(stacked, swept_pieces(float(angle))).min(axis=1)
    return kept, gaps


def scan_bearing_deg(corners_body: np.ndarray) -> float | None:
    """The bearing from the scanner (``SCANNER_FORWARD_M`` ahead of the body centre) of the
    nearest point of a footprint in front of it, degrees (0 ahead, positive left); None where
    the whole footprint lies behind the scanner, where the 180 deg scan does not see it.

    Parameters
    ----------
    corners_body : (4, 2) float
        The footprint's corners, body frame, metres.
    """
    poly = np.asarray(corners_body, dtype=float) - (SCANNER_FORWARD_M, 0.0)
    clipped = []
    for i in range(len(poly)):  # Sutherland-Hodgman against x >= 0
        p, q = poly[i], poly[(i + 1) % len(poly)]
        if p[0] >= 0:
            clipped.append(p)
        if (p[0] >= 0) != (q[0] >= 0):
            t = p[0] / (p[0] - q[0])
            clipped.append(p + t * (q - p))
    if not clipped:
        return None
    pts = np.asarray(clipped)
    best, best_d = pts[0], np.inf
    for i in range(len(pts)):
        a, b = pts[i], pts[(i + 1) % len(pts)]
        ab = b - a
        t = 0.0 if not ab.any() else float(np.clip(-a @ ab / (ab @ ab), 0.0, 1.0))
        point = a + t * ab
        d = float(point @ point)
        if d < best_d:
            best, best_d = point, d
    if best_d < 1e-18:
        return 0.0
    return math.degrees(math.atan2(best[1], best[0]))
