"""Scenes as plain data: the objects a robot meets, read from and written to JSON.

No MuJoCo here: the world builder (:mod:`afford.sim.world`) turns these dataclasses into MJCF.

Frame (REP-103): the robot's body centre sits on the floor at the origin, facing +x; x forward,
y left, z up; lengths in metres; angles in degrees, positive counter-clockwise seen from above.

Every object kind is a frozen, keyword-only dataclass with a class attribute ``kind`` (its name in
JSON). Construction validates every field and raises :class:`afford.errors.InputError` naming the
field; :meth:`Scene.from_dict` prefixes that name with the object's place, e.g. ``objects[2].size``.
See ``docs/scenes.md`` for the JSON format.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from afford._files import atomic_write_json, check_writable
from afford.behaviours import BEHAVIOUR_ANGLES_DEG, DRIVE_DISTANCE_M
from afford.errors import InputError

__all__ = [
    "Box",
    "Sphere",
    "Cylinder",
    "Ramp",
    "Gap",
    "HangingBox",
    "Table",
    "Chair",
    "Part",
    "SceneObject",
    "Scene",
    "OBJECT_KINDS",
    "load_scene",
    "save_scene",
    "footprint_corners",
    "bounding_radius",
    "object_to_dict",
    "object_from_dict",
    "draw_top_view",
    "save_top_view",
]

SCENE_FORMAT = "afford.scene"
SCENE_FORMAT_VERSION = 1

# Tolerance (degrees) within which two gaps count as parallel.
_PARALLEL_TOL_DEG = 1e-6


# -- field checks (they normalise in place: lists become tuples, ints become floats) ----------


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _number(obj: Any, name: str, *, positive: bool = False, non_negative: bool = False) -> float:
    value = getattr(obj, name)
    if not _is_number(value):
        raise InputError(name, value, "must be a number")
    if not math.isfinite(value):
        raise InputError(name, value, "must be finite")
    if positive and not value > 0:
        raise InputError(name, value, "must be positive")
    if non_negative and not value >= 0:
        raise InputError(name, value, "must not be negative")
    value = float(value)
    _set(obj, name, value)
    return value


def _vector(obj: Any, name: str, length: int, *, positive: bool = False) -> tuple[float, ...]:
    value = getattr(obj, name)
    if not isinstance(value, list | tuple):
        raise InputError(name, value, f"must be a list of {length} numbers")
    if len(value) != length:
        raise InputError(name, value, f"must have {length} elements, not {len(value)}")
    if not all(_is_number(v) for v in value):
        raise InputError(name, value, "every element must be a number")
    if not all(math.isfinite(v) for v in value):
        raise InputError(name, value, "every element must be finite")
    if positive and not all(v > 0 for v in value):
        raise InputError(name, value, "every element must be positive")
    out = tuple(float(v) for v in value)
    _set(obj, name, out)
    return out


def _mass(obj: Any) -> None:
    if obj.mass_kg is not None:
        _number(obj, "mass_kg", positive=True)


def _bool(obj: Any, name: str) -> None:
    value = getattr(obj, name)
    if not isinstance(value, bool):
        raise InputError(name, value, "must be true or false")


def _rotate(x: float, y: float, yaw_deg: float) -> tuple[float, float]:
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return c * x - s * y, s * x + c * y


# -- parts of composite objects ----------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class Part:
    """One box of a composite object, in the world frame.

    Parameters
    ----------
    name : str
        Which part, e.g. ``"top"``, ``"leg0"``, ``"bar_x0"``.
    center : tuple of 3 float
        Centre of the box, metres, world frame.
    size : tuple of 3 float
        Full extents along the part's own x, y, z axes, metres.
    yaw_deg : float
        Rotation about world z, degrees.
    """

    name: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw_deg: float


def _part(
    name: str,
    origin: tuple[float, float],
    yaw_deg: float,
    local: tuple[float, float, float],
    size: tuple[float, float, float],
) -> Part:
    dx, dy = _rotate(local[0], local[1], yaw_deg)
    return Part(
        name=name,
        center=(origin[0] + dx, origin[1] + dy, local[2]),
        size=tuple(float(s) for s in size),
        yaw_deg=yaw_deg,
    )


# -- object kinds -----------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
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

    kind: ClassVar[str] = "box"
    center: tuple[float, float]
    size: tuple[float, float, float]
    yaw_deg: float = 0.0
    mass_kg: float | None = None

    def __post_init__(self) -> None:
        _vector(self, "center", 2)
        _vector(self, "size", 3, positive=True)
        _number(self, "yaw_deg")
        _mass(self)


@dataclass(frozen=True, kw_only=True)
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

    kind: ClassVar[str] = "sphere"
    center: tuple[float, float]
    radius: float
    mass_kg: float | None = None

    def __post_init__(self) -> None:
        _vector(self, "center", 2)
        _number(self, "radius", positive=True)
        _mass(self)


@dataclass(frozen=True, kw_only=True)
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

    kind: ClassVar[str] = "cylinder"
    center: tuple[float, float]
    radius: float
    length: float
    lying: bool = False
    axis_yaw_deg: float = 0.0
    mass_kg: float | None = None

    def __post_init__(self) -> None:
        _vector(self, "center", 2)
        _number(self, "radius", positive=True)
        _number(self, "length", positive=True)
        _bool(self, "lying")
        _number(self, "axis_yaw_deg")
        _mass(self)


@dataclass(frozen=True, kw_only=True)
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

    kind: ClassVar[str] = "ramp"
    center: tuple[float, float]
    width: float
    length: float
    slope_deg: float
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        _vector(self, "center", 2)
        _number(self, "width", positive=True)
        _number(self, "length", positive=True)
        slope = _number(self, "slope_deg", positive=True)
        if not slope < 90.0:
            raise InputError("slope_deg", slope, "must be below 90 degrees")
        _number(self, "yaw_deg")

    @property
    def height(self) -> float:
        """Height of the high edge, metres: ``length * tan(slope)``."""
        return self.length * math.tan(math.radians(self.slope_deg))


@dataclass(frozen=True, kw_only=True)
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

    kind: ClassVar[str] = "gap"
    center: tuple[float, float]
    width: float
    depth: float
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        _vector(self, "center", 2)
        _number(self, "width", positive=True)
        _number(self, "depth", positive=True)
        _number(self, "yaw_deg")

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


@dataclass(frozen=True, kw_only=True)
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

    kind: ClassVar[str] = "hanging_box"
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        _vector(self, "center", 3)
        _vector(self, "size", 3, positive=True)
        _number(self, "yaw_deg")

    def parts(self) -> list[Part]:
        """The box itself as one :class:`Part`."""
        return [Part(name="box", center=self.center, size=self.size, yaw_deg=self.yaw_deg)]


TABLE_VARIANTS = ("wooden", "iron")


@dataclass(frozen=True, kw_only=True)
class Table:
    """A table: a top on four legs; the iron variant also has bars connecting its legs.

    Parameters
    ----------
    center : tuple of 2 float
        Footprint centre (x, y), metres.
    height : float
        Height of the top surface above the floor, metres.
    top_size : tuple of 2 float
        Extents of the top (sx, sy), metres, before yaw.
    top_thickness : float
        Metres.
    leg_thickness : float
        Side of the square legs, metres; legs sit flush with the top's corners.
    yaw_deg : float
        Rotation about z, degrees.
    variant : {"wooden", "iron"}
        ``"iron"`` adds four bars between the legs, one per side.
    bar_height : float or None
        Height of the bars' centre line above the floor, metres (iron only); ``None`` puts them
        half way up the legs.
    bar_thickness : float
        Side of the square bars, metres.
    """

    kind: ClassVar[str] = "table"
    center: tuple[float, float]
    height: float
    top_size: tuple[float, float]
    top_thickness: float = 0.03
    leg_thickness: float = 0.05
    yaw_deg: float = 0.0
    variant: str = "wooden"
    bar_height: float | None = None
    bar_thickness: float = 0.02

    def __post_init__(self) -> None:
        _vector(self, "center", 2)
        height = _number(self, "height", positive=True)
        top = _vector(self, "top_size", 2, positive=True)
        top_t = _number(self, "top_thickness", positive=True)
        leg = _number(self, "leg_thickness", positive=True)
        _number(self, "yaw_deg")
        if self.variant not in TABLE_VARIANTS:
            raise InputError("variant", self.variant, f"must be one of {', '.join(TABLE_VARIANTS)}")
        bar_t = _number(self, "bar_thickness", positive=True)
        if not top_t < height:
            raise InputError("top_thickness", top_t, "must be less than the height")
        if not 2 * leg <= min(top):
            raise InputError("leg_thickness", leg, "two legs must fit across the top")
        if self.bar_height is not None:
            if self.variant != "iron":
                raise InputError("bar_height", self.bar_height, "only iron tables have bars")
            bar_h = _number(self, "bar_height", positive=True)
            if not bar_t / 2 <= bar_h <= height - top_t - bar_t / 2:
                raise InputError("bar_height", bar_h, "bars must fit between floor and top")
        elif self.variant == "iron" and not bar_t < height - top_t:
            raise InputError("bar_thickness", bar_t, "bars must fit between floor and top")
        if self.variant == "iron" and not bar_t <= leg:
            raise InputError("bar_thickness", bar_t, "must not exceed leg_thickness")

    @property
    def resolved_bar_height(self) -> float | None:
        """Height of the bars' centre line (metres), or ``None`` for a wooden table."""
        if self.variant != "iron":
            return None
        if self.bar_height is None:
            return (self.height - self.top_thickness) / 2
        return self.bar_height

    def parts(self) -> list[Part]:
        """The top, four legs and (iron) four bars as world-frame boxes."""
        sx, sy = self.top_size
        t, leg = self.top_thickness, self.leg_thickness
        leg_h = self.height - t
        parts = [
            _part("top", self.center, self.yaw_deg, (0.0, 0.0, self.height - t / 2), (sx, sy, t))
        ]
        lx, ly = sx / 2 - leg / 2, sy / 2 - leg / 2
        for i, (px, py) in enumerate(((lx, ly), (-lx, ly), (-lx, -ly), (lx, -ly))):
            parts.append(
                _part(f"leg{i}", self.center, self.yaw_deg, (px, py, leg_h / 2), (leg, leg, leg_h))
            )
        bar_h = self.resolved_bar_height
        if bar_h is not None:
            b = self.bar_thickness
            # Bars run leg centre to leg centre, so they sink half a leg into each leg.
            for i, py in enumerate((ly, -ly)):
                parts.append(
                    _part(f"bar_x{i}", self.center, self.yaw_deg, (0.0, py, bar_h), (2 * lx, b, b))
                )
            for i, px in enumerate((lx, -lx)):
                parts.append(
                    _part(f"bar_y{i}", self.center, self.yaw_deg, (px, 0.0, bar_h), (b, 2 * ly, b))
                )
        return parts


