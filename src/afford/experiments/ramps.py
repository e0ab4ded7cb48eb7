"""``ramps`` (paper 5.2.2, Table 1): the critical slope of climb-ability, predicted and actual.

Explore the ``ramp`` sampler (one ramp at a random pose, size and slope), learn ReliefF (160
features) + a linear SVM per behaviour and report the cross-validated accuracy (paper: about
95 %). Then sweep the slope of one fixed-build ramp (:func:`ramp_scene`) in front of the
robot, for ramp orientations -45..+45 deg and all seven behaviours: the actual critical slope
is the smallest swept slope at which the behaviour fails in the physics, the predicted one the
smallest at which the model, on the scan of the same scene, says not afforded
(:func:`critical_slopes`).

Beside the paper's setup (issue 28) the same sweep is read by models learned from an active
run of the ``ramp`` sampler (:mod:`afford.experiments.sweep_active`) and from a random run of
the ``ramp-ascent`` sampler, which meets its ramps on their ascent near the body, as the sweep
does (:mod:`afford.experiments.sweep_sampler`).

:func:`ramp_scene` and :func:`critical_slopes` take the body as an argument, so that the
``bodies`` experiment reuses them for other robots, and the model separately, so that one
body's model can be read on another body's scans.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from afford.experiments.config import (
    LearnedConfig,
    Orientations,
    SlopeDeg,
    check_below,
    check_two_rounds,
)
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import TABLE1_CRITICAL_SLOPES_DEG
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
from afford.sim.samplers.params import RampParams
from afford.sim.scene import Ramp, Scene
from afford.validation import PositiveFloat, PositiveInt, frozen

__all__ = [
    "RAMP_CLEARANCE_M",
    "RAMP_LENGTH_M",
    "RAMP_WIDTH_M",
    "SIZES",
    "RampsConfig",
    "critical_slopes",
    "ramp_scene",
    "run",
]

#: Extent of the swept ramp across its ascent, metres. Wide enough that every behaviour whose
#: path meets the ramp within 60 deg of its ascent climbs its top face over the whole drive,
#: never its side walls (a 1.5 m ramp, the sampler's widest, let the forward robot drive off
#: the side of a ramp turned 45 deg).
RAMP_WIDTH_M = 2.0
#: Extent along the ascent, metres: the robot's front stays on the slope for the whole 0.70 m
#: drive (it reaches ~0.6 m up the ramp head-on). Within the sampler's lengths (0.4..1.5 m).
RAMP_LENGTH_M = 1.2
#: Distance from the robot's farthest footprint corner (along the ascent) to the low edge,
#: metres: the robot meets the ramp early in its drive, and its rotation in place never
#: touches it (the paper's gaps start 10 cm ahead; the same clearance for both).
RAMP_CLEARANCE_M = 0.10


@frozen
class RampsConfig(LearnedConfig):
    """The ramp dataset, its model (:class:`LearnedConfig`) and the slope sweep.

    Attributes
    ----------
    orientations_deg : tuple of float
        The swept ramp's orientations to the robot.
    slope_max_deg : float
        The sweep's steepest slope.
    slope_step_deg : float
        Its step (at most ``slope_max_deg``).
    active_round : int
        The side-by-side active exploration (issue 28): episodes per round of an active run of
        ``episodes`` (a pool of two rounds, ReliefF re-selected every 4 rounds, this config's
        learner scoring), whose model is read on the same sweep; at least two rounds.
    """

    orientations_deg: Orientations
    slope_max_deg: SlopeDeg
    slope_step_deg: PositiveFloat
    active_round: PositiveInt

    def __post_init__(self) -> None:
        check_below(self, "slope_step_deg", "slope_max_deg")
        check_two_rounds(self, "active_round", "episodes")


#: The config per scale. Quick: the dataset shared with the other experiments and a coarse
#: sweep of three orientations; paper: 5000 episodes and Table 1's orientations in 0.5 deg steps.
SIZES: dict[str, RampsConfig] = {
    "quick": RampsConfig(
        episodes=300,
        n_relevant=160,
        C=250.0,
        cv=5,
        orientations_deg=(-45.0, 0.0, 45.0),
        slope_max_deg=40.0,
        slope_step_deg=2.0,
        active_round=150,
    ),
    "paper": RampsConfig(
        episodes=5000,
        n_relevant=160,
        C=250.0,
        cv=5,
        orientations_deg=(-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0),
        slope_max_deg=40.0,
        slope_step_deg=0.5,
        active_round=256,
    ),
}


def ramp_scene(
    *, slope_deg: float, orientation_deg: float, robot: RobotSpec | None = None
) -> Scene:
    """The swept ramp at one slope and orientation, placed in front of ``robot``.

    The ramp (:data:`RAMP_WIDTH_M` x :data:`RAMP_LENGTH_M`) rises along ``orientation_deg``
    (0 = straight ahead, positive = to the robot's left, the Ramp's ``yaw_deg``). Its low edge
    is perpendicular to the ascent, centred on the line through the robot's centre, and
    :data:`RAMP_CLEARANCE_M` beyond the robot's farthest footprint corner along the ascent
    (:func:`~afford.experiments.sweep_tables.front_reach_m`), so a larger body gets the same
    clearance. A slope of 0 is the bare floor (a scene with no objects).

    Parameters
    ----------
    slope_deg : float
        In [0, 90), degrees.
    orientation_deg : float
        Direction of ascent, degrees, counter-clockwise from the robot's heading.
    robot : RobotSpec, optional
        The body the ramp is placed for (default: the default robot).

    Returns
    -------
    afford.sim.scene.Scene
    """
    robot = robot if robot is not None else RobotSpec()
    slope = float(slope_deg)
    orientation = float(orientation_deg)
    if not 0.0 <= slope < 90.0:
        raise ValueError(f"slope_deg must be in [0, 90), got {slope_deg}")
    name = f"ramp {slope:g} deg, orientation {orientation:+g} deg"
    if slope == 0.0:
        return Scene(objects=(), name=name)
    mid = front_reach_m(robot, orientation) + RAMP_CLEARANCE_M + RAMP_LENGTH_M / 2
    yaw = math.radians(orientation)
    ramp = Ramp(
        center=(round(mid * math.cos(yaw), 9), round(mid * math.sin(yaw), 9)),
        width=RAMP_WIDTH_M,
        length=RAMP_LENGTH_M,
        slope_deg=slope,
        yaw_deg=orientation,
    )
    return Scene(objects=(ramp,), name=name)


def critical_slopes(
    ctx: ExperimentContext,
    *,
    model: Any,
    robot: RobotSpec | None = None,
    orientations_deg: Sequence[float],
    slopes_deg: Sequence[float],
    label: str,
) -> list[dict[str, Any]]:
    """Actual and predicted critical slopes for every orientation and behaviour.

    Parameters
    ----------
    ctx : ExperimentContext
        Runs (and caches) the sweep: one :func:`ramp_scene` per orientation and slope, all
        seven behaviours in each from the same start, one scan each.
    model : AffordanceModel
        Predicts on the scans (``model.predict(features)``; it may be another body's).
    robot : RobotSpec, optional
        The body that acts and scans, and the ramp is placed for (default robot if omitted).
    orientations_deg : sequence of float
    slopes_deg : sequence of float, ascending, degrees
    label : str
        The sweep's name (cache file and noise seeds): give each body its own.

    Returns
    -------
    list of dict
        Per orientation and behaviour: ``orientation_deg``, ``behaviour`` (name),
        ``actual_deg``, ``predicted_deg`` (None: no swept slope fails), ``monotone``,
        ``recoveries``, ``scene`` (Scene JSON at the actual critical slope, None if none), and
        the details of :func:`~afford.experiments.sweep_tables.critical_sweep`.
    """
    rows, _info = critical_sweep(
        ctx,
        build=lambda v, o: ramp_scene(slope_deg=v, orientation_deg=o, robot=robot),
        model=model,
        robot=robot,
        orientations_deg=orientations_deg,
        values=slopes_deg,
        label=label,
        unit="deg",
    )
    return rows


def _slopes(sizes: Mapping[str, Any]) -> list[float]:
    return grid(0.0, float(sizes["slope_max_deg"]), float(sizes["slope_step_deg"]))


CHOICES = f"""
- ramp build: one static wedge {RAMP_WIDTH_M:g} m wide and {RAMP_LENGTH_M:g} m long (the paper
  gives no build for Table 1); the slope is swept, the build fixed. It is wider than the
  sampler's widest ({RampParams().width_range_m[1]:g} m) so that a robot meeting it obliquely
  stays on its top face rather than driving off a side wall; the scan of a wider ramp differs
  from the training ramps only far to the sides.
- placement: the low edge perpendicular to the ascent, centred on the line through the robot's
  centre, {RAMP_CLEARANCE_M:g} m beyond the robot's farthest footprint corner along the ascent
  (so another body gets the same clearance); orientation = direction of ascent, 0 = straight
  ahead, positive = to the robot's left. A behaviour first turns in place, then drives 0.70 m:
  one that heads away from the ascent by much more than 60 deg barely reaches the ramp and
  never fails (`-`).
- slope 0 is the bare floor (no ramp).
- actual = first slope of the sweep at which the behaviour fails in the physics (run in the
  scene from the same settled start); predicted = first slope at which the model, on the scan
  of that scene (with the scanner's range noise), says not afforded. Recoveries after the first
  failure are listed, not smoothed.
"""

SPEC = TableExperiment(
    name="ramps",
    sampler="ramp",
    quantity="slope",
    unit="deg",
    shown_unit="deg",
    shown_scale=1.0,
    rows_key="critical_slopes",
    table="Table 1",
    paper_table=TABLE1_CRITICAL_SLOPES_DEG,
    build=lambda v, o: ramp_scene(slope_deg=v, orientation_deg=o),
    values=_slopes,
    build_record={
        "object": "ramp",
        "width_m": RAMP_WIDTH_M,
        "length_m": RAMP_LENGTH_M,
        "clearance_m": RAMP_CLEARANCE_M,
        "placement": "low edge perpendicular to the ascent, centred on the robot's line, "
        "clearance beyond the farthest footprint corner along the ascent",
        "zero": "slope 0 is the bare floor",
        "sampler_width_range_m": list(RampParams().width_range_m),
    },
    choices=CHOICES,
    placed_sampler="ramp-ascent",
)


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Explore ramps, learn, cross-validate, sweep the slope and report Table 1."""
    return run_table_experiment(ctx, SPEC)


def render(results: dict, folder: Path) -> Rendered:
    """The report from ``results.json`` alone (figures into ``folder``, the body returned)."""
    return render_table_experiment(results, folder, SPEC)
