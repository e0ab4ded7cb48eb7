"""The draws of each scene sampler: objects from a NumPy ``Generator`` and the parameters.

Every draw takes its randomness from the generator it is given, in a fixed order (the scenes of
afford 0.2.0 are drawn again exactly, seed for seed), and never from global state.

Frame: the robot's body centre on the floor at the origin, facing +x (see :mod:`afford.sim.scene`);
the ``office`` room is centred on the origin and the robot starts at a drawn pose in it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np

from afford.sim.footprint import bounding_radius, footprint_corners, rotate
from afford.sim.room import Room, Start
from afford.sim.samplers.params import (
    ROBOT_RADIUS_M,
    ClutterParams,
    FurnitureParams,
    GapParams,
    HangingParams,
    OfficeAheadParams,
    OfficeParams,
    RampParams,
)
from afford.sim.scene import (
    Box,
    Chair,
    Cylinder,
    Gap,
    HangingBox,
    Ramp,
    SceneObject,
    Sphere,
    Table,
)

__all__ = [
    "DrawnRoom",
    "draw_uniform",
    "clear_of_others",
    "clutter_maker",
    "min_x",
    "lateral_offset",
    "reach_along_m",
    "draw_clutter",
    "draw_hanging",
    "draw_ramp",
    "draw_gap",
    "draw_furniture",
    "draw_office",
]


def draw_uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    """Uniform in ``(low, high]``: a size range starting at 0 never yields 0."""
    lo, hi = bounds
    return float(hi - (hi - lo) * rng.random())


def min_x(obj: SceneObject) -> float:
    """The smallest x of an object's footprint (how far ahead of the robot it begins), metres."""
    return min(x for x, _ in footprint_corners(obj))


def lateral_offset(obj: SceneObject) -> float:
    """How far aside of the robot's straight path (the line y = 0) an object's footprint
    begins: the smallest |y| of its footprint, 0 where the footprint spans the line, metres."""
    ys = [y for _, y in footprint_corners(obj)]
    return 0.0 if min(ys) <= 0.0 <= max(ys) else min(abs(y) for y in ys)


def clear_of_others(obj: SceneObject, placed: list[SceneObject], spacing: float) -> bool:
    """Whether ``obj``'s bounding circle keeps ``spacing`` metres from every placed one's."""
    r = bounding_radius(obj)
    for other in placed:
        gap = math.hypot(obj.center[0] - other.center[0], obj.center[1] - other.center[1])
        if gap < r + bounding_radius(other) + spacing:
            return False
    return True


def _count(rng: np.random.Generator, p: ClutterParams | HangingParams) -> int:
    return int(rng.integers(p.min_objects, p.max_objects, endpoint=True))


def clutter_maker(
    rng: np.random.Generator, p: ClutterParams, kind: str
) -> Callable[[tuple[float, float]], SceneObject]:
    """Draw the size (and yaw) of one clutter ``kind``; return what builds it at a centre."""
    if kind == "box":
        size = (
            draw_uniform(rng, p.box_side_range_m),
            draw_uniform(rng, p.box_side_range_m),
            draw_uniform(rng, p.box_height_range_m),
        )
        yaw = draw_uniform(rng, (-90.0, 90.0))
        return lambda c: Box(center=c, size=size, yaw_deg=yaw)
    if kind == "sphere":
        radius = draw_uniform(rng, p.sphere_radius_range_m)
        return lambda c: Sphere(center=c, radius=radius)
    if kind == "cylinder":
        radius = draw_uniform(rng, p.cylinder_radius_range_m)
        length = draw_uniform(rng, p.cylinder_height_range_m)
        return lambda c: Cylinder(center=c, radius=radius, length=length)
    radius = draw_uniform(rng, p.lying_radius_range_m)
    length = draw_uniform(rng, p.lying_length_range_m)
    yaw = draw_uniform(rng, (-90.0, 90.0))
    return lambda c: Cylinder(center=c, radius=radius, length=length, lying=True, axis_yaw_deg=yaw)


def draw_clutter(rng: np.random.Generator, p: ClutterParams) -> list[SceneObject]:
    """The objects of a ``clutter`` scene (:class:`ClutterParams`)."""
    placed: list[SceneObject] = []
    for _ in range(_count(rng, p)):
        kind = p.types[int(rng.integers(len(p.types)))]
        make = clutter_maker(rng, p, kind)
        for _try in range(p.max_tries_per_object):
            obj = make((draw_uniform(rng, p.x_range_m), draw_uniform(rng, p.y_range_m)))
            if min_x(obj) >= p.keep_clear_x_m and clear_of_others(obj, placed, p.min_spacing_m):
                placed.append(obj)
                break
    return placed


