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


# -- the culled caster against one plain mj_multiRay over every geom ------------------------------

import pytest  # noqa: E402

from afford.geometry import downscale  # noqa: E402
from afford.sim import _raykernels  # noqa: E402
from afford.sim.execution import run_behaviour  # noqa: E402
from afford.sim.samplers import sample_scene  # noqa: E402
from afford.sim.scanner import _grid, add_noise, cast_rays  # noqa: E402
from afford.sim.scene import Gap, HangingBox, Ramp, Sphere  # noqa: E402

COARSE = ScannerSpec(n_rows_raw=240, n_cols_raw=240)


def assert_same_as_plain(world, spec=SPEC):
    culled = cast_rays(world, spec)
    plain = cast_rays(world, spec, method="plain")
    # Same hits; distances equal to rounding (the frozen copy's geom frames are recomputed).
    assert np.array_equal(culled < spec.max_range_m, plain < spec.max_range_m)
    np.testing.assert_allclose(culled, plain, rtol=0, atol=1e-9)


@pytest.mark.parametrize("sampler", ["clutter", "hanging", "ramp", "gap", "furniture"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_culled_scan_equals_plain_multiray(sampler, seed):
    world = World(sample_scene(sampler, seed=seed))
    world.settle()
    assert_same_as_plain(world)


def test_culled_scan_equals_plain_when_tilted_and_moved():
    # Climb part of a ramp: the scanner is pitched and the ball has been pushed away.
    ramp = Ramp(center=(0.9, 0.0), width=0.8, length=1.0, slope_deg=15.0, yaw_deg=0.0)
    ball = Sphere(center=(0.45, -0.05), radius=0.1)
    world = World(Scene(objects=(ramp, ball)))
    world.settle()
    run_behaviour(world, 3)
    _, rotation = world.scan_frame()
    assert abs(rotation[2, 0]) > 0.05 or abs(rotation[2, 1]) > 0.05  # really pitched
    assert_same_as_plain(world, COARSE)


def test_culled_scan_with_the_scanner_inside_a_bound():
    # A hanging box around the scanner head: its bounds contain the scan origin.
    box = HangingBox(center=(0.14, 0.0, 0.42), size=(0.4, 0.4, 0.1))
    world = World(Scene(objects=(box,)))
    assert_same_as_plain(world, COARSE)


def test_culled_scan_equals_plain_from_inside_a_trench():
    # The robot starts over a wide, deep gap and falls in: the scanner is below the floor top.
    gap = Gap(center=(0.0, 0.0), width=1.2, depth=0.6)
    world = World(Scene(objects=(gap,)))
    world.settle()
    origin, _ = world.scan_frame()
    assert origin[2] < 0.0
    assert_same_as_plain(world, COARSE)


def test_unknown_cast_method_is_refused():
    with pytest.raises(ValueError, match="method"):
        cast_rays(settled(), SPEC, method="fast")


def _mask_of(centre, radius, axes, half, spec=COARSE):
    """``candidate_mask`` for one object, on the scanner's own grid; (n_rays,) bool."""
    mask = np.zeros(spec.raw_shape, bool)
    _raykernels.candidate_mask(*_grid(spec), centre, radius, np.ascontiguousarray(axes), half, mask)
    return mask.reshape(-1)


COARSE_DIRECTIONS = unit_directions(COARSE, raw=True).reshape(-1, 3)


def test_candidate_mask_never_misses_a_sphere():
    # Brute force: every ray that meets a sphere (analytically) is marked.
    rng = np.random.default_rng(5)
    for _ in range(20):
        centre = rng.uniform(-2, 2, size=(1, 3))
        radius = rng.uniform(0.05, 0.6, size=1)
        half = np.full((1, 3), radius[0])  # the cube around the sphere
        mask = _mask_of(centre, radius, np.eye(3)[None], half)
        along = COARSE_DIRECTIONS @ centre[0]
        closest_sq = centre[0] @ centre[0] - along**2
        inside = centre[0] @ centre[0] <= radius[0] ** 2
        hits = inside | ((along > 0) & (closest_sq <= radius[0] ** 2))
        assert np.all(mask[hits])


def test_noise_touches_returns_only_and_stays_in_range():
    raw = np.full(SPEC.raw_shape, SPEC.max_range_m)
    raw[300:400, 100:600] = 2.0
    raw[0, 0] = 1e-4  # noise would push it below zero
    raw[1, 0] = np.nextafter(SPEC.max_range_m, 0)  # ... or beyond the maximum range
    noisy = add_noise(raw, SPEC, np.random.default_rng(0))
    returns = raw < SPEC.max_range_m
    assert np.array_equal(noisy[~returns], raw[~returns])
    assert np.all((noisy[returns] >= 0) & (noisy[returns] < SPEC.max_range_m))
    spread = noisy[300:400, 100:600] - 2.0
    assert abs(spread.std() - SPEC.noise_sigma_m) < 0.0005
    assert abs(spread.mean()) < 0.0005
    again = add_noise(raw, SPEC, np.random.default_rng(0))
    assert np.array_equal(noisy, again)


@pytest.mark.parametrize("sigma", [0.0, 0.01])
def test_a_return_just_short_of_the_maximum_range_stays_a_return_in_float32(sigma):
    spec = ScannerSpec(noise_sigma_m=sigma)
    raw = np.full(spec.raw_shape, spec.max_range_m)
    raw[100:110, 100:110] = spec.max_range_m - 1e-9  # float32 would round it to 8.0
    raw[200:210, 200:210] = spec.max_range_m - 0.002  # noise pushes some beyond 8.0
    noisy = add_noise(raw, spec, np.random.default_rng(3))
    returns = raw < spec.max_range_m
    assert np.all(noisy[returns].astype(np.float32) < spec.max_range_m)
    image = downscale(noisy, spec)
    rows, cols = spec.image_shape
    blocks_with_returns = returns.reshape(rows, 2, cols, 2).any(axis=(1, 3))
    assert np.array_equal(image < spec.max_range_m, blocks_with_returns)


def _reference_downscale(raw_m, spec):
    """Plain NumPy: strided sums of the k * k offsets, returns only."""
    k = spec.downscale
    valid = raw_m < spec.max_range_m
    total = np.zeros(spec.image_shape)
    count = np.zeros(spec.image_shape)
    for dr in range(k):
        for dc in range(k):
            block_valid = valid[dr::k, dc::k]
            total += np.where(block_valid, raw_m[dr::k, dc::k], 0.0)
            count += block_valid
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(count > 0, total / np.maximum(count, 1), spec.max_range_m)
    return out.astype(np.float32)


def test_fast_downscale_equals_the_reference_bit_for_bit():
    rng = np.random.default_rng(1)
    raw = rng.uniform(0.2, 7.9, size=SPEC.raw_shape)
    raw[rng.random(SPEC.raw_shape) < 0.3] = SPEC.max_range_m
    raw[:20] = SPEC.max_range_m
    assert np.array_equal(downscale(raw, SPEC), _reference_downscale(raw, SPEC))


def _ray_meets_box(directions, centre, axes, half):
    """Slab test: which unit rays from the origin meet the oriented box."""
    local_origin = (-centre) @ axes  # origin in box coordinates
    local_dirs = directions @ axes
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - local_origin) / local_dirs
        t2 = (half - local_origin) / local_dirs
    near = np.nanmax(np.minimum(t1, t2), axis=1)
    far = np.nanmin(np.maximum(t1, t2), axis=1)
    return (far >= np.maximum(near, 0.0)) & np.isfinite(far)


def test_candidate_mask_never_misses_an_oriented_box():
    rng = np.random.default_rng(11)
    for _ in range(30):
        centre = rng.uniform(-2, 2, size=(1, 3))
        half = rng.uniform(0.02, 0.5, size=(1, 3))
        axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        mask = _mask_of(centre, np.array([np.linalg.norm(half)]), axes[None], half)
        hits = _ray_meets_box(COARSE_DIRECTIONS, centre[0], axes, half[0])
        assert np.all(mask[hits])
        # Culling is worth it: the mask is not much bigger than what the box covers.
        assert mask.sum() <= max(4 * hits.sum(), 400)


# -- navigation: objects all around, a kept static copy, boxes in closed form ----------------------

from afford.sim.execution import run_motion  # noqa: E402
from afford.sim.scanner import StaticScene, cast_boxes  # noqa: E402
from afford.sim.scene import Cylinder  # noqa: E402


def walls(height=2.0, inside=(8.0, 6.0), centre=(2.0, 0.3), thickness=0.1):
    """Four boxes closing a rectangle around the robot, as a room's walls."""
    (length, width), (cx, cy), t = inside, centre, thickness
    return [
        Box(center=(cx + (length + t) / 2, cy), size=(t, width + 2 * t, height)),
        Box(center=(cx - (length + t) / 2, cy), size=(t, width + 2 * t, height)),
        Box(center=(cx, cy + (width + t) / 2), size=(length, t, height)),
        Box(center=(cx, cy - (width + t) / 2), size=(length, t, height)),
    ]


@pytest.mark.parametrize(
    "beside",
    [
        Cylinder(center=(-0.15, 1.0), radius=0.3, length=1.0),
        Box(center=(-0.1, 1.0), size=(0.6, 0.3, 1.0)),
        Box(center=(-0.1, -1.0), size=(0.6, 0.3, 1.0)),
    ],
    ids=["cylinder-left", "box-left", "box-right"],
)
def test_an_object_beside_the_scanner_a_little_behind_it_is_cast(beside):
    # Its bounds straddle the scan plane's +-180 deg: the candidates must wrap around.
    world = settled([beside])
    assert_same_as_plain(world, COARSE)
    frozen = StaticScene(world, closed_form_boxes=True)
    culled = cast_rays(world, COARSE, static=frozen)
    np.testing.assert_allclose(culled, cast_rays(world, COARSE, method="plain"), atol=1e-9, rtol=0)


def assert_closed_form_same_as_plain(world, spec=SPEC):
    frozen = StaticScene(world, closed_form_boxes=True)
    assert frozen.box_geoms.size  # the boxes really are in closed form
    culled = cast_rays(world, spec, static=frozen)
    plain = cast_rays(world, spec, method="plain")
    assert np.array_equal(culled < spec.max_range_m, plain < spec.max_range_m)
    np.testing.assert_allclose(culled, plain, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    "objects",
    [
        walls(),
        walls(height=0.6, centre=(0.0, 0.0)) + [Sphere(center=(-0.8, 0.6), radius=0.2)],
        [*sample_scene("furniture", seed=1).objects, *walls()],
        [*sample_scene("clutter", seed=2).objects, *walls(centre=(1.0, -0.5))],
        [*sample_scene("gap", seed=0).objects, *walls()],
    ],
    ids=["room", "low-walls-ball-behind", "furniture-room", "clutter-room", "gap-room"],
)
def test_closed_form_boxes_equal_plain_multiray(objects):
    assert_closed_form_same_as_plain(settled(objects))


def test_closed_form_boxes_equal_plain_when_tilted_and_turned():
    ramp = Ramp(center=(0.9, 0.0), width=0.8, length=1.0, slope_deg=15.0, yaw_deg=0.0)
    box = Box(center=(1.8, -0.7), size=(0.4, 0.3, 0.5), yaw_deg=25.0)
    world = settled([ramp, box, *walls(centre=(0.5, 0.0))])
    run_motion(world, 0.0, drive_m=0.45, from_start_state=False)
    _, rotation = world.scan_frame()
    assert abs(rotation[2, 0]) > 0.05 or abs(rotation[2, 1]) > 0.05  # really pitched
    assert_closed_form_same_as_plain(world, COARSE)


def _slab_distance(directions, centre, axes, half):
    """Distance along unit rays from the origin to an oriented box (inf where missed)."""
    local_origin = (-centre) @ axes
    local_dirs = directions @ axes
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - local_origin) / local_dirs
        t2 = (half - local_origin) / local_dirs
    near = np.nanmax(np.minimum(t1, t2), axis=1)
    far = np.nanmin(np.maximum(t1, t2), axis=1)
    hit = (far >= np.maximum(near, 0.0)) & np.isfinite(far)
    return np.where(hit, np.where(near >= 0, near, far), np.inf)


