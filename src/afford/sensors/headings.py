"""The behaviours' headings drawn in a sensor's data frame: where ``afford live`` puts its
arrows, so that a viewer (RViz, Foxglove) shows them on the sensor's own data.

A behaviour turns the robot in place by its angle (positive left) and drives forward
(:mod:`afford.behaviours`); its arrow runs along that heading on the floor from under the
robot's base origin, ``length_m`` long. The data's frame (a message's ``header.frame_id``) is
the sensor's (REP-103, or a camera's optical frame, z forward, x right, y down); its pose on
the robot is the model sensor's mount in the base frame followed by ``pose``
(``--sensor-pose``, as :mod:`afford.sensors.frames`' :class:`SensorPose`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from afford.sensors.frames import SensorPose

__all__ = ["heading_arrows"]


def heading_arrows(
    rotations_deg: Sequence[float],
    *,
    mount_rotation: np.ndarray,
    mount_translation_m: Sequence[float],
    pose: SensorPose | None = None,
    optical: bool = False,
    length_m: float = 0.7,
    height_m: float = 0.05,
) -> np.ndarray:
    """Each behaviour's arrow (start, end) in the data's frame.

    Parameters
    ----------
    rotations_deg : sequence of float
        The behaviours' turns (positive left, counter-clockwise seen from above).
    mount_rotation : (3, 3) array
        The model sensor's frame to the robot's base frame (x forward, y left, z up).
    mount_translation_m : (3,)
        The model sensor's origin in the base frame (origin on the floor under the chassis
        centre).
    pose : SensorPose, optional
        The data's frame in the model sensor's frame (None: the same frame).
    optical : bool
        The data is in a camera's optical frame (a depth image's ``frame_id``).
    length_m, height_m : float
        The arrows' length, and their height above the floor (a little above it, so that the
        floor's points do not hide them).

    Returns
    -------
    ndarray, shape (n, 2, 3), float64
        Start and end of each behaviour's arrow, metres in the data's frame.
    """
    angles = np.radians(np.asarray(rotations_deg, dtype=np.float64))
    ends = np.stack([length_m * np.cos(angles), length_m * np.sin(angles), np.zeros_like(angles)])
    starts = np.zeros_like(ends)
    base = np.stack([starts.T, ends.T], axis=1) + [0.0, 0.0, height_m]
    rotation = np.asarray(mount_rotation, dtype=np.float64)
    translation = np.asarray(mount_translation_m, dtype=np.float64)
    if pose is not None:
        # The data frame in the base frame: the model sensor's mount after the data's pose.
        translation = rotation @ pose.translation_m + translation
        rotation = rotation @ pose.rotation
    # b = R d + t, so d = R^T (b - t): as rows, (b - t) @ R.
    data = (base - translation) @ rotation
    if optical:
        # REP-103 (x forward, y left, z up) to the optical frame (x right, y down, z forward).
        data = np.stack([-data[..., 1], -data[..., 2], data[..., 0]], axis=-1)
    return data
