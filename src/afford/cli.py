"""The ``afford`` command line: thin wrappers that parse, call one library function and print.

Exit status: 0 on success, 2 on bad input (one line naming the field and the value), 1 on an
internal error.
"""

from __future__ import annotations

import json
import sys
from typing import Annotated, Any

import typer
from rich.console import Console

from afford.commands import acquisition, live, sensors
from afford.commands.messages import is_click, literal, usage_message
from afford.errors import InputError

app = typer.Typer(
    name="afford",
    help="Learn and perceive traversability affordances in 3D range images (Ugur & Sahin 2010).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def make_console(**options: Any) -> Console:
    """The CLI's rich console on stderr (``options``: more of :class:`rich.console.Console`'s).

    Markup, emoji codes and highlighting are off: every message carries user data (paths,
    values) that must print literally; styles are applied to :class:`rich.text.Text` pieces.
    """
    return Console(stderr=True, markup=False, emoji=False, highlight=False, **options)


console = make_console()

JsonFlag = Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout.")]


def emit(result: Any, as_json: bool, render) -> None:
    """Print ``result`` as JSON or through ``render`` (a function printing it for people)."""
    if as_json:
        sys.stdout.write(json.dumps(result, indent=2) + "\n")
    else:
        render(result)


@app.callback()
def _root() -> None:
    """Learn and perceive traversability affordances in 3D range images (Ugur & Sahin 2010)."""


@app.command()
def version(as_json: JsonFlag = False) -> None:
    """Print the versions of afford and of the packages that change results."""
    from afford import versions

    emit(versions(), as_json, lambda v: [print(f"{k} {x}") for k, x in v.items()])


# -- commands are registered below by each part of the system ---------------------------------
# (each one parses its options, calls one library function and prints; no logic here)


@app.command()
def scene(
    sampler: Annotated[
        str,
        typer.Option(
            help="clutter, hanging, ramp, gap, simple, furniture, office or office-ahead."
        ),
    ],
    out: Annotated[str, typer.Option(help="Scene JSON to write.")],
    seed: Annotated[int, typer.Option(help="Random seed (the only source of randomness).")] = 0,
    png: Annotated[str | None, typer.Option(help="Also draw the scene from above.")] = None,
    param: Annotated[
        list[str] | None, typer.Option(help="Override a sampler parameter: key=value.")
    ] = None,
    overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
    as_json: JsonFlag = False,
) -> None:
    """Sample a random scene and write it as JSON (docs/scenes.md)."""
    from afford.commands.sim import scene_command

    result = scene_command(
        sampler=sampler, seed=seed, out=out, png=png, param=param or (), overwrite=overwrite
    )
    emit(result, as_json, lambda r: print(f"{out}: {r['sampler']}, {len(r['objects'])} objects"))


@app.command()
def simulate(
    scene_path: Annotated[str, typer.Argument(metavar="SCENE", help="Scene JSON file.")],
    seed: Annotated[int, typer.Option(help="Seed of the range noise.")] = 0,
    png: Annotated[str | None, typer.Option(help="Draw the scene and the seven paths.")] = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing picture.")] = False,
    as_json: JsonFlag = False,
) -> None:
    """Run the seven move behaviours in a scene; print success, displacement and rotation."""
    from afford.commands.sim import print_outcomes, simulate_command

    result = simulate_command(scene_path, seed=seed, png=png, overwrite=overwrite)
    emit(result, as_json, lambda r: print_outcomes(r, literal))


@app.command()
def info(
    path: Annotated[str, typer.Argument(help="An exploration dataset directory.")],
    png: Annotated[str | None, typer.Option(help="Save a few range images with outcomes.")] = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing --png.")] = False,
    verify: Annotated[
        bool, typer.Option(help="Read every chunk and check its checksum first.")
    ] = False,
    as_json: JsonFlag = False,
) -> None:
    """Summarise an exploration dataset: episodes, class balance, a picture."""
    from afford.commands.data import info_command, render_info

    result = info_command(path, png=png, overwrite=overwrite, verify=verify)
    emit(result, as_json, lambda r: print(render_info(r)))


@app.command()
def learn(
    data: Annotated[
        list[str], typer.Argument(metavar="DATA...", help="Exploration datasets, learned together.")
    ],
    out: Annotated[str, typer.Option(help="Model file to write (.npz, docs/learning.md).")],
    features: Annotated[
        int, typer.Option("--features", help="Relevant features per behaviour (ReliefF top n).")
    ] = 320,
    cost: Annotated[float, typer.Option("--C", help="SVM cost C.")] = 250.0,
    search: Annotated[
        bool, typer.Option(help="Choose n and C per behaviour by cross-validation (5.1).")
    ] = False,
    cv: Annotated[int, typer.Option(help="Cross-validation folds (0: none).")] = 5,
    solver: Annotated[str, typer.Option(help="liblinear (default, fast) or libsvm.")] = "liblinear",
    iterations: Annotated[
        str,
        typer.Option(
            help="ReliefF samples m (the paper: 1000; at most max(episodes, 1000)), or 'all'."
        ),
    ] = "1000",
    seed: Annotated[int, typer.Option(help="Seed of ReliefF's draws and the folds.")] = 0,
    false_afforded_cost: Annotated[
        float,
        typer.Option(help="SVM weight of a failed outcome against an afforded one (1: paper)."),
    ] = 1.0,
    learner: Annotated[str, typer.Option(help="svm (the paper's) or hgb (boosted trees).")] = "svm",
    overwrite: Annotated[bool, typer.Option(help="Replace an existing model file.")] = False,
    as_json: JsonFlag = False,
) -> None:
    """Learn the seven behaviours' models (Algorithm 2); print cross-validated accuracy."""
    from afford.commands.learning import config_from_flags, learn_command, render_learn

    flags = dict(features=features, C=cost, solver=solver, iterations=iterations, seed=seed)
    config = config_from_flags(**flags, false_afforded_cost=false_afforded_cost, learner=learner)
    result = learn_command(
        data,
        out,
        config=config,
        search=search,
        cv=cv,
        overwrite=overwrite,
        progress=lambda message: console.print(literal(message), soft_wrap=True),
    )
    emit(result, as_json, lambda r: print(render_learn(r)))


@app.command()
def evaluate(
    model: Annotated[str, typer.Argument(metavar="MODEL", help="A model file.")],
    data: Annotated[str, typer.Argument(metavar="DATA", help="An exploration dataset.")],
    as_json: JsonFlag = False,
) -> None:
    """Accuracy, balanced accuracy and confusion per behaviour of a model on a dataset."""
    from afford.commands.learning import evaluate_command, render_evaluate

    emit(evaluate_command(model, data), as_json, lambda r: print(render_evaluate(r)))


@app.command()
def features(
    range_path: Annotated[str, typer.Argument(metavar="RANGE", help="Range image (.npy, metres).")],
    out: Annotated[str | None, typer.Option(help="Feature vector to write (.npy).")] = None,
    png: Annotated[str | None, typer.Option(help="Picture: grid layers, theta, phi.")] = None,
    grid: Annotated[int, typer.Option(help="Grid cells per side.")] = 5,
    overlap: Annotated[bool, typer.Option(help="Four half-shifted grid layers.")] = True,
    overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
    as_json: JsonFlag = False,
) -> None:
    """Compute the paper's features (3900 by default) of a range image."""
    from afford.commands.perception import features_command, render_features

    result = features_command(
        range_path, out=out, png=png, grid_size=grid, overlap=overlap, overwrite=overwrite
    )
    emit(result, as_json, lambda r: print(render_features(r)))


def progress_bar(total_label: str = "working"):
    """A rich progress bar on the CLI's console and its ``progress(done, total, message)``."""
    from afford.commands.progress import progress_bar as make_bar

    return make_bar(console, total_label)


# afford scan and explore, predict and convert (real sensor data), and the sensor group.
acquisition.register(app, emit=emit, progress_bar=progress_bar, console=console)
sensors.register(app, emit=emit, progress_bar=progress_bar)
# afford live: a ROS 2 node (Cyclone DDS, the live extra).
live.register(app, emit=emit)


@app.command()
def demo(
    out: Annotated[str, typer.Option(help="Report folder to write.")] = "afford-demo",
    train_episodes: Annotated[int, typer.Option(help="Training episodes.")] = 300,
    test_episodes: Annotated[int, typer.Option(help="Held-out episodes.")] = 100,
    scenes: Annotated[int, typer.Option(help="New scenes: prediction beside physics.")] = 3,
    seed: Annotated[int, typer.Option(help="The one seed of the whole run.")] = 0,
    workers: Annotated[int | None, typer.Option(help="Exploration processes.")] = None,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing report.")] = False,
    as_json: JsonFlag = False,
) -> None:
    """The whole loop at small scale: explore, learn, evaluate held-out, predict; a report."""
    from afford.commands.demo import config_from_flags, render_demo
    from afford.experiments.demo import run_demo
    from afford.experiments.report import ReportInterrupted

    config = config_from_flags(
        train_episodes=train_episodes,
        test_episodes=test_episodes,
        scenes=scenes,
        seed=seed,
        workers=workers,
    )
    bar, update = progress_bar("demo")
    try:
        with bar:
            report = run_demo(out, config=config, overwrite=overwrite, progress=update)
    except ReportInterrupted as stop:
        console.print(literal(str(stop)), soft_wrap=True)
        raise
    emit(report, as_json, lambda r: print(render_demo(r)))


ScaleOption = Annotated[str, typer.Option(help="quick (minutes) or paper (the paper's sizes).")]
WorkersOption = Annotated[int | None, typer.Option(help="Processes (default: the cores).")]


@app.command()
def experiment(
    name: Annotated[
        str | None, typer.Argument(metavar="NAME", help="The experiment (see --list).")
    ] = None,
    scale: ScaleOption = "quick",
    seed: Annotated[int, typer.Option(help="The one seed of the run.")] = 0,
    workers: WorkersOption = None,
    out: Annotated[
        str, typer.Option(help="Folder: the report goes to OUT/NAME, the cache to OUT/data.")
    ] = "afford-experiments",
    overwrite: Annotated[bool, typer.Option(help="Replace an existing report.")] = False,
    list_: Annotated[bool, typer.Option("--list", help="List the experiments.")] = False,
    render: Annotated[
        str | None, typer.Option(help="Rewrite DIR's report and figures from its results.json.")
    ] = None,
    as_json: JsonFlag = False,
) -> None:
    """Run one of the paper's experiments; report.md, results.json and figures in OUT/NAME."""
    from afford.commands.experiments import experiment_list, render_experiment, render_list
    from afford.experiments.report import ReportInterrupted
    from afford.experiments.runner import render_report, run_experiment

    if list_:
        emit(experiment_list(), as_json, lambda rows: print(render_list(rows)))
        return
    if name is None:
        raise InputError("NAME", None, "name an experiment, or --list them")
    if render is not None:
        done = render_report(render, name=name)
        emit(done, as_json, lambda r: print(f"{r['report']}/report.md rewritten from results.json"))
        return
    bar, update = progress_bar(name)
    try:
        with bar:
            results = run_experiment(
                name,
                scale=scale,
                seed=seed,
                out=out,
                workers=workers,
                overwrite=overwrite,
                progress=update,
            )
    except ReportInterrupted as stop:
        kept = f"what was finished stays cached in {out}/data and is reused"
        console.print(literal(f"{stop} ({kept})"), soft_wrap=True)
        raise
    emit(results, as_json, lambda r: print(render_experiment(r)))


@app.command()
def navigate(
    controller: Annotated[
        str,
        typer.Option(help="aggressive, cautious, avoid, random or oracle (docs/navigation.md)."),
    ],
    out: Annotated[str, typer.Option(help="Run folder: summary, steps, trajectory, pictures.")],
    model: Annotated[
        str | None, typer.Option(help="Model file to perceive with (default: the rooms model).")
    ] = None,
    room: Annotated[str | None, typer.Option(help="Draw a room: office.")] = None,
    scene: Annotated[str | None, typer.Option(help="Or drive in this room (scene JSON).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the room, the noise, random choices.")] = 0,
    steps: Annotated[int, typer.Option(help="Steps to drive.")] = 200,
    param: Annotated[list[str] | None, typer.Option(help="Room parameter key=value.")] = None,
    goal: Annotated[
        str | None,
        typer.Option(help="Drive to X,Y (m, room frame); the run ends within 0.35 m of it."),
    ] = None,
    learn_online: Annotated[bool, typer.Option(help="Learn from outcomes as it drives.")] = False,
    png: Annotated[bool, typer.Option(help="Draw run.png and situations.png.")] = False,
    overwrite: Annotated[bool, typer.Option(help="Replace an earlier run folder.")] = False,
    as_json: JsonFlag = False,
) -> None:
    """Drive the robot through a room with learned affordances (paper 5.5) or a baseline."""
    from afford.commands.navigation import navigate_command, render_navigate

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
            png=png,
            overwrite=overwrite,
            progress=update,
        )
    emit(summary, as_json, lambda s: print(render_navigate(s)))


