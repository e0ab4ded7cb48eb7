"""The failure memory: motions that failed from about here are not tried again."""

from __future__ import annotations

import numpy as np
import pytest

from afford.control.memory import FailureMemory
from afford.control.policies import Observation, make_controller
from afford.control.recovery import BACKOFF_M, escape_motions


def fail(memory, start_yaw, end, rotate, drive, reason="blocked_drive"):
    memory.record(
        start_yaw_deg=start_yaw,
        end_pose=end,
        rotate_deg=rotate,
        drive_m=drive,
        success=False,
        reason=reason,
    )


def test_a_failed_heading_is_remembered_where_the_motion_stopped_and_forgotten_away():
    memory = FailureMemory(contact_radius_m=0.0)  # the headings alone (contacts: below)
    # Going straight along +x failed at (1, 0); the robot still faces +x there.
    fail(memory, 0.0, (1.0, 0.0, 0.0), 0.0, 0.7)
    assert memory.failed_here(1.0, 0.05, 0.0).tolist() == [0, 0, 0, 1, 0, 0, 0]
    # Turned 20 deg to the left, the same world heading is behaviour 2 (turn -20).
    assert memory.failed_here(1.0, 0.0, 20.0).tolist() == [0, 0, 1, 0, 0, 0, 0]
    fail(memory, 0.0, (1.0, 0.0, 20.0), 20.0, 0.7)
    assert memory.failed_here(1.0, 0.0, 0.0).tolist() == [0, 0, 0, 1, 1, 0, 0]
    # A success adds nothing; moving away forgets.
    memory.record(
        start_yaw_deg=0.0, end_pose=(1.0, 0.0, -60.0), rotate_deg=-60.0, drive_m=0.7, success=True
    )
    assert memory.failed_here(1.0, 0.0, 0.0).sum() == 2
    assert not memory.failed_here(1.0 + memory.radius_m + 0.01, 0.0, 0.0).any()
    assert memory.failures == []


def test_a_failed_drive_s_contact_masks_every_drive_that_sweeps_it_from_anywhere_near():
    memory = FailureMemory()
    # Straight along +x was blocked at (1, 0): the contact is just ahead of the front.
    fail(memory, 0.0, (1.0, 0.0, 0.0), 0.0, 0.7)
    (contact,) = [f.contact_xy_m for f in memory.failures]
    assert contact == pytest.approx((1.0 + memory.body.length_m / 2 + 0.03, 0.0))
    # Pressed against it, the drives within +-20 deg sweep it (the body is 0.325 m wide);
    # +-40 still do (the turned front corner meets it), +-60 clear it.
    assert memory.failed_here(1.0, 0.0, 0.0).tolist() == [0, 1, 1, 1, 1, 1, 0]
    # From 0.4 m to the side and 0.3 m back (outside the heading rule's 0.45 m), facing it,
    # straight on still sweeps it; from 0.6 m to the side facing +x, only turn-60, which
    # heads for it.
    assert memory.failed_here(0.95, 0.4, -50.0)[3]
    assert memory.failed_here(1.0, 0.6, 0.0).tolist() == [1, 0, 0, 0, 0, 0, 0]
    # A back-off is no drive towards it; a turn in place is not a drive at all.
    motions = [(0.0, -0.25), (60.0, 0.0)]
    assert memory.failures_of(1.0, 0.0, 0.0, motions).tolist() == [0, 0]
    # Farther than contact_radius_m from it, it is forgotten.
    assert not memory.failed_here(1.0 - memory.contact_radius_m, 0.0, 0.0).any()
    assert memory.failures == []


def test_backing_off_does_not_forget_the_obstacle_ahead():
    memory = FailureMemory()
    fail(memory, 0.0, (1.0, 0.0, 0.0), 0.0, 0.7)
    assert memory.radius_m > BACKOFF_M
    assert memory.failed_here(1.0 - BACKOFF_M, 0.0, 0.0)[3]


def test_a_blocked_turn_masks_turning_the_same_way_until_the_robot_backs_away():
    memory = FailureMemory()
    # A 140 deg left turn from yaw 0 was stopped at yaw 50.
    fail(memory, 0.0, (0.0, 0.0, 50.0), 140.0, 0.0, reason="blocked_rotation")
    escapes = escape_motions(140.0)
    counts = memory.failures_of(0.0, 0.02, 50.0, escapes)
    turns_left = [rotate > 0 and drive == 0 for rotate, drive in escapes]
    assert (counts > 0).tolist() == turns_left
    # Behaviours that turn left into the blocked yaw are masked, forward and right are not.
    assert memory.failed_here(0.0, 0.0, 50.0).tolist() == [0, 0, 0, 0, 1, 1, 1]
    # The turn is forgotten once the robot has backed away from where it was stopped.
    assert memory.turn_radius_m < BACKOFF_M
    assert not memory.failures_of(-BACKOFF_M, 0.0, 50.0, escapes).any()


def test_a_failed_backoff_masks_only_backing_off():
    memory = FailureMemory()
    fail(memory, 90.0, (0.0, 0.0, 90.0), 0.0, -BACKOFF_M)
    counts = memory.failures_of(0.0, 0.0, 90.0, escape_motions(140.0))
    assert counts.tolist() == [0, 0, 0, 0, 0, 0, 1, 0]
    # Backwards along -y is forwards along -y from a robot facing -y.
    assert memory.failed_here(0.0, 0.0, -90.0)[3]


def test_what_was_felt_overrides_the_perception_of_every_controller_but_random():
    afforded = np.ones(7, dtype=bool)
    failed = np.zeros(7, dtype=bool)
    failed[3] = True
    seen = Observation(afforded=afforded, truly_afforded=afforded, failed_here=failed)
    assert make_controller("aggressive").decide(seen).behaviour == 4
    assert make_controller("oracle").decide(seen).behaviour == 4
    cautious = make_controller("cautious").decide(seen)
    assert 3 not in cautious.group and len(cautious.group) == 3
    image = np.full((360, 360), 8.0, np.float32)
    assert (
        make_controller("avoid")
        .decide(Observation(range_image=image, failed_here=failed))
        .behaviour
        == 4
    )


def test_a_pose_must_have_three_or_six_numbers():
    with pytest.raises(ValueError, match="pose"):
        fail(FailureMemory(), 0.0, (1.0, 0.0), 0.0, 0.7)
