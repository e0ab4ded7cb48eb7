"""The gaps between things and a behaviour's swept path (afford.sim.clearance), on hand-made
scenes whose answers are known by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afford.sim.clearance import (
    obstacles,
    path_gaps,
    quad_gaps,
    scan_bearing_deg,
    swept_pieces,
    to_body,
)
from afford.sim.room import Room, Start
from afford.sim.scene import Box, Scene, Sphere, Table

ANGLES = (-60.0, -40.0, -20.0, 0.0, 20.0, 40.0, 60.0)


def square(cx, cy, half=0.5):
    return np.array(
        [
            [cx + half, cy + half],
            [cx - half, cy + half],
            [cx - half, cy - half],
            [cx + half, cy - half],
        ]
    )


def test_quad_gaps_apart_touching_and_overlapping():
    first = np.stack([square(0, 0), square(0.2, 0.2)])
    second = np.stack([square(2, 0), square(2, 2), square(1, 0)])
    gaps = quad_gaps(first, second)
    assert gaps.shape == (2, 3)
    assert gaps[0, 0] == pytest.approx(1.0)
    assert gaps[0, 1] == pytest.approx(math.sqrt(2))  # corner to corner
    assert gaps[0, 2] == 0.0  # sharing an edge
    assert gaps[1, 2] == 0.0  # overlapping
    # A thin rectangle crossing a square with no corner inside either overlaps it.
    cross = np.array([[[3, 0.1], [-3, 0.1], [-3, -0.1], [3, -0.1]]], float)
    assert quad_gaps(cross, square(0, 0)[None])[0, 0] == 0.0


def test_swept_pieces_turn_then_drive():
    straight = swept_pieces(0.0)
    assert straight.shape == (2, 4, 2)
    assert straight[-1][:, 0].max() == pytest.approx(0.7 + 0.215)
    assert straight[-1][:, 1].max() == pytest.approx(0.19)
    left = swept_pieces(60.0)
    assert left.shape == (14, 4, 2)  # 0, 5, ..., 60 deg, then the drive
    tip = left[-1][np.argmax(left[-1][:, 1])]
    assert math.hypot(*tip) == pytest.approx(math.hypot(0.915, 0.19))


def test_path_gaps_of_a_box_ahead():
    scene = Scene(objects=(Box(center=(1.3, 0.0), size=(0.2, 0.2, 0.3)),))
    kept, gaps = path_gaps(scene, ANGLES)
    assert len(kept) == 1 and kept[0].index == 0 and kept[0].part == "object"
    assert gaps[0, 3] == pytest.approx(1.2 - 0.915)
    assert gaps[0, 2] == pytest.approx(gaps[0, 4])  # symmetric
    # Turning 20 deg brings the drive's front corner nearer; 40 and 60 deg turn away.
    assert gaps[0, 4] < gaps[0, 3] < gaps[0, 5] < gaps[0, 6]
    near = Scene(objects=(Box(center=(0.8, 0.0), size=(0.2, 0.2, 0.3)),))
    assert path_gaps(near, ANGLES)[1][0, 3] == 0.0
    far = Scene(objects=(Sphere(center=(4.0, 0.0), radius=0.1),))
    assert path_gaps(far, ANGLES)[0] == []


def test_obstacles_keep_what_the_body_could_meet_and_the_walls():
    high = Table(center=(1.5, 0.0), height=0.75, top_size=(1.4, 0.8))
    scene = Scene(objects=(high,), room=Room(size_m=(6.0, 4.0)))
    kept = obstacles(scene)
    assert sorted(o.part for o in kept if o.index == 0) == ["leg0", "leg1", "leg2", "leg3"]
    assert sorted(o.part for o in kept if o.index == -1) == ["wall0", "wall1", "wall2", "wall3"]
    # The robot drives under the top: its straight path meets no leg.
    gaps = path_gaps(
        Scene(objects=(Table(center=(0.9, 0.0), height=0.75, top_size=(1.4, 0.8)),)), ANGLES
    )[1]
    assert gaps[:, 3].min() > 0.1


def test_walls_in_the_start_pose_frame():
    room = Room(size_m=(4.0, 4.0))
    start = Start(x=1.0, y=0.0, yaw_deg=0.0)  # the +x wall's inside 1 m ahead
    kept, gaps = path_gaps(Scene(room=room, start=start), ANGLES)
    wall0 = [j for j, o in enumerate(kept) if o.part == "wall0"][0]
    assert gaps[wall0, 3] == pytest.approx(1.0 - 0.915)
    turned = Start(x=1.0, y=0.0, yaw_deg=90.0)  # facing +y: the wall is 1 m to the right
    body = to_body(np.array([[2.0, 0.0]]), turned)
    assert body[0] == pytest.approx([0.0, -1.0])


def test_scan_bearing():
    assert scan_bearing_deg(square(1.0, 0.0, 0.1)) == pytest.approx(0.0, abs=1e-9)
    assert scan_bearing_deg(square(0.14, 1.0, 0.1)) == pytest.approx(90.0, abs=1e-6)
    assert scan_bearing_deg(square(1.14, 1.0, 0.1)) == pytest.approx(
        math.degrees(math.atan2(0.9, 0.9))
    )
    assert scan_bearing_deg(square(-0.3, 0.5, 0.1)) is None  # behind the scanner
