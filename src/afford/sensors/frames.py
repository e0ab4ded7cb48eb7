"""The frames of real-sensor input: a sensor's pose on the scanner, and its field of view.

* the **sensor frame**: a sensor's own frame, REP-103 (x forward, y left, z up), the sensor at
  its origin (a camera's optical frame, z forward, is turned into it by
  :mod:`afford.sensors.depth`);
* the **scanner's body frame**: the model's scanner origin with the robot's axes (x forward,
  y left, z up); :class:`SensorPose` is a sensor frame's pose in it;
* the **scanner frame** of :mod:`afford.geometry` (x forward, y up, z right), reached by
  :data:`afford.geometry.SCANNER_TO_ROBOT`.

A :class:`FieldOfView` is where a sensor can see, as azimuth and elevation in its own frame;
:func:`fov_mask` marks the range-image pixels inside it (docs/io.md).
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np

from afford.errors import InputError
from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, unit_directions
from afford.validation import Float, frozen

__all__ = ["SensorPose", "FieldOfView", "fov_mask", "inferred_fov", "pixel_angles_deg"]


@frozen
class SensorPose:
    """The sensor frame's pose in the scanner's body frame (REP-103, metres and radians).

    A point ``p`` of the sensor frame is ``R @ p + t`` there, with ``t = (x_m, y_m, z_m)`` and
    ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (ROS's fixed-axis roll, pitch, yaw, as tf2's
    ``setRPY``). All zero: the sensor sits at the model's scanner origin, looking forward.
    """

    x_m: Float = 0.0
    y_m: Float = 0.0
    z_m: Float = 0.0
    roll_rad: Float = 0.0
    pitch_rad: Float = 0.0
    yaw_rad: Float = 0.0

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) float64: sensor-frame vectors to the scanner's body frame."""
        cr, sr = math.cos(self.roll_rad), math.sin(self.roll_rad)
        cp, sp = math.cos(self.pitch_rad), math.sin(self.pitch_rad)
        cy, sy = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        return rz @ ry @ rx

    @property
    def translation_m(self) -> np.ndarray:
        """(3,) float64: the sensor origin in the scanner's body frame."""
        return np.array([self.x_m, self.y_m, self.z_m])


@frozen
class FieldOfView:
    """Where a sensor can see, as angles in its own frame (degrees).

    Parameters
    ----------
    azimuth_deg : (float, float)
        From, to, counter-clockwise about z from x forward (left positive): ``(-180, 180)``
        all round, ``(-35, 35)`` a 70 deg camera. ``to - from`` is at most 360; an interval
        across the back is written e.g. ``(150, 210)``.
    elevation_deg : (float, float)
        From, to, up positive, within -90..90.
    """

    azimuth_deg: tuple[Float, Float] = (-180.0, 180.0)
    elevation_deg: tuple[Float, Float] = (-90.0, 90.0)

    def __post_init__(self) -> None:
        lo, hi = self.azimuth_deg
        if not (-360.0 <= lo < hi <= lo + 360.0 and hi <= 720.0):
            raise InputError("azimuth_deg", self.azimuth_deg, "must be from < to <= from + 360")
        lo, hi = self.elevation_deg
        if not (-90.0 <= lo < hi <= 90.0):
            raise InputError("elevation_deg", self.elevation_deg, "must be -90 <= from < to <= 90")


#: Bins of the azimuth histogram of the inferred field of view (0.25 deg).
_AZ_BINS = 1440


def inferred_fov(
    seen: np.ndarray, scanner: ScannerSpec, pose: SensorPose | None
) -> FieldOfView | None:
    """The field of view spanned by the ``seen`` pixels (shape ``scanner.image_shape``): the
    angular box of their centres in the sensor frame, the largest empty azimuth gap left out;
    None if no pixel is seen."""
    az, el = pixel_angles_deg(scanner, pose)
    az_lo = np.full(_AZ_BINS, np.inf)
    az_hi = np.full(_AZ_BINS, -np.inf)
    extent = np.array([np.inf, -np.inf])
    _angular_extent(seen, az, el, az_lo, az_hi, extent)
    if not extent[0] <= extent[1]:
        return None
    elevation = (float(extent[0]), float(extent[1]))
    if elevation[1] <= elevation[0]:
        elevation = (max(elevation[0] - 1e-9, -90.0), min(elevation[1] + 1e-9, 90.0))
    occupied = np.isfinite(az_lo)
    if occupied.all():
        return FieldOfView(azimuth_deg=(-180.0, 180.0), elevation_deg=elevation)
    first, last = _around_largest_gap(occupied)
    lo, hi = float(az_lo[first]), float(az_hi[last])
    if hi <= lo:
        hi += 360.0
    return FieldOfView(azimuth_deg=(lo, hi), elevation_deg=elevation)