def _box_bounds(box: HangingBox) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounding box (low, high) of a yawed box, metres."""
    c, s = abs(math.cos(math.radians(box.yaw_deg))), abs(math.sin(math.radians(box.yaw_deg)))
    half = np.array(
        [
            c * box.size[0] / 2 + s * box.size[1] / 2,
            s * box.size[0] / 2 + c * box.size[1] / 2,
            box.size[2] / 2,
        ]
    )
    centre = np.asarray(box.center)
    return centre - half, centre + half


def draw_hanging(rng: np.random.Generator, p: HangingParams) -> list[SceneObject]:
    """The boxes of a ``hanging`` scene (:class:`HangingParams`)."""
    margin = p.robot_clearance_m
    robot_lo = np.array([-p.robot_half_length_m, -p.robot_half_width_m, 0.0]) - margin
    robot_hi = np.array([p.robot_half_length_m, p.robot_half_width_m, p.robot_height_m]) + margin
    placed: list[SceneObject] = []
    for _ in range(_count(rng, p)):
        size = tuple(draw_uniform(rng, p.side_range_m) for _axis in range(3))
        yaw = draw_uniform(rng, (-90.0, 90.0))
        z_lo, z_hi = p.z_range_m
        if p.above_floor:
            z_lo = max(z_lo, size[2] / 2)
            z_hi = max(z_hi, z_lo)
        for _try in range(p.max_tries_per_object):
            centre = (
                draw_uniform(rng, p.x_range_m),
                draw_uniform(rng, p.y_range_m),
                draw_uniform(rng, (z_lo, z_hi)),
            )
            box = HangingBox(center=centre, size=size, yaw_deg=yaw)
            lo, hi = _box_bounds(box)
            if np.any(hi <= robot_lo) or np.any(lo >= robot_hi):
                placed.append(box)
                break
    return placed


def draw_ramp(rng: np.random.Generator, p: RampParams) -> list[SceneObject]:
    """The one ramp of a ``ramp`` scene (:class:`RampParams`)."""
    yaw = draw_uniform(rng, p.yaw_range_deg)
    width = draw_uniform(rng, p.width_range_m)
    length = draw_uniform(rng, p.length_range_m)
    slope = draw_uniform(rng, p.slope_range_deg)
    near = draw_uniform(rng, p.near_edge_x_range_m)
    y = draw_uniform(rng, p.y_range_m)
    c, s = abs(math.cos(math.radians(yaw))), abs(math.sin(math.radians(yaw)))
    half_x = c * length / 2 + s * width / 2
    return [
        Ramp(center=(near + half_x, y), width=width, length=length, slope_deg=slope, yaw_deg=yaw)
    ]


def reach_along_m(half_length_m: float, half_width_m: float, nx: float, ny: float) -> float:
    """How far (metres) the farthest corner of a body (x in +-``half_length_m``, y in
    +-``half_width_m``) reaches from its centre along the unit direction ``(nx, ny)``: an edge
    perpendicular to it this far away just touches the body."""
    return half_length_m * abs(nx) + half_width_m * abs(ny)


def draw_gap(rng: np.random.Generator, p: GapParams) -> list[SceneObject]:
    """The one trench of a ``gap`` scene (:class:`GapParams`)."""
    yaw = draw_uniform(rng, p.yaw_range_deg)
    width = draw_uniform(rng, p.width_range_m)
    depth = draw_uniform(rng, p.depth_range_m)
    distance = draw_uniform(rng, p.distance_range_m)
    nx, ny = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    # The body's farthest corner along the trench's normal.
    body = reach_along_m(p.robot_half_length_m, p.robot_half_width_m, nx, ny)
    mid = body + distance + width / 2
    return [Gap(center=(mid * nx, mid * ny), width=width, depth=depth, yaw_deg=yaw)]


def _furniture_maker(
    rng: np.random.Generator, p: FurnitureParams, kind: str, yaw: float
) -> Callable[[tuple[float, float]], SceneObject]:
    """Draw the build of one ``kind``; return what builds it at a centre."""
    if kind == "wooden_table":
        height = draw_uniform(rng, p.wooden_height_range_m)
        top = (
            draw_uniform(rng, p.wooden_top_side_range_m),
            draw_uniform(rng, p.wooden_top_side_range_m),
        )
        return lambda c: Table(
            center=c,
            height=height,
            top_size=top,
            top_thickness=p.wooden_top_thickness_m,
            leg_thickness=p.wooden_leg_thickness_m,
            yaw_deg=yaw,
            variant="wooden",
        )
    if kind == "iron_table":
        bar = draw_uniform(rng, p.iron_bar_height_range_m)
        return lambda c: Table(
            center=c,
            height=p.iron_height_m,
            top_size=p.iron_top_size_m,
            top_thickness=p.iron_top_thickness_m,
            leg_thickness=p.iron_leg_thickness_m,
            yaw_deg=yaw,
            variant="iron",
            bar_height=bar,
            bar_thickness=p.iron_bar_thickness_m,
        )
    return lambda c: Chair(center=c, yaw_deg=yaw)


def draw_furniture(rng: np.random.Generator, p: FurnitureParams) -> list[SceneObject]:
    """The one table or chair of a ``furniture`` scene (:class:`FurnitureParams`)."""
    kind = p.types[int(rng.integers(len(p.types)))]
    yaw = draw_uniform(rng, p.yaw_range_deg)
    make = _furniture_maker(rng, p, kind, yaw)
    obj = None
    for _try in range(p.max_tries):
        obj = make((draw_uniform(rng, p.x_range_m), draw_uniform(rng, p.y_range_m)))
        if min_x(obj) >= p.keep_clear_x_m:
            return [obj]
    # No position kept the robot clear: push the last one forward until it does.
    shift = p.keep_clear_x_m - min_x(obj)
    return [make((obj.center[0] + shift, obj.center[1]))]


# -- office (paper 5.5) ---------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class DrawnRoom:
    """What a room sampler draws: the objects, the room and the robot's start pose in it."""

    objects: list[SceneObject]
    room: Room
    start: Start


