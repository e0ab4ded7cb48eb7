"""The 3D range scanner's geometry: image shape, ray angles, the point formula.

One small module read by the simulator (``afford.sim``), by perception
(``afford.perception``) and by real-sensor input (``afford.sensors``). It imports NumPy and numba
only, so a learned model runs on a real robot's range data with no simulator installed.

The scanner (paper 4.1, Figure 3) is a 2D laser range finder (a SICK LMS 200) that sweeps a
fan of rays through ``alpha`` in 0..180 deg within its scan plane, while the scan plane is
pitched through ``beta`` in -82.8..+82.8 deg. A reading ``d`` at ``(alpha, beta)`` is the point::

    p = d * [sin(alpha) cos(beta), sin(alpha) sin(beta), cos(alpha)]

in the **scanner frame**, whose axes sit in the robot frame (REP-103: x forward, y left, z up)
as follows:

* scanner x = robot +x (forward): ``alpha = 90, beta = 0`` looks straight ahead;
* scanner y = robot +z (up): ``beta > 0`` pitches the scan plane up;
* scanner z = robot -y (right): ``alpha = 0`` looks to the robot's right, ``alpha = 180`` to
  its left; the pitch axis.

Image layout (raw ``n_rows x n_cols``, 720 x 720 by default): row 0 is the top of the image,
``beta = +beta_max``, the last row looks down (the robot's own body shows in the bottom rows).
Column 0 is the robot's left (``alpha = 180``), the last column its right (``alpha = 0``), so the
image reads as the robot sees it. Samples sit at pixel centres: row ``r`` has
``beta = beta_max - (r + 0.5) * 2 beta_max / n_rows`` and column ``c`` has
``alpha = 180 - (c + 0.5) * 180 / n_cols``; the 2 x 2 average of four raw pixels therefore
sits exactly at the centre of the down-scaled pixel.

A ray with no return within ``max_range_m`` reads exactly ``max_range_m``. The 2 x 2
down-scaling averages the returns among each block's four samples; a block with no return
reads ``max_range_m``. A pixel is *valid* (a return) when its range is below ``max_range_m``.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numba
import numpy as np

from afford.errors import InputError

#: Rotation taking scanner-frame vectors to robot-frame vectors (columns: scanner axes).
SCANNER_TO_ROBOT = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@dataclasses.dataclass(frozen=True, kw_only=True)
class ScannerSpec:
    """The range scanner: geometry, range limit and noise.

    Parameters
    ----------
    n_rows_raw, n_cols_raw : int
        Raw samples (720 x 720 in the paper): rows are the pitch ``beta``, columns ``alpha``.
    alpha_span_deg : float
        Sweep within the scan plane, 0..``alpha_span_deg`` (180).
    beta_max_deg : float
        Pitch range of the scan plane, -``beta_max_deg``..+``beta_max_deg`` (82.8).
    max_range_m : float
        Maximum range (8 m, a SICK LMS 200); a ray with no return reads this.
    noise_sigma_m : float
        Standard deviation of additive Gaussian range noise on returns (seeded).
    downscale : int
        Block size of the averaging from raw to the processed image (2: 720 -> 360).
    """

    n_rows_raw: int = 720
    n_cols_raw: int = 720
    alpha_span_deg: float = 180.0
    beta_max_deg: float = 82.8
    max_range_m: float = 8.0
    noise_sigma_m: float = 0.01
    downscale: int = 2

    def __post_init__(self) -> None:
        for name in ("n_rows_raw", "n_cols_raw", "downscale"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise InputError(f"scanner.{name}", value, "must be a positive integer")
        if self.n_rows_raw % self.downscale or self.n_cols_raw % self.downscale:
            raise InputError(
                "scanner.downscale", self.downscale, "must divide n_rows_raw and n_cols_raw"
            )
        for name in ("alpha_span_deg", "beta_max_deg", "max_range_m"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InputError(f"scanner.{name}", value, "must be a finite positive number")
        if not (math.isfinite(self.noise_sigma_m) and self.noise_sigma_m >= 0):
            raise InputError(
                "scanner.noise_sigma_m", self.noise_sigma_m, "must be a finite non-negative number"
            )
        if self.alpha_span_deg > 180 or self.beta_max_deg >= 90:
            raise InputError(
                "scanner",
                (self.alpha_span_deg, self.beta_max_deg),
                "alpha_span_deg must be <= 180 and beta_max_deg < 90",
            )

    @property
    def raw_shape(self) -> tuple[int, int]:
        """(rows, cols) of the raw scan."""
        return (self.n_rows_raw, self.n_cols_raw)

    @property
    def image_shape(self) -> tuple[int, int]:
        """(rows, cols) of the processed, down-scaled image (360 x 360 by default)."""
        return (self.n_rows_raw // self.downscale, self.n_cols_raw // self.downscale)


def angles_deg(spec: ScannerSpec, *, raw: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The sample angles of each column and row.

    Parameters
    ----------
    spec : ScannerSpec
    raw : bool
        Angles of the raw scan (``True``) or of the down-scaled image (``False``).

    Returns
    -------
    alpha_deg : ndarray, shape (n_cols,)
        Angle in the scan plane of each column, decreasing from near ``alpha_span_deg`` to near 0.
    beta_deg : ndarray, shape (n_rows,)
        Pitch of each row, decreasing from near ``+beta_max_deg`` to near ``-beta_max_deg``.
    """
    rows, cols = spec.raw_shape if raw else spec.image_shape
    alpha = spec.alpha_span_deg - (np.arange(cols) + 0.5) * (spec.alpha_span_deg / cols)
    beta = spec.beta_max_deg - (np.arange(rows) + 0.5) * (2.0 * spec.beta_max_deg / rows)
    return alpha, beta


