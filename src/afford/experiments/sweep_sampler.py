"""Training scenes placed as the sweep meets its obstacle, beside the paper's, in ``ramps``
(issue 28).

The paper's ``ramp`` sampler (5.2.2) places a ramp ahead of the robot whatever its yaw, so a
ramp turned 45 deg is mostly met off its ascent; Table 1's sweep meets every ramp on its ascent.
``ramps`` therefore also explores the ``ramp-ascent`` sampler (docs/scenes.md: ramps met on
their ascent near the body, as wide as the sweep's) with the same number of random episodes,
learns it with
the experiment's SVM and with the boosted trees beside the active side
(:func:`~afford.experiments.sweep_active.active_trees`), and reads both on the same sweep: the
same scenes, scans and physics (the sweep is cached by its label); only the predictions differ.
It explores the placed sampler actively too, with the active side's settings: both levers of
docs/experiments.md together.
The labels are the physics', as for every sampler. docs/experiments.md, "What keeps the critical
values off", has the measurements that led here.

These models are not cross-validated on their own scenes, which are not the paper's; they are
scored instead on the paper's scenes, the random run's episodes, none of which they learned from
(:func:`scenes_scores`): what reading the sweep better costs where the paper's robot explores.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.formatting import percent
from afford.experiments.sweep_active import (
    active_side,
    checked_reader,
    dataset_side,
    merged_rows,
    side_rows,
    trees_phrase,
)

__all__ = [
    "behaviour_scores",
    "paper_scenes_lines",
    "sampler_markdown",
    "sampler_side",
    "scenes_scores",
]


def sampler_side(
    ctx: Any,
    spec: Any,
    *,
    read: Callable[[Any], list[dict[str, Any]]],
    random_rows: Sequence[Mapping[str, Any]],
    paper_dataset: Path,
) -> dict[str, Any] | None:
    """Explore ``spec.placed_sampler`` at random and actively, learn and read the models on
    ``spec``'s sweep.

    Parameters
    ----------
    ctx : ExperimentContext
    spec : TableExperiment
        ``ramps``' (its ``placed_sampler``, unit and sweep label); None for one without.
    read : callable
        ``read(model) -> rows``: the random side's sweep (cached) read with another model.
    random_rows : sequence of dict
        The random side's rows (their ``actual_<unit>``: the physics, shared).
    paper_dataset : pathlib.Path
        The random side's dataset (``spec.sampler``'s), on which both models are also scored
        (:func:`scenes_scores`): what the placed scenes cost on the paper's.

    Returns
    -------
    dict or None
        ``sampler``, ``dataset`` (name), ``success_rate`` (per behaviour), ``rows``,
        ``mae_<unit>``, ``mae_<unit>_by_behaviour``, ``mae_<unit>_three_behaviours``,
        ``relative_error`` (:func:`~afford.experiments.sweep_active.sweep_errors`) of the SVM;
        ``paper_scenes`` (:func:`scenes_scores` on ``paper_dataset``) of the SVM; ``trees``:
        the same for the boosted trees, and their ``learner``; ``active``: all of these (but
        ``sampler``) for an active run of the placed sampler, with the settings of the
        experiment's active side (:func:`~afford.experiments.sweep_active.active_settings`),
        and its ``settings``. None when ``spec`` has no ``placed_sampler``.
    """
    if spec.placed_sampler is None:
        return None

    def paper_scenes(model: Any) -> dict[str, Any]:
        # Each model also on the paper's scenes: the random run's episodes, none learned from.
        return {"paper_scenes": scenes_scores(model, paper_dataset)}

    path = ctx.dataset(spec.placed_sampler, int(ctx.sizes["episodes"]))
    side = dataset_side(ctx, spec, path, checked_reader(spec, read, random_rows), paper_scenes)
    # The two levers together: the placed scenes, chosen where the model is unsure (the
    # active side's own run, of the placed sampler).
    active = active_side(
        ctx,
        spec,
        read=read,
        random_rows=random_rows,
        sampler=spec.placed_sampler,
        extra=paper_scenes,
    )
    return {"sampler": spec.placed_sampler, **side, "active": active}


def scenes_scores(model: Any, path: Path) -> dict[str, Any]:
    """How ``model`` predicts the episodes of the dataset at ``path`` (held out from it).

    Returns
    -------
    dict
        ``dataset`` (name), ``episodes``, and :func:`behaviour_scores`.
    """
    from afford.io.datasets import open_dataset

    data = open_dataset(path)
    done = np.asarray(data.done)
    truth = np.asarray(data.outcomes)[done] == 1
    scores = behaviour_scores(model, np.asarray(data.features[:][done]), truth)
    return {"dataset": Path(path).name, "episodes": int(done.sum()), **scores}


def behaviour_scores(model: Any, X: np.ndarray, truth: np.ndarray) -> dict[str, Any]:
    """``model``'s predictions of ``X`` (n, n_features) against ``truth`` (n, 7; afforded):
    ``accuracy`` and ``balanced_accuracy`` per behaviour (lists of 7, fractions) and their
    ``mean_accuracy``, ``mean_balanced_accuracy``."""
    from afford.learning.search import balanced_accuracy

    predicted = np.asarray(model.predict(X)) == 1
    truth = np.asarray(truth) == 1
    accuracy = [float(np.mean(p == t)) for p, t in zip(predicted.T, truth.T, strict=True)]
    balanced = [balanced_accuracy(t, p) for p, t in zip(predicted.T, truth.T, strict=True)]
    return {
        "accuracy": accuracy,
        "balanced_accuracy": balanced,
        "mean_accuracy": float(np.mean(accuracy)),
        "mean_balanced_accuracy": float(np.mean(balanced)),
    }


def sampler_markdown(
    results: Mapping[str, Any],
    spec: Any,
    fmt: Callable[[float | None], str],
    table: Callable[..., str],
) -> list[str]:
    """The report's section on the placed sampler (no lines for results without it)."""
    placed = results.get("placed")
    if placed is None:
        return []
    u, episodes = spec.unit, results["sizes"]["episodes"]
    trees, active, name = placed["trees"], placed.get("active"), placed["sampler"]
    sides = [results, placed, trees]
    header = f"| MAE | random (the paper's setup) | `{name}`, SVM | `{name}`, trees |"
    active_scenes: list[str] = []
    active_table: list[str] = []
    # Results from before the placed sampler's active run have two placed columns, not four.
    if active:
        sides += [active, active["trees"]]
        header += f" `{name}` active, SVM | `{name}` active, trees |"
        active_scenes = paper_scenes_lines(results, active, spec.sampler, " of the active run")
        active_table = predicted_table(results, spec, f"`{name}` active, trees", active, table)
    lines = [
        "## Training scenes on the sweep's bearing, side by side (beyond the paper)",
        "",
        f"The same {episodes} random episodes drawn from `{placed['sampler']}` instead of "
        f"`{spec.sampler}` (docs/scenes.md: each obstacle placed as the sweep meets its own; "
        f"dataset `{placed['dataset']}`), learned by the experiment's SVM "
        f"and by boosted trees ({trees_phrase(trees['learner'])}), read on the same sweep (the "
        "same scenes, scans and physics). Its trials succeed per behaviour "
        + ", ".join(percent(s) for s in placed["success_rate"])
        + ".",
        "",
        *active_lines(active, name),
        header,
        "|---|" + "---:|" * (len(sides)),
        *side_rows(results, sides, u, fmt),
        "",
        *paper_scenes_lines(results, placed, spec.sampler),
        *active_scenes,
        *predicted_table(results, spec, f"`{name}`, trees", placed, table),
        *active_table,
    ]
    return lines


