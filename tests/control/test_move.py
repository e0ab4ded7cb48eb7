"""The move behaviours' controller on plain numbers: commands, odometry and stop decisions."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from afford.control.attitude import quat_yaw_deg, tilt_from_up_z_deg, wrap_deg
from afford.control.move import MotionMonitor, drive_speeds, rotate_speeds, skid_odometry


def test_controller_imports_no_simulator():
    code = (
        "import sys, afford.control.move, afford.control.attitude; "
        "print('mujoco' in sys.modules, 'afford.sim' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["False", "False"]


def test_rotation_turns_towards_the_error_and_slows_down_near_it():
    assert rotate_speeds(30.0, 0.35) == (-0.35, 0.35)  # left turn: right side forward
    assert rotate_speeds(-7.5, 0.4) == (0.2, -0.2)  # half speed at half the slow-down angle
    left, right = rotate_speeds(0.3, 0.4)
    assert (left, right) == (-0.1, 0.1)  # never under a quarter of the turn speed


def test_drive_holds_the_heading_and_slows_down_at_the_end():
    assert drive_speeds(0.5, 0.0, 0.5) == (0.5, 0.5)
    assert drive_speeds(0.05, 0.0, 0.5) == (0.25, 0.25)
    assert drive_speeds(0.001, 0.0, 0.5) == (0.15, 0.15)  # a tenth of the way: 30 % floor
    left, right = drive_speeds(0.5, -2.0, 0.5)  # drifted left of the target: steer right
    assert left == pytest.approx(0.54) and right == pytest.approx(0.46)
    assert drive_speeds(0.5, 90.0, 0.5) == (0.35, 0.65)  # the correction is clipped


def test_skid_odometry():
    assert skid_odometry([0.1, 0.1, 0.1, 0.1, 0.1, 0.1], 0.28) == pytest.approx((0.1, 0.0))
    distance, rotation = skid_odometry([-0.014] * 3 + [0.014] * 3, 0.28)
    assert distance == pytest.approx(0.0, abs=1e-15)
    assert rotation == pytest.approx(math.degrees(0.1))


def test_attitude_angles():
    half = math.radians(30.0) / 2
    assert quat_yaw_deg(math.cos(half), 0.0, 0.0, math.sin(half)) == pytest.approx(30.0)
    assert tilt_from_up_z_deg(math.cos(math.radians(25.0))) == pytest.approx(25.0)
    assert tilt_from_up_z_deg(1.0000000002) == 0.0  # rounding above 1 is not a domain error
    assert wrap_deg(190.0) == -170.0 and wrap_deg(-180.0) == -180.0


def monitor(**kw):
    limits = dict(
        stuck_window=3,
        stuck_distance_m=0.005,
        stuck_angle_deg=0.5,
        max_tilt_deg=40.0,
        max_drop_m=0.05,
    )
    limits.update(kw)
    return MotionMonitor(1.0, 2.0, 0.1, 170.0, **limits)


def test_yaw_change_is_unwrapped_across_the_half_turn():
    m = monitor()
    for yaw in (179.0, -179.0, -170.0):
        m.tick(1.0, 2.0, 0.1, yaw, 0.0)
    assert m.yaw_change() == pytest.approx(20.0)
    assert m.trajectory[0] == (1.0, 2.0, 170.0) and m.trajectory[-1] == (1.0, 2.0, -170.0)


def test_stuck_only_after_a_whole_window_without_motion_in_the_phase():
    m = monitor()
    for k in range(3):
        m.tick(1.0 + 0.01 * k, 2.0, 0.1, 170.0, 0.0)  # moving
    assert not m.stuck(0)
    for _ in range(2):
        m.tick(1.02, 2.0, 0.1, 170.0, 0.0)
    assert not m.stuck(0)  # still 1 cm within the window
    m.tick(1.02, 2.0, 0.1, 170.0, 0.0)
    assert m.stuck(0)
    assert not m.stuck(len(m.trajectory) - 2)  # a phase that just began is not stuck yet
    turning = monitor()
    for k in range(6):
        turning.tick(1.0, 2.0, 0.1, 170.0 + k, 0.0)  # turning in place is motion
    assert not turning.stuck(0)


def test_tipped_and_fell():
    m = monitor()
    m.tick(1.0, 2.0, 0.08, 170.0, 39.0)
    assert m.fallen() is None
    m.tick(1.0, 2.0, 0.04, 170.0, 10.0)  # 6 cm below the start
    assert m.fallen() == "fell" and m.max_drop_m == pytest.approx(0.06)
    m.tick(1.0, 2.0, 0.1, 170.0, 41.0)
    assert m.fallen() == "tipped" and m.max_tilt_deg == 41.0  # tipping is reported first
