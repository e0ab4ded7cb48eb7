"""What the robot felt: the headings in which a motion failed from about where it stands.

A failed behaviour is felt (the wheels turn and the body does not follow, or it tips): that is
the very signal exploration labels with. Perception alone would send a robot whose model calls
an obstacle traversable into it again and again from the same spot; with this memory a
controller takes, near the place where a motion failed, the headings that failed as not
afforded, whatever its perception says. The memory holds world headings, not behaviour indices:
a behaviour that turned before it was blocked left the robot facing elsewhere, and the same
index then points another way. The place is where the failed motion stopped (where the robot
felt the obstacle); moving away from it forgets it.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from afford.behaviours import BEHAVIOUR_ANGLES_DEG, N_BEHAVIOURS

__all__ = ["FailureMemory"]


def _wrap_deg(angle: float) -> float:
    return (angle + 180.0) % 360.0 - 180.0


@dataclasses.dataclass
class FailureMemory:
    """Headings (world frame) whose motion failed near one place.

    Parameters
    ----------
    radius_m : float
        The memory holds while the robot stays within this distance of where the first
        remembered failure stopped; beyond it, it is cleared.
    heading_tolerance_deg : float
        A behaviour counts as failed here if its world heading is within this of a failed one:
        a little over half the 20 deg between behaviours, so that a failed behaviour masks
        itself alone and a failed heading half way between two (the cautious controller's
        +10 deg) masks both neighbours.
    """

    radius_m: float = 0.25
    heading_tolerance_deg: float = 10.5
    place: tuple[float, float] | None = None
    headings_deg: list[float] = dataclasses.field(default_factory=list)

    def reset(self) -> None:
        """Forget everything (a new run)."""
        self.place = None
        self.headings_deg = []

    def _forget_if_moved(self, x: float, y: float) -> None:
        if self.place is not None and math.hypot(x - self.place[0], y - self.place[1]) > (
            self.radius_m
        ):
            self.reset()

    def record(self, x: float, y: float, heading_deg: float, drive_m: float, success: bool) -> None:
        """Remember a motion that headed ``heading_deg`` (world frame) and stopped at (x, y), if
        it failed while driving forward (a failed turn in place has no heading to avoid)."""
        self._forget_if_moved(x, y)
        if success or drive_m <= 0:
            return
        if self.place is None:
            self.place = (float(x), float(y))
        self.headings_deg.append(_wrap_deg(heading_deg))

    def failed_here(self, x: float, y: float, yaw_deg: float) -> np.ndarray:
        """(7,) bool: the behaviours that would head where a motion failed from here."""
        self._forget_if_moved(x, y)
        failed = np.zeros(N_BEHAVIOURS, dtype=bool)
        for i, angle in enumerate(BEHAVIOUR_ANGLES_DEG):
            heading = _wrap_deg(yaw_deg + angle)
            failed[i] = any(
                abs(_wrap_deg(heading - h)) <= self.heading_tolerance_deg for h in self.headings_deg
            )
        return failed
