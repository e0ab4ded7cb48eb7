"""Where a behaviour's errors lie: errors counted by bands of one position measure.

``generalisation`` bands its furniture errors by how far ahead the object begins, ``objects``
its single-object errors by how far aside of the straight path; both count the same way here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["band_cell", "band_name", "error_bands"]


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


def band_name(row: Mapping[str, Any], zero: str = "0 m") -> str:
    """A band's column name in a report: ``"0.1-0.2 m"``, ``">= 0.9 m"``, or ``zero`` for a
    band of one value."""
    if row["from_m"] == row["to_m"]:
        return zero
    if row["to_m"] is None:
        return f">= {row['from_m']:g} m"
    return f"{row['from_m']:g}-{row['to_m']:g} m"


def band_cell(row: Mapping[str, Any]) -> str:
    """A band's cell in a report: errors (false afforded / false not afforded) of n, and the
    traversable share there."""
    share = row["traversable_share"]
    shown = "-" if share is None else f"{100 * share:.1f} %"
    return (
        f"{row['errors']} ({row['false_afforded']} / {row['false_not_afforded']}) of {row['n']}, "
        f"{shown}"
    )
