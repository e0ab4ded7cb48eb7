"""The obstacle avoider's corridors, on range images made analytically from boxes and a floor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afford.control.corridor import (
    BodyShape,
    CorridorConfig,
    body_shape,
    corridor_blocked,
    in_drive_corridor,
    obstacle_points,
    self_mask,
    swept_by_rotation,
)
from afford.errors import InputError
from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, downscale, unit_directions

SPEC = ScannerSpec()
BODY = BodyShape()
CORRIDOR = CorridorConfig()
ORIGIN = np.array([0.14, 0.0, 0.40])  # the default robot's scan origin, body frame
#: The default robot's own box as the scanner sees it: footprint, floor to chassis top.
ROBOT_BOX = ((-0.215, 0.215), (-0.1625, 0.1625), (0.0, 0.255))


def box_ranges(directions: np.ndarray, box) -> np.ndarray:
    """Distance along each unit ray from ORIGIN to an axis-aligned box (inf where it misses)."""
    t_in = np.zeros(directions.shape[:-1])
    t_out = np.full(directions.shape[:-1], np.inf)
    for axis, (lo, hi) in enumerate(box):
        d = directions[..., axis]
        o = ORIGIN[axis]
        safe = np.where(d == 0, 1.0, d)
        a, b = (lo - o) / safe, (hi - o) / safe
        near = np.where(d == 0, np.where((lo <= o) & (o <= hi), -np.inf, np.inf), np.minimum(a, b))
        far = np.where(d == 0, np.where((lo <= o) & (o <= hi), np.inf, -np.inf), np.maximum(a, b))
        t_in, t_out = np.maximum(t_in, near), np.minimum(t_out, far)
    return np.where(t_in <= t_out, t_in, np.inf)


def synthetic_image(boxes=(), *, floor=True, robot=True, noise_m=0.0, seed=0) -> np.ndarray:
    """A processed (360 x 360) image of boxes on a floor, the robot's own box included, made
    the scanner's way: raw rays, then the 2 x 2 average of the returns."""
    directions = unit_directions(SPEC, raw=True) @ SCANNER_TO_ROBOT.T
    ranges = np.full(SPEC.raw_shape, np.inf)
    if floor:
        down = directions[..., 2] < 0
        ranges[down] = -ORIGIN[2] / directions[..., 2][down]
    for box in (*boxes, *((ROBOT_BOX,) if robot else ())):
        ranges = np.minimum(ranges, box_ranges(directions, box))
    hit = ranges < SPEC.max_range_m
    if noise_m:
        ranges[hit] += np.random.default_rng(seed).normal(0.0, noise_m, int(hit.sum()))
    return downscale(np.where(hit, ranges, SPEC.max_range_m), SPEC)


def blocked_set(image, **kwargs) -> set[int]:
    return set(np.flatnonzero(corridor_blocked(image, **kwargs)).tolist())


def test_the_floor_and_the_robot_itself_block_nothing():
    # Noisy floor (1 cm per raw ray, as the simulated scanner) and the robot's own chassis,
    # whose edge pixels average chassis and floor returns into points in mid-air.
    image = synthetic_image(noise_m=0.01)
    assert blocked_set(image) == set()
    assert len(obstacle_points(image)) == 0


def test_without_the_self_mask_the_edge_pixels_of_the_body_would_block():
    # The same image seen as if the body were smaller: its mixed edge pixels now fall outside
    # the footprint and above the floor, inside the corridors (the mask is what removes them).
    image = synthetic_image()
    small = BodyShape(length_m=0.2, width_m=0.2)
    assert len(obstacle_points(image, body=small)) > 0


