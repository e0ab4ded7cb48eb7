"""The paper's range-image features computed the plain way: the oracle the fast path is tested
against.

Written from the definitions (paper 4.1, Figures 2 and 4; the conventions of
docs/perception.md), in whole-image NumPy arrays, and on purpose sharing no code with
:mod:`afford.perception` or :mod:`afford.geometry`: its own ray directions (from the scanner's
angles), its own points and normals (``np.cross``), its own angles (``arctan2`` in degrees, with
``hypot``), its own bin edges (``linspace``) and bin rule (``searchsorted``, half-open bins), its
own grid cells (from the cell size). A bug in one of the fast path's helpers therefore shows up
as a difference instead of cancelling out.

Where the two may differ, and why the tests still ask for equality: an angle within about
1e-13 deg of a bin edge can fall on either side (``arctan2`` rounds, the fast path decides by
the sign of a cross product with a rounded edge direction); on a noisy image no pixel comes that
close. The mean range is a float64 sum in another order, exact for float32 returns of a
millimetre or more (sums below 2**16 m need fewer than 53 bits). The grid must cut the image
into whole half cells (every grid of the Appendix on the paper's 360 x 360 image). It takes
about 50 ms per image.
"""

from __future__ import annotations

import numpy as np

from afford.geometry import ScannerSpec
from afford.perception import FeatureConfig

__all__ = [
    "angle_bin",
    "cell_regions",
    "direction_bin",
    "features",
    "normals",
    "ray_directions",
    "theta_phi_bins",
]


def ray_directions(scanner: ScannerSpec) -> np.ndarray:
    """Unit ray direction of every pixel of the down-scaled image, scanner frame.

    The paper's formula ``[sin a cos b, sin a sin b, cos a]``, with samples at pixel centres:
    column ``c`` looks at ``alpha = span - (c + 1/2) span / cols`` (the robot's left first),
    row ``r`` at ``beta = beta_max - (r + 1/2) 2 beta_max / rows`` (up first).

    Returns
    -------
    ndarray, shape (rows, cols, 3), float64
    """
    rows, cols = scanner.image_shape
    span, top = scanner.alpha_span_deg, scanner.beta_max_deg
    alpha = np.radians(span - (np.arange(cols) + 0.5) * span / cols)[None, :]
    beta = np.radians(top - (np.arange(rows) + 0.5) * 2.0 * top / rows)[:, None]
    return np.stack(
        np.broadcast_arrays(
            np.sin(alpha) * np.cos(beta), np.sin(alpha) * np.sin(beta), np.cos(alpha)
        ),
        axis=-1,
    )


