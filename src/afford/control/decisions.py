"""What a navigation controller sees and what it decides: plain data, checked on construction.

:class:`Observation` (the scan, the model's predictions, what the robot felt, the goal) goes
into a controller of :mod:`afford.control.policies`; a :class:`Decision` (turn, then drive)
comes out. Both are frozen and hold read-only arrays or tuples, so that a decision is plain,
comparable data, on a real robot as in the simulation.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, DRIVE_DISTANCE_M, N_BEHAVIOURS
from afford.control.recovery import N_ESCAPES
from afford.errors import InputError

__all__ = [
    "DECISION_KINDS",
    "Decision",
    "Observation",
    "afforded_runs",
    "behaviour_decision",
    "recovery_decision",
]

#: What a decision is: one of the seven behaviours, a heading between two of them (rotate,
#: then drive the behaviours' distance), or a recovery (a turn in place, or the back-off).
DECISION_KINDS = ("behaviour", "heading", "recovery")


def _is_real(value: Any) -> bool:
    return (
        isinstance(value, int | float | np.integer | np.floating)
        and not isinstance(value, bool)
        and math.isfinite(value)
    )


def _flags(value: Any, field: str) -> np.ndarray | None:
    """``value`` as a read-only (7,) bool array: booleans, or numbers that are 0 or 1."""
    if value is None:
        return None
    array = np.asarray(value)
    numeric = np.issubdtype(array.dtype, np.number) and bool(np.isin(array, (0, 1)).all())
    if array.shape != (N_BEHAVIOURS,) or not (array.dtype == bool or numeric):
        raise InputError(field, value, f"must be {N_BEHAVIOURS} booleans")
    flags = array.astype(bool)
    flags.setflags(write=False)
    return flags


@dataclasses.dataclass(frozen=True, kw_only=True)
class Observation:
    """What a controller sees at one step (any field may be absent: ``None``).

    A plain frozen dataclass (not a validated :func:`afford.validation.frozen` one): it holds
    arrays, built once a step; its fields are checked and stored as read-only copies here.

    Parameters
    ----------
    range_image : ndarray, shape (360, 360) float32, or None
        The scan (metres; ``max_range_m`` = no return), read by ``avoid``.
    afforded : ndarray, shape (7,), bool, or None
        The model's predictions, behaviour 0 (turn -60) to 6 (turn +60); read by
        ``aggressive`` and ``cautious``.
    margins : ndarray, shape (7,), float, or None
        The model's margins (positive = afforded), for the records; no controller reads them.
    truly_afforded : ndarray, shape (7,), bool, or None
        Whether each behaviour, tried in physics from the current state, succeeds; read by
        ``oracle`` only.
    failed_here : ndarray, shape (7,), bool, or None
        The behaviours that would repeat a motion that already failed from about here
        (:class:`afford.control.memory.FailureMemory`): every controller but ``random`` takes
        them as not afforded, whatever it perceives.
    escape_failures : ndarray, shape (N_ESCAPES,), int, or None
        How many remembered failures each recovery escape would repeat from here
        (:func:`afford.control.recovery.escape_motions`, in that order); None: none known.
    escape_blocked : ndarray, shape (N_ESCAPES,), bool, or None
        The escapes whose sweep meets an obstacle the recent scans saw
        (:class:`afford.control.surroundings.Surroundings`); None: not known.
    after_failed_drive : bool
        The last motion was a drive that failed (the robot stands against what stopped it):
        the recovery backs off first.
    goal_bearing_deg : float or None
        The goal's bearing from the robot (deg, body frame, positive = left, in [-180, 180]);
        None: no goal.
    goal_distance_m : float or None
        The goal's distance from the body centre (m); given exactly when the bearing is.
    """

    range_image: np.ndarray | None = None
    afforded: np.ndarray | None = None
    margins: np.ndarray | None = None
    truly_afforded: np.ndarray | None = None
    failed_here: np.ndarray | None = None
    escape_failures: np.ndarray | None = None
    escape_blocked: np.ndarray | None = None
    after_failed_drive: bool = False
    goal_bearing_deg: float | None = None
    goal_distance_m: float | None = None

    def __post_init__(self) -> None:
        if self.range_image is not None:
            image = np.array(self.range_image, dtype=np.float32)
            if image.ndim != 2:
                raise InputError(
                    "observation.range_image", image.shape, "must be a 2-D range image"
                )
            image.setflags(write=False)
            object.__setattr__(self, "range_image", image)
        for name in ("afforded", "truly_afforded", "failed_here"):
            object.__setattr__(self, name, _flags(getattr(self, name), f"observation.{name}"))
        if self.margins is not None:
            margins = np.array(self.margins, dtype=np.float64)
            if margins.shape != (N_BEHAVIOURS,) or not np.isfinite(margins).all():
                raise InputError(
                    "observation.margins", self.margins, f"must be {N_BEHAVIOURS} finite numbers"
                )
            margins.setflags(write=False)
            object.__setattr__(self, "margins", margins)
        for name, valid, what in (
            (
                "escape_failures",
                lambda a: np.issubdtype(a.dtype, np.integer) and not (a < 0).any(),
                "counts >= 0",
            ),
            ("escape_blocked", lambda a: a.dtype == bool, "booleans"),
        ):
            value = getattr(self, name)
            if value is not None:
                array = np.array(value)
                if array.shape != (N_ESCAPES,) or not valid(array):
                    raise InputError(f"observation.{name}", value, f"must be {N_ESCAPES} {what}")
                array.setflags(write=False)
                object.__setattr__(self, name, array)
        object.__setattr__(self, "after_failed_drive", bool(self.after_failed_drive))
        if (self.goal_bearing_deg is None) != (self.goal_distance_m is None):
            raise InputError(
                "observation.goal_bearing_deg",
                self.goal_bearing_deg,
                "is given exactly when goal_distance_m is",
            )
        if self.goal_bearing_deg is not None:
            bearing, distance = self.goal_bearing_deg, self.goal_distance_m
            if not (_is_real(bearing) and -180.0 <= bearing <= 180.0):
                raise InputError(
                    "observation.goal_bearing_deg", bearing, "must be a number in [-180, 180]"
                )
            if not (_is_real(distance) and distance >= 0):
                raise InputError("observation.goal_distance_m", distance, "must be >= 0")
            object.__setattr__(self, "goal_bearing_deg", float(bearing))
            object.__setattr__(self, "goal_distance_m", float(distance))


@dataclasses.dataclass(frozen=True, kw_only=True)
class Decision:
    """What a controller decided: turn in place by ``rotate_deg``, then drive ``drive_m``.

    Parameters
    ----------
    rotate_deg : float
        Turn in place about the body centre (deg, positive = left), relative to the current
        heading.
    drive_m : float
        Straight drive after the turn (m): the behaviours' 0.70; 0 for a recovery turn, negative
        for the recovery's back-off.
    behaviour : int or None
        The behaviour index (0..6) when the decision is exactly one of the seven, else None.
    kind : {"behaviour", "heading", "recovery"}
        One of the seven behaviours; a heading between behaviours (the cautious controller's
        average of an even run, e.g. +10 deg); a recovery (a turn in place, or the back-off).
    considered : tuple of 7 bool
        What the controller took as afforded (for the records): the predictions, the oracle's
        physics, the avoider's unblocked corridors, all True for ``random``. Any 7 booleans
        (an array too) are accepted and stored as a tuple, so that a decision is plain,
        comparable, hashable data.
    group : tuple of int
        The behaviours the decision stands for: ``(behaviour,)``, the cautious controller's
        run (``(3, 4)`` for +10 deg), or ``()`` for the recovery.
    """

    rotate_deg: float
    drive_m: float
    behaviour: int | None
    kind: str
    considered: tuple[bool, ...]
    group: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in DECISION_KINDS:
            raise InputError("decision.kind", self.kind, f"must be one of {DECISION_KINDS}")
        motion = (self.rotate_deg, self.drive_m)
        if not all(
            isinstance(v, int | float | np.number) and not isinstance(v, bool) and math.isfinite(v)
            for v in motion
        ):
            raise InputError("decision", motion, "rotate_deg and drive_m must be finite numbers")
        object.__setattr__(self, "rotate_deg", float(self.rotate_deg))
        object.__setattr__(self, "drive_m", float(self.drive_m))
        if (self.behaviour is None) == (self.kind == "behaviour"):
            raise InputError(
                "decision.behaviour", self.behaviour, "is set exactly when kind is 'behaviour'"
            )
        if self.behaviour is not None and (
            isinstance(self.behaviour, bool) or self.behaviour not in range(N_BEHAVIOURS)
        ):
            raise InputError("decision.behaviour", self.behaviour, "must be 0..6 or None")
        if self.behaviour is not None:
            object.__setattr__(self, "behaviour", int(self.behaviour))
        considered = _flags(self.considered, "decision.considered")
        object.__setattr__(self, "considered", tuple(bool(f) for f in considered))
        object.__setattr__(self, "group", tuple(int(i) for i in self.group))


def behaviour_decision(index: int, considered: np.ndarray) -> Decision:
    """Execute behaviour ``index`` as it is: its turn, then the drive."""
    return Decision(
        rotate_deg=BEHAVIOUR_ANGLES_DEG[index],
        drive_m=DRIVE_DISTANCE_M,
        behaviour=int(index),
        kind="behaviour",
        considered=considered,
        group=(int(index),),
    )


def recovery_decision(
    rotate_deg: float, considered: np.ndarray, *, drive_m: float = 0.0
) -> Decision:
    """A recovery: turn in place by ``rotate_deg`` (and drive ``drive_m``: the back-off is
    ``(0, -backoff_m)``)."""
    return Decision(
        rotate_deg=float(rotate_deg),
        drive_m=float(drive_m),
        behaviour=None,
        kind="recovery",
        considered=considered,
    )


def afforded_runs(afforded: np.ndarray) -> list[tuple[int, ...]]:
    """Maximal runs of adjacent afforded behaviours, in index order.

    ``[F, T, F, T, T, T, F]`` -> ``[(1,), (3, 4, 5)]``.
    """
    runs: list[tuple[int, ...]] = []
    current: list[int] = []
    for index, flag in enumerate(afforded):
        if flag:
            current.append(index)
        elif current:
            runs.append(tuple(current))
            current = []
    if current:
        runs.append(tuple(current))
    return runs
