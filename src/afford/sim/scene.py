"""Scenes as plain data: the objects a robot meets, as validated frozen dataclasses.

No MuJoCo here: the world builder (:mod:`afford.sim.world`) turns these dataclasses into a model.
Scene files are read and written by :mod:`afford.io.scenes`; the top view is drawn by
:mod:`afford.sim.plot`; footprints live in :mod:`afford.sim.footprint` (re-exported here).

Frame (REP-103): the robot's body centre sits on the floor at the origin, facing +x (or at the
scene's ``start`` pose, in its ``room``: :mod:`afford.sim.room`); x forward, y left, z up;
lengths in metres; angles in degrees, positive counter-clockwise seen from above.

Every object kind (simple ones in :mod:`afford.sim.objects`, tables and chairs in
:mod:`afford.sim.furniture`, all gathered here) is a frozen, keyword-only dataclass declared with
:func:`afford.validation.frozen`, whose first field ``kind`` (its name in JSON) has a fixed
default. pydantic checks every field on construction, from Python as from JSON, and raises
:class:`afford.errors.InputError` naming the path, e.g. ``objects[2].size[1]: must be > 0.0``.
Checks across fields live in ``__post_init__``. See ``docs/scenes.md`` for the JSON format.
"""

from __future__ import annotations

import json
from typing import Annotated, Any

from pydantic import JsonValue

from afford.errors import InputError
from afford.sim.footprint import bounding_radius, footprint_corners
from afford.sim.furniture import TABLE_VARIANTS, Chair, Table
from afford.sim.objects import Box, Cylinder, Gap, HangingBox, Part, Ramp, Sphere
from afford.sim.room import Room, Start, check_start_in_room
from afford.validation import Field, Str, frozen, to_dict, validate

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
    "AnySceneObject",
    "Scene",
    "Room",
    "Start",
    "OBJECT_KINDS",
    "TABLE_VARIANTS",
    "SCENE_FORMAT",
    "SCENE_FORMAT_VERSION",
    "MAX_OBJECTS",
    "MAX_JSON_DEPTH",
    "json_depth",
    "footprint_corners",
    "bounding_radius",
    "object_to_dict",
    "object_from_dict",
]

SCENE_FORMAT = "afford.scene"
SCENE_FORMAT_VERSION = 1

#: The most objects a scene holds: the samplers draw at most 12; a scene of thousands of objects
#: takes the simulator minutes and then fails in MuJoCo, so it is refused up front.
MAX_OBJECTS = 100
#: The deepest nesting of lists and objects a scene document may have (a scene needs 4; its
#: ``params`` a few more): deeper JSON is refused before Python's recursion limit is reached.
MAX_JSON_DEPTH = 32

# Tolerance (degrees) within which two gaps count as parallel.
PARALLEL_TOLERANCE_DEG = 1e-6

SceneObject = Box | Sphere | Cylinder | Ramp | Gap | HangingBox | Table | Chair
#: Any scene object, told apart by its ``kind`` (in JSON: which class to build).
AnySceneObject = Annotated[SceneObject, Field(discriminator="kind")]

OBJECT_KINDS: dict[str, type] = {
    cls.kind: cls for cls in (Box, Sphere, Cylinder, Ramp, Gap, HangingBox, Table, Chair)
}


def object_to_dict(obj: SceneObject) -> dict[str, Any]:
    """One object as a JSON-ready dict: ``{"kind": ..., <every field>}``."""
    return to_dict(obj)


def object_from_dict(data: Any, *, where: str = "object") -> SceneObject:
    """Build one object from its JSON dict, refusing unknown kinds, fields and bad values.

    Raises
    ------
    InputError
        Naming the path under ``where``, e.g. ``objects[2].size[1]``.
    """
    return validate(AnySceneObject, data, where=where)


# -- the scene --------------------------------------------------------------------------------


