"""The controller of the move behaviours (rotate in place, then drive straight) for a skid-steer
robot: wheel-speed commands and the decisions to stop, from measured numbers only.

Nothing here knows a simulator: the caller measures (yaw, body position, tilt, wheel travel),
calls these functions each control tick and sends the returned rim speeds to the wheels, in
the simulator (:mod:`afford.sim.execution`) as on a robot.

Skid steering turns at only about a third of the ideal rate (the wheels slip sideways), so the
rotation is closed on the measured yaw, not on the encoders; the drive measures its distance
with the encoders and holds the heading on the measured yaw.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from afford.control.attitude import wrap_deg

__all__ = [
    "DRIVE_SLOWDOWN_M",
    "HEADING_GAIN_M_S_PER_DEG",
    "MAX_HEADING_CORRECTION_M_S",
    "MIN_DRIVE_FRACTION",
    "MIN_TURN_FRACTION",
    "TURN_SLOWDOWN_DEG",
    "MotionMonitor",
    "drive_speeds",
    "rotate_speeds",
    "skid_odometry",
]

#: Within this of its target (deg) the turn slows down in proportion, so it does not overshoot...
TURN_SLOWDOWN_DEG = 15.0
#: ...but to no less than this fraction of the turn speed (the wheels must still overcome slip).
MIN_TURN_FRACTION = 0.25
#: Rim-speed difference per degree of heading error while driving (m/s per deg)...
HEADING_GAIN_M_S_PER_DEG = 0.02
#: ...clipped to this (m/s).
MAX_HEADING_CORRECTION_M_S = 0.15
#: Within this of the drive's end (m) the robot slows down in proportion...
DRIVE_SLOWDOWN_M = 0.1
#: ...to no less than this fraction of the drive speed.
MIN_DRIVE_FRACTION = 0.3


def rotate_speeds(error_deg: float, turn_speed_m_s: float) -> tuple[float, float]:
    """Left and right rim speeds (m/s) that turn in place towards a yaw ``error_deg`` away
    (positive = left, counter-clockwise)."""
    speed = turn_speed_m_s * max(MIN_TURN_FRACTION, min(1.0, abs(error_deg) / TURN_SLOWDOWN_DEG))
    speed = math.copysign(speed, error_deg)
    return -speed, speed


def drive_speeds(
    remaining_m: float, heading_error_deg: float, drive_speed_m_s: float
) -> tuple[float, float]:
    """Left and right rim speeds (m/s) that drive forward ``remaining_m`` more, steering
    against ``heading_error_deg`` (target minus measured yaw, positive = turn left)."""
    correction = max(
        -MAX_HEADING_CORRECTION_M_S,
        min(MAX_HEADING_CORRECTION_M_S, HEADING_GAIN_M_S_PER_DEG * heading_error_deg),
    )
    speed = drive_speed_m_s * max(MIN_DRIVE_FRACTION, min(1.0, remaining_m / DRIVE_SLOWDOWN_M))
    return speed - correction, speed + correction


def skid_odometry(wheel_travel_m: Sequence[float], track_m: float) -> tuple[float, float]:
    """Forward distance (m) and yaw change (deg) of the ideal skid-steer model.

    Parameters
    ----------
    wheel_travel_m : sequence of 6 float
        Rim travel of each wheel since the start (angle change x radius), the three left
        wheels first.
    track_m : float
        Distance between the left and right wheels.
    """
    left = (wheel_travel_m[0] + wheel_travel_m[1] + wheel_travel_m[2]) / 3
    right = (wheel_travel_m[3] + wheel_travel_m[4] + wheel_travel_m[5]) / 3
    return (left + right) / 2, math.degrees((right - left) / track_m)


class MotionMonitor:
    """The measured motion over one behaviour, and whether its outcome is already certain.

    Fed one measurement per control tick (:meth:`tick`), it keeps the trajectory, the yaw
    turned since the start (unwrapped), the largest tilt and the largest drop below the start
    height, and decides when the robot is stuck, has tipped over or has fallen.

    Parameters
    ----------
    x_m, y_m, z_m, yaw_deg : float
        The start: body position (m) and yaw (deg).
    stuck_window : int
        Ticks over which no motion means stuck.
    stuck_distance_m, stuck_angle_deg : float
        Stuck: moved less than this and turned less than this over the window.
    max_tilt_deg : float
        Tipped: a tilt beyond this at any tick.
    max_drop_m : float
        Fallen: sunk more than this below the start height at any tick.
    """

    def __init__(
        self,
        x_m: float,
        y_m: float,
        z_m: float,
        yaw_deg: float,
        *,
        stuck_window: int,
        stuck_distance_m: float,
        stuck_angle_deg: float,
        max_tilt_deg: float,
        max_drop_m: float,
    ) -> None:
        self.start_yaw_deg = yaw_deg
        self.start_z_m = z_m
        #: (x, y, yaw) at the start and at every tick.
        self.trajectory: list[tuple[float, float, float]] = [(x_m, y_m, yaw_deg)]
        self.unwrapped_yaw_deg = yaw_deg
        self.max_tilt_deg = 0.0
        self.max_drop_m = 0.0
        self.stuck_window = stuck_window
        self.stuck_distance_m = stuck_distance_m
        self.stuck_angle_deg = stuck_angle_deg
        self.tipped_deg = max_tilt_deg
        self.fallen_m = max_drop_m
        self._last_yaw = yaw_deg

    def tick(self, x_m: float, y_m: float, z_m: float, yaw_deg: float, tilt_deg: float) -> None:
        """Record one measurement: body position (m), yaw (deg), tilt from vertical (deg)."""
        self.unwrapped_yaw_deg += wrap_deg(yaw_deg - self._last_yaw)
        self._last_yaw = yaw_deg
        if tilt_deg > self.max_tilt_deg:
            self.max_tilt_deg = tilt_deg
        drop = self.start_z_m - z_m
        if drop > self.max_drop_m:
            self.max_drop_m = drop
        self.trajectory.append((x_m, y_m, yaw_deg))

    def yaw_change(self) -> float:
        """Yaw turned since the start (deg, unwrapped: a full turn reads 360)."""
        return self.unwrapped_yaw_deg - self.start_yaw_deg

    def stuck(self, since: int) -> bool:
        """No motion over the last window, counting only ticks since trajectory index
        ``since`` (the start of the current phase)."""
        if len(self.trajectory) - since <= self.stuck_window:
            return False
        now, then = self.trajectory[-1], self.trajectory[-1 - self.stuck_window]
        moved = math.hypot(now[0] - then[0], now[1] - then[1])
        turned = abs(wrap_deg(now[2] - then[2]))
        return moved < self.stuck_distance_m and turned < self.stuck_angle_deg

    def fallen(self) -> str | None:
        """``"tipped"``, ``"fell"``, or None while neither happened."""
        if self.max_tilt_deg > self.tipped_deg:
            return "tipped"
        if self.max_drop_m > self.fallen_m:
            return "fell"
        return None