@app.command()
def reproduce(
    ctx: typer.Context,
    scale: ScaleOption = "quick",
    seeds: Annotated[str, typer.Option(help="Comma-separated seeds.")] = "0,1,2",
    workers: WorkersOption = None,
    out: Annotated[str, typer.Option(help="Folder of the reproduction.")] = "afford-reproduction",
    only: Annotated[
        str | None, typer.Option(help="Comma-separated experiments (default: all).")
    ] = None,
    publish: Annotated[
        str | None, typer.Option(help="Also write DIR/reproduction.md and DIR/figures/.")
    ] = None,
    finished_only: Annotated[
        bool,
        typer.Option(
            "--finished-only", help="Run nothing: write the README from the finished reports."
        ),
    ] = False,
    overwrite: Annotated[
        bool, typer.Option(help="Replace files you changed (the README, a report, the page).")
    ] = False,
    render: Annotated[
        str | None,
        typer.Option(
            help="Run nothing: rewrite DIR's README (and the --publish page) from its results."
        ),
    ] = None,
    as_json: JsonFlag = False,
) -> None:
    """Run every experiment over the seeds; OUT/README.md sets ours beside the paper's."""
    from afford.commands.experiments import refuse_beside_render, render_reproduce
    from afford.experiments.publish import check_publish, publish_reproduction
    from afford.experiments.reproduce import parse_seeds, render_reproduction, run_reproduce

    if render is not None:
        refuse_beside_render(ctx, ["scale", "seeds", "workers", "out", "only", "finished_only"])
        done = render_reproduction(render, publish=publish, overwrite=overwrite)
        emit(done, as_json, lambda d: print(render_reproduce(d)))
        return
    if publish is not None:
        # Before any work: the page's folder, no clash with --out, no edit of the user's.
        check_publish(publish, out, overwrite=overwrite)

    names = None if only is None else [n.strip() for n in only.split(",")]
    bar, update = progress_bar("reproduce")
    try:
        with bar:
            summary = run_reproduce(
                scale=scale,
                seeds=parse_seeds(seeds),
                out=out,
                workers=workers,
                only=names,
                progress=update,
                finished_only=finished_only,
                overwrite=overwrite,
            )
    except KeyboardInterrupt:
        console.print(literal(f"interrupted: run the same command to resume {out}"))
        raise
    if publish is not None:
        summary["published"] = publish_reproduction(out, publish, overwrite=overwrite)
    emit(summary, as_json, lambda s: print(render_reproduce(s)))