def unit_directions(spec: ScannerSpec, *, raw: bool = False) -> np.ndarray:
    """Unit ray direction of every pixel, in the scanner frame.

    Returns
    -------
    ndarray, shape (n_rows, n_cols, 3), float64
        ``[sin a cos b, sin a sin b, cos a]`` per pixel.
    """
    alpha_deg, beta_deg = angles_deg(spec, raw=raw)
    alpha = np.deg2rad(alpha_deg)[None, :]
    beta = np.deg2rad(beta_deg)[:, None]
    out = np.empty((beta.shape[0], alpha.shape[1], 3))
    out[..., 0] = np.sin(alpha) * np.cos(beta)
    out[..., 1] = np.sin(alpha) * np.sin(beta)
    out[..., 2] = np.broadcast_to(np.cos(alpha), out.shape[:2])
    return out


def points(ranges_m: np.ndarray, spec: ScannerSpec) -> np.ndarray:
    """Scanner-frame position of every pixel of a range image (the paper's point formula).

    Parameters
    ----------
    ranges_m : ndarray, shape image_shape or raw_shape
        Ranges in metres.

    Returns
    -------
    ndarray, shape (n_rows, n_cols, 3), float64
        Points in metres, scanner frame.
    """
    ranges_m = np.asarray(ranges_m)
    raw = ranges_m.shape == spec.raw_shape
    if not raw and ranges_m.shape != spec.image_shape:
        raise InputError(
            "range image shape", ranges_m.shape, f"must be {spec.image_shape} or {spec.raw_shape}"
        )
    return unit_directions(spec, raw=raw) * ranges_m[..., None]


def downscale(raw_m: np.ndarray, spec: ScannerSpec) -> np.ndarray:
    """Average ``downscale x downscale`` blocks of a raw scan, over the returns only.

    Parameters
    ----------
    raw_m : ndarray, shape raw_shape
        Raw ranges in metres; ``max_range_m`` marks no return.

    Returns
    -------
    ndarray, shape image_shape, float32
        Mean of the block's returns (summed in float64); ``max_range_m`` where the block has
        none.
    """
    raw_m = np.ascontiguousarray(raw_m, dtype=np.float64)
    if raw_m.shape != spec.raw_shape:
        raise InputError("raw scan shape", raw_m.shape, f"must be {spec.raw_shape}")
    out = np.empty(spec.image_shape, dtype=np.float32)
    _downscale_returns(raw_m, spec.downscale, float(spec.max_range_m), out)
    return out


@numba.njit(cache=True, nogil=True)
def _downscale_returns(raw: np.ndarray, k: int, max_range: float, out: np.ndarray) -> None:
    """One pass over the raw scan: each output pixel is the mean of its block's returns, summed
    row offset by row offset, column offset by column offset."""
    rows, cols = out.shape
    if k == 2:
        _downscale_returns_2(raw, max_range, out)
        return
    for r in range(rows):
        for c in range(cols):
            total = 0.0
            count = 0.0
            for dr in range(k):
                for dc in range(k):
                    value = raw[r * k + dr, c * k + dc]
                    if value < max_range:
                        total = total + value
                        count = count + 1.0
            out[r, c] = total / count if count > 0 else max_range


