"""Points to the model's range image: the geometry's inverse, the projection, the frames, the
coverage, and the round trip of a simulated scan (the same image, the same predictions)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from afford.errors import InputError
from afford.geometry import (
    SCANNER_TO_ROBOT,
    ScannerSpec,
    angles_deg,
    direction_pixels,
    downscale,
    pixel_tables,
    points,
    unit_directions,
    valid_mask,
)
from afford.sensors.clouds import range_image_from_points, range_image_from_rays
from afford.sensors.frames import FieldOfView, SensorPose, fov_mask, pixel_angles_deg

SPEC = ScannerSpec()
MODEL = Path(__file__).resolve().parents[1] / "fixtures" / "v020" / "model20.npz"
SPECS = [
    SPEC,
    ScannerSpec(n_rows_raw=100, n_cols_raw=60, alpha_span_deg=120.0, beta_max_deg=45.0),
    ScannerSpec(n_rows_raw=7, n_cols_raw=9, downscale=1),
]


def sensor_points(image: np.ndarray, spec: ScannerSpec = SPEC) -> np.ndarray:
    """The returns of a range image as points in the sensor frame (REP-103, at the scanner)."""
    return points(image, spec)[valid_mask(image, spec)] @ SCANNER_TO_ROBOT.T


def direction_of(row: int, col: int, spec: ScannerSpec = SPEC) -> np.ndarray:
    """The centre direction of an image pixel, in the sensor frame."""
    return SCANNER_TO_ROBOT @ unit_directions(spec)[row, col]


# -- the inverse of the layout -------------------------------------------------------------------


@pytest.mark.parametrize("raw", [False, True])
@pytest.mark.parametrize("spec", SPECS, ids=["paper", "narrow", "tiny"])
def test_every_pixel_centre_maps_back_to_its_pixel(spec, raw):
    directions = unit_directions(spec, raw=raw)
    rows, cols = direction_pixels(directions, spec, raw=raw)
    expected_rows, expected_cols = np.indices(directions.shape[:2])
    np.testing.assert_array_equal(rows, expected_rows)
    np.testing.assert_array_equal(cols, expected_cols)
    rows, cols = direction_pixels(directions * 7.3, spec, raw=raw)  # any length
    np.testing.assert_array_equal(rows, expected_rows)


@pytest.mark.parametrize("spec", SPECS[:2], ids=["paper", "narrow"])
def test_the_pixel_of_any_direction_is_the_angles_formula_floored(spec):
    """Against acos / atan2 and the layout of angles_deg, on 200,000 random directions."""
    v = np.random.default_rng(1).normal(size=(200_000, 3))
    rows, cols = direction_pixels(v, spec)
    n_rows, n_cols = spec.image_shape
    alpha = np.degrees(np.arccos(v[:, 2] / np.linalg.norm(v, axis=1)))
    beta = np.degrees(np.arctan2(v[:, 1], v[:, 0]))
    u = (spec.alpha_span_deg - alpha) / (spec.alpha_span_deg / n_cols)
    w = (spec.beta_max_deg - beta) / (2 * spec.beta_max_deg / n_rows)
    inside = (u >= 0) & (u <= n_cols) & (w >= 0) & (w <= n_rows)
    assert 0.1 < inside.mean() < 0.7
    np.testing.assert_array_equal(rows >= 0, inside)
    np.testing.assert_array_equal(rows[inside], np.minimum(np.floor(w), n_rows - 1)[inside])
    np.testing.assert_array_equal(cols[inside], np.minimum(np.floor(u), n_cols - 1)[inside])
    # And the centres of angles_deg are what unit_directions points along.
    alpha_c, beta_c = angles_deg(spec)
    assert np.allclose(np.cos(np.radians(alpha_c)), unit_directions(spec)[0, :, 2])
    assert np.allclose(
        np.tan(np.radians(beta_c)), (lambda d: d[:, 0, 1] / d[:, 0, 0])(unit_directions(spec))
    )


@pytest.mark.parametrize("raw", [False, True])
@pytest.mark.parametrize("spec", SPECS, ids=["paper", "narrow", "tiny"])
def test_the_lookup_tables_find_the_edge_below_with_one_comparison(spec, raw):
    """``first[b] + (q >= next[b])`` (the kernel's step, here in NumPy's same float64 operations)
    is the last edge at or below ``q``, for ``q`` on every edge, beside it, and at random."""
    tables = pixel_tables(spec, raw=raw)
    for edges, first, nxt, scale in (
        (tables.col_edges, tables.col_first, tables.col_next, tables.col_scale),
        (tables.row_edges, tables.row_first, tables.row_next, tables.row_scale),
    ):
        n = edges.size - 1
        rng = np.random.default_rng(3)
        q = np.concatenate(
            [
                edges,
                np.nextafter(edges, -np.inf)[1:],
                np.nextafter(edges, np.inf)[:-1],
                rng.uniform(edges[0], edges[-1], 50_000),
            ]
        )
        b = np.clip(np.trunc((q - edges[0]) * scale), 0, first.size - 1).astype(np.int64)
        found = first[b] + (q >= nxt[b])
        expected = np.minimum(np.searchsorted(edges, q, side="right") - 1, n - 1)
        np.testing.assert_array_equal(found, expected)


def test_directions_outside_the_image_are_minus_one():
    outside = np.array(
        [
            [-1.0, 0.0, 0.0],  # behind (scanner x back)
            [0.1, 1.0, 0.0],  # above beta_max (84 deg up)
            [0.0, 0.0, 0.0],  # no direction
            [np.nan, 0.0, 1.0],
            [np.inf, 0.0, 0.0],
        ]
    )
    rows, cols = direction_pixels(outside, SPEC)
    assert rows.tolist() == [-1] * 5 and cols.tolist() == [-1] * 5
    # The poles (straight left / right: scanner +-z) are inside, in the outermost columns.
    rows, cols = direction_pixels(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]), SPEC)
    assert cols.tolist() == [SPEC.image_shape[1] - 1, 0] and (rows >= 0).all()


@pytest.mark.parametrize("spec", [SPEC, ScannerSpec(n_rows_raw=12, n_cols_raw=9, downscale=3)])
def test_downscale_is_the_mean_of_each_block_s_returns(spec):
    rng = np.random.default_rng(0)
    raw = rng.uniform(0.1, 10.0, spec.raw_shape)
    raw[(raw >= spec.max_range_m) | (rng.random(raw.shape) < 0.3)] = spec.max_range_m
    k, (rows, cols) = spec.downscale, spec.image_shape
    blocks = raw.reshape(rows, k, cols, k).transpose(0, 2, 1, 3).reshape(rows, cols, k * k)
    total = np.zeros((rows, cols))
    count = np.zeros((rows, cols))
    for j in range(k * k):  # the same order of sums: row offset, then column offset
        value = blocks[..., j]
        hit = value < spec.max_range_m
        total = np.where(hit, total + value, total)
        count += hit
    expected = np.where(count > 0, total / np.maximum(count, 1), spec.max_range_m)
    np.testing.assert_array_equal(downscale(raw, spec), expected.astype(np.float32))


# -- the projection -----------------------------------------------------------------------------


def test_a_point_lands_in_its_pixel_and_the_nearest_return_wins():
    d = direction_of(100, 250)
    cloud = np.array([3.0 * d, 2.0 * d, 9.0 * direction_of(40, 40), 5.0 * direction_of(40, 40)])
    result = range_image_from_points(cloud, field_of_view=FieldOfView())
    image = result.image
    assert image[100, 250] == np.float32(2.0)
    assert image[40, 40] == np.float32(5.0)  # 9 m is beyond the 8 m range: no return
    others = np.ones(image.shape, bool)
    others[100, 250] = others[40, 40] = False
    assert (image[others] == SPEC.max_range_m).all()  # no return, as simulated images
    assert result.coverage.all() and result.n_returns == 3 and result.n_outside == 0


def test_invalid_and_outside_points_are_counted_and_dropped():
    cloud = np.array(
        [
            [np.nan, 0.0, 0.0],
            [0.0, 0.0, 0.0],  # drivers' mark of an invalid point
            [np.inf, 1.0, 0.0],
            [-2.0, 0.0, 0.0],  # behind the scanner
            [0.0, 0.0, 3.0],  # straight up: above beta_max
            [2.0, 0.1, -0.3],
        ]
    )
    result = range_image_from_points(cloud)
    assert (result.n_points, result.n_invalid, result.n_outside, result.n_returns) == (6, 3, 2, 1)
    assert np.count_nonzero(result.image < SPEC.max_range_m) == 1


def test_the_raw_grid_keeps_the_nearest_and_the_image_is_its_2x2_mean():
    """Two returns in one block (different raw pixels) average; two in one raw pixel do not."""
    raw_dirs = unit_directions(SPEC, raw=True) @ SCANNER_TO_ROBOT.T
    cloud = np.array([2.0 * raw_dirs[10, 20], 3.0 * raw_dirs[10, 21], 4.0 * raw_dirs[10, 21]])
    image = range_image_from_points(cloud).image
    assert image[5, 10] == np.float32(2.5)


def test_the_sensor_pose_moves_and_turns_the_points():
    """A sensor 0.5 m ahead of the scanner, turned 90 deg left (yaw), sees 2 m along its x."""
    pose = SensorPose(x_m=0.5, yaw_rad=math.pi / 2)
    np.testing.assert_allclose(pose.rotation @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(
        SensorPose(pitch_rad=math.pi / 2).rotation @ [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], atol=1e-15
    )  # ROS RPY: a positive pitch looks down
    target = np.array([0.5, 2.0, -0.1])  # in the scanner's body frame
    local = pose.rotation.T @ (target - pose.translation_m)
    image = range_image_from_points(local[None, :], pose=pose).image
    rows, cols = direction_pixels((SCANNER_TO_ROBOT.T @ target)[None, :], SPEC)
    r, c = int(rows[0]), int(cols[0])
    assert image[r, c] == np.float32(np.linalg.norm(target))
    assert np.count_nonzero(image < SPEC.max_range_m) == 1


def test_rep117_readings_along_rays():
    dirs = np.array(
        [
            direction_of(200, 100),
            direction_of(200, 200),
            direction_of(200, 300),
            direction_of(10, 10),
        ]
    )
    values = np.array([2.0, np.inf, -np.inf, np.nan])
    result = range_image_from_rays(dirs, values, too_close_m=0.1)
    image, coverage = result.image, result.coverage
    assert image[200, 100] == np.float32(2.0) and coverage[200, 100]
    assert image[200, 200] == SPEC.max_range_m and coverage[200, 200]  # seen, no return
    assert image[200, 300] == np.float32(0.1) and coverage[200, 300]  # something, too close
    assert not coverage[10, 10] and result.n_invalid == 1  # invalid: not seen
    assert coverage.sum() == 3


# -- coverage -----------------------------------------------------------------------------------


def test_a_field_of_view_covers_the_pixels_whose_centres_it_holds():
    fov = FieldOfView(azimuth_deg=(-30.0, 40.0), elevation_deg=(-10.0, 20.0))
    mask = fov_mask(fov, SPEC)
    d = unit_directions(SPEC) @ SCANNER_TO_ROBOT.T
    az = np.degrees(np.arctan2(d[..., 1], d[..., 0]))
    el = np.degrees(np.arcsin(d[..., 2]))
    np.testing.assert_array_equal(mask, (az >= -30) & (az <= 40) & (el >= -10) & (el <= 20))
    # Across the back: a sensor turned round (yaw 180) with a field of 150..210 sees ahead.
    back = FieldOfView(azimuth_deg=(150.0, 210.0))
    turned = SensorPose(yaw_rad=math.pi)
    ahead = FieldOfView(azimuth_deg=(-30.0, 30.0))
    np.testing.assert_array_equal(fov_mask(back, SPEC, turned), fov_mask(ahead, SPEC))
    az_turned, _ = pixel_angles_deg(SPEC, turned)
    assert abs(abs(az_turned[180, 180]) - 180.0) < 1.0


def test_the_inferred_field_of_view_is_what_the_points_span():
    """A 360 deg lidar of +-15 deg elevation: the rows above and below its band are unknown."""
    az = np.radians(np.linspace(-180, 180, 1800, endpoint=False))
    el = np.radians(np.linspace(-15, 15, 16))
    a, e = np.meshgrid(az, el)
    rng = np.random.default_rng(0)
    r = rng.uniform(1.0, 20.0, a.shape)  # some beyond range: seen, no return
    cloud = np.stack([r * np.cos(e) * np.cos(a), r * np.cos(e) * np.sin(a), r * np.sin(e)], -1)
    result = range_image_from_points(cloud)
    lo, hi = result.field_of_view.elevation_deg
    assert -15.3 < lo < -14.7 and 14.7 < hi < 15.3
    assert result.field_of_view.azimuth_deg[1] - result.field_of_view.azimuth_deg[0] > 178
    pixel_az, pixel_el = pixel_angles_deg(SPEC)
    # (Pixels next to the poles, straight left and right, are the band's too, but a 0.2 deg
    # azimuth step need not fall into each of them.)
    assert result.coverage[(np.abs(pixel_el) < 14.5) & (np.abs(pixel_az) < 89.0)].all()
    assert not result.coverage[np.abs(pixel_el) > 15.5].any()
    # The same cloud with its data sheet's field of view: the band exactly.
    sheet = range_image_from_points(cloud, field_of_view=FieldOfView(elevation_deg=(-15.0, 15.0)))
    assert sheet.coverage[np.abs(pixel_el) <= 15.0].all()


def test_a_camera_s_field_of_view_leaves_the_rest_unknown():
    d = np.array([direction_of(180, 180), direction_of(170, 190)]) * 2.0
    fov = FieldOfView(azimuth_deg=(-35.0, 35.0), elevation_deg=(-25.0, 25.0))
    result = range_image_from_points(d, field_of_view=fov)
    assert 0.05 < result.coverage.mean() < 0.2
    assert result.coverage[180, 180] and not result.coverage[180, 0]


# -- bad input ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("cloud", "reason"),
    [
        (np.zeros((5, 3), np.int32), "float32 or float64"),
        (np.zeros((5, 3), np.float16), "float32 or float64"),
        (np.zeros((5, 4), np.float32), "(N, 3)"),
        (np.zeros((0, 3), np.float32), "holds no point"),
        (np.full((5, 3), np.nan), "holds no finite point"),
        ([[1.0, 2.0, 3.0]], "NumPy array"),
    ],
)
def test_bad_clouds_are_refused_with_one_line(cloud, reason):
    with pytest.raises(InputError, match=None) as error:
        range_image_from_points(cloud)
    assert reason in str(error.value) and "\n" not in str(error.value)


def test_bad_poses_and_fields_of_view_are_refused():
    with pytest.raises(InputError, match="roll_rad"):
        SensorPose(roll_rad=float("nan"))
    with pytest.raises(InputError, match="azimuth_deg"):
        FieldOfView(azimuth_deg=(10.0, -10.0))
    with pytest.raises(InputError, match="elevation_deg"):
        FieldOfView(elevation_deg=(-100.0, 10.0))
    with pytest.raises(InputError, match="too_close_m"):
        range_image_from_rays(np.ones((1, 3)), np.array([1.0]), too_close_m=0.0)


# -- the round trip of a simulated scan -----------------------------------------------------------


@pytest.fixture(scope="module")
def simulated():
    """A clutter scene's world, its scan (seed 1) and its raw scan with the same noise."""
    from afford.sim import sample_scene
    from afford.sim.scanner import add_noise, cast_rays, scan
    from afford.sim.world import World

    world = World(sample_scene("clutter", seed=3))
    image = scan(world, seed=1)
    raw = add_noise(cast_rays(world, SPEC), SPEC, np.random.default_rng(1))
    return image, raw