def predicted_table(
    results: Mapping[str, Any],
    spec: Any,
    label: str,
    side: Mapping[str, Any],
    table: Callable[..., str],
) -> list[str]:
    """The predicted / actual table of ``side``'s trees (``label`` names them)."""
    return [
        f"Predicted ({label}) / actual critical {spec.quantity} ({spec.shown_unit}):",
        "",
        table(merged_rows(results[spec.rows_key], side["trees"], spec.unit)),
        "",
    ]


def active_lines(active: Mapping[str, Any] | None, sampler: str) -> list[str]:
    """The paragraph on the placed sampler's active run (no lines for results without it)."""
    if active is None:
        return []
    settings = active["settings"]
    return [
        f"The last two columns learn an active run of `{sampler}` instead (`afford explore "
        f"--sampler {sampler} --strategy active --round {settings['round_size']} --pool "
        f"{settings['pool']} --reselect-every {settings['reselect_every']}`, the active side's "
        f"settings; dataset `{active['dataset']}`), whose trials succeed per behaviour "
        + ", ".join(percent(s) for s in active["success_rate"])
        + ".",
        "",
    ]


def paper_scenes_lines(
    results: Mapping[str, Any],
    placed: Mapping[str, Any],
    sampler: str,
    run: str = "",
) -> list[str]:
    """What the placed models cost on the paper's scenes (no lines for results without it);
    ``run`` follows "the SVM" and "the trees" where they learned another run than the random
    one (" of the active run")."""
    svm, trees = placed.get("paper_scenes"), placed["trees"].get("paper_scenes")
    if svm is None or trees is None:
        return []
    mean, pct = results["mean"], percent
    return [
        f"On the paper's scenes (the random run's {svm['episodes']} `{sampler}` episodes, none "
        f"of which they learned from) the SVM{run} is right in {pct(svm['mean_accuracy'])} "
        f"(balanced {pct(svm['mean_balanced_accuracy'])}) and the trees{run} in "
        f"{pct(trees['mean_accuracy'])} "
        f"(balanced {pct(trees['mean_balanced_accuracy'])}), against the paper's setup's "
        f"cross-validated {pct(mean['accuracy'])} (balanced {pct(mean['balanced_accuracy'])}).",
        "",
    ]