@numba.njit(cache=True, nogil=True)
def _downscale_returns_2(raw: np.ndarray, max_range: float, out: np.ndarray) -> None:
    """:func:`_downscale_returns` for 2 x 2 blocks, unrolled: the same sums in the same order
    (so bit for bit the same image), 7 x faster (the loops over a run-time block size kept
    LLVM from vectorising)."""
    rows, cols = out.shape
    for r in range(rows):
        top = raw[2 * r]
        bottom = raw[2 * r + 1]
        for c in range(cols):
            total = 0.0
            count = 0.0
            for value in (top[2 * c], top[2 * c + 1], bottom[2 * c], bottom[2 * c + 1]):
                if value < max_range:
                    total = total + value
                    count = count + 1.0
            out[r, c] = total / count if count > 0 else max_range


def valid_mask(ranges_m: np.ndarray, spec: ScannerSpec) -> np.ndarray:
    """True where a pixel holds a return (range strictly below ``max_range_m``)."""
    ranges_m = np.asarray(ranges_m)
    return (ranges_m > 0) & (ranges_m < spec.max_range_m)


# -- the inverse: ray direction -> pixel -------------------------------------------------------
#
# A direction's pixel is found without trigonometry (acos and atan2 cost ~50 ns a point, more
# than the rest of a cloud's projection): both of the scanner's angles are replaced by
# *pseudo-angles*, rational functions of the direction that increase strictly with the angle,
# and compared with the pseudo-angles of the pixel edges, computed from the same edge angles as
# :func:`angles_deg`'s centres. A lookup table over the pseudo-angle gives the first edge to
# try; the pixel is then one or two comparisons away.
#
# * alpha (columns), the angle from scanner +z: with ``rho = hypot(x, y) >= 0``,
#   ``pa = rho / (rho + z)`` for ``z >= 0`` (0 at alpha = 0, 1 at 90) and
#   ``pa = 2 - rho / (rho - z)`` for ``z < 0`` (2 at alpha = 180);
# * beta (rows), ``atan2(y, x)`` on the half space ``x > 0``: ``pb = y / (|y| + x)`` in (-1, 1).
#   A direction with ``x <= 0`` is outside (``beta_max < 90``), except the poles ``x = y = 0``
#   (alpha 0 or 180, every row alike), taken as beta = 0.
#
# Pixel ``c`` holds ``A[c + 1] <= alpha < A[c]`` with the column edges
# ``A[k] = alpha_span - k * alpha_span / n_cols``, row ``r`` holds ``B[r + 1] <= beta < B[r]``
# with ``B[k] = beta_max - k * 2 beta_max / n_rows``; the outer edges belong to the image
# (alpha = alpha_span is column 0, beta = +beta_max row 0). A direction exactly on an inner edge
# may fall either side by rounding; a pixel's centre is half a pixel from every edge.

#: Lookup-table bins per pixel edge (4: no bin holds two edges, so one comparison finds the pixel).
_LUT_PER_EDGE = 4


@dataclasses.dataclass(frozen=True)
class PixelTables:
    """The pixel edges of one image layout as pseudo-angles, for :func:`locate_points`.

    The lookup bin of a pseudo-angle ``q`` is ``b(q) = int((q - edges[0]) * scale)`` clamped to
    the table, computed in float64 by :func:`locate_points` and by :func:`pixel_tables` alike,
    so ``b`` is monotone in ``q`` and the same for both. No bin holds two edges (checked), so
    the pixel of ``q`` is ``first[b] + (q >= next[b])``: two loads indexed by ``b`` alone and
    one comparison (a search stepping from edge to edge chains its loads, each waiting on the
    last: twice as slow).

    Attributes
    ----------
    col_edges : ndarray, shape (n_cols + 1,), float64
        Pseudo-angle ``pa`` of the column edges, increasing (``col_edges[j]`` is the edge at
        ``alpha = A[n_cols - j]``).
    col_first : ndarray, shape (4 n_cols,), int64
        For lookup bin ``b``: the last edge index ``j`` whose edge lies in a bin before ``b``
        (-1 for none): every such edge is at most any ``q`` of bin ``b``.
    col_next : ndarray, shape (4 n_cols,), float64
        ``col_edges[col_first[b] + 1]``, the one edge that can lie in bin ``b``, or ``+inf``
        where that would be the outer edge (which belongs to the last pixel).
    col_scale : float
        Lookup bins per unit of pseudo-angle.
    row_edges, row_first, row_next, row_scale
        The same for rows (pseudo-angle ``pb`` of ``beta``).
    """

    col_edges: np.ndarray
    col_first: np.ndarray
    col_next: np.ndarray
    col_scale: float
    row_edges: np.ndarray
    row_first: np.ndarray
    row_next: np.ndarray
    row_scale: float

    @property
    def arguments(self) -> tuple:
        """The tables in :func:`locate_points`'s order (after the pose)."""
        return (
            self.col_edges,
            self.col_first,
            self.col_next,
            self.col_scale,
            self.row_edges,
            self.row_first,
            self.row_next,
            self.row_scale,
        )


