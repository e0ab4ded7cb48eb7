"""A plain NumPy implementation of the features, written for clarity, to test the fast one.

It follows the paper's description directly: whole-image arrays of points and normals, every
histogram bin tested against every edge, and each grid cell's statistics taken over its own
pixel region (computed here from the cell size, independently of
:func:`afford.perception.layout.grid_layout`). It supports grids whose half cell is a whole
number of pixels (all the Appendix's grids on a 360 x 360 image) and takes ~100 ms.

The floating-point expressions are the fast kernels' in the same order, so results agree bit
for bit. The one sum whose order differs (the mean range: NumPy's pairwise sum here, a
sequential sum per fine cell there) is exact in float64 whenever the returns are at least a
millimetre or so (float32 values, sums below 2**20 m), so it agrees too on any realistic image.
"""

from __future__ import annotations

import numpy as np

from afford.geometry import ScannerSpec, points, valid_mask
from afford.perception.layout import FeatureConfig


def normals(
    image: np.ndarray, *, config: FeatureConfig, scanner: ScannerSpec
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray, np.ndarray]:
    """Every pixel's normal, oriented towards the scanner (not normalised).

    Returns
    -------
    (nx, ny, nz) : tuple of ndarray, shape image_shape, float64
        ``(p[r-n, c] - p[r, c]) x (p[r, c-n] - p[r, c])``, negated where it points away from
        the scanner; 0 where the pixel has no normal.
    has_normal : ndarray of bool, shape image_shape
        The pixel and both neighbours are returns and the normal is not zero.
    theta_side : ndarray, shape image_shape, float64
        +1 where the normal's horizontal part faces the scanner (``N_x p_x + N_z p_z <= 0``),
        else -1: the sign of theta.
    """
    n = config.neighbour_px
    p = points(image, scanner)
    px, py, pz = p[..., 0], p[..., 1], p[..., 2]
    valid = valid_mask(image, scanner)

    def up(a: np.ndarray) -> np.ndarray:  # a[r - n, c], zero where r < n
        out = np.zeros_like(a)
        out[n:, :] = a[:-n, :]
        return out

    def left(a: np.ndarray) -> np.ndarray:  # a[r, c - n], zero where c < n
        out = np.zeros_like(a)
        out[:, n:] = a[:, :-n]
        return out

    ax, ay, az = up(px) - px, up(py) - py, up(pz) - pz
    bx, by, bz = left(px) - px, left(py) - py, left(pz) - pz
    nx = ay * bz - az * by
    ny = az * bx - ax * bz
    nz = ax * by - ay * bx
    has_normal = valid & up(valid) & left(valid)
    has_normal &= ~((nx == 0.0) & (ny == 0.0) & (nz == 0.0))
    away = nx * px + ny * py + nz * pz > 0.0
    nx, ny, nz = np.where(away, -nx, nx), np.where(away, -ny, ny), np.where(away, -nz, nz)
    nx, ny, nz = (np.where(has_normal, a, 0.0) for a in (nx, ny, nz))
    theta_side = np.where(nx * px + nz * pz > 0.0, -1.0, 1.0)
    return (nx, ny, nz), has_normal, theta_side


def angle_bins(u: np.ndarray, v: np.ndarray, n_bins: int) -> np.ndarray:
    """Bin of the direction of each ``(u, v)``: where ``cross(e_k, w) >= 0 > cross(e_k+1, w)``.

    ``(0, 0)`` goes to the bin of 0 deg.
    """
    from afford.perception.features import edge_directions, zero_bin

    cos_edge, sin_edge = edge_directions(n_bins)
    cross = cos_edge[:, None] * v.reshape(1, -1) - sin_edge[:, None] * u.reshape(1, -1)
    in_bin = (cross[:-1] >= 0.0) & (cross[1:] < 0.0)
    zero = ((u == 0.0) & (v == 0.0)).reshape(-1)
    assert np.all(in_bin.sum(axis=0)[~zero] == 1), "bin rule must pick exactly one bin"
    bins = np.argmax(in_bin, axis=0)
    bins[zero] = zero_bin(n_bins)
    return bins.reshape(u.shape)


def angle_bin_maps(
    image: np.ndarray, *, config: FeatureConfig, scanner: ScannerSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-pixel theta bin, phi bin (int) and whether the pixel has a normal."""
    (nx, ny, nz), has_normal, side = normals(image, config=config, scanner=scanner)
    h = np.sqrt(nx * nx + nz * nz)
    theta_bin = angle_bins(ny, np.where(side > 0, h, -h), config.n_bins)
    phi_bin = angle_bins(nz, nx, config.n_bins)
    return theta_bin, phi_bin, has_normal


def cell_regions(config: FeatureConfig) -> list[tuple[int, int, int, int, int, int, int]]:
    """(layer, row, col, row0, row1, col0, col1) of every cell, in feature order."""
    rows, cols = config.image_shape
    g = config.grid_size
    assert rows % (2 * g) == 0 and cols % (2 * g) == 0, "reference needs whole half cells"
    cell_h, cell_w = rows // g, cols // g
    regions = []
    for layer in range(config.n_layers):
        down = cell_h // 2 if layer in (2, 3) else 0
        right = cell_w // 2 if layer in (1, 3) else 0
        for row in range(g):
            for col in range(g):
                row0, col0 = row * cell_h + down, col * cell_w + right
                # Clipped to the image where a shifted cell runs past its edge.
                regions.append(
                    (
                        layer,
                        row,
                        col,
                        row0,
                        min(row0 + cell_h, rows),
                        col0,
                        min(col0 + cell_w, cols),
                    )
                )
    return regions


def features(
    image: np.ndarray, *, config: FeatureConfig | None = None, scanner: ScannerSpec | None = None
) -> np.ndarray:
    """The full feature vector, computed the plain way (no validation: give it a clean image).

    Returns
    -------
    ndarray, shape (n_features,), float32
    """
    config = FeatureConfig() if config is None else config
    scanner = ScannerSpec() if scanner is None else scanner
    image = np.asarray(image, dtype=np.float32)
    valid = valid_mask(image, scanner)
    theta_bin, phi_bin, has_normal = angle_bin_maps(image, config=config, scanner=scanner)
    fill = np.float32(scanner.max_range_m)
    n_bins = config.n_bins
    out = []
    for _, _, _, row0, row1, col0, col1 in cell_regions(config):
        cell = np.s_[row0:row1, col0:col1]
        returns = image[cell][valid[cell]]
        block = np.zeros(config.cell_features, dtype=np.float32)
        if returns.size:
            block[0] = returns.min()
            block[1] = returns.max()
            block[2] = np.float32(np.sum(returns, dtype=np.float64) / returns.size)
        else:
            block[:3] = fill
        with_normal = has_normal[cell]
        count = int(with_normal.sum())
        if count:
            theta_counts = np.bincount(theta_bin[cell][with_normal], minlength=n_bins)
            phi_counts = np.bincount(phi_bin[cell][with_normal], minlength=n_bins)
            block[3 : 3 + n_bins] = (theta_counts / count).astype(np.float32)
            block[3 + n_bins :] = (phi_counts / count).astype(np.float32)
        out.append(block)
    return np.concatenate(out)
