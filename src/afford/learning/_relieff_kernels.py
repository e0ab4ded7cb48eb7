"""Numba kernels of ReliefF: min-max normalisation, nearest hits and misses, the weight update.

Kept apart from the estimator so the estimator module stays readable; everything here works on
plain arrays. Compiled on first use and cached on disk (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

#: Queries handled together against each data row: 4 accumulators share each row load, which
#: roughly halves the time of the distance loop (memory traffic, not arithmetic, bounds it).
_QUERY_BLOCK = 4


@njit(parallel=True, cache=True)
def normalised_float32(X: np.ndarray, lo: np.ndarray, span: np.ndarray) -> np.ndarray:
    """``(X - lo) / span`` as float32, with constant features (``span == 0``) set to 0."""
    n_samples, n_features = X.shape
    out = np.empty((n_samples, n_features), np.float32)
    for i in prange(n_samples):
        for f in range(n_features):
            if span[f] > 0.0:
                out[i, f] = np.float32((X[i, f] - lo[f]) / span[f])
            else:
                out[i, f] = np.float32(0.0)
    return out


@njit(inline="always")
def _insert(best_d, best_j, count, k, d, j):
    """Insert (d, j) into the sorted k-best list; ties keep the earlier index first."""
    if count < k:
        pos = count
        count += 1
    elif d < best_d[k - 1]:
        pos = k - 1
    else:
        return count
    while pos > 0 and best_d[pos - 1] > d:
        best_d[pos] = best_d[pos - 1]
        best_j[pos] = best_j[pos - 1]
        pos -= 1
    best_d[pos] = d
    best_j[pos] = j
    return count


@njit(parallel=True, fastmath=True, cache=True)
def nearest_hits_misses(Xn, labels, samples, k):
    """The ``k`` nearest hits and misses of each sampled row by L1 distance.

    Parameters
    ----------
    Xn : (N, F) float32 or float64
        Min-max normalised features.
    labels : (N,) int64
        Class codes.
    samples : (m,) int64
        Rows to find neighbours for (the ReliefF iterations).
    k : int
        Neighbours per side.

    Returns
    -------
    hits, misses : (m, k) int64
        Row indices, nearest first; entries past ``n_hits`` / ``n_misses`` are -1.
    n_hits, n_misses : (m,) int64
        How many were found (fewer than ``k`` when the class, or the rest, is smaller).

    Notes
    -----
    A sampled row is never its own neighbour; an identical copy of it elsewhere is. Distances
    are accumulated in ``Xn``'s precision with reassociation allowed (fastmath), so two
    neighbours whose distances differ by less than that rounding may come out in either order.
    """
    m = samples.shape[0]
    n_samples, n_features = Xn.shape
    hits = np.full((m, k), -1, np.int64)
    misses = np.full((m, k), -1, np.int64)
    n_hits = np.zeros(m, np.int64)
    n_misses = np.zeros(m, np.int64)
    n_blocks = (m + _QUERY_BLOCK - 1) // _QUERY_BLOCK
    for block in prange(n_blocks):
        q0 = block * _QUERY_BLOCK
        width = min(_QUERY_BLOCK, m - q0)
        # Short blocks repeat their last query; the repeats are computed and discarded.
        a0 = Xn[samples[q0]]
        a1 = Xn[samples[q0 + min(1, width - 1)]]
        a2 = Xn[samples[q0 + min(2, width - 1)]]
        a3 = Xn[samples[q0 + min(3, width - 1)]]
        dist = np.empty((_QUERY_BLOCK, n_samples), Xn.dtype)
        zero = Xn.dtype.type(0.0)
        for j in range(n_samples):
            row = Xn[j]
            s0 = zero
            s1 = zero
            s2 = zero
            s3 = zero
            for f in range(n_features):
                r = row[f]
                s0 += abs(a0[f] - r)
                s1 += abs(a1[f] - r)
                s2 += abs(a2[f] - r)
                s3 += abs(a3[f] - r)
            dist[0, j] = s0
            dist[1, j] = s1
            dist[2, j] = s2
            dist[3, j] = s3
        hit_d = np.empty(k, Xn.dtype)
        miss_d = np.empty(k, Xn.dtype)
        for w in range(width):
            q = q0 + w
            i = samples[q]
            own = labels[i]
            nh = 0
            nm = 0
            for j in range(n_samples):
                if j == i:
                    continue
                if labels[j] == own:
                    nh = _insert(hit_d, hits[q], nh, k, dist[w, j], j)
                else:
                    nm = _insert(miss_d, misses[q], nm, k, dist[w, j], j)
            n_hits[q] = nh
            n_misses[q] = nm
    return hits, misses, n_hits, n_misses


@njit(parallel=True, cache=True)
def weight_update(X, span, samples, hits, misses, n_hits, n_misses):
    """Algorithm 3's weights: mean miss difference minus mean hit difference, averaged over m.

    Parameters
    ----------
    X : (N, F) float32 or float64
        Raw (unnormalised) features; differences are divided by ``span`` here, in float64, in the
        same order of operations as skrebate (``|x_i - x_j| / span``).
    span : (F,) float64
        max - min of each feature over the training set; 0 marks a constant feature (weight 0).

    Returns
    -------
    (F,) float64
        ``w_d = (1/m) sum_l [ (1/|M_l|) sum_M diff - (1/|H_l|) sum_H diff ]``; with ``k`` hits and
        ``k`` misses per sample this is exactly Algorithm 3's update divided by ``m * k``.
    """
    m = samples.shape[0]
    n_features = X.shape[1]
    block = 256
    n_blocks = (n_features + block - 1) // block
    # A constant feature has identical values, so every difference is 0 and dividing it by 1
    # keeps its weight exactly 0, without a branch in the inner loops.
    divisor = np.where(span > 0.0, span, 1.0)
    weights = np.zeros(n_features, np.float64)
    # Parallel over feature blocks: each weight is summed by one thread in sample order, so the
    # result does not depend on the number of threads.
    for b in prange(n_blocks):
        f0 = b * block
        f1 = min(n_features, f0 + block)
        width = f1 - f0
        acc = np.zeros(width, np.float64)
        hit_sum = np.empty(width, np.float64)
        miss_sum = np.empty(width, np.float64)
        div = divisor[f0:f1]
        for q in range(m):
            xi = X[samples[q], f0:f1]
            hit_sum[:] = 0.0
            miss_sum[:] = 0.0
            for t in range(n_hits[q]):
                xj = X[hits[q, t], f0:f1]
                for f in range(width):
                    hit_sum[f] += abs(np.float64(xi[f]) - np.float64(xj[f])) / div[f]
            for t in range(n_misses[q]):
                xj = X[misses[q, t], f0:f1]
                for f in range(width):
                    miss_sum[f] += abs(np.float64(xi[f]) - np.float64(xj[f])) / div[f]
            nh = n_hits[q]
            nm = n_misses[q]
            for f in range(width):
                contribution = 0.0
                if nh > 0:
                    contribution -= hit_sum[f] / nh
                if nm > 0:
                    contribution += miss_sum[f] / nm
                acc[f] += contribution
        for f in range(width):
            weights[f0 + f] = acc[f] / m
    return weights
