"""A scene spec (plain data) composed into a MuJoCo model spec (``mujoco.MjSpec``).

A world is a composition: :func:`world_spec` sets the physics options and the scene's default
classes, adds the robot (:func:`afford.sim.robot_body.add_robot`), the floor (:func:`add_floor`) and
each object through the function of its kind (:data:`OBJECT_BUILDERS`). The static copy the
scanner casts its rays in (:func:`static_scene_spec`: no robot, every free object frozen where
it stands) is built by the same functions, told the free objects' poses.

Heavy objects that the robot cannot move (boxes, upright cylinders, ramps, hanging boxes,
furniture) are static geoms unless given a ``mass_kg``: the robot's torque limit already keeps
it from shoving them, and static geoms cost the solver nothing. Spheres and lying cylinders are
free bodies. A scene with gaps gets a floor of boxes with the trenches cut out; otherwise the
floor is a plane. A scene with a room gets its four walls (:func:`add_walls`: static boxes
``wall0``..``wall3`` of class ``object``, so the scanner's static copy sees them as objects),
and the robot stands at the scene's ``start`` pose when it has one.

Numbers enter the spec rounded to 9 significant digits, the precision 0.2.0 wrote its MJCF with,
so that the compiled models, and every episode recorded in them, stay bit-identical
(tests/sim/test_reference.py); the frozen poses of the static copy are exact.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import mujoco
import numpy as np

from afford.errors import InputError
from afford.sim.robot import RobotSpec
from afford.sim.robot_body import add_robot
from afford.sim.settings import SimConfig

__all__ = [
    "OBJECT_BUILDERS",
    "FreePoses",
    "SceneTarget",
    "add_box",
    "add_cylinder",
    "add_floor",
    "add_furniture",
    "add_hanging_box",
    "add_object",
    "add_objects",
    "add_ramp",
    "add_scene_classes",
    "add_sphere",
    "add_walls",
    "place_robot",
    "set_physics_options",
    "static_scene_spec",
    "world_spec",
]

#: Free body name -> (world position (3,), unit quaternion (4,)): where to freeze each free object.
FreePoses = Mapping[str, tuple[Sequence[float], Sequence[float]]]

#: Beyond the scanner's 8 m in every direction: the half-extent of a floor made of boxes (m).
FLOOR_REACH_M = 12.0


def _as_written(*values: float) -> list[float]:
    """``values`` to 9 significant digits (see the module's docstring)."""
    return [float(f"{v:.9g}") for v in values]


@dataclasses.dataclass
class SceneTarget:
    """Where the scene's objects go: a world spec, its default classes and, for the static
    copy, the poses at which free objects are frozen.

    Attributes
    ----------
    spec : mujoco.MjSpec
    sim : SimConfig
        Default masses of balls and lying cylinders.
    classes : dict of str to mujoco.MjsDefault
        The default classes ``floor``, ``object`` and ``ramp`` (:func:`add_scene_classes`).
    frozen : FreePoses or None
        None: free objects become free bodies. Otherwise each becomes a static geom in the
        world body at its pose here.
    """

    spec: mujoco.MjSpec
    sim: SimConfig
    classes: dict[str, mujoco.MjsDefault]
    frozen: FreePoses | None = None

    def add_static(self, name: str, cls: str, **geom: Any) -> mujoco.MjsGeom:
        """A geom of default class ``cls`` in the world body (keyword arguments: its fields)."""
        return self.spec.worldbody.add_geom(default=self.classes[cls], name=name, **geom)

    def add_free(
        self,
        name: str,
        centre: Sequence[float],
        mass_kg: float,
        *,
        euler_deg: Sequence[float] = (0.0, 0.0, 0.0),
        eulerseq: str = "xyz",
        **geom: Any,
    ) -> None:
        """A free body (free joint and one ``object`` geom) at ``centre`` and the orientation of
        the intrinsic Euler angles ``euler_deg`` in the order ``eulerseq``; or, in the static
        copy, the same geom frozen at its pose."""
        if self.frozen is not None:
            position, quat = self.frozen[name]
            # Exact: the frozen copy must stand where the body is.
            self.add_static(
                name,
                "object",
                pos=[float(v) for v in position],
                quat=[float(v) for v in quat],
                **geom,
            )
            return
        # The spec's euler sequence is one for the whole model (a lying cylinder turns z-y-x,
        # everything else x-y-z), so each free body gets its quaternion.
        quat = np.zeros(4)
        mujoco.mju_euler2Quat(quat, np.radians(np.asarray(euler_deg, dtype=float)), eulerseq)
        body = self.spec.worldbody.add_body(
            name=name, pos=_as_written(*centre), quat=_as_written(*quat)
        )
        body.add_freejoint(name=name)
        body.add_geom(
            default=self.classes["object"], name=name, mass=_as_written(mass_kg)[0], **geom
        )


def set_physics_options(spec: mujoco.MjSpec, sim: SimConfig) -> None:
    """Solver, integrator, timestep, sleeping and the arena size of the physics model."""
    option = spec.option
    option.timestep = _as_written(sim.timestep_s)[0]
    option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    option.iterations = 50
    option.ls_iterations = 20
    option.sleep_tolerance = _as_written(sim.sleep_tolerance)[0]
    if sim.sleep:
        option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    spec.memory = 20 * 1024 * 1024


def add_scene_classes(spec: mujoco.MjSpec, sim: SimConfig) -> dict[str, mujoco.MjsDefault]:
    """The contact softness of every geom, and the default classes ``floor``, ``object`` and
    ``ramp`` (friction, colour; ramps win contacts with priority 3, over wheels and chassis)."""
    main = spec.default
    main.geom.solref = [0.02, 1.0]
    main.geom.solimp = [0.9, 0.95, 0.001, 0.5, 2.0]
    classes = {}
    for name, friction, rgba, priority in (
        ("floor", sim.floor_friction, (0.6, 0.6, 0.6, 1.0), 0),
        ("object", sim.object_friction, (0.3, 0.5, 0.8, 1.0), 0),
        ("ramp", sim.ramp_friction, (0.7, 0.6, 0.4, 1.0), 3),
    ):
        cls = spec.add_default(name, main)
        cls.geom.condim = 3
        cls.geom.friction = [*_as_written(friction), 0.005, 0.0001]
        cls.geom.priority = priority
        cls.geom.rgba = list(rgba)
        classes[name] = cls
    return classes


def add_floor(target: SceneTarget, gaps: Sequence[Any], reach: float = FLOOR_REACH_M) -> None:
    """The floor: a plane, or, with gaps (all parallel, at the first gap's yaw), boxes between
    the trenches (``floor<k>``) and a bottom under each trench (``gap<k>_bottom``), reaching
    ``reach`` metres from the origin each way."""
    if not gaps:
        target.add_static("floor", "floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05])
        return
    yaw = gaps[0].yaw_deg
    normal = np.array([math.cos(math.radians(yaw)), math.sin(math.radians(yaw))])
    intervals = sorted(
        (
            float(np.dot(g.center, normal)) - g.width / 2,
            float(np.dot(g.center, normal)) + g.width / 2,
            g.depth,
        )
        for g in gaps
    )
    deepest = max(depth for _, _, depth in intervals)
    edges = [-reach] + [e for lo, hi, _ in intervals for e in (lo, hi)] + [reach]
    thickness = deepest + 0.05
    for k in range(0, len(edges), 2):
        lo, hi = edges[k], edges[k + 1]
        centre_xy = normal * ((lo + hi) / 2)
        _add_static_box(
            target,
            f"floor{k // 2}",
            (*centre_xy, -thickness / 2),
            ((hi - lo) / 2, reach, thickness / 2),
            yaw,
            cls="floor",
        )
    for k, (lo, hi, depth) in enumerate(intervals):
        centre_xy = normal * ((lo + hi) / 2)
        _add_static_box(
            target,
            f"gap{k}_bottom",
            (*centre_xy, -depth - 0.025),
            ((hi - lo) / 2 + 0.01, reach, 0.025),
            yaw,
            cls="floor",
        )


def _add_static_box(
    target: SceneTarget,
    name: str,
    centre: Sequence[float],
    half: Sequence[float],
    yaw_deg: float,
    cls: str = "object",
) -> None:
    target.add_static(
        name,
        cls,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=_as_written(*centre),
        size=_as_written(*half),
        euler=[0.0, 0.0, *_as_written(yaw_deg)],
    )


def add_box(target: SceneTarget, name: str, box: Any) -> None:
    """A box standing on the floor: static, or a free body when it has a ``mass_kg``."""
    sx, sy, sz = box.size
    centre = (box.center[0], box.center[1], sz / 2)
    half = (sx / 2, sy / 2, sz / 2)
    if box.mass_kg is None:
        _add_static_box(target, name, centre, half, box.yaw_deg)
        return
    target.add_free(
        name,
        centre,
        box.mass_kg,
        euler_deg=(0.0, 0.0, box.yaw_deg),
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=_as_written(*half),
    )


def add_sphere(target: SceneTarget, name: str, sphere: Any) -> None:
    """A ball on the floor: always a free body (``sim.sphere_mass_kg`` unless given)."""
    mass = target.sim.sphere_mass_kg if sphere.mass_kg is None else sphere.mass_kg
    target.add_free(
        name,
        (sphere.center[0], sphere.center[1], sphere.radius),
        mass,
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[*_as_written(sphere.radius), 0.0, 0.0],
    )


def add_cylinder(target: SceneTarget, name: str, cylinder: Any) -> None:
    """An upright cylinder (static unless it has a ``mass_kg``) or a lying one (a free body,
    ``sim.lying_cylinder_mass_kg`` unless given, its axis at ``axis_yaw_deg``)."""
    size = [*_as_written(cylinder.radius, cylinder.length / 2), 0.0]
    cylinder_type = mujoco.mjtGeom.mjGEOM_CYLINDER
    x, y = cylinder.center[0], cylinder.center[1]
    if not cylinder.lying:
        centre = (x, y, cylinder.length / 2)
        if cylinder.mass_kg is None:
            target.add_static(
                name, "object", type=cylinder_type, pos=_as_written(*centre), size=size
            )
        else:
            target.add_free(name, centre, cylinder.mass_kg, type=cylinder_type, size=size)
        return
    mass = target.sim.lying_cylinder_mass_kg if cylinder.mass_kg is None else cylinder.mass_kg
    # The cylinder's own axis is z: tip it onto the floor (about y), then yaw it.
    target.add_free(
        name,
        (x, y, cylinder.radius),
        mass,
        euler_deg=(0.0, 90.0, cylinder.axis_yaw_deg),
        eulerseq="zyx",
        type=cylinder_type,
        size=size,
    )


def add_ramp(target: SceneTarget, name: str, ramp: Any) -> None:
    """A wedge rising along its length to ``slope_deg`` (a convex mesh of its own name)."""
    half_l, half_w = ramp.length / 2, ramp.width / 2
    # A wedge thinner than 1 mm is floor to the robot; keep its hull non-degenerate.
    height = max(ramp.length * math.tan(math.radians(ramp.slope_deg)), 1e-3)
    vertices = [
        (-half_l, -half_w, 0),
        (-half_l, half_w, 0),
        (half_l, -half_w, 0),
        (half_l, half_w, 0),
        (half_l, -half_w, height),
        (half_l, half_w, height),
    ]
    target.spec.add_mesh(name=name, uservert=_as_written(*np.ravel(vertices)))
    target.add_static(
        name,
        "ramp",
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=name,
        pos=_as_written(ramp.center[0], ramp.center[1], 0.0),
        euler=[0.0, 0.0, *_as_written(ramp.yaw_deg)],
    )


def add_hanging_box(target: SceneTarget, name: str, box: Any) -> None:
    """A static box in the air, at its given centre."""
    sx, sy, sz = box.size
    _add_static_box(target, name, box.center, (sx / 2, sy / 2, sz / 2), box.yaw_deg)


def add_furniture(target: SceneTarget, name: str, furniture: Any) -> None:
    """A table or chair: each of its ``parts()`` a static box ``<name>_<part>``."""
    for part in furniture.parts():
        half = tuple(s / 2 for s in part.size)
        _add_static_box(target, f"{name}_{part.name}", part.center, half, part.yaw_deg)


def _add_nothing(target: SceneTarget, name: str, obj: Any) -> None:
    """Gaps shape the floor (:func:`add_floor`), they add no geom of their own."""


#: The function that adds each kind of scene object: ``builder(target, name, obj)``.
OBJECT_BUILDERS: dict[str, Callable[[SceneTarget, str, Any], None]] = {
    "box": add_box,
    "sphere": add_sphere,
    "cylinder": add_cylinder,
    "ramp": add_ramp,
    "hanging_box": add_hanging_box,
    "table": add_furniture,
    "chair": add_furniture,
    "gap": _add_nothing,
}


def add_walls(target: SceneTarget, room: Any) -> None:
    """A room's four walls (:meth:`afford.sim.room.Room.walls`): static boxes of class
    ``object`` in the world body, named ``wall0``..``wall3``."""
    for part in room.walls():
        half = tuple(s / 2 for s in part.size)
        _add_static_box(target, part.name, part.center, half, part.yaw_deg)


def _floor_reach(room: Any) -> float:
    """How far a floor of boxes reaches: past the scanner's range, and past a room's walls."""
    if room is None:
        return FLOOR_REACH_M
    x0, x1, y0, y1 = room.outer_bounds()
    return max(FLOOR_REACH_M, math.hypot(max(abs(x0), abs(x1)), max(abs(y0), abs(y1))) + 1.0)


def add_object(target: SceneTarget, index: int, obj: Any) -> None:
    """Add the scene's object number ``index``, named ``obj<index>_<kind>``."""
    kind = getattr(obj, "kind", None)
    builder = OBJECT_BUILDERS.get(kind) if isinstance(kind, str) else None
    if builder is None:
        raise InputError(f"objects[{index}].kind", kind, "is not a kind the world can build")
    builder(target, f"obj{index}_{kind}", obj)


def add_objects(target: SceneTarget, scene: Any) -> None:
    """The floor (shaped by the scene's gaps), the room's walls if it has a room, then every
    object in the scene's order."""
    objects = list(getattr(scene, "objects", ()))
    room = getattr(scene, "room", None)
    gaps = [obj for obj in objects if getattr(obj, "kind", None) == "gap"]
    add_floor(target, gaps, _floor_reach(room))
    if room is not None:
        add_walls(target, room)
    for index, obj in enumerate(objects):
        add_object(target, index, obj)


def place_robot(body: mujoco.MjsBody, start: Any) -> None:
    """Stand the robot's root ``body`` on the floor at ``start`` (x, y, yaw_deg): its free
    joint starts from this pose."""
    half_yaw = math.radians(start.yaw_deg) / 2
    body.pos = [float(start.x), float(start.y), 0.0]
    body.quat = [math.cos(half_yaw), 0.0, 0.0, math.sin(half_yaw)]


def world_spec(scene: Any, robot: RobotSpec, sim: SimConfig) -> mujoco.MjSpec:
    """The whole world for ``scene``, the robot at the scene's ``start`` pose (by default at
    the origin facing +x).

    Bodies are numbered in the order they are added: the robot first, then the free objects
    (the static geoms all sit in the world body).
    """
    spec = mujoco.MjSpec()
    spec.modelname = "afford_scene"
    set_physics_options(spec, sim)
    classes = add_scene_classes(spec, sim)
    body = add_robot(spec, robot)
    start = getattr(scene, "start", None)
    # Without a start pose the spec is left exactly as before (bit-identical episodes).
    if start is not None:
        place_robot(body, start)
    add_objects(SceneTarget(spec, sim, classes), scene)
    return spec


def static_scene_spec(scene: Any, sim: SimConfig, poses: FreePoses) -> mujoco.MjSpec:
    """``scene`` without the robot, every free object frozen at ``poses``: all geoms static.

    The same geoms as :func:`world_spec` (the same functions add them): a model to cast rays
    in, never to step.
    """
    spec = mujoco.MjSpec()
    spec.modelname = "afford_scene_frozen"
    classes = add_scene_classes(spec, sim)
    add_objects(SceneTarget(spec, sim, classes, frozen=poses), scene)
    return spec