#: A thing the office holds, as drawn: its footprint at a centre, for the placement checks (an
#: object, or a stand-in with ``kind``, ``center``, sizes and yaw), and its objects there.
Thing = tuple[
    Callable[[tuple[float, float]], Any], Callable[[tuple[float, float]], list[SceneObject]]
]


def _thing(make: Callable[[tuple[float, float]], SceneObject]) -> Thing:
    """A thing of one object: the object is its own footprint."""
    return make, lambda c: [make(c)]


def _table(rng: np.random.Generator, p: OfficeParams, yaw: float, prefix: str, leg: float) -> Thing:
    height = draw_uniform(rng, getattr(p, f"{prefix}_height_range_m"))
    top = (
        draw_uniform(rng, getattr(p, f"{prefix}_length_range_m")),
        draw_uniform(rng, getattr(p, f"{prefix}_width_range_m")),
    )
    return _thing(
        lambda c: Table(center=c, height=height, top_size=top, leg_thickness=leg, yaw_deg=yaw)
    )


def _shelf(rng: np.random.Generator, p: OfficeParams, yaw: float) -> Thing:
    """Bays side by side along the shelf's x (each a narrow table), boards between the legs."""
    height = draw_uniform(rng, p.shelf_height_range_m)
    bay = draw_uniform(rng, p.shelf_bay_width_range_m)
    depth = draw_uniform(rng, p.shelf_depth_range_m)
    n, leg = p.shelf_bays, p.shelf_leg_thickness_m
    boards = [
        p.shelf_lowest_board_m + k * (height - p.shelf_lowest_board_m) / p.shelf_boards
        for k in range(p.shelf_boards)
    ]
    offsets = [(k - (n - 1) / 2) * bay for k in range(n)]

    def build(c: tuple[float, float]) -> list[SceneObject]:
        out: list[SceneObject] = []
        for offset in offsets:
            dx, dy = rotate(offset, 0.0, yaw)
            centre = (c[0] + dx, c[1] + dy)
            out.append(
                Table(
                    center=centre,
                    height=height,
                    top_size=(bay, depth),
                    leg_thickness=leg,
                    yaw_deg=yaw,
                )
            )
            out.extend(
                HangingBox(center=(*centre, z), size=(bay, depth, 0.02), yaw_deg=yaw)
                for z in boards
            )
        return out

    def footprint(c: tuple[float, float]) -> Any:
        return SimpleNamespace(kind="box", center=c, size=(n * bay, depth), yaw_deg=yaw)

    return footprint, build


def _coat_hanger(rng: np.random.Generator, p: OfficeParams, yaw: float) -> Thing:
    """A thin pole on two crossed feet."""
    height = draw_uniform(rng, p.coat_hanger_height_range_m)
    radius, span = p.coat_hanger_pole_radius_m, p.coat_hanger_foot_span_m

    def build(c: tuple[float, float]) -> list[SceneObject]:
        feet = [Box(center=c, size=(span, 0.04, 0.05), yaw_deg=yaw + turn) for turn in (0, 90)]
        return [Cylinder(center=c, radius=radius, length=height), *feet]

    def footprint(c: tuple[float, float]) -> Any:
        return SimpleNamespace(kind="cylinder", center=c, radius=span / 2, lying=False)

    return footprint, build


