"""Numba kernels of the feature extractor (single-threaded, ``cache=True``, no fastmath).

Floating-point operations follow the formulas of :mod:`afford.perception.features` term by
term, and numba without ``fastmath`` neither reorders them nor fuses them into FMAs, so results
are the same on every machine (the plain NumPy oracle in the tests, written separately from the
paper's definitions, agrees bit for bit). The histogram bin of an angle is decided by exact sign
tests against the bin edges (see :func:`angle_bins`), not by a trigonometric function whose last
bit differs between libraries.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def angle_bins(
    u: np.ndarray,
    v: np.ndarray,
    m: int,
    cos_edge: np.ndarray,
    sin_edge: np.ndarray,
    split: np.ndarray,
    work: np.ndarray,
    out: np.ndarray,
) -> None:
    """Histogram bin of the direction of each 2D vector ``(u[i], v[i])``, ``i < m``.

    The bin rule: bin ``k`` is the unique ``k`` with
    ``cross(e_k, w) >= 0`` and ``cross(e_{k+1}, w) < 0``, where ``e_k = (cos_edge[k],
    sin_edge[k])`` and ``cross(e, w) = e_u * v - e_v * u`` in float64; ``(0, 0)`` goes to the
    bin of 0 deg. Here it is evaluated without branches, for SIMD: a vector in the upper half
    plane (``v > 0``, or ``v == 0 < u``) has ``split[2]`` plus the number of upper edges
    ``split[1] <= j < n_bins`` it is at or past; a lower one the number of lower edges
    ``1 <= j <= split[0]`` it is at or past. With an even number of bins and antisymmetric edges
    (``e_{j + n/2} = -e_j`` exactly, ``split[3] == 1``) a lower vector is turned half a circle and
    counted against the upper edges instead, which gives the same signs bit for bit.

    Parameters
    ----------
    work : ndarray, shape (3, >= m), float64
        Scratch space.
    out : ndarray, shape (>= m,), int64
        The bins.
    """
    n_bins = cos_edge.shape[0] - 1
    n_lower = split[0]
    first_upper = split[1]
    upper_base = split[2]
    zero_bin = split[4]
    # 1-D slices from 0 (separate array views): LLVM vectorises these loops.
    work_u, work_v, lower = work[0, :m], work[1, :m], work[2, :m]
    u, v, out = u[:m], v[:m], out[:m]
    if split[3]:
        for i in range(m):
            upper = (v[i] > 0.0) | ((v[i] == 0.0) & (u[i] > 0.0))
            sign = 1.0 if upper else -1.0
            work_u[i] = sign * u[i]
            work_v[i] = sign * v[i]
            out[i] = upper_base if upper else 0
        for j in range(first_upper, n_bins):
            ce = cos_edge[j]
            se = sin_edge[j]
            for i in range(m):
                out[i] += ce * work_v[i] - se * work_u[i] >= 0.0
    else:
        for i in range(m):
            lower[i] = 0.0
            out[i] = upper_base
        for j in range(1, n_lower + 1):
            ce = cos_edge[j]
            se = sin_edge[j]
            for i in range(m):
                lower[i] += 1.0 if ce * v[i] - se * u[i] >= 0.0 else 0.0
        for j in range(first_upper, n_bins):
            ce = cos_edge[j]
            se = sin_edge[j]
            for i in range(m):
                out[i] += ce * v[i] - se * u[i] >= 0.0
        for i in range(m):
            upper = (v[i] > 0.0) | ((v[i] == 0.0) & (u[i] > 0.0))
            out[i] = out[i] if upper else np.int64(lower[i])
    for i in range(m):
        if (u[i] == 0.0) & (v[i] == 0.0):
            out[i] = zero_bin


@numba.njit(cache=True, nogil=True)
def normal_row(
    image: np.ndarray,
    dirs: np.ndarray,
    max_range: np.float32,
    n: int,
    r: int,
    first_col: int,
    m: int,
    buf: np.ndarray,
    offset: int,
) -> None:
    """Normals of pixels ``(r, first_col + i)``, ``i < m``, as the inputs of their two angles.

    Requires ``r >= n`` and ``first_col >= n``. Writes, at ``j = offset + i``, ``buf[0, j]``
    1.0 where the pixel has a normal (else 0.0), ``buf[1:3, j]`` the theta vector
    ``(N_y, +-sqrt(N_x^2 + N_z^2))`` and ``buf[3:5, j]`` the phi vector ``(N_z, N_x)``, the
    normal oriented towards the scanner. Branch-free, so that it runs in SIMD.
    """
    # Row slices indexed from 0: numba then needs no negative-index wrap-around, and LLVM
    # vectorises the loop.
    c0 = first_col
    cl = first_col - n
    d_here = image[r, c0 : c0 + m]
    d_up = image[r - n, c0 : c0 + m]
    d_left = image[r, cl : cl + m]
    x_here, y_here, z_here = (
        dirs[0, r, c0 : c0 + m],
        dirs[1, r, c0 : c0 + m],
        dirs[2, r, c0 : c0 + m],
    )
    x_up, y_up, z_up = (
        dirs[0, r - n, c0 : c0 + m],
        dirs[1, r - n, c0 : c0 + m],
        dirs[2, r - n, c0 : c0 + m],
    )
    x_left, y_left, z_left = (
        dirs[0, r, cl : cl + m],
        dirs[1, r, cl : cl + m],
        dirs[2, r, cl : cl + m],
    )
    end = offset + m
    has, theta_u, theta_v, phi_u, phi_v = (
        buf[0, offset:end],
        buf[1, offset:end],
        buf[2, offset:end],
        buf[3, offset:end],
        buf[4, offset:end],
    )
    for i in range(m):
        d = d_here[i]
        du = d_up[i]
        dl = d_left[i]
        ok = (d > 0) & (d < max_range) & (du > 0) & (du < max_range) & (dl > 0) & (dl < max_range)
        dd = np.float64(d)
        px = dd * x_here[i]
        py = dd * y_here[i]
        pz = dd * z_here[i]
        du64 = np.float64(du)
        ax = du64 * x_up[i] - px
        ay = du64 * y_up[i] - py
        az = du64 * z_up[i] - pz
        dl64 = np.float64(dl)
        bx = dl64 * x_left[i] - px
        by = dl64 * y_left[i] - py
        bz = dl64 * z_left[i] - pz
        nx = ay * bz - az * by
        ny = az * bx - ax * bz
        nz = ax * by - ay * bx
        ok = ok & ~((nx == 0.0) & (ny == 0.0) & (nz == 0.0))
        # Orient towards the scanner.
        away = nx * px + ny * py + nz * pz > 0.0
        nx = -nx if away else nx
        ny = -ny if away else ny
        nz = -nz if away else nz
        h = math.sqrt(nx * nx + nz * nz)
        # theta < 0 where the horizontal part faces away from the scanner.
        h = -h if nx * px + nz * pz > 0.0 else h
        has[i] = 1.0 if ok else 0.0
        theta_u[i] = ny
        theta_v[i] = h
        phi_u[i] = nz
        phi_v[i] = nx


@numba.njit(cache=True, nogil=True)
def normal_map(
    image: np.ndarray, dirs: np.ndarray, max_range: np.float32, n: int, out: np.ndarray
) -> None:
    """:func:`normal_row` for every pixel that can have a normal (``r >= n``, ``c >= n``).

    Parameters
    ----------
    out : ndarray, shape (5, rows * cols), float64
        Zeroed by the caller; pixel ``(r, c)`` is column ``r * cols + c``, with the values of
        :func:`normal_row` (row 0: 1.0 where the pixel has a normal).
    """
    rows, cols = image.shape
    for r in range(n, rows):
        normal_row(image, dirs, max_range, n, r, n, cols - n, out, r * cols + n)


@numba.njit(cache=True, nogil=True)
def accumulate(
    image: np.ndarray,
    dirs: np.ndarray,
    max_range: np.float32,
    neighbour: int,
    row_edges: np.ndarray,
    col_edges: np.ndarray,
    fine_flags: np.ndarray,
    shape_runs: np.ndarray,
    cos_edge: np.ndarray,
    sin_edge: np.ndarray,
    split: np.ndarray,
):
    """Per fine cell: distance statistics and normal-angle histogram counts.

    Only the fine cells whose ``fine_flags`` ask for them are computed: bit 1 distance,
    bit 2 theta, bit 4 phi; the other entries keep their initial values (``+inf``, ``-inf``,
    ``0``), which are never read. Normals are computed along ``shape_runs`` (rows
    ``(fine_row, col_start, col_end, flags)``: a run of adjacent fine cells of one fine row that
    need normals, from column ``max(col0, n)``), an image row segment at a time in branch-free
    (SIMD) loops, then counted into the fine cells that asked.

    Parameters
    ----------
    dirs : ndarray, shape (3, rows, cols), float64
        Unit ray directions (x, y, z planes).

    Returns
    -------
    f_min, f_max : ndarray, shape (n_fine,), float32
        Minimum and maximum of the cell's returns.
    f_sum : ndarray, shape (n_fine,), float64
        Sum of the returns, in row-major pixel order.
    f_count, f_normals : ndarray, shape (n_fine,), int64
        Returns; pixels with a normal.
    f_theta, f_phi : ndarray, shape (n_fine, n_bins), int64
        Pixels per bin.
    """
    n_fr = row_edges.shape[0] - 1
    n_fc = col_edges.shape[0] - 1
    n_fine = n_fr * n_fc
    n_bins = cos_edge.shape[0] - 1
    n = neighbour
    f_min = np.full(n_fine, np.inf, dtype=np.float32)
    f_max = np.full(n_fine, -np.inf, dtype=np.float32)
    f_sum = np.zeros(n_fine, dtype=np.float64)
    f_count = np.zeros(n_fine, dtype=np.int64)
    f_normals = np.zeros(n_fine, dtype=np.int64)
    f_theta = np.zeros((n_fine, n_bins), dtype=np.int64)
    f_phi = np.zeros((n_fine, n_bins), dtype=np.int64)
    inf32 = np.float32(np.inf)

    # Distance statistics, fine cell by fine cell.
    for fr in range(n_fr):
        r0 = row_edges[fr]
        r1 = row_edges[fr + 1]
        for fc in range(n_fc):
            f = fr * n_fc + fc
            if not fine_flags[f] & 1:
                continue
            c0 = col_edges[fc]
            c1 = col_edges[fc + 1]
            lo = inf32
            hi = -inf32
            total = 0.0
            count = 0
            for r in range(r0, r1):
                row = image[r, c0:c1]  # indexed from 0: no wrap-around checks
                for i in range(c1 - c0):
                    d = row[i]
                    if d > 0 and d < max_range:
                        lo = min(lo, d)
                        hi = max(hi, d)
                        total += np.float64(d)
                        count += 1
            f_min[f] = lo
            f_max[f] = hi
            f_sum[f] = total
            f_count[f] = count

    # Normals and their angles, run by run.
    width = image.shape[1]
    fine_col = np.empty(width, dtype=np.int64)
    for fc in range(n_fc):
        for c in range(col_edges[fc], col_edges[fc + 1]):
            fine_col[c] = fc
    # Rows are processed in blocks of about ``block`` pixels: long enough SIMD loops, small
    # enough buffers to stay in cache.
    block = max(width, 1024)
    buf = np.empty((5, block))
    work = np.empty((3, block))
    theta_bin = np.empty(block, dtype=np.int64)
    phi_bin = np.empty(block, dtype=np.int64)
    for run in range(shape_runs.shape[0]):
        fr = shape_runs[run, 0]
        first_col = shape_runs[run, 1]
        m = shape_runs[run, 2] - first_col
        want_theta = (shape_runs[run, 3] & 2) != 0
        want_phi = (shape_runs[run, 3] & 4) != 0
        base = fr * n_fc
        cols = fine_col[first_col : first_col + m]
        rows_per_block = max(1, block // m)
        r = max(row_edges[fr], n)
        r_end = row_edges[fr + 1]
        while r < r_end:
            n_rows = min(rows_per_block, r_end - r)
            for k in range(n_rows):
                normal_row(image, dirs, max_range, n, r + k, first_col, m, buf, k * m)
            total = n_rows * m
            if want_theta:
                angle_bins(buf[1], buf[2], total, cos_edge, sin_edge, split, work, theta_bin)
            if want_phi:
                angle_bins(buf[3], buf[4], total, cos_edge, sin_edge, split, work, phi_bin)
            has = buf[0]
            for k in range(n_rows):
                start = k * m
                for i in range(m):
                    j = start + i
                    if has[j] != 0.0:
                        f = base + cols[i]
                        flags = fine_flags[f]
                        f_normals[f] += 1
                        if flags & 2:
                            f_theta[f, theta_bin[j]] += 1
                        if flags & 4:
                            f_phi[f, phi_bin[j]] += 1
            r += n_rows
    return f_min, f_max, f_sum, f_count, f_normals, f_theta, f_phi


@numba.njit(cache=True, nogil=True)
def assemble(
    cells: np.ndarray,
    cell_fine: np.ndarray,
    n_fine_cols: int,
    f_min: np.ndarray,
    f_max: np.ndarray,
    f_sum: np.ndarray,
    f_count: np.ndarray,
    f_normals: np.ndarray,
    f_theta: np.ndarray,
    f_phi: np.ndarray,
    fill_distance: np.float32,
) -> np.ndarray:
    """The 3 + 2 n_bins features of each of ``cells`` from its fine cells.

    Fine cells are combined in row-major order (the sum sequentially), so any subset of cells
    gets exactly the values the full vector holds.

    Returns
    -------
    ndarray, shape (len(cells), 3 + 2 n_bins), float32
    """
    n_bins = f_theta.shape[1]
    out = np.zeros((cells.shape[0], 3 + 2 * n_bins), dtype=np.float32)
    theta = np.zeros(n_bins, dtype=np.int64)
    phi = np.zeros(n_bins, dtype=np.int64)
    for i in range(cells.shape[0]):
        cell = cells[i]
        lo = np.float32(np.inf)
        hi = np.float32(-np.inf)
        total = 0.0
        count = 0
        normals = 0
        theta[:] = 0
        phi[:] = 0
        for fr in range(cell_fine[cell, 0], cell_fine[cell, 1]):
            for fc in range(cell_fine[cell, 2], cell_fine[cell, 3]):
                f = fr * n_fine_cols + fc
                lo = min(lo, f_min[f])
                hi = max(hi, f_max[f])
                total += f_sum[f]
                count += f_count[f]
                normals += f_normals[f]
                for b in range(n_bins):
                    theta[b] += f_theta[f, b]
                    phi[b] += f_phi[f, b]
        if count > 0:
            out[i, 0] = lo
            out[i, 1] = hi
            out[i, 2] = np.float32(total / count)
        else:
            out[i, 0] = fill_distance
            out[i, 1] = fill_distance
            out[i, 2] = fill_distance
        if normals > 0:
            for b in range(n_bins):
                out[i, 3 + b] = np.float32(theta[b] / normals)
                out[i, 3 + n_bins + b] = np.float32(phi[b] / normals)
    return out
