"""The simulated scanner against analytic ranges."""

from __future__ import annotations

import numpy as np

from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, angles_deg, unit_directions
from afford.sim.robot import RobotSpec
from afford.sim.scanner import scan
from afford.sim.scene import Box, Scene
from afford.sim.world import World

SPEC = ScannerSpec()


def settled(objects=()):
    world = World(Scene(objects=tuple(objects)))
    world.settle()
    return world


def robot_frame_directions(raw=False):
    return unit_directions(SPEC, raw=raw) @ SCANNER_TO_ROBOT.T


def test_shapes_dtypes_and_no_return_reads_max_range():
    world = settled()
    image = scan(world, SPEC, seed=0)
    raw = scan(world, SPEC, seed=0, raw=True)
    assert image.shape == (360, 360) and image.dtype == np.float32
    assert raw.shape == (720, 720) and raw.dtype == np.float32
    # The sky: the top rows see nothing in an empty world.
    assert np.all(image[:20] == SPEC.max_range_m)
    assert np.all(image > 0) and np.all(image <= SPEC.max_range_m)


def test_bare_floor_gives_the_analytic_ranges():
    world = settled()
    origin, _ = world.scan_frame()
    image = scan(world, SPEC, seed=1)
    directions = robot_frame_directions()
    down = directions[..., 2]
    expected = origin[2] / np.where(down < 0, -down, np.nan)
    # Floor pixels: looking down, far enough to clear the robot's own body, within range.
    beta = angles_deg(SPEC)[1]
    rows = (beta < -10) & (beta > -45)
    mask = np.zeros(image.shape, bool)
    mask[rows] = True
    mask &= np.isfinite(expected) & (expected < 6.0)
    error = image[mask] - expected[mask]
    # 2 x 2 averaging of sigma 0.01 noise -> ~0.005; geometry within the block spread.
    assert abs(error.mean()) < 0.01
    assert np.percentile(np.abs(error), 95) < 0.05


def test_wall_at_known_distance():
    distance = 2.0
    wall = Box(center=(distance + 0.05, 0.0), size=(0.1, 6.0, 2.0))
    world = settled([wall])
    origin, _ = world.scan_frame()
    image = scan(world, SPEC, seed=2)
    directions = robot_frame_directions()
    forward = directions[..., 0]
    expected = (distance - origin[0]) / forward
    alpha, beta = angles_deg(SPEC)
    # Near the centre of the view the wall is hit head-on (below -8 deg the floor comes first).
    rows = (beta > -8) & (beta < 15)
    cols = np.abs(alpha - 90) < 15
    patch = image[np.ix_(rows, cols)]
    error = patch - expected[np.ix_(rows, cols)]
    assert np.abs(error).max() < 0.04
    assert abs(error.mean()) < 0.005
    assert 0.003 < error.std() < 0.008  # the noise, averaged over 2 x 2 raw samples


def test_robot_body_visible_in_bottom_rows():
    world = settled()
    image = scan(world, SPEC, seed=0)
    robot = RobotSpec()
    # Looking straight down from 0.40 m the scanner sees its own chassis top, not the floor.
    bottom = image[-5:, 170:190]
    chassis_top = robot.ground_clearance_m + robot.body_height_m
    assert np.all(bottom < robot.scanner_height_m - chassis_top + 0.05)


def test_noise_is_seeded():
    world = settled()
    assert np.array_equal(scan(world, SPEC, seed=3), scan(world, SPEC, seed=3))
    assert not np.array_equal(scan(world, SPEC, seed=3), scan(world, SPEC, seed=4))
    quiet = ScannerSpec(noise_sigma_m=0.0)
    assert np.array_equal(scan(world, quiet, seed=3), scan(world, quiet, seed=4))
