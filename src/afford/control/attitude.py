"""Angles from what an attitude sensor (a gyro, an IMU, the simulator) measures: plain floats."""

from __future__ import annotations

import math

__all__ = ["quat_yaw_deg", "tilt_from_up_z_deg", "wrap_deg"]


def wrap_deg(angle: float) -> float:
    """``angle`` (deg) wrapped into [-180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


def quat_yaw_deg(w: float, x: float, y: float, z: float) -> float:
    """Yaw (deg) of the unit quaternion ``(w, x, y, z)`` (z-y-x Euler angles)."""
    return math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def tilt_from_up_z_deg(up_z: float) -> float:
    """Angle (deg) between a body's up axis and the vertical, from the axis' world z."""
    return math.degrees(math.acos(max(-1.0, min(1.0, up_z))))
