"""Navigation in simulation: motions from the current state, the oracle's tries, repeated scans."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afford.behaviours import BEHAVIOUR_ANGLES_DEG
from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.sim.execution import (
    BUDGET_TURN_DEG,
    EFFECT_NAMES,
    rotation_budget_s,
    run_behaviour,
    run_motion,
)
from afford.sim.navigation import PUSHED_M, MotionOutcome, NavigationSim
from afford.sim.scanner import StaticScene, cast_rays
from afford.sim.scene import Box, Gap, Scene, Sphere
from afford.sim.settings import SimConfig
from afford.sim.world import World

FORWARD = 3
BALL = Sphere(center=(0.6, 0.0), radius=0.15)
# A box ahead on the right: the right turns are blocked, going forward and left are free.
BLOCKED_RIGHT = Scene(objects=(Box(center=(0.45, -0.55), size=(0.5, 0.5, 0.5)),))
QUIET = ScannerSpec(noise_sigma_m=0.0)


def effect(result, name):
    return float(result.effect[EFFECT_NAMES.index(name)])


def settled(objects=()):
    world = World(Scene(objects=tuple(objects)))
    world.settle()
    return world


# -- run_motion ---------------------------------------------------------------------------------


@pytest.mark.parametrize("index", [0, 3, 5])
def test_run_behaviour_is_run_motion_at_the_behaviours_angle(index):
    world = settled([BALL])
    behaviour = run_behaviour(world, index)
    motion = run_motion(world, BEHAVIOUR_ANGLES_DEG[index], index=index)
    assert behaviour.reason == motion.reason and behaviour.index == motion.index == index
    assert np.array_equal(behaviour.effect, motion.effect)
    assert np.array_equal(behaviour.trajectory, motion.trajectory)
    assert behaviour.as_dict()["rotate_deg"] == BEHAVIOUR_ANGLES_DEG[index]


@pytest.mark.parametrize("angle", [30.0, -45.0])
def test_a_turn_in_place_succeeds_and_stays_in_place(angle):
    result = run_motion(settled(), angle, drive_m=0.0)
    assert result.success and result.reason == "success" and result.index == -1
    assert effect(result, "rotation_deg") == pytest.approx(angle, abs=3.0)
    # No drive: the body turned about itself (skid steering wobbles it a few cm at most).
    assert abs(effect(result, "final_x_m")) < 0.05 and abs(effect(result, "final_y_m")) < 0.05
    assert effect(result, "encoder_distance_m") == pytest.approx(0.0, abs=0.02)
    assert result.drive_m == 0.0 and result.rotate_deg == angle


def test_a_turn_beyond_the_behaviours_gets_its_budget_in_proportion():
    sim = SimConfig()
    assert rotation_budget_s(sim, BUDGET_TURN_DEG) == rotation_budget_s(sim, -20) == 4.0
    assert rotation_budget_s(sim, -140.0) == pytest.approx(4.0 * 140 / 60)
    # A slowed turn (wheels at 0.2 m/s: about 5 s for 140 deg, as against a scraping corner)
    # runs past the behaviours' 4 s and fits its own budget (with 4 s it stopped at 124 deg).
    slow = SimConfig(turn_speed_m_s=0.2)
    world = World(Scene(), sim=slow)
    world.settle()
    result = run_motion(world, 140.0, drive_m=0.0)
    assert result.success, result.reason
    assert effect(result, "duration_s") > slow.rotate_budget_s


def test_a_blocked_long_turn_still_ends_early():
    walls = [Box(center=(0.0, y), size=(1.2, 0.1, 0.6)) for y in (0.26, -0.26)]
    result = run_motion(settled(walls), 140.0, drive_m=0.0)
    assert not result.success
    # The stuck check ends it long before its 9.3 s budget.
    assert effect(result, "duration_s") < SimConfig().rotate_budget_s


def test_a_heading_between_two_behaviours():
    result = run_motion(settled(), 10.0)
    assert result.success, result.reason
    assert effect(result, "rotation_deg") == pytest.approx(10.0, abs=2.0)
    assert effect(result, "forward_m") == pytest.approx(0.70, abs=0.05)
    assert result.as_dict()["rotate_deg"] == 10.0


def test_the_back_off_drives_backwards_and_a_wall_behind_stops_it():
    result = run_motion(settled(), 0.0, drive_m=-0.25)
    assert result.success, result.reason
    assert effect(result, "forward_m") == pytest.approx(-0.25, abs=0.04)
    assert abs(effect(result, "lateral_m")) < 0.03
    assert effect(result, "encoder_distance_m") == pytest.approx(-0.25, abs=0.02)
    # A wall 0.1 m behind the rear bumper (the body is 0.43 m long): the back-off fails.
    blocked = run_motion(
        settled([Box(center=(-0.37, 0.0), size=(0.1, 1.0, 0.6))]), 0.0, drive_m=-0.25
    )
    assert not blocked.success
    assert blocked.reason in ("blocked_drive", "short")


def test_a_turn_in_place_blocked_by_a_wall_beside_fails():
    # Walls touching both sides of the chassis leave no room to turn.
    walls = [Box(center=(0.0, y), size=(1.2, 0.1, 0.6)) for y in (0.26, -0.26)]
    result = run_motion(settled(walls), 60.0, drive_m=0.0)
    assert not result.success
    assert result.reason in ("blocked_rotation", "heading")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"rotate_deg": float("nan")}, "rotate_deg"),
        ({"rotate_deg": 200.0}, "rotate_deg"),
        ({"rotate_deg": 0.0, "drive_m": -0.6}, "drive_m"),
        ({"rotate_deg": 0.0, "drive_m": float("inf")}, "drive_m"),
    ],
)
def test_bad_motions_are_refused(kwargs, field):
    with pytest.raises(InputError) as error:
        run_motion(settled(), **kwargs)
    assert error.value.field == field


# -- NavigationSim ------------------------------------------------------------------------------


def test_two_forward_motions_compose():
    sim = NavigationSim(Scene(objects=()))
    first = sim.execute(0.0)
    second = sim.execute(0.0)
    assert isinstance(first, MotionOutcome) and first.success and second.success
    assert second.start_pose == first.end_pose
    assert sim.pose().x == pytest.approx(1.40, abs=0.06)
    assert abs(sim.pose().y) < 0.05
    assert first.distance_m == pytest.approx(0.70, abs=0.05)
    assert first.trajectory.shape[1] == 3 and first.trajectory[0, 0] == pytest.approx(0.0, abs=1e-3)
    assert second.trajectory[0, 0] == pytest.approx(first.end_pose.x, abs=1e-9)
    assert not first.terminal and not sim.done
    assert first.as_dict()["end_pose"]["x"] == first.end_pose.x


def test_a_pushed_ball_stays_where_it_went():
    sim = NavigationSim(Scene(objects=(BALL,)))
    start = sim.object_positions()["obj0_sphere"]
    pushed = sim.execute(0.0)
    assert pushed.success and pushed.pushed == ("obj0_sphere",)
    moved = sim.object_displacements_m()["obj0_sphere"]
    assert moved > 0.5
    # The next motion starts where the last ended: the ball is not put back. (It may still be
    # rolling, so it may count as moved during the turn too: no settle between motions.)
    sim.execute(90.0, 0.0)
    now = sim.object_positions()["obj0_sphere"]
    assert np.hypot(*(now - start)[:2]) >= moved - 1e-9
    assert sim.object_displacements_m()["obj0_sphere"] > PUSHED_M


def test_try_behaviours_restores_the_state_bit_for_bit():
    sim = NavigationSim(BLOCKED_RIGHT)
    sim.execute(20.0, 0.0)  # somewhere off the start state, objects and robot in motion history
    data = sim.world.data
    fields = ("qpos", "qvel", "act", "ctrl", "qacc_warmstart", "xpos", "xquat", "tree_asleep")
    before = {f: getattr(data, f).copy() for f in fields}
    time_before = data.time
    truly = sim.try_behaviours()
    after = sim.world.data
    for f in fields:
        assert np.array_equal(getattr(after, f), before[f]), f
    assert after.time == time_before
    # ... so the next motion is the same as in a twin run that never tried anything.
    twin = NavigationSim(BLOCKED_RIGHT)
    twin.execute(20.0, 0.0)
    ours, theirs = sim.execute(0.0), twin.execute(0.0)
    assert np.array_equal(ours.trajectory, theirs.trajectory)
    assert ours.end_pose == theirs.end_pose
    assert ours == theirs  # outcomes compare by value, arrays element by element
    assert ours != sim.execute(0.0)
    assert truly.dtype == bool and truly.shape == (7,)


def test_try_behaviours_agrees_with_executing_each_behaviour():
    truly = NavigationSim(BLOCKED_RIGHT).try_behaviours()
    executed = [NavigationSim(BLOCKED_RIGHT).execute(a).success for a in BEHAVIOUR_ANGLES_DEG]
    assert truly.tolist() == executed
    assert truly.tolist() == [False, False, True, True, True, True, True]
    only = NavigationSim(BLOCKED_RIGHT).try_behaviours(indices=[0, 3])
    assert only.tolist() == [truly[0], False, False, truly[3], False, False, False]
    with pytest.raises(ValueError, match="0..6"):
        NavigationSim(BLOCKED_RIGHT).try_behaviours(indices=[7])


def test_scans_are_reproducible_for_a_seed():
    def run(seed):
        sim = NavigationSim(Scene(objects=(BALL,)), seed=seed)
        first = sim.scan()
        sim.execute(0.0)
        return first, sim.scan()

    a, b = run(4), run(4)
    assert a[0].shape == (360, 360) and a[0].dtype == np.float32
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    c = run(5)
    assert not np.array_equal(a[0], c[0])
    # One stream across the run: the second scan's noise is not the first's again.
    assert not np.array_equal(a[0], a[1])


def test_scans_after_pushing_equal_a_fresh_static_copy():
    sim = NavigationSim(
        Scene(objects=(BALL, Box(center=(1.5, 0.8), size=(0.4, 0.4, 0.4)))), scanner=QUIET
    )
    sim.execute(0.0)
    sim.execute(-20.0)
    world = sim.world
    fresh = cast_rays(world, QUIET, static=StaticScene(world, closed_form_boxes=True))
    assert np.array_equal(sim.scan(raw=True), fresh.astype(np.float32))
    # ... and the exploration's scan path (a fresh copy cast with mj_multiRay), to rounding.
    np.testing.assert_allclose(sim.scan(raw=True), cast_rays(world, QUIET), rtol=0, atol=1e-6)


def test_a_fall_ends_the_run():
    sim = NavigationSim(Scene(objects=(Gap(center=(0.6, 0.0), width=0.5, depth=0.4),)))
    outcome = sim.execute(0.0)
    assert outcome.reason == "fell" and outcome.terminal and not outcome.success
    assert sim.done
    with pytest.raises(RuntimeError, match="ended"):
        sim.execute(0.0)
    with pytest.raises(RuntimeError, match="ended"):
        sim.try_behaviours()


def test_a_blocked_motion_is_not_terminal():
    sim = NavigationSim(Scene(objects=(Box(center=(0.6, 0.0), size=(0.2, 1.0, 0.5)),)))
    outcome = sim.execute(0.0)
    assert not outcome.success and not outcome.terminal and not sim.done
    assert outcome.reason in ("blocked_drive", "short")
    assert sim.execute(90.0, 0.0).success


def test_the_world_is_built_once():
    sim = NavigationSim(Scene(objects=(BALL,)))
    model = sim.world.model
    sim.scan()
    sim.execute(0.0)
    sim.try_behaviours()
    assert sim.world.model is model
    assert isinstance(sim.world.data, mujoco.MjData)


def test_a_run_in_a_room_starts_at_its_start_and_its_walls_stop_it():
    from afford.geometry import angles_deg
    from afford.sim.room import Room, Start

    room = Scene(room=Room(size_m=(3.0, 2.0)), start=Start(x=0.3, y=0.0, yaw_deg=90.0))
    sim = NavigationSim(room, scanner=QUIET)
    start = sim.pose()
    assert (start.x, start.y, start.yaw_deg) == pytest.approx((0.3, 0.0, 90.0), abs=1e-3)
    # The wall's inner face at y = 1.0, seen straight ahead from the scanner 0.14 m before the
    # body centre.
    alpha, beta = angles_deg(QUIET)
    row, col = np.argmin(np.abs(beta)), np.argmin(np.abs(alpha - 90.0))
    assert sim.scan()[row, col] == pytest.approx(1.0 - 0.14, abs=0.01)
    first = sim.execute(0.0)
    assert first.success and first.end_pose.y == pytest.approx(0.70, abs=0.05)
    second = sim.execute(0.0)
    assert not second.success and not second.terminal
    assert sim.pose().y < 1.0 - 0.2  # the front stopped at the wall
