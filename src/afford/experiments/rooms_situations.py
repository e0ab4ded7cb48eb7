"""The ``rooms`` experiment's single-object situations: one office thing at a time before the
robot, as in the paper's Figures 11 and 13, each behaviour tried in the physics.

Eight things (a box, a ball, a lying cylinder across the path, a bin, a chair, a high table the
robot drives under, a coffee table it does not, a wall) in three placements each: **ahead**
(across the straight path, its near side 0.45 m ahead of the body centre, within the 0.915 m
the drive reaches), **far** (its near side 1.4 m ahead, out of every behaviour's reach) and
**aside** (0.6 m ahead, its near side 0.35 m to the left of the path's centre line, in the left
turns' way, clear of the straight path's 0.19 m half width). 24 situations, 168 behaviour
cells; the labels are, as always, what the robot achieved in the physics.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from afford.sim.scene import Box, Chair, Cylinder, Scene, Sphere, Table

__all__ = ["PLACEMENTS", "THINGS", "situation_scenes", "situation_scores"]

#: The placements, in the order of each thing's situations.
PLACEMENTS: tuple[str, ...] = ("ahead", "far", "aside")

_AHEAD_M, _FAR_M = 0.45, 1.4
_ASIDE_X_M, _ASIDE_Y_M = 0.6, 0.35


def _box(c: tuple[float, float]) -> Box:
    return Box(center=c, size=(0.4, 0.4, 0.5))


def _ball(c: tuple[float, float]) -> Sphere:
    return Sphere(center=c, radius=0.14)


def _lying(c: tuple[float, float]) -> Cylinder:
    return Cylinder(center=c, radius=0.08, length=0.5, lying=True, axis_yaw_deg=90.0)


def _bin(c: tuple[float, float]) -> Cylinder:
    return Cylinder(center=c, radius=0.16, length=0.5)


def _chair(c: tuple[float, float]) -> Chair:
    return Chair(center=c)


def _high_table(c: tuple[float, float]) -> Table:
    return Table(center=c, height=0.75, top_size=(1.5, 0.85))


def _coffee_table(c: tuple[float, float]) -> Table:
    return Table(center=c, height=0.36, top_size=(0.95, 0.6))


#: Each thing: its name, what builds it at a centre, and its half extents (x, y) at yaw 0.
THINGS: tuple[tuple[str, Callable[[tuple[float, float]], Any], tuple[float, float]], ...] = (
    ("box", _box, (0.2, 0.2)),
    ("ball", _ball, (0.14, 0.14)),
    ("lying cylinder", _lying, (0.08, 0.25)),
    ("bin", _bin, (0.16, 0.16)),
    ("chair", _chair, (0.21, 0.21)),
    ("high table", _high_table, (0.75, 0.425)),
    ("coffee table", _coffee_table, (0.475, 0.3)),
    ("wall", None, (0.05, 1.5)),
)


def _wall(placement: str) -> Box:
    if placement == "aside":  # along the path, on its left
        return Box(center=(_ASIDE_X_M, _ASIDE_Y_M + 0.05), size=(3.0, 0.1, 2.0))
    x = _AHEAD_M if placement == "ahead" else _FAR_M
    return Box(center=(x + 0.05, 0.0), size=(0.1, 3.0, 2.0))


def situation_scenes(things: int | None = None) -> tuple[list[Scene], list[dict[str, str]]]:
    """The situations' scenes (robot at the origin facing +x, no room) and their names.

    Parameters
    ----------
    things : int, optional
        Only the first ``things`` things of :data:`THINGS` (all eight by default).

    Returns
    -------
    scenes : list of Scene
        Thing by thing, the placements in :data:`PLACEMENTS` order.
    names : list of dict
        ``thing`` and ``placement`` of each scene.
    """
    scenes, names = [], []
    for thing, make, (hx, hy) in THINGS[:things]:
        for placement in PLACEMENTS:
            if make is None:
                obj = _wall(placement)
            elif placement == "aside":
                obj = make((_ASIDE_X_M, _ASIDE_Y_M + hy))
            else:
                obj = make(((_AHEAD_M if placement == "ahead" else _FAR_M) + hx, 0.0))
            scenes.append(Scene(objects=(obj,), name=f"{thing}, {placement}"))
            names.append({"thing": thing, "placement": placement})
    return scenes, names


def situation_scores(
    predicted: np.ndarray, actual: np.ndarray, go_forward: int = 3
) -> dict[str, Any]:
    """How many of the situations' behaviour cells a model gets right.

    Parameters
    ----------
    predicted, actual : (n, 7) bool
        The model's predictions on each situation's scan and the physics' outcomes.
    go_forward : int
        The go-forward behaviour's index.

    Returns
    -------
    dict
        ``cells_right``, ``cells``, ``cells_share``, ``forward_right``, ``situations``,
        ``false_afforded`` and ``false_not_afforded`` (cells), ``wrong`` (per situation, the
        behaviours it gets wrong).
    """
    predicted, actual = np.asarray(predicted, bool), np.asarray(actual, bool)
    right = predicted == actual
    return {
        "cells_right": int(right.sum()),
        "cells": int(right.size),
        "cells_share": float(right.mean()),
        "forward_right": int(right[:, go_forward].sum()),
        "situations": int(right.shape[0]),
        "false_afforded": int(np.sum(predicted & ~actual)),
        "false_not_afforded": int(np.sum(~predicted & actual)),
        "wrong": [np.flatnonzero(~row).tolist() for row in right],
    }
