"""The ``active`` experiment's report and figure, from its ``results.json`` alone (pure).

:func:`render_report` writes ``curves.png`` (per setup, held-out accuracy against the
episodes, random and active, and the share of the training trials that succeeded) and returns
the Markdown body; :func:`seeds_markdown` is ``afford reproduce``'s part over the seeds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from afford.experiments.formatting import markdown_table, mean_std, percent
from afford.experiments.registry import Rendered

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["curves_figure", "render_report", "seeds_markdown"]

#: The report's figure.
FIGURE = "curves.png"
#: The strategies' colours and markers in the figure.
STYLE = {"random": ("tab:grey", "o"), "active": ("tab:blue", "s")}


def _episodes(value: Any) -> str:
    return "not reached" if value is None else str(value)


def _verdict(value: Any) -> str:
    return "-" if value is None else ("yes" if value else "no")


def curves_figure(rows: Sequence[Mapping[str, Any]], goal_fraction: float) -> Figure:
    """Per setup (a column): held-out accuracy against the training episodes, random and
    active, random's final accuracy dashed and the goal's share of its episodes dotted (top);
    the share of the training trials that succeeded (bottom).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    figure = Figure(figsize=(3.2 * len(rows) + 0.6, 5.6))
    axes = figure.subplots(2, len(rows), squeeze=False, sharex="col")
    for column, row in enumerate(rows):
        top, bottom = axes[0][column], axes[1][column]
        for strategy, (colour, marker) in STYLE.items():
            curve = row["curves"][strategy]
            n = [p["episodes"] for p in curve]
            for axis, key in ((top, "accuracy"), (bottom, "mean_train_success_rate")):
                axis.plot(
                    n,
                    [100 * p[key] for p in curve],
                    "-" + marker,
                    color=colour,
                    ms=4,
                    lw=1.2,
                    label=strategy,
                )
        target = row["target"]
        top.axhline(
            100 * target["accuracy"], color="black", ls="--", lw=0.8, label="random's final"
        )
        ticks = [p["episodes"] for p in row["curves"]["random"]]
        for ax in (top, bottom):
            ax.axvline(
                goal_fraction * target["episodes"],
                color="tab:red",
                ls=":",
                lw=0.9,
                label="the goal: a third of its episodes",
            )
            ax.set_xscale("log")
            ax.set_xticks(ticks, [str(n) for n in ticks], fontsize=7)
            ax.minorticks_off()
            ax.grid(lw=0.3)
        top.set_title(f"{row['setup']} ({row['sampler']} sampler)", fontsize=9)
        bottom.set_xlabel("interactions (episodes)")
        if column == 0:
            top.set_ylabel("held-out mean accuracy (%)")
            bottom.set_ylabel("training trials that succeeded (%)")
            top.legend(fontsize=7, loc="lower right")
    figure.suptitle("Random and active exploration", fontsize=10)
    figure.tight_layout()
    return figure


def _match_table(rows: Sequence[Mapping[str, Any]]) -> str:
    table = []
    for row in rows:
        curves, match = row["curves"], row["episodes_to_match"]
        table.append(
            [
                row["setup"],
                row["target"]["episodes"],
                percent(row["target"]["accuracy"]),
                percent(curves["active"][-1]["accuracy"]),
                _episodes(match["random"]),
                _episodes(match["active"]),
                percent(row["active_share"]),
                _verdict(row["within_goal"]),
            ]
        )
    return markdown_table(
        [
            "setup",
            "largest size",
            "random's accuracy there",
            "active's",
            "episodes: random",
            "episodes: active",
            "active's share",
            "within the goal",
        ],
        table,
    )


def _curve_table(row: Mapping[str, Any]) -> str:
    random, active = row["curves"]["random"], row["curves"]["active"]
    table = [
        [
            r["episodes"],
            percent(r["accuracy"]),
            percent(a["accuracy"]),
            percent(r["balanced_accuracy"]),
            percent(a["balanced_accuracy"]),
            percent(r["mean_train_success_rate"]),
            percent(a["mean_train_success_rate"]),
        ]
        for r, a in zip(random, active, strict=True)
    ]
    return markdown_table(
        [
            "episodes",
            "accuracy: random",
            "active",
            "balanced: random",
            "active",
            "trials succeeded: random",
            "active",
        ],
        table,
    )


def _behaviour_table(row: Mapping[str, Any], names: Sequence[str]) -> str:
    random, active = row["curves"]["random"][-1], row["curves"]["active"][-1]
    table = [
        [
            name,
            percent(row["held_out"]["success_rate"][b]),
            percent(random["behaviour_accuracy"][b]),
            percent(active["behaviour_accuracy"][b]),
        ]
        for b, name in enumerate(names)
    ]
    return markdown_table(["behaviour", "held-out successes", "accuracy: random", "active"], table)


