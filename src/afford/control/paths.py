"""Shortest collision-free paths on an occupancy grid: the reference of the goal runs' SPL.

SPL (success weighted by path length, Anderson et al. 2018, "On Evaluation of Embodied
Navigation Agents") divides the shortest path to the goal by the path the robot drove. Here
the shortest path is the geodesic distance, on a grid of ``cell_m`` cells, from the robot's
start to the nearest cell within the goal's radius, among the cells where the robot's body
fits: cells farther than ``clearance_m`` (the robot's half width) from every occupied cell.
The half width, not the half diagonal: a robot that drives along its path passes wherever its
width fits, so the reference is the shortest path any pose sequence could take, a lower bound
(SPL <= 1), as SPL asks.

No simulator here: the occupied cells come from :func:`afford.sim.occupancy.static_occupancy`
(or from a real map).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

__all__ = [
    "MOVES",
    "OccupancyGrid",
    "free_space",
    "goal_path_m",
    "path_lengths_m",
    "shortest_path_m",
]

#: The grid's moves (row, column offsets; the other half by symmetry, the graph is undirected)
#: and the cells each passes through. 16 directions, not 8: an 8-connected path is up to 8 %
#: longer than the straight line (at 22.5 deg), a 16-connected one at most 2.7 %.
MOVES: tuple[tuple[tuple[int, int], tuple[tuple[int, int], ...]], ...] = (
    ((0, 1), ()),
    ((1, 0), ()),
    ((1, 1), ()),
    ((1, -1), ()),
    ((1, 2), ((0, 1), (1, 1))),
    ((2, 1), ((1, 0), (1, 1))),
    ((1, -2), ((0, -1), (1, -1))),
    ((2, -1), ((1, 0), (1, -1))),
)


@dataclasses.dataclass(frozen=True)
class OccupancyGrid:
    """Cells of the floor that something stands on, in the robot's height band.

    Attributes
    ----------
    occupied : ndarray, shape (H, W), bool
        Row ``i``, column ``j`` is the cell whose centre is
        ``origin_m + ((j + 0.5) * cell_m, (i + 0.5) * cell_m)``.
    origin_m : (float, float)
        World x, y (m) of the grid's corner (cell (0, 0)'s lower-left).
    cell_m : float
        The cells' side (m).
    """

    occupied: np.ndarray
    origin_m: tuple[float, float]
    cell_m: float

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(row, column) of the cell holding world point (x, y), clipped into the grid."""
        rows, cols = self.occupied.shape
        j = int(math.floor((x - self.origin_m[0]) / self.cell_m))
        i = int(math.floor((y - self.origin_m[1]) / self.cell_m))
        return min(max(i, 0), rows - 1), min(max(j, 0), cols - 1)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """World x, y (m) of every cell's centre, each (H, W)."""
        rows, cols = self.occupied.shape
        xs = self.origin_m[0] + (np.arange(cols) + 0.5) * self.cell_m
        ys = self.origin_m[1] + (np.arange(rows) + 0.5) * self.cell_m
        return np.meshgrid(xs, ys)


def free_space(grid: OccupancyGrid, clearance_m: float) -> np.ndarray:
    """(H, W) bool: the cells whose centre lies farther than ``clearance_m`` from every
    occupied cell's centre (and the grid's border counts as occupied: nothing is known
    beyond it)."""
    padded = np.pad(grid.occupied, 1, constant_values=True)
    distance_m = ndimage.distance_transform_edt(~padded) * grid.cell_m
    return distance_m[1:-1, 1:-1] > clearance_m


def path_lengths_m(
    grid: OccupancyGrid, start_xy: tuple[float, float], *, clearance_m: float
) -> np.ndarray:
    """(H, W) float: the shortest collision-free path (m) from ``start_xy`` to every cell's
    centre, 16-connected over the free cells (:func:`free_space`, :data:`MOVES`; at most
    2.7 % longer than the true shortest path at the grid's resolution); inf where no path
    leads. The start's own cell counts as free even when it is not (a robot may start nearer an
    obstacle than its clearance). One Dijkstra for every goal from that start."""
    free = free_space(grid, clearance_m)
    start = grid.cell_of(*start_xy)
    free[start] = True
    rows, cols = free.shape
    index = np.arange(rows * cols).reshape(rows, cols)
    heads, tails, lengths = [], [], []
    for (di, dj), between in MOVES:
        # Each cell (i, j) and its neighbour (i + di, j + dj), where both lie in the grid and
        # the cells the straight move passes through are free too.
        j0, j1 = max(0, -dj), cols - max(0, dj)
        here = (slice(0, rows - di), slice(j0, j1))
        there = (slice(di, rows), slice(j0 + dj, j1 + dj))
        both = free[here] & free[there]
        for bi, bj in between:
            both &= free[bi : rows - di + bi, j0 + bj : j1 + bj]
        heads.append(index[here][both])
        tails.append(index[there][both])
        lengths.append(np.full(int(both.sum()), math.hypot(di, dj) * grid.cell_m))
    graph = sparse.coo_matrix(
        (np.concatenate(lengths), (np.concatenate(heads), np.concatenate(tails))),
        shape=(rows * cols, rows * cols),
    ).tocsr()
    distances = csgraph.dijkstra(graph, directed=False, indices=int(index[start]))
    # Only free cells are nodes with edges; an isolated occupied cell's 0 would read "reached".
    distances = distances.reshape(rows, cols)
    distances[~free] = np.inf
    return distances


def goal_path_m(
    grid: OccupancyGrid,
    lengths: np.ndarray,
    goal_xy: tuple[float, float],
    *,
    goal_radius_m: float,
) -> float | None:
    """The shortest of ``lengths`` (:func:`path_lengths_m`) to a cell within ``goal_radius_m``
    of ``goal_xy``; None when none is reachable."""
    xs, ys = grid.centres()
    in_goal = np.hypot(xs - goal_xy[0], ys - goal_xy[1]) <= goal_radius_m
    if not in_goal.any():
        return None
    best = float(np.min(lengths[in_goal]))
    return None if not math.isfinite(best) else best


def shortest_path_m(
    grid: OccupancyGrid,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    *,
    clearance_m: float,
    goal_radius_m: float,
) -> float | None:
    """The shortest collision-free path (m) from ``start_xy`` to within ``goal_radius_m`` of
    ``goal_xy`` (:func:`path_lengths_m`, :func:`goal_path_m`).

    Returns 0 when the start is already within the radius, and None when no free cell within
    the radius can be reached.
    """
    if math.dist(start_xy, goal_xy) <= goal_radius_m:
        return 0.0
    lengths = path_lengths_m(grid, start_xy, clearance_m=clearance_m)
    return goal_path_m(grid, lengths, goal_xy, goal_radius_m=goal_radius_m)
