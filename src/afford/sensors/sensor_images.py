"""Real data into a lidar's or a depth camera's own image: the projection of
:mod:`afford.sensors.projection`, the one the simulator's rays come from.

A model learned with a lidar or a camera (:mod:`afford.sensors`) reads images in that sensor's
layout; these functions put a real cloud or depth image into it. The data is in the sensor's
own frame (REP-103; a camera's optical frame is turned into it as in :mod:`afford.sensors.depth`);
``pose`` (``--sensor-pose``) is the data's frame in the model sensor's frame, for data from a
sensor mounted otherwise (None: the same frame).

Readings follow :mod:`afford.sensors.clouds` (REP-117 / REP-118) with one difference: a finite
reading is a return; ``+inf`` marks its pixel seen with no return; ``-inf`` (too close) is a
return at ``too_close_m``; and an invalid reading (``NaN``, a 16UC1 0) of a depth image marks
its pixel seen with no return too, where the KURT3D's projection leaves it unseen. In the
camera's own image every pixel inside the real image's frame is then seen, as every pixel of
the simulated camera is: the features count only returns (the statistics) and pixels whose
neighbours are returns (the normals), so a missing reading weighs as the sky does, and a
behaviour is not made unknown by a few scattered holes (a real image's holes at occluding
edges and dark surfaces; 7 % of the Middlebury Motorcycle image in tests/data). A lidar's pixel
that no point falls into, in a column some point falls into, is seen with no return (a lidar
drops the points of beams that hit nothing).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from afford.errors import InputError
from afford.sensors.clouds import ProjectedImage, check_points
from afford.sensors.depth import Intrinsics, depth_metres, depth_rays
from afford.sensors.frames import FieldOfView, SensorPose
from afford.sensors.projection import SensorImage, project_points, sensor_directions
from afford.sensors.spec import DepthCameraSpec, LidarSpec

__all__ = ["sensor_image_from_points", "sensor_image_from_depth", "camera_intrinsics_of"]


def _in_frame(points: np.ndarray, pose: SensorPose | None) -> np.ndarray:
    if pose is None:
        return points
    return points @ pose.rotation.T + pose.translation_m


def _fov_coverage(sensor: LidarSpec | DepthCameraSpec, fov: FieldOfView) -> np.ndarray:
    """The sensor's pixels whose ray lies inside ``fov`` (azimuth, elevation in degrees)."""
    dirs = sensor_directions(sensor)
    az = np.degrees(np.arctan2(dirs[..., 1], dirs[..., 0]))
    el = np.degrees(np.arctan2(dirs[..., 2], np.hypot(dirs[..., 0], dirs[..., 1])))
    (a0, a1), (e0, e1) = fov.azimuth_deg, fov.elevation_deg
    inside_az = (az >= a0) & (az <= a1) if a0 <= a1 else (az >= a0) | (az <= a1)
    return inside_az & (el >= e0) & (el <= e1)


def _as_projected(image: SensorImage, fov: FieldOfView | None) -> ProjectedImage:
    return ProjectedImage(
        image=image.image,
        coverage=image.coverage,
        n_points=image.n_points,
        n_invalid=image.n_invalid,
        n_outside=image.n_outside,
        n_returns=image.n_returns,
        field_of_view=fov,
    )


def sensor_image_from_points(
    points: np.ndarray,
    sensor: LidarSpec | DepthCameraSpec,
    *,
    pose: SensorPose | None = None,
    field_of_view: FieldOfView | None = None,
) -> ProjectedImage:
    """A cloud in the sensor's image.

    Parameters
    ----------
    points : (n, 3) float
        Metres, in the data's frame (the sensor's own, unless ``pose``).
    sensor : LidarSpec or DepthCameraSpec
        The model's sensor.
    pose : SensorPose, optional
        The data's frame in the sensor's frame (``--sensor-pose``).
    field_of_view : FieldOfView, optional
        Where the data's sensor saw (``--fov``): then exactly the pixels inside it are covered.

    Returns
    -------
    ProjectedImage
        In the sensor's ``image_shape``.
    """
    pts = check_points(points)
    projected = _as_projected(project_points(_in_frame(pts, pose), sensor), field_of_view)
    if field_of_view is not None:
        projected = dataclasses.replace(projected, coverage=_fov_coverage(sensor, field_of_view))
    return projected


def camera_intrinsics_of(sensor: DepthCameraSpec) -> Intrinsics:
    """A camera sensor's intrinsics as :class:`afford.sensors.depth.Intrinsics`."""
    return Intrinsics(fx_px=sensor.fx, fy_px=sensor.fy, cx_px=sensor.cx, cy_px=sensor.cy)


def sensor_image_from_depth(
    depth: np.ndarray,
    sensor: LidarSpec | DepthCameraSpec,
    intrinsics: Intrinsics | None = None,
    *,
    pose: SensorPose | None = None,
    encoding: str | None = None,
    too_close_m: float = 0.1,
) -> ProjectedImage:
    """A depth image in the sensor's image (the model's camera, or a lidar).

    Parameters
    ----------
    depth : (H, W)
        float32 metres or uint16 millimetres (REP-118).
    sensor : LidarSpec or DepthCameraSpec
        The model's sensor.
    intrinsics : Intrinsics, optional
        The depth image's own camera (``--intrinsics``); by default the model's camera's, which
        then must have the image's size.
    pose, encoding, too_close_m
        As :func:`sensor_image_from_points` and
        :func:`afford.sensors.depth.range_image_from_depth`.

    Raises
    ------
    InputError
        ``--intrinsics`` missing where the image is not the model camera's size.
    """
    metres = depth_metres(depth, encoding=encoding)
    if intrinsics is None:
        if not isinstance(sensor, DepthCameraSpec) or metres.shape != sensor.image_shape:
            shape = f"{metres.shape[1]} x {metres.shape[0]}"
            own = (
                f"the model's camera is {sensor.width} x {sensor.height}"
                if isinstance(sensor, DepthCameraSpec)
                else "the model's sensor is a lidar"
            )
            raise InputError(
                "--intrinsics", f"none, for a {shape} depth image", f"must be given: {own}"
            )
        intrinsics = camera_intrinsics_of(sensor)
    rays = depth_rays(metres.shape, intrinsics)
    flat = metres.reshape(-1).astype(np.float64)
    unit = rays / np.linalg.norm(rays, axis=1, keepdims=True)
    finite = np.isfinite(flat) & (flat > 0)
    seen = finite | np.isposinf(flat) | np.isneginf(flat)
    # A pixel's point is depth x ray (ray's forward component 1); -inf: a return too_close_m
    # along the ray; +inf: its direction only, far beyond any horizon.
    points = np.where(finite[:, None], flat[:, None] * rays, unit)
    points[np.isneginf(flat)] = too_close_m * unit[np.isneginf(flat)]
    # +inf and invalid readings: their direction only, far beyond any horizon (seen, no return).
    far = np.isposinf(flat) | ~seen
    points[far] = unit[far] * (2.0 * sensor.max_range_m + 1.0)
    projected = project_points(_in_frame(points, pose), sensor, returns=finite | np.isneginf(flat))
    # Invalid readings are counted as readings (REP-118), not as bad points of a cloud.
    return dataclasses.replace(
        _as_projected(projected, None), n_invalid=int(np.count_nonzero(~seen))
    )
