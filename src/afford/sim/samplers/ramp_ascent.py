"""The ``ramp-ascent`` sampler: ramps met on their ascent, near the body (beyond the paper).

Why it exists (issue 28, docs/experiments.md, "What keeps the critical values off"): the paper's
``ramp`` sampler (5.2.2) places a ramp's nearest footprint point 0.3-1.0 m ahead of the robot
and its centre within 30 cm of the x axis, whatever its yaw, so a ramp turned 45 deg is mostly
met off its ascent; Table 1's sweep meets a 2 m wide ramp on its ascent, 10 cm beyond the body.
A model learned from ``ramp``'s scenes reads that sweep's critical slopes 1.7 deg off over three
behaviours (seeds 0-2), and drawing ``ramp``'s ramps nearer or wider does not move it; placed on
their ascent, near the body and as wide as the sweep's, they read it to about 1.1 deg
(seed 0, ``bench/diagnose_ramp_family.py``).

``ramp-ascent`` draws yaw, length and slope as ``ramp`` does (for a seed, the same values), the
width over a range as wide as the sweep's ramp (0.4-2.0 m), and places the ramp as the ``gap``
sampler places its trench: its low edge perpendicular to the ascent, ``distance_range_m``
beyond the body's farthest corner along the ascent, and its centre ``across_range_m`` off the
ascent's line through the robot's centre. The position is still random (over 20 cm along and
60 cm across by default), and the labels, as for every sampler, come from what the robot
achieves on the ramp in physics. The paper's ``ramp`` is unchanged, so its runs stay
reproducible.
"""

from __future__ import annotations

import math

import numpy as np

from afford.sim.samplers.draws import draw_uniform, reach_along_m
from afford.sim.samplers.params import (
    ROBOT_HALF_LENGTH_M,
    ROBOT_HALF_WIDTH_M,
    DistanceRange,
    PositionRange,
    RampTypes,
    Range,
    RobotHalf,
    SizeRange,
    SlopeRange,
    check_ramp_height,
    check_ranges,
)
from afford.sim.scene import Ramp, SceneObject
from afford.validation import frozen

__all__ = ["RampAscentParams", "draw_ramp_ascent", "ramp_on_ascent"]


@frozen
class RampAscentParams:
    """Parameters of ``ramp-ascent`` (beyond the paper): ramps met on their ascent.

    Yaw, width, length and slope uniform in their ranges, drawn in ``ramp``'s order (slope from
    (low, high], so never flat). The low edge is perpendicular to the ascent and lies
    ``distance_range_m`` beyond the body's farthest corner along the ascent (x in
    +-robot_half_length_m, y in +-robot_half_width_m); the ramp's centre is ``across_range_m``
    off the ascent's line through the robot's centre (positive: to the left of the ascent).
    """

    types: RampTypes = ("ramp",)
    distance_range_m: DistanceRange = (0.0, 0.2)
    across_range_m: PositionRange = (-0.3, 0.3)
    yaw_range_deg: Range = (-45.0, 45.0)
    width_range_m: SizeRange = (0.4, 2.0)
    length_range_m: SizeRange = (0.4, 1.5)
    slope_range_deg: SlopeRange = (0.0, 40.0)
    robot_half_length_m: RobotHalf = ROBOT_HALF_LENGTH_M
    robot_half_width_m: RobotHalf = ROBOT_HALF_WIDTH_M

    def __post_init__(self) -> None:
        check_ranges(self)
        check_ramp_height(self)


def draw_ramp_ascent(rng: np.random.Generator, p: RampAscentParams) -> list[SceneObject]:
    """The one ramp of a ``ramp-ascent`` scene (:class:`RampAscentParams`)."""
    yaw = draw_uniform(rng, p.yaw_range_deg)
    width = draw_uniform(rng, p.width_range_m)
    length = draw_uniform(rng, p.length_range_m)
    slope = draw_uniform(rng, p.slope_range_deg)
    distance = draw_uniform(rng, p.distance_range_m)
    across = draw_uniform(rng, p.across_range_m)
    ramp = ramp_on_ascent(
        yaw_deg=yaw,
        width_m=width,
        length_m=length,
        slope_deg=slope,
        distance_m=distance,
        across_m=across,
        half_length_m=p.robot_half_length_m,
        half_width_m=p.robot_half_width_m,
    )
    return [ramp]


def ramp_on_ascent(
    *,
    yaw_deg: float,
    width_m: float,
    length_m: float,
    slope_deg: float,
    distance_m: float,
    across_m: float,
    half_length_m: float,
    half_width_m: float,
) -> Ramp:
    """A ramp rising along ``yaw_deg`` whose low edge lies ``distance_m`` beyond the farthest
    corner, along the ascent, of a body of half sizes ``half_length_m`` x ``half_width_m`` at the
    origin, and whose centre is ``across_m`` off the ascent's line through the origin (positive:
    to its left); metres and degrees."""
    nx, ny = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    # The body's farthest corner along the ascent, as gap's trench is placed.
    mid = reach_along_m(half_length_m, half_width_m, nx, ny) + distance_m + length_m / 2
    centre = (mid * nx - across_m * ny, mid * ny + across_m * nx)
    return Ramp(center=centre, width=width_m, length=length_m, slope_deg=slope_deg, yaw_deg=yaw_deg)
