"""The world's behaviour on small hand-made scenes: outcomes come from the physics alone."""

from __future__ import annotations

import numpy as np
import pytest

from afford.sim.episode import run_episode
from afford.sim.execution import EFFECT_NAMES, run_behaviour
from afford.sim.scene import Box, Cylinder, Gap, HangingBox, Ramp, Scene, Sphere
from afford.sim.world import World

FORWARD = 3  # behaviour 3: no rotation, straight ahead


def outcome(objects, behaviour=FORWARD):
    world = World(Scene(objects=tuple(objects)))
    world.settle()
    return world, run_behaviour(world, behaviour)


def effect(result, name):
    return float(result.effect[EFFECT_NAMES.index(name)])


def test_empty_floor_all_seven_succeed():
    result = run_episode(Scene(), seed=0)
    assert result.success.all(), result.reasons
    rotation = result.effects[:, EFFECT_NAMES.index("rotation_deg")]
    np.testing.assert_allclose(rotation, [-60, -40, -20, 0, 20, 40, 60], atol=3.0)
    forward = result.effects[:, EFFECT_NAMES.index("forward_m")]
    assert np.all(forward > 0.6) and np.all(forward < 0.8)


def test_heavy_box_ahead_blocks_forward_but_not_the_sharp_turns():
    result = run_episode(Scene(objects=(Box(center=(0.65, 0.0), size=(0.3, 0.5, 0.4)),)), seed=0)
    assert not result.success[3]
    assert result.success[0] and result.success[6]
    assert result.reasons[3] in ("blocked_drive", "short")


def test_ball_ahead_is_pushed_away():
    world, result = outcome([Sphere(center=(0.55, 0.0), radius=0.12)])
    assert result.success, result.reason
    world.restore_state(world.start_state)
    start = world.object_positions()["obj0_sphere"]
    run_behaviour(world, FORWARD)
    moved = world.object_positions()["obj0_sphere"] - start
    assert np.hypot(moved[0], moved[1]) > 0.2


def test_lying_cylinder_across_the_path_rolls_along_it_does_not():
    _, across = outcome(
        [Cylinder(center=(0.55, 0.0), radius=0.1, length=0.6, lying=True, axis_yaw_deg=90.0)]
    )
    assert across.success, across.reason
    _, along = outcome(
        [Cylinder(center=(0.75, 0.0), radius=0.1, length=0.6, lying=True, axis_yaw_deg=0.0)]
    )
    assert not along.success


def test_upright_cylinder_ahead_blocks():
    _, result = outcome([Cylinder(center=(0.55, 0.0), radius=0.1, length=0.5)])
    assert not result.success


@pytest.mark.parametrize(("slope_deg", "climbable"), [(5.0, True), (30.0, False)])
def test_ramp_head_on(slope_deg, climbable):
    ramp = Ramp(center=(0.3 + 0.75, 0.0), width=1.0, length=1.5, slope_deg=slope_deg)
    _, result = outcome([ramp])
    assert result.success is climbable, (result.reason, result.effect)
    if climbable:
        assert effect(result, "rise_m") > 0.01


@pytest.mark.parametrize(("width_m", "crossable"), [(0.05, True), (0.40, False)])
def test_gap_head_on(width_m, crossable):
    _, result = outcome([Gap(center=(0.5, 0.0), width=width_m, depth=0.4)])
    assert result.success is crossable, (result.reason, result.effect)
    if not crossable:
        assert result.reason in ("fell", "tipped", "blocked_drive", "short")


def test_hanging_box_high_above_passes_at_body_height_blocks():
    _, high = outcome([HangingBox(center=(0.6, 0.0, 0.75), size=(0.2, 0.3, 0.15))])
    assert high.success, high.reason
    _, low = outcome([HangingBox(center=(0.6, 0.0, 0.3), size=(0.2, 0.3, 0.15))])
    assert not low.success


def test_same_scene_and_seed_identical_image_and_outcomes():
    scene = Scene(
        objects=(
            Sphere(center=(0.6, 0.2), radius=0.1),
            Box(center=(0.9, -0.3), size=(0.2, 0.3, 0.3), yaw_deg=20.0),
        )
    )
    first = run_episode(scene, seed=5)
    second = run_episode(scene, seed=5)
    assert np.array_equal(first.range_image, second.range_image)
    assert np.array_equal(first.success, second.success)
    assert np.array_equal(first.effects, second.effects)
    other = run_episode(scene, seed=6)
    assert not np.array_equal(first.range_image, other.range_image)  # the noise differs


def test_behaviours_start_from_the_same_state():
    world = World(Scene(objects=(Sphere(center=(0.5, 0.0), radius=0.1),)))
    world.settle()
    first = run_behaviour(world, FORWARD)
    run_behaviour(world, 0)
    again = run_behaviour(world, FORWARD)
    assert np.array_equal(first.effect, again.effect)


def test_affordances_are_relative_to_the_body():
    # A bar at 0.52-0.57 m: the default robot (0.48 m tall) drives under it, a taller one not.
    from afford.sim.robot import RobotSpec

    bar = Scene(objects=(HangingBox(center=(0.6, 0.0, 0.545), size=(0.1, 1.0, 0.05)),))
    default = World(bar)
    default.settle()
    assert run_behaviour(default, FORWARD).success
    tall_robot = RobotSpec(scanner_housing_size_m=(0.12, 0.16, 0.30))
    assert tall_robot.height_m > 0.55
    tall = World(bar, robot=tall_robot)
    tall.settle()
    assert not run_behaviour(tall, FORWARD).success


def test_the_control_loop_reads_what_the_world_accessors_read():
    # The monitor inlines World.pose / tilt_deg / wheel_angles for speed; it must agree.
    world = World(Scene(objects=(Sphere(center=(0.5, 0.1), radius=0.08),)))
    world.settle()
    result = run_behaviour(world, 5)
    pose = world.pose()
    assert tuple(result.trajectory[-1]) == (pose.x, pose.y, pose.yaw_deg)
    effect = dict(zip(EFFECT_NAMES, result.effect, strict=True))
    start = world.start_state
    radius, track = world.robot.wheel_radius_m, world.robot.track_m
    delta = (world.wheel_angles() - start.qpos[world.wheel_qpos]) * radius
    left, right = delta[:3].mean(), delta[3:].mean()
    assert effect["encoder_distance_m"] == pytest.approx((left + right) / 2, abs=1e-12)
    assert effect["encoder_rotation_deg"] == pytest.approx(
        np.degrees((right - left) / track), abs=1e-9
    )
    assert effect["max_tilt_deg"] >= world.tilt_deg() - 1e-12
