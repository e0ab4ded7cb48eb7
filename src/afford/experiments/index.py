"""``afford reproduce``'s index: its summary and README from the runs' results alone.

The index is one more unit of the experiment framework. Its results are the record of the
``reproduce`` call (scale, seeds, ``--only``, ``--finished-only``, the runs skipped and missing,
the call's wall time and versions) and every run's ``results.json``; :func:`summarise` puts them
together as the reproduction's ``results.json`` (each experiment's headline over its seeds:
:func:`aggregate_runs`), and :func:`render_index` renders it, pure, as the text of
``results.json`` and ``README.md``. ``run_reproduce`` (which runs the experiments) and
``render_reproduction`` (which runs nothing: ``afford reproduce --render DIR``) both write the
index through it, so a committed README re-renders byte for byte from its runs' results. The
published page is :func:`afford.experiments.publish.render_page`'s, from the same summary.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Mapping, Sequence
from typing import Any

from afford.experiments.formatting import format_value
from afford.experiments.registry import get_experiment
from afford.jsondata import json_ready

__all__ = [
    "RECORD_KEYS",
    "aggregate_runs",
    "readme_header",
    "readme_section",
    "render_index",
    "render_readme",
    "summarise",
]

#: The record of a ``reproduce`` call that its summary keeps beside the experiments (which its
#: runs' results give), in the summary's order (``experiments`` after ``finished_only``).
#: ``only``, ``finished_only`` and ``missing`` may be absent (a summary of an older afford).
RECORD_KEYS = (
    "scale",
    "seeds",
    "only",
    "finished_only",
    "skipped",
    "missing",
    "wall_s",
    "versions",
)
_OPTIONAL = frozenset({"only", "finished_only", "missing"})


def aggregate_runs(name: str, runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """One experiment over its seeds.

    Parameters
    ----------
    name : str
        The experiment (its module's ``across_seeds``, where it has one, adds its part).
    runs : sequence of mapping
        Each seed's ``results.json``, in seed order.

    Returns
    -------
    dict
        Each headline row's paper value, mean, standard deviation and values; the seeds,
        commands, wall times, the first seed's figures, the reports and ``across_seeds``
        (Markdown, or None with one seed).
    """
    seeds = [int(r["seed"]) for r in runs]
    rows = []
    for i, head in enumerate(runs[0]["headline"]):
        values = [r["headline"][i]["ours"] for r in runs if i < len(r["headline"])]
        finite = [float(v) for v in values if v is not None and math.isfinite(float(v))]
        mean = statistics.fmean(finite) if finite else None
        # statistics' exact sums: equal values have a spread of exactly 0, not a rounding residue.
        spread = statistics.stdev(finite) if len(finite) > 1 else None
        rows.append(
            {
                "name": head["name"],
                "unit": head["unit"],
                "paper": head["paper"],
                "mean": mean,
                "std": spread,
                "values": values,
            }
        )
    first = runs[0]
    across = getattr(get_experiment(name).load(), "across_seeds", None)
    return {
        "seeds": seeds,
        "title": first["title"],
        "section": first["section"],
        "headline": rows,
        "commands": [r["command"] for r in runs],
        "wall_s": [r["wall_s"] for r in runs],
        "figures": [f"runs/seed-{seeds[0]}/{name}/{f}" for f in first["figures"]],
        "reports": [f"runs/seed-{s}/{name}/report.md" for s in seeds],
        "across_seeds": across(list(runs)) if across is not None and len(runs) > 1 else None,
    }


def summarise(
    record: Mapping[str, Any], runs: Mapping[str, Sequence[Mapping[str, Any]]]
) -> dict[str, Any]:
    """A reproduction's summary (its ``results.json``) from the call's record and the runs.

    Parameters
    ----------
    record : mapping
        The call: :data:`RECORD_KEYS` (a recorded summary will do: its ``experiments`` are
        not read). An optional key it lacks is left out of the summary too.
    runs : mapping of str to sequence of mapping
        Per experiment, in the summary's order, each finished seed's ``results.json`` in seed
        order; an experiment without any is left out.

    Returns
    -------
    dict
        Plain JSON data: the record with ``experiments`` (:func:`aggregate_runs` of each).

    Raises
    ------
    KeyError
        ``record`` lacks a key that is not optional.
    """
    experiments = {name: aggregate_runs(name, own) for name, own in runs.items() if own}
    summary: dict[str, Any] = {}
    for key in RECORD_KEYS:
        if key in record or key not in _OPTIONAL:
            summary[key] = record[key]
        if key == "finished_only":
            summary["experiments"] = experiments
    return json_ready(summary, where="reproduce")


def render_index(summary: Mapping[str, Any]) -> dict[str, str]:
    """The reproduction's index, pure: ``results.json`` and ``README.md`` as text.

    Parameters
    ----------
    summary : mapping
        :func:`summarise`'s (or a reproduction's ``results.json`` as read).

    Returns
    -------
    dict of str to str
        ``{"results.json": ..., "README.md": ...}``, in the order they are written.
    """
    return {
        "results.json": json.dumps(summary, indent=2) + "\n",
        "README.md": render_readme(summary),
    }


def readme_header(summary: Mapping[str, Any]) -> str:
    """The title of a reproduction's README and the command that made it."""
    seeds = ", ".join(str(s) for s in summary["seeds"])
    packages = ", ".join(f"{k} {v}" for k, v in summary["versions"].items())
    return "\n".join(
        [
            "# afford: the paper's experiments, reproduced",
            "",
            f"Scale `{summary['scale']}`, seeds {seeds}. Ours: mean ± standard deviation over "
            "the seeds, then the value of each seed. Made by",
            "",
            "```",
            f"afford reproduce --scale {summary['scale']} --seeds {seeds.replace(' ', '')}"
            + ("" if not summary.get("only") else f" --only {','.join(summary['only'])}")
            + (" --finished-only" if summary.get("finished_only") else ""),
            "```",
            "",
            *(
                [f"Not finished yet, so not in this page: {', '.join(summary['missing'])}.", ""]
                if summary.get("missing")
                else []
            ),
            f"Versions: {packages}. Wall time of the experiments, summed over the seeds: "
            f"{_experiments_wall(summary):.0f} s (datasets explored inside an experiment "
            "count in its time; datasets it found in the cache do not). This call: "
            f"{summary['wall_s']:.0f} s (reports already complete are not rerun).",
            "",
        ]
    )


