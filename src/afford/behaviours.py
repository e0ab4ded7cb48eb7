"""The seven move behaviours as plain data (paper 4.2): shared by the simulator, the dataset and
the learned models, with no MuJoCo import.

Behaviour ``i`` (0..6) first rotates the robot in place by ``(i - 3) * 20`` deg (positive =
left, counter-clockwise) and then drives 0.70 m forward.
"""

from __future__ import annotations

N_BEHAVIOURS = 7
BEHAVIOUR_ANGLES_DEG: tuple[float, ...] = tuple(float((i - 3) * 20) for i in range(N_BEHAVIOURS))
DRIVE_DISTANCE_M = 0.70


def behaviour_name(angle_deg: float) -> str:
    """The name of the behaviour that first turns ``angle_deg`` in place: ``"turn-60"``."""
    return f"turn{angle_deg:+.0f}"


#: ``("turn-60", ..., "turn+0", ..., "turn+60")``: right turns first, as in the image (columns
#: run from the robot's left to its right, so these run right to left across it).
BEHAVIOUR_NAMES: tuple[str, ...] = tuple(behaviour_name(a) for a in BEHAVIOUR_ANGLES_DEG)
