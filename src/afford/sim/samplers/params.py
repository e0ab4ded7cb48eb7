"""The parameters of each scene sampler: frozen, validated dataclasses (paper 5.1, 5.2, 5.4.2).

Every field is overridable and typed (SI units in the names); pydantic checks each on
construction and names it, e.g. ``params.max_objects: must be >= 0``. Checks across fields are
in ``__post_init__``: a ``*_range_*`` field is a pair ``(low, high)`` with ``low <= high``
(:func:`check_ranges`), ``types`` names no kind twice, and the furniture's iron table can be
built at both ends of its bar-height range.

Bounds (docs/scenes.md): every parameter is bounded so that a sampler does bounded work and every
object it can draw passes the scene objects' own bounds (:mod:`afford.sim.objects`): at most
``MAX_OBJECTS`` (100) objects and ``MAX_TRIES`` (1000) tries per object; positions within
|x|, |y| <= ``SAMPLING_HALF_M`` (40 m: the 50 m arena less the largest object); sizes <= 10 m;
heights, depths and z <= 5 m; the robot's half sizes <= ``MAX_ROBOT_HALF_M`` (2.5 m).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Annotated, Any, Literal

from pydantic import Strict

from afford.errors import InputError
from afford.sim.objects import ARENA_HALF_M, MAX_HEIGHT_M, MAX_SIZE_M
from afford.sim.room import MAX_ROOM_SIDE_M, ROBOT_FOOTPRINT_M
from afford.sim.scene import MAX_OBJECTS, Table
from afford.validation import Bool, Field, Float, frozen

__all__ = [
    "ClutterParams",
    "HangingParams",
    "RampParams",
    "GapParams",
    "FurnitureParams",
    "OfficeParams",
    "OfficeAheadParams",
    "CLUTTER_TYPES",
    "FURNITURE_TYPES",
    "ROBOT_HALF_LENGTH_M",
    "ROBOT_HALF_WIDTH_M",
    "ROBOT_HEIGHT_M",
    "check_ramp_height",
    "check_ranges",
    "SAMPLING_HALF_M",
    "MAX_TRIES",
    "MAX_ROBOT_HALF_M",
]

# KURT3D-like body used for keep-clear checks (metres): half length and half width including the
# wheels, and the height of the scanner's top. Mirrors RobotSpec's defaults; the samplers take
# them as parameters so a changed body can be passed in.
ROBOT_HALF_LENGTH_M = 0.215
ROBOT_HALF_WIDTH_M = 0.19
ROBOT_HEIGHT_M = 0.48

#: Sampled positions lie within |x|, |y| <= this (metres): the arena less the largest object, so
#: every object drawn (its centre shifted by at most half its size) stays within the arena.
SAMPLING_HALF_M = ARENA_HALF_M - MAX_SIZE_M
#: The most positions tried per object (a scene's work is bounded by MAX_OBJECTS * MAX_TRIES).
MAX_TRIES = 1000
#: The robot's half length and half width for keep-clear checks are at most this (metres).
MAX_ROBOT_HALF_M = 2.5

CLUTTER_TYPES = ("box", "sphere", "cylinder", "lying_cylinder")
FURNITURE_TYPES = ("wooden_table", "iron_table", "chair")


def _within(low: float, high: float, *, open_low: bool = False) -> Any:
    """A finite number in ``[low, high]`` (``(low, high]`` with ``open_low``)."""
    bound = {"gt": low} if open_low else {"ge": low}
    return Annotated[float, Strict(), Field(le=high, allow_inf_nan=False, **bound)]


#: ``(low, high)``: any finite numbers (``low <= high`` is checked across the pair); angles.
Range = tuple[Float, Float]
#: A position within the sampling area, metres.
Position = _within(-SAMPLING_HALF_M, SAMPLING_HALF_M)
#: A range of positions within the sampling area, metres.
PositionRange = tuple[Position, Position]
#: A range of heights of a centre, metres.
ZRange = tuple[_within(-MAX_HEIGHT_M, MAX_HEIGHT_M), _within(-MAX_HEIGHT_M, MAX_HEIGHT_M)]
#: A range of sizes: a non-negative low and a positive high (drawn from ``(low, high]``).
SizeRange = tuple[_within(0.0, MAX_SIZE_M), _within(0.0, MAX_SIZE_M, open_low=True)]
#: A range of heights (or depths), drawn from ``(low, high]``.
HeightRange = tuple[_within(0.0, MAX_HEIGHT_M), _within(0.0, MAX_HEIGHT_M, open_low=True)]
#: A range of distances ahead of the robot, metres.
DistanceRange = tuple[_within(0.0, SAMPLING_HALF_M), _within(0.0, SAMPLING_HALF_M, open_low=True)]
#: One size, one height, one margin, metres.
Size = _within(0.0, MAX_SIZE_M, open_low=True)
Height = _within(0.0, MAX_HEIGHT_M, open_low=True)
Margin = _within(0.0, MAX_SIZE_M)
RobotHalf = _within(0.0, MAX_ROBOT_HALF_M, open_low=True)
#: How many objects, how many tries.
Count = Annotated[int, Strict(), Field(ge=0, le=MAX_OBJECTS)]
Tries = Annotated[int, Strict(), Field(gt=0, le=MAX_TRIES)]
#: A share of draws, in [0, 1].
Share = _within(0.0, 1.0)
#: A half angle of a sector, degrees in [0, 180].
HalfAngle = _within(0.0, 180.0)
#: Slopes of a ramp: a size range within [0, 89] degrees.
SlopeRange = tuple[_within(0.0, 89.0), _within(0.0, 89.0, open_low=True)]
#: Directions of a trench's normal within [-89, 89] degrees (a trench along x is never met).
GapYawRange = tuple[_within(-89.0, 89.0), _within(-89.0, 89.0)]


def _types(kinds: tuple[str, ...]) -> Any:
    """At least one of ``kinds``, as a tuple."""
    return Annotated[tuple[Literal[kinds], ...], Field(min_length=1)]  # type: ignore[valid-type]


ClutterTypes = _types(CLUTTER_TYPES)
FurnitureTypes = _types(FURNITURE_TYPES)
HangingTypes = _types(("hanging_box",))
RampTypes = _types(("ramp",))
GapTypes = _types(("gap",))


def check_ranges(params: Any) -> None:
    """Refuse a ``*_range_*`` field whose low exceeds its high, and ``types`` (or any
    ``*_types``) naming a kind twice.

    Raises
    ------
    InputError
        Naming the field (``x_range_m``, ``types``, ``fixed_types``).
    """
    for field in dataclasses.fields(params):
        value = getattr(params, field.name)
        if "_range_" in field.name and value[0] > value[1]:
            raise InputError(field.name, value, "low must not exceed high")
    for field in dataclasses.fields(params):
        if field.name == "types" or field.name.endswith("_types"):
            kinds = getattr(params, field.name)
            if len(set(kinds)) != len(kinds):
                raise InputError(field.name, kinds, "names a type twice")


def _check_counts(params: Any) -> None:
    if params.min_objects > params.max_objects:
        raise InputError("min_objects", params.min_objects, "must not exceed max_objects")


@frozen
class ClutterParams:
    """Parameters of ``clutter`` (paper 5.1): up to 12 simple objects in front of the robot.

    The number of objects is uniform in ``[min_objects, max_objects]``; each is of a kind drawn
    uniformly from ``types`` ("cylinder" is upright, "lying_cylinder" lies with its axis at a
    uniform direction), with sizes uniform in the ranges below and a uniform yaw. Its centre is
    uniform in ``x_range_m`` x ``y_range_m``; a position is redrawn (up to
    ``max_tries_per_object`` times, then the object is dropped) while its footprint reaches
    behind ``keep_clear_x_m`` or its bounding circle comes within ``min_spacing_m`` of another's.
    """

    min_objects: Count = 0
    max_objects: Count = 12
    types: ClutterTypes = CLUTTER_TYPES
    x_range_m: PositionRange = (0.35, 1.6)
    y_range_m: PositionRange = (-0.9, 0.9)
    keep_clear_x_m: Position = 0.30
    min_spacing_m: Margin = 0.0
    box_side_range_m: SizeRange = (0.10, 0.40)
    box_height_range_m: SizeRange = (0.10, 0.60)
    sphere_radius_range_m: SizeRange = (0.05, 0.20)
    cylinder_radius_range_m: SizeRange = (0.05, 0.20)
    cylinder_height_range_m: SizeRange = (0.10, 0.60)
    lying_radius_range_m: SizeRange = (0.03, 0.15)
    lying_length_range_m: SizeRange = (0.20, 0.80)
    max_tries_per_object: Tries = 100

    def __post_init__(self) -> None:
        _check_counts(self)
        check_ranges(self)


@frozen
class HangingParams:
    """Parameters of ``hanging`` (paper 5.2.1): boxes fixed in the 1 m^3 in front of the robot.

    The number of boxes is uniform in ``[min_objects, max_objects]``; each side uniform in
    ``side_range_m``, yaw uniform in [-90, 90) deg, centre uniform in the x, y, z ranges (with
    ``above_floor`` the lowest centre height is raised to half the box's height, so no box sinks
    into the floor). A position is redrawn (then the box is dropped) while the box's bounding box
    comes within ``robot_clearance_m`` of the robot's body: x in +-robot_half_length_m, y in
    +-robot_half_width_m, z in [0, robot_height_m]. Boxes may intersect one another.
    """

    min_objects: Count = 0
    max_objects: Count = 12
    types: HangingTypes = ("hanging_box",)
    side_range_m: SizeRange = (0.05, 0.20)
    x_range_m: PositionRange = (0.3, 1.3)
    y_range_m: PositionRange = (-0.5, 0.5)
    z_range_m: ZRange = (0.0, 1.0)
    above_floor: Bool = True
    robot_half_length_m: RobotHalf = ROBOT_HALF_LENGTH_M
    robot_half_width_m: RobotHalf = ROBOT_HALF_WIDTH_M
    robot_height_m: Height = ROBOT_HEIGHT_M
    robot_clearance_m: Margin = 0.02
    max_tries_per_object: Tries = 100

    def __post_init__(self) -> None:
        _check_counts(self)
        check_ranges(self)


@frozen
class RampParams:
    """Parameters of ``ramp`` (paper 5.2.2): one ramp ahead at a random pose, size and slope.

    Yaw uniform in ``yaw_range_deg`` (0 = rising straight ahead); width, length, slope uniform in
    their ranges (slope drawn from (low, high], so never flat). The ramp is shifted along x so
    the nearest point of its footprint lies ``near_edge_x_range_m`` ahead of the robot's centre,
    and its centre's y is uniform in ``y_range_m``.
    """

    types: RampTypes = ("ramp",)
    near_edge_x_range_m: PositionRange = (0.3, 1.0)
    y_range_m: PositionRange = (-0.3, 0.3)
    yaw_range_deg: Range = (-45.0, 45.0)
    width_range_m: SizeRange = (0.4, 1.5)
    length_range_m: SizeRange = (0.4, 1.5)
    slope_range_deg: SlopeRange = (0.0, 40.0)

    def __post_init__(self) -> None:
        check_ranges(self)
        check_ramp_height(self)


def check_ramp_height(params: Any) -> None:
    """Refuse ramp parameters whose steepest, longest ramp would exceed the objects' height
    bound (``MAX_HEIGHT_M``).

    Raises
    ------
    InputError
        Naming ``slope_range_deg``.
    """
    highest = params.length_range_m[1] * math.tan(math.radians(params.slope_range_deg[1]))
    if not highest <= MAX_HEIGHT_M:
        raise InputError(
            "slope_range_deg",
            params.slope_range_deg,
            f"the highest ramp drawn, length_range_m[1] * tan(slope_range_deg[1]) = "
            f"{highest:.4g} m, must be <= {MAX_HEIGHT_M} m",
        )


@frozen
class GapParams:
    """Parameters of ``gap`` (paper 5.2.3): one trench across the floor ahead.

    Yaw uniform in ``yaw_range_deg`` (0 = trench met head-on); width (drawn from (low, high], so
    never zero) and depth uniform in their ranges. The trench's near edge lies ``distance_range_m``
    ahead of the robot's front, measured along the trench's normal from the body's farthest
    corner (x in +-robot_half_length_m, y in +-robot_half_width_m), so it never starts under the
    robot. Its centre point is on the normal through the origin.
    """

    types: GapTypes = ("gap",)
    distance_range_m: DistanceRange = (0.10, 1.00)
    width_range_m: SizeRange = (0.0, 0.45)
    depth_range_m: HeightRange = (0.2, 0.5)
    yaw_range_deg: GapYawRange = (-45.0, 45.0)
    robot_half_length_m: RobotHalf = ROBOT_HALF_LENGTH_M
    robot_half_width_m: RobotHalf = ROBOT_HALF_WIDTH_M

    def __post_init__(self) -> None:
        check_ranges(self)


@frozen
class FurnitureParams:
    """Parameters of ``furniture`` (paper 5.4.2): one wooden table, iron table or chair.

    The kind is uniform among ``types``. Its centre is uniform in ``x_range_m`` x ``y_range_m``
    and its yaw in ``yaw_range_deg``; the position is redrawn while the footprint reaches behind
    ``keep_clear_x_m``. Wooden tables vary in height (sometimes the 0.48 m robot fits under,
    sometimes not) and top size; iron tables keep their build but vary the bars' height; the
    chair's build is fixed (:class:`afford.sim.scene.Chair` defaults).
    """

    types: FurnitureTypes = FURNITURE_TYPES
    x_range_m: PositionRange = (0.7, 1.5)
    y_range_m: PositionRange = (-0.4, 0.4)
    yaw_range_deg: Range = (-180.0, 180.0)
    keep_clear_x_m: Position = 0.30
    wooden_height_range_m: HeightRange = (0.2, 0.8)
    wooden_top_side_range_m: SizeRange = (0.6, 1.2)
    wooden_top_thickness_m: Size = 0.03
    wooden_leg_thickness_m: Size = 0.05
    iron_height_m: Height = 0.72
    iron_top_size_m: tuple[Size, Size] = (1.0, 0.6)
    iron_top_thickness_m: Size = 0.02
    iron_leg_thickness_m: Size = 0.025
    iron_bar_thickness_m: Size = 0.02
    iron_bar_height_range_m: HeightRange = (0.05, 0.65)
    max_tries: Tries = 100

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.wooden_height_range_m[0] < self.wooden_top_thickness_m:
            raise InputError(
                "wooden_height_range_m",
                self.wooden_height_range_m,
                "low must be at least wooden_top_thickness_m",
            )
        if self.wooden_top_side_range_m[0] < 2 * self.wooden_leg_thickness_m:
            raise InputError(
                "wooden_top_side_range_m",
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
                table_field = error.field.split("[")[0]
                name = {
                    "bar_height": "iron_bar_height_range_m",
                    "height": "iron_height_m",
                    "top_size": "iron_top_size_m",
                }.get(table_field, f"iron_{table_field}_m")
                raise InputError(
                    name, error.value, f"impossible iron table: {error.reason}"
                ) from None


#: A room's inside side, metres.
RoomSide = _within(0.0, MAX_ROOM_SIDE_M, open_low=True)
#: How many shelf bays, how many boards per bay.
Bays = Annotated[int, Strict(), Field(ge=1, le=4)]
Boards = Annotated[int, Strict(), Field(ge=0, le=4)]
#: The robot's bounding circle (of the scene's footprint), metres: keeps its start off the walls.
ROBOT_RADIUS_M = math.hypot(*ROBOT_FOOTPRINT_M) / 2


@frozen
class OfficeParams:
    """Parameters of ``office`` (paper 5.5): a room furnished with office objects, and the
    robot's start pose in it.

    The room is ``room_size_m`` inside, centred on the origin. The start is uniform in the room
    with the robot's bounding circle at least ``start_wall_margin_m`` from every wall, its yaw
    uniform in ``yaw_range_deg``. Then, largest first, each object's build, yaw (in
    ``yaw_range_deg``) and centre (uniform in the room) are drawn; a centre is redrawn (up to
    ``max_tries_per_object`` times, then the object is dropped) while its footprint comes within
    ``wall_margin_m`` of a wall, its bounding circle within ``start_clearance_m`` of the start
    point or within ``min_spacing_m`` of another object's. Lying cylinders are kept off the
    walls by their bounding circle. Counts are exact (``n_*``); sizes are uniform in the ranges.

    Checked across fields: high tables clear the 0.48 m robot (top's underside above it) and
    their leg apertures exceed its 0.43 m length on both sides; coffee tables are too low to
    drive under; every shelf aperture is narrower than the robot's 0.38 m width.
    """

    room_size_m: tuple[RoomSide, RoomSide] = (8.0, 6.0)
    wall_height_m: Height = 2.0
    wall_thickness_m: Size = 0.1
    wall_margin_m: Margin = 0.15
    min_spacing_m: Margin = 0.2
    start_clearance_m: Margin = 1.0
    start_wall_margin_m: Margin = 0.3
    yaw_range_deg: Range = (-180.0, 180.0)
    n_high_tables: Count = 2
    n_coffee_tables: Count = 1
    n_shelves: Count = 1
    n_bins: Count = 2
    n_chairs: Count = 3
    n_coat_hangers: Count = 1
    n_boxes: Count = 3
    n_balls: Count = 4
    n_lying_cylinders: Count = 3
    high_table_height_range_m: HeightRange = (0.70, 0.80)
    high_table_length_range_m: SizeRange = (1.2, 1.8)
    high_table_width_range_m: SizeRange = (0.7, 1.0)
    high_table_leg_thickness_m: Size = 0.05
    coffee_table_height_range_m: HeightRange = (0.30, 0.42)
    coffee_table_length_range_m: SizeRange = (0.8, 1.1)
    coffee_table_width_range_m: SizeRange = (0.5, 0.7)
    coffee_table_leg_thickness_m: Size = 0.05
    shelf_height_range_m: HeightRange = (1.2, 1.6)
    shelf_bays: Bays = 2
    shelf_bay_width_range_m: SizeRange = (0.36, 0.44)
    shelf_depth_range_m: SizeRange = (0.30, 0.38)
    shelf_leg_thickness_m: Size = 0.04
    shelf_boards: Boards = 2
    shelf_lowest_board_m: Height = 0.6
    bin_radius_range_m: SizeRange = (0.12, 0.20)
    bin_height_range_m: SizeRange = (0.35, 0.60)
    coat_hanger_height_range_m: HeightRange = (1.6, 1.85)
    coat_hanger_pole_radius_m: Size = 0.025
    coat_hanger_foot_span_m: Size = 0.5
    box_side_range_m: SizeRange = (0.2, 0.6)
    box_height_range_m: SizeRange = (0.2, 0.7)
    ball_radius_range_m: SizeRange = (0.08, 0.20)
    lying_radius_range_m: SizeRange = (0.05, 0.12)
    lying_length_range_m: SizeRange = (0.3, 0.7)
    max_tries_per_object: Tries = 200

    def __post_init__(self) -> None:
        check_ranges(self)
        self._check_room()
        self._check_builds()

    def _check_room(self) -> None:
        parts = (
            self.n_high_tables
            + self.n_coffee_tables
            + self.n_shelves * self.shelf_bays * (1 + self.shelf_boards)
            + self.n_bins
            + self.n_chairs
            + 3 * self.n_coat_hangers
            + self.n_boxes
            + self.n_balls
            + self.n_lying_cylinders
        )
        if parts > MAX_OBJECTS:
            raise InputError(
                "n_balls", self.n_balls, f"the room would hold {parts} objects (> {MAX_OBJECTS})"
            )
        least = 2 * (self.start_wall_margin_m + ROBOT_RADIUS_M)
        if min(self.room_size_m) < least:
            raise InputError(
                "room_size_m",
                list(self.room_size_m),
                f"each side must fit the robot's start: >= 2 * (start_wall_margin_m + "
                f"{ROBOT_RADIUS_M:.3f}) = {least:.3f} m",
            )

    def _check_builds(self) -> None:
        robot_length, robot_width = ROBOT_FOOTPRINT_M
        top_t = 0.03  # the Table default, which the office's tables keep
        if not self.high_table_height_range_m[0] - top_t > ROBOT_HEIGHT_M:
            raise InputError(
                "high_table_height_range_m",
                self.high_table_height_range_m,
                f"low minus the 0.03 m top must clear the robot's {ROBOT_HEIGHT_M} m",
            )
        for name in ("high_table_length_range_m", "high_table_width_range_m"):
            aperture = getattr(self, name)[0] - 2 * self.high_table_leg_thickness_m
            if not aperture > robot_length:
                raise InputError(
                    name,
                    getattr(self, name),
                    f"low minus two legs must exceed the robot's {robot_length} m length",
                )
        if not self.coffee_table_height_range_m[0] > top_t:
            raise InputError(
                "coffee_table_height_range_m",
                self.coffee_table_height_range_m,
                "low must exceed the 0.03 m top",
            )
        if not self.coffee_table_height_range_m[1] - top_t < ROBOT_HEIGHT_M:
            raise InputError(
                "coffee_table_height_range_m",
                self.coffee_table_height_range_m,
                f"high minus the 0.03 m top must be below the robot's {ROBOT_HEIGHT_M} m",
            )
        for name, legs in (
            ("coffee_table_length_range_m", self.coffee_table_leg_thickness_m),
            ("coffee_table_width_range_m", self.coffee_table_leg_thickness_m),
        ):
            if not getattr(self, name)[0] >= 2 * legs:
                raise InputError(name, getattr(self, name), "low must fit two legs")
        leg = self.shelf_leg_thickness_m
        for name in ("shelf_bay_width_range_m", "shelf_depth_range_m"):
            low, high = getattr(self, name)
            if not low >= 2 * leg:
                raise InputError(name, [low, high], "low must fit two legs")
            if not high - 2 * leg < robot_width:
                raise InputError(
                    name,
                    [low, high],
                    f"high minus two legs must be narrower than the robot's {robot_width} m",
                )
        if not self.shelf_height_range_m[0] > max(0.03, self.shelf_lowest_board_m):
            raise InputError(
                "shelf_height_range_m",
                self.shelf_height_range_m,
                "low must exceed shelf_lowest_board_m",
            )
        if not self.coat_hanger_foot_span_m > 2 * self.coat_hanger_pole_radius_m:
            raise InputError(
                "coat_hanger_foot_span_m",
                self.coat_hanger_foot_span_m,
                "must exceed the pole's diameter",
            )


@frozen
class OfficeAheadParams(OfficeParams):
    """Parameters of ``office-ahead`` (beyond the paper): ``office``'s room, with a share of its
    objects drawn in the robot's way, from a start near things and walls.

    Each object's centre is drawn, with probability ``ahead_share`` (one draw per object), at a
    distance uniform in ``ahead_distance_range_m`` from the start point and a bearing uniform
    within ``ahead_half_angle_deg`` of the start's heading, instead of anywhere in the room; the
    same checks as ``office``'s then keep it off the walls, the start and the other objects (one
    that finds no place ahead in half its tries is placed anywhere, so the counts hold). The
    start may come as near things (``start_clearance_m``) and walls (``start_wall_margin_m``) as
    the robot meets them while it drives. So the 0.70 m drives meet what rooms crowd into them (a
    ball before a wall, a chair behind a lying cylinder, two things at once), which a uniform
    placement seldom puts there; the labels still come from the physics alone. A separate
    sampler, so that every ``office`` record and seed keeps its rooms draw for draw.
    """

    start_clearance_m: Margin = 0.35
    start_wall_margin_m: Margin = 0.05
    ahead_share: Share = 0.5
    ahead_distance_range_m: SizeRange = (0.3, 1.6)
    ahead_half_angle_deg: HalfAngle = 80.0
