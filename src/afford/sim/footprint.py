"""Where scene objects stand on the floor: rotated footprints and bounding circles.

Read by the samplers (keep-clear and spacing checks), the top view and the world builder. The
functions read an object's attributes by its ``kind`` and import no scene class, so that
:mod:`afford.sim.scene` can re-export them without an import circle.

Frame (REP-103): x forward, y left, z up; metres; yaw in degrees, counter-clockwise from above.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from afford.sim.scene import SceneObject

__all__ = ["rotate", "footprint_corners", "bounding_radius", "GAP_PIECE_HALF_LENGTH_M"]

#: Half the length of the piece of an (unbounded) trench that stands for its footprint, metres.
GAP_PIECE_HALF_LENGTH_M = 1.0


def rotate(x: float, y: float, yaw_deg: float) -> tuple[float, float]:
    """``(x, y)`` rotated by ``yaw_deg`` degrees about the origin, counter-clockwise."""
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return c * x - s * y, s * x + c * y


def _half_extents(obj: SceneObject) -> tuple[float, float, float]:
    """``(half x, half y, yaw_deg)`` of the rectangle that is ``obj``'s footprint."""
    kind = obj.kind
    if kind in ("box", "hanging_box"):
        return obj.size[0] / 2, obj.size[1] / 2, obj.yaw_deg
    if kind == "sphere":
        return obj.radius, obj.radius, 0.0
    if kind == "cylinder":
        if obj.lying:
            return obj.length / 2, obj.radius, obj.axis_yaw_deg
        return obj.radius, obj.radius, 0.0
    if kind == "ramp":
        return obj.length / 2, obj.width / 2, obj.yaw_deg
    if kind == "gap":
        return obj.width / 2, GAP_PIECE_HALF_LENGTH_M, obj.yaw_deg
    if kind == "table":
        return obj.top_size[0] / 2, obj.top_size[1] / 2, obj.yaw_deg
    if kind == "chair":
        return obj.seat_size[0] / 2, obj.seat_size[1] / 2, obj.yaw_deg
    raise TypeError(f"not a scene object: {obj!r}")


def footprint_corners(obj: SceneObject) -> list[tuple[float, float]]:
    """Corners of an object's rectangular footprint on the floor (world frame, metres).

    Spheres and upright cylinders give their bounding square (unrotated); gaps, which are
    unbounded, give a 2 m-long piece of the trench centred on ``center``.

    Returns
    -------
    list of 4 (x, y) tuples
        Counter-clockwise from the (+x, +y) corner of the object's own frame.
    """
    if not hasattr(obj, "kind"):
        raise TypeError(f"not a scene object: {obj!r}")
    hx, hy, yaw = _half_extents(obj)
    cx, cy = obj.center[0], obj.center[1]
    out = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        dx, dy = rotate(sx * hx, sy * hy, yaw)
        out.append((cx + dx, cy + dy))
    return out


def bounding_radius(obj: SceneObject) -> float:
    """Radius of a circle about ``obj.center`` containing the object's footprint, metres."""
    if obj.kind == "sphere" or (obj.kind == "cylinder" and not obj.lying):
        return obj.radius
    cx, cy = obj.center[0], obj.center[1]
    return max(math.hypot(x - cx, y - cy) for x, y in footprint_corners(obj))
