"""Recovery: what a controller does when nothing usable is afforded, without repeating itself.

The paper's robot, when no behaviour is afforded, turns; it says no more. A robot that always
makes the same recovery turn wedges: against a wall the same 140 deg turn is blocked by the
same corner at every step (measured in office rooms: 108 of one run's 114 collisions). So the
recovery is a short list of *escapes*, tried in order, skipping those that the failure memory
(:mod:`afford.control.memory`) says already failed from about here:

1. the recovery turn ``recovery_deg`` (140 deg left by default: why 140, docs/navigation.md),
2. the same turn the other way,
3. 100 deg, then 60 deg, each left then right (a shorter turn sweeps less with the rear corners),
4. a straight back-off of ``backoff_m`` (0.25 m; beyond the paper: none of its behaviours
   drives backwards, and the scanner sees nothing behind, so the back-off is short and only a
   recovery may use it),
5. a creep of the same length straight ahead: a robot with a wall at its back (0.27 m from
   it, measured) can neither turn nor back off until it has moved away from it, and a lone
   afforded forward is what the cautious architecture refuses; the creep is a third of a
   behaviour's drive, into what the scan sees ahead.

When the motion that just failed was a drive (the robot stands against what stopped it), the
back-off comes first: a turn in contact with an obstacle is the one most likely to be blocked.
Among escapes that failed as often, those whose sweep meets nothing the recent scans saw
(:mod:`afford.control.surroundings`: what now stands beside or behind the robot was ahead of it
a few steps ago) come before those that would sweep a seen obstacle.
When every escape already failed from here, the one that failed the fewest times is taken (the
earliest in the order among equals): the robot never repeats a failure while something it has
not tried remains.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from afford.errors import InputError

__all__ = [
    "BACKOFF_M",
    "ESCAPE_TURNS_DEG",
    "N_ESCAPES",
    "check_backoff",
    "choose_escape",
    "escape_motions",
]

#: The back-off's distance (m, driven backwards): about a third of the robot's length, enough to
#: take its corners off what blocked it, small beside the 0.70 m the behaviours drive.
BACKOFF_M = 0.25
#: The further turns in place tried after the recovery turn and its mirror (deg; each is tried
#: in the recovery turn's direction first).
ESCAPE_TURNS_DEG = (100.0, 60.0)
#: How many escapes there are: the recovery turn, its mirror, the further turns both ways, the
#: back-off and the creep ahead.
N_ESCAPES = 2 + 2 * len(ESCAPE_TURNS_DEG) + 2


def check_backoff(backoff_m: float) -> float:
    """``backoff_m`` checked: a number of metres in (0, 0.5]."""
    if (
        isinstance(backoff_m, bool)
        or not isinstance(backoff_m, int | float | np.integer | np.floating)
        or not math.isfinite(backoff_m)
        or not 0 < backoff_m <= 0.5
    ):
        raise InputError("backoff_m", backoff_m, "must be a distance in (0, 0.5] m")
    return float(backoff_m)


def escape_motions(
    recovery_deg: float, backoff_m: float = BACKOFF_M
) -> tuple[tuple[float, float], ...]:
    """The escapes as ``(rotate_deg, drive_m)``, in the order they are tried (see the module).

    Parameters
    ----------
    recovery_deg : float
        The recovery turn (deg, positive = left).
    backoff_m : float
        The back-off's distance (m); the last escape drives ``-backoff_m``.

    Returns
    -------
    tuple of :data:`N_ESCAPES` pairs
        The recovery turn, its mirror, each further turn in the recovery's direction then the
        other, the back-off ``(0.0, -backoff_m)`` and the creep ``(0.0, backoff_m)``.
    """
    side = math.copysign(1.0, recovery_deg)
    turns = [float(recovery_deg), -float(recovery_deg)]
    for angle in ESCAPE_TURNS_DEG:
        turns += [side * angle, -side * angle]
    return (*((turn, 0.0) for turn in turns), (0.0, -float(backoff_m)), (0.0, float(backoff_m)))


def choose_escape(
    failures: Sequence[int] | None,
    *,
    after_failed_drive: bool,
    blocked: Sequence[bool] | None = None,
) -> int:
    """The index of the escape to try (into :func:`escape_motions`).

    Parameters
    ----------
    failures : sequence of :data:`N_ESCAPES` int, or None
        How many remembered failures each escape would repeat from here
        (:meth:`afford.control.memory.FailureMemory.failures_of`); None: nothing remembered.
    after_failed_drive : bool
        The last motion was a drive that failed: the back-off comes first.
    blocked : sequence of :data:`N_ESCAPES` bool, or None
        Escapes whose sweep meets something the recent scans saw
        (:meth:`afford.control.surroundings.Surroundings.blocked`): among escapes that failed
        as often, the clear ones come first.
    """
    order = list(range(N_ESCAPES))
    if after_failed_drive:
        backoff = N_ESCAPES - 2
        order = [backoff, *(k for k in order if k != backoff)]
    counts = np.zeros(N_ESCAPES, dtype=np.int64) if failures is None else np.asarray(failures)
    seen = np.zeros(N_ESCAPES, dtype=bool) if blocked is None else np.asarray(blocked, dtype=bool)
    # min() keeps the first of equals: the earliest in the order among the least failed, clear
    # ones before those that would sweep a seen obstacle.
    return min(order, key=lambda k: (int(counts[k]), bool(seen[k])))
