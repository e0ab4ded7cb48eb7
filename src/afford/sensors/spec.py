"""The sensor a robot perceives with: the paper's KURT3D sweep, a spinning lidar, a depth camera.

A sensor is a frozen, validated dataclass (SI units in field names):

* :class:`afford.geometry.ScannerSpec` (``kind = "kurt3d"``): the paper's 3D scanner (4.1),
  mounted by the robot (:class:`afford.sim.robot.RobotSpec`'s scanner fields). Its image holds
  the robot's own body in its bottom rows, as the paper's does.
* :class:`LidarSpec` (``kind = "lidar"``): a spinning multi-beam lidar; the image's rows are
  its beams (top beam first), its columns the azimuths from the left edge of the horizontal
  field of view to the right, as the KURT3D's image reads.
* :class:`DepthCameraSpec` (``kind = "depth_camera"``): a pinhole depth camera, optical axis
  along the pose's x; the image is the camera's own pixel grid, each pixel the range (not the
  depth) along its ray.

The lidar and the camera are mounted by ``pose_m_deg``: ``x, y, z`` (m) and ``roll, pitch,
yaw`` (deg, ROS's fixed-axis RPY) in the robot's **base frame**: REP-103 axes (x forward, y
left, z up), its origin on the floor below the chassis centre (``base_footprint``), so ``z``
is the height above a flat floor. Their simulated rays see the world only, never the robot's
own body (:mod:`afford.sim.sensor_rays`), as a real cloud does not hold it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Literal

from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.validation import Float, NonNegativeFloat, PositiveFloat, PositiveInt, frozen

__all__ = [
    "LidarSpec",
    "DepthCameraSpec",
    "Sensor",
    "SENSOR_KINDS",
    "sensor_kind",
    "sensor_from_dict",
    "sensor_to_dict",
    "is_sensor",
]

Pose6 = tuple[Float, Float, Float, Float, Float, Float]

#: Fewest beams, columns or pixels along an axis: the feature grid needs 10 fine cells.
MIN_SAMPLES = 10
#: The largest pixel count of one image (a 2-megapixel camera): beyond it a scan is too slow.
MAX_RAYS = 2_000_000
#: The most pixels a real depth image may have (a 4K image is 8.3 million): checked on an array
#: (:func:`afford.sensors.depth.depth_metres`) and on a file's header before it is decoded
#: (:func:`afford.io.depth.read_depth_png`).
MAX_DEPTH_PIXELS = 16_777_216


def _check_pose(pose: tuple[float, ...], field: str) -> None:
    if any(abs(a) > 360 for a in pose[3:]):
        raise InputError(f"{field}", list(pose), "roll, pitch and yaw must be within +-360 deg")


@frozen
class LidarSpec:
    """A spinning multi-beam lidar (REP-103 sensor frame: x forward, y left, z up).

    Parameters
    ----------
    pose_m_deg : (6,) float
        ``x, y, z`` (m), ``roll, pitch, yaw`` (deg) in the robot's base frame.
    vertical_fov_deg : (lo, hi)
        Elevation of the lowest and the highest beam (deg, > -90 and < 90, lo < hi).
    beams : int
        Number of beams, evenly spaced from ``hi`` down to ``lo`` (ignored where
        ``beam_elevations_deg`` is given).
    horizontal_fov_deg : (lo, hi)
        Azimuths afford uses (deg, within -180..180, positive to the left). A spinning lidar
        sees all round; the front half (-90..90, the KURT3D's 180 deg) is the default.
    columns : int
        Azimuth samples over ``horizontal_fov_deg`` (360: 0.5 deg apart over 180 deg).
    beam_elevations_deg : tuple of float, optional
        Each beam's elevation (deg), for a lidar whose beams are not evenly spaced.
    max_range_m : float
        Range horizon: a return beyond it reads as no return (``max_range_m``).
    noise_sigma_m : float
        Gaussian range noise of the simulated returns.
    """

    kind: Literal["lidar"] = "lidar"
    pose_m_deg: Pose6 = (0.0, 0.0, 0.5, 0.0, 0.0, 0.0)
    vertical_fov_deg: tuple[Float, Float] = (-15.0, 15.0)
    beams: PositiveInt = 16
    horizontal_fov_deg: tuple[Float, Float] = (-90.0, 90.0)
    columns: PositiveInt = 360
    beam_elevations_deg: tuple[Float, ...] | None = None
    max_range_m: PositiveFloat = 10.0
    noise_sigma_m: NonNegativeFloat = 0.01

    def __post_init__(self) -> None:
        _check_pose(self.pose_m_deg, "pose_m_deg")
        lo, hi = self.vertical_fov_deg
        if not (-90 < lo < hi < 90):
            raise InputError(
                "vertical_fov_deg", list(self.vertical_fov_deg), "must be lo < hi within (-90, 90)"
            )
        lo, hi = self.horizontal_fov_deg
        if not (-180 <= lo < hi <= 180):
            raise InputError(
                "horizontal_fov_deg",
                list(self.horizontal_fov_deg),
                "must be lo < hi within [-180, 180]",
            )
        if self.beam_elevations_deg is not None:
            els = self.beam_elevations_deg
            if len(els) != self.beams:
                raise InputError(
                    "beam_elevations_deg",
                    len(els),
                    f"must list one elevation per beam ({self.beams})",
                )
            if len(set(els)) != len(els) or not all(-90 < e < 90 for e in els):
                raise InputError(
                    "beam_elevations_deg", list(els), "must be distinct and within (-90, 90)"
                )
            if (
                min(els) < self.vertical_fov_deg[0] - 1e-9
                or max(els) > self.vertical_fov_deg[1] + 1e-9
            ):
                raise InputError(
                    "beam_elevations_deg",
                    [min(els), max(els)],
                    f"must lie within vertical_fov_deg {list(self.vertical_fov_deg)}",
                )
        for name, value in (("beams", self.beams), ("columns", self.columns)):
            if value < MIN_SAMPLES:
                raise InputError(name, value, f"must be at least {MIN_SAMPLES} (the feature grid)")
        if self.beams * self.columns > MAX_RAYS:
            raise InputError(
                "columns", self.columns, f"beams x columns must be at most {MAX_RAYS} rays"
            )

    @property
    def image_shape(self) -> tuple[int, int]:
        """(rows, cols): (beams, columns)."""
        return (self.beams, self.columns)

    raw_shape = image_shape

    @property
    def downscale(self) -> int:
        """The image is the scan itself (no averaging)."""
        return 1


@frozen
class DepthCameraSpec:
    """A pinhole depth camera: pixel ``(u, v)`` (column, row; centres at integers, OpenCV's
    convention) looks along ``((u - cx) / fx, (v - cy) / fy, 1)`` in its optical frame (x
    right, y down, z forward), whose z is the pose's x.

    Parameters
    ----------
    pose_m_deg : (6,) float
        ``x, y, z`` (m), ``roll, pitch, yaw`` (deg) of the camera body frame (REP-103, x along
        the optical axis) in the robot's base frame.
    width, height : int
        Pixels.
    fx, fy, cx, cy : float
        Focal lengths and principal point (pixels).
    max_range_m : float
        Range horizon: farther reads as no return.
    noise_sigma_m : float
        Gaussian range noise of the simulated returns.
    """

    kind: Literal["depth_camera"] = "depth_camera"
    pose_m_deg: Pose6 = (0.22, 0.0, 0.3, 0.0, 0.0, 0.0)
    width: PositiveInt = 424
    height: PositiveInt = 240
    fx: PositiveFloat = 223.4
    fy: PositiveFloat = 216.5
    cx: Float = 211.5
    cy: Float = 119.5
    max_range_m: PositiveFloat = 10.0
    noise_sigma_m: NonNegativeFloat = 0.01

    def __post_init__(self) -> None:
        _check_pose(self.pose_m_deg, "pose_m_deg")
        for name, value in (("width", self.width), ("height", self.height)):
            if value < MIN_SAMPLES:
                raise InputError(name, value, f"must be at least {MIN_SAMPLES} (the feature grid)")
        if self.width * self.height > MAX_RAYS:
            raise InputError("width", self.width, f"width x height must be at most {MAX_RAYS}")
        for name, value, size in (("cx", self.cx, self.width), ("cy", self.cy, self.height)):
            if not (-0.5 <= value <= size - 0.5):
                raise InputError(name, value, f"must lie in the image (-0.5 .. {size - 0.5})")

    @property
    def image_shape(self) -> tuple[int, int]:
        """(rows, cols): (height, width)."""
        return (self.height, self.width)

    raw_shape = image_shape

    @property
    def downscale(self) -> int:
        """The image is the camera's own (no averaging)."""
        return 1

    @property
    def fov_deg(self) -> tuple[float, float]:
        """Horizontal and vertical field of view, edge to edge (deg)."""
        h = math.degrees(
            math.atan((self.cx + 0.5) / self.fx) + math.atan((self.width - 0.5 - self.cx) / self.fx)
        )
        v = math.degrees(
            math.atan((self.cy + 0.5) / self.fy)
            + math.atan((self.height - 0.5 - self.cy) / self.fy)
        )
        return (h, v)


#: Every kind of sensor.
Sensor = ScannerSpec | LidarSpec | DepthCameraSpec
SENSOR_KINDS = {"kurt3d": ScannerSpec, "lidar": LidarSpec, "depth_camera": DepthCameraSpec}


def is_sensor(value: object) -> bool:
    """Whether ``value`` is one of the sensor classes."""
    return isinstance(value, ScannerSpec | LidarSpec | DepthCameraSpec)


def sensor_kind(sensor: Sensor) -> str:
    """``"kurt3d"``, ``"lidar"`` or ``"depth_camera"``."""
    if isinstance(sensor, ScannerSpec):
        return "kurt3d"
    return sensor.kind


def sensor_from_dict(data: Any, *, where: str = "sensor") -> Sensor:
    """A sensor from its JSON object: ``kind`` chooses the class (none: the KURT3D's scanner,
    as every dataset and model written before sensors existed).

    A lidar's or a camera's ``pose`` (``[x, y, z, roll, pitch, yaw]``, m and deg) is taken for
    ``pose_m_deg``, and a lidar's ``horizontal_resolution_deg`` for the ``columns`` it gives.

    Raises
    ------
    InputError
        An unknown kind, a missing or unknown field, a value out of range.
    """
    from afford.validation import from_dict

    if not isinstance(data, dict):
        raise InputError(where, data, "must be a JSON object")
    data = dict(data)
    kind = data.get("kind", "kurt3d")
    if kind not in SENSOR_KINDS:
        raise InputError(f"{where}.kind", kind, f"must be one of {sorted(SENSOR_KINDS)}")
    if kind == "kurt3d":
        data.pop("kind", None)
        return from_dict(ScannerSpec, data, where=where)
    if "pose" in data:
        if "pose_m_deg" in data:
            raise InputError(f"{where}.pose", data["pose"], "give pose or pose_m_deg, not both")
        data["pose_m_deg"] = data.pop("pose")
    if kind == "lidar" and "horizontal_resolution_deg" in data:
        step = data.pop("horizontal_resolution_deg")
        if "columns" in data:
            raise InputError(
                f"{where}.horizontal_resolution_deg", step, "give columns or it, not both"
            )
        if isinstance(step, bool) or not isinstance(step, int | float) or not step > 0:
            raise InputError(
                f"{where}.horizontal_resolution_deg", step, "must be a positive number"
            )
        lo, hi = data.get("horizontal_fov_deg", (-90.0, 90.0))
        data["columns"] = max(1, round((float(hi) - float(lo)) / float(step)))
    required = {
        "lidar": ("pose_m_deg", "vertical_fov_deg", "beams"),
        "depth_camera": ("pose_m_deg", "width", "height", "fx", "fy", "cx", "cy"),
    }[kind]
    for name in required:
        if name not in data:
            shown = "pose" if name == "pose_m_deg" else name
            raise InputError(f"{where}.{shown}", None, f"is required for a {kind}")
    return from_dict(SENSOR_KINDS[kind], data, where=where)


def sensor_to_dict(sensor: Sensor) -> dict[str, Any]:
    """The sensor as its JSON object (tuples as lists): ``kind`` first for a lidar or a camera;
    the KURT3D's fields alone, as datasets and models have always stored its scanner."""
    from afford.validation import to_dict

    if isinstance(sensor, ScannerSpec):
        # No "kind": the KURT3D's dict stays what datasets and models have always stored.
        return dataclasses.asdict(sensor)
    return to_dict(sensor)
