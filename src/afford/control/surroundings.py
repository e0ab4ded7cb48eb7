"""What the robot saw around itself: obstacle returns of its recent scans, kept in the world
frame, so that a recovery turn can be checked against what now stands beside or behind it.

The scanner sees only the half space ahead, but a turn in place sweeps the robot's rear
corners through the half behind, where a recovery turn is most often blocked (measured in
office rooms: most failed recoveries were the first 140 deg turn, its rear corner meeting a
wall or a chair the robot had driven past). What stands behind the robot now was ahead of it a
few steps ago: the returns of the last scans, placed by the poses they were taken from
(odometry on a real robot), show it. Only returns near the robot are kept: a turn's sweep
reaches no farther than the footprint's corners, the back-off no farther than its length.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from afford.control.corridor import (
    BodyShape,
    CorridorConfig,
    in_drive_corridor,
    obstacle_points,
    swept_by_rotation,
)
from afford.geometry import ScannerSpec

__all__ = ["Surroundings"]


@dataclasses.dataclass
class Surroundings:
    """Obstacle returns (world x, y) of the last ``scans`` scans within ``keep_m`` of the robot.

    Parameters
    ----------
    scans : int
        How many recent scans' returns are kept.
    keep_m : float
        Returns farther than this from where the scan was taken (m) are not kept: the robot
        drives up to 0.70 m a step, so a wall seen 2 m away a few steps ago may be beside it
        now.
    reach_m : float
        Returns farther than this from the robot now (m) cannot meet any escape's sweep (the
        back-off's far corners lie 0.6 m from the centre).
    cell_m : float
        Kept returns are thinned to one per square of this side (m): a wall seen by a few
        hundred thousand pixels over eight scans is the same wall at 2 cm.
    scanner, body, corridor
        The scanner, the robot's outline and the thresholds of
        :func:`afford.control.corridor.obstacle_points`: the avoider's heights, with no
        margin, not its 0.05 m: a turn in place has no 0.70 m drive's lateral error to allow
        for. Measured in office rooms, a robot driving along a wall stands 0.27-0.30 m from
        it, and turns there that a grown footprint (corner radius 0.31 m with a 0.03 m
        margin) calls blocked succeed in physics: with any margin every escape of a robot by
        a wall counts as blocked, and the check tells them apart no more.
    """

    scans: int = 8
    keep_m: float = 2.5
    reach_m: float = 1.0
    scanner: ScannerSpec = dataclasses.field(default_factory=ScannerSpec)
    body: BodyShape = dataclasses.field(default_factory=BodyShape)
    cell_m: float = 0.02
    corridor: CorridorConfig = dataclasses.field(
        default_factory=lambda: CorridorConfig(margin_m=0.0)
    )
    seen: list[np.ndarray] = dataclasses.field(default_factory=list)

    def reset(self) -> None:
        """Forget everything (a new run)."""
        self.seen = []

    def add(self, range_image: np.ndarray, x: float, y: float, yaw_deg: float) -> None:
        """Keep the near obstacle returns of a scan taken from pose (x, y, yaw) (m, m, deg)."""
        # Returns beyond keep_m (most of a room's) made "no return" first: the points of only
        # the near ones are computed (the scan origin lies 0.14 m ahead of the body centre).
        image = np.asarray(range_image)
        near = np.where(image <= self.keep_m, image, np.float32(self.scanner.max_range_m))
        points = obstacle_points(
            near.astype(image.dtype, copy=False),
            scanner=self.scanner,
            body=self.body,
            corridor=self.corridor,
        )[:, :2]
        points = points[np.hypot(points[:, 0], points[:, 1]) <= self.keep_m]
        cos, sin = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
        world = np.column_stack(
            [
                x + cos * points[:, 0] - sin * points[:, 1],
                y + sin * points[:, 0] + cos * points[:, 1],
            ]
        )
        # One return per cell_m square (the first of each, in image order), found by one
        # integer key per square: np.unique on rows of two columns is several times slower.
        cells = np.floor(world / self.cell_m).astype(np.int64)
        _, first = np.unique(cells[:, 0] * (1 << 32) + cells[:, 1], return_index=True)
        self.seen.append(world[np.sort(first)])
        del self.seen[: -self.scans]

    def blocked(
        self, x: float, y: float, yaw_deg: float, motions: Sequence[tuple[float, float]]
    ) -> np.ndarray:
        """Which motions would sweep a kept return from pose (x, y, yaw).

        Parameters
        ----------
        motions : sequence of (rotate_deg, drive_m)
            Turns in place (drive 0) are checked by the area their footprint sweeps; a straight
            drive (the back-off, the creep) by the rectangle it drives through, behind or
            ahead of the robot.

        Returns
        -------
        ndarray, shape (len(motions),), bool
        """
        out = np.zeros(len(motions), dtype=bool)
        if not self.seen:
            return out
        world = np.concatenate(self.seen)
        cos, sin = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
        dx, dy = world[:, 0] - x, world[:, 1] - y
        local = np.column_stack([cos * dx + sin * dy, -sin * dx + cos * dy])
        local = local[np.hypot(local[:, 0], local[:, 1]) <= self.reach_m]
        # What lies where the robot stands now is not there any more: an object it pushed, or
        # a stale return; counting it would block every escape.
        under = (np.abs(local[:, 0]) <= self.body.length_m / 2) & (
            np.abs(local[:, 1]) <= self.body.width_m / 2
        )
        local = local[~under]
        if not len(local):
            return out
        for k, (rotate, drive) in enumerate(motions):
            if drive == 0:
                swept = swept_by_rotation(local, rotate, body=self.body, corridor=self.corridor)
            else:
                # A straight drive (the back-off behind, the creep ahead): the rectangle the
                # footprint drives through.
                along = dataclasses.replace(self.corridor, drive_m=abs(drive))
                heading = rotate + (180.0 if drive < 0 else 0.0)
                swept = in_drive_corridor(local, heading, body=self.body, corridor=along)
            out[k] = bool(swept.any())
        return out
