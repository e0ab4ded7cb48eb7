"""Where a behaviour's errors lie: errors counted by bands of one position measure.

``generalisation`` bands its furniture errors by how far ahead the object begins, ``objects``
its single-object errors by how far aside of the straight path; both count the same way here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["error_bands"]


def error_bands(
    position: np.ndarray,
    predicted: np.ndarray,
    actual: np.ndarray,
    bands: Sequence[tuple[float, float]],
) -> list[dict[str, Any]]:
    """One behaviour's errors per band of ``position``.

    Parameters
    ----------
    position : (n,) float
        The measure banded, metres.
    predicted, actual : (n,) bool
        The prediction and the physics outcome of each scene.
    bands : sequence of (low, high)
        Band ``(low, high)`` holds ``low <= position < high``; a band with ``low == high`` holds
        exactly ``position == low`` (e.g. 0 for an object across the path); ``high`` may be inf.
        A scene counts in the first band that holds it, so ``((0, 0), (0, 0.1))`` puts 0 in
        the first band only.

    Returns
    -------
    list of dict
        Per band: ``from_m``, ``to_m`` (None for inf), ``n``, ``traversable_share`` (None where
        empty), ``errors``, ``false_afforded``, ``false_not_afforded``.
    """
    rows = []
    counted = np.zeros(position.shape, bool)
    for low, high in bands:
        held = position == low if low == high else (position >= low) & (position < high)
        sel = held & ~counted
        counted |= held
        p, a = predicted[sel], actual[sel]
        rows.append(
            {
                "from_m": low,
                "to_m": None if high == float("inf") else high,
                "n": int(sel.sum()),
                "traversable_share": float(a.mean()) if sel.any() else None,
                "errors": int(np.sum(p != a)),
                "false_afforded": int(np.sum(p & ~a)),
                "false_not_afforded": int(np.sum(~p & a)),
            }
        )
    return rows
