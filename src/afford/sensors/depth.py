"""Depth images (REP-118) with pinhole intrinsics to the model's range image.

A depth image holds, per pixel ``(u, v)`` (column, row; integer coordinates at pixel centres,
as ROS's ``CameraInfo`` and OpenCV), the depth ``Z`` along the camera's optical axis:

* ``32FC1``: float32 metres; ``NaN`` invalid, ``+inf`` too far (no return), ``-inf`` too close;
* ``16UC1``: uint16 millimetres; ``0`` invalid (no measurement).

The optical frame (REP-103's camera convention: z forward, x right, y down) gives the point
``Z * ((u - cx) / fx, (v - cy) / fy, 1)``; the camera's body frame (x forward, y left, z up,
the frame its ``pose`` is given in, like a lidar's) is ``(z, -x, -y)`` of it. Each pixel is a ray
with a REP-117 reading, projected by :func:`afford.sensors.clouds.range_image_from_rays`: the
image covers the pixels the camera's rays fall into, and nothing else. A 16-bit depth PNG is read
by :func:`afford.io.depth.read_depth_png`.
"""

from __future__ import annotations

import functools

import numpy as np

from afford.errors import InputError
from afford.geometry import ScannerSpec
from afford.sensors.clouds import ProjectedImage, range_image_from_rays
from afford.sensors.frames import SensorPose
from afford.sensors.spec import MAX_DEPTH_PIXELS
from afford.validation import Float, PositiveFloat, frozen

__all__ = [
    "Intrinsics",
    "DEPTH_ENCODINGS",
    "depth_metres",
    "depth_rays",
    "range_image_from_depth",
]

#: The encodings read (sensor_msgs/Image ``encoding``), by NumPy dtype.
DEPTH_ENCODINGS = {"32FC1": np.dtype(np.float32), "16UC1": np.dtype(np.uint16)}


@frozen
class Intrinsics:
    """Pinhole intrinsics of a depth camera, in pixels (``CameraInfo.K``: fx, fy, cx, cy).

    Lens distortion is not modelled: give the intrinsics of a rectified image.
    """

    fx_px: PositiveFloat
    fy_px: PositiveFloat
    cx_px: Float
    cy_px: Float


def depth_metres(
    depth: np.ndarray, *, encoding: str | None = None, field: str = "depth"
) -> np.ndarray:
    """A depth image as float32 metres with REP-118's meanings (NaN invalid, +-inf).

    Parameters
    ----------
    depth : ndarray, shape (H, W)
        float32 metres (``32FC1``) or uint16 millimetres (``16UC1``, 0 = invalid).
    encoding : str, optional
        The message's encoding; must agree with the dtype when given.

    Raises
    ------
    InputError
        Another dtype or shape, an encoding that disagrees, too many pixels.
    """
    if not isinstance(depth, np.ndarray):
        raise InputError(field, type(depth).__name__, "must be a NumPy array")
    if depth.ndim != 2 or 0 in depth.shape:
        raise InputError(f"{field} shape", depth.shape, "must be one 2-D image (H, W)")
    if depth.size > MAX_DEPTH_PIXELS:
        raise InputError(f"{field} shape", depth.shape, f"has more than {MAX_DEPTH_PIXELS} pixels")
    kind = depth.dtype.newbyteorder("=") if depth.dtype.byteorder not in "=|" else depth.dtype
    if kind not in DEPTH_ENCODINGS.values():
        raise InputError(
            f"{field} dtype",
            str(depth.dtype),
            "must be float32 metres (32FC1) or uint16 millimetres (16UC1)",
        )
    if encoding is not None:
        expected = DEPTH_ENCODINGS.get(encoding)
        if expected is None or expected != kind:
            raise InputError(
                f"{field} encoding", encoding, f"does not fit a {kind} image (32FC1 or 16UC1)"
            )
    if kind == np.uint16:
        metres = depth.astype(np.float32) * np.float32(0.001)
        metres[depth == 0] = np.nan
        return metres
    return np.asarray(depth, dtype=np.float32)


@functools.lru_cache(maxsize=8)
def _rays(shape: tuple[int, int], intrinsics: Intrinsics) -> np.ndarray:
    rows, cols = shape
    u = (np.arange(cols) - intrinsics.cx_px) / intrinsics.fx_px
    v = (np.arange(rows) - intrinsics.cy_px) / intrinsics.fy_px
    rays = np.empty((rows, cols, 3))
    rays[..., 0] = 1.0  # optical z: forward
    rays[..., 1] = -u[None, :]  # optical x (right) is -y
    rays[..., 2] = -v[:, None]  # optical y (down) is -z
    rays = rays.reshape(-1, 3)
    rays.setflags(write=False)
    return rays


def depth_rays(shape: tuple[int, int], intrinsics: Intrinsics) -> np.ndarray:
    """The ray of every pixel in the camera's body frame, scaled to unit forward component.

    Returns
    -------
    ndarray, shape (H * W, 3), float64, read-only
        Row-major over the image; a pixel's point is ``depth * ray``.
    """
    if not isinstance(intrinsics, Intrinsics):
        raise InputError("intrinsics", type(intrinsics).__name__, "must be Intrinsics")
    return _rays((int(shape[0]), int(shape[1])), intrinsics)


def range_image_from_depth(
    depth: np.ndarray,
    intrinsics: Intrinsics,
    *,
    scanner: ScannerSpec | None = None,
    pose: SensorPose | None = None,
    encoding: str | None = None,
    too_close_m: float = 0.1,
) -> ProjectedImage:
    """A depth image as the model's range image, covering what the camera sees.

    Parameters
    ----------
    depth : ndarray, shape (H, W)
        float32 metres or uint16 millimetres (REP-118, see the module).
    intrinsics : Intrinsics
        The pinhole camera (fx, fy, cx, cy in pixels).
    scanner : ScannerSpec, optional
        The model's scanner (the paper's by default).
    pose : SensorPose, optional
        The camera body frame's pose (x forward) in the scanner's body frame; None: at the
        scanner origin, looking forward.
    encoding : str, optional
        ``"32FC1"`` or ``"16UC1"``, checked against the dtype.
    too_close_m : float
        Where a too-close (-inf) pixel is put along its ray (metres).

    Returns
    -------
    ProjectedImage
        ``coverage``: the image pixels a valid or +-inf depth pixel's ray falls into.
    """
    if not isinstance(intrinsics, Intrinsics):
        raise InputError("intrinsics", type(intrinsics).__name__, "must be Intrinsics")
    metres = depth_metres(depth, encoding=encoding)
    rays = depth_rays(metres.shape, intrinsics)
    return range_image_from_rays(
        rays, metres.reshape(-1), scanner=scanner, pose=pose, too_close_m=too_close_m
    )
