"""Critical values along a sweep: where an outcome (or a prediction) turns to "not afforded".

A sweep varies one quantity (a ramp's slope, a gap's width, a box's height) in steps and
records, at each value, whether the behaviour succeeded in the physics and whether the model
predicted it would. The *critical value* is the smallest swept value at which the behaviour
fails (actual) or is predicted to fail (predicted). Outcomes are not always monotone in the
swept value (a ramp the robot fails at 21 deg may be climbed at 22 deg: the contact point
moves), so :func:`critical_value` also returns where the outcome comes back, and the experiments
report those sweeps instead of smoothing them away.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from afford.behaviours import BEHAVIOUR_NAMES

__all__ = [
    "PAPER_READINGS",
    "behaviour_maes",
    "critical_value",
    "mean_absolute_error",
    "reading_maes",
    "relative_error",
    "relative_errors",
    "rows_mae",
]


def critical_value(values: Sequence[float], afforded: Sequence[bool]) -> dict[str, Any]:
    """The smallest of ``values`` (ascending) where ``afforded`` is False, and the recoveries.

    Parameters
    ----------
    values : (n,) float, ascending
        The swept quantity.
    afforded : (n,) bool
        The outcome (or prediction) at each value.

    Returns
    -------
    dict
        ``critical``: the first value with ``afforded`` False (None when it never fails);
        ``monotone``: whether ``afforded`` stays False after the first failure;
        ``recoveries``: the values after the first failure at which ``afforded`` is True again;
        ``last_afforded``: the largest value still afforded (None when none is).
    """
    values = np.asarray(values, dtype=np.float64)
    afforded = np.asarray(afforded, dtype=bool)
    if values.shape != afforded.shape or values.ndim != 1:
        raise ValueError(f"values {values.shape} and afforded {afforded.shape} must be (n,)")
    if values.size > 1 and np.any(np.diff(values) <= 0):
        raise ValueError("values must be strictly ascending")
    fails = np.flatnonzero(~afforded)
    if fails.size == 0:
        last = float(values[-1]) if values.size else None
        return {"critical": None, "monotone": True, "recoveries": [], "last_afforded": last}
    first = int(fails[0])
    after = afforded[first:]
    recoveries = [float(v) for v in values[first:][after]]
    ok = np.flatnonzero(afforded)
    return {
        "critical": float(values[first]),
        "monotone": not recoveries,
        "recoveries": recoveries,
        "last_afforded": float(values[ok[-1]]) if ok.size else None,
    }


def mean_absolute_error(
    pairs: Sequence[tuple[float | None, float | None]],
) -> tuple[float | None, int]:
    """Mean of ``|predicted - actual|`` over the pairs where both are known, and their count."""
    errors = [abs(p - a) for p, a in pairs if p is not None and a is not None]
    if not errors:
        return None, 0
    return float(np.mean(errors)), len(errors)


def rows_mae(rows: Sequence[Mapping[str, Any]], unit: str) -> tuple[float | None, int]:
    """Mean ``|predicted - actual|`` over the rows where both critical values are known."""
    return mean_absolute_error([(r[f"predicted_{unit}"], r[f"actual_{unit}"]) for r in rows])


#: The paper's Tables 1 and 2 have three behaviours (``↑``, ``↗``, ``↘``) and the text does not
#: say which turns the slanted arrows are; ``↑`` is the forward drive. Each reading of the
#: arrows picks three of our seven (by index into ``BEHAVIOUR_NAMES``), and the MAE over each is
#: reported, so the paper's three-behaviour MAE is set beside ours over the same count of
#: behaviours, whichever turns the paper meant.
PAPER_READINGS: dict[str, tuple[int, int, int]] = {
    "turn-20, turn+0, turn+20": (2, 3, 4),
    "turn-40, turn+0, turn+40": (1, 3, 5),
    "turn-60, turn+0, turn+60": (0, 3, 6),
}


def relative_error(
    rows: Sequence[Mapping[str, Any]], unit: str, indices: Sequence[int] | None = None
) -> tuple[float | None, int]:
    """Mean ``|predicted - actual| / actual`` over the rows (of the behaviours ``indices``, all
    when None) where both critical values are known (and the actual is not zero), and their
    count.

    Sets tables of bodies whose critical values differ side by side: afford's robot climbs
    ramps about twice as steep as the paper's (the reports' head-on line), so an error in
    degrees is not the same agreement on both.
    """
    chosen = [r for r in rows if indices is None or r["behaviour_index"] in indices]
    errors = [
        abs(r[f"predicted_{unit}"] - r[f"actual_{unit}"]) / r[f"actual_{unit}"]
        for r in chosen
        if r[f"predicted_{unit}"] is not None and r[f"actual_{unit}"]
    ]
    if not errors:
        return None, 0
    return float(np.mean(errors)), len(errors)


def behaviour_maes(rows: Sequence[Mapping[str, Any]], unit: str) -> dict[str, dict[str, Any]]:
    """Per behaviour (by name, in ``BEHAVIOUR_NAMES`` order): ``mae`` and ``cells``, the MAE
    over that behaviour's orientations with both critical values known, and their count."""
    out: dict[str, dict[str, Any]] = {}
    for index, name in enumerate(BEHAVIOUR_NAMES):
        mae, cells = rows_mae([r for r in rows if r["behaviour_index"] == index], unit)
        out[name] = {"mae": mae, "cells": cells}
    return out


def reading_maes(rows: Sequence[Mapping[str, Any]], unit: str) -> dict[str, dict[str, Any]]:
    """Per reading of the paper's three arrows (:data:`PAPER_READINGS`): ``mae`` and
    ``cells`` over the rows of those three behaviours."""
    out: dict[str, dict[str, Any]] = {}
    for reading, indices in PAPER_READINGS.items():
        mae, cells = rows_mae([r for r in rows if r["behaviour_index"] in indices], unit)
        out[reading] = {"mae": mae, "cells": cells}
    return out


def relative_errors(rows: Sequence[Mapping[str, Any]], unit: str) -> dict[str, dict[str, Any]]:
    """:func:`relative_error` over all seven behaviours (``"all seven"``) and over each reading
    of the paper's three arrows (:data:`PAPER_READINGS`): ``error`` (a fraction) and
    ``cells``."""
    out: dict[str, dict[str, Any]] = {}
    for label, indices in (("all seven", None), *PAPER_READINGS.items()):
        error, cells = relative_error(rows, unit, indices)
        out[label] = {"error": error, "cells": cells}
    return out
