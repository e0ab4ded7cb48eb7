"""The simple kinds of scene object, and the boxes (parts) that composite ones are made of.

Each kind is a frozen, keyword-only dataclass declared with :func:`afford.validation.frozen`;
its first field ``kind`` is its name in JSON and has a fixed default. pydantic checks every
field on construction (from Python as from JSON) and raises :class:`afford.errors.InputError`
with the path to the value. Import them from :mod:`afford.sim.scene`, which gathers every kind.

Frame (REP-103): x forward, y left, z up; metres; yaw in degrees, counter-clockwise from above.

Bounds (checked on construction, docs/scenes.md): centres within |x|, |y| <= ``ARENA_HALF_M``
(50 m) and |z| <= ``MAX_HEIGHT_M`` (5 m); sizes in (0, ``MAX_SIZE_M``] (10 m); heights and
depths in (0, 5 m]; masses in [``MIN_MASS_KG``, ``MAX_MASS_KG``] = [1e-3, 1e4] kg; angles finite.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Strict

from afford.errors import InputError
from afford.sim.footprint import rotate
from afford.validation import Bool, Field, Float, Str, frozen

__all__ = [
    "Part",
    "part_at",
    "Box",
    "Sphere",
    "Cylinder",
    "Ramp",
    "Gap",
    "HangingBox",
    "ARENA_HALF_M",
    "MAX_SIZE_M",
    "MAX_HEIGHT_M",
    "MIN_MASS_KG",
    "MAX_MASS_KG",
]

# Physical bounds of every scene object (docs/scenes.md, "Bounds"). Finite but absurd values
# (a 1e308 m box, a 1e-300 kg ball) overflow the simulator or make it unstable; these bounds are
# far beyond anything the samplers draw (the robot is 0.43 m long) and refuse them by name.
#: Every centre lies within |x|, |y| <= ARENA_HALF_M of the robot's start, metres.
ARENA_HALF_M = 50.0
#: Every extent, radius, length, width and thickness is at most this, metres.
MAX_SIZE_M = 10.0
#: Every height above (or depth below) the floor is at most this, metres.
MAX_HEIGHT_M = 5.0
#: Masses lie in [MIN_MASS_KG, MAX_MASS_KG].
MIN_MASS_KG = 1e-3
MAX_MASS_KG = 1e4

#: A coordinate within the arena, metres.
Coordinate = Annotated[
    float, Strict(), Field(ge=-ARENA_HALF_M, le=ARENA_HALF_M, allow_inf_nan=False)
]
#: A height above the floor (a centre's z may be below it, down to -MAX_HEIGHT_M), metres.
Elevation = Annotated[
    float, Strict(), Field(ge=-MAX_HEIGHT_M, le=MAX_HEIGHT_M, allow_inf_nan=False)
]
#: A positive size (extent, radius, length, width, thickness), metres.
Size = Annotated[float, Strict(), Field(gt=0, le=MAX_SIZE_M, allow_inf_nan=False)]
#: A positive height above the floor (or depth below it), metres.
Height = Annotated[float, Strict(), Field(gt=0, le=MAX_HEIGHT_M, allow_inf_nan=False)]

XY = tuple[Coordinate, Coordinate]
XYZ = tuple[Coordinate, Coordinate, Elevation]
Extents2 = tuple[Size, Size]
Extents3 = tuple[Size, Size, Size]
Mass = Annotated[float, Strict(), Field(ge=MIN_MASS_KG, le=MAX_MASS_KG, allow_inf_nan=False)] | None
#: A slope strictly between flat and vertical, degrees.
Slope = Annotated[float, Strict(), Field(gt=0, lt=90, allow_inf_nan=False)]
#: A part's extent: derived from its object's sizes (a bar may be 0 long), metres.
PartSize = Annotated[float, Strict(), Field(ge=0, le=MAX_SIZE_M, allow_inf_nan=False)]


# -- parts of composite objects ----------------------------------------------------------------


@frozen
class Part:
    """One box of a composite object, in the world frame.

    Parameters
    ----------
    name : str
        Which part, e.g. ``"top"``, ``"leg0"``, ``"bar_x0"``.
    center : tuple of 3 float
        Centre of the box, metres, world frame.
    size : tuple of 3 float
        Full extents along the part's own x, y, z axes, metres, each in [0, MAX_SIZE_M].
    yaw_deg : float
        Rotation about world z, degrees.
    """

    name: Str
    # A part of an object at the arena's edge may reach past it: its centre is only finite.
    center: tuple[Float, Float, Float]
    size: tuple[PartSize, PartSize, PartSize]
    yaw_deg: Float


def part_at(
    name: str,
    origin: tuple[float, float],
    yaw_deg: float,
    local: tuple[float, float, float],
    size: tuple[float, float, float],
) -> Part:
    """A part at ``local`` (x, y in the object's frame, z above the floor) of an object."""
    dx, dy = rotate(local[0], local[1], yaw_deg)
    return Part(
        name=name, center=(origin[0] + dx, origin[1] + dy, local[2]), size=size, yaw_deg=yaw_deg
    )


# -- object kinds -----------------------------------------------------------------------------


@frozen
class Box:
    """A box resting on the floor; heavy, not pushable.

    Parameters
    ----------
    center : tuple of 2 float
        Footprint centre (x, y), metres.
    size : tuple of 3 float
        Full extents (sx, sy, sz), metres, along the box's axes before yaw; sz is its height.
    yaw_deg : float
        Rotation about z, degrees.
    mass_kg : float or None
        Mass; ``None`` lets the builder make it static or very heavy.
    """

    kind: Literal["box"] = "box"
    center: XY
    size: Extents3
    yaw_deg: Float = 0.0
    mass_kg: Mass = None


@frozen
class Sphere:
    """A ball resting on the floor; light, rolls away when pushed.

    Parameters
    ----------
    center : tuple of 2 float
        Contact point (x, y) on the floor, metres; the centre is at height ``radius``.
    radius : float
        Metres.
    mass_kg : float or None
        Mass; ``None`` takes the builder's light default.
    """

    kind: Literal["sphere"] = "sphere"
    center: XY
    radius: Size
    mass_kg: Mass = None


@frozen
class Cylinder:
    """A cylinder, upright (heavy, not pushable) or lying on the floor (rolls across its axis).

    Parameters
    ----------
    center : tuple of 2 float
        Footprint centre (x, y), metres.
    radius : float
        Metres.
    length : float
        Length along the axis, metres (the height when upright).
    lying : bool
        Whether the axis lies in the floor plane (centre at height ``radius``).
    axis_yaw_deg : float
        Direction of a lying cylinder's axis, degrees; 0 = along +x. Ignored when upright.
    mass_kg : float or None
        Mass; ``None`` takes the builder's default (heavy upright, rollable lying).
    """

    kind: Literal["cylinder"] = "cylinder"
    center: XY
    radius: Size
    length: Size
    lying: Bool = False
    axis_yaw_deg: Float = 0.0
    mass_kg: Mass = None


@frozen
class Ramp:
    """A static wedge on the floor.

    Parameters
    ----------
    center : tuple of 2 float
        Centre of the rectangular footprint (x, y), metres.
    width : float
        Extent across the ascent, metres.
    length : float
        Horizontal extent along the ascent, metres.
    slope_deg : float
        Slope of the top face, degrees, in (0, 90).
    yaw_deg : float
        Direction of ascent, degrees; 0 = rising along +x (the robot meets it head-on).
    """

    kind: Literal["ramp"] = "ramp"
    center: XY
    width: Size
    length: Size
    slope_deg: Slope
    yaw_deg: Float = 0.0

    def __post_init__(self) -> None:
        if not self.height <= MAX_HEIGHT_M:
            raise InputError(
                "slope_deg",
                self.slope_deg,
                f"the high edge length * tan(slope) = {self.height:.4g} m must be <= "
                f"{MAX_HEIGHT_M} m",
            )

    @property
    def height(self) -> float:
        """Height of the high edge, metres: ``length * tan(slope)``."""
        return self.length * math.tan(math.radians(self.slope_deg))


@frozen
class Gap:
    """A trench across the whole floor.

    Parameters
    ----------
    center : tuple of 2 float
        Any point on the trench's centre line (x, y), metres.
    width : float
        Extent across the trench, metres.
    depth : float
        Metres below the floor.
    yaw_deg : float
        Direction of the trench's normal, degrees; 0 = trench line perpendicular to x (met
        head-on by the robot).
    """

    kind: Literal["gap"] = "gap"
    center: XY
    width: Size
    depth: Height
    yaw_deg: Float = 0.0

    def offset_interval(self, yaw_deg: float | None = None) -> tuple[float, float]:
        """The trench's extent along its normal, ``(near, far)`` metres from the origin.

        Parameters
        ----------
        yaw_deg : float, optional
            Normal direction to measure along (default: this gap's own).
        """
        yaw = self.yaw_deg if yaw_deg is None else yaw_deg
        nx, ny = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        mid = self.center[0] * nx + self.center[1] * ny
        return mid - self.width / 2, mid + self.width / 2


@frozen
class HangingBox:
    """A box fixed in space (it does not fall).

    Parameters
    ----------
    center : tuple of 3 float
        Centre (x, y, z), metres.
    size : tuple of 3 float
        Full extents (sx, sy, sz), metres, before yaw.
    yaw_deg : float
        Rotation about z, degrees.
    """

    kind: Literal["hanging_box"] = "hanging_box"
    center: XYZ
    size: Extents3
    yaw_deg: Float = 0.0

    def parts(self) -> list[Part]:
        """The box itself as one :class:`Part`."""
        return [Part(name="box", center=self.center, size=self.size, yaw_deg=self.yaw_deg)]