@dataclass(frozen=True, kw_only=True)
class Chair:
    """A chair: seat on four legs and a backrest standing on the seat's back edge.

    At yaw 0 the backrest is at the seat's +x edge, so a chair ahead of the robot faces it.

    Parameters
    ----------
    center : tuple of 2 float
        Centre of the seat's footprint (x, y), metres.
    seat_height : float
        Height of the seat's top surface, metres.
    seat_size : tuple of 2 float
        Extents of the seat (sx, sy), metres, before yaw.
    back_height : float
        Height of the backrest above the seat, metres.
    leg_thickness : float
        Side of the square legs, metres.
    yaw_deg : float
        Rotation about z, degrees.
    """

    kind: ClassVar[str] = "chair"
    SEAT_THICKNESS_M: ClassVar[float] = 0.03
    BACK_THICKNESS_M: ClassVar[float] = 0.03

    center: tuple[float, float]
    seat_height: float = 0.45
    seat_size: tuple[float, float] = (0.42, 0.42)
    back_height: float = 0.45
    leg_thickness: float = 0.03
    yaw_deg: float = 0.0

    def __post_init__(self) -> None:
        _vector(self, "center", 2)
        seat_h = _number(self, "seat_height", positive=True)
        seat = _vector(self, "seat_size", 2, positive=True)
        _number(self, "back_height", positive=True)
        leg = _number(self, "leg_thickness", positive=True)
        _number(self, "yaw_deg")
        if not self.SEAT_THICKNESS_M < seat_h:
            raise InputError(
                "seat_height", seat_h, f"must exceed the seat thickness {self.SEAT_THICKNESS_M}"
            )
        if not 2 * max(leg, self.BACK_THICKNESS_M) <= min(seat):
            raise InputError("leg_thickness", leg, "two legs must fit across the seat")

    def parts(self) -> list[Part]:
        """The seat, four legs and backrest as world-frame boxes."""
        sx, sy = self.seat_size
        t, leg, back_t = self.SEAT_THICKNESS_M, self.leg_thickness, self.BACK_THICKNESS_M
        leg_h = self.seat_height - t
        parts = [
            _part(
                "seat", self.center, self.yaw_deg, (0.0, 0.0, self.seat_height - t / 2), (sx, sy, t)
            )
        ]
        lx, ly = sx / 2 - leg / 2, sy / 2 - leg / 2
        for i, (px, py) in enumerate(((lx, ly), (-lx, ly), (-lx, -ly), (lx, -ly))):
            parts.append(
                _part(f"leg{i}", self.center, self.yaw_deg, (px, py, leg_h / 2), (leg, leg, leg_h))
            )
        parts.append(
            _part(
                "back",
                self.center,
                self.yaw_deg,
                (sx / 2 - back_t / 2, 0.0, self.seat_height + self.back_height / 2),
                (back_t, sy, self.back_height),
            )
        )
        return parts