def _pseudo_alpha(rho: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.where(z >= 0, rho / (rho + np.abs(z)), 2.0 - rho / (rho + np.abs(z)))


def _lookup(edges: np.ndarray, spec: ScannerSpec) -> tuple[np.ndarray, np.ndarray, float]:
    """``(first, next, scale)`` of one axis' increasing ``edges`` (see :class:`PixelTables`)."""
    n = edges.size - 1
    m = _LUT_PER_EDGE * n
    scale = float(m / (edges[-1] - edges[0]))
    # The kernel's bin of each edge, in the same float64 operations (int() truncates).
    bins = np.clip(np.trunc((edges - edges[0]) * scale), 0, m - 1).astype(np.int64)
    # The outer edge may share the last bin: q <= edges[-1] is the last pixel either way.
    if np.bincount(bins[:-1], minlength=m).max() > 1:
        raise InputError("scanner", spec, "pixel edges too uneven for the lookup table")
    first = np.searchsorted(bins, np.arange(m), side="left") - 1
    following = np.minimum(first + 1, n - 1)
    nxt = np.where(first + 1 < n, edges[following], np.inf)
    return first.astype(np.int64), nxt, scale


@functools.lru_cache(maxsize=8)
def pixel_tables(spec: ScannerSpec, *, raw: bool = False) -> PixelTables:
    """The edge tables of the raw (``raw=True``) or down-scaled image of ``spec`` (cached)."""
    rows, cols = spec.raw_shape if raw else spec.image_shape
    # Edge angles by the formulas of angles_deg (its centres sit at k + 0.5, the edges at k).
    alpha = np.deg2rad(spec.alpha_span_deg - np.arange(cols + 1) * (spec.alpha_span_deg / cols))
    beta = np.deg2rad(spec.beta_max_deg - np.arange(rows + 1) * (2.0 * spec.beta_max_deg / rows))
    col_edges = _pseudo_alpha(np.sin(alpha), np.cos(alpha))[::-1].copy()
    if spec.alpha_span_deg == 180.0:
        col_edges[-1] = 2.0  # alpha = 180 exactly (sin(pi) rounds to 1.2e-16, not 0)
    row_edges = (np.sin(beta) / (np.abs(np.sin(beta)) + np.cos(beta)))[::-1].copy()
    col_first, col_next, col_scale = _lookup(col_edges, spec)
    row_first, row_next, row_scale = _lookup(row_edges, spec)
    for array in (col_edges, col_first, col_next, row_edges, row_first, row_next):
        array.setflags(write=False)
    return PixelTables(
        col_edges=col_edges,
        col_first=col_first,
        col_next=col_next,
        col_scale=col_scale,
        row_edges=row_edges,
        row_first=row_first,
        row_next=row_next,
        row_scale=row_scale,
    )


@numba.njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _edge_index(q: float, low: float, first: np.ndarray, nxt: np.ndarray, scale: float) -> int:
    """The ``j`` with ``edges[j] <= q < edges[j + 1]`` for ``q`` inside the outer edges
    (the caller checks; outside, any value): see :class:`PixelTables`."""
    b = int((q - low) * scale)
    b = min(max(b, 0), first.shape[0] - 1)
    return first[b] + (q >= nxt[b])


@numba.njit(cache=True, nogil=True, error_model="numpy")
def locate_points(
    points: np.ndarray,
    rotation: np.ndarray,
    offset: np.ndarray,
    col_edges: np.ndarray,
    col_first: np.ndarray,
    col_next: np.ndarray,
    col_scale: float,
    row_edges: np.ndarray,
    row_first: np.ndarray,
    row_next: np.ndarray,
    row_scale: float,
    rows: np.ndarray,
    cols: np.ndarray,
    ranges: np.ndarray,
) -> None:
    """The pixel and range of every point seen from the scanner (numba; the tables are
    ``*pixel_tables(spec).arguments``).

    The one implementation of direction -> pixel (:func:`direction_pixels` is its NumPy entry;
    ``afford.sensors.clouds`` projects clouds with it). Each point ``p`` of its own frame is
    ``q = rotation @ p + offset`` in the scanner frame. One pass; the per-point code is written
    in the loop (as a numba function returning ``(row, col)`` it ran 3 x slower), and a division
    by zero gives NaN (NumPy's error model), not an exception: a zero direction is outside.

    Parameters
    ----------
    points : ndarray, shape (n, 3), float
        Points (or directions, any length) in their frame.
    rotation : ndarray, shape (3, 3); offset : ndarray, shape (3,)
        Their frame's pose in the scanner frame.
    rows, cols : ndarray, shape (n,), int64
        Written: the pixel of ``q``'s direction, ``-1`` outside the image.
    ranges : ndarray, shape (n,), float64
        Written: ``|q|`` in the points' unit; NaN for a point with a non-finite coordinate or
        at its frame's origin ``(0, 0, 0)`` (no direction from its sensor), which is outside.
    """
    n_rows = row_edges.shape[0] - 1
    n_cols = col_edges.shape[0] - 1
    col_lo, col_hi = col_edges[0], col_edges[n_cols]
    row_lo, row_hi = row_edges[0], row_edges[n_rows]
    for k in range(points.shape[0]):
        px, py, pz = float(points[k, 0]), float(points[k, 1]), float(points[k, 2])
        x = rotation[0, 0] * px + rotation[0, 1] * py + rotation[0, 2] * pz + offset[0]
        y = rotation[1, 0] * px + rotation[1, 1] * py + rotation[1, 2] * pz + offset[1]
        z = rotation[2, 0] * px + rotation[2, 1] * py + rotation[2, 2] * pz + offset[2]
        rho = math.sqrt(x * x + y * y)
        half = rho / (rho + abs(z))
        pa = half if z >= 0.0 else 2.0 - half
        pb = y / (abs(y) + x)
        # x <= 0: behind (pb = 2, outside), but the poles (x = y = 0) are every row's.
        pb = pb if x > 0.0 else (0.0 if rho == 0.0 else 2.0)
        j = _edge_index(pa, col_lo, col_first, col_next, col_scale)
        i = _edge_index(pb, row_lo, row_first, row_next, row_scale)
        d = math.sqrt(x * x + y * y + z * z)
        if not math.isfinite(d) or (px == 0.0 and py == 0.0 and pz == 0.0):
            d = math.nan
            pa = math.nan
        ranges[k] = d
        # NaN (a zero or non-finite point) fails every comparison: outside. Selects, not
        # branches: in a shuffled cloud "inside" is a coin toss the predictor loses.
        inside = (pa >= col_lo) and (pa <= col_hi) and (pb >= row_lo) and (pb <= row_hi)
        rows[k] = n_rows - 1 - i if inside else -1
        cols[k] = n_cols - 1 - j if inside else -1


_IDENTITY = np.eye(3)
_ZERO = np.zeros(3)


def direction_pixels(
    directions: np.ndarray, spec: ScannerSpec, *, raw: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """The pixel of each ray direction: the inverse of :func:`unit_directions`.

    ``direction_pixels(unit_directions(spec), spec)`` gives every pixel back its own row and
    column (tested in tests/sensors/test_cloud_projection.py).

    Parameters
    ----------
    directions : ndarray, shape (..., 3)
        Directions in the scanner frame (any length).
    spec : ScannerSpec
    raw : bool
        Pixels of the raw scan (``True``) or of the down-scaled image.

    Returns
    -------
    rows, cols : ndarray of int64, shape (...)
        ``-1`` where the direction lies outside the image (behind the scanner, beyond
        ``beta_max_deg`` or ``alpha_span_deg``), is zero or is not finite.
    """
    directions = np.asarray(directions, dtype=np.float64)
    if directions.shape[-1:] != (3,):
        raise InputError("directions shape", directions.shape, "must end in 3")
    flat = directions.reshape(-1, 3)
    rows = np.empty(flat.shape[0], dtype=np.int64)
    cols = np.empty(flat.shape[0], dtype=np.int64)
    ranges = np.empty(flat.shape[0])
    tables = pixel_tables(spec, raw=raw)
    locate_points(flat, _IDENTITY, _ZERO, *tables.arguments, rows, cols, ranges)
    return rows.reshape(directions.shape[:-1]), cols.reshape(directions.shape[:-1])
