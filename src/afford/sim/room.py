"""Rooms and start poses: the closed rectangle of walls a navigation scene sits in, and where
the robot stands in it at first.

Plain data like the object kinds (:mod:`afford.sim.objects`): frozen, keyword-only dataclasses
declared with :func:`afford.validation.frozen`, checked on construction. A
:class:`afford.sim.scene.Scene` may hold one of each (``room``, ``start``); the scene checks
that the robot and every object stand inside the room. The walls are built as four static boxes
by :func:`afford.sim.build.add_walls` and drawn by :mod:`afford.sim.plot`.

Frame (REP-103): x forward, y left, z up; metres; yaw in degrees, counter-clockwise from above.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Strict

from afford.errors import InputError
from afford.sim.footprint import rotate
from afford.sim.objects import ARENA_HALF_M, XY, Coordinate, Height, Part, Size
from afford.validation import Field, Float, frozen

__all__ = [
    "Room",
    "Start",
    "MAX_ROOM_SIDE_M",
    "ROBOT_FOOTPRINT_M",
    "WALL_NAMES",
    "robot_corners",
    "check_start_in_room",
]

#: The longest inside side of a room, metres: five times the scanner's 8 m range.
MAX_ROOM_SIDE_M = 40.0
#: The default robot's (length, width) seen from above, wheels included (conservatively: the
#: samplers' keep-clear body, 2 x 0.215 by 2 x 0.19 m), centred on its body centre.
ROBOT_FOOTPRINT_M = (0.43, 0.38)
#: The walls' geom names, in the order of :meth:`Room.walls`: +x, +y, -x, -y.
WALL_NAMES = ("wall0", "wall1", "wall2", "wall3")

#: One inside side of a room, metres.
RoomSide = Annotated[float, Strict(), Field(gt=0, le=MAX_ROOM_SIDE_M, allow_inf_nan=False)]


@frozen
class Room:
    """The inside of a closed rectangle of four walls, axis-aligned.

    Parameters
    ----------
    size_m : tuple of 2 float
        Inside extents (length along x, width along y), metres, each in (0, 40]; the walls
        stand outside this rectangle (their inner faces are its edges).
    center : tuple of 2 float
        Centre of the inside (x, y), metres.
    wall_height_m : float
        Height of the walls, metres, in (0, 5]. The default 2.0 m stands above everything the
        ``office`` sampler furnishes (the coat stand, its tallest object, reaches 1.85 m) and
        above the robot's 0.48 m and its scanner's 0.40 m: the robot cannot see or climb over
        a wall, and a scan of the room ends on its walls as in a real room.
    wall_thickness_m : float
        Thickness of each wall, metres.
    """

    size_m: tuple[RoomSide, RoomSide] = (8.0, 6.0)
    center: XY = (0.0, 0.0)
    wall_height_m: Height = 2.0
    wall_thickness_m: Size = 0.1

    def __post_init__(self) -> None:
        # The outer faces of the walls stay in the arena every object's centre lies in.
        reach = max(
            abs(self.center[axis]) + self.size_m[axis] / 2 + self.wall_thickness_m
            for axis in (0, 1)
        )
        if reach > ARENA_HALF_M:
            raise InputError(
                "size_m",
                list(self.size_m),
                f"the walls reach {reach:.4g} m from the origin; they must stay within the "
                f"{ARENA_HALF_M:g} m arena",
            )

    def bounds(self) -> tuple[float, float, float, float]:
        """The inside as ``(x_min, x_max, y_min, y_max)``, metres."""
        cx, cy = self.center
        hx, hy = self.size_m[0] / 2, self.size_m[1] / 2
        return cx - hx, cx + hx, cy - hy, cy + hy

    def outer_bounds(self) -> tuple[float, float, float, float]:
        """The outside of the walls as ``(x_min, x_max, y_min, y_max)``, metres."""
        x0, x1, y0, y1 = self.bounds()
        t = self.wall_thickness_m
        return x0 - t, x1 + t, y0 - t, y1 + t

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether ``(x, y)`` lies inside, at least ``margin`` metres from every wall."""
        x0, x1, y0, y1 = self.bounds()
        return x0 + margin <= x <= x1 - margin and y0 + margin <= y <= y1 - margin

    def walls(self) -> list[Part]:
        """The four walls as world-frame boxes named :data:`WALL_NAMES` (+x, +y, -x, -y).

        Each runs the full outer length of its side, so the corners are closed (the walls
        overlap there, which static geoms may).
        """
        cx, cy = self.center
        sx, sy = self.size_m
        t, h = self.wall_thickness_m, self.wall_height_m
        along_y = (t, sy + 2 * t, h)
        along_x = (sx + 2 * t, t, h)
        places = (
            ((cx + sx / 2 + t / 2, cy), along_y),
            ((cx, cy + sy / 2 + t / 2), along_x),
            ((cx - sx / 2 - t / 2, cy), along_y),
            ((cx, cy - sy / 2 - t / 2), along_x),
        )
        return [
            Part(name=name, center=(x, y, h / 2), size=size, yaw_deg=0.0)
            for name, ((x, y), size) in zip(WALL_NAMES, places, strict=True)
        ]


@frozen
class Start:
    """The robot's start pose: its body centre on the floor at ``(x, y)``, heading ``yaw_deg``.

    Parameters
    ----------
    x, y : float
        Body centre, metres, within the 50 m arena.
    yaw_deg : float
        Heading, degrees, counter-clockwise from +x.
    """

    x: Coordinate = 0.0
    y: Coordinate = 0.0
    yaw_deg: Float = 0.0


def robot_corners(
    start: Start, footprint: tuple[float, float] = ROBOT_FOOTPRINT_M
) -> list[tuple[float, float]]:
    """Corners of the robot's footprint ``(length, width)`` standing at ``start`` (metres)."""
    hx, hy = footprint[0] / 2, footprint[1] / 2
    out = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        dx, dy = rotate(sx * hx, sy * hy, start.yaw_deg)
        out.append((start.x + dx, start.y + dy))
    return out


def check_start_in_room(start: Start, room: Room) -> None:
    """Refuse a start pose whose robot footprint (:data:`ROBOT_FOOTPRINT_M`, turned by its yaw)
    is not clear of the room's walls.

    Raises
    ------
    InputError
        Naming ``start.x`` (or ``start.y``) when the centre lies outside the room or the
        footprint reaches past a wall across x (or y).
    """
    x0, x1, y0, y1 = room.bounds()
    for field, value, low, high in (("start.x", start.x, x0, x1), ("start.y", start.y, y0, y1)):
        axis = field[-1]
        if not low <= value <= high:
            raise InputError(
                field, value, f"must lie inside the room ({axis} in [{low:g}, {high:g}])"
            )
    corners = robot_corners(start)
    length, width = ROBOT_FOOTPRINT_M
    for k, (field, value, low, high) in enumerate(
        (("start.x", start.x, x0, x1), ("start.y", start.y, y0, y1))
    ):
        reach = [corner[k] for corner in corners]
        if min(reach) < low or max(reach) > high:
            raise InputError(
                field,
                value,
                f"the robot's {length:g} x {width:g} m footprint at yaw {start.yaw_deg:g} deg "
                f"reaches past a wall ({field[-1]} in [{low:g}, {high:g}])",
            )
