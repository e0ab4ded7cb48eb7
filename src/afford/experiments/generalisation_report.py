"""The report and figure of ``generalisation`` (:mod:`afford.experiments.generalisation`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from afford.experiments.formatting import percent
from afford.experiments.furniture_transfer import FAMILIES
from afford.experiments.paper import FURNITURE

__all__ = ["across_seeds", "band_lines", "body", "figure", "goal_lines", "spread_lines"]


def _pct(value: float | None) -> str:
    return percent(value)


def _pooled_false_afforded(row: Mapping[str, Any]) -> float | None:
    """FP / (TN + FP) of go-forward over the three furniture families together."""
    tn = sum(row["tests"][f]["confusion"][0][0] for f in FAMILIES)
    fp = sum(row["tests"][f]["confusion"][0][1] for f in FAMILIES)
    return fp / (tn + fp) if tn + fp else None


def _mean_std(values: Sequence[float]) -> tuple[float, float | None]:
    mean = float(np.mean(values))
    return mean, (float(np.std(values, ddof=1)) if len(values) > 1 else None)


def _spread_cell(values: Sequence[float | None]) -> str:
    """``mean ± std (each seed's)`` in percent; ``-`` where a seed has no value."""
    if not values or any(v is None for v in values):
        return "-"
    mean, std = _mean_std([100 * v for v in values])
    each = ", ".join(f"{100 * v:.1f}" for v in values)
    if std is None:
        return f"{mean:.1f} ({each})"
    return f"{mean:.1f} ± {std:.1f} ({each})"


def spread_lines(runs: Sequence[Mapping[str, Any]]) -> list[str]:
    """Every variant over the seeds: go-forward accuracy per family, held-out clutter (mean of
    seven) and the pooled false-afforded rate, as mean ± standard deviation (each seed's).

    Parameters
    ----------
    runs : sequence of dict
        The ``results.json`` of each seed's run (at one scale), in seed order; the variants
        are those of the first run, matched by name.
    """
    recipe = runs[0]["recipe"]
    header = (
        "| variant | "
        + " | ".join(f.replace("_", " ") for f in FAMILIES)
        + " | held-out clutter (mean of seven) | false afforded |"
    )
    lines = [header, "|---|" + "---:|" * (len(FAMILIES) + 2)]
    for first in runs[0]["rows"]:
        name = first["name"]
        rows = [next((r for r in run["rows"] if r["name"] == name), None) for run in runs]
        if any(r is None for r in rows):
            continue
        cells = [_spread_cell([r["tests"][f]["go_forward"] for r in rows]) for f in FAMILIES]
        cells.append(_spread_cell([r["tests"]["clutter"]["mean_of_seven"] for r in rows]))
        cells.append(_spread_cell([_pooled_false_afforded(r) for r in rows]))
        label = f"**{name} (the recipe)**" if name == recipe else name
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def across_seeds(runs: Sequence[Mapping[str, Any]]) -> str:
    """The part of ``afford reproduce``'s README that only several seeds give: every variant's
    mean and spread (:func:`spread_lines`)."""
    seeds = ", ".join(str(run["seed"]) for run in runs)
    return "\n".join(
        [
            f"Every variant over seeds {seeds}: go-forward accuracy (%) on each furniture "
            "family, the mean accuracy of the seven behaviours on held-out clutter, and "
            "go-forward's false-afforded rate pooled over the three families; mean ± standard "
            "deviation over the seeds, then each seed's value.",
            "",
            *spread_lines(runs),
            "",
        ]
    )


def goal_lines(rows: Sequence[Mapping[str, Any]], recipe: str) -> list[str]:
    """The issue's goal, checked: the recipe's go-forward accuracy per family against the
    paper's, and its held-out clutter accuracy against the clutter model's (within 1 point)."""
    by_name = {r["name"]: r for r in rows}
    ours, base = by_name[recipe], by_name["clutter"]
    lines = []
    for family in FAMILIES:
        got, paper = ours["tests"][family]["go_forward"], FURNITURE[family]["accuracy"]
        verdict = "at or above" if got >= paper else "below"
        lines.append(
            f"- {family.replace('_', ' ')}: {_pct(got)} go-forward, {verdict} the paper's "
            f"{_pct(paper)} (the clutter model: {_pct(base['tests'][family]['go_forward'])})."
        )
    got = ours["tests"]["clutter"]["mean_of_seven"]
    was = base["tests"]["clutter"]["mean_of_seven"]
    within = "within" if got >= was - 0.01 else "not within"
    lines.append(
        f"- held-out clutter, mean of seven: {_pct(got)} against the clutter model's "
        f"{_pct(was)}: {within} 1 point."
    )
    return lines


def body(
    rows: Sequence[Mapping[str, Any]],
    sizes: Mapping[str, Any],
    cv: Mapping[str, Mapping[str, Any]],
    *,
    seed: int,
    held_out: int,
    recipe: str,
    bands: Mapping[str, Mapping[str, Sequence[Mapping[str, Any]]]],
    active: Mapping[str, Any] | None = None,
    paper_learner: str | None = None,
) -> str:
    """The report's Markdown body (``held_out``: the test sets' seed, ``seed``: the run's;
    ``active``: the active ``simple`` run's summary, absent from runs made before it existed;
    ``paper_learner``: the variant of the recipe's scenes with the paper's learner, absent from
    runs whose recipe was that variant)."""
    header = (
        "| variant | study | training episodes | "
        + " | ".join(f"{f.replace('_', ' ')}: go-forward / mean of 7" for f in FAMILIES)
        + " | held-out clutter: go-forward / mean of 7 | furniture false-afforded rate |"
    )
    lines = [header, "|---|---|---:|" + "---:|" * (len(FAMILIES) + 2)]
    for r in rows:
        cells = " | ".join(
            f"{_pct(r['tests'][t]['go_forward'])} / {_pct(r['tests'][t]['mean_of_seven'])}"
            for t in (*FAMILIES, "clutter")
        )
        lines.append(
            f"| {r['name']} | {r['study']} | {r['n_train']} | {cells} | "
            f"{_pct(_pooled_false_afforded(r))} |"
        )
    paper = " | ".join(f"{_pct(FURNITURE[f]['accuracy'])} / -" for f in FAMILIES)
    lines.append(f"| paper (clutter-trained) | - | - | {paper} | - | - |")
    confusion = [
        "| variant | " + " | ".join(f.replace("_", " ") for f in FAMILIES) + " |",
        "|---|" + "---|" * len(FAMILIES),
    ]
    for r in rows:
        if r["name"] in ("clutter", recipe, paper_learner):
            cells = " | ".join(str(r["tests"][f]["confusion"]) for f in FAMILIES)
            confusion.append(f"| {r['name']} | {cells} |")
    shares = ", ".join(
        f"{f.replace('_', ' ')} {_pct(rows[0]['tests'][f]['traversable_share'])} "
        f"(paper {_pct(FURNITURE[f]['traversable'])})"
        for f in FAMILIES
    )
    cv_text = ", ".join(
        f"{name} {_pct(scores['accuracy'])}" for name, scores in cv.items() if scores
    )
    return "\n".join(
        [
            "## Every cause, on the same held-out sets",
            "",
            f"Training: {sizes['episodes']} episodes of `clutter` (5.1) or "
            f"{sizes['simple_episodes']} of `simple` "
            "(clutter's objects with fixed posts, bars, slabs and blocks; never a table or a "
            f"chair), ReliefF top n = {sizes['n_relevant']} and a linear SVM with C = "
            f"{sizes['C']:g} unless the row says otherwise. Tests: {sizes['test_per_family']} "
            f"`furniture` episodes per family and {sizes['clutter_test']} `clutter` episodes, "
            f"explored at seed {held_out} (and {held_out + 1} for clutter), "
            + (
                "apart from every training set and from the `furniture` experiment's sets, on "
                "which the recipe was chosen. "
                if held_out != seed
                else "apart from every training set (at this scale the furniture sets are the "
                "`furniture` experiment's own). "
            )
            + f"Traversable (go-forward succeeded in the physics): {shares}. "
            f"{sizes['cv']}-fold cross-validated mean accuracy on the training scenes: "
            f"{cv_text}.",
            "",
            "\n".join(lines),
            "",
            "The false-afforded rate is the share of the furniture episodes in which going "
            "forward failed that the model called afforded: the errors that make a robot crash.",
            "",
            *active_lines(active),
            "![go-forward accuracy per variant](generalisation.png)",
            "",
            f"## The recipe (`{recipe}`) against the goal",
            "",
            "\n".join(goal_lines(rows, recipe)),
            "",
            *(
                [
                    f"With the paper's learner on the same scenes (`{paper_learner}`):",
                    "",
                    "\n".join(goal_lines(rows, paper_learner)),
                    "",
                ]
                if paper_learner is not None
                else []
            ),
            "## Go-forward confusion [[TN, FP], [FN, TP]]",
            "",
            "\n".join(confusion),
            "",
            "## Where the errors are: how far ahead the object begins",
            "",
            "Go-forward's errors by the distance ahead of the test object's nearest footprint "
            "corner (the drive is 0.7 m): errors (false afforded / false not afforded) of n "
            "episodes, and the traversable share there.",
            "",
            "\n".join(band_lines(bands)),
        ]
    )


def active_lines(active: Mapping[str, Any] | None) -> list[str]:
    """What the active ``simple`` run is (issue 28), when the run has one."""
    if active is None:
        return []
    settings = active["settings"]
    return [
        f"`{active['variant']}`: the same number of `simple` episodes explored with `afford "
        f"explore --strategy active --round {settings['round_size']} --pool {settings['pool']} "
        f"--reselect-every {settings['reselect_every']}` (the first round random, then each "
        "round's episodes the scanned candidates the model of the rounds before is least sure "
        f"of; the paper's learner, {active['scorer']['n_relevant']} features and C = "
        f"{active['scorer']['C']:g}, scores them). Go-forward succeeded in "
        f"{_pct(active['go_forward_success_rate'])} of its trials against "
        f"{_pct(active['random_go_forward_success_rate'])} of the random run's. Its model is "
        "not cross-validated: its episodes are chosen near the boundary.",
        "",
    ]


def band_lines(bands: Mapping[str, Mapping[str, Sequence[Mapping[str, Any]]]]) -> list[str]:
    """The depth-band table: per model and family, errors per band."""
    from afford.experiments.bands import band_cell, band_name

    names = [band_name(b) for b in next(iter(next(iter(bands.values())).values()))]
    lines = ["| model | family | " + " | ".join(names) + " |", "|---|---|" + "---:|" * len(names)]
    for model, families in bands.items():
        for family, rows in families.items():
            cells = " | ".join(band_cell(b) for b in rows)
            lines.append(f"| {model} | {family.replace('_', ' ')} | {cells} |")
    return lines


def figure(rows: Sequence[Mapping[str, Any]], path: Any, recipe: str | None = None) -> None:
    """Go-forward accuracy of every variant on each test set, the paper's as lines; the
    baseline grey, the ``recipe`` green."""
    from matplotlib.figure import Figure

    from afford._files import atomic_savefig

    tests = (*FAMILIES, "clutter")
    fig = Figure(figsize=(10, 0.32 * len(rows) + 1.8))
    axes = fig.subplots(1, len(tests), sharey=True)
    y = np.arange(len(rows))
    for ax, test in zip(axes, tests, strict=True):
        values = [100 * r["tests"][test]["go_forward"] for r in rows]
        colours = [
            "tab:gray"
            if r["study"] == "baseline"
            else "tab:green"
            if r["name"] == recipe
            else "tab:blue"
            for r in rows
        ]
        ax.barh(y, values, color=colours)
        if test in FURNITURE:
            ax.axvline(100 * FURNITURE[test]["accuracy"], color="tab:red", lw=1, label="paper")
            ax.legend(fontsize=7, loc="lower left")
        ax.set_xlim(40, 100)
        ax.set_title(test.replace("_", " "), fontsize=9)
        ax.set_xlabel("go-forward accuracy (%)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_yticks(y, [r["name"] for r in rows])
    axes[0].invert_yaxis()
    fig.suptitle("furniture never seen in training, and held-out clutter", fontsize=10)
    fig.tight_layout()
    atomic_savefig(path, fig, dpi=110)
