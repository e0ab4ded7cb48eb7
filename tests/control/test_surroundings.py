"""What the robot saw near itself: kept returns decide which escapes would sweep an obstacle."""

from __future__ import annotations

import numpy as np

from afford.control.recovery import escape_motions
from afford.control.surroundings import Surroundings
from afford.geometry import ScannerSpec


def wall_at_left(y_m: float) -> np.ndarray:
    xs = np.linspace(-1.0, 1.0, 201)
    return np.column_stack([xs, np.full_like(xs, y_m)])


def test_a_wall_beside_the_robot_blocks_its_turns_not_its_back_off():
    seen = Surroundings()
    seen.seen = [wall_at_left(0.25)]
    blocked = seen.blocked(0.0, 0.0, 0.0, escape_motions(140.0))
    assert blocked.tolist() == [True] * 6 + [False, False]
    # Far enough away, nothing is blocked; a wall behind blocks the back-off.
    assert not seen.blocked(0.0, -0.5, 0.0, escape_motions(140.0)).any()
    seen.seen = [np.column_stack([np.full(50, -0.35), np.linspace(-0.5, 0.5, 50)])]
    behind = seen.blocked(0.0, 0.0, 0.0, escape_motions(140.0))
    assert behind[-2] and not behind[-1]  # the back-off is blocked, the creep ahead is not


def test_what_lies_under_the_robot_now_is_not_counted():
    seen = Surroundings()
    seen.seen = [np.array([[0.05, 0.0], [0.1, -0.05]])]  # a ball it pushed away since
    assert not seen.blocked(0.0, 0.0, 0.0, escape_motions(140.0)).any()


def test_scans_are_kept_in_the_world_frame_thinned_and_only_the_last_few():
    scanner = ScannerSpec()
    seen = Surroundings(scans=2)
    image = np.full(scanner.image_shape, scanner.max_range_m, np.float32)
    for k in range(3):
        seen.add(image, float(k), 0.0, 0.0)
    assert len(seen.seen) == 2
    assert all(len(points) == 0 for points in seen.seen)  # nothing returned: nothing kept
    seen.reset()
    assert seen.seen == []
