"""``afford experiment`` and ``afford reproduce``: the text the terminal shows.

The experiments themselves are :mod:`afford.experiments` (``runner.run_experiment``,
``reproduce.run_reproduce``); they print nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import typer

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
