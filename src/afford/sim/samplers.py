"""Named random scene samplers (paper sections 5.1, 5.2.1-5.2.3, 5.4.2).

Each sampler has a frozen dataclass of parameters (SI units in the field names, every field
overridable) including a ``types`` restriction, and draws all its randomness from the seed it is
given (a NumPy ``Generator``; never global state). The scene it returns records the sampler's
name and its resolved parameters, so ``sample_scene(scene.sampler, seed=s, params=scene.params)``
draws it again.

Frame: the robot's body centre on the floor at the origin, facing +x (see :mod:`afford.sim.scene`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import types as _types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from afford.config import from_dict, to_dict
from afford.errors import InputError
from afford.sim.scene import (
    Box,
    Chair,
    Cylinder,
    Gap,
    HangingBox,
    Ramp,
    Scene,
    SceneObject,
    Sphere,
    Table,
    bounding_radius,
    footprint_corners,
)

__all__ = [
    "ClutterParams",
    "HangingParams",
    "RampParams",
    "GapParams",
    "FurnitureParams",
    "Sampler",
    "SAMPLERS",
    "sample_scene",
    "parse_params",
    "scene_command",
]

# KURT3D-like body used for keep-clear checks (metres): half length and half width including the
# wheels, and the height of the scanner's top. Mirrors RobotSpec's defaults; the samplers take
# them as parameters so a changed body can be passed in.
ROBOT_HALF_LENGTH_M = 0.215
ROBOT_HALF_WIDTH_M = 0.19
ROBOT_HEIGHT_M = 0.48

SeedLike = int | np.random.SeedSequence | np.random.Generator


# -- parameter checks -------------------------------------------------------------------------


def _where(name: str) -> str:
    return f"params.{name}"


def _check_range(
    p: Any, name: str, *, size: bool = False, within: tuple[float, float] | None = None
) -> None:
    """A ``(low, high)`` pair: finite, low <= high; sizes non-negative with a positive high."""
    value = getattr(p, name)
    if (
        not isinstance(value, tuple)
        or len(value) != 2
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        raise InputError(_where(name), value, "must be a pair of numbers (low, high)")
    lo, hi = value
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(_where(name), value, "must be finite")
    if lo > hi:
        raise InputError(_where(name), value, "low must not exceed high")
    if size and (lo < 0 or hi <= 0):
        raise InputError(_where(name), value, "sizes must be non-negative with a positive high")
    if within is not None and not (within[0] <= lo and hi <= within[1]):
        raise InputError(_where(name), value, f"must lie within [{within[0]}, {within[1]}]")
    object.__setattr__(p, name, (float(lo), float(hi)))


def _check_number(p: Any, name: str, *, positive: bool = False, non_negative: bool = False) -> None:
    value = getattr(p, name)
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        raise InputError(_where(name), value, "must be a finite number")
    if positive and not value > 0:
        raise InputError(_where(name), value, "must be positive")
    if non_negative and not value >= 0:
        raise InputError(_where(name), value, "must not be negative")
    object.__setattr__(p, name, float(value))


def _check_int(p: Any, name: str, *, minimum: int) -> None:
    value = getattr(p, name)
    if not isinstance(value, int) or isinstance(value, bool):
        raise InputError(_where(name), value, "must be an integer")
    if value < minimum:
        raise InputError(_where(name), value, f"must be at least {minimum}")


def _check_counts(p: Any) -> None:
    _check_int(p, "min_objects", minimum=0)
    _check_int(p, "max_objects", minimum=0)
    if p.min_objects > p.max_objects:
        raise InputError(_where("min_objects"), p.min_objects, "must not exceed max_objects")
    _check_int(p, "max_tries_per_object", minimum=1)


def _check_types(p: Any, allowed: tuple[str, ...]) -> None:
    value = p.types
    if isinstance(value, str) or not isinstance(value, tuple | list):
        raise InputError(_where("types"), value, "must be a list of type names")
    value = tuple(value)
    if not value:
        raise InputError(_where("types"), value, "must name at least one type")
    for name in value:
        if name not in allowed:
            raise InputError(
                _where("types"), name, f"unknown type; expected some of {', '.join(allowed)}"
            )
    if len(set(value)) != len(value):
        raise InputError(_where("types"), value, "names a type twice")
    object.__setattr__(p, "types", value)


# -- parameter dataclasses --------------------------------------------------------------------

CLUTTER_TYPES = ("box", "sphere", "cylinder", "lying_cylinder")


@dataclass(frozen=True, kw_only=True)
class ClutterParams:
    """Parameters of ``clutter`` (paper 5.1): up to 12 simple objects in front of the robot.

    The number of objects is uniform in ``[min_objects, max_objects]``; each is of a kind drawn
    uniformly from ``types`` ("cylinder" is upright, "lying_cylinder" lies with its axis at a
    uniform direction), with sizes uniform in the ranges below and a uniform yaw. Its centre is
    uniform in ``x_range_m`` x ``y_range_m``; a position is redrawn (up to
    ``max_tries_per_object`` times, then the object is dropped) while its footprint reaches
    behind ``keep_clear_x_m`` or its bounding circle comes within ``min_spacing_m`` of another's.
    """

    min_objects: int = 0
    max_objects: int = 12
    types: tuple[str, ...] = CLUTTER_TYPES
    x_range_m: tuple[float, float] = (0.35, 1.6)
    y_range_m: tuple[float, float] = (-0.9, 0.9)
    keep_clear_x_m: float = 0.30
    min_spacing_m: float = 0.0
    box_side_range_m: tuple[float, float] = (0.10, 0.40)
    box_height_range_m: tuple[float, float] = (0.10, 0.60)
    sphere_radius_range_m: tuple[float, float] = (0.05, 0.20)
    cylinder_radius_range_m: tuple[float, float] = (0.05, 0.20)
    cylinder_height_range_m: tuple[float, float] = (0.10, 0.60)
    lying_radius_range_m: tuple[float, float] = (0.03, 0.15)
    lying_length_range_m: tuple[float, float] = (0.20, 0.80)
    max_tries_per_object: int = 100

    def __post_init__(self) -> None:
        _check_counts(self)
        _check_types(self, CLUTTER_TYPES)
        _check_range(self, "x_range_m")
        _check_range(self, "y_range_m")
        _check_number(self, "keep_clear_x_m")
        _check_number(self, "min_spacing_m", non_negative=True)
        for name in (
            "box_side_range_m",
            "box_height_range_m",
            "sphere_radius_range_m",
            "cylinder_radius_range_m",
            "cylinder_height_range_m",
            "lying_radius_range_m",
            "lying_length_range_m",
        ):
            _check_range(self, name, size=True)


@dataclass(frozen=True, kw_only=True)
class HangingParams:
    """Parameters of ``hanging`` (paper 5.2.1): boxes fixed in the 1 m^3 in front of the robot.

    The number of boxes is uniform in ``[min_objects, max_objects]``; each side uniform in
    ``side_range_m``, yaw uniform in [-90, 90) deg, centre uniform in the x, y, z ranges (with
    ``above_floor`` the lowest centre height is raised to half the box's height, so no box sinks
    into the floor). A position is redrawn (then the box is dropped) while the box's bounding box
    comes within ``robot_clearance_m`` of the robot's body: x in +-robot_half_length_m, y in
    +-robot_half_width_m, z in [0, robot_height_m]. Boxes may intersect one another.
    """

    min_objects: int = 0
    max_objects: int = 12
    types: tuple[str, ...] = ("hanging_box",)
    side_range_m: tuple[float, float] = (0.05, 0.20)
    x_range_m: tuple[float, float] = (0.3, 1.3)
    y_range_m: tuple[float, float] = (-0.5, 0.5)
    z_range_m: tuple[float, float] = (0.0, 1.0)
    above_floor: bool = True
    robot_half_length_m: float = ROBOT_HALF_LENGTH_M
    robot_half_width_m: float = ROBOT_HALF_WIDTH_M
    robot_height_m: float = ROBOT_HEIGHT_M
    robot_clearance_m: float = 0.02
    max_tries_per_object: int = 100

    def __post_init__(self) -> None:
        _check_counts(self)
        _check_types(self, ("hanging_box",))
        _check_range(self, "side_range_m", size=True)
        for name in ("x_range_m", "y_range_m", "z_range_m"):
            _check_range(self, name)
        if not isinstance(self.above_floor, bool):
            raise InputError(_where("above_floor"), self.above_floor, "must be true or false")
        for name in ("robot_half_length_m", "robot_half_width_m", "robot_height_m"):
            _check_number(self, name, positive=True)
        _check_number(self, "robot_clearance_m", non_negative=True)


@dataclass(frozen=True, kw_only=True)
class RampParams:
    """Parameters of ``ramp`` (paper 5.2.2): one ramp ahead at a random pose, size and slope.

    Yaw uniform in ``yaw_range_deg`` (0 = rising straight ahead); width, length, slope uniform in
    their ranges (slope drawn from (low, high], so never flat). The ramp is shifted along x so
    the nearest point of its footprint lies ``near_edge_x_range_m`` ahead of the robot's centre,
    and its centre's y is uniform in ``y_range_m``.
    """

    types: tuple[str, ...] = ("ramp",)
    near_edge_x_range_m: tuple[float, float] = (0.3, 1.0)
    y_range_m: tuple[float, float] = (-0.3, 0.3)
    yaw_range_deg: tuple[float, float] = (-45.0, 45.0)
    width_range_m: tuple[float, float] = (0.4, 1.5)
    length_range_m: tuple[float, float] = (0.4, 1.5)
    slope_range_deg: tuple[float, float] = (0.0, 40.0)

    def __post_init__(self) -> None:
        _check_types(self, ("ramp",))
        _check_range(self, "near_edge_x_range_m")
        _check_range(self, "y_range_m")
        _check_range(self, "yaw_range_deg")
        _check_range(self, "width_range_m", size=True)
        _check_range(self, "length_range_m", size=True)
        _check_range(self, "slope_range_deg", size=True, within=(0.0, 89.0))


@dataclass(frozen=True, kw_only=True)
class GapParams:
    """Parameters of ``gap`` (paper 5.2.3): one trench across the floor ahead.

    Yaw uniform in ``yaw_range_deg`` (0 = trench met head-on); width (drawn from (low, high], so
    never zero) and depth uniform in their ranges. The trench's near edge lies ``distance_range_m``
    ahead of the robot's front, measured along the trench's normal from the body's farthest
    corner (x in +-robot_half_length_m, y in +-robot_half_width_m), so it never starts under the
    robot. Its centre point is on the normal through the origin.
    """

    types: tuple[str, ...] = ("gap",)
    distance_range_m: tuple[float, float] = (0.10, 1.00)
    width_range_m: tuple[float, float] = (0.0, 0.45)
    depth_range_m: tuple[float, float] = (0.2, 0.5)
    yaw_range_deg: tuple[float, float] = (-45.0, 45.0)
    robot_half_length_m: float = ROBOT_HALF_LENGTH_M
    robot_half_width_m: float = ROBOT_HALF_WIDTH_M

    def __post_init__(self) -> None:
        _check_types(self, ("gap",))
        _check_range(self, "distance_range_m", size=True)
        _check_range(self, "width_range_m", size=True)
        _check_range(self, "depth_range_m", size=True)
        _check_range(self, "yaw_range_deg", within=(-89.0, 89.0))
        _check_number(self, "robot_half_length_m", positive=True)
        _check_number(self, "robot_half_width_m", positive=True)


FURNITURE_TYPES = ("wooden_table", "iron_table", "chair")


@dataclass(frozen=True, kw_only=True)
class FurnitureParams:
    """Parameters of ``furniture`` (paper 5.4.2): one wooden table, iron table or chair.

    The kind is uniform among ``types``. Its centre is uniform in ``x_range_m`` x ``y_range_m``
    and its yaw in ``yaw_range_deg``; the position is redrawn while the footprint reaches behind
    ``keep_clear_x_m``. Wooden tables vary in height (sometimes the 0.48 m robot fits under,
    sometimes not) and top size; iron tables keep their build but vary the bars' height; the
    chair's build is fixed (:class:`afford.sim.scene.Chair` defaults).
    """

    types: tuple[str, ...] = FURNITURE_TYPES
    x_range_m: tuple[float, float] = (0.7, 1.5)
    y_range_m: tuple[float, float] = (-0.4, 0.4)
    yaw_range_deg: tuple[float, float] = (-180.0, 180.0)
    keep_clear_x_m: float = 0.30
    wooden_height_range_m: tuple[float, float] = (0.2, 0.8)
    wooden_top_side_range_m: tuple[float, float] = (0.6, 1.2)
    wooden_top_thickness_m: float = 0.03
    wooden_leg_thickness_m: float = 0.05
    iron_height_m: float = 0.72
    iron_top_size_m: tuple[float, float] = (1.0, 0.6)
    iron_top_thickness_m: float = 0.02
    iron_leg_thickness_m: float = 0.025
    iron_bar_thickness_m: float = 0.02
    iron_bar_height_range_m: tuple[float, float] = (0.05, 0.65)
    max_tries: int = 100

    def __post_init__(self) -> None:
        _check_types(self, FURNITURE_TYPES)
        _check_range(self, "x_range_m")
        _check_range(self, "y_range_m")
        _check_range(self, "yaw_range_deg")
        _check_number(self, "keep_clear_x_m")
        _check_range(self, "wooden_height_range_m", size=True)
        _check_range(self, "wooden_top_side_range_m", size=True)
        for name in (
            "wooden_top_thickness_m",
            "wooden_leg_thickness_m",
            "iron_height_m",
            "iron_top_thickness_m",
            "iron_leg_thickness_m",
            "iron_bar_thickness_m",
        ):
            _check_number(self, name, positive=True)
        for name in ("iron_top_size_m",):
            value = self.iron_top_size_m
            if (
                not isinstance(value, tuple)
                or len(value) != 2
                or not all(isinstance(v, float | int) and math.isfinite(v) and v > 0 for v in value)
            ):
                raise InputError(_where(name), value, "must be two positive sizes (sx, sy)")
            object.__setattr__(self, name, (float(value[0]), float(value[1])))
        _check_range(self, "iron_bar_height_range_m", size=True)
        _check_int(self, "max_tries", minimum=1)
        if self.wooden_height_range_m[0] < self.wooden_top_thickness_m:
            raise InputError(
                _where("wooden_height_range_m"),
                self.wooden_height_range_m,
                "low must be at least wooden_top_thickness_m",
            )
        if self.wooden_top_side_range_m[0] < 2 * self.wooden_leg_thickness_m:
            raise InputError(
                _where("wooden_top_side_range_m"),
                self.wooden_top_side_range_m,
                "low must fit two legs (2 * wooden_leg_thickness_m)",
            )
        # The iron table's build is fixed: build it at both bar heights so that an impossible
        # combination fails here, by name, rather than while sampling.
        for bar in self.iron_bar_height_range_m:
            try:
                Table(
                    center=(0.0, 0.0),
                    height=self.iron_height_m,
                    top_size=self.iron_top_size_m,
                    top_thickness=self.iron_top_thickness_m,
                    leg_thickness=self.iron_leg_thickness_m,
                    variant="iron",
                    bar_height=bar,
                    bar_thickness=self.iron_bar_thickness_m,
                )
            except InputError as error:
                name = {
                    "bar_height": "iron_bar_height_range_m",
                    "height": "iron_height_m",
                    "top_size": "iron_top_size_m",
                }.get(error.field, f"iron_{error.field}_m")
                raise InputError(
                    _where(name), error.value, f"impossible iron table: {error.reason}"
                ) from None


# -- drawing helpers --------------------------------------------------------------------------


def _draw(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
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


def _count(rng: np.random.Generator, p: Any) -> int:
    return int(rng.integers(p.min_objects, p.max_objects, endpoint=True))


# -- samplers ---------------------------------------------------------------------------------


def _clutter(rng: np.random.Generator, p: ClutterParams) -> list[SceneObject]:
    placed: list[SceneObject] = []
    for _ in range(_count(rng, p)):
        kind = p.types[int(rng.integers(len(p.types)))]
        if kind == "box":
            size = (
                _draw(rng, p.box_side_range_m),
                _draw(rng, p.box_side_range_m),
                _draw(rng, p.box_height_range_m),
            )
            yaw = _draw(rng, (-90.0, 90.0))

            def make(c, size=size, yaw=yaw):
                return Box(center=c, size=size, yaw_deg=yaw)
        elif kind == "sphere":
            radius = _draw(rng, p.sphere_radius_range_m)

            def make(c, radius=radius):
                return Sphere(center=c, radius=radius)
        elif kind == "cylinder":
            radius = _draw(rng, p.cylinder_radius_range_m)
            length = _draw(rng, p.cylinder_height_range_m)

            def make(c, radius=radius, length=length):
                return Cylinder(center=c, radius=radius, length=length)
        else:
            radius = _draw(rng, p.lying_radius_range_m)
            length = _draw(rng, p.lying_length_range_m)
            yaw = _draw(rng, (-90.0, 90.0))

            def make(c, radius=radius, length=length, yaw=yaw):
                return Cylinder(
                    center=c, radius=radius, length=length, lying=True, axis_yaw_deg=yaw
                )

        for _try in range(p.max_tries_per_object):
            obj = make((_draw(rng, p.x_range_m), _draw(rng, p.y_range_m)))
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


def _hanging(rng: np.random.Generator, p: HangingParams) -> list[SceneObject]:
    margin = p.robot_clearance_m
    robot_lo = np.array([-p.robot_half_length_m, -p.robot_half_width_m, 0.0]) - margin
    robot_hi = np.array([p.robot_half_length_m, p.robot_half_width_m, p.robot_height_m]) + margin
    placed: list[SceneObject] = []
    for _ in range(_count(rng, p)):
        size = tuple(_draw(rng, p.side_range_m) for _axis in range(3))
        yaw = _draw(rng, (-90.0, 90.0))
        z_lo, z_hi = p.z_range_m
        if p.above_floor:
            z_lo = max(z_lo, size[2] / 2)
            z_hi = max(z_hi, z_lo)
        for _try in range(p.max_tries_per_object):
            centre = (_draw(rng, p.x_range_m), _draw(rng, p.y_range_m), _draw(rng, (z_lo, z_hi)))
            box = HangingBox(center=centre, size=size, yaw_deg=yaw)
            lo, hi = _box_bounds(box)
            if np.any(hi <= robot_lo) or np.any(lo >= robot_hi):
                placed.append(box)
                break
    return placed


def _ramp(rng: np.random.Generator, p: RampParams) -> list[SceneObject]:
    yaw = _draw(rng, p.yaw_range_deg)
    width = _draw(rng, p.width_range_m)
    length = _draw(rng, p.length_range_m)
    slope = _draw(rng, p.slope_range_deg)
    near = _draw(rng, p.near_edge_x_range_m)
    y = _draw(rng, p.y_range_m)
    c, s = abs(math.cos(math.radians(yaw))), abs(math.sin(math.radians(yaw)))
    half_x = c * length / 2 + s * width / 2
    return [
        Ramp(center=(near + half_x, y), width=width, length=length, slope_deg=slope, yaw_deg=yaw)
    ]


def _gap(rng: np.random.Generator, p: GapParams) -> list[SceneObject]:
    yaw = _draw(rng, p.yaw_range_deg)
    width = _draw(rng, p.width_range_m)
    depth = _draw(rng, p.depth_range_m)
    distance = _draw(rng, p.distance_range_m)
    nx, ny = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    # The body's farthest corner along the trench's normal.
    body = p.robot_half_length_m * abs(nx) + p.robot_half_width_m * abs(ny)
    mid = body + distance + width / 2
    return [Gap(center=(mid * nx, mid * ny), width=width, depth=depth, yaw_deg=yaw)]


def _furniture(rng: np.random.Generator, p: FurnitureParams) -> list[SceneObject]:
    kind = p.types[int(rng.integers(len(p.types)))]
    yaw = _draw(rng, p.yaw_range_deg)
    if kind == "wooden_table":
        height = _draw(rng, p.wooden_height_range_m)
        top = (_draw(rng, p.wooden_top_side_range_m), _draw(rng, p.wooden_top_side_range_m))

        def make(c):
            return Table(
                center=c,
                height=height,
                top_size=top,
                top_thickness=p.wooden_top_thickness_m,
                leg_thickness=p.wooden_leg_thickness_m,
                yaw_deg=yaw,
                variant="wooden",
            )
    elif kind == "iron_table":
        bar = _draw(rng, p.iron_bar_height_range_m)

        def make(c):
            return Table(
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
    else:

        def make(c):
            return Chair(center=c, yaw_deg=yaw)

    obj = None
    for _try in range(p.max_tries):
        obj = make((_draw(rng, p.x_range_m), _draw(rng, p.y_range_m)))
        if _min_x(obj) >= p.keep_clear_x_m:
            return [obj]
    # No position kept the robot clear: push the last one forward until it does.
    shift = p.keep_clear_x_m - _min_x(obj)
    return [make((obj.center[0] + shift, obj.center[1]))]


@dataclass(frozen=True)
class Sampler:
    """A named scene sampler: its parameter dataclass and the function that draws objects."""

    name: str
    params: type
    draw: Callable[[np.random.Generator, Any], list[SceneObject]]
    summary: str


SAMPLERS: dict[str, Sampler] = {
    s.name: s
    for s in (
        Sampler(
            "clutter",
            ClutterParams,
            _clutter,
            "0-12 boxes, spheres, upright and lying cylinders ahead (paper 5.1)",
        ),
        Sampler(
            "hanging",
            HangingParams,
            _hanging,
            "0-12 boxes of 5-20 cm fixed in the 1 m^3 ahead (paper 5.2.1)",
        ),
        Sampler("ramp", RampParams, _ramp, "one ramp at a random pose and slope (paper 5.2.2)"),
        Sampler("gap", GapParams, _gap, "one trench 10-100 cm ahead, 0-45 cm wide (paper 5.2.3)"),
        Sampler(
            "furniture",
            FurnitureParams,
            _furniture,
            "one wooden table, iron table or chair (paper 5.4.2)",
        ),
    )
}


def _sampler(name: Any) -> Sampler:
    if not isinstance(name, str) or name not in SAMPLERS:
        raise InputError("sampler", name, f"unknown sampler; expected one of {', '.join(SAMPLERS)}")
    return SAMPLERS[name]


def _rng(seed: Any) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise InputError("seed", seed, "must be a non-negative integer, SeedSequence or Generator")
    if seed < 0:
        raise InputError("seed", seed, "must not be negative")
    return np.random.default_rng(int(seed))


def resolve_params(name: str, params: Mapping[str, object] | None = None) -> Any:
    """The sampler's parameter dataclass with ``params`` overriding its defaults.

    Raises
    ------
    InputError
        For an unknown sampler, an unknown parameter or a bad value (field ``params.<name>``).
    """
    sampler = _sampler(name)
    if params is None:
        params = {}
    if not isinstance(params, Mapping):
        raise InputError("params", params, "must be a mapping of parameter names to values")
    return from_dict(sampler.params, dict(params), where="params")


def sample_scene(name: str, *, seed: SeedLike, params: Mapping[str, object] | None = None) -> Scene:
    """Draw a random scene from the named sampler.

    Parameters
    ----------
    name : str
        A key of :data:`SAMPLERS`: ``clutter``, ``hanging``, ``ramp``, ``gap`` or ``furniture``.
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        The only source of randomness. A Generator is used (and advanced) as given.
    params : mapping, optional
        Overrides of the sampler's parameter dataclass fields (Python values; tuples may be
        lists). Use :func:`parse_params` for ``key=value`` strings.

    Returns
    -------
    Scene
        With ``sampler=name`` and ``params`` the resolved parameters (all fields, as JSON data).

    Raises
    ------
    InputError
        For an unknown sampler or parameter, a bad value or a bad seed.
    """
    sampler = _sampler(name)
    resolved = resolve_params(name, params)
    rng = _rng(seed)
    objects = sampler.draw(rng, resolved)
    label = f"{name} seed={seed}" if isinstance(seed, int | np.integer) else name
    return Scene(objects=tuple(objects), name=label, sampler=name, params=to_dict(resolved))


# -- key=value parameters from the command line -----------------------------------------------

_TRUE = {"true", "1", "yes", "on"}
_FALSE = {"false", "0", "no", "off"}


def _convert(hint: Any, text: str, where: str) -> Any:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, _types.UnionType):
        if text.strip().lower() in {"none", "null"}:
            return None
        options = [a for a in typing.get_args(hint) if a is not type(None)]
        return _convert(options[0], text, where)
    if origin is tuple:
        args = typing.get_args(hint)
        items = [t.strip() for t in text.split(",")]
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], t, where) for t in items if t)
        if len(items) != len(args):
            raise InputError(where, text, f"must be {len(args)} comma-separated values")
        return tuple(_convert(a, t, where) for a, t in zip(args, items, strict=True))
    if hint is bool:
        low = text.strip().lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
        raise InputError(where, text, "must be true or false")
    if hint is int:
        try:
            return int(text)
        except ValueError:
            raise InputError(where, text, "must be an integer") from None
    if hint is float:
        try:
            value = float(text)
        except ValueError:
            raise InputError(where, text, "must be a number") from None
        if not math.isfinite(value):
            raise InputError(where, text, "must be finite")
        return value
    return text.strip()


def parse_params(items: Sequence[str], sampler: str) -> dict[str, object]:
    """Turn ``["key=value", ...]`` into typed overrides for ``sampler``'s parameters.

    Values convert by the parameter's type: integers, numbers, ``true``/``false``, comma-separated
    pairs (``x_range_m=0.4,1.2``) and lists (``types=box,sphere``).

    Raises
    ------
    InputError
        For a malformed item (field ``--param``), an unknown sampler or parameter, or a value
        that does not convert (field ``--param <key>``).
    """
    spec = _sampler(sampler)
    hints = typing.get_type_hints(spec.params)
    names = [f.name for f in dataclasses.fields(spec.params)]
    out: dict[str, object] = {}
    for item in items:
        if not isinstance(item, str) or "=" not in item:
            raise InputError("--param", item, "must be key=value")
        key, text = item.split("=", 1)
        key = key.strip()
        if key not in names:
            raise InputError(
                "--param",
                key,
                f"unknown parameter of sampler {sampler!r}; known: {', '.join(names)}",
            )
        out[key] = _convert(hints[key], text, f"--param {key}")
    return out


# -- the library side of ``afford scene`` -----------------------------------------------------


def scene_command(
    *,
    sampler: str,
    seed: int,
    out: str | os.PathLike,
    png: str | os.PathLike | None = None,
    param: Sequence[str] = (),
    overwrite: bool = False,
) -> dict[str, Any]:
    """Sample a scene, write it as JSON (and optionally a top view PNG); return its dict.

    Both outputs are checked before anything is written, so bad input leaves no files.

    Raises
    ------
    InputError
        For a bad sampler, parameter or seed, or an output that exists without ``overwrite``.
    """
    from afford._files import check_writable
    from afford.sim.scene import save_scene, save_top_view

    overrides = parse_params(list(param), sampler)
    scene = sample_scene(sampler, seed=seed, params=overrides)
    check_writable(out, overwrite=overwrite, field="--out")
    if png is not None:
        check_writable(png, overwrite=overwrite, field="--png")
    save_scene(scene, out, overwrite=overwrite)
    if png is not None:
        save_top_view(scene, png, overwrite=overwrite)
    return scene.to_dict()
