"""Depth images (REP-118) to the model's range image: an analytic floor and box seen by a
camera with known intrinsics lands where the scanner's geometry says; encodings, codes (the PNG
files: tests/io/test_depth_png.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from afford.errors import InputError
from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, unit_directions
from afford.sensors.depth import Intrinsics, depth_metres, depth_rays, range_image_from_depth
from afford.sensors.frames import SensorPose

SPEC = ScannerSpec()
K = Intrinsics(fx_px=250.0, fy_px=250.0, cx_px=159.5, cy_px=119.5)  # 320 x 240, ~65 x 51 deg
SHAPE = (240, 320)
FLOOR_Z = -0.40  # the floor, 0.40 m below the scanner (the paper's robot)
BOX = (np.array([1.5, -0.3, FLOOR_Z]), np.array([2.0, 0.3, 0.1]))  # min and max corners


def cast(origin: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Distance along unit ``directions`` from ``origin`` to the floor or the box (inf: none)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = (FLOOR_Z - origin[2]) / directions[..., 2]
        t_floor = np.where(t_floor > 0, t_floor, np.inf)
        lo = (BOX[0] - origin) / directions
        hi = (BOX[1] - origin) / directions
    near = np.nanmax(np.minimum(lo, hi), axis=-1)
    far = np.nanmin(np.maximum(lo, hi), axis=-1)
    t_box = np.where((near <= far) & (far > 0), np.maximum(near, 0), np.inf)
    return np.minimum(t_floor, t_box)


def camera_depth(pose: SensorPose) -> np.ndarray:
    """The float32 depth image (Z along the optical axis) the camera at ``pose`` sees."""
    rays = depth_rays(SHAPE, K)  # body frame, unit forward component
    norms = np.linalg.norm(rays, axis=1)
    world = rays @ pose.rotation.T / norms[:, None]
    distance = cast(pose.translation_m, world)
    return (distance / norms).reshape(SHAPE).astype(np.float32)


def scanner_truth() -> np.ndarray:
    """The range of every image pixel's centre direction, seen from the scanner origin."""
    directions = unit_directions(SPEC) @ SCANNER_TO_ROBOT.T
    return cast(np.zeros(3), directions)


def frustum(pose: SensorPose, margin_px: float) -> np.ndarray:
    """Image pixels whose centre direction projects inside the camera image (+ margin)."""
    d = unit_directions(SPEC) @ SCANNER_TO_ROBOT.T @ pose.rotation  # camera body frame
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K.cx_px - K.fx_px * d[..., 1] / d[..., 0]
        v = K.cy_px - K.fy_px * d[..., 2] / d[..., 0]
    return (
        (d[..., 0] > 0)
        & (u >= -0.5 - margin_px)
        & (u <= SHAPE[1] - 0.5 + margin_px)
        & (v >= -0.5 - margin_px)
        & (v <= SHAPE[0] - 0.5 + margin_px)
    )


@pytest.mark.parametrize(
    "pose",
    [SensorPose(), SensorPose(x_m=0.1, z_m=0.05, pitch_rad=0.3, yaw_rad=-0.2)],
    ids=["at the scanner", "ahead, pitched down, turned right"],
)
def test_a_floor_and_a_box_land_where_the_geometry_says(pose):
    result = range_image_from_depth(camera_depth(pose), K, pose=pose)
    image, coverage = result.image, result.coverage
    truth = np.minimum(scanner_truth(), SPEC.max_range_m)
    assert 0.04 < coverage.mean() < 0.2
    if pose == SensorPose():
        # Covered: the camera's frustum, to a pixel at its border. (Moved off the scanner
        # origin, the near floor shifts by parallax: no frustum from the origin bounds it.)
        assert coverage[frustum(pose, -2.0)].all()
        assert not coverage[~frustum(pose, 2.0)].any()
    # Each covered pixel's range lies within the truth over its neighbours, to 1 cm: a raw
    # pixel keeps its nearest depth ray, not its centre's (the pixel binning), and the image
    # pixel is the mean of its raw pixels' returns.
    low = ndimage.minimum_filter(truth, 3) - 0.01
    high = ndimage.maximum_filter(truth, 3) + 0.01
    inside = coverage & (ndimage.minimum_filter(coverage, 3) > 0)
    assert inside.sum() > 0.8 * coverage.sum()
    assert ((image >= low) & (image <= high))[inside].all()
    # The box is where it is: its pixels (10 % nearer than the floor behind them) agree with the
    # truth's but for its outline.
    down = (unit_directions(SPEC) @ SCANNER_TO_ROBOT.T)[..., 2]
    with np.errstate(divide="ignore"):
        floor_only = np.where(down < 0, FLOOR_Z / down, np.inf)
    seen_box = inside & (image < 0.9 * floor_only)
    true_box = inside & (truth < 0.9 * floor_only)
    assert true_box.sum() > 200
    outline = ndimage.binary_dilation(true_box) & ~ndimage.binary_erosion(true_box)
    assert not ((seen_box ^ true_box) & ~outline).any()