def test_a_simulated_scan_survives_the_round_trip_through_points(simulated):
    from afford.io.models import load_model

    image, raw = simulated
    model = load_model(MODEL)
    expected, margins = model.predict_image(image, return_margins=True)
    full = FieldOfView()
    # The down-scaled image's returns as points (each at its pixel's centre, a corner of four
    # raw pixels of one block): the image bit for bit, the predictions and margins exactly.
    back = range_image_from_points(sensor_points(image), field_of_view=full)
    np.testing.assert_array_equal(back.image, image)
    predicted, back_margins = model.predict_image(
        back.image, coverage=back.coverage, return_margins=True
    )
    assert predicted.tolist() == expected.tolist()
    np.testing.assert_array_equal(back_margins.data, margins)
    # Stored as float32 (PLY, PCD, PointCloud2): within one float32 step, same predictions.
    single = range_image_from_points(sensor_points(image).astype(np.float32), field_of_view=full)
    np.testing.assert_array_max_ulp(single.image, image, maxulp=1)
    assert model.predict_image(single.image, coverage=single.coverage).tolist() == expected.tolist()
    # The raw scan's returns (720 x 720 points) through the raw grid and the 2 x 2 mean: the
    # simulator's own image.
    raw_points = points(raw, SPEC)[raw < SPEC.max_range_m] @ SCANNER_TO_ROBOT.T
    np.testing.assert_array_equal(
        range_image_from_points(raw_points, field_of_view=full).image, image
    )


def test_a_simulated_scan_s_own_field_of_view_leaves_its_empty_sky_unknown(simulated):
    """Without a field of view, what no point spans (the sky above the clutter) is unknown,
    and with the model's features all over the image nothing is answered: not a guess."""
    from afford.io.models import load_model

    image, _ = simulated
    result = range_image_from_points(sensor_points(image))
    assert result.field_of_view.elevation_deg[1] < 10.0
    assert 0.3 < result.coverage.mean() < 0.8
    predicted = load_model(MODEL).predict_image(result.image, coverage=result.coverage)
    assert predicted.mask.all()
