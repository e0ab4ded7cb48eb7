"""``afford experiment`` and ``afford reproduce``: the text the terminal shows.

The experiments themselves are :mod:`afford.experiments` (``runner.run_experiment``,
``reproduce.run_reproduce``); they print nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Annotated, Any

import typer

from afford.commands.messages import literal
from afford.commands.options import JsonFlag
from afford.errors import InputError
from afford.experiments.formatting import format_value
from afford.experiments.registry import EXPERIMENTS

__all__ = [
    "experiment_list",
    "refuse_beside_render",
    "render_experiment",
    "render_list",
    "render_reproduce",
]


def experiment_list() -> list[dict[str, str]]:
    """The registered experiments: name, paper section, title."""
    return [{"name": e.name, "section": e.section, "title": e.title} for e in EXPERIMENTS.values()]


def render_list(rows: list[dict[str, str]]) -> str:
    """One line per experiment."""
    width = max(len(r["name"]) for r in rows)
    return "\n".join(f"{r['name']:<{width}}  {r['title']} ({r['section']})" for r in rows)


def render_experiment(results: dict[str, Any]) -> str:
    """The headline numbers beside the paper's, and where the report is."""
    lines = [f"{results['experiment']} ({results['scale']}, seed {results['seed']}):"]
    for row in results["headline"]:
        paper = format_value(row["paper"], row["unit"])
        paper = "" if row["paper"] is None else f"  (paper {paper})"
        lines.append(f"  {row['name']}: {format_value(row['ours'], row['unit'])}{paper}")
    lines.append(f"report: {results['report']}/report.md ({results['wall_s']:.0f} s)")
    return "\n".join(lines)


def render_reproduce(summary: dict[str, Any]) -> str:
    """Per experiment its headline means, and where the README is (``run_reproduce``'s, or
    ``render_reproduction``'s: ``rendered_s``)."""
    lines = []
    for name, entry in summary["experiments"].items():
        parts = [
            f"{row['name']} {format_value(row['mean'], row['unit'])}" for row in entry["headline"]
        ]
        lines.append(f"{name}: " + "; ".join(parts))
    if summary["skipped"] and "rendered_s" not in summary:  # a render runs nothing
        lines.append(f"already complete, not rerun: {', '.join(summary['skipped'])}")
    if summary.get("missing"):
        lines.append(f"not finished, left out: {', '.join(summary['missing'])}")
    if "rendered_s" in summary:
        published = summary.get("published")
        page = "" if published is None else f" and {published['page']}"
        lines.append(
            f"README: {summary['out']}/README.md{page} rewritten from the runs' results.json "
            f"({summary['rendered_s']:.1f} s)"
        )
    else:
        lines.append(f"README: {summary['out']}/README.md ({summary['wall_s']:.0f} s)")
    return "\n".join(lines)


def refuse_beside_render(ctx: typer.Context, names: Sequence[str]) -> None:
    """Refuse the options ``names`` (parameter names) if the command line gave one beside
    ``--render``, which re-renders a reproduction as its run recorded it and runs nothing.

    Raises
    ------
    InputError
        On the first such option, as the user typed it.
    """
    by_name = {param.name: param for param in ctx.command.params}
    for name in names:
        # By name: typer's click may be its own copy, with its own ParameterSource.
        source = getattr(ctx.get_parameter_source(name), "name", "DEFAULT")
        if source not in ("DEFAULT", "DEFAULT_MAP"):
            flag = by_name[name].opts[0]
            value = ctx.params.get(name)
            reason = "cannot be given with --render (it renders the folder as its run recorded it)"
            raise InputError(flag, value, reason)


ScaleOption = Annotated[str, typer.Option(help="quick (minutes) or paper (the paper's sizes).")]
WorkersOption = Annotated[int | None, typer.Option(help="Processes (default: the cores).")]


def register(app: typer.Typer, *, emit: Callable, progress_bar: Callable, console: Any) -> None:
    """Add ``afford experiment`` and ``afford reproduce`` to the CLI's ``app``.

    ``emit(result, as_json, render)`` prints a result, ``progress_bar(label)`` makes the CLI's
    progress bar, ``console`` is its rich console on stderr (all :mod:`afford.cli`'s).
    """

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
        from afford.experiments.report import ReportInterrupted
        from afford.experiments.runner import render_report, run_experiment

        if list_:
            emit(experiment_list(), as_json, lambda rows: print(render_list(rows)))
            return
        if name is None:
            raise InputError("NAME", None, "name an experiment, or --list them")
        if render is not None:
            done = render_report(render, name=name)
            emit(
                done,
                as_json,
                lambda r: print(f"{r['report']}/report.md rewritten from results.json"),
            )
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
    def reproduce(
        ctx: typer.Context,
        scale: ScaleOption = "quick",
        seeds: Annotated[str, typer.Option(help="Comma-separated seeds.")] = "0,1,2",
        workers: WorkersOption = None,
        out: Annotated[
            str, typer.Option(help="Folder of the reproduction.")
        ] = "afford-reproduction",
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
