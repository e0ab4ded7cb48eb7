"""The ``simple`` sampler: the paper's simple objects, free and fixed, in one scene.

Why it exists (docs/generalisation.md): a model learned on ``clutter`` alone (5.1) has never met
anything thinner than 5 cm, nor anything it could drive under, so on tables and chairs it calls
"afforded" what its body in fact hits (thin legs, bars, tops at body height). ``simple`` keeps
the clutter objects and adds fixed boxes of four shapes, each drawn on its own at a random pose:

* ``post``: an upright box 2-8 cm across and 0.2-1.2 m high, standing on the floor;
* ``bar``: a horizontal box 2-6 cm in section and 0.3-1.2 m long, its centre 3-90 cm high;
* ``slab``: a horizontal plate 2-6 cm thick and 0.3-1.0 m a side, its underside 10-90 cm high;
* ``block``: the paper's hanging box (5.2.1), 5-20 cm a side, anywhere in the metre ahead.

They are boxes, as the paper's hanging boxes are; no two are ever composed into a table or a
chair (each is placed independently of the others: fixed boxes may cross one another, as the
hanging sampler's do), and no furniture kind is ever emitted. The labels, as for every sampler,
come from what the robot achieves among them in physics.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from afford.errors import InputError
from afford.sim.samplers.draws import clear_of_others, clutter_maker, draw_uniform, min_x
from afford.sim.samplers.params import (
    CLUTTER_TYPES,
    ROBOT_HALF_LENGTH_M,
    ROBOT_HALF_WIDTH_M,
    ROBOT_HEIGHT_M,
    ClutterParams,
    Count,
    Height,
    HeightRange,
    Margin,
    Position,
    PositionRange,
    RobotHalf,
    SizeRange,
    Tries,
    check_ranges,
)
from afford.sim.scene import HangingBox, SceneObject
from afford.validation import frozen

__all__ = ["FIXED_TYPES", "SimpleParams", "draw_simple"]

#: The shapes of fixed box ``simple`` draws (module docstring).
FIXED_TYPES = ("post", "bar", "slab", "block")

FreeTypes = Annotated[tuple[Literal[CLUTTER_TYPES], ...], Field(min_length=0)]  # type: ignore[valid-type]
FixedTypes = Annotated[tuple[Literal[FIXED_TYPES], ...], Field(min_length=0)]  # type: ignore[valid-type]


@frozen
class SimpleParams:
    """Parameters of ``simple``: clutter's free objects and fixed boxes (posts, bars, slabs,
    blocks) ahead of the robot.

    The numbers of free and of fixed objects are uniform in their ``[min, max]``; each fixed
    box's shape is drawn uniformly from ``fixed_types``, then its sizes, yaw (uniform in
    [-90, 90) deg), height and centre (uniform in ``x_range_m`` x ``y_range_m``; ``block`` in the
    paper's 1 m^3: ``block_x_range_m`` x ``block_y_range_m``). A fixed box is redrawn (up to
    ``max_tries_per_object`` times, then dropped) while its bounding box comes within
    ``robot_clearance_m`` of the robot's body. Then the free objects are drawn as ``clutter``
    draws them (its default sizes, ``free_types``), each redrawn while its footprint reaches
    behind ``keep_clear_x_m``, its bounding circle meets another free object's, or its bounding
    box comes within ``fixed_clearance_m`` of a fixed box's (nothing starts inside anything).
    """

    min_free: Count = 0
    max_free: Count = 8
    free_types: FreeTypes = CLUTTER_TYPES
    min_fixed: Count = 0
    max_fixed: Count = 6
    fixed_types: FixedTypes = FIXED_TYPES
    x_range_m: PositionRange = (0.35, 1.6)
    y_range_m: PositionRange = (-0.9, 0.9)
    keep_clear_x_m: Position = 0.30
    post_side_range_m: SizeRange = (0.02, 0.08)
    post_height_range_m: HeightRange = (0.2, 1.2)
    bar_section_range_m: SizeRange = (0.02, 0.06)
    bar_length_range_m: SizeRange = (0.3, 1.2)
    bar_z_range_m: HeightRange = (0.03, 0.9)
    slab_thickness_range_m: SizeRange = (0.02, 0.06)
    slab_side_range_m: SizeRange = (0.3, 1.0)
    slab_bottom_range_m: HeightRange = (0.1, 0.9)
    block_side_range_m: SizeRange = (0.05, 0.20)
    block_x_range_m: PositionRange = (0.3, 1.3)
    block_y_range_m: PositionRange = (-0.5, 0.5)
    block_z_range_m: HeightRange = (0.0, 1.0)
    robot_half_length_m: RobotHalf = ROBOT_HALF_LENGTH_M
    robot_half_width_m: RobotHalf = ROBOT_HALF_WIDTH_M
    robot_height_m: Height = ROBOT_HEIGHT_M
    robot_clearance_m: Margin = 0.02
    fixed_clearance_m: Margin = 0.02
    max_tries_per_object: Tries = 100

    def __post_init__(self) -> None:
        for kind in ("free", "fixed"):
            low, high = getattr(self, f"min_{kind}"), getattr(self, f"max_{kind}")
            if low > high:
                raise InputError(f"min_{kind}", low, f"must not exceed max_{kind}")
            if high > 0 and not getattr(self, f"{kind}_types"):
                raise InputError(f"{kind}_types", (), f"is empty while max_{kind} is {high}")
        check_ranges(self)


def _bounds(obj: SceneObject) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounding box (low, high) of an object, metres: its footprint's corners in
    x, y; its height range in z (a fixed box's, or a free object's from the floor up)."""
    from afford.sim.footprint import footprint_corners

    corners = np.array(footprint_corners(obj))
    if obj.kind == "hanging_box":
        z_lo, z_hi = obj.center[2] - obj.size[2] / 2, obj.center[2] + obj.size[2] / 2
    elif obj.kind == "box":
        z_lo, z_hi = 0.0, obj.size[2]
    elif obj.kind == "cylinder" and not obj.lying:
        z_lo, z_hi = 0.0, obj.length
    else:  # a sphere or a lying cylinder: its radius' diameter
        z_lo, z_hi = 0.0, 2 * obj.radius
    return (
        np.array([corners[:, 0].min(), corners[:, 1].min(), z_lo]),
        np.array([corners[:, 0].max(), corners[:, 1].max(), z_hi]),
    )


