"""Active exploration beside the paper's random one in ``boundary`` (Figure 15; issue 28).

The same go-forward classifiers (ReliefF top n, a linear SVM) trained on an active run of the
hanging sampler of the same size (``afford explore --strategy active``: a random first round,
then each round's episodes the scanned candidates the model so far is least sure of), tested
on the same boxes near the collision boundary (the same scenes, scans and physics). Not
cross-validated: its episodes are chosen near the boundary, so their own accuracy says nothing
of a random scene's. Boosted trees (``afford learn --learner hgb``'s go-forward model), trained
on the random and on the active run, are scored on the same boxes beside them: one model on
every feature, and, as Figure 15's axis, the mean of five models stopped early on their own
splits (``--tree-models 5``, :func:`~afford.experiments.sweep_active.active_trees`) on ReliefF's
n most relevant (``--tree-features n``: the same selection as the SVM's at n). The learner is
the other lever measured (docs/experiments.md, "What keeps the critical values off").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from afford.experiments.formatting import percent
from afford.experiments.hanging_grid import GO_FORWARD
from afford.experiments.sweep_active import (
    active_settings,
    active_trees,
    run_settings,
    trees_command,
    trees_phrase,
)

__all__ = ["active_boundary", "active_boundary_markdown"]


def active_boundary(
    ctx: Any,
    features: np.ndarray,
    success: np.ndarray,
    random_rows: list[dict[str, Any]],
    random_dataset: Any = None,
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
    random_dataset : path, optional
        The random side's dataset: given, boosted trees are trained on it and on the active
        run (``trees``).

    Returns
    -------
    dict
        ``dataset``, ``settings`` (round, pool, re-selection, the scorer's features),
        ``success_rate`` (go-forward in the active run's trials), ``by_n`` (per n:
        ``accuracy``, ``balanced_accuracy``, ``false_afforded``, ``false_blocked``);
        ``trees``: ``learner`` and, for ``random`` and ``active``, the same scores of one
        trees model on every feature; ``by_n_learner`` and ``by_n``: per side, the mean of five
        trees on the n most relevant features (ReliefF's, the SVM's selection at n) for each n
        of ``random_rows``, the same scores with their ``n``.
    """
    from afford.io.datasets import open_dataset
    from afford.learning import BoostingConfig, LearningConfig
    from afford.learning.boosting import BoostedBehaviourClassifier, fit_classifiers
    from afford.learning.evaluation import behaviour_scores
    from afford.learning.pipeline import BehaviourClassifier, relevant_columns
    from afford.learning.workflow import learner_of

    sizes = ctx.sizes
    settings = active_settings(
        sizes["active_round"], n_relevant=sizes["active_n_relevant"], C=sizes["C"]
    )
    path = ctx.dataset("hanging", int(sizes["episodes"]), active=settings)
    key = {"dataset": path.name, "n_grid": sizes["n_grid"], "C": sizes["C"]}
    boxes = np.asarray(features)
    y = np.asarray(success, dtype=bool)

    def go_forward(dataset: Any) -> tuple[np.ndarray, np.ndarray]:
        data = open_dataset(dataset)
        done = np.asarray(data.done)
        X = np.asarray(data.features[:][done])
        return X, np.asarray(data.outcomes[:][done])[:, GO_FORWARD].astype(np.int64)

    def scored(model: Any, columns: np.ndarray | None = None) -> dict[str, Any]:
        predicted = model.predict(boxes if columns is None else boxes[:, columns]) == 1
        scores = behaviour_scores(y, predicted, majority=int(np.argmax(model.class_counts_)))
        return {
            "accuracy": scores["accuracy"],
            "balanced_accuracy": scores["balanced_accuracy"],
            "false_afforded": int(np.sum(predicted & ~y)),
            "false_blocked": int(np.sum(~predicted & y)),
        }

    def compute() -> dict[str, Any]:
        X, labels = go_forward(path)
        config = LearningConfig(C=float(sizes["C"]))
        rows = []
        for row in random_rows:
            n = int(row["n"])
            model = BehaviourClassifier(dataclasses.replace(config, n_relevant=n)).fit(X, labels)
            rows.append({"n": n, **scored(model)})
        return {"success_rate": float(labels.mean()), "by_n": rows}

    found = ctx.memo("boundary-active-classifiers", key, compute)
    out = {
        "dataset": path.name,
        "settings": {**run_settings(settings), "scorer_n_relevant": settings["scorer"].n_relevant},
        **found,
    }
    if random_dataset is not None:
        # On every feature one model (afford learn --learner hgb's default): five cost five
        # fits on 3900 features, 20 s each at the quick scale's 300 episodes, for a row that the
        # trees at n (the mean of five, Figure 15's axis) carry.
        every_feature = BoostingConfig()
        averaged = active_trees(None)
        learner = learner_of(every_feature)

        sides = {"random": random_dataset, "active": path}

        def compute_trees() -> dict[str, Any]:
            # One OpenMP thread each, the two fits on the run's workers: the trees depend on
            # neither (docs/learning.md).
            jobs = [
                (BoostedBehaviourClassifier(every_feature, n_threads=1), *go_forward(dataset))
                for dataset in sides.values()
            ]
            return dict(zip(sides, map(scored, fit_classifiers(jobs, ctx.cores)), strict=True))

        trees_key = {
            "datasets": [random_dataset.name, path.name],
            "n_grid": sizes["n_grid"],
            "learner": learner,
        }
        ns = [int(row["n"]) for row in random_rows]

        def compute_trees_by_n() -> dict[str, Any]:
            # The trees of active_trees(n) (the same columns, the same fits), with one ReliefF
            # per run for all n rather than one per n.
            jobs, picked = [], []
            for dataset in sides.values():
                X, labels = go_forward(dataset)
                columns = relevant_columns(X, labels, LearningConfig(C=float(sizes["C"])), ns)
                for n in ns:
                    jobs.append(
                        (
                            BoostedBehaviourClassifier(averaged, n_threads=1),
                            X[:, columns[n]],
                            labels,
                        )
                    )
                    picked.append(columns[n])
            fitted = iter(zip(fit_classifiers(jobs, ctx.cores), picked, strict=True))
            return {side: [{"n": n, **scored(*next(fitted))} for n in ns] for side in sides}

        by_n_learner = learner_of(averaged)
        by_n_key = {**trees_key, "learner": by_n_learner, "n": ns}
        out["trees"] = {
            "learner": learner,
            **ctx.memo("boundary-trees", trees_key, compute_trees),
            "by_n_learner": by_n_learner,
            "by_n": ctx.memo("boundary-trees-by-n", by_n_key, compute_trees_by_n),
        }
    return out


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
    trees = active.get("trees")
    if trees is not None:
        lines += [
            "",
            f"Boosted trees (the go-forward model of {trees_phrase(trees['learner'])}), "
            "trained on each run, on the same boxes:",
            "",
            "| trees trained on | accuracy | balanced | predicted traversable, fails | "
            "predicted blocked, passes |",
            "|---|---:|---:|---:|---:|",
        ]
        for side in ("random", "active"):
            t = trees[side]
            lines.append(
                f"| {side} | {percent(t['accuracy'])} | {percent(t['balanced_accuracy'])} | "
                f"{t['false_afforded']} | {t['false_blocked']} |"
            )
    by_n = None if trees is None else trees.get("by_n")
    if by_n is not None:
        lines += [
            "",
            "Boosted trees on the n most relevant features (the go-forward model of "
            f"`{trees_command(trees.get('by_n_learner', trees['learner']))} --tree-features n`: "
            "ReliefF's, the SVM's selection at n), against the SVM trained on the active run:",
            "",
            "| n | SVM, active | trees, random | trees, active | balanced: trees, active | "
            "predicted traversable, fails: trees, active | predicted blocked, passes: trees, "
            "active |",
            "|---:|---:|---:|---:|---:|---:|---:|",
        ]
        svm_by = {r["n"]: r for r in active["by_n"]}
        for mine, t in zip(by_n["random"], by_n["active"], strict=True):
            lines.append(
                f"| {t['n']} | {percent(svm_by[t['n']]['accuracy'])} | "
                f"{percent(mine['accuracy'])} | {percent(t['accuracy'])} | "
                f"{percent(t['balanced_accuracy'])} | {t['false_afforded']} | "
                f"{t['false_blocked']} |"
            )
    return lines
