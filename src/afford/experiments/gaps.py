"""``gaps`` (paper 5.2.3, Table 2): the critical width of cross-ability, predicted and actual.

Explore the ``gap`` sampler (one trench across the floor 10-100 cm ahead), learn ReliefF (160
features) + a linear SVM per behaviour and report the cross-validated accuracy (paper: about
95 %). Then sweep the width of one fixed-depth trench (:func:`gap_scene`) in front of the
robot, for trench orientations -45..+45 deg and all seven behaviours: the actual critical width
is the smallest swept width at which the behaviour fails in the physics, the predicted one the
smallest at which the model, on the scan of the same scene, says not afforded
(:func:`critical_widths`).

:func:`gap_scene` and :func:`critical_widths` take the body as an argument, so that the
``bodies`` experiment reuses them for other robots, and the model separately, so that one
body's model can be read on another body's scans.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from afford.experiments.config import LearnedConfig, Orientations, check_below, check_two_rounds
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import TABLE2_CRITICAL_WIDTHS_M
from afford.experiments.registry import ExperimentOutput, Rendered
from afford.experiments.sweep_tables import (
    TableExperiment,
    critical_sweep,
    front_reach_m,
    grid,
    render_table_experiment,
    run_table_experiment,
)
from afford.sim.robot import RobotSpec
from afford.sim.scene import Gap, Scene
from afford.validation import PositiveFloat, PositiveInt, frozen

__all__ = [
    "GAP_CLEARANCE_M",
    "GAP_DEPTH_M",
    "SIZES",
    "GapsConfig",
    "critical_widths",
    "gap_scene",
    "run",
]

#: Depth of the swept trench, metres: within the sampler's depths (0.2..0.5 m) and deeper than
#: the 5 cm drop that counts as a fall, so a wheel or the body going in is a failure.
GAP_DEPTH_M = 0.3
#: Distance from the robot's farthest footprint corner (along the trench's normal) to the near
#: edge, metres: the nearest of the paper's gaps (10-100 cm ahead), so that the 0.70 m drive
#: can carry the robot across a trench of any width it can cross.
GAP_CLEARANCE_M = 0.10


@frozen
class GapsConfig(LearnedConfig):
    """The gap dataset, its model (:class:`LearnedConfig`) and the width sweep.

    Attributes
    ----------
    orientations_deg : tuple of float
        The swept trench's orientations to the robot.
    width_max_m : float
        The sweep's widest trench.
    width_step_m : float
        Its step (at most ``width_max_m``).
    active_round : int
        The side-by-side active exploration (issue 28): episodes per round of an active run of
        ``episodes`` (a pool of two rounds, ReliefF re-selected every 4 rounds, this config's
        learner scoring), whose model is read on the same sweep; at least two rounds.
    """

    orientations_deg: Orientations
    width_max_m: PositiveFloat
    width_step_m: PositiveFloat
    active_round: PositiveInt

    def __post_init__(self) -> None:
        check_below(self, "width_step_m", "width_max_m")
        check_two_rounds(self, "active_round", "episodes")


#: The config per scale. Quick: the dataset shared with the other experiments and a coarse
#: sweep of three orientations; paper: 5000 episodes and Table 2's orientations in 1 cm steps.
SIZES: dict[str, GapsConfig] = {
    "quick": GapsConfig(
        episodes=300,
        n_relevant=160,
        C=250.0,
        cv=5,
        orientations_deg=(-45.0, 0.0, 45.0),
        width_max_m=0.60,
        width_step_m=0.03,
        active_round=150,
    ),
    "paper": GapsConfig(
        episodes=5000,
        n_relevant=160,
        C=250.0,
        cv=5,
        orientations_deg=(-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0),
        width_max_m=0.60,
        width_step_m=0.01,
        active_round=256,
    ),
}


def gap_scene(*, width_m: float, orientation_deg: float, robot: RobotSpec | None = None) -> Scene:
    """The swept trench at one width and orientation, placed in front of ``robot``.

    A trench :data:`GAP_DEPTH_M` deep across the whole floor, its normal at
    ``orientation_deg`` (0 = met head-on, positive = turned to the robot's left, the Gap's
    ``yaw_deg``). Its near edge is :data:`GAP_CLEARANCE_M` beyond the robot's farthest
    footprint corner along the normal
    (:func:`~afford.experiments.sweep_tables.front_reach_m`), so a larger body gets the same
    clearance, and it widens away from the robot. A width of 0 is the bare floor.

    Parameters
    ----------
    width_m : float
        >= 0, metres.
    orientation_deg : float
        Direction of the trench's normal, degrees, counter-clockwise from the robot's heading.
    robot : RobotSpec, optional
        The body the trench is placed for (default: the default robot).

    Returns
    -------
    afford.sim.scene.Scene
    """
    robot = robot if robot is not None else RobotSpec()
    width = float(width_m)
    orientation = float(orientation_deg)
    if not width >= 0.0:
        raise ValueError(f"width_m must be >= 0, got {width_m}")
    name = f"gap {width:g} m, orientation {orientation:+g} deg"
    if width == 0.0:
        return Scene(objects=(), name=name)
    mid = front_reach_m(robot, orientation) + GAP_CLEARANCE_M + width / 2
    yaw = math.radians(orientation)
    gap = Gap(
        center=(round(mid * math.cos(yaw), 9), round(mid * math.sin(yaw), 9)),
        width=width,
        depth=GAP_DEPTH_M,
        yaw_deg=orientation,
    )
    return Scene(objects=(gap,), name=name)


def critical_widths(
    ctx: ExperimentContext,
    *,
    model: Any,
    robot: RobotSpec | None = None,
    orientations_deg: Sequence[float],
    widths_m: Sequence[float],
    label: str,
) -> list[dict[str, Any]]:
    """Actual and predicted critical widths for every orientation and behaviour.

    Parameters
    ----------
    ctx : ExperimentContext
        Runs (and caches) the sweep: one :func:`gap_scene` per orientation and width, all seven
        behaviours in each from the same start, one scan each.
    model : AffordanceModel
        Predicts on the scans (``model.predict(features)``; it may be another body's).
    robot : RobotSpec, optional
        The body that acts and scans, and the trench is placed for (default robot if omitted).
    orientations_deg : sequence of float
    widths_m : sequence of float, ascending, metres
    label : str
        The sweep's name (cache file and noise seeds): give each body its own.

    Returns
    -------
    list of dict
        Per orientation and behaviour: ``orientation_deg``, ``behaviour`` (name),
        ``actual_m``, ``predicted_m`` (None: no swept width fails), ``monotone``,
        ``recoveries``, ``scene`` (Scene JSON at the actual critical width, None if none), and
        the details of :func:`~afford.experiments.sweep_tables.critical_sweep`.
    """
    rows, _info = critical_sweep(
        ctx,
        build=lambda v, o: gap_scene(width_m=v, orientation_deg=o, robot=robot),
        model=model,
        robot=robot,
        orientations_deg=orientations_deg,
        values=widths_m,
        label=label,
        unit="m",
    )
    return rows


def _widths(sizes: Mapping[str, Any]) -> list[float]:
    return grid(0.0, float(sizes["width_max_m"]), float(sizes["width_step_m"]))


CHOICES = f"""
- trench build: {GAP_DEPTH_M:g} m deep (within the sampler's 0.2-0.5 m), across the whole
  floor; the width is swept, the depth fixed.
- placement: the near edge {GAP_CLEARANCE_M:g} m beyond the robot's farthest footprint corner
  along the trench's normal (the nearest of the paper's 10-100 cm, so that the 0.70 m drive
  carries the robot across any trench it can cross; another body gets the same clearance); the
  trench widens away from the robot. Orientation = direction of the normal, 0 = met head-on,
  positive = turned to the robot's left.
- width 0 is the bare floor (no trench).
- actual = first width of the sweep at which the behaviour fails in the physics (run in the
  scene from the same settled start); predicted = first width at which the model, on the scan
  of that scene (with the scanner's range noise), says not afforded. Recoveries after the first
  failure are listed, not smoothed.
"""

SPEC = TableExperiment(
    name="gaps",
    sampler="gap",
    quantity="width",
    unit="m",
    shown_unit="cm",
    shown_scale=100.0,
    rows_key="critical_widths",
    table="Table 2",
    paper_table=TABLE2_CRITICAL_WIDTHS_M,
    build=lambda v, o: gap_scene(width_m=v, orientation_deg=o),
    values=_widths,
    build_record={
        "object": "gap",
        "depth_m": GAP_DEPTH_M,
        "clearance_m": GAP_CLEARANCE_M,
        "placement": "near edge beyond the farthest footprint corner along the normal, "
        "widening away from the robot",
        "zero": "width 0 is the bare floor",
    },
    choices=CHOICES,
)


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Explore gaps, learn, cross-validate, sweep the width and report Table 2."""
    return run_table_experiment(ctx, SPEC)


def render(results: dict, folder: Path) -> Rendered:
    """The report from ``results.json`` alone (figures into ``folder``, the body returned)."""
    return render_table_experiment(results, folder, SPEC)
