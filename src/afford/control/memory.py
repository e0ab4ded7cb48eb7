"""What the robot felt: the motions that failed from about where it stands.

A failed motion is felt (the wheels turn and the body does not follow, or it tips): that is
the very signal exploration labels with. Perception alone would send a robot whose model calls
an obstacle traversable into it again and again from the same spot, and a robot wedged against
a wall would repeat the same blocked recovery turn for ever. With this memory a controller
takes, near the place where a motion failed, what failed as not afforded, whatever its
perception says:

* a failed **drive** (a behaviour, a heading between two, or a back-off) is remembered by its
  world heading of travel, at the place where it stopped: from within ``radius_m`` of there, a
  motion that would drive along that heading (within ``heading_tolerance_deg``) counts as
  failed. World headings, not behaviour indices: a behaviour that turned before it was blocked
  left the robot facing elsewhere, and the same index then points another way.
* a failed **turn** (a recovery turn in place, or the turn of a behaviour that never got to its
  drive) is remembered by its direction and the world yaw where it was stopped, at the place
  where it stopped: from within ``turn_radius_m`` of there, a turn in the same direction whose
  arc reaches that yaw counts as failed. So the next try turns the other way, or less far, or
  backs off first; ``turn_radius_m`` is smaller than the back-off, so that a turn blocked by a
  corner is tried again once the robot has backed away from it.

* a failed drive also leaves its **contact**: the point just ahead of the robot's front (behind
  its back, backwards) where it stopped, where what stopped it stands. From anywhere within
  ``contact_radius_m`` of that point, a drive whose swept rectangle (the body's width, from the
  centre to the front at the drive's end) covers it counts as failed. So a robot does not push
  into the same jammed thing again from a slightly different place or along a neighbouring
  heading, which the heading alone let it do (most of the learned controllers' repeated
  failures in rooms were such streaks, a ball or a lying cylinder pressed against a wall).

Each failure is forgotten once the robot is farther than its radius from where it stopped (past
the obstacle, the headings mean nothing), a drive's contact once the robot is farther than
``contact_radius_m`` from it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, DRIVE_DISTANCE_M
from afford.control.corridor import BodyShape

__all__ = ["Failure", "FailureMemory", "wrap_deg"]

#: A turn counts as reaching a blocked yaw when its arc ends within this of it (deg): the
#: rotation controller stops a blocked turn a few degrees short of where the contact holds it.
TURN_REACH_TOLERANCE_DEG = 5.0


def wrap_deg(angle: float) -> float:
    """``angle`` (deg) wrapped to [-180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


@dataclasses.dataclass(frozen=True)
class Failure:
    """One failed motion: where it stopped and what it tried.

    Attributes
    ----------
    x_m, y_m : float
        Where the body centre stopped (world frame, m).
    start_yaw_deg, end_yaw_deg : float
        The yaw (deg, world frame) the motion started from and stopped at.
    rotate_deg, drive_m : float
        The motion: turn in place (deg, positive = left), then drive (m; negative backwards,
        0 for a turn in place).
    reason : str
        Why it failed (:data:`afford.sim.execution.REASONS`).
    contact_xy_m : (float, float) or None
        A failed drive's contact (world frame, m): just ahead of the front where it stopped
        (behind the back for a back-off); None for a failed turn.
    """

    x_m: float
    y_m: float
    start_yaw_deg: float
    end_yaw_deg: float
    rotate_deg: float
    drive_m: float
    reason: str = ""
    contact_xy_m: tuple[float, float] | None = None

    @property
    def failed_turning(self) -> bool:
        """Whether it was stopped before its drive began (a turn in place, or a blocked turn)."""
        return self.drive_m == 0 or self.reason == "blocked_rotation"

    @property
    def travel_heading_deg(self) -> float:
        """The world heading it drove along (backwards: the heading behind the robot)."""
        heading = self.start_yaw_deg + self.rotate_deg
        return wrap_deg(heading + (180.0 if self.drive_m < 0 else 0.0))


@dataclasses.dataclass
class FailureMemory:
    """Motions that failed near where the robot stands (see the module).

    Parameters
    ----------
    radius_m : float
        A failed drive is remembered while the robot stays within this distance of where it
        stopped; larger than the recovery's back-off, so that backing away from an obstacle
        does not forget it.
    turn_radius_m : float
        The same for a failed turn; smaller than the back-off, so that backing away from the
        corner that blocked a turn lets the turn be tried again.
    heading_tolerance_deg : float
        A drive counts as failed here if its world heading is within this of a failed one: a
        little over half the 20 deg between behaviours, so that a failed behaviour masks
        itself alone and a failed heading half way between two (the cautious controller's
        +10 deg) masks both neighbours.
    capacity : int
        The most failures kept (the oldest are dropped first).
    contact_radius_m : float
        A failed drive's contact is remembered while the robot stays within this distance of it
        (0: no contacts, the headings alone). A little over a drive's reach (the 0.70 m drive
        and the half body ahead of the centre), so that it masks every drive that could reach
        it from where the robot stands.
    contact_ahead_m : float
        The contact lies this far ahead of the front (m): a drive stops a little short of what
        blocks it.
    body : BodyShape
        The robot's outline (the KURT3D's by default).
    """

    radius_m: float = 0.45
    turn_radius_m: float = 0.15
    heading_tolerance_deg: float = 10.5
    capacity: int = 64
    contact_radius_m: float = 1.0
    contact_ahead_m: float = 0.03
    body: BodyShape = dataclasses.field(default_factory=BodyShape)
    failures: list[Failure] = dataclasses.field(default_factory=list)

    def reset(self) -> None:
        """Forget everything (a new run)."""
        self.failures = []

    def _radius(self, failure: Failure) -> float:
        return self.turn_radius_m if failure.failed_turning else self.radius_m

    def _near_contact(self, failure: Failure, x: float, y: float) -> bool:
        contact = failure.contact_xy_m
        return contact is not None and (
            math.hypot(x - contact[0], y - contact[1]) <= self.contact_radius_m
        )

    def _forget_far(self, x: float, y: float) -> None:
        self.failures = [
            f
            for f in self.failures
            if math.hypot(x - f.x_m, y - f.y_m) <= self._radius(f) or self._near_contact(f, x, y)
        ]

    def _sweeps(self, x: float, y: float, travel_deg: float, drive_m: float, failure: Failure):
        """Whether a drive of ``drive_m`` along ``travel_deg`` from ``(x, y)`` sweeps over
        ``failure``'s contact (the body's rectangle from the centre to the front at the end)."""
        cx, cy = failure.contact_xy_m
        heading = math.radians(travel_deg)
        dx, dy = cx - x, cy - y
        along = dx * math.cos(heading) + dy * math.sin(heading)
        across = -dx * math.sin(heading) + dy * math.cos(heading)
        reach = abs(drive_m) + self.body.length_m / 2 + self.contact_ahead_m
        return 0.0 <= along <= reach and abs(across) <= self.body.width_m / 2

    def record(
        self,
        *,
        start_yaw_deg: float,
        end_pose: Sequence[float],
        rotate_deg: float,
        drive_m: float,
        success: bool,
        reason: str = "",
    ) -> None:
        """Remember a motion that failed, where it stopped; forget what is far from there.

        Parameters
        ----------
        start_yaw_deg : float
            The robot's yaw (deg, world frame) when the motion began.
        end_pose : (x, y, yaw) or the environment's 6-element pose
            Where it stopped (m, m, deg); a 6-element pose is x, y, z, roll, pitch, yaw.
        rotate_deg, drive_m : float
            The motion.
        success : bool
            Successes are not remembered (they only make the memory forget what is far).
        reason : str
            Why it failed (a blocked turn is remembered as a turn even when a drive followed).
        """
        x, y, yaw = _xy_yaw(end_pose)
        self._forget_far(x, y)
        if success:
            return
        failure = Failure(
            x_m=x,
            y_m=y,
            start_yaw_deg=float(start_yaw_deg),
            end_yaw_deg=yaw,
            rotate_deg=float(rotate_deg),
            drive_m=float(drive_m),
            reason=str(reason),
        )
        if not failure.failed_turning and self.contact_radius_m > 0:
            # Where the robot stopped, facing its end yaw: what stopped it is at the front
            # (at the back, backwards), whatever the heading it meant to hold.
            facing = math.radians(yaw + (180.0 if drive_m < 0 else 0.0))
            ahead = self.body.length_m / 2 + self.contact_ahead_m
            contact = (x + ahead * math.cos(facing), y + ahead * math.sin(facing))
            failure = dataclasses.replace(failure, contact_xy_m=contact)
        self.failures.append(failure)
        del self.failures[: -self.capacity]

    def failures_of(
        self, x: float, y: float, yaw_deg: float, motions: Sequence[tuple[float, float]]
    ) -> np.ndarray:
        """How many remembered failures each motion repeats from here.

        Parameters
        ----------
        x, y, yaw_deg : float
            The robot's pose now (m, m, deg; world frame).
        motions : sequence of (rotate_deg, drive_m)
            The motions to judge (turn in place, then drive; negative = backwards).

        Returns
        -------
        ndarray, shape (len(motions),), int
            0 where nothing that failed near here says the motion would fail again.
        """
        self._forget_far(x, y)
        counts = np.zeros(len(motions), dtype=np.int64)
        for k, (rotate, drive) in enumerate(motions):
            for failure in self.failures:
                if failure.failed_turning:
                    near = math.hypot(x - failure.x_m, y - failure.y_m) <= self.turn_radius_m
                    counts[k] += near and _turn_reaches(yaw_deg, rotate, failure)
                elif drive != 0:
                    travel = wrap_deg(yaw_deg + rotate + (180.0 if drive < 0 else 0.0))
                    near = math.hypot(x - failure.x_m, y - failure.y_m) <= self.radius_m
                    gap = abs(wrap_deg(travel - failure.travel_heading_deg))
                    repeats = near and gap <= self.heading_tolerance_deg
                    counts[k] += repeats or (
                        self._near_contact(failure, x, y)
                        and self._sweeps(x, y, travel, drive, failure)
                    )
        return counts

    def failed_here(self, x: float, y: float, yaw_deg: float) -> np.ndarray:
        """(7,) bool: the behaviours that would repeat a motion that failed from about here
        (drive along a failed heading, or turn into a blocked yaw)."""
        behaviours = [(angle, DRIVE_DISTANCE_M) for angle in BEHAVIOUR_ANGLES_DEG]
        return self.failures_of(x, y, yaw_deg, behaviours) > 0


def _turn_reaches(yaw_deg: float, rotate_deg: float, failure: Failure) -> bool:
    """Whether turning by ``rotate_deg`` from ``yaw_deg`` sweeps into the yaw where
    ``failure``'s turn (in the same direction) was stopped."""
    direction = math.copysign(1.0, failure.rotate_deg)
    if rotate_deg == 0 or math.copysign(1.0, rotate_deg) != direction:
        return False
    # How far, in the turn's direction, the blocked yaw lies ahead of the robot's yaw.
    ahead = wrap_deg(direction * (failure.end_yaw_deg - yaw_deg))
    return -TURN_REACH_TOLERANCE_DEG <= ahead <= abs(rotate_deg) + TURN_REACH_TOLERANCE_DEG


def _xy_yaw(pose: Sequence[float]) -> tuple[float, float, float]:
    values = [float(v) for v in pose]
    if len(values) == 6:
        return values[0], values[1], values[5]
    if len(values) == 3:
        return values[0], values[1], values[2]
    raise ValueError(f"a pose is (x, y, yaw) or (x, y, z, roll, pitch, yaw), got {len(values)}")
