"""Synthetic learning problems with planted informative features (shared by the learning tests)."""

from __future__ import annotations

import numpy as np

N_BEHAVIOURS = 7


def planted_problem(
    n_samples: int = 400,
    n_features: int = 60,
    *,
    n_informative: int = 5,
    noise: float = 0.3,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Features uniform in [0, 1] (float32) and 7 behaviours' 0/1 outcomes.

    Behaviour ``b`` succeeds when the sum of its own ``n_informative`` features, plus Gaussian
    noise, is above a quantile (success rates from 0.7 down to 0.4); all other features are noise.

    Returns
    -------
    X : (n, F) float32
    Y : (n, 7) int8
    informative : list of 7 (n_informative,) int arrays
    """
    rng = np.random.default_rng(seed)
    X = rng.random((n_samples, n_features)).astype(np.float32)
    Y = np.zeros((n_samples, N_BEHAVIOURS), np.int8)
    informative = []
    for b in range(N_BEHAVIOURS):
        columns = (np.arange(n_informative) + b * n_informative) % n_features
        score = X[:, columns].sum(axis=1) + rng.normal(0.0, noise, n_samples)
        Y[:, b] = score > np.quantile(score, 0.3 + 0.05 * b)
        informative.append(columns)
    return X, Y, informative