def render_report(results: Mapping[str, Any], folder: Path) -> Rendered:
    """``curves.png`` into ``folder`` and the report's body, from ``results.json`` alone."""
    from afford._files import atomic_savefig

    sizes, rows = results["sizes"], results["setups"]
    goal = results["goal_fraction"]
    atomic_savefig(Path(folder) / FIGURE, curves_figure(rows, goal), dpi=110)
    top = sizes["curve_episodes"][-1]
    features = ", ".join(
        f"{setup} {n}" for setup, n in zip(sizes["setups"], sizes["n_relevant"], strict=True)
    )
    lines = [
        "## What is compared",
        "",
        f"Per setup, two runs of {top} episodes from the same seed: random exploration (the "
        "paper's Algorithm 1; the dataset the paper's experiments explore with that sampler) "
        f"and active exploration (`afford explore --strategy active --round "
        f"{sizes['round_size']} --pool {sizes['pool']} --reselect-every "
        f"{sizes['reselect_every']}`: the first round random, then each round's episodes the "
        "scanned candidates the model of the rounds before is least sure of). At each size n "
        f"of {', '.join(str(n) for n in sizes['curve_episodes'])}, the paper's learner (per "
        f"behaviour ReliefF's top features, {features}, and a linear SVM, C = "
        f"{sizes['C']:g}; each setup's active run scores with the same) is fitted on each "
        "run's first n "
        f"episodes and scored on {sizes['held_out_episodes']} fresh random episodes of the "
        "same sampler (seed + "
        f"{sizes['held_out_offset']}, a stream neither run draws from). Accuracy is the mean "
        "of the seven behaviours'. Every label is the physics'.",
        "",
        "## Episodes to reach random's accuracy at its largest size",
        "",
        "The smallest measured size at which each strategy's held-out accuracy reaches random "
        f"exploration's at {top} episodes (no interpolation between sizes); the issue's goal: "
        f"active within {percent(goal)} of random's episodes.",
        "",
        _match_table(rows),
        "",
        f"![learning curves]({FIGURE})",
        "",
    ]
    for row in rows:
        lines += [
            f"## {row['setup']}",
            "",
            f"Datasets: random `{row['datasets']['random']}`, active "
            f"`{row['datasets']['active']}`, held-out `{row['datasets']['held_out']}` "
            f"({row['held_out']['episodes']} episodes, "
            f"{percent(row['held_out']['mean_success_rate'])} of their trials succeed). The "
            f"active run scanned {row['active_scans']} scenes for its "
            f"{row['target']['episodes']} episodes "
            f"({row['active_scans_per_episode']:.2f} per episode; random: 1).",
            "",
            _curve_table(row),
            "",
            f"Per behaviour at {row['target']['episodes']} episodes:",
            "",
            _behaviour_table(row, results["behaviours"]),
            "",
        ]
    lines += [
        "## Reading it",
        "",
        "- The held-out episodes are random ones: the distribution random exploration trains "
        "on. Active exploration trains on scenes nearer the boundary (its trials succeed less "
        "often), which is where a model errs, but a random test set holds few of them; the "
        "boundary's own test (boxes near the collision boundary, Figure 15) is the "
        "`boundary` experiment's.",
        "- The match is read on the accuracy, the mean of the seven behaviours', many of which "
        "succeed in nearly every held-out trial; the balanced accuracy (the mean of "
        "the two outcomes' recalls) says how each strategy does on the rarer outcome, and it "
        "need not agree.",
        "- A size at or below the round is the first, random round in both runs: their curves "
        "start together. Only the sizes measured count: a strategy reaching the target between "
        "two of them is credited with the larger.",
        "- One seed per report; `afford reproduce` gives the spread over seeds.",
    ]
    return Rendered(markdown="\n".join(lines), figures=[FIGURE])


def seeds_markdown(runs: Sequence[Mapping[str, Any]]) -> str:
    """Per setup over the seeds (mean ± standard deviation, then each seed): random's final
    accuracy, active's at the same size, and active's episodes to match it."""
    seeds = ", ".join(str(run["seed"]) for run in runs)
    setups = [row["setup"] for row in runs[0]["setups"]]

    def spread(values: list[float]) -> str:
        mean, std = mean_std(values)
        text = percent(mean) if std is None else f"{percent(mean)} ± {100 * std:.1f}"
        return f"{text} ({', '.join(percent(v, sign=False) for v in values)})"

    table = []
    for setup in setups:
        rows = [next(r for r in run["setups"] if r["setup"] == setup) for run in runs]
        table.append(
            [
                setup,
                spread([r["target"]["accuracy"] for r in rows]),
                spread([r["curves"]["active"][-1]["accuracy"] for r in rows]),
                ", ".join(_episodes(r["episodes_to_match"]["active"]) for r in rows),
                f"{sum(bool(r['within_goal']) for r in rows)} of {len(rows)}",
            ]
        )
    return "\n".join(
        [
            f"Over seeds {seeds}: held-out mean accuracy at the largest size, and the episodes "
            "active exploration needs to reach random's there (each seed).",
            "",
            markdown_table(
                [
                    "setup",
                    "random's accuracy",
                    "active's",
                    "active's episodes to match",
                    "seeds within the goal",
                ],
                table,
            ),
            "",
        ]
    )
