"""``afford navigate``: a learned model and a controller drive the robot through a room.

Everything is checked before the run (the model and its robot body, the controller, the room or
scene, the steps, the output folder); the run folder is built beside ``--out`` and put in place
whole (:func:`afford.experiments.report.write_report`), so an interrupted run leaves nothing
half-written.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from afford._files import atomic_savefig, atomic_write_json, atomic_write_text
from afford.commands.flags import named_as_flags
from afford.commands.options import JsonFlag
from afford.commands.outputs import check_seed
from afford.commands.params import parse_sampler_params
from afford.errors import InputError

__all__ = [
    "MAX_STEPS",
    "ROOMS",
    "check_model_body",
    "navigate_command",
    "parse_goal",
    "render_navigate",
]

#: The rooms ``--room`` can draw (samplers of rooms).
ROOMS = ("office",)
#: The most steps of one run (a run of 10 000 steps takes about 15 minutes).
MAX_STEPS = 10_000


def check_model_body(saved: Any, robot: Any, scanner: Any, *, path: str) -> None:
    """Refuse a model learned for another robot body or scanner than the simulated one."""
    from afford.sim.robot import RobotSpec
    from afford.validation import from_dict, to_dict

    recorded = saved.provenance.get("robot")
    if recorded is not None:
        # The file's robot is a valid RobotSpec (its schema); a field it leaves out is the
        # default, so both are compared whole, never one with a key the other lacks.
        recorded = to_dict(from_dict(RobotSpec, recorded, where="robot"))
    if recorded is not None and recorded != to_dict(robot):
        changed = sorted(k for k, v in to_dict(robot).items() if recorded.get(k) != v)
        raise InputError(
            "--model",
            path,
            f"was learned for another robot body (differs in {', '.join(changed[:3])})",
        )
    model_scanner = saved.model.perception_configs()[1]
    if model_scanner is not None and model_scanner != scanner:
        raise InputError("--model", path, "was learned with another scanner geometry")


def parse_goal(text: str | None, scene: Any) -> tuple[float, float] | None:
    """``--goal X,Y`` (metres, the room's frame) as a pair; inside the room when there is one."""
    if text is None:
        return None
    parts = text.split(",")
    try:
        x, y = (float(v) for v in parts)
    except ValueError:
        raise InputError("--goal", text, "must be X,Y in metres (two numbers)") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InputError("--goal", text, "must be X,Y in metres (two finite numbers)")
    room = getattr(scene, "room", None)
    if room is not None and not room.contains(x, y):
        x0, x1, y0, y1 = room.bounds()
        raise InputError(
            "--goal",
            text,
            f"must lie inside the room (x in {x0:g}..{x1:g}, y in {y0:g}..{y1:g} m)",
        )
    return x, y


def _load_inputs(
    model: str | None, room: str | None, scene: str | None, params: Sequence[str], seed: int
) -> tuple[Any, Any]:
    from afford.io.scenes import load_scene
    from afford.sim.samplers import sample_scene

    saved = None
    if model is not None:
        from afford.io.models import read_model

        saved = read_model(model)
    if (room is None) == (scene is None):
        raise InputError("--room", room, "give either --room office --seed S or --scene FILE")
    if scene is not None:
        if params:
            raise InputError("--param", params[0], "applies to --room, not to --scene")
        return saved, load_scene(scene)
    if room not in ROOMS:
        raise InputError("--room", room, f"must be one of {', '.join(ROOMS)}")
    with named_as_flags({"sampler": "--room", "seed": "--seed", "params": "--param"}):
        overrides = parse_sampler_params(list(params), room)
        return saved, sample_scene(room, seed=seed, params=overrides)


def navigate_command(
    *,
    model: str | None,
    controller: str,
    out: str | os.PathLike,
    room: str | None = None,
    scene: str | None = None,
    seed: int = 0,
    steps: int = 200,
    params: Sequence[str] = (),
    goal: str | None = None,
    learn_online: bool = False,
    min_margin: float | None = None,
    png: bool = False,
    overwrite: bool = False,
    progress: Callable[[int, int, str], None] | None = None,
) -> dict[str, Any]:
    """Drive the robot with ``controller`` for ``steps`` steps; write the run folder ``out``.

    The folder holds ``summary.json`` (the numbers, the resolved configuration, versions),
    ``steps.jsonl`` (one line per step: poses, the predictions, the decision, the physics
    outcome), ``trajectory.npy`` ((T, 4): step, x, y, yaw at each control tick), ``scene.json``
    (the room as it was at the start) and, with ``png``, ``run.png`` (the path from above) and
    ``situations.png`` (the range images of marked steps).

    With ``goal`` (``"X,Y"``, metres in the room's frame) the run ends when the robot comes
    within 0.35 m of it; the summary adds ``goal_reached``, ``steps_to_goal``,
    ``path_length_m``, ``shortest_path_m`` (the shortest collision-free path for the robot's
    width among the static objects) and ``spl``.

    With ``learn_online`` every executed behaviour's physics outcome updates its model as the
    robot drives (:class:`afford.learning.online.OnlineLearner`, svm models only); the summary
    adds ``online`` (examples, updates) and, with ``png``, ``learning.png`` draws the failures
    per 100 m over the run (``failure_curve``, in every summary).

    With ``min_margin`` a behaviour counts as afforded only where the model's margin is above
    it (:class:`afford.envs.rollout.ControllerPolicy`; 0 is the model's own prediction). By
    default a packaged model drives with its threshold
    (:data:`afford.io.pretrained.NAVIGATION_MIN_MARGIN`: 1.5 for ``rooms``), any other with 0.

    Raises
    ------
    InputError
        Naming the flag: an unknown controller, a model for another body, a bad model, a bad
        room, scene, seed, step count or goal, an output that exists (without ``overwrite``).
    """
    from afford import versions
    from afford.control.policies import make_controller
    from afford.envs.metrics import summarise
    from afford.envs.rollout import ControllerPolicy, SituationPicker, run_navigation
    from afford.envs.traverse import TraverseEnv
    from afford.experiments.report import write_report
    from afford.geometry import ScannerSpec
    from afford.io.scenes import save_scene
    from afford.jsondata import json_ready
    from afford.sensors import sensor_to_dict
    from afford.sim.robot import RobotSpec
    from afford.validation import to_dict

    seed = check_seed(seed, below=2**63)
    if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= MAX_STEPS:
        raise InputError("--steps", steps, f"must be a whole number in 1..{MAX_STEPS}")
    with named_as_flags({"controller": "--controller"}):
        policy_controller = make_controller(controller, seed=seed)
    needs_model = "prediction" in policy_controller.needs
    if needs_model and model is None:
        # The packaged rooms models (afford.io.pretrained): simple objects and near-pose office
        # episodes. Boosted trees drive office rooms best (docs/navigation.md); learning online
        # updates linear models, so with it the SVM one.
        model = "rooms-svm" if learn_online else "rooms"
    saved, the_scene = _load_inputs(model, room, scene, params, seed)
    the_goal = parse_goal(goal, the_scene)
    robot, scanner = RobotSpec(), ScannerSpec()
    if saved is not None:
        # The sensor the model was learned with is the one the robot drives with.
        scanner = saved.model.perception_configs()[1] or scanner
        check_model_body(saved, robot, scanner, path=str(model))
        if not isinstance(scanner, ScannerSpec):
            with named_as_flags({"controller": "--controller"}):
                policy_controller = make_controller(controller, seed=seed, scanner=scanner)
    learner = None
    if learn_online:
        from afford.learning.online import OnlineLearner

        if "prediction" not in policy_controller.needs:
            raise InputError(
                "--learn-online", controller, "needs a controller that perceives with a model"
            )
        learner = OnlineLearner(saved.model)
    if min_margin is None:
        from afford.io.pretrained import navigation_min_margin

        min_margin = navigation_min_margin(model)
    with named_as_flags({"min_margin": "--min-margin"}):
        policy = ControllerPolicy(
            policy_controller,
            None if saved is None else saved.model,
            learner=learner,
            scanner=scanner,
            min_margin=min_margin,
        )
    env = TraverseEnv(
        scene=the_scene,
        max_steps=steps,
        actions="headings",
        oracle="physics" in policy_controller.needs,
        goal=the_goal,
        robot=robot,
        scanner=scanner,
    )
    config = {
        "controller": controller,
        "model": None if model is None else str(model),
        "model_training": None if saved is None else saved.provenance.get("training"),
        "room": room,
        "scene_file": None if scene is None else str(scene),
        "params": list(params),
        "seed": seed,
        "steps": steps,
        "goal": None if the_goal is None else list(the_goal),
        "goal_radius_m": env.goal_radius_m,
        "learn_online": bool(learn_online),
        "online_aggressiveness": None if learner is None else learner.aggressiveness,
        "min_margin": policy.min_margin,
        "recovery_deg": env.recovery_deg,
        "backoff_m": env.backoff_m,
        "robot": to_dict(robot),
        "scanner": sensor_to_dict(scanner),
        "sim": to_dict(env.sim_config),
    }

    def step_done(record: Any) -> None:
        if progress is not None:
            progress(record.step + 1, steps, f"step {record.step + 1}: {record.reason}")

    def build(folder: Path) -> dict[str, Any]:
        run = run_navigation(
            env,
            policy,
            seed=seed,
            steps=steps,
            on_step=step_done,
            keep_image=SituationPicker(),
        )
        shortest = None
        if the_goal is not None:
            from afford.sim.occupancy import goal_shortest_path_m

            shortest = goal_shortest_path_m(the_scene, the_goal, robot, env.goal_radius_m)
        summary = summarise(run, footprint_m=robot.footprint_m, shortest_path_m=shortest)
        if learner is not None:
            summary["online"] = {"examples": learner.examples, "updates": learner.updates}
        summary["out"] = str(out)
        summary["config"] = config
        summary["versions"] = versions()
        save_scene(run.scene, folder / "scene.json")
        lines = [json.dumps(json_ready(r.as_dict())) for r in run.steps]
        atomic_write_text(folder / "steps.jsonl", "".join(line + "\n" for line in lines))
        ticks = [
            np.column_stack([np.full(len(r.trajectory), r.step), r.trajectory])
            for r in run.steps
            if len(r.trajectory)
        ]
        trajectory = np.concatenate(ticks) if ticks else np.zeros((0, 4))
        np.save(folder / "trajectory.npy", trajectory.astype(np.float64))
        if png:
            _pictures(folder, run, robot, scanner)
            if learner is not None:
                from afford.envs.plot import curve_figure

                atomic_savefig(folder / "learning.png", curve_figure(summary), dpi=110)
        atomic_write_json(folder / "summary.json", json_ready(summary))
        return summary

    return write_report(
        out, build, overwrite=overwrite, what="an afford navigation run", experiment="navigation"
    )


def _pictures(folder: Path, run: Any, robot: Any, scanner: Any) -> None:
    from afford.envs.plot import run_figure, situations_figure

    marks = sorted(run.images)
    atomic_savefig(folder / "run.png", run_figure(run, robot=robot, marks=marks), dpi=130)
    if marks:
        records = [run.steps[k] for k in marks]
        figure = situations_figure(
            [run.images[k] for k in marks],
            [r.considered for r in records],
            [None if r.kind == "recovery" else r.rotate_deg for r in records],
            titles=[f"({n}) step {r.step}: {r.kind}, {r.reason}" for n, r in enumerate(records, 1)],
            scanner=scanner,
        )
        atomic_savefig(folder / "situations.png", figure, dpi=110)


def render_navigate(summary: dict[str, Any]) -> str:
    """The run's numbers for people."""
    wrong = summary["wrong_predictions_acted_on"]

    def rate(key: str) -> str:
        value = summary[f"{key}_per_100m"]
        return "" if value is None else f" ({value:.1f} per 100 m)"

    lines = [
        f"{summary['config']['controller']}: {summary['steps']} steps, "
        f"{summary['distance_m']:.2f} m travelled, {summary['area_covered_m2']:.2f} m^2 covered",
        f"  failed moves {summary['move_failures']}{rate('move_failures')}, "
        f"failed recoveries {summary['recovery_failures']}{rate('recovery_failures')}"
        + ("" if wrong is None else f", wrong predictions acted on {wrong}"),
        f"  nothing afforded on {summary['nothing_afforded_steps']} steps; "
        f"pushed out of the way: {summary['pushed_objects']}"
        + (" ; the robot tipped over or fell" if summary["terminated"] else ""),
    ]
    if summary.get("online") is not None:
        online = summary["online"]
        lines.append(
            f"  learned while driving: {online['examples']} examples, "
            f"{online['updates']} updates of the model"
        )
    if summary.get("goal") is not None:
        gx, gy = summary["goal"]
        shortest, score = summary["shortest_path_m"], summary["spl"]
        lines.append(
            f"  goal ({gx:g}, {gy:g}): "
            + (
                f"reached in {summary['steps_to_goal']} steps"
                if summary["goal_reached"]
                else "not reached"
            )
            + f", path {summary['path_length_m']:.2f} m"
            + ("" if shortest is None else f", shortest {shortest:.2f} m")
            + ("" if score is None else f", SPL {score:.2f}")
        )
    lines.append(f"run: {summary['out']}")
    return "\n".join(lines)


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford navigate`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

    @app.command()
    def navigate(
        controller: Annotated[
            str,
            typer.Option(
                help="aggressive, cautious, avoid, random or oracle (docs/navigation.md)."
            ),
        ],
        out: Annotated[str, typer.Option(help="Run folder: summary, steps, trajectory, pictures.")],
        model: Annotated[
            str | None, typer.Option(help="Model file to perceive with (default: the rooms model).")
        ] = None,
        room: Annotated[str | None, typer.Option(help="Draw a room: office.")] = None,
        scene: Annotated[
            str | None, typer.Option(help="Or drive in this room (scene JSON).")
        ] = None,
        seed: Annotated[int, typer.Option(help="Seed of the room, the noise, random choices.")] = 0,
        steps: Annotated[int, typer.Option(help="Steps to drive.")] = 200,
        param: Annotated[list[str] | None, typer.Option(help="Room parameter key=value.")] = None,
        goal: Annotated[
            str | None,
            typer.Option(help="Drive to X,Y (m, room frame); the run ends within 0.35 m of it."),
        ] = None,
        learn_online: Annotated[
            bool, typer.Option(help="Learn from outcomes as it drives.")
        ] = False,
        min_margin: Annotated[
            float | None,
            typer.Option(
                help="Afforded only where the model's margin is above this "
                "(default: 1.5 for the rooms model, else 0)."
            ),
        ] = None,
        png: Annotated[bool, typer.Option(help="Draw run.png and situations.png.")] = False,
        overwrite: Annotated[bool, typer.Option(help="Replace an earlier run folder.")] = False,
        as_json: JsonFlag = False,
    ) -> None:
        """Drive the robot through a room with learned affordances (paper 5.5) or a baseline."""
        bar, update = progress_bar("navigate")
        with bar:
            summary = navigate_command(
                model=model,
                controller=controller,
                out=out,
                room=room,
                scene=scene,
                seed=seed,
                steps=steps,
                params=param or (),
                goal=goal,
                learn_online=learn_online,
                min_margin=min_margin,
                png=png,
                overwrite=overwrite,
                progress=update,
            )
        emit(summary, as_json, lambda s: print(render_navigate(s)))
