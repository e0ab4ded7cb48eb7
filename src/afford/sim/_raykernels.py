"""Numba kernels of the scanner: which rays could meet an object, and the flat floor's ranges.

A scan has 518,400 rays, and ``mj_multiRay`` pays about 50 ns a ray before it tests a single
geom (two ``atan2`` and a square root to place the ray in its angular bounds) and about 35 ns
more for the floor plane. Most rays of a scan meet nothing but the floor or nothing at all, so
these kernels sort them out first, exactly and conservatively, and only the others are cast with
MuJoCo (see :mod:`afford.sim.scanner`):

* :func:`candidate_mask` marks every ray that could meet the bounding sphere of an object. The
  rays of one image row all lie in one half-plane through the scanner's z axis, so per row and
  sphere the rays that can meet it form one interval of ``alpha``: the sphere's cross-section
  with that plane is a circle, seen under a known angle. Intervals are widened by a column on
  each side, so a ray that is not marked provably misses every object.
* :func:`floor_ranges` intersects the remaining rays with the floor's top surface (``z = top``)
  in closed form, with MuJoCo's own plane formula; a ray whose floor point falls outside the
  floor's solid top (into a trench, or off the edge) is marked for MuJoCo instead.
* :func:`box_ranges` intersects boxes in closed form (MuJoCo's ``ray_box``), each only over the
  rays of its row intervals: a room's walls would otherwise make nearly every ray a candidate.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: Widening of each sphere (relative and absolute, m) and of each interval (columns), so that
#: rounding can never drop a ray that touches a sphere.
_RADIUS_SLACK = 1e-6
_COLUMN_PAD = 1


@numba.njit(cache=True, nogil=True)
def _box_corners(centre: np.ndarray, axes: np.ndarray, half: np.ndarray, out: np.ndarray) -> None:
    """The 8 corners (8, 3) of an oriented box; corner ``v`` takes ``+half[a]`` along axis ``a``
    where bit ``a`` of ``v`` is set."""
    for v in range(8):
        for j in range(3):
            value = centre[j]
            for a in range(3):
                sign = 1.0 if (v >> a) & 1 else -1.0
                value += sign * half[a] * axes[j, a]
            out[v, j] = value


@numba.njit(cache=True, nogil=True)
def _box_interval(
    sb: float, cb: float, corners: np.ndarray, dist: np.ndarray, out: np.ndarray
) -> bool:
    """Angular interval (rad, from the z axis towards (cos b, sin b, 0)) of the cross-section
    of an oriented box (its ``corners``, see :func:`_box_corners`) with the row's plane; False
    if the plane misses the box. ``dist`` is an (8,) work buffer.

    The cross-section is a convex polygon whose corners are where the box edges cross the
    plane; the rays of the plane that meet it span the angles of those corners.
    """
    nx, ny = -sb, cb
    for v in range(8):
        dist[v] = nx * corners[v, 0] + ny * corners[v, 1]
    first = True
    ref = 0.0
    lo, hi = 0.0, 0.0
    for v in range(8):
        for a in range(3):
            w = v | (1 << a)
            if w == v:
                continue
            dv, dw = dist[v], dist[w]
            if (dv > 0 and dw > 0) or (dv < 0 and dw < 0):
                continue
            t = 0.0 if dv == dw else dv / (dv - dw)
            px = corners[v, 0] + t * (corners[w, 0] - corners[v, 0])
            py = corners[v, 1] + t * (corners[w, 1] - corners[v, 1])
            pz = corners[v, 2] + t * (corners[w, 2] - corners[v, 2])
            angle = math.atan2(cb * px + sb * py, pz)
            if first:
                ref = angle
                first = False
            rel = angle - ref
            if rel > math.pi:
                rel -= 2 * math.pi
            elif rel < -math.pi:
                rel += 2 * math.pi
            lo = min(lo, rel)
            hi = max(hi, rel)
    if first:
        return False
    out[0] = ref + lo
    out[1] = ref + hi
    return True


#: The branches of an angle interval tried against the columns (rad): as computed, and one turn
#: up or down.
_TURNS = (0.0, 2.0 * math.pi, -2.0 * math.pi)


@numba.njit(cache=True, nogil=True)
def _column_range(
    a_lo: float, a_hi: float, alpha_first_rad: float, alpha_step_rad: float, n_cols: int
) -> tuple[int, int]:
    """First and last column (widened by a column each side) whose alpha lies in
    ``[a_lo, a_hi]`` (rad); ``(0, -1)`` when none does."""
    c_from_hi = (a_hi - alpha_first_rad) / alpha_step_rad
    c_from_lo = (a_lo - alpha_first_rad) / alpha_step_rad
    lo = min(c_from_hi, c_from_lo)
    hi = max(c_from_hi, c_from_lo)
    if hi < -_COLUMN_PAD - 1 or lo > n_cols + _COLUMN_PAD:
        return 0, -1
    return max(0, int(math.floor(lo)) - _COLUMN_PAD), min(
        n_cols - 1, int(math.ceil(hi)) + _COLUMN_PAD
    )


@numba.njit(cache=True, nogil=True)
def candidate_mask(
    sin_beta: np.ndarray,
    cos_beta: np.ndarray,
    alpha_first_rad: float,
    alpha_step_rad: float,
    centres: np.ndarray,
    radii: np.ndarray,
    box_axes: np.ndarray,
    box_half: np.ndarray,
    mask: np.ndarray,
) -> None:
    """Mark the rays that could meet any of the objects.

    Each object is bounded twice, by a sphere and by an oriented box about the same centre (the
    rays that meet an object meet both); a ray is marked when it meets both bounds, widened by
    a column.

    Parameters
    ----------
    sin_beta, cos_beta : ndarray, shape (n_rows,)
        Pitch of each row's scan plane.
    alpha_first_rad, alpha_step_rad : float
        ``alpha`` of column ``c`` is ``alpha_first_rad + c * alpha_step_rad`` (the step is
        negative: column 0 looks to the robot's left, ``alpha`` near 180 deg).
    centres : ndarray, shape (k, 3)
        Centres of the bounds in the scanner frame (m).
    radii : ndarray, shape (k,)
        Bounding-sphere radii (m).
    box_axes, box_half : ndarray, shapes (k, 3, 3), (k, 3)
        Bounding boxes in the scanner frame: axes (columns) and half-sizes (m).
    mask : ndarray, shape (n_rows, n_cols), bool
        Set to True where a ray could meet an object (never cleared).
    """
    n_rows, n_cols = mask.shape
    interval = np.empty(2)
    work = np.empty(8)
    halves = box_half * (1.0 + _RADIUS_SLACK) + _RADIUS_SLACK
    corners = np.empty((centres.shape[0], 8, 3))
    for k in range(centres.shape[0]):
        # The scanner inside a bound: every ray may hit.
        inside = True
        for a in range(3):
            along = 0.0
            for j in range(3):
                along += (0.0 - centres[k, j]) * box_axes[k, j, a]
            if abs(along) > halves[k, a]:
                inside = False
        if inside:
            mask[:, :] = True
            return
        # The corners do not depend on the row: once per object.
        _box_corners(centres[k], box_axes[k], halves[k], corners[k])
    for row in range(n_rows):
        sb, cb = sin_beta[row], cos_beta[row]
        for k in range(centres.shape[0]):
            cx, cy, cz = centres[k, 0], centres[k, 1], centres[k, 2]
            radius = radii[k] * (1.0 + _RADIUS_SLACK) + _RADIUS_SLACK
            # Distance of the centre from the row's plane (normal (-sin b, cos b, 0)).
            off_plane = -sb * cx + cb * cy
            if abs(off_plane) > radius:
                continue
            circle_sq = radius * radius - off_plane * off_plane
            # Centre in the plane: p along (cos b, sin b, 0), q along the z axis.
            p = cb * cx + sb * cy
            q = cz
            dist_sq = p * p + q * q
            if dist_sq <= circle_sq:
                # The scanner is inside the circle: every ray of the row may hit.
                lo_col, hi_col = 0, n_cols - 1
            else:
                centre_angle = math.atan2(p, q)
                half_width = math.asin(math.sqrt(circle_sq / dist_sq))
                a_lo = centre_angle - half_width
                a_hi = centre_angle + half_width
                if _box_interval(sb, cb, corners[k], work, interval):
                    # Both intervals are taken in the same branch of the angle.
                    b_lo, b_hi = interval[0], interval[1]
                    shift = (
                        2 * math.pi * round((centre_angle - 0.5 * (b_lo + b_hi)) / (2 * math.pi))
                    )
                    a_lo = max(a_lo, b_lo + shift)
                    a_hi = min(a_hi, b_hi + shift)
                    if a_lo > a_hi:
                        continue
                else:
                    continue
                # Columns with alpha in [a_lo, a_hi] (the step is negative), in every branch
                # of the angle: an interval reaching below -pi also covers columns near +pi
                # (an object beside the scanner, on the side of alpha = 180 deg, a little behind).
                for turn in _TURNS:
                    lo_col, hi_col = _column_range(
                        a_lo + turn, a_hi + turn, alpha_first_rad, alpha_step_rad, n_cols
                    )
                    for col in range(lo_col, hi_col + 1):
                        mask[row, col] = True
                continue
            for col in range(lo_col, hi_col + 1):
                mask[row, col] = True


@numba.njit(cache=True, nogil=True)
def floor_ranges(
    directions: np.ndarray,
    rotation: np.ndarray,
    origin: np.ndarray,
    floor_top: float,
    infinite: bool,
    rects: np.ndarray,
    max_range: float,
    mask: np.ndarray,
    ranges: np.ndarray,
) -> None:
    """Ranges of the unmarked rays: the floor's top surface, or no return.

    Parameters
    ----------
    directions : ndarray, shape (n_rays, 3)
        Unit ray directions in the scanner frame.
    rotation : ndarray, shape (3, 3)
        Scanner frame to world.
    origin : ndarray, shape (3,)
        Scan origin in the world (m).
    floor_top : float
        Height of the floor's top surface (m).
    infinite : bool
        The top surface is an infinite plane (no trenches); else it is the union of ``rects``.
    rects : ndarray, shape (m, 6)
        Solid pieces of the top surface: centre x, y, half-sizes, cos and sin of the yaw; a
        floor point inside one (shrunk by 1 mm) is certainly hit there.
    max_range : float
        Beyond this (m) a ray reads as no return.
    mask : ndarray, shape (n_rays,), bool
        Rays already marked for MuJoCo are skipped; a ray whose floor point is not certainly
        solid is marked here.
    ranges : ndarray, shape (n_rays,)
        Output for the unmarked rays (m); ``max_range`` for no return.
    """
    r20, r21, r22 = rotation[2, 0], rotation[2, 1], rotation[2, 2]
    r00, r01, r02 = rotation[0, 0], rotation[0, 1], rotation[0, 2]
    r10, r11, r12 = rotation[1, 0], rotation[1, 1], rotation[1, 2]
    height = origin[2] - floor_top
    for i in range(directions.shape[0]):
        if mask[i]:
            continue
        d0, d1, d2 = directions[i, 0], directions[i, 1], directions[i, 2]
        vz = r20 * d0 + r21 * d1 + r22 * d2
        # As MuJoCo's ray_plane: only rays going down reach the floor from above.
        if vz > -1e-15:
            ranges[i] = max_range
            continue
        dist = -height / vz
        if dist < 0:
            ranges[i] = max_range
            continue
        if not infinite:
            px = origin[0] + dist * (r00 * d0 + r01 * d1 + r02 * d2)
            py = origin[1] + dist * (r10 * d0 + r11 * d1 + r12 * d2)
            solid = False
            for k in range(rects.shape[0]):
                c, s = rects[k, 4], rects[k, 5]
                dx, dy = px - rects[k, 0], py - rects[k, 1]
                u, v = c * dx + s * dy, -s * dx + c * dy
                if abs(u) < rects[k, 2] - 1e-3 and abs(v) < rects[k, 3] - 1e-3:
                    solid = True
                    break
            if not solid:
                mask[i] = True
                continue
        ranges[i] = dist if dist < max_range else max_range


@numba.njit(cache=True, nogil=True)
def add_noise_inplace(
    ranges: np.ndarray, noise: np.ndarray, sigma: float, max_range: float, ceiling: float
) -> int:
    """Add ``sigma * noise`` to the returns of ``ranges``, clipped into ``[0, ceiling]``.

    A return is a value below ``max_range``; the ``i``-th return (in C order) gets ``noise[i]``
    (``noise`` may be empty when ``sigma`` is 0). Returns the number of returns.
    """
    used = 0
    flat = ranges.reshape(-1)
    for i in range(flat.shape[0]):
        value = flat[i]
        if value < max_range:
            if sigma > 0.0:
                value = value + sigma * np.float64(noise[used])
            used += 1
            if value < 0.0:
                value = 0.0
            elif value > ceiling:
                value = ceiling
            flat[i] = value
    return used


#: MuJoCo's mjMINVAL: below it a ray's direction component counts as zero.
_MINVAL = 1e-15
#: Relative and absolute margin (m) under a box's distance from the origin before a ray whose
#: range is shorter skips it.
_SKIP_MARGIN = 1e-9


@numba.njit(cache=True, nogil=True)
def box_ranges(
    sin_beta: np.ndarray,
    cos_beta: np.ndarray,
    alpha_first_rad: float,
    alpha_step_rad: float,
    centres: np.ndarray,
    box_axes: np.ndarray,
    box_half: np.ndarray,
    pos: np.ndarray,
    mat: np.ndarray,
    size: np.ndarray,
    origin: np.ndarray,
    directions: np.ndarray,
    rotation: np.ndarray,
    ranges: np.ndarray,
) -> None:
    """Lower ``ranges`` to the nearest box hit: the boxes in closed form, as MuJoCo does.

    Each ray is tested against the boxes whose cross-section with the ray's row plane it may
    meet (the interval of :func:`_box_interval`, widened by a column, as for the candidates), with
    MuJoCo's ``ray_box`` (its bounding-sphere test, then the six faces) in MuJoCo's order of
    operations. Given the same world direction, the distance is MuJoCo's to the bit; the
    direction ``rotation @ direction`` is summed here in plain order (``numpy.einsum``, which
    the rays cast with MuJoCo get, associates differently), so distances agree with
    ``mj_multiRay``'s to rounding, ~2e-15 m, as the floor's do (tests/sim/test_scanner.py).

    Parameters
    ----------
    sin_beta, cos_beta, alpha_first_rad, alpha_step_rad
        The scanner's grid (see :func:`candidate_mask`).
    centres, box_axes, box_half : ndarray, shapes (k, 3), (k, 3, 3), (k, 3)
        The boxes' bounds in the scanner frame (centre, axes as columns, half-sizes; m).
    pos, mat, size : ndarray, shapes (k, 3), (k, 9), (k, 3)
        The boxes in the world: MuJoCo's ``geom_xpos``, ``geom_xmat`` and ``geom_size``.
    origin : ndarray, shape (3,)
        Scan origin in the world (m).
    directions : ndarray, shape (n_rays, 3)
        Unit ray directions in the scanner frame, row by row.
    rotation : ndarray, shape (3, 3)
        Scanner frame to world.
    ranges : ndarray, shape (n_rays,)
        Ranges so far (m, at most the maximum range); lowered where a box is nearer.
    """
    n_rows = sin_beta.shape[0]
    n_cols = directions.shape[0] // n_rows
    n_boxes = centres.shape[0]
    interval = np.empty(2)
    work = np.empty(8)
    halves = box_half * (1.0 + _RADIUS_SLACK) + _RADIUS_SLACK
    corners = np.empty((n_boxes, 8, 3))
    # What does not depend on the ray: the origin in each box's frame (MuJoCo's ray_map) and
    # the constant of its bounding-sphere quadratic.
    dif = np.empty((n_boxes, 3))
    local = np.empty((n_boxes, 3))
    sphere_c = np.empty(n_boxes)
    everywhere = np.zeros(n_boxes, dtype=np.bool_)
    for k in range(n_boxes):
        for j in range(3):
            dif[k, j] = origin[j] - pos[k, j]
        d0, d1, d2 = dif[k, 0], dif[k, 1], dif[k, 2]
        m = mat[k]
        local[k, 0] = m[0] * d0 + m[3] * d1 + m[6] * d2
        local[k, 1] = m[1] * d0 + m[4] * d1 + m[7] * d2
        local[k, 2] = m[2] * d0 + m[5] * d1 + m[8] * d2
        ssz = size[k, 0] * size[k, 0] + size[k, 1] * size[k, 1] + size[k, 2] * size[k, 2]
        sphere_c[k] = d0 * d0 + d1 * d1 + d2 * d2 - ssz
        inside = True
        for a in range(3):
            along = 0.0
            for j in range(3):
                along += (0.0 - centres[k, j]) * box_axes[k, j, a]
            if abs(along) > halves[k, a]:
                inside = False
        everywhere[k] = inside
        _box_corners(centres[k], box_axes[k], halves[k], corners[k])
    r00, r01, r02 = rotation[0, 0], rotation[0, 1], rotation[0, 2]
    r10, r11, r12 = rotation[1, 0], rotation[1, 1], rotation[1, 2]
    r20, r21, r22 = rotation[2, 0], rotation[2, 1], rotation[2, 2]
    # The sphere around each (widened) box: most rows miss it, which is cheaper to find out
    # than the cross-section. And how near the box comes to the origin: a ray whose range is
    # already shorter (the floor, a nearer box) cannot meet it first, so the boxes go nearest
    # first and such rays skip the test. The margin keeps the skip exact (a box's hit is never
    # nearer than its distance, and the rounding of either is far below 1e-9).
    radii = np.empty(n_boxes)
    nearest = np.empty(n_boxes)
    for k in range(n_boxes):
        radii[k] = math.sqrt(halves[k, 0] ** 2 + halves[k, 1] ** 2 + halves[k, 2] ** 2)
        radii[k] = radii[k] * (1.0 + _RADIUS_SLACK) + _RADIUS_SLACK
        outside = 0.0
        for j in range(3):
            gap = abs(local[k, j]) - size[k, j]
            if gap > 0.0:
                outside += gap * gap
        nearest[k] = math.sqrt(outside) * (1.0 - _SKIP_MARGIN) - _SKIP_MARGIN
    order = np.argsort(nearest)
    for row in range(n_rows):
        sb, cb = sin_beta[row], cos_beta[row]
        for k in order:
            if everywhere[k]:
                a_lo, a_hi = -2.0 * math.pi, 2.0 * math.pi
            elif abs(-sb * centres[k, 0] + cb * centres[k, 1]) > radii[k]:
                continue
            elif _box_interval(sb, cb, corners[k], work, interval):
                a_lo, a_hi = interval[0], interval[1]
            else:
                continue
            m = mat[k]
            for turn in _TURNS:
                lo_col, hi_col = _column_range(
                    a_lo + turn, a_hi + turn, alpha_first_rad, alpha_step_rad, n_cols
                )
                for col in range(lo_col, hi_col + 1):
                    i = row * n_cols + col
                    if nearest[k] > ranges[i]:
                        continue
                    d0, d1, d2 = directions[i, 0], directions[i, 1], directions[i, 2]
                    v0 = d0 * r00 + d1 * r01 + d2 * r02
                    v1 = d0 * r10 + d1 * r11 + d2 * r12
                    v2 = d0 * r20 + d1 * r21 + d2 * r22
                    x = _ray_box(v0, v1, v2, dif[k], local[k], sphere_c[k], m, size[k])
                    if x >= 0.0 and x < ranges[i]:
                        ranges[i] = x


@numba.njit(cache=True, nogil=True, inline="always")
def _nearer_face(x, d, p, half, da, pa, half_a, db, pb, half_b) -> float:
    """The nearer of ``x`` (-1: none yet) and the two faces of a box normal to one axis, hit
    along a ray at ``p + t d`` on that axis (half-size ``half``) and within the box on the
    other two axes ``a`` and ``b`` (all floats); MuJoCo's ``ray_box`` per axis, in its order."""
    if abs(d) > _MINVAL:
        for side in (-1.0, 1.0):
            sol = (side * half - p) / d
            if sol >= 0.0:
                if abs(pa + sol * da) <= half_a and abs(pb + sol * db) <= half_b:
                    if x < 0.0 or sol < x:
                        x = sol
    return x


@numba.njit(cache=True, nogil=True, inline="always")
def _ray_box(
    v0: float,
    v1: float,
    v2: float,
    dif: np.ndarray,
    local: np.ndarray,
    sphere_c: float,
    mat: np.ndarray,
    size: np.ndarray,
) -> float:
    """MuJoCo's ``ray_box`` for the world direction ``(v0, v1, v2)``: the distance (in units of
    the direction's length) to the box, or -1. ``dif`` is origin minus box centre, ``local`` the
    origin in the box frame, ``sphere_c`` the constant of the bounding-sphere test."""
    # Bounding sphere (MuJoCo's ray_sphere and ray_quad).
    a = v0 * v0 + v1 * v1 + v2 * v2
    b = v0 * dif[0] + v1 * dif[1] + v2 * dif[2]
    det = b * b - a * sphere_c
    if det < _MINVAL:
        return -1.0
    det = math.sqrt(det)
    if not ((-b - det) / a >= 0.0 or (-b + det) / a >= 0.0):
        return -1.0
    # The direction in the box frame (ray_map).
    l0 = mat[0] * v0 + mat[3] * v1 + mat[6] * v2
    l1 = mat[1] * v0 + mat[4] * v1 + mat[7] * v2
    l2 = mat[2] * v0 + mat[5] * v1 + mat[8] * v2
    p0, p1, p2 = local[0], local[1], local[2]
    s0, s1, s2 = size[0], size[1], size[2]
    # The faces normal to each axis with a non-zero direction component, -size then +size.
    x = _nearer_face(-1.0, l0, p0, s0, l1, p1, s1, l2, p2, s2)
    x = _nearer_face(x, l1, p1, s1, l0, p0, s0, l2, p2, s2)
    x = _nearer_face(x, l2, p2, s2, l0, p0, s0, l1, p1, s1)
    return x
