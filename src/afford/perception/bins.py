"""Histogram bins of the normals' angles: the bin edges as directions, and the exact bin rule.

A bin is decided without a trigonometric function: the angle of a 2-D vector ``w = (u, v)``
(``atan2(v, u)``) is in bin ``k`` when ``cross(e_k, w) >= 0 > cross(e_{k+1}, w)``, ``e_k`` the
unit direction of edge ``k`` and ``cross(e, w) = e_u v - e_v u`` in float64. Edges at multiples
of 90 deg are exact, so the bins are the same on every machine and library.
"""

from __future__ import annotations

import functools

import numpy as np

from afford.errors import InputError
from afford.perception import _kernels
from afford.perception.layout import MAX_BINS, MIN_BINS

__all__ = ["direction_bins", "edge_directions", "edge_split", "zero_bin"]


def _snap(values: np.ndarray) -> np.ndarray:
    """Components within 1e-12 of 0 or +-1 set to it (and -0.0 to 0.0)."""
    values = values.copy()
    values[np.abs(values) < 1e-12] = 0.0
    near_one = np.abs(np.abs(values) - 1.0) < 1e-12
    values[near_one] = np.sign(values[near_one])
    return values + 0.0


@functools.lru_cache(maxsize=16)
def edge_directions(n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors ``(cos, sin)`` of the ``n_bins + 1`` bin edges, -180 .. 180 deg.

    Components within 1e-12 of 0 or of +-1 are snapped to it, so that the edges at multiples
    of 90 deg are exact; the last edge repeats the first (+180 is -180). With an even number of
    bins the upper edges are the exact negatives of the lower ones (``e_{j + n/2} = -e_j``),
    which lets the kernel count a lower-half vector against the upper edges.

    Returns
    -------
    cos_edge, sin_edge : ndarray, shape (n_bins + 1,), float64, read-only
    """
    angles = np.deg2rad(-180.0 + np.arange(n_bins + 1) * (360.0 / n_bins))
    if n_bins % 2:
        cos_edge, sin_edge = _snap(np.cos(angles)), _snap(np.sin(angles))
        cos_edge[-1], sin_edge[-1] = cos_edge[0], sin_edge[0]
    else:
        half = n_bins // 2
        lower_cos, lower_sin = _snap(np.cos(angles[: half + 1])), _snap(np.sin(angles[: half + 1]))
        cos_edge = np.concatenate([lower_cos, -lower_cos[1:]]) + 0.0
        sin_edge = np.concatenate([lower_sin, -lower_sin[1:]]) + 0.0
    for part in (cos_edge, sin_edge):
        part.setflags(write=False)
    return cos_edge, sin_edge


def zero_bin(n_bins: int) -> int:
    """The bin holding 0 deg (where an undefined angle, a zero vector, is counted)."""
    return n_bins // 2


@functools.lru_cache(maxsize=16)
def edge_split(n_bins: int) -> np.ndarray:
    """How :func:`afford.perception._kernels.angle_bins` splits the edges into half planes.

    Returns
    -------
    ndarray of int64, shape (5,), read-only
        ``(n_lower, first_upper, upper_base, reflect, zero_bin)``.
    """
    half = n_bins // 2
    if n_bins % 2 == 0:  # edges ..., -20 | 0 | 20, ...: 0 deg is edge ``half``
        split = (half - 1, half + 1, half, 1, half)
    else:  # no edge at 0 deg: bin ``half`` straddles it
        split = (half, half + 1, half, 0, half)
    array = np.array(split, dtype=np.int64)
    array.setflags(write=False)
    return array


def direction_bins(u: np.ndarray, v: np.ndarray, n_bins: int) -> np.ndarray:
    """Histogram bin of the direction ``atan2(v, u)`` of each 2-D vector, by the features' rule.

    The very kernel the features count with: bin ``b`` covers ``[-180 + b w, -180 + (b + 1) w)``
    degrees (``w = 360 / n_bins``), an edge decided by the sign of a float64 cross product with
    the edge direction, ``(0, 0)`` counted in the bin of 0 deg (:func:`zero_bin`). theta is the
    direction of ``(N_y, +-sqrt(N_x^2 + N_z^2))``, phi of ``(N_z, N_x)``.

    Parameters
    ----------
    u, v : array_like of float, same shape
    n_bins : int
        6 to 360.

    Returns
    -------
    ndarray of int64, the shape of ``u``
    """
    if (
        isinstance(n_bins, bool)
        or not isinstance(n_bins, int)
        or not MIN_BINS <= n_bins <= MAX_BINS
    ):
        raise InputError("n_bins", n_bins, f"must be an integer from {MIN_BINS} to {MAX_BINS}")
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if u.shape != v.shape:
        raise InputError("v", v.shape, f"must have the shape of u {u.shape}")
    flat_u, flat_v = np.ascontiguousarray(u.ravel()), np.ascontiguousarray(v.ravel())
    out = np.empty(flat_u.size, dtype=np.int64)
    cos_edge, sin_edge = edge_directions(n_bins)
    work = np.empty((3, flat_u.size))
    _kernels.angle_bins(
        flat_u, flat_v, flat_u.size, cos_edge, sin_edge, edge_split(n_bins), work, out
    )
    return out.reshape(u.shape)
