"""``furniture`` (paper 5.4.2): the clutter model on furniture it never saw.

The model is the ``clutter`` experiment's (5.1: boxes, spheres, upright and lying cylinders
only; the same cached dataset and settings, :func:`afford.experiments.clutter.learn_sampler`).
It is tested on fresh episodes of the ``furniture`` sampler, one family at a time: the wooden
table (height and yaw varied, so that the robot sometimes fits under; its top's size varies
too), the iron table (position, yaw and the height of its connecting bars varied) and the chair
(fixed build, position and yaw varied). Each test episode's ground truth is what the robot
achieved in the physics; the prediction is the model's on the scan taken before acting.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.clutter import SIZES as CLUTTER_SIZES
from afford.experiments.clutter import ClutterConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.formatting import percent
from afford.experiments.paper import FURNITURE
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.sim.samplers.params import FURNITURE_TYPES
from afford.validation import PositiveInt, frozen

__all__ = ["FAMILIES", "GO_FORWARD", "SIZES", "FurnitureConfig", "family_rows", "run"]

#: The three families, in the paper's order.
FAMILIES: tuple[str, ...] = FURNITURE_TYPES
#: Behaviour index of go-forward (``turn+0``): the paper's numbers are about it.
GO_FORWARD = 3


@frozen
class FurnitureConfig(ClutterConfig):
    """The clutter model's sizes (``clutter``'s own, so its cache is shared) and the fresh
    test episodes per family (``test_per_family``)."""

    test_per_family: PositiveInt


#: The config per scale.
SIZES: dict[str, FurnitureConfig] = {
    "quick": FurnitureConfig(**dataclasses.asdict(CLUTTER_SIZES["quick"]), test_per_family=40),
    "paper": FurnitureConfig(**dataclasses.asdict(CLUTTER_SIZES["paper"]), test_per_family=500),
}


def family_rows(
    predicted: np.ndarray, actual: np.ndarray, names: Sequence[str]
) -> list[dict[str, Any]]:
    """Per behaviour: ``name``, ``accuracy``, ``balanced_accuracy`` (None with one outcome
    only), ``traversable_share`` (actual successes), ``predicted_share``.

    Parameters
    ----------
    predicted, actual : (n, 7) bool
        The model's predictions and the physics' outcomes.
    names : sequence of str
        The behaviours' names.
    """
    rows = []
    for b, name in enumerate(names):
        p, a = predicted[:, b], actual[:, b]
        rates = [float(np.mean(p[a == v] == v)) for v in (True, False) if np.any(a == v)]
        rows.append(
            {
                "name": name,
                "accuracy": float(np.mean(p == a)),
                "balanced_accuracy": float(np.mean(rates)) if len(rates) == 2 else None,
                "traversable_share": float(np.mean(a)),
                "predicted_share": float(np.mean(p)),
            }
        )
    return rows


def _pct(value: float | None) -> str:
    return percent(value)


def _figure(rows: Sequence[Mapping[str, Any]], path: Any) -> None:
    from matplotlib.figure import Figure

    from afford._files import atomic_savefig

    fig = Figure(figsize=(7.5, 3.4))
    ax = fig.add_subplot(1, 1, 1)
    x = np.arange(len(rows))
    bars = (
        ("accuracy", "accuracy, ours", 0),
        ("paper_accuracy", "accuracy, paper", 1),
        ("traversable_share", "traversable, ours", 2),
        ("paper_traversable", "traversable, paper", 3),
    )
    for key, label, i in bars:
        ax.bar(x + (i - 1.5) * 0.2, [100 * r[key] for r in rows], width=0.2, label=label)
    ax.set_xticks(x, [r["family"].replace("_", " ") for r in rows])
    ax.set_ylim(0, 120)
    ax.set_ylabel("go-forward (%)")
    ax.set_title("the clutter model on furniture it never saw", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", ncol=4)
    fig.tight_layout()
    atomic_savefig(path, fig, dpi=110)


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Learn (or reuse) the clutter model, explore each family, compare predictions with the
    physics."""
    from afford.experiments.clutter import learn_sampler
    from afford.io.datasets import open_dataset

    sizes = ctx.sizes
    dataset, learned, clutter_rows = learn_sampler(ctx, "clutter")
    names = [r["name"] for r in clutter_rows]
    rows = []
    for family in FAMILIES:
        path = ctx.dataset("furniture", int(sizes["test_per_family"]), params={"types": [family]})
        data = open_dataset(path)
        done = data.done
        features, actual = data.features[done], np.asarray(data.outcomes[done]).astype(bool)
        predicted = np.asarray(learned.model.predict(features)).astype(bool)
        margins = np.asarray(learned.model.decision_function(features))[:, GO_FORWARD]
        per_behaviour = family_rows(predicted, actual, names)
        forward = per_behaviour[GO_FORWARD]
        share = forward["traversable_share"]
        rows.append(
            {
                "family": family,
                "accuracy": forward["accuracy"],
                "traversable_share": share,
                "n": int(actual.shape[0]),
                "balanced_accuracy": forward["balanced_accuracy"],
                "baseline": max(share, 1.0 - share),
                "predicted_share": forward["predicted_share"],
                "median_margin": float(np.median(margins)),
                "mean_accuracy": float(np.mean([r["accuracy"] for r in per_behaviour])),
                "mean_traversable_share": float(
                    np.mean([r["traversable_share"] for r in per_behaviour])
                ),
                "paper_accuracy": FURNITURE[family]["accuracy"],
                "paper_traversable": FURNITURE[family]["traversable"],
                "dataset": path.name,
                "behaviours": per_behaviour,
            }
        )
    clutter = open_dataset(dataset)
    clutter_margins = np.asarray(learned.model.decision_function(clutter.features[clutter.done]))
    clutter_margin = float(np.median(clutter_margins[:, GO_FORWARD]))
    headline = []
    for r in rows:
        label = r["family"].replace("_", " ")
        headline += [
            Headline(
                name=f"{label}: go-forward accuracy",
                unit="%",
                ours=r["accuracy"],
                paper=r["paper_accuracy"],
            ),
            Headline(
                name=f"{label}: traversable",
                unit="%",
                ours=r["traversable_share"],
                paper=r["paper_traversable"],
            ),
            Headline(name=f"{label}: mean accuracy of seven", unit="%", ours=r["mean_accuracy"]),
        ]
    return ExperimentOutput(
        results={
            "model": {
                "dataset": dataset.name,
                "file": learned.path.name,
                "clutter_median_margin": clutter_margin,
                "clutter_cv": learned.mean,
            },
            "rows": rows,
        },
        headline=headline,
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: the figure into ``folder``, the body returned."""
    sizes, rows = results["sizes"], results["rows"]
    names = [b["name"] for b in rows[0]["behaviours"]]
    clutter_margin = results["model"]["clutter_median_margin"]
    _figure(rows, Path(folder) / "furniture.png")
    lines = [
        "| family | episodes | go-forward accuracy (paper) | traversable (paper) | "
        "balanced accuracy | majority baseline | predicted traversable | mean accuracy of "
        "seven | mean traversable of seven |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['family']} | {r['n']} | {_pct(r['accuracy'])} ({_pct(r['paper_accuracy'])}) "
            f"| {_pct(r['traversable_share'])} ({_pct(r['paper_traversable'])}) | "
            f"{_pct(r['balanced_accuracy'])} | {_pct(r['baseline'])} | "
            f"{_pct(r['predicted_share'])} | {_pct(r['mean_accuracy'])} | "
            f"{_pct(r['mean_traversable_share'])} |"
        )
    per_lines = ["| family | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]
    for r in rows:
        cells = " | ".join(
            f"{_pct(b['accuracy'])} / {_pct(b['traversable_share'])}" for b in r["behaviours"]
        )
        per_lines.append(f"| {r['family']} | {cells} |")
    clutter_mean = results["model"]["clutter_cv"]["accuracy"]
    one_sided = [r["family"] for r in rows if r["predicted_share"] in (0.0, 1.0)]
    one_sided_text = (
        "Go-forward is predicted the same for every episode of: "
        + ", ".join(one_sided)
        + " (the model does not tell these apart; its accuracy there is the share of that "
        "outcome)."
        if one_sided
        else "Go-forward's predictions vary within every family."
    )
    margin_text = (
        "Median go-forward SVM margin (positive: traversable) per family: "
        + ", ".join(f"{r['family']} {r['median_margin']:.2f}" for r in rows)
        + f"; on the clutter episodes it learned from: {clutter_margin:.2f}. A margin far "
        "beyond the training's says the scans lie outside what the linear model saw."
    )
    body = "\n".join(
        [
            "## Accuracy per family",
            "",
            f"The model is the `clutter` experiment's ({sizes['episodes']} clutter episodes, "
            f"ReliefF top {sizes['n_relevant']}, C = {sizes['C']:g}; its {sizes['cv']}-fold "
            f"cross-validated mean accuracy on clutter {_pct(clutter_mean)}), tested on "
            f"{sizes['test_per_family']} fresh `furniture` episodes per family. Traversable: "
            "the share of episodes in which go-forward succeeded in the physics; read the "
            "accuracy beside the majority baseline.",
            "",
            "\n".join(lines),
            "",
            one_sided_text,
            "",
            margin_text,
            "",
            "![accuracy per family](furniture.png)",
            "",
            "## Per behaviour: accuracy / traversable share",
            "",
            "\n".join(per_lines),
        ]
    )
    return Rendered(markdown=body, figures=["furniture.png"])
