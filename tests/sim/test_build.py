"""The world as a composition of MjSpec builders: the robot, the floor, one function per kind,
and the scanner's static copy made by the same functions."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from afford.errors import InputError
from afford.sim.build import (
    SceneTarget,
    add_box,
    add_floor,
    add_object,
    add_scene_classes,
    set_physics_options,
    world_spec,
)
from afford.sim.robot import WHEEL_NAMES, RobotSpec
from afford.sim.robot_body import add_robot, robot_model_spec
from afford.sim.scene import Box, Cylinder, Gap, HangingBox, Ramp, Scene, Sphere, Table
from afford.sim.settings import SimConfig
from afford.sim.world import World

ALL_KINDS = Scene(
    objects=(
        Box(center=(1.0, 0.8), size=(0.3, 0.3, 0.3), yaw_deg=10.0),
        Box(center=(1.3, -0.8), size=(0.3, 0.2, 0.3), yaw_deg=20.0, mass_kg=3.0),
        Sphere(center=(0.5, 0.0), radius=0.1),
        Cylinder(center=(1.2, -0.2), radius=0.1, length=0.4),
        Cylinder(center=(0.7, 0.5), radius=0.08, length=0.5, lying=True, axis_yaw_deg=30.0),
        Ramp(center=(2.0, -1.0), width=0.6, length=0.8, slope_deg=15.0, yaw_deg=12.5),
        Gap(center=(3.0, 0.0), width=0.2, depth=0.3),
        HangingBox(center=(0.9, 0.0, 0.8), size=(0.1, 0.1, 0.1)),
        Table(center=(2.0, 1.5), height=0.6, top_size=(0.8, 0.6), variant="iron"),
    )
)


def geom_names(model: mujoco.MjModel) -> list[str]:
    return [model.geom(g).name for g in range(model.ngeom)]


def test_static_copy_holds_the_scene_geoms_where_they_stand_and_nothing_else():
    world = World(ALL_KINDS)
    world.settle()
    world.set_wheel_speeds(0.5, 0.5)  # push the ball: the copy must follow the moved objects
    mujoco.mj_step(world.model, world.data, nstep=200)
    frozen = world.static_copy().compile()
    frozen_data = mujoco.MjData(frozen)
    mujoco.mj_kinematics(frozen, frozen_data)
    assert frozen.nbody == 1 and frozen.njnt == 0 and frozen.nu == 0
    model = world.model
    scene_geoms = [g for g in range(model.ngeom) if model.geom_group[g] == 0]
    names = geom_names(frozen)
    assert names[:3] == ["floor0", "floor1", "gap0_bottom"]
    indices = [int(name[3:].split("_")[0]) for name in names[3:]]  # then in the scene's order
    assert indices == sorted(indices) and {2, 4} <= set(indices)  # free objects frozen in place
    assert set(geom_names(frozen)) == {model.geom(g).name for g in scene_geoms}
    moved = (
        world.data.xpos[model.body("obj2_sphere").id]
        - world.start_state.xpos[model.body("obj2_sphere").id]
    )
    assert np.hypot(*moved[:2]) > 0.05
    for g in scene_geoms:
        f = frozen.geom(model.geom(g).name).id
        assert frozen.geom_type[f] == model.geom_type[g]
        np.testing.assert_array_equal(frozen.geom_size[f], model.geom_size[g])
        np.testing.assert_array_equal(frozen.geom_aabb[f], model.geom_aabb[g])
        np.testing.assert_allclose(frozen_data.geom_xpos[f], world.data.geom_xpos[g], atol=1e-12)
        np.testing.assert_allclose(frozen_data.geom_xmat[f], world.data.geom_xmat[g], atol=1e-12)


def test_bodies_are_the_robot_first_then_the_free_objects_in_scene_order():
    # The order decides the solver's and so every bit of the trajectories (reference set).
    model = World(ALL_KINDS).model
    bodies = [model.body(b).name for b in range(model.nbody)]
    assert bodies == [
        "world",
        "robot",
        "scanner",
        *WHEEL_NAMES,
        "obj1_box",
        "obj2_sphere",
        "obj4_cylinder",
    ]
    world_geoms = [model.geom(g).name for g in range(model.ngeom) if model.geom_bodyid[g] == 0]
    assert world_geoms[:3] == ["floor0", "floor1", "gap0_bottom"]
    assert world_geoms[3:6] == ["obj0_box", "obj3_cylinder", "obj5_ramp"]


def axes(world: World, body_or_geom: str, name: str) -> np.ndarray:
    """Columns: the local axes of a body or geom in the world frame, (3, 3)."""
    table = world.data.xmat if body_or_geom == "body" else world.data.geom_xmat
    return table[getattr(world.model, body_or_geom)(name).id].reshape(3, 3)


def yaw_axis(deg: float) -> list[float]:
    return [math.cos(math.radians(deg)), math.sin(math.radians(deg)), 0.0]


def test_orientations_of_yawed_objects():
    world = World(ALL_KINDS)
    np.testing.assert_allclose(axes(world, "geom", "obj0_box")[:, 0], yaw_axis(10.0), atol=1e-12)
    np.testing.assert_allclose(axes(world, "body", "obj1_box")[:, 0], yaw_axis(20.0), atol=1e-8)
    # The lying cylinder's own axis (z) lies flat in the floor plane.
    assert abs(axes(world, "body", "obj4_cylinder")[2, 2]) < 1e-8


@pytest.mark.xfail(
    strict=True,
    reason="0.2.0 lays a lying cylinder's axis at -axis_yaw_deg (z-y-x Euler angles 0, 90, a "
    "turn the axis to (cos a, -sin a, 0)), mirrored from its footprint in the samplers and the "
    "top view; kept, because fixing it changes the recorded reference set and datasets",
)
def test_lying_cylinder_axis_lies_along_axis_yaw():
    world = World(ALL_KINDS)
    np.testing.assert_allclose(
        axes(world, "body", "obj4_cylinder")[:, 2], yaw_axis(30.0), atol=1e-8
    )


def test_numbers_enter_with_nine_significant_digits():
    # The precision 0.2.0's MJCF carried: what keeps the reference set bit-identical.
    world = World(Scene(objects=(Box(center=(1.234567890123, -0.5), size=(0.2, 0.2, 0.2)),)))
    assert world.model.geom("obj0_box").pos[0] == 1.23456789


def test_unknown_kind_is_refused_with_its_index():
    @dataclasses.dataclass
    class Teapot:
        kind: str = "teapot"

    spec = mujoco.MjSpec()
    target = SceneTarget(spec, SimConfig(), add_scene_classes(spec, SimConfig()))
    with pytest.raises(InputError, match=r"objects\[3\]\.kind"):
        add_object(target, 3, Teapot())


def test_the_robot_is_a_composition_of_its_own():
    alone = robot_model_spec(RobotSpec()).compile()
    assert alone.nbody == 1 + 1 + 1 + 6 and alone.nu == 6 and alone.nsensor == 6
    assert set(alone.geom_group) == {1}  # the scanner's self-view casts at group 1 alone
    spec = mujoco.MjSpec()
    add_robot(spec, RobotSpec(track_m=0.4))
    model = spec.compile()
    left, right = model.body("wheel_left0").pos[1], model.body("wheel_right0").pos[1]
    assert (left, right) == (0.2, -0.2)


def test_a_room_is_a_composition_of_the_same_functions():
    # Four walls around the robot and a ball: no scene spec involved, the same builders.
    sim = SimConfig()
    spec = mujoco.MjSpec()
    set_physics_options(spec, sim)
    target = SceneTarget(spec, sim, add_scene_classes(spec, sim))
    add_robot(spec, RobotSpec())
    add_floor(target, [])
    for k, (x, y, sx, sy) in enumerate(
        [(2.0, 0.0, 0.1, 4.0), (-2.0, 0.0, 0.1, 4.0), (0.0, 2.0, 4.0, 0.1), (0.0, -2.0, 4.0, 0.1)]
    ):
        add_box(target, f"wall{k}", Box(center=(x, y), size=(sx, sy, 1.0)))
    add_object(target, 0, Sphere(center=(0.6, 0.0), radius=0.1))
    model = spec.compile()
    data = mujoco.MjData(model)
    for name in WHEEL_NAMES:
        data.ctrl[model.actuator(name).id] = 0.5 / RobotSpec().wheel_radius_m
    mujoco.mj_step(model, data, nstep=400)
    assert not any(int(data.warning[i].number) for i in range(int(mujoco.mjtWarning.mjNWARNING)))
    ball = data.xpos[model.body("obj0_sphere").id]
    assert 0.7 < ball[0] < 2.0  # pushed ahead, stopped by the wall
    assert model.geom("wall0").size[2] == 0.5


def test_world_spec_is_the_worlds_model():
    scene = Scene(objects=(Sphere(center=(0.6, 0.2), radius=0.1),))
    world = World(scene)
    again = world_spec(scene, RobotSpec(), SimConfig()).compile()
    for field in (
        "body_pos",
        "body_quat",
        "body_mass",
        "geom_size",
        "geom_friction",
        "dof_armature",
    ):
        np.testing.assert_array_equal(getattr(world.model, field), getattr(again, field))
    assert world.model.opt.timestep == 0.005 and world.model.opt.enableflags & int(
        mujoco.mjtEnableBit.mjENBL_SLEEP
    )
