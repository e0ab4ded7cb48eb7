"""Shortest collision-free paths on an occupancy grid (the SPL's reference)."""

from __future__ import annotations

import math

import numpy as np

from afford.control.paths import OccupancyGrid, free_space, shortest_path_m

CELL = 0.05


def grid(occupied):
    return OccupancyGrid(np.asarray(occupied, dtype=bool), (0.0, 0.0), CELL)


def test_an_empty_floor_gives_the_straight_line_less_the_goal_radius():
    empty = grid(np.zeros((40, 100)))
    length = shortest_path_m(empty, (0.5, 1.0), (4.5, 1.0), clearance_m=0.19, goal_radius_m=0.35)
    assert math.isclose(length, 4.0 - 0.35, abs_tol=CELL)


def test_a_wall_with_a_gap_is_gone_round_and_a_closed_wall_has_no_path():
    occupied = np.zeros((60, 100), dtype=bool)
    occupied[:, 50] = True
    occupied[40:50, 50] = False  # a 0.5 m gap, y in 2.0..2.5
    with_gap = shortest_path_m(
        grid(occupied), (1.0, 0.5), (4.0, 0.5), clearance_m=0.19, goal_radius_m=0.1
    )
    # Up to the gap's middle and back down: longer than the 3 m straight line.
    assert with_gap > 2 * math.hypot(1.5, 1.75) - 0.2
    # A gap narrower than the robot's width is closed.
    narrow = occupied.copy()
    narrow[40:50, 50] = True
    narrow[44:47, 50] = False
    assert (
        shortest_path_m(grid(narrow), (1.0, 0.5), (4.0, 0.5), clearance_m=0.19, goal_radius_m=0.1)
        is None
    )


def test_free_space_keeps_the_clearance_from_obstacles_and_the_border():
    occupied = np.zeros((20, 20), dtype=bool)
    occupied[10, 10] = True
    free = free_space(grid(occupied), 0.1)
    assert not free[10, 10] and not free[10, 12] and free[10, 13]
    assert not free[0, 5] and not free[1, 5] and free[2, 5]