def test_box_kernel_finds_oriented_boxes_all_around():
    # Boxes anywhere around the scanner (behind it, beside it, around it): the kernel's
    # distances are the slab test's, whatever the row intervals.
    rng = np.random.default_rng(21)
    directions = COARSE_DIRECTIONS
    for trial in range(30):
        centre = rng.uniform(-2.5, 2.5, size=3)
        half = rng.uniform(0.02, 1.5, size=3)
        if trial == 0:
            centre, half = np.array([0.1, -0.2, 0.05]), np.array([0.5, 0.4, 0.3])  # around it
        axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        ranges = np.full(directions.shape[0], 100.0)
        _raykernels.box_ranges(
            *_grid(COARSE),
            centre[None],
            np.ascontiguousarray(axes[None]),
            half[None],
            centre[None],
            np.ascontiguousarray(axes.reshape(1, 9)),
            half[None],
            np.zeros(3),
            np.ascontiguousarray(directions),
            np.eye(3),
            ranges,
        )
        expected = np.minimum(_slab_distance(directions, centre, axes, half), 100.0)
        np.testing.assert_allclose(ranges, expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("closed_form", [False, True])
def test_a_kept_static_copy_follows_pushed_objects_exactly(closed_form):
    objects = [
        Sphere(center=(0.6, 0.0), radius=0.15),
        Cylinder(center=(1.5, 0.1), radius=0.1, length=0.6, lying=True, axis_yaw_deg=90.0),
        Box(center=(0.9, 0.6), size=(0.3, 0.3, 0.3), mass_kg=3.0),
        Box(center=(2.5, -1.0), size=(0.3, 2.0, 0.6)),
    ]
    world = settled(objects)
    kept = StaticScene(world, closed_form_boxes=closed_form)
    before = cast_rays(world, COARSE, static=kept)
    for angle in (0.0, 20.0, 0.0, -40.0):
        run_motion(world, angle, from_start_state=False)
    after = cast_rays(world, COARSE, static=kept)
    fresh_copy = StaticScene(world, closed_form_boxes=closed_form)
    # The compiler snaps a frame within 1e-6 of unturned onto the body's: so must the kept copy.
    assert np.array_equal(kept.model.geom_sameframe, fresh_copy.model.geom_sameframe)
    assert np.array_equal(kept.data.geom_xpos, fresh_copy.data.geom_xpos)
    assert np.array_equal(kept.data.geom_xmat, fresh_copy.data.geom_xmat)
    assert np.array_equal(after, cast_rays(world, COARSE, static=fresh_copy))
    assert not np.array_equal(after, before)  # things really moved
    if not closed_form:
        assert np.array_equal(after, cast_rays(world, COARSE))  # the exploration's own path
    assert_same_as_plain(world, COARSE)


def test_a_static_copy_follows_only_its_own_world():
    frozen = StaticScene(settled())
    with pytest.raises(ValueError, match="world it was built from"):
        cast_rays(settled(), COARSE, static=frozen)
    with pytest.raises(ValueError, match="culled"):
        cast_rays(settled(), COARSE, method="plain", static=frozen)


def test_without_boxes_in_closed_form_nothing_is_lowered():
    world = settled([Sphere(center=(0.6, 0.0), radius=0.15)])
    frozen = StaticScene(world, closed_form_boxes=True)
    assert frozen.box_geoms.size == 0
    ranges = np.full(COARSE.raw_shape[0] * COARSE.raw_shape[1], 3.0)
    origin, rotation = world.scan_frame()
    cast_boxes(frozen, origin, rotation, COARSE, ranges)
    assert np.all(ranges == 3.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_closed_form_boxes_equal_plain_in_an_office_room(seed):
    # Walls, tables, chairs, a shelf, bins, balls: the robot among them at the room's start.
    world = World(sample_scene("office", seed=seed))
    world.settle()
    assert_closed_form_same_as_plain(world)
    assert_same_as_plain(world)  # objects all around: the candidates wrap around +-180 deg