def test_a_plane_facing_the_camera_reads_its_distance_over_the_cosine():
    result = range_image_from_depth(np.full(SHAPE, 2.0, np.float32), K)
    forward = (unit_directions(SPEC) @ SCANNER_TO_ROBOT.T)[..., 0]
    inside = ndimage.minimum_filter(result.coverage, 3) > 0
    assert inside.sum() > 10_000
    error = np.abs(result.image - 2.0 / forward)[inside]
    assert error.max() < 0.01  # the binning: a raw pixel of 0.25 deg, rays of 0.23 deg


def test_16uc1_millimetres_read_as_the_same_metres_and_zero_is_invalid():
    depth = np.minimum(camera_depth(SensorPose()), 30.0)  # the sky 30 m away
    mm = np.round(depth * 1000).astype(np.uint16)
    metres = depth_metres(mm)
    assert metres.dtype == np.float32
    np.testing.assert_allclose(metres, mm / 1000.0, rtol=1e-6)
    np.testing.assert_array_equal(
        np.isnan(depth_metres(np.array([[0, 5]], np.uint16))), [[True, False]]
    )
    mm[:, :160] = 0  # the left half invalid
    result = range_image_from_depth(mm, K)
    full = range_image_from_depth(np.round(depth * 1000).astype(np.uint16), K)
    assert result.coverage.sum() < 0.6 * full.coverage.sum()
    assert result.n_invalid == 240 * 160
    # Invalid pixels cover nothing: the image's left of the camera's axis is unknown.
    _, col = np.argwhere(full.coverage).mean(axis=0)
    assert (
        result.coverage[:, : int(col) - 5].sum() == 0
        or result.coverage[:, int(col) + 5 :].sum() == 0
    )


def test_rep118_codes_of_32fc1():
    depth = np.full(SHAPE, 2.0, np.float32)
    depth[:, :100] = np.nan  # invalid: unknown
    depth[:, 100:200] = np.inf  # too far: seen, no return
    depth[:, 200:] = -np.inf  # too close: a return at too_close_m
    result = range_image_from_depth(depth, K, too_close_m=0.25)
    left = frustum(SensorPose(), -2.0) & (unit_directions(SPEC)[..., 2] > 0.55)  # its far left
    assert not result.coverage[left].any()
    values = result.image[result.coverage]
    assert set(np.unique(values).tolist()) <= {np.float32(0.25), np.float32(SPEC.max_range_m)}
    assert (values == np.float32(0.25)).any() and (values == SPEC.max_range_m).any()


@pytest.mark.parametrize("dtype", [np.float64, np.uint8, np.int32, np.int16])
def test_other_depth_dtypes_are_refused(dtype):
    with pytest.raises(InputError, match="float32 metres .32FC1. or uint16 millimetres"):
        range_image_from_depth(np.ones(SHAPE, dtype), K)


def test_bad_depth_inputs_are_refused():
    with pytest.raises(InputError, match="encoding"):
        range_image_from_depth(np.ones(SHAPE, np.uint16), K, encoding="32FC1")
    with pytest.raises(InputError, match="2-D"):
        range_image_from_depth(np.ones((2, 3, 4), np.float32), K)
    with pytest.raises(InputError, match="fx_px"):
        Intrinsics(fx_px=0.0, fy_px=1.0, cx_px=0.0, cy_px=0.0)
    with pytest.raises(InputError, match="Intrinsics"):
        range_image_from_depth(np.ones(SHAPE, np.float32), (250, 250, 160, 120))


def test_the_optical_frame_is_turned_into_the_body_frame():
    """The pixel right of and below the principal point looks right (-y) and down (-z)."""
    rays = depth_rays((3, 3), Intrinsics(fx_px=1.0, fy_px=1.0, cx_px=1.0, cy_px=1.0))
    np.testing.assert_array_equal(rays[4], [1.0, 0.0, 0.0])  # the centre: straight ahead
    np.testing.assert_array_equal(rays[8], [1.0, -1.0, -1.0])  # bottom right
    assert math.isclose(np.degrees(np.arctan2(-rays[5, 1], rays[5, 0])), 45.0)