def normals(
    image: np.ndarray, feature_config: FeatureConfig, scanner: ScannerSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every pixel's point, its normal turned towards the scanner, and whether it has one.

    ``N = (p[r-n, c] - p[r, c]) x (p[r, c-n] - p[r, c])``; a pixel has a normal when it and both
    neighbours are returns (``0 < d < max_range_m`` in float32), ``r >= n``, ``c >= n`` and
    ``N`` is not zero.

    Returns
    -------
    points : ndarray, shape (rows, cols, 3), float64
    normal : ndarray, shape (rows, cols, 3), float64
        Oriented so that ``N . p <= 0``; 0 where the pixel has none.
    has_normal : ndarray, shape (rows, cols), bool
    """
    n = feature_config.neighbour_px
    image = np.asarray(image, dtype=np.float32)
    is_return = (image > 0) & (image < np.float32(scanner.max_range_m))
    p = image.astype(np.float64)[..., None] * ray_directions(scanner)
    normal = np.zeros_like(p)
    here = p[n:, n:]
    normal[n:, n:] = np.cross(p[:-n, n:] - here, p[n:, :-n] - here)
    has_normal = np.zeros_like(is_return)
    has_normal[n:, n:] = is_return[n:, n:] & is_return[:-n, n:] & is_return[n:, :-n]
    has_normal &= np.any(normal != 0.0, axis=-1)
    away = np.sum(normal * p, axis=-1) > 0.0
    normal = np.where(away[..., None], -normal, normal)
    normal[~has_normal] = 0.0
    return p, normal, has_normal


def angle_bin(angle_deg: np.ndarray, n_bins: int) -> np.ndarray:
    """Bin of each angle: ``b`` where ``-180 + b w <= angle < -180 + (b + 1) w``; 180 is -180."""
    edges = np.linspace(-180.0, 180.0, n_bins + 1)
    return (np.searchsorted(edges, angle_deg, side="right") - 1) % n_bins


def direction_bin(u: np.ndarray, v: np.ndarray, n_bins: int) -> np.ndarray:
    """Bin of the direction of ``(u, v)``, the angle ``atan2(v, u)``; a zero vector (no
    direction) counts where 0 deg does."""
    bins = angle_bin(np.degrees(np.arctan2(v, u)), n_bins)
    return np.where((u == 0.0) & (v == 0.0), angle_bin(np.zeros(1), n_bins)[0], bins)


def theta_phi_bins(
    image: np.ndarray, feature_config: FeatureConfig, scanner: ScannerSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-pixel theta bin, phi bin and whether the pixel has a normal.

    theta, the polar angle from +y, is negative where the normal's horizontal part faces away
    from the scanner (``N_x p_x + N_z p_z > 0``): ``theta = atan2(+-hypot(N_x, N_z), N_y)``.
    phi is the angle from +z towards +x of the normal's projection on the x-z plane:
    ``atan2(N_x, N_z)``.
    """
    p, normal, has_normal = normals(image, feature_config, scanner)
    nx, ny, nz = normal[..., 0], normal[..., 1], normal[..., 2]
    facing_away = nx * p[..., 0] + nz * p[..., 2] > 0.0
    horizontal = np.where(facing_away, -np.hypot(nx, nz), np.hypot(nx, nz))
    n_bins = feature_config.n_bins
    return direction_bin(ny, horizontal, n_bins), direction_bin(nz, nx, n_bins), has_normal


def cell_regions(feature_config: FeatureConfig) -> list[tuple[int, int, int, int, int, int, int]]:
    """``(layer, row, col, row0, row1, col0, col1)`` of every cell, in vector order.

    Layer 0 is the grid, 1 shifted half a cell right, 2 half a cell down, 3 both; a shifted
    cell running past the image edge is clipped to it.
    """
    rows, cols = feature_config.image_shape
    g = feature_config.grid_size
    assert rows % (2 * g) == 0 and cols % (2 * g) == 0, "the oracle needs whole half cells"
    height, width = rows // g, cols // g
    shifts = [(0, 0), (0, width // 2), (height // 2, 0), (height // 2, width // 2)]
    regions = []
    for layer, (down, right) in enumerate(shifts[: 4 if feature_config.overlap else 1]):
        for row in range(g):
            for col in range(g):
                top, left = row * height + down, col * width + right
                bottom, right_edge = min(top + height, rows), min(left + width, cols)
                regions.append((layer, row, col, top, bottom, left, right_edge))
    return regions


def features(
    image: np.ndarray,
    feature_config: FeatureConfig | None = None,
    scanner: ScannerSpec | None = None,
) -> np.ndarray:
    """The full feature vector (no input checks: give it a clean float32 image).

    Per cell, in the order of :func:`cell_regions`: min, max and mean of the cell's returns
    (``max_range_m`` for all three if it has none), then the relative frequency of each theta
    bin and of each phi bin over the cell's pixels with a normal (all 0 if it has none).

    Returns
    -------
    ndarray, shape (n_cells * (3 + 2 n_bins),), float32
    """
    feature_config = feature_config or FeatureConfig()
    scanner = scanner or ScannerSpec()
    image = np.asarray(image, dtype=np.float32)
    no_return = np.float32(scanner.max_range_m)
    is_return = (image > 0) & (image < no_return)
    theta_bin, phi_bin, has_normal = theta_phi_bins(image, feature_config, scanner)
    n_bins = feature_config.n_bins
    blocks = []
    for _, _, _, row0, row1, col0, col1 in cell_regions(feature_config):
        cell = np.s_[row0:row1, col0:col1]
        returns = image[cell][is_return[cell]]
        if returns.size:
            mean = np.sum(returns.astype(np.float64)) / returns.size
            distance = [returns.min(), returns.max(), np.float32(mean)]
        else:
            distance = [no_return] * 3
        with_normal = has_normal[cell]
        count = np.count_nonzero(with_normal)
        theta = np.bincount(theta_bin[cell][with_normal], minlength=n_bins)
        phi = np.bincount(phi_bin[cell][with_normal], minlength=n_bins)
        shape = np.concatenate([theta, phi]) / count if count else np.zeros(2 * n_bins)
        blocks.append(np.concatenate([np.asarray(distance, np.float32), shape.astype(np.float32)]))
    return np.concatenate(blocks)