@numba.njit(cache=True, nogil=True)
def _angular_extent(
    seen: np.ndarray,
    az: np.ndarray,
    el: np.ndarray,
    az_lo: np.ndarray,
    az_hi: np.ndarray,
    extent: np.ndarray,
) -> None:
    """Over the seen pixels: least and greatest azimuth per azimuth bin, least and greatest
    elevation (``extent``)."""
    n_bins = az_lo.shape[0]
    rows, cols = seen.shape
    for r in range(rows):
        for c in range(cols):
            if not seen[r, c]:
                continue
            e = el[r, c]
            extent[0] = min(extent[0], e)
            extent[1] = max(extent[1], e)
            a = az[r, c]
            b = min(int((a + 180.0) * (n_bins / 360.0)), n_bins - 1)
            az_lo[b] = min(az_lo[b], a)
            az_hi[b] = max(az_hi[b], a)


@numba.njit(cache=True, nogil=True)
def _inside_fov(
    az: np.ndarray, el: np.ndarray, lo: float, span: float, e_lo: float, e_hi: float
) -> np.ndarray:
    out = np.empty(az.shape, dtype=np.bool_)
    rows, cols = az.shape
    for r in range(rows):
        for c in range(cols):
            e = el[r, c]
            inside = e >= e_lo and e <= e_hi
            if span < 360.0:
                turn = az[r, c] - lo  # within -540..540: lo is in -360..360
                while turn < 0.0:
                    turn += 360.0
                while turn >= 360.0:
                    turn -= 360.0
                inside = inside and turn <= span
            out[r, c] = inside
    return out


@numba.njit(cache=True, nogil=True)
def _around_largest_gap(occupied: np.ndarray) -> tuple[int, int]:
    """The occupied bins either side of the largest cyclic run of empty bins: (the first after
    it, the last before it). At least one bin is occupied and one empty."""
    n = occupied.shape[0]
    first = 0
    while not occupied[first]:
        first += 1
    run, best, best_end = 0, 0, first
    for step in range(1, n + 1):
        b = (first + step) % n
        if occupied[b]:
            run = 0
        else:
            run += 1
            if run > best:
                best, best_end = run, b
    return (best_end + 1) % n, (best_end - best) % n


def pixel_angles_deg(
    scanner: ScannerSpec, pose: SensorPose | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth and elevation (degrees) of every image pixel's centre direction in the sensor
    frame (cached per scanner and rotation).

    Returns
    -------
    azimuth_deg, elevation_deg : ndarray, shape scanner.image_shape, float64, read-only
    """
    rotation = np.eye(3) if pose is None else pose.rotation
    return _pixel_angles(scanner, np.ascontiguousarray(rotation, dtype=np.float64).tobytes())


@functools.lru_cache(maxsize=8)
def _pixel_angles(scanner: ScannerSpec, rotation: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth and elevation (deg) of every image pixel's centre direction, sensor frame."""
    r = np.frombuffer(rotation).reshape(3, 3)
    dirs = unit_directions(scanner) @ SCANNER_TO_ROBOT.T @ r  # rows: (R^T S d)^T
    az = np.degrees(np.arctan2(dirs[..., 1], dirs[..., 0]))
    el = np.degrees(np.arcsin(np.clip(dirs[..., 2], -1.0, 1.0)))
    for array in (az, el):
        array.setflags(write=False)
    return az, el


def fov_mask(
    field_of_view: FieldOfView, scanner: ScannerSpec, pose: SensorPose | None = None
) -> np.ndarray:
    """Pixels whose centre direction, turned into the sensor frame, lies in ``field_of_view``.

    Returns
    -------
    ndarray, shape scanner.image_shape, bool
    """
    az, el = pixel_angles_deg(scanner, pose)
    lo, hi = field_of_view.azimuth_deg
    e_lo, e_hi = field_of_view.elevation_deg
    return _inside_fov(az, el, float(lo), float(hi - lo), float(e_lo), float(e_hi))
