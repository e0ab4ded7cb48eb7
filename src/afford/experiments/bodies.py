"""``bodies`` (beyond the paper, 5.2): the affordances of several bodies, each learned on its own.

Several :class:`~afford.sim.robot.RobotSpec` bodies (:data:`BODIES`: the default robot, one
1.5 x taller, one 1.4 x wider, one on 1.4 x larger wheels) are checked in the physics
(:func:`body_checks`: they drive, turn and see the floor ahead), explore the ``hanging``,
``ramp`` and ``gap`` samplers and learn their own models. Their critical values (drive-under
height, aperture = 2 x pass-through half-width, go-forward depth, critical ramp slope and gap
width) come from the other experiments' sweeps run with each body
(:func:`afford.experiments.body_size.critical_points`,
:func:`afford.experiments.ramps.critical_slopes`,
:func:`afford.experiments.gaps.critical_widths`): actual in its physics, predicted by its own
model on its scans, and by every other body's model on the same scans. The comparisons, the
report and the figures are :mod:`afford.experiments.bodies_plot`'s.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np

from afford.behaviours import DRIVE_DISTANCE_M
from afford.errors import InputError
from afford.experiments.bodies_plot import (
    cross_rows,
    expected_errors,
    headline_values,
    ratios,
    report_markdown,
    save_figures,
    scaling,
)
from afford.experiments.config import ExperimentConfig, Folds, Orientations, SlopeDeg, check_below
from afford.experiments.context import ExperimentContext
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.sim.robot import RobotSpec
from afford.validation import Field, PositiveFloat, PositiveInt, frozen

__all__ = [
    "BODIES",
    "SIZES",
    "BodiesConfig",
    "body_checks",
    "body_dimensions",
    "critical_values",
    "cross_accuracy",
    "larger_wheels_body",
    "render",
    "run",
    "sampler_params",
    "taller_body",
    "wider_body",
]

SAMPLERS = ("hanging", "ramp", "gap")
G_M_S2 = 9.81


def taller_body(base: RobotSpec | None = None, factor: float = 1.5) -> RobotSpec:
    """``base`` made ``factor`` x taller overall (top of the scanner housing above the floor).

    The ground clearance stays (it is set by the wheels, which do not change); everything above
    it (chassis height, housing height, the scanner's height above the clearance) is stretched
    by one factor ``k`` so that the overall height becomes ``factor x base.height_m``: a taller
    chassis and a taller mast, the scanner at the same relative place in its housing. The
    chassis mass grows with its volume (x ``k``); the scanner, wheels and motors stay.
    """
    base = base or RobotSpec()
    c = base.ground_clearance_m
    k = (factor * base.height_m - c) / (base.height_m - c)
    hx, hy, _hz = base.scanner_housing_size_m
    chassis = round(base.body_height_m * k, 4)
    # The housing takes the rest, so that the overall height is exactly factor x the base's.
    housing = round(factor * base.height_m - c - chassis, 4)
    return dataclasses.replace(
        base,
        body_height_m=chassis,
        scanner_housing_size_m=(hx, hy, housing),
        scanner_height_m=round(c + (base.scanner_height_m - c) * k, 4),
        total_mass_kg=round(base.total_mass_kg + base.chassis_mass_kg * (k - 1), 3),
    )


def wider_body(base: RobotSpec | None = None, factor: float = 1.4) -> RobotSpec:
    """``base`` made ``factor`` x wider: the chassis, and the track by the same amount, so the
    wheels keep their inset under the chassis. The chassis mass grows with its width (x
    ``factor``); the scanner (and its housing), wheels and motors stay."""
    base = base or RobotSpec()
    extra = base.body_width_m * (factor - 1)
    return dataclasses.replace(
        base,
        body_width_m=round(base.body_width_m + extra, 4),
        track_m=round(base.track_m + extra, 4),
        total_mass_kg=round(base.total_mass_kg + base.chassis_mass_kg * (factor - 1), 3),
    )


def larger_wheels_body(base: RobotSpec | None = None, factor: float = 1.4) -> RobotSpec:
    """``base`` on wheels ``factor`` x larger in radius.

    The wheels move apart so that the gap between neighbouring tyres stays (the three of a side
    would touch otherwise), so the front and rear tyres stand out beyond the chassis; the
    chassis keeps its height above the axles (clearance and scanner rise by the radius gained).
    The torque limit grows with the radius, so the push at the rim (torque / radius) stays; each
    wheel's mass grows with its area (x ``factor**2``), and the total with it.
    """
    base = base or RobotSpec()
    radius = round(base.wheel_radius_m * factor, 4)
    gain = radius - base.wheel_radius_m
    wheel_mass = round(base.wheel_mass_kg * factor**2, 4)
    x = round(max(abs(v) for v in base.wheel_x_m) + 2 * gain, 4)
    return dataclasses.replace(
        base,
        wheel_radius_m=radius,
        wheel_x_m=(x, 0.0, -x),
        ground_clearance_m=round(base.ground_clearance_m + gain, 4),
        scanner_height_m=round(base.scanner_height_m + gain, 4),
        wheel_torque_limit_n_m=round(base.wheel_torque_limit_n_m * radius / base.wheel_radius_m, 4),
        wheel_mass_kg=wheel_mass,
        total_mass_kg=round(base.total_mass_kg + 6 * (wheel_mass - base.wheel_mass_kg), 3),
    )


#: How each body other than the default is made from it (the docstrings are the report's).
BUILDERS = {"taller": taller_body, "wider": wider_body, "wheels": larger_wheels_body}
#: The bodies, by name (what each changes: :func:`taller_body`, :func:`wider_body`,
#: :func:`larger_wheels_body`).
BODIES: dict[str, RobotSpec] = {
    "default": RobotSpec(),
    "taller": taller_body(),
    "wider": wider_body(),
    "wheels": larger_wheels_body(),
}


@frozen
class BodiesConfig(ExperimentConfig):
    """The bodies compared, their datasets and models, and the sweeps of their critical values.

    Attributes
    ----------
    bodies : tuple of str
        Names of :data:`BODIES`, ``"default"`` among them (the others are read against it).
    episodes_default : int
        The default body's datasets, per sampler (shared with the other experiments).
    episodes_other : int
        Each other body's, per sampler (see the report's choices).
    n_relevant, C, cv : int, float, int
        The models' features, regularisation and cross-validation folds.
    orientations_deg : tuple of float
        The swept ramps' and trenches' orientations.
    step_m : float
        The hanging grids' spacing.
    slope_max_deg, slope_step_deg : float
        The ramp sweep's end and step.
    width_max_m, width_step_m : float
        The trench sweep's end and step.
    """

    bodies: Annotated[
        tuple[Literal["default", "taller", "wider", "wheels"], ...], Field(min_length=1)
    ]
    episodes_default: PositiveInt
    episodes_other: PositiveInt
    n_relevant: PositiveInt
    C: PositiveFloat
    cv: Folds
    orientations_deg: Orientations
    step_m: PositiveFloat
    slope_max_deg: SlopeDeg
    slope_step_deg: PositiveFloat
    width_max_m: PositiveFloat
    width_step_m: PositiveFloat

    def __post_init__(self) -> None:
        if "default" not in self.bodies or len(set(self.bodies)) != len(self.bodies):
            raise InputError("bodies", list(self.bodies), "must name default, and each once")
        check_below(self, "slope_step_deg", "slope_max_deg")
        check_below(self, "width_step_m", "width_max_m")


#: The config per scale.
_LEARNING = {"n_relevant": 160, "C": 250.0, "cv": 5, "orientations_deg": (0.0,)}
SIZES: dict[str, BodiesConfig] = {
    "quick": BodiesConfig(
        bodies=("default", "taller", "wider"),
        **{"episodes_default": 300, "episodes_other": 60, **_LEARNING},
        **{"step_m": 0.08, "slope_max_deg": 40.0, "slope_step_deg": 2.0},
        **{"width_max_m": 0.60, "width_step_m": 0.02},
    ),
    "paper": BodiesConfig(
        bodies=("default", "taller", "wider", "wheels"),
        **{"episodes_default": 5000, "episodes_other": 600, **_LEARNING},
        **{"step_m": 0.03, "slope_max_deg": 40.0, "slope_step_deg": 0.5},
        **{"width_max_m": 0.60, "width_step_m": 0.01},
    ),
}


#: The paper-scale budget the other bodies' episodes are sized by (estimates from the rates:
#: minutes, episodes/s on 2 cores, grid scenes/s; measured since: docs/benchmarks.md).
BUDGET = {"minutes": 60, "episodes_per_s": 9, "grid_scenes_per_s": 20, "shared_episodes": 15000}
BUDGET |= {"other_bodies": 3, "other_episodes": 600, "other_grid_scenes": 6300, "grid_step_cm": 3}
BUDGET |= {"shared_minutes": 28, "rest_minutes": 10, "explore_minutes": 10, "grid_minutes": 5}
BUDGET |= {"sweep_minutes": 2}
EPISODES_REASON = (
    "Paper scale: the five experiments of issue 11 have {minutes} minutes on 2 cores; at about "
    "{episodes_per_s} episodes/s the default body's shared {shared_episodes} episodes take "
    "about {shared_minutes} of them and the other experiments' learning and sweeps about "
    "{rest_minutes} more, so the {other_bodies} other bodies get {other_episodes} episodes per "
    "sampler (about {explore_minutes} minutes), their grids at {grid_step_cm} cm (about "
    "{other_grid_scenes} scenes at {grid_scenes_per_s} per second, {grid_minutes} minutes) and "
    "ramp and gap sweeps (about {sweep_minutes} minutes): an estimate from the rates (the walls"
    " measured since are in docs/benchmarks.md, 'Paper scale, one seed'). The default body's "
    "models then learn from more episodes than the others': part of an accuracy difference is "
    "the data, not the body (the cross-body accuracies use the same models). Quick scale: the "
    "models learn from few episodes and are weak; the actual critical values come from the "
    "physics and do not depend on them."
).format(**BUDGET)


# -- the bodies' dimensions and checks -----------------------------------------------------------
def approach_angle_deg(body: RobotSpec) -> float:
    """The steepest slope the front tyre meets before the chassis' front edge touches it (deg).

    The plane through the chassis' lower front edge tangent to the front tyre: with ``a`` the
    chassis' overhang beyond the front axle and ``b`` the axle's height above that edge, it
    solves ``a sin(t) + b cos(t) = r``; 90 deg when the tyre reaches beyond the edge.
    """
    r = body.wheel_radius_m
    a = body.body_length_m / 2 - max(body.wheel_x_m)
    b = r - body.ground_clearance_m
    reach = math.hypot(a, b)
    if a <= 0 or reach <= r:
        return 90.0
    return math.degrees(math.asin(r / reach) - math.atan2(b, a))


def body_dimensions(body: RobotSpec) -> dict[str, float]:
    """What the critical values are set beside: sizes (m), the slope limits (deg), the push.

    ``reach_m``: the drive distance plus half the length (where the nose ends up);
    ``push_limit_deg``: the slope at which the six motors' rim force equals the weight's
    component along it; ``front_reach_m``: how far the front tyre's leading point is ahead of
    the centre of mass (the chassis at the centre, the scanner forward); ``wheel_pitch_m``: the
    distance between neighbouring axles.
    """
    length, width = body.footprint_m
    push = 6 * body.wheel_torque_limit_n_m / body.wheel_radius_m
    weight = body.total_mass_kg * G_M_S2
    com_x = body.scanner_mass_kg * body.scanner_forward_m / body.total_mass_kg
    xs = sorted(body.wheel_x_m)
    return {
        "height_m": body.height_m,
        "width_m": width,
        "length_m": length,
        "reach_m": DRIVE_DISTANCE_M + length / 2,
        "scanner_height_m": body.scanner_height_m,
        "wheel_radius_m": body.wheel_radius_m,
        "wheel_diameter_m": 2 * body.wheel_radius_m,
        "wheel_pitch_m": min(b - a for a, b in zip(xs, xs[1:], strict=False)),
        "front_reach_m": max(body.wheel_x_m) + body.wheel_radius_m - com_x,
        "total_mass_kg": body.total_mass_kg,
        "push_n": push,
        "push_to_weight": push / weight,
        "push_limit_deg": math.degrees(math.asin(min(1.0, push / weight))),
        "approach_angle_deg": approach_angle_deg(body),
    }


def sampler_params(sampler: str, body: RobotSpec) -> dict[str, Any] | None:
    """The sampler's parameters for ``body``: its keep-clear sizes follow the body's footprint.

    The samplers keep objects clear of the default body (half length, half width, height with a
    margin; ramps from a distance ahead of the centre). For another body those grow by what the
    body's footprint and height grow, so every body explores the same world relative to its own
    front. None for the default body (the defaults; its datasets are shared).
    """
    from afford.sim.samplers import GapParams, HangingParams, RampParams

    default = RobotSpec()
    if body == default:
        return None
    grow = {
        "robot_half_length_m": (body.footprint_m[0] - default.footprint_m[0]) / 2,
        "robot_half_width_m": (body.footprint_m[1] - default.footprint_m[1]) / 2,
        "robot_height_m": body.height_m - default.height_m,
    }
    if sampler in ("hanging", "gap"):
        p = HangingParams() if sampler == "hanging" else GapParams()
        return {k: round(getattr(p, k) + d, 6) for k, d in grow.items() if hasattr(p, k)}
    if sampler == "ramp":
        ahead = [
            round(v + grow["robot_half_length_m"], 6) for v in RampParams().near_edge_x_range_m
        ]
        return {"near_edge_x_range_m": ahead}
    raise ValueError(f"no parameters for sampler {sampler!r}")


def body_checks(body: RobotSpec) -> dict[str, Any]:
    """Does ``body`` drive and turn, and does its scanner see the floor ahead? (physics)

    Runs the seven behaviours in an empty scene (:func:`afford.sim.episode.run_episode`,
    seed 0), and casts one noise-free scan from the settled start: the returns that land on the
    floor (|z| < 1 cm) within the body's width ahead of its front, and the 1 m ahead.

    Returns
    -------
    dict
        ``behaviours``: per behaviour ``name``, ``success``, ``reason``, ``forward_m``,
        ``rotation_deg``, ``max_tilt_deg``; ``drives_and_turns`` (all seven succeed);
        ``floor_returns_ahead`` (down-scaled pixels on the floor in the 1 m x body width
        ahead), ``nearest_floor_ahead_m`` (from the front), ``farthest_floor_ahead_m``
        (capped at 1 m), ``sees_floor_ahead``.
    """
    from afford.behaviours import BEHAVIOUR_NAMES
    from afford.geometry import ScannerSpec, downscale, points, valid_mask
    from afford.sim.episode import EFFECT_NAMES, run_episode
    from afford.sim.scanner import cast_rays
    from afford.sim.scene import Scene
    from afford.sim.world import World

    episode = run_episode(Scene(), seed=0, robot=body)
    column = {name: i for i, name in enumerate(EFFECT_NAMES)}
    rows = []
    for b, name in enumerate(BEHAVIOUR_NAMES):
        rows.append({"name": name, "success": bool(episode.success[b])})
        rows[-1]["reason"] = episode.reasons[b]
        for key in ("forward_m", "rotation_deg", "max_tilt_deg"):
            rows[-1][key] = float(episode.effects[b, column[key]])
    spec = ScannerSpec()
    world = World(Scene(), robot=body)
    world.settle()
    image = downscale(cast_rays(world, spec), spec)
    origin, rotation = world.scan_frame()
    xyz = points(image, spec).reshape(-1, 3) @ rotation.T + origin
    valid = valid_mask(image, spec).reshape(-1)
    length, width = body.footprint_m
    ahead = xyz[:, 0] - length / 2
    floor = valid & (np.abs(xyz[:, 2]) < 0.01) & (np.abs(xyz[:, 1]) < width / 2)
    floor &= (ahead > 0) & (ahead < 1.0)
    near = float(ahead[floor].min()) if floor.any() else None
    far = float(ahead[floor].max()) if floor.any() else None
    return {
        "behaviours": rows,
        "drives_and_turns": all(r["success"] for r in rows),
        "floor_returns_ahead": int(floor.sum()),
        "nearest_floor_ahead_m": near,
        "farthest_floor_ahead_m": far,
        # The samplers' objects lie 0.1-1.3 m ahead of the front; the default body's own blind
        # zone ends about 0.13 m ahead (its chassis hides the floor nearer than that).
        "sees_floor_ahead": bool(
            floor.sum() > 1000 and near is not None and near < 0.2 and far > 0.9
        ),
    }


# -- critical values ----------------------------------------------------------------------------
def _forward(rows: Sequence[Mapping[str, Any]]) -> Mapping[str, Any] | None:
    """The head-on (orientation 0), turn+0 row of a critical-slope or -width sweep."""
    head_on = (r for r in rows if float(r["orientation_deg"]) == 0.0 and r["behaviour"] == "turn+0")
    return next(head_on, None)


def critical_values(
    body_points: Mapping[str, Any],
    slopes: Sequence[Mapping[str, Any]],
    widths: Sequence[Mapping[str, Any]],
) -> dict[str, dict[str, float | None]]:
    """``{quantity: {"actual": v, "predicted": v}}`` from the three sweeps' results (None where
    the sweep never fails); the aperture is twice the pass-through half-width."""
    points = body_points["critical_points"]

    def point(name: str) -> Mapping[str, Any] | None:
        return next((p for p in points if p["name"] == name), None)

    found = {
        "drive_under_height": (point("drive_under_height"), "m", 1.0),
        "aperture": (point("pass_through_half_width"), "m", 2.0),
        "go_forward_depth": (point("go_forward_depth"), "m", 1.0),
        "slope": (_forward(slopes), "deg", 1.0),
        "gap": (_forward(widths), "m", 1.0),
    }
    out: dict[str, dict[str, float | None]] = {}
    for key, (row, unit, factor) in found.items():
        values = [None if row is None else row.get(f"{w}_{unit}") for w in ("actual", "predicted")]
        out[key] = {
            w: None if v is None else factor * float(v)
            for w, v in zip(("actual", "predicted"), values, strict=True)
        }
    return out


def cross_accuracy(model: Any, dataset: Any) -> dict[str, Any]:
    """A model's scores on a whole dataset (another body's exploration), with the direction of
    its go-forward errors: ``false_afforded`` (predicted to succeed, failed) and
    ``false_blocked`` (predicted to fail, succeeded), as fractions of the episodes."""
    from afford.io.datasets import open_dataset
    from afford.learning.evaluation import evaluate_model

    data = open_dataset(dataset)
    done = data.done
    scores = evaluate_model(
        model, data.features[done], data.outcomes[done], names=data.behaviour_names
    )
    forward = scores["behaviours"][3]
    (tn, fp), (fn, tp) = forward["confusion"]
    n = forward["n"]
    return {
        "mean": scores["mean"],
        "go_forward_accuracy": forward["accuracy"],
        "go_forward_balanced_accuracy": forward["balanced_accuracy"],
        "false_afforded": fp / n,
        "false_blocked": fn / n,
        "n": n,
    }


# -- the run -----------------------------------------------------------------------------------
def _body_run(ctx: ExperimentContext, name: str, body: RobotSpec) -> dict[str, Any]:
    """Explore and learn the three samplers with ``body``."""
    sizes = ctx.sizes
    episodes = sizes["episodes_default"] if name == "default" else sizes["episodes_other"]
    datasets, learned = {}, {}
    for sampler in SAMPLERS:
        robot = None if name == "default" else body
        path = ctx.dataset(sampler, episodes, params=sampler_params(sampler, body), robot=robot)
        datasets[sampler] = path
        learned[sampler] = ctx.learned(
            path, n_relevant=sizes["n_relevant"], C=sizes["C"], cv=sizes["cv"]
        )
    return {"episodes": episodes, "datasets": datasets, "learned": learned}


def _sweeps(
    ctx: ExperimentContext, name: str, body: RobotSpec, models: Mapping[str, Any]
) -> dict[str, Any]:
    """The three sweeps of ``body`` (its physics and scans), predicted by ``models``."""
    from afford.experiments.body_size import GRID_LABEL, critical_points
    from afford.experiments.gaps import critical_widths
    from afford.experiments.ramps import critical_slopes
    from afford.experiments.sweep_tables import grid

    sizes = ctx.sizes
    label = f"bodies-{name}"
    # The default body's grids are body-size's (and boundary's) at the same step: one sweep.
    grids = GRID_LABEL if name == "default" else f"{label}-hanging"
    # Scans and physics of this body (the default as None, like the other experiments' sweeps).
    body_kw = {"robot": None if name == "default" else body}
    kw = {**body_kw, "orientations_deg": [float(o) for o in sizes["orientations_deg"]]}
    slopes = grid(0.0, sizes["slope_max_deg"], sizes["slope_step_deg"])
    widths = grid(0.0, sizes["width_max_m"], sizes["width_step_m"])
    return {
        "points": critical_points(
            ctx, model=models["hanging"], label=grids, step_m=sizes["step_m"], **body_kw
        ),
        "slopes": critical_slopes(
            ctx, model=models["ramp"], slopes_deg=slopes, label=f"{label}-ramp", **kw
        ),
        "widths": critical_widths(
            ctx, model=models["gap"], widths_m=widths, label=f"{label}-gap", **kw
        ),
    }


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Check, explore, learn and sweep every body; read each body's models on the others'."""
    from afford.config import to_dict
    from afford.experiments.clutter import accuracy_rows

    sizes = ctx.sizes
    names = list(sizes["bodies"])
    bodies = {n: BODIES[n] for n in names}
    entries: dict[str, dict[str, Any]] = {}
    runs: dict[str, dict[str, Any]] = {}
    for i, name in enumerate(names):
        body = bodies[name]
        ctx.say(i, len(names), f"body {name}: checks, exploration, learning")
        checks = ctx.memo("bodies-checks", {"robot": to_dict(body)}, lambda b=body: body_checks(b))
        runs[name] = _body_run(ctx, name, body)
        entries[name] = {
            "name": name,
            "robot": to_dict(body),
            "dimensions": body_dimensions(body),
            "checks": checks,
            "episodes": runs[name]["episodes"],
            "datasets": {s: p.name for s, p in runs[name]["datasets"].items()},
            "sampler_params": {s: sampler_params(s, body) for s in SAMPLERS},
            "accuracy": {
                s: {"behaviours": accuracy_rows(learned), "mean": learned.mean}
                for s, learned in runs[name]["learned"].items()
            },
        }
    critical: dict[tuple[str, str], dict[str, Any]] = {}
    accuracy = []
    for j, scan_body in enumerate(names):
        for model_body in names:
            ctx.say(j, len(names), f"sweeps of {scan_body}, model of {model_body}")
            models = {s: fit.model for s, fit in runs[model_body]["learned"].items()}
            sweeps = _sweeps(ctx, scan_body, bodies[scan_body], models)
            critical[(model_body, scan_body)] = critical_values(
                sweeps["points"], sweeps["slopes"], sweeps["widths"]
            )
            if model_body == scan_body:
                entry = entries[scan_body]
                entry["critical"] = critical[(scan_body, scan_body)]
                entry["ratios"] = ratios(entry["critical"], entry["dimensions"])
                entry["critical_points"] = sweeps["points"]["critical_points"]
                entry["critical_slopes"] = sweeps["slopes"]
                entry["critical_widths"] = sweeps["widths"]
                continue
            for sampler in SAMPLERS:
                model = runs[model_body]["learned"][sampler].model
                row = {"model_body": model_body, "data_body": scan_body, "sampler": sampler}
                row["own_cv_accuracy"] = runs[scan_body]["learned"][sampler].mean["accuracy"]
                accuracy.append(row | cross_accuracy(model, runs[scan_body]["datasets"][sampler]))
    step = sizes["step_m"]
    resolution = {"drive_under_height": step, "aperture": 2 * step, "go_forward_depth": step}
    resolution |= {"slope": sizes["slope_step_deg"], "gap": sizes["width_step_m"]}
    summary = expected_errors(accuracy, entries, resolution)
    table = cross_rows(critical, resolution)
    results = {
        "bodies": [entries[n] for n in names],
        "cross_body": table,
        "cross_body_accuracy": accuracy,
        "cross_body_accuracy_summary": summary,
        "cross_body_directions": dict(Counter(r["direction"] for r in table)),
        "resolution": resolution,
        "scaling": scaling([entries[n] for n in names]),
        "episodes_reason": EPISODES_REASON,
        "budget": BUDGET,
        "body_choices": {
            "default": "The KURT3D-like robot of the other experiments (`RobotSpec()`).",
            **{n: " ".join(inspect.getdoc(f).split()) for n, f in BUILDERS.items()},
            "exploration": " ".join(inspect.getdoc(sampler_params).split()),
        },
    }
    # ("headline" itself is the runner's key in results.json: the same rows, under it.)
    results["headline_values"] = headline_values(entries)
    return ExperimentOutput(
        results=results,
        headline=[Headline(**h) for h in results["headline_values"]],
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: ``bodies.png`` into ``folder``, the body
    returned (:mod:`afford.experiments.bodies_plot` reads only the results)."""
    figures = save_figures(Path(folder), results)
    return Rendered(markdown=report_markdown(results, results["sizes"]), figures=figures)