def print_error(label: str, message: str) -> None:
    """Print one line ``label: message`` on stderr, ``message`` exactly as given (no markup)."""
    from rich.text import Text

    console.print(Text.assemble((f"{label}:", "red"), " ", literal(message)), soft_wrap=True)


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app, mapping bad input to exit 2 and internal errors to exit 1."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        # Without standalone mode typer *returns* the code of an Exit (Ctrl-C gives 130).
        code = app(args=argv, standalone_mode=False)
    except InputError as error:
        from afford.commands.flags import command_of, typed_field

        # Named as the user typed it (MODEL, --model, DATA), whatever the library calls it.
        field = typed_field(error.field, command_of(argv))
        print_error("error", str(InputError(field, error.value, error.reason)))
        return 2
    except (typer.Exit, SystemExit) as done:
        code = getattr(done, "exit_code", getattr(done, "code", 0))
        return int(code or 0)
    except Exception as error:  # noqa: BLE001 - the CLI's last line of defence
        if is_click(error, "NoArgsIsHelpError"):
            # A bare ``afford``: the help is the whole answer (typer has printed it already
            # when it renders help with rich; click puts it in the message), exit 2 as click's.
            if error.format_message().strip():
                sys.stderr.write(error.format_message() + "\n")
            return 2
        if is_click(error, "ClickException"):
            # Usage errors (unknown option, bad type) are bad input: one line, exit 2.
            print_error("error", usage_message(error))
            return 2
        if is_click(error, "Abort"):
            console.print("aborted")
            return 130
        print_error("internal error", f"{type(error).__name__}: {error}")
        return 1
    return code if isinstance(code, int) and not isinstance(code, bool) else 0


if __name__ == "__main__":
    raise SystemExit(main())
