"""The draws of each scene sampler: objects from a NumPy ``Generator`` and the parameters.

Every draw takes its randomness from the generator it is given, in a fixed order (the scenes of
afford 0.2.0 are drawn again exactly, seed for seed), and never from global state.

Frame: the robot's body centre on the floor at the origin, facing +x (see :mod:`afford.sim.scene`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from afford.sim.footprint import bounding_radius, footprint_corners
from afford.sim.samplers.params import (
    ClutterParams,
    FurnitureParams,
    GapParams,
    HangingParams,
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
    "draw_uniform",
    "draw_clutter",
    "draw_hanging",
    "draw_ramp",
    "draw_gap",
    "draw_furniture",
]


def draw_uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    """Uniform in ``(low, high]``: a size range starting at 0 never yields 0."""
    lo, hi = bounds
    return float(hi - (hi - lo) * rng.random())


def _min_x(obj: SceneObject) -> float:
    return min(x for x, _ in footprint_corners(obj))


def _clear_of_others(obj: SceneObject, placed: list[SceneObject], spacing: float) -> bool:
    r = bounding_radius(obj)
    for other in placed:
        gap = math.hypot(obj.center[0] - other.center[0], obj.center[1] - other.center[1])
        if gap < r + bounding_radius(other) + spacing:
            return False
    return True


def _count(rng: np.random.Generator, p: ClutterParams | HangingParams) -> int:
    return int(rng.integers(p.min_objects, p.max_objects, endpoint=True))


def _clutter_maker(
    rng: np.random.Generator, p: ClutterParams, kind: str
) -> Callable[[tuple[float, float]], SceneObject]:
    """Draw the size (and yaw) of one ``kind``; return what builds it at a centre."""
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
        make = _clutter_maker(rng, p, kind)
        for _try in range(p.max_tries_per_object):
            obj = make((draw_uniform(rng, p.x_range_m), draw_uniform(rng, p.y_range_m)))
            if _min_x(obj) >= p.keep_clear_x_m and _clear_of_others(obj, placed, p.min_spacing_m):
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


def draw_gap(rng: np.random.Generator, p: GapParams) -> list[SceneObject]:
    """The one trench of a ``gap`` scene (:class:`GapParams`)."""
    yaw = draw_uniform(rng, p.yaw_range_deg)
    width = draw_uniform(rng, p.width_range_m)
    depth = draw_uniform(rng, p.depth_range_m)
    distance = draw_uniform(rng, p.distance_range_m)
    nx, ny = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    # The body's farthest corner along the trench's normal.
    body = p.robot_half_length_m * abs(nx) + p.robot_half_width_m * abs(ny)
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
        if _min_x(obj) >= p.keep_clear_x_m:
            return [obj]
    # No position kept the robot clear: push the last one forward until it does.
    shift = p.keep_clear_x_m - _min_x(obj)
    return [make((obj.center[0] + shift, obj.center[1]))]