def _apart(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray], gap: float) -> bool:
    """Whether two bounding boxes keep ``gap`` metres apart along some axis."""
    return bool(np.any(a[1] + gap <= b[0]) or np.any(b[1] + gap <= a[0]))


def _fixed_box(rng: np.random.Generator, p: SimpleParams, shape: str) -> tuple:
    """Draw one fixed box's size, yaw and height; return what builds it at an (x, y)."""
    yaw = draw_uniform(rng, (-90.0, 90.0))
    if shape == "post":
        size = (
            draw_uniform(rng, p.post_side_range_m),
            draw_uniform(rng, p.post_side_range_m),
            draw_uniform(rng, p.post_height_range_m),
        )
        z = size[2] / 2
    elif shape == "bar":
        section = draw_uniform(rng, p.bar_section_range_m)
        size = (draw_uniform(rng, p.bar_length_range_m), section, section)
        z = max(draw_uniform(rng, p.bar_z_range_m), section / 2)
    elif shape == "slab":
        size = (
            draw_uniform(rng, p.slab_side_range_m),
            draw_uniform(rng, p.slab_side_range_m),
            draw_uniform(rng, p.slab_thickness_range_m),
        )
        z = draw_uniform(rng, p.slab_bottom_range_m) + size[2] / 2
    else:  # block: the hanging sampler's box, resting at or above the floor
        size = tuple(draw_uniform(rng, p.block_side_range_m) for _axis in range(3))
        z = max(draw_uniform(rng, p.block_z_range_m), size[2] / 2)
    return size, yaw, z


def draw_simple(rng: np.random.Generator, p: SimpleParams) -> list[SceneObject]:
    """The objects of a ``simple`` scene (:class:`SimpleParams`): fixed boxes, then free
    objects; all randomness from ``rng``, in a fixed order."""
    margin = p.robot_clearance_m
    robot = (
        np.array([-p.robot_half_length_m, -p.robot_half_width_m, 0.0]),
        np.array([p.robot_half_length_m, p.robot_half_width_m, p.robot_height_m]),
    )
    n_fixed = int(rng.integers(p.min_fixed, p.max_fixed, endpoint=True))
    n_free = int(rng.integers(p.min_free, p.max_free, endpoint=True))
    fixed: list[SceneObject] = []
    for _ in range(n_fixed):
        shape = p.fixed_types[int(rng.integers(len(p.fixed_types)))]
        size, yaw, z = _fixed_box(rng, p, shape)
        block = shape == "block"
        x_range = p.block_x_range_m if block else p.x_range_m
        y_range = p.block_y_range_m if block else p.y_range_m
        for _try in range(p.max_tries_per_object):
            box = HangingBox(
                center=(draw_uniform(rng, x_range), draw_uniform(rng, y_range), z),
                size=size,
                yaw_deg=yaw,
            )
            if _apart(_bounds(box), robot, margin):
                fixed.append(box)
                break
    fixed_bounds = [_bounds(b) for b in fixed]
    free: list[SceneObject] = []
    clutter = ClutterParams(types=p.free_types) if p.free_types else None
    for _ in range(n_free if clutter is not None else 0):
        kind = p.free_types[int(rng.integers(len(p.free_types)))]
        make = clutter_maker(rng, clutter, kind)
        for _try in range(p.max_tries_per_object):
            obj = make((draw_uniform(rng, p.x_range_m), draw_uniform(rng, p.y_range_m)))
            bounds = _bounds(obj)
            if (
                min_x(obj) >= p.keep_clear_x_m
                and clear_of_others(obj, free, 0.0)
                and all(_apart(bounds, other, p.fixed_clearance_m) for other in fixed_bounds)
            ):
                free.append(obj)
                break
    return fixed + free
