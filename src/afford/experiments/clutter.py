"""``clutter`` (paper 5.1): the headline, traversability among random clutter.

Explore random clutter (0-12 boxes, spheres, upright and lying cylinders), learn ReliefF + a
linear SVM per behaviour, and report the 5-fold cross-validated accuracy per behaviour beside
the balanced accuracy and the majority-class baseline. The paper reports about 87 % with
100-400 features and C 250-500 chosen per behaviour; we use one setting for all seven (the
Appendix's search is ``afford learn --search``), recorded in the results.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from afford.experiments.config import LearnedConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import ACCURACY
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import frozen


@frozen
class ClutterConfig(LearnedConfig):
    """The clutter dataset's episodes and the model learned from it (:class:`LearnedConfig`)."""


#: The config per scale.
SIZES: dict[str, ClutterConfig] = {
    "quick": ClutterConfig(episodes=200, n_relevant=160, C=250.0, cv=5),
    "paper": ClutterConfig(episodes=5000, n_relevant=320, C=250.0, cv=5),
}


def accuracy_rows(learned: Any) -> list[dict[str, Any]]:
    """Per behaviour ``name``, ``accuracy``, ``balanced_accuracy``, ``baseline``,
    ``success_rate`` of a :class:`~afford.experiments.context.Learned`."""
    keys = ("name", "accuracy", "balanced_accuracy", "baseline", "success_rate", "n_features")
    return [{k: row.get(k) for k in keys} for row in learned.behaviours]


def learn_sampler(ctx: ExperimentContext, sampler: str) -> tuple[Any, Any, list[dict[str, Any]]]:
    """The cached dataset of ``ctx.sizes["episodes"]`` episodes of ``sampler``, the model learned
    from it with ``ctx.sizes``' ``n_relevant``, ``C`` and ``cv`` (a
    :class:`~afford.experiments.context.Learned`), and its :func:`accuracy_rows`."""
    sizes = ctx.sizes
    dataset = ctx.dataset(sampler, sizes["episodes"])
    learned = ctx.learned(dataset, n_relevant=sizes["n_relevant"], C=sizes["C"], cv=sizes["cv"])
    return dataset, learned, accuracy_rows(learned)


def accuracy_markdown(rows: list[dict[str, Any]]) -> str:
    """A Markdown table of :func:`accuracy_rows`."""

    def pct(value: Any) -> str:
        return "-" if value is None else f"{100 * value:.1f} %"

    lines = [
        "| behaviour | accuracy | balanced accuracy | majority baseline | successes |",
        "|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['name']} | {pct(r['accuracy'])} | {pct(r['balanced_accuracy'])} | "
            f"{pct(r['baseline'])} | {pct(r['success_rate'])} |"
        )
    return "\n".join(lines)


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Explore, learn with cross-validation; the accuracies in the results."""
    dataset, learned, rows = learn_sampler(ctx, "clutter")
    mean = learned.mean
    return ExperimentOutput(
        results={"dataset": dataset.name, "accuracy": rows, "mean": mean},
        headline=[
            Headline(
                name="mean accuracy", unit="%", ours=mean["accuracy"], paper=ACCURACY["clutter"]
            ),
            Headline(name="mean balanced accuracy", unit="%", ours=mean["balanced_accuracy"]),
            Headline(name="mean majority baseline", unit="%", ours=mean["baseline"]),
        ],
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: the figure into ``folder``, the body returned."""
    from afford.experiments.figures import save_accuracy_figure

    sizes, rows = results["sizes"], results["accuracy"]
    save_accuracy_figure(
        rows,
        Path(folder) / "accuracy.png",
        title=f"clutter: {sizes['cv']}-fold cross-validation on {sizes['episodes']} episodes",
    )
    body = "\n".join(
        [
            "## Accuracy per behaviour",
            "",
            f"{sizes['cv']}-fold cross-validation on {sizes['episodes']} clutter episodes, "
            f"the {sizes['n_relevant']} most relevant features (ReliefF) and C = {sizes['C']:g} "
            "for every behaviour. Read the accuracy beside the balanced accuracy and the "
            "majority baseline: a behaviour that mostly succeeds is easy to guess.",
            "",
            accuracy_markdown(rows),
            "",
            "![accuracy per behaviour](accuracy.png)",
        ]
    )
    return Rendered(markdown=body, figures=["accuracy.png"])
