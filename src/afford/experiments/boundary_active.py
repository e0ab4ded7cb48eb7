"""Active exploration beside the paper's random one in ``boundary`` (Figure 15; issue 28).

The same go-forward classifiers (ReliefF top n, a linear SVM) trained on an active run of the
hanging sampler of the same size (``afford explore --strategy active``: a random first round,
then each round's episodes the scanned candidates the model so far is least sure of), tested
on the same boxes near the collision boundary (the same scenes, scans and physics). Not
cross-validated: its episodes are chosen near the boundary, so their own accuracy says nothing
of a random scene's.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from afford.experiments.formatting import percent
from afford.experiments.hanging_grid import GO_FORWARD
from afford.experiments.sweep_active import active_settings, run_settings

__all__ = ["active_boundary", "active_boundary_markdown"]


def active_boundary(
    ctx: Any, features: np.ndarray, success: np.ndarray, random_rows: list[dict[str, Any]]
) -> dict[str, Any]:
    """The active side of ``boundary``.

    Parameters
    ----------
    ctx : ExperimentContext
        Its sizes: ``episodes``, ``C``, ``n_grid``, ``active_round``, ``active_n_relevant``.
    features : (n_boxes, 3900) float
        The boxes' scans' features (the random side's).
    success : (n_boxes,) bool
        Go-forward in the physics at each box.
    random_rows : list of dict
        The random side's ``by_n`` rows (their ``n``, in order).

    Returns
    -------
    dict
        ``dataset``, ``settings`` (round, pool, re-selection, the scorer's features),
        ``success_rate`` (go-forward in the active run's trials), ``by_n`` (per n:
        ``accuracy``, ``balanced_accuracy``, ``false_afforded``, ``false_blocked``).
    """
    from afford.io.datasets import open_dataset
    from afford.learning import LearningConfig
    from afford.learning.evaluation import behaviour_scores
    from afford.learning.pipeline import BehaviourClassifier

    sizes = ctx.sizes
    settings = active_settings(
        sizes["active_round"], n_relevant=sizes["active_n_relevant"], C=sizes["C"]
    )
    path = ctx.dataset("hanging", int(sizes["episodes"]), active=settings)
    key = {"dataset": path.name, "n_grid": sizes["n_grid"], "C": sizes["C"]}
    boxes = np.asarray(features)
    y = np.asarray(success, dtype=bool)

    def compute() -> dict[str, Any]:
        data = open_dataset(path)
        done = np.asarray(data.done)
        X = np.asarray(data.features[:][done])
        labels = np.asarray(data.outcomes[:][done])[:, GO_FORWARD].astype(np.int64)
        config = LearningConfig(C=float(sizes["C"]))
        rows = []
        for row in random_rows:
            n = int(row["n"])
            model = BehaviourClassifier(dataclasses.replace(config, n_relevant=n)).fit(X, labels)
            predicted = model.predict(boxes) == 1
            scores = behaviour_scores(y, predicted, majority=int(np.argmax(model.class_counts_)))
            rows.append(
                {
                    "n": n,
                    "accuracy": scores["accuracy"],
                    "balanced_accuracy": scores["balanced_accuracy"],
                    "false_afforded": int(np.sum(predicted & ~y)),
                    "false_blocked": int(np.sum(~predicted & y)),
                }
            )
        return {"success_rate": float(labels.mean()), "by_n": rows}

    found = ctx.memo("boundary-active-classifiers", key, compute)
    return {
        "dataset": path.name,
        "settings": {**run_settings(settings), "scorer_n_relevant": settings["scorer"].n_relevant},
        **found,
    }


def active_boundary_markdown(results: Mapping[str, Any]) -> list[str]:
    """The report's side-by-side section, from a blank line on (none for results from before it
    existed)."""
    active = results.get("active")
    if active is None:
        return []
    settings = active["settings"]
    random_by = {r["n"]: r for r in results["by_n"]}
    lines = [
        "",
        "## Active exploration, side by side (beyond the paper)",
        "",
        f"The same go-forward classifiers trained on an active run of the same "
        f"{results['sizes']['episodes']} hanging episodes (`afford explore --strategy active "
        f"--round {settings['round_size']} --pool {settings['pool']} --reselect-every "
        f"{settings['reselect_every']}`, its candidates scored by the seven behaviours' models "
        f"with {settings['scorer_n_relevant']} features; dataset `{active['dataset']}`), tested "
        "on the same boxes. Its go-forward trials succeed in "
        f"{percent(active['success_rate'])} of its episodes.",
        "",
        "| n | accuracy: random (the paper's setup) | active | balanced: random | active | "
        "predicted traversable, fails: random | active |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in active["by_n"]:
        mine = random_by[r["n"]]
        lines.append(
            f"| {r['n']} | {percent(mine['accuracy'])} | {percent(r['accuracy'])} | "
            f"{percent(mine['balanced_accuracy'])} | {percent(r['balanced_accuracy'])} | "
            f"{mine['false_afforded']} | {r['false_afforded']} |"
        )
    return lines
