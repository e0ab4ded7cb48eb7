"""``navigation`` (paper 5.5, Figures 10-13): the learned affordances drive the robot through
office rooms, aggressive and cautious, beside an obstacle avoider, a random walker and the
oracle that knows what physics will allow.

The model is the clutter model of 5.1 (the same cached dataset and settings as the ``clutter``
experiment at this scale): the robot never interacted with furniture. Every controller drives
in the same rooms from the same start with the same scanner noise (room ``k`` of a run with
seed ``s`` is ``office`` drawn from ``scene_seed(s, "navigation-room", k)``), for the same
number of steps; a run ends early only if the robot tips over or falls. The numbers per run
are :func:`afford.envs.metrics.summarise`'s; the report gives their mean and spread over rooms.

The runs the figures draw (room 0 by the aggressive and the cautious controller, the ball
passage by each goal controller) are driven again with every step kept and written beside
``results.json`` (:mod:`afford.experiments.navigation_report`'s ``DRAWN_FILE``), from which
:func:`render` redraws the report without any physics.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.config import LearnedConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.navigation_goals import (
    GOAL_CONTROLLERS,
    GOAL_MIN_DISTANCE_M,
    ball_passage,
    goal_table,
    passage_table,
    run_goal,
)
from afford.experiments.navigation_report import (
    DRAWN_FILE,
    ROOM_RUNS,
    drawn_data,
    save_drawn,
)
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import PositiveInt, frozen

__all__ = ["CONTROLLERS", "METRICS", "SIZES", "NavigationConfig", "render", "run", "run_room"]


@frozen
class NavigationConfig(LearnedConfig):
    """The model (:class:`LearnedConfig`, the ``clutter`` experiment's, so its cache is shared)
    and the runs in office rooms.

    Attributes
    ----------
    rooms : int
        Rooms each controller explores.
    steps : int
        Motions per room.
    goal_rooms : int
        Rooms of the runs towards a goal.
    goal_steps : int
        Motions per goal run.
    passage_steps : int
        Motions of the ball passage.
    """

    rooms: PositiveInt
    steps: PositiveInt
    goal_rooms: PositiveInt
    goal_steps: PositiveInt
    passage_steps: PositiveInt


#: The config per scale.
SIZES: dict[str, NavigationConfig] = {
    "quick": NavigationConfig(
        episodes=200,
        n_relevant=160,
        C=250.0,
        cv=5,
        rooms=2,
        steps=12,
        goal_rooms=1,
        goal_steps=6,
        passage_steps=8,
    ),
    "paper": NavigationConfig(
        episodes=5000,
        n_relevant=320,
        C=250.0,
        cv=5,
        rooms=20,
        steps=200,
        goal_rooms=10,
        goal_steps=80,
        passage_steps=25,
    ),
}

#: The controllers compared, in the table's order.
CONTROLLERS = ("aggressive", "cautious", "avoid", "random", "oracle")

#: The numbers of a run set side by side: key, heading, unit.
METRICS = (
    ("distance_m", "distance", "m"),
    ("collisions", "collisions", ""),
    ("collisions_per_100m", "collisions per 100 m", ""),
    ("move_failures_per_100m", "failed moves per 100 m", ""),
    ("recovery_failures_per_100m", "failed recoveries per 100 m", ""),
    ("wrong_predictions_acted_on", "wrong predictions acted on", ""),
    ("nothing_afforded_steps", "steps with nothing afforded", ""),
    ("pushed_objects", "objects pushed aside", ""),
    ("area_covered_m2", "area covered", "m^2"),
    ("terminated", "tipped or fell", ""),
)

ROOM_LABEL = "navigation-room"


def run_room(
    task: tuple[int, int, str, str | None, int, bool],
) -> dict[str, Any]:
    """One run: ``(room index, room seed, controller, model file, steps, keep)``; its summary
    (and, with ``keep``, the run itself under ``"run"``)."""
    from afford.control.policies import make_controller
    from afford.envs.metrics import summarise
    from afford.envs.rollout import ControllerPolicy, SituationPicker, run_navigation
    from afford.envs.traverse import TraverseEnv
    from afford.io.models import load_model

    room, room_seed, name, model_path, steps, keep = task
    controller = make_controller(name, seed=room_seed)
    model = None if model_path is None else load_model(model_path)
    policy = ControllerPolicy(controller, model if "prediction" in controller.needs else None)
    env = TraverseEnv(max_steps=steps, actions="headings", oracle="physics" in controller.needs)
    run = run_navigation(
        env, policy, seed=room_seed, steps=steps, keep_image=SituationPicker() if keep else None
    )
    summary = summarise(run, footprint_m=env.robot.footprint_m)
    summary["room"] = room
    if keep:
        summary["run"] = run
    return summary


def start_accuracy(model: Any, room_seeds: Sequence[int]) -> dict[str, Any]:
    """The model's predictions at each room's start pose against the physics' truth there
    (each behaviour tried from the start, as the oracle does): how well the clutter model
    perceives in rooms it was never trained in.

    Returns
    -------
    dict
        ``accuracy``, ``true_rate``, ``predicted_rate`` (per behaviour, lists of 7),
        ``false_afforded`` and ``missed`` (counts over rooms and behaviours), ``rooms``.
    """
    from afford.envs.traverse import TraverseEnv

    predicted, truth = [], []
    for room_seed in room_seeds:
        env = TraverseEnv(max_steps=1)
        observation, _ = env.reset(seed=int(room_seed))
        predicted.append(np.asarray(model.predict_image(observation), dtype=bool))
        truth.append(env.sim.try_behaviours())
    p, t = np.array(predicted), np.array(truth)
    return {
        "rooms": len(room_seeds),
        "accuracy": (p == t).mean(axis=0).tolist(),
        "mean_accuracy": float((p == t).mean()),
        "true_rate": t.mean(axis=0).tolist(),
        "predicted_rate": p.mean(axis=0).tolist(),
        "false_afforded": int((p & ~t).sum()),
        "missed": int((~p & t).sum()),
    }


def _spread(values: Sequence[Any]) -> dict[str, Any]:
    numbers = [float(v) for v in values if v is not None]
    if not numbers:
        return {"mean": None, "std": None, "n": 0}
    return {"mean": float(np.mean(numbers)), "std": float(np.std(numbers)), "n": len(numbers)}


def _summaries(ctx: ExperimentContext, model_path: str) -> list[dict[str, Any]]:
    """Every (room, controller) run's summary, each cached on its own (a killed run resumes)."""
    from afford.experiments.sweeps import scene_seed

    sizes = ctx.sizes
    tasks = [
        (room, scene_seed(ctx.seed, ROOM_LABEL, room), name, model_path, sizes["steps"], False)
        for room in range(sizes["rooms"])
        for name in CONTROLLERS
    ]
    jobs = [
        (
            f"navigation-{task[2]}-room{task[0]}",
            {"room_seed": task[1], "controller": task[2], "steps": task[4], "sizes": sizes},
            task,
        )
        for task in tasks
    ]
    # Cached as each finishes (not in order): a killed run keeps every finished room.
    return ctx.memo_map(run_room, jobs, "navigating")


def _goal_summaries(ctx: ExperimentContext, model_path: str) -> tuple[list, list]:
    """The goal runs in the first ``goal_rooms`` rooms and the ball passage's, every
    controller of :data:`GOAL_CONTROLLERS`, each cached on its own."""
    from afford.experiments.sweeps import scene_seed

    sizes = ctx.sizes
    keys = {"sizes": sizes, "goal": "drawn"}
    rooms = [
        (
            f"navigation-goal-{name}-room{room}",
            {"room_seed": scene_seed(ctx.seed, ROOM_LABEL, room), "controller": name, **keys},
            (
                room,
                scene_seed(ctx.seed, ROOM_LABEL, room),
                name,
                model_path,
                sizes["goal_steps"],
                None,
                False,
            ),
        )
        for room in range(sizes["goal_rooms"])
        for name in GOAL_CONTROLLERS
    ]
    passage = [
        (
            f"navigation-passage-{name}",
            {"controller": name, "seed": ctx.seed, **keys},
            (0, ctx.seed, name, model_path, sizes["passage_steps"], ball_passage(), False),
        )
        for name in GOAL_CONTROLLERS
    ]
    return ctx.memo_map(run_goal, rooms, "to goals"), ctx.memo_map(run_goal, passage, "passage")


def _drawn_runs(ctx: ExperimentContext, model_path: str) -> dict[str, Any]:
    """The runs the figures draw, driven again (the runs are deterministic) keeping what the
    summaries leave out: the ball passage by every goal controller, and room 0 by the
    aggressive and the cautious one with the scans of the marked situations (Figures 11-13)."""
    from afford.experiments.sweeps import scene_seed

    sizes = ctx.sizes
    runs = {}
    for name in GOAL_CONTROLLERS:
        task = (0, ctx.seed, name, model_path, sizes["passage_steps"], ball_passage(), True)
        runs[f"passage-{name}"] = run_goal(task)["run"]
    seed0 = scene_seed(ctx.seed, ROOM_LABEL, 0)
    for name, _ in ROOM_RUNS:
        runs[name] = run_room((0, seed0, name, model_path, sizes["steps"], True))["run"]
    return runs


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Learn the clutter model, drive every controller in every room, and again the runs that
    Figures 11-13 draw (kept in the folder's drawn runs)."""
    from afford.envs.metrics import per_100m
    from afford.envs.traverse import GOAL_RADIUS_M
    from afford.experiments.clutter import learn_sampler
    from afford.experiments.sweeps import scene_seed

    sizes = ctx.sizes
    dataset, learned, _ = learn_sampler(ctx, "clutter")
    summaries = _summaries(ctx, str(learned.path))
    room_seeds = [scene_seed(ctx.seed, ROOM_LABEL, k) for k in range(sizes["rooms"])]
    start = ctx.memo(
        "navigation-start-accuracy",
        {"room_seeds": room_seeds, "sizes": sizes},
        lambda: start_accuracy(learned.model, room_seeds),
    )
    rows: dict[str, dict[str, Any]] = {}
    for name in CONTROLLERS:
        runs = [s for s in summaries if s["controller"] == name]
        distance = sum(s["distance_m"] for s in runs)
        rows[name] = {
            "per_room": {key: _spread([s[key] for s in runs]) for key, _, _ in METRICS},
            **{
                f"pooled_{key}_per_100m": per_100m(sum(s[key] for s in runs), distance)
                for key in ("collisions", "move_failures", "recovery_failures")
            },
            "runs": [{k: v for k, v in s.items() if k != "run"} for s in runs],
        }
    goal_runs, passage_runs = _goal_summaries(ctx, str(learned.path))
    _, goal_numbers = goal_table(goal_runs)
    _, passage_numbers = passage_table(passage_runs)
    drawn, arrays = drawn_data(_drawn_runs(ctx, str(learned.path)))
    save_drawn(ctx.folder, arrays)

    def mean(name: str, key: str) -> float | None:
        return rows[name]["per_room"][key]["mean"]

    headline = [
        Headline(name="aggressive: distance", unit="m", ours=mean("aggressive", "distance_m")),
        Headline(
            name="aggressive: collisions per 100 m",
            unit="",
            ours=rows["aggressive"]["pooled_collisions_per_100m"],
        ),
        Headline(
            name="cautious: collisions per 100 m",
            unit="",
            ours=rows["cautious"]["pooled_collisions_per_100m"],
        ),
        Headline(
            name="avoid: collisions per 100 m",
            unit="",
            ours=rows["avoid"]["pooled_collisions_per_100m"],
        ),
        Headline(name="avoid: distance", unit="m", ours=mean("avoid", "distance_m")),
        Headline(name="model accuracy at the rooms' starts", unit="%", ours=start["mean_accuracy"]),
        Headline(name="oracle: distance", unit="m", ours=mean("oracle", "distance_m")),
        Headline(
            name="aggressive: objects pushed aside",
            unit="",
            ours=mean("aggressive", "pushed_objects"),
        ),
    ]
    results = {
        "dataset": dataset.name,
        "model_accuracy": learned.mean["accuracy"],
        "controllers": rows,
        "room_seeds": room_seeds,
        "start_accuracy": start,
        "goals": {
            "per_controller": goal_numbers,
            "runs": goal_runs,
            "goal_radius_m": GOAL_RADIUS_M,
            "min_distance_m": GOAL_MIN_DISTANCE_M,
        },
        "passage": {"per_controller": passage_numbers, "runs": passage_runs},
        "drawn": drawn,
        # Read by render beside results.json: the drawn runs are too large for it.
        "data_files": [DRAWN_FILE],
    }
    return ExperimentOutput(
        results=results,
        headline=headline,
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` and the folder's drawn runs
    (:data:`~afford.experiments.navigation_report.DRAWN_FILE`) alone: the figures into
    ``folder``, the body returned."""
    from afford.experiments.navigation_report import report

    markdown, figures = report(results, Path(folder), controllers=CONTROLLERS, metrics=METRICS)
    return Rendered(markdown=markdown, figures=figures)