SceneObject = Box | Sphere | Cylinder | Ramp | Gap | HangingBox | Table | Chair

OBJECT_KINDS: dict[str, type] = {
    cls.kind: cls for cls in (Box, Sphere, Cylinder, Ramp, Gap, HangingBox, Table, Chair)
}


# -- footprints (used by the samplers and the drawing) ----------------------------------------


def footprint_corners(obj: SceneObject) -> list[tuple[float, float]]:
    """Corners of an object's rectangular footprint on the floor (world frame, metres).

    Spheres and upright cylinders give their bounding square (unrotated); gaps, which are
    unbounded, give a 2 m-long piece of the trench centred on ``center``.
    """
    cx, cy = obj.center[0], obj.center[1]
    if isinstance(obj, Box | HangingBox):
        hx, hy, yaw = obj.size[0] / 2, obj.size[1] / 2, obj.yaw_deg
    elif isinstance(obj, Sphere):
        hx = hy = obj.radius
        yaw = 0.0
    elif isinstance(obj, Cylinder):
        if obj.lying:
            hx, hy, yaw = obj.length / 2, obj.radius, obj.axis_yaw_deg
        else:
            hx = hy = obj.radius
            yaw = 0.0
    elif isinstance(obj, Ramp):
        hx, hy, yaw = obj.length / 2, obj.width / 2, obj.yaw_deg
    elif isinstance(obj, Gap):
        hx, hy, yaw = obj.width / 2, 1.0, obj.yaw_deg
    elif isinstance(obj, Table):
        hx, hy, yaw = obj.top_size[0] / 2, obj.top_size[1] / 2, obj.yaw_deg
    elif isinstance(obj, Chair):
        hx, hy, yaw = obj.seat_size[0] / 2, obj.seat_size[1] / 2, obj.yaw_deg
    else:
        raise TypeError(f"not a scene object: {obj!r}")
    out = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        dx, dy = _rotate(sx * hx, sy * hy, yaw)
        out.append((cx + dx, cy + dy))
    return out


