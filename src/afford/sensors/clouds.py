"""A real sensor's points and rays into the model's range image, with a coverage mask.

A lidar's point cloud or a depth camera's rays become the 360 x 360 range image the model was
learned on, in the angular layout of the simulated scanner (:mod:`afford.geometry`: one layout
for both directions, :func:`~afford.geometry.unit_directions` and its inverse
:func:`~afford.geometry.locate_points`), and a mask of the pixels the sensor saw (docs/io.md).

Points are in the sensor frame (REP-103: x forward, y left, z up); ``pose`` is the sensor's
pose in the scanner's body frame, None the identity (the frames: :mod:`afford.sensors.frames`).

How the image is made, as the simulator makes its images: every point lands in the pixel of
its direction seen from the scanner origin *on the raw grid* (720 x 720), each raw pixel keeps
its nearest return (the first hit of the simulated ray), and the raw grid is averaged 2 x 2
over its returns by :func:`afford.geometry.downscale`, the simulator's own function. A point at
or beyond ``max_range_m`` is no return; a pixel no point falls into reads ``max_range_m``.

REP-117 readings (:func:`range_image_from_rays`): a finite range is a point; ``+inf`` (no return
within range) marks its pixel seen with no return (``max_range_m``, as a simulated ray that hits
nothing); ``-inf`` (too close) is a return at ``too_close_m`` along the ray (something is there,
nearer than the sensor measures; the simulated scanner, with no minimum range, would return its
true distance); ``NaN`` (invalid) leaves its pixel unseen. A cloud's non-finite or zero points
are invalid: dropped and counted.
"""

from __future__ import annotations

import dataclasses
import math
import threading

import numba
import numpy as np

from afford.errors import InputError
from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, downscale, locate_points, pixel_tables
from afford.sensors.frames import FieldOfView, SensorPose, fov_mask, inferred_fov
from afford.validation import PositiveFloat, frozen

__all__ = [
    "ProjectedImage",
    "check_points",
    "range_image_from_points",
    "range_image_from_rays",
]

_PAPER_SCANNER = ScannerSpec()


@dataclasses.dataclass(frozen=True)
class ProjectedImage:
    """A sensor's data as the model's range image.

    Attributes
    ----------
    image : ndarray, shape scanner.image_shape (360, 360), float32
        Metres; ``max_range_m`` where there is no return, as simulated images.
    coverage : ndarray, shape image_shape, bool
        Pixels the sensor saw: the field of view (clouds), or a non-invalid reading's pixel.
    n_points : int
        Points (or rays) given.
    n_invalid : int
        Non-finite or zero points, ``NaN`` readings: dropped.
    n_outside : int
        Readings outside the scanner's field (behind it, above or below ``beta_max_deg``).
    n_returns : int
        Points that are returns (inside the field, nearer than ``max_range_m``).
    field_of_view : FieldOfView or None
        The cloud's field of view (given or inferred); None for rays.
    """

    image: np.ndarray
    coverage: np.ndarray
    n_points: int
    n_invalid: int
    n_outside: int
    n_returns: int
    field_of_view: FieldOfView | None


def check_points(points: object, *, field: str = "points") -> np.ndarray:
    """The points as an (N, 3) float32 or float64 array (a view where possible).

    Accepted: shape (N, 3) or an organised (H, W, 3). Refused with one :class:`InputError`:
    not an array, another shape, an integer or other non-float dtype (the unit would be a
    guess), no point, no finite point.
    """
    if not isinstance(points, np.ndarray):
        raise InputError(field, type(points).__name__, "must be a NumPy array of (N, 3) points")
    if points.dtype not in (np.float32, np.float64):
        raise InputError(
            f"{field} dtype", str(points.dtype), "must be float32 or float64 metres (x, y, z)"
        )
    if points.ndim not in (2, 3) or points.shape[-1] != 3:
        raise InputError(f"{field} shape", points.shape, "must be (N, 3) or organised (H, W, 3)")
    flat = points.reshape(-1, 3)
    if flat.shape[0] == 0:
        raise InputError(field, f"{flat.shape[0]} points", "holds no point")
    if not _any_finite(flat):
        raise InputError(field, f"{flat.shape[0]} points", "holds no finite point")
    return flat


@numba.njit(cache=True, nogil=True)
def _any_finite(points: np.ndarray) -> bool:
    for i in range(points.shape[0]):
        if (
            math.isfinite(points[i, 0])
            and math.isfinite(points[i, 1])
            and math.isfinite(points[i, 2])
        ):
            return True
    return False