def _experiments_wall(summary: Mapping[str, Any]) -> float:
    return sum(sum(e["wall_s"]) for e in summary["experiments"].values())


def readme_section(
    name: str,
    entry: Mapping[str, Any],
    seeds: Sequence[int],
    *,
    figures: bool = True,
    reports: bool = True,
) -> str:
    """One experiment's part of the README: its headline beside the paper's over the seeds
    (``entry["seeds"]``, its finished ones, where given; else ``seeds``)."""
    own = entry.get("seeds", seeds)
    lines = [f"## {name}: {entry['title']} ({entry['section']})", ""]
    if list(own) != list(seeds):
        lines += [f"Seeds finished: {', '.join(str(s) for s in own)}.", ""]
    lines += ["| quantity | paper | ours | per seed |", "|---|---:|---:|---|"]
    for row in entry["headline"]:
        ours = format_value(row["mean"], row["unit"])
        if row["std"] is not None:
            spread = 100 * row["std"] if row["unit"] == "%" else row["std"]
            ours += f" ± {spread:.2g}"
        per_seed = ", ".join(format_value(v, row["unit"]) for v in row["values"])
        lines.append(
            f"| {row['name']} | {format_value(row['paper'], row['unit'])} | {ours} | {per_seed} |"
        )
    lines.append("")
    if entry.get("across_seeds"):
        lines += [entry["across_seeds"].rstrip("\n"), ""]
    if figures:
        for figure in entry["figures"]:
            lines += [f"![{name}]({figure})", ""]
    walls = ", ".join(f"{w:.0f} s" for w in entry["wall_s"])
    if reports:
        pairs = zip(own, entry["reports"], strict=True)
        links = ", ".join(f"[seed {s}]({r})" for s, r in pairs)
        lines += [f"Reports: {links}. Wall time per seed: {walls}.", ""]
    else:
        lines += [f"Wall time per seed: {walls}.", ""]
    return "\n".join(lines)


def render_readme(summary: Mapping[str, Any]) -> str:
    """A reproduction's ``README.md``, pure, from its summary."""
    parts = [readme_header(summary)]
    for name, entry in summary["experiments"].items():
        parts.append(readme_section(name, entry, summary["seeds"]))
    return "\n".join(parts)