def bounding_radius(obj: SceneObject) -> float:
    """Radius of a circle about ``obj.center`` containing the object's footprint, metres."""
    if isinstance(obj, Sphere) or (isinstance(obj, Cylinder) and not obj.lying):
        return obj.radius
    cx, cy = obj.center[0], obj.center[1]
    return max(math.hypot(x - cx, y - cy) for x, y in footprint_corners(obj))


# -- objects to and from JSON -----------------------------------------------------------------


def object_to_dict(obj: SceneObject) -> dict[str, Any]:
    """One object as a JSON-ready dict: ``{"kind": ..., <every field>}``."""
    out: dict[str, Any] = {"kind": obj.kind}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


def _prefixed(error: InputError, where: str) -> InputError:
    return InputError(f"{where}.{error.field}", error.value, error.reason)


def object_from_dict(data: Any, *, where: str = "object") -> SceneObject:
    """Build one object from its JSON dict, refusing unknown kinds, fields and bad values.

    Raises
    ------
    InputError
        Naming ``where`` and the field, e.g. ``objects[2].size``.
    """
    if not isinstance(data, dict):
        raise InputError(where, data, "must be a JSON object")
    if "kind" not in data:
        raise InputError(f"{where}.kind", None, "missing field")
    kind = data["kind"]
    if not isinstance(kind, str) or kind not in OBJECT_KINDS:
        raise InputError(
            f"{where}.kind", kind, f"unknown kind; expected one of {', '.join(OBJECT_KINDS)}"
        )
    cls = OBJECT_KINDS[kind]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for name in data:
        if name != "kind" and name not in fields:
            raise InputError(f"{where}.{name}", data[name], f"unknown field for {kind}")
    for name, f in fields.items():
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if required and name not in data:
            raise InputError(f"{where}.{name}", None, f"missing field for {kind}")
    values = {k: v for k, v in data.items() if k != "kind"}
    try:
        return cls(**values)
    except InputError as error:
        raise _prefixed(error, where) from None