def test_self_mask_covers_the_rays_that_meet_the_body_and_only_the_bottom_rows():
    mask = self_mask(SPEC, BODY)
    assert mask.shape == SPEC.image_shape and mask.dtype == bool
    assert not mask[: SPEC.image_shape[0] // 2].any()  # nothing above the horizon
    assert mask[-1, SPEC.image_shape[1] // 2]  # straight down: the chassis top
    raw = self_mask(SPEC, BODY, raw=True)
    assert raw.shape == SPEC.raw_shape
    # A processed pixel is the body's when any of its four raw rays is.
    assert np.array_equal(mask, raw.reshape(360, 2, 360, 2).any(axis=(1, 3)))
    # Exactly the rays with a finite distance to the robot's box (the test's own geometry).
    directions = unit_directions(SPEC, raw=True) @ SCANNER_TO_ROBOT.T
    assert np.array_equal(raw, np.isfinite(box_ranges(directions, ROBOT_BOX)))


def test_a_wall_ahead_blocks_the_middle_behaviours_only():
    # A wall 0.8 m ahead, 0.6 m wide: forward and the 20 deg turns run into it; from 40 deg
    # on the grown footprint passes beside it (|v| = 0.514 - 0.766 y > 0.2125 for y <= 0.3).
    wall = ((0.8, 0.9), (-0.3, 0.3), (0.0, 0.5))
    assert blocked_set(synthetic_image([wall], noise_m=0.01)) == {2, 3, 4}


def test_a_wall_across_the_room_blocks_up_to_the_corridors_reach():
    # Each corridor reaches 0.215 + 0.05 + 0.70 = 0.965 m along its heading; its far corner
    # reaches x = 0.965 cos(a) + 0.2125 sin(|a|): 0.980 m at 20 deg, 0.876 at 40, 0.666 at 60.
    def wall_at(x):
        return synthetic_image([((x, x + 0.1), (-4.0, 4.0), (0.0, 1.0))])

    assert blocked_set(wall_at(1.0)) == set()
    assert blocked_set(wall_at(0.97)) == {2, 4}
    assert blocked_set(wall_at(0.95)) == {2, 3, 4}
    assert blocked_set(wall_at(0.8)) == {1, 2, 3, 4, 5}


def test_heights_floor_overhead_and_between():
    low = ((0.6, 0.8), (-0.1, 0.1), (0.0, 0.04))  # under the floor threshold
    assert blocked_set(synthetic_image([low])) == set()
    overhead = ((0.3, 1.5), (-1.0, 1.0), (0.55, 0.58))  # a table top above 0.48 + 0.05 m
    assert blocked_set(synthetic_image([overhead])) == set()
    coffee = ((0.3, 1.5), (-1.0, 1.0), (0.35, 0.38))  # a top the robot does not pass under
    assert blocked_set(synthetic_image([coffee])) == set(range(7))


def test_a_post_on_the_left_blocks_the_left_turns_only():
    post = ((0.25, 0.35), (0.40, 0.50), (0.0, 0.5))
    assert blocked_set(synthetic_image([post])) == {5, 6}


def test_the_rotation_sweeps_only_what_the_corners_pass():
    beside = np.array([[0.0, 0.30]])  # left of the centre, inside the corner radius 0.34 m
    swept = {
        a: bool(swept_by_rotation(beside, a, body=BODY, corridor=CORRIDOR)[0])
        for a in (-60, -40, -20, 0, 20, 40, 60)
    }
    # The grown footprint's front-left corner reaches it after 45 deg either way.
    assert swept == {-60: True, -40: False, -20: False, 0: False, 20: False, 40: False, 60: True}
    far = np.array([[0.0, 0.35]])  # beyond the corner radius
    assert not any(swept_by_rotation(far, a, body=BODY, corridor=CORRIDOR)[0] for a in (-60, 60))
    # The drive corridor: the grown footprint along the new heading, 0.70 m on.
    ahead = np.array([[0.9, 0.0], [0.97, 0.0], [0.5, 0.21], [0.5, 0.22]])
    assert in_drive_corridor(ahead, 0.0, body=BODY, corridor=CORRIDOR).tolist() == [
        True,
        False,
        True,
        False,
    ]
    turned = 0.9 * np.array([[math.cos(math.radians(40)), math.sin(math.radians(40))]])
    assert in_drive_corridor(turned, 40.0, body=BODY, corridor=CORRIDOR)[0]
    assert not in_drive_corridor(turned, 0.0, body=BODY, corridor=CORRIDOR)[0]


def test_no_return_pixels_are_not_obstacles():
    image = np.full(SPEC.image_shape, SPEC.max_range_m, dtype=np.float32)
    assert blocked_set(image) == set()
    assert obstacle_points(image).shape == (0, 3)


def test_raw_images_are_read_too_and_bad_shapes_refused():
    wall = ((0.8, 0.9), (-0.3, 0.3), (0.0, 0.5))
    directions = unit_directions(SPEC, raw=True) @ SCANNER_TO_ROBOT.T
    raw = np.minimum(box_ranges(directions, wall), box_ranges(directions, ROBOT_BOX))
    down = directions[..., 2] < 0
    raw[down] = np.minimum(raw[down], -ORIGIN[2] / directions[..., 2][down])
    raw = np.where(raw < SPEC.max_range_m, raw, SPEC.max_range_m)
    assert blocked_set(raw) == {2, 3, 4}
    with pytest.raises(InputError, match="range image shape"):
        corridor_blocked(np.zeros((10, 10)))


def test_body_shape_reads_a_robot_spec_and_refuses_other_things():
    from afford.sim.robot import RobotSpec

    shape = body_shape(RobotSpec())
    for field in ("length_m", "width_m", "height_m", "chassis_top_m"):
        assert getattr(shape, field) == pytest.approx(getattr(BODY, field))
    assert shape.scanner_forward_m == pytest.approx(0.14)
    assert shape.scanner_height_m == pytest.approx(0.40)
    bigger = body_shape(RobotSpec(body_length_m=0.8, body_width_m=0.5))
    assert (bigger.length_m, bigger.width_m) == (0.8, 0.5)
    assert body_shape(BODY) is BODY
    with pytest.raises(InputError, match="body"):
        body_shape("kurt3d")
    with pytest.raises(InputError, match="chassis_top_m"):
        BodyShape(chassis_top_m=0.6)


def test_a_wider_body_or_margin_blocks_more():
    # A post 0.30 m left of the straight path: free for the default body (0.2125 m half width
    # with its margin), blocked for a body 0.5 m wide.
    post = ((0.6, 0.7), (0.30, 0.40), (0.0, 0.5))
    image = synthetic_image([post])
    assert 3 not in blocked_set(image)
    wide = BodyShape(width_m=0.5)
    assert 3 in blocked_set(image, body=wide)
    assert 3 in blocked_set(image, corridor=CorridorConfig(margin_m=0.15))


def test_a_simulated_scan_agrees():
    # The simulator's own scan (its body in the bottom rows, its noise): a ball ahead blocks
    # the middle behaviours, and nothing of the robot blocks the +-40 and +-60 deg corridors.
    from afford.sim.scanner import scan
    from afford.sim.scene import Scene, Sphere
    from afford.sim.world import World

    world = World(Scene(objects=(Sphere(center=(0.7, 0.0), radius=0.1),)))
    world.settle()
    assert blocked_set(scan(world, SPEC, seed=0)) == {2, 3, 4}
