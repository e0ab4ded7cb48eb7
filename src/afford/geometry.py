"""The 3D range scanner's geometry: image shape, ray angles, the point formula.

One small module read by the simulator (``afford.sim``), by perception
(``afford.perception``) and by real-sensor input (``afford.io``). It imports NumPy and numba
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


def valid_mask(ranges_m: np.ndarray, spec: ScannerSpec) -> np.ndarray:
    """True where a pixel holds a return (range strictly below ``max_range_m``)."""
    ranges_m = np.asarray(ranges_m)
    return (ranges_m > 0) & (ranges_m < spec.max_range_m)