# -- the scene --------------------------------------------------------------------------------


_OBJECT_TYPES = tuple(OBJECT_KINDS.values())


def _json_ready(value: Any, where: str) -> Any:
    """Check ``value`` is plain JSON (str keys, finite numbers); tuples become lists."""
    if value is None or isinstance(value, bool | str):
        return value
    if _is_number(value):
        if not math.isfinite(value):
            raise InputError(where, value, "must be finite")
        return value
    if isinstance(value, list | tuple):
        return [_json_ready(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise InputError(where, k, "keys must be strings")
            out[k] = _json_ready(v, f"{where}.{k}")
        return out
    raise InputError(where, value, "must be plain JSON data")


@dataclass(frozen=True, kw_only=True)
class Scene:
    """A scene: the objects in front of the robot, and where they came from.

    Parameters
    ----------
    objects : tuple of scene objects
        :class:`Box`, :class:`Sphere`, :class:`Cylinder`, :class:`Ramp`, :class:`Gap`,
        :class:`HangingBox`, :class:`Table`, :class:`Chair`. Gaps must be parallel (same yaw,
        modulo 180 deg) and must not overlap.
    name : str
        Free text.
    sampler : str or None
        Name of the sampler that made it (``None`` for a hand-made scene).
    params : dict or None
        The sampler's resolved parameters (plain JSON data).
    """

    objects: tuple[SceneObject, ...] = ()
    name: str = ""
    sampler: str | None = None
    params: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.objects, list | tuple):
            raise InputError("objects", self.objects, "must be a list of objects")
        _set(self, "objects", tuple(self.objects))
        for i, obj in enumerate(self.objects):
            if not isinstance(obj, _OBJECT_TYPES):
                raise InputError(f"objects[{i}]", obj, "not a scene object")
        if not isinstance(self.name, str):
            raise InputError("name", self.name, "must be a string")
        if self.sampler is not None and not isinstance(self.sampler, str):
            raise InputError("sampler", self.sampler, "must be a string or null")
        if self.params is not None:
            if not isinstance(self.params, Mapping):
                raise InputError("params", self.params, "must be a JSON object or null")
            _set(self, "params", _json_ready(self.params, "params"))
        self._check_gaps()

    def _check_gaps(self) -> None:
        gaps = [(i, o) for i, o in enumerate(self.objects) if isinstance(o, Gap)]
        if not gaps:
            return
        first_i, first = gaps[0]
        seen: list[tuple[int, tuple[float, float]]] = []
        for i, gap in gaps:
            turn = (gap.yaw_deg - first.yaw_deg) % 180.0
            if min(turn, 180.0 - turn) > _PARALLEL_TOL_DEG:
                raise InputError(
                    f"objects[{i}].yaw_deg",
                    gap.yaw_deg,
                    f"gaps must be parallel; objects[{first_i}] has yaw {first.yaw_deg} (mod 180)",
                )
            near, far = gap.offset_interval(first.yaw_deg)
            for j, (other_near, other_far) in seen:
                if near < other_far and other_near < far:
                    raise InputError(
                        f"objects[{i}].center",
                        list(gap.center),
                        f"gap overlaps the gap objects[{j}]",
                    )
            seen.append((i, (near, far)))

    def gaps(self) -> list[Gap]:
        """The scene's gaps, in order."""
        return [o for o in self.objects if isinstance(o, Gap)]

    def to_dict(self) -> dict[str, Any]:
        """The scene as a JSON-ready dict."""
        return {
            "format": SCENE_FORMAT,
            "format_version": SCENE_FORMAT_VERSION,
            "name": self.name,
            "sampler": self.sampler,
            "params": None if self.params is None else json.loads(json.dumps(self.params)),
            "objects": [object_to_dict(o) for o in self.objects],
        }

    @classmethod
    def from_dict(cls, data: Any) -> Scene:
        """Build a scene from its dict, refusing anything malformed.

        Keys ``format``, ``format_version`` and ``versions`` (written by :func:`save_scene`) are
        checked or ignored; ``objects`` is required; ``name``, ``sampler``, ``params`` optional.

        Raises
        ------
        InputError
            Naming the bad field, e.g. ``objects[2].size``.
        """
        if not isinstance(data, dict):
            raise InputError("scene", data, "must be a JSON object")
        known = {"format", "format_version", "versions", "name", "sampler", "params", "objects"}
        for key in data:
            if key not in known:
                raise InputError(key, data[key], "unknown field of a scene")
        if "format" in data and data["format"] != SCENE_FORMAT:
            raise InputError("format", data["format"], f"must be {SCENE_FORMAT!r}")
        if "format_version" in data and data["format_version"] != SCENE_FORMAT_VERSION:
            raise InputError(
                "format_version",
                data["format_version"],
                f"unsupported; this afford reads {SCENE_FORMAT_VERSION}",
            )
        if "objects" not in data:
            raise InputError("objects", None, "missing field")
        raw = data["objects"]
        if not isinstance(raw, list):
            raise InputError("objects", raw, "must be a list of objects")
        objects = tuple(object_from_dict(o, where=f"objects[{i}]") for i, o in enumerate(raw))
        return cls(
            objects=objects,
            name=data.get("name", ""),
            sampler=data.get("sampler"),
            params=data.get("params"),
        )

    def to_json(self) -> str:
        """The scene as indented JSON text."""
        return json.dumps(self.to_dict(), indent=2) + "\n"

    @classmethod
    def from_json(cls, text: str) -> Scene:
        """Parse a scene from JSON text.

        Raises
        ------
        InputError
            If the text is not JSON or does not describe a valid scene.
        """
        try:
            # NaN and Infinity are let through so the field check names them.
            data = json.loads(text)
        except (json.JSONDecodeError, ValueError) as error:
            raise InputError("scene", _short(text), f"not JSON: {error}") from None
        return cls.from_dict(data)


def _short(text: Any) -> Any:
    return text[:40] if isinstance(text, str) else text


def load_scene(path: str | os.PathLike) -> Scene:
    """Read a scene from a JSON file.

    Raises
    ------
    InputError
        If the file is missing, unreadable, not JSON, or not a valid scene (field ``scene``
        for the file as a whole, otherwise the bad field's path).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("scene", str(path), "no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError("scene", str(path), f"cannot read: {error}") from None
    try:
        return Scene.from_json(text)
    except InputError as error:
        if error.field == "scene":
            raise InputError("scene", str(path), error.reason) from None
        raise


def save_scene(scene: Scene, path: str | os.PathLike, *, overwrite: bool = False) -> Path:
    """Write a scene as JSON atomically, with :func:`afford.versions` recorded.

    Raises
    ------
    InputError
        If ``path`` exists and ``overwrite`` is false, or its folder does not exist.
    """
    from afford import versions

    path = check_writable(path, overwrite=overwrite)
    data = scene.to_dict()
    data["versions"] = versions()
    return atomic_write_json(path, data)


# -- top view ---------------------------------------------------------------------------------

BEHAVIOUR_DISTANCE_M = DRIVE_DISTANCE_M

_FILL = {
    "box": "#8c6d4f",
    "sphere": "#4f7cac",
    "cylinder": "#7a5c99",
    "ramp": "#b8a040",
    "gap": "#303030",
    "hanging_box": "#c06060",
    "table": "#9c7a54",
    "chair": "#6a8f5a",
}


def _plot_bounds(
    scene: Scene, robot_footprint: tuple[float, float], trajectories: Any
) -> tuple[float, float, float, float]:
    xs = [-robot_footprint[0] / 2, robot_footprint[0] / 2]
    ys = [-robot_footprint[1] / 2, robot_footprint[1] / 2]
    for a in BEHAVIOUR_ANGLES_DEG:
        xs.append(BEHAVIOUR_DISTANCE_M * math.cos(math.radians(a)))
        ys.append(BEHAVIOUR_DISTANCE_M * math.sin(math.radians(a)))
    for obj in scene.objects:
        if isinstance(obj, Gap):
            xs.append(obj.center[0])
            ys.append(obj.center[1])
            continue
        for x, y in footprint_corners(obj):
            xs.append(x)
            ys.append(y)
    for path in trajectories or ():
        for x, y in path:
            xs.append(float(x))
            ys.append(float(y))
    margin = 0.15
    return min(xs) - margin, max(xs) + margin, min(ys) - margin, max(ys) + margin


def draw_top_view(
    ax: Any,
    scene: Scene,
    *,
    robot_footprint: tuple[float, float] = (0.43, 0.38),
    trajectories: Any = None,
    outcomes: Any = None,
) -> Any:
    """Draw a scene from above on a matplotlib ``Axes`` (x up the page is not used: x right).

    Every object's footprint is drawn (hanging boxes hatched, gaps as shaded bands across the
    plotted area, ramps with an arrow uphill, tables and chairs by their parts), the robot at
    the origin facing +x, the seven behaviour directions (rotate ``(i - 3) * 20`` deg, then
    0.7 m forward; positive = left), and optional trajectories.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    scene : Scene
        What to draw.
    robot_footprint : tuple of 2 float
        The robot's (length, width) in metres, centred on the origin.
    trajectories : sequence of (T, 2) arrays, optional
        Body-centre paths (x, y) in metres, e.g. one per behaviour.
    outcomes : sequence of bool, optional
        One per trajectory: green for success, red for failure (grey when absent).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``.
    """
    import numpy as np
    from matplotlib import patches

    x0, x1, y0, y1 = _plot_bounds(scene, robot_footprint, trajectories)
    span = 2.0 * (abs(x0) + abs(x1) + abs(y0) + abs(y1)) + 10.0

    def rect(cx: float, cy: float, sx: float, sy: float, yaw: float, **style: Any) -> Any:
        # Rectangle anchored at its lower-left corner, rotated about its centre.
        dx, dy = _rotate(-sx / 2, -sy / 2, yaw)
        return patches.Rectangle((cx + dx, cy + dy), sx, sy, angle=yaw, **style)

    for obj in scene.objects:
        colour = _FILL[obj.kind]
        cx, cy = obj.center[0], obj.center[1]
        # The look of a solid object seen from above; some kinds change a detail of it.
        solid = {"facecolor": colour, "edgecolor": "black", "lw": 0.6, "alpha": 0.85, "zorder": 2}
        if isinstance(obj, Gap):
            # A band across the whole plot: a very long rectangle along the trench line.
            band = {**solid, "alpha": 0.35, "edgecolor": colour, "lw": 0.8, "zorder": 1}
            ax.add_patch(rect(cx, cy, obj.width, span, obj.yaw_deg, **band))
        elif isinstance(obj, Box):
            ax.add_patch(rect(cx, cy, obj.size[0], obj.size[1], obj.yaw_deg, **solid))
        elif isinstance(obj, HangingBox):
            hatched = {
                "facecolor": "none",
                "edgecolor": colour,
                "hatch": "////",
                "lw": 0.8,
                "zorder": 3,
            }
            ax.add_patch(rect(cx, cy, obj.size[0], obj.size[1], obj.yaw_deg, **hatched))
            ax.annotate(
                f"z={obj.center[2]:.2f}",
                (cx, cy),
                fontsize=5,
                ha="center",
                va="center",
                color=colour,
                zorder=6,
            )
        elif isinstance(obj, Sphere):
            ax.add_patch(patches.Circle((cx, cy), obj.radius, **solid))
        elif isinstance(obj, Cylinder):
            if obj.lying:
                ax.add_patch(
                    rect(
                        cx,
                        cy,
                        obj.length,
                        2 * obj.radius,
                        obj.axis_yaw_deg,
                        **{**solid, "alpha": 0.6},
                    )
                )
            else:
                ax.add_patch(patches.Circle((cx, cy), obj.radius, **{**solid, "lw": 1.2}))
        elif isinstance(obj, Ramp):
            ax.add_patch(
                rect(cx, cy, obj.length, obj.width, obj.yaw_deg, **{**solid, "alpha": 0.5})
            )
            ux, uy = _rotate(obj.length * 0.35, 0.0, obj.yaw_deg)
            ax.annotate(
                "",
                xy=(cx + ux, cy + uy),
                xytext=(cx - ux, cy - uy),
                zorder=3,
                arrowprops={"arrowstyle": "->", "color": "black", "lw": 1.0},
            )
            ax.annotate(
                f"{obj.slope_deg:.0f}°", (cx, cy), fontsize=6, ha="center", va="bottom", zorder=6
            )
        else:  # Table, Chair: their parts, tops faint so legs show through
            for part in obj.parts():
                top = part.name in ("top", "seat")
                ax.add_patch(
                    rect(
                        part.center[0],
                        part.center[1],
                        part.size[0],
                        part.size[1],
                        part.yaw_deg,
                        facecolor=colour,
                        edgecolor="black",
                        lw=0.4,
                        alpha=0.25 if top else 0.9,
                        zorder=2 if top else 3,
                    )
                )

    length, width = robot_footprint
    ax.add_patch(
        patches.Rectangle(
            (-length / 2, -width / 2),
            length,
            width,
            facecolor="#dddddd",
            edgecolor="black",
            lw=1.0,
            zorder=4,
        )
    )
    ax.annotate(
        "",
        xy=(length / 2, 0.0),
        xytext=(0.0, 0.0),
        zorder=5,
        arrowprops={"arrowstyle": "->", "color": "black", "lw": 1.2},
    )
    for i, angle in enumerate(BEHAVIOUR_ANGLES_DEG):
        ex, ey = _rotate(BEHAVIOUR_DISTANCE_M, 0.0, angle)
        ax.plot([0.0, ex], [0.0, ey], ls=":", color="0.45", lw=0.8, zorder=4)
        ax.annotate(
            str(i),
            (ex * 1.06, ey * 1.06),
            fontsize=6,
            ha="center",
            va="center",
            color="0.3",
            zorder=6,
        )

    for k, path in enumerate(trajectories or ()):
        xy = np.asarray(path, dtype=float).reshape(-1, 2)
        if outcomes is None or k >= len(outcomes):
            colour = "0.5"
        else:
            colour = "#2e9e44" if bool(outcomes[k]) else "#d62728"
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.4, zorder=5)

    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel("y (m, left)")
    ax.set_title(scene.name or (scene.sampler or "scene"), fontsize=8)
    ax.grid(True, lw=0.3, alpha=0.5)
    return ax


def save_top_view(
    scene: Scene, path: str | os.PathLike, *, overwrite: bool = False, dpi: int = 150, **kw: Any
) -> Path:
    """Write :func:`draw_top_view` of ``scene`` to a PNG atomically (no pyplot state).

    Parameters
    ----------
    overwrite : bool
        Replace an existing file.
    dpi : int
        Resolution.
    **kw
        Passed to :func:`draw_top_view` (``trajectories``, ``outcomes``, ``robot_footprint``).

    Raises
    ------
    InputError
        If ``path`` exists and ``overwrite`` is false, or its folder does not exist.
    """
    from matplotlib.figure import Figure

    from afford._files import atomic_savefig

    path = check_writable(path, overwrite=overwrite, field="--png")
    figure = Figure(figsize=(6, 5))
    ax = figure.add_subplot()
    draw_top_view(ax, scene, **kw)
    figure.tight_layout()
    return atomic_savefig(path, figure, dpi=dpi)