def _office_thing(rng: np.random.Generator, p: OfficeParams, kind: str) -> Thing:
    """Draw the build and yaw of one office thing of ``kind``."""
    yaw = draw_uniform(rng, p.yaw_range_deg)
    if kind == "high_table":
        return _table(rng, p, yaw, "high_table", p.high_table_leg_thickness_m)
    if kind == "coffee_table":
        return _table(rng, p, yaw, "coffee_table", p.coffee_table_leg_thickness_m)
    if kind == "shelf":
        return _shelf(rng, p, yaw)
    if kind == "coat_hanger":
        return _coat_hanger(rng, p, yaw)
    if kind == "chair":
        return _thing(lambda c: Chair(center=c, yaw_deg=yaw))
    if kind == "box":
        size = tuple(draw_uniform(rng, p.box_side_range_m) for _side in range(2))
        height = draw_uniform(rng, p.box_height_range_m)
        return _thing(lambda c: Box(center=c, size=(*size, height), yaw_deg=yaw))
    if kind == "bin":
        radius = draw_uniform(rng, p.bin_radius_range_m)
        height = draw_uniform(rng, p.bin_height_range_m)
        return _thing(lambda c: Cylinder(center=c, radius=radius, length=height))
    if kind == "ball":
        radius = draw_uniform(rng, p.ball_radius_range_m)
        return _thing(lambda c: Sphere(center=c, radius=radius))
    radius = draw_uniform(rng, p.lying_radius_range_m)
    length = draw_uniform(rng, p.lying_length_range_m)
    return _thing(
        lambda c: Cylinder(center=c, radius=radius, length=length, lying=True, axis_yaw_deg=yaw)
    )


#: The office's things and the parameter counting each, largest first (so that the crowded
#: room still finds the large ones a place).
OFFICE_KINDS = {
    "high_table": "n_high_tables",
    "shelf": "n_shelves",
    "coffee_table": "n_coffee_tables",
    "chair": "n_chairs",
    "box": "n_boxes",
    "coat_hanger": "n_coat_hangers",
    "bin": "n_bins",
    "lying_cylinder": "n_lying_cylinders",
    "ball": "n_balls",
}


def _inside(room: Room, footprint: Any, margin: float) -> bool:
    """Whether a footprint stays ``margin`` from the walls (a lying cylinder by its bounding
    circle: its footprint's axis may be mirrored, a known bug of the footprints)."""
    if footprint.kind == "cylinder" and footprint.lying:
        r = bounding_radius(footprint)
        return room.contains(footprint.center[0], footprint.center[1], margin + r)
    return all(room.contains(x, y, margin) for x, y in footprint_corners(footprint))


def _ahead_of(rng: np.random.Generator, p: OfficeAheadParams, start: Start) -> tuple[float, float]:
    """A centre in the sector ahead of ``start`` (``OfficeAheadParams.ahead_*``), metres."""
    distance = draw_uniform(rng, p.ahead_distance_range_m)
    bearing = math.radians(
        start.yaw_deg + draw_uniform(rng, (-p.ahead_half_angle_deg, p.ahead_half_angle_deg))
    )
    return (start.x + distance * math.cos(bearing), start.y + distance * math.sin(bearing))


def draw_office(rng: np.random.Generator, p: OfficeParams) -> DrawnRoom:
    """The room, start pose and objects of an ``office`` scene (:class:`OfficeParams`)."""
    room = Room(
        size_m=p.room_size_m, wall_height_m=p.wall_height_m, wall_thickness_m=p.wall_thickness_m
    )
    x0, x1, y0, y1 = room.bounds()
    keep = p.start_wall_margin_m + ROBOT_RADIUS_M
    start = Start(
        x=draw_uniform(rng, (x0 + keep, x1 - keep)),
        y=draw_uniform(rng, (y0 + keep, y1 - keep)),
        yaw_deg=draw_uniform(rng, p.yaw_range_deg),
    )
    placed: list[Any] = []
    objects: list[SceneObject] = []
    for kind, count in OFFICE_KINDS.items():
        for _ in range(getattr(p, count)):
            footprint, build = _office_thing(rng, p, kind)
            # Only office-ahead draws the choice, so that office keeps its rooms draw for draw.
            ahead = isinstance(p, OfficeAheadParams) and bool(rng.random() < p.ahead_share)
            for attempt in range(p.max_tries_per_object):
                # An object that finds no place ahead in half its tries goes anywhere, so that
                # the room keeps its counts.
                centre = (
                    _ahead_of(rng, p, start)
                    if ahead and attempt < p.max_tries_per_object // 2
                    else (
                        draw_uniform(rng, (x0, x1)),
                        draw_uniform(rng, (y0, y1)),
                    )
                )
                here = footprint(centre)
                near = math.hypot(centre[0] - start.x, centre[1] - start.y)
                if (
                    _inside(room, here, p.wall_margin_m)
                    and near - bounding_radius(here) >= p.start_clearance_m
                    and clear_of_others(here, placed, p.min_spacing_m)
                ):
                    placed.append(here)
                    objects.extend(build(centre))
                    break
    return DrawnRoom(objects=objects, room=room, start=start)