@frozen
class Scene:
    """A scene: the objects in front of the robot, and where they came from.

    Parameters
    ----------
    objects : tuple of scene objects
        :class:`Box`, :class:`Sphere`, :class:`Cylinder`, :class:`Ramp`, :class:`Gap`,
        :class:`HangingBox`, :class:`Table`, :class:`Chair`; at most :data:`MAX_OBJECTS` (100).
        Gaps must be parallel (same yaw, modulo 180 deg) and must not overlap.
    name : str
        Free text.
    sampler : str or None
        Name of the sampler that made it (``None`` for a hand-made scene).
    params : dict or None
        The sampler's resolved parameters (plain JSON data: lists, not tuples).
    room : Room or None
        The walls around the scene (``None``: an open floor). With a room, every object's
        centre lies inside it.
    start : Start or None
        The robot's start pose (``None``: at the origin facing +x). In a room, the robot's
        footprint (0.43 x 0.38 m at the start's yaw) lies inside it, clear of the walls.
    """

    objects: Annotated[tuple[AnySceneObject, ...], Field(max_length=MAX_OBJECTS)] = ()
    name: Str = ""
    sampler: Str | None = None
    params: dict[str, JsonValue] | None = None
    room: Room | None = None
    start: Start | None = None

    def __post_init__(self) -> None:
        if self.room is not None:
            self._check_in_room(self.room)
        self._check_gaps()

    def _check_in_room(self, room: Room) -> None:
        if self.start is not None:
            check_start_in_room(self.start, room)
        x0, x1, y0, y1 = room.bounds()
        for i, obj in enumerate(self.objects):
            if not room.contains(obj.center[0], obj.center[1]):
                raise InputError(
                    f"objects[{i}].center",
                    list(obj.center),
                    f"must lie inside the room (x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}])",
                )

    def _check_gaps(self) -> None:
        # Gaps cut one floor into strips, so they must be parallel and apart.
        gaps = [(i, o) for i, o in enumerate(self.objects) if isinstance(o, Gap)]
        if not gaps:
            return
        first_i, first = gaps[0]
        seen: list[tuple[int, tuple[float, float]]] = []
        for i, gap in gaps:
            turn = (gap.yaw_deg - first.yaw_deg) % 180.0
            if min(turn, 180.0 - turn) > PARALLEL_TOLERANCE_DEG:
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
        """The scene as a JSON-ready dict (format ``afford.scene``, version 1).

        ``room`` and ``start`` are written only when set, so that a scene without them (every
        scene before rooms existed) reads and writes exactly as it did.
        """
        out: dict[str, Any] = {
            "format": SCENE_FORMAT,
            "format_version": SCENE_FORMAT_VERSION,
            "name": self.name,
            "sampler": self.sampler,
            "params": None if self.params is None else to_dict(self.params),
        }
        if self.room is not None:
            out["room"] = to_dict(self.room)
        if self.start is not None:
            out["start"] = to_dict(self.start)
        out["objects"] = [object_to_dict(o) for o in self.objects]
        return out

    @classmethod
    def from_dict(cls, data: Any) -> Scene:
        """Build a scene from its dict, refusing anything malformed.

        Keys ``format`` and ``format_version`` are checked when present, ``versions`` (written
        by :func:`afford.io.scenes.save_scene`) is ignored; ``objects`` is required; ``name``,
        ``sampler``, ``params``, ``room`` and ``start`` are optional.

        Raises
        ------
        InputError
            Naming the path to the bad value, e.g. ``objects[2].size[1]``.
        """
        if not isinstance(data, dict):
            raise InputError("scene", data, "must be a JSON object")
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
        header = ("format", "format_version", "versions")
        return validate(cls, {k: v for k, v in data.items() if k not in header})

    def to_json(self) -> str:
        """The scene as indented JSON text."""
        return json.dumps(self.to_dict(), indent=2) + "\n"

    @classmethod
    def from_json(cls, text: str) -> Scene:
        """Parse a scene from JSON text.

        Raises
        ------
        InputError
            If the text is not JSON or nests deeper than :data:`MAX_JSON_DEPTH` (field
            ``scene``), or does not describe a valid scene.
        """
        shown = text[:40] if isinstance(text, str) else text
        try:
            # NaN and Infinity are let through so the field check names them.
            data = json.loads(text)
        except (json.JSONDecodeError, ValueError) as error:
            raise InputError("scene", shown, f"not JSON: {error}") from None
        except RecursionError:
            raise InputError("scene", shown, f"nests deeper than {MAX_JSON_DEPTH} levels") from None
        if json_depth(data, MAX_JSON_DEPTH) > MAX_JSON_DEPTH:
            raise InputError("scene", shown, f"nests deeper than {MAX_JSON_DEPTH} levels")
        return cls.from_dict(data)


def json_depth(data: Any, limit: int) -> int:
    """How deeply lists and dicts nest in ``data`` (a scalar is 0), counted up to ``limit + 1``.

    Iterative, so a document nested far beyond Python's recursion limit is measured safely.
    """
    deepest = 0
    stack = [(data, 1)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict):
            node = list(node.values())
        if not isinstance(node, list | tuple):
            continue
        deepest = max(deepest, depth)
        if deepest > limit:
            return deepest
        stack.extend((child, depth + 1) for child in node)
    return deepest