def _transform(pose: SensorPose | None) -> tuple[np.ndarray, np.ndarray]:
    """(M, t): sensor-frame points to scanner-frame points, ``M @ p + t``."""
    to_scanner = SCANNER_TO_ROBOT.T
    if pose is None:
        return np.ascontiguousarray(to_scanner), np.zeros(3)
    if not isinstance(pose, SensorPose):
        raise InputError("pose", type(pose).__name__, "must be a SensorPose")
    return np.ascontiguousarray(to_scanner @ pose.rotation), to_scanner @ pose.translation_m


@numba.njit(cache=True, nogil=True)
def _deposit(
    rows: np.ndarray,
    cols: np.ndarray,
    ranges: np.ndarray,
    max_range: float,
    k: int,
    raw: np.ndarray,
    seen: np.ndarray,
    counts: np.ndarray,
) -> None:
    """The nearest return per raw pixel, the image pixels seen (a reading at or beyond
    ``max_range`` too: no return there), counts ``[invalid, outside, returns]``."""
    for i in range(ranges.shape[0]):
        d = ranges[i]
        if math.isnan(d):
            counts[0] += 1
            continue
        r = rows[i]
        if r < 0:
            counts[1] += 1
            continue
        c = cols[i]
        if k == 2:  # a shift, not an integer division (~30 cycles a point)
            seen[r >> 1, c >> 1] = True
        else:
            seen[r // k, c // k] = True
        if d < max_range:
            counts[2] += 1
            if d < raw[r, c]:
                raw[r, c] = d


class _Scratch(threading.local):
    """Per-thread work arrays, kept between calls: a fresh 4 MB raw grid cost ~0.5 ms of page
    faults a call, a quarter of the projection."""

    def __init__(self) -> None:
        self.raw: np.ndarray | None = None
        self.index = np.empty((2, 0), dtype=np.int32)
        self.ranges = np.empty(0)

    def get(self, n: int, scanner: ScannerSpec) -> tuple[np.ndarray, ...]:
        if self.raw is None or self.raw.shape != scanner.raw_shape:
            self.raw = np.empty(scanner.raw_shape)
        if self.ranges.shape[0] < n:
            self.index = np.empty((2, n), dtype=np.int32)
            self.ranges = np.empty(n)
        self.raw.fill(float(scanner.max_range_m))
        return self.index[0, :n], self.index[1, :n], self.ranges[:n], self.raw


_SCRATCH = _Scratch()


def _project(
    points: np.ndarray, pose: SensorPose | None, scanner: ScannerSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(image, seen, counts [invalid, outside, returns]) of sensor-frame points."""
    m, t = _transform(pose)
    rows, cols, ranges, raw = _SCRATCH.get(points.shape[0], scanner)
    locate_points(points, m, t, *pixel_tables(scanner, raw=True).arguments, rows, cols, ranges)
    seen = np.zeros(scanner.image_shape, dtype=np.bool_)
    counts = np.zeros(3, dtype=np.int64)
    _deposit(rows, cols, ranges, float(scanner.max_range_m), scanner.downscale, raw, seen, counts)
    return downscale(raw, scanner), seen, counts


def _setup(scanner: ScannerSpec | None) -> ScannerSpec:
    scanner = _PAPER_SCANNER if scanner is None else scanner
    if not isinstance(scanner, ScannerSpec):
        raise InputError("scanner", type(scanner).__name__, "must be a ScannerSpec")
    return scanner


def range_image_from_points(
    points: np.ndarray,
    *,
    scanner: ScannerSpec | None = None,
    pose: SensorPose | None = None,
    field_of_view: FieldOfView | None = None,
) -> ProjectedImage:
    """A point cloud as the model's range image, with the pixels the sensor covers.

    Parameters
    ----------
    points : ndarray, shape (N, 3) or (H, W, 3), float32 or float64
        Metres in the sensor frame (REP-103: x forward, y left, z up). Non-finite points and
        ``(0, 0, 0)`` are invalid (dropped, counted).
    scanner : ScannerSpec, optional
        The model's scanner (the paper's by default): layout, ``max_range_m``.
    pose : SensorPose, optional
        The sensor's pose in the scanner's body frame; None: at the scanner origin.
    field_of_view : FieldOfView, optional
        Where the sensor can see (its data sheet). None: inferred from the points, as the
        angular box, in the sensor frame, of the pixels they fall into (their azimuths without
        the largest empty gap, their elevations from least to greatest), so that a pixel
        outside what the points span is never taken as "no return".

    Returns
    -------
    ProjectedImage
        ``coverage``: the pixels whose centre direction, turned into the sensor frame, lies in
        the field of view (the sensor's offset is ignored: directions seen from afar), and
        every pixel a point falls into.

    Raises
    ------
    InputError
        Not float points of shape (N, 3) / (H, W, 3), no point, no finite point.
    """
    scanner = _setup(scanner)
    flat = check_points(points)
    if field_of_view is not None and not isinstance(field_of_view, FieldOfView):
        raise InputError("field_of_view", type(field_of_view).__name__, "must be a FieldOfView")
    image, seen, counts = _project(flat, pose, scanner)
    if field_of_view is None:
        field_of_view = inferred_fov(seen, scanner, pose)
    coverage = seen if field_of_view is None else seen | fov_mask(field_of_view, scanner, pose)
    return ProjectedImage(
        image=image,
        coverage=coverage,
        n_points=int(flat.shape[0]),
        n_invalid=int(counts[0]),
        n_outside=int(counts[1]),
        n_returns=int(counts[2]),
        field_of_view=field_of_view,
    )


#: Where a ray with no return (+inf) is put: far enough that the sensor's offset from the
#: scanner turns its direction by less than 1e-9 rad.
_FAR_M = 1e9


def range_image_from_rays(
    directions: np.ndarray,
    values: np.ndarray,
    *,
    scanner: ScannerSpec | None = None,
    pose: SensorPose | None = None,
    too_close_m: float = 0.1,
) -> ProjectedImage:
    """Readings along rays (REP-117 ranges, or a depth camera's) as the model's range image.

    Parameters
    ----------
    directions : ndarray, shape (N, 3), float
        Ray directions in the sensor frame (any non-zero length).
    values : ndarray, shape (N,), float
        The reading of each ray: the point is ``values[i] * directions[i]`` (a range for unit
        directions, a depth for directions with unit x). ``+inf``: no return within range (its
        pixel is seen, with no return); ``-inf``: too close (a return at ``too_close_m`` along
        the ray); ``NaN``: invalid (dropped, counted).
    scanner, pose
        As :func:`range_image_from_points`.
    too_close_m : float
        Where a too-close reading is put (metres, > 0).

    Returns
    -------
    ProjectedImage
        ``coverage``: the pixels a reading other than NaN falls into; ``field_of_view`` None.
    """
    scanner = _setup(scanner)
    directions = np.asarray(directions)
    values = np.asarray(values)
    if directions.ndim != 2 or directions.shape[1:] != (3,) or values.shape != directions.shape[:1]:
        raise InputError(
            "rays", (directions.shape, values.shape), "must be directions (N, 3) and values (N,)"
        )
    if directions.dtype.kind != "f" or values.dtype.kind != "f":
        raise InputError("rays dtype", (str(directions.dtype), str(values.dtype)), "must be float")
    if values.size == 0:
        raise InputError("rays", "0 rays", "holds no reading")
    too_close_m = _too_close(too_close_m)
    sensor_points = np.empty((values.shape[0], 3))
    _ray_points(directions, values, too_close_m, sensor_points)
    image, seen, counts = _project(sensor_points, pose, scanner)
    return ProjectedImage(
        image=image,
        coverage=seen,
        n_points=int(values.size),
        n_invalid=int(counts[0]),
        n_outside=int(counts[1]),
        n_returns=int(counts[2]),
        field_of_view=None,
    )


@numba.njit(cache=True, nogil=True)
def _ray_points(
    directions: np.ndarray, values: np.ndarray, too_close: float, out: np.ndarray
) -> None:
    """The point of each reading: ``value * direction``; +inf far along the ray (no return),
    -inf ``too_close`` along it, NaN (invalid) a NaN point."""
    for i in range(values.shape[0]):
        v = values[i]
        dx, dy, dz = directions[i, 0], directions[i, 1], directions[i, 2]
        if math.isinf(v):
            norm = math.sqrt(dx * dx + dy * dy + dz * dz)
            v = (_FAR_M if v > 0 else too_close) / norm
        out[i, 0] = v * dx
        out[i, 1] = v * dy
        out[i, 2] = v * dz


@frozen
class _TooClose:
    too_close_m: PositiveFloat


def _too_close(value: float) -> float:
    return float(_TooClose(too_close_m=value).too_close_m)
