"""``parameters`` (paper Appendix, Figures 16-18): the grid resolution and the number of features.

The Appendix chooses the perceptual representation: grids of 1 x 1, 2 x 2, 5 x 5, 10 x 10 and
20 x 20 cells, and 5 x 5 with the four overlapping (half-cell-shifted) layers, each with 39
features per cell (:data:`afford.experiments.representations.CONFIGS`). Per representation,
behaviour and number ``n`` of ReliefF features, a linear SVM's accuracy is cross-validated
(:func:`afford.learning.search.cv_grid`: ReliefF once per fold, its ranking serving every ``n``
and every cost ``C``).

Environments (:data:`ENVIRONMENTS`), the other experiments' cached datasets:

* ``boxes``: the ``hanging`` sampler, the body-size data of 5.2.1 (``body-size``'s dataset):
  Figure 16 (best / median / worst accuracy over the seven behaviours against ``n``, per
  representation) and Figures 17(a) and 18(a) ("only boxes are included");
* ``simple``: the ``clutter`` sampler, the 5.1 data of boxes, spheres and upright and lying
  cylinders (``clutter``'s dataset): Figures 17(b) and 18(b) ("all simple objects").

Features of the other representations are recomputed from the datasets' stored range images
(:func:`afford.experiments.representations.feature_paths`, cached per dataset and
representation); the one a dataset stores (the paper's 5 x 5 with overlap) is read as stored.
Figure 17: per behaviour the best accuracy over ``n`` and ``C``; Figure 18: the 5 x 5-overlap
accuracy against ``n`` per behaviour and its best ``n``. The Appendix's findings are checked by
:func:`findings`, one rule each. Plots and the report: :mod:`afford.experiments.parameters_plot`.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from afford.behaviours import behaviour_name
from afford.experiments import body_size, clutter
from afford.experiments.config import Counts, ExperimentConfig, Folds, PositiveFloats
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import APPENDIX_FINDINGS, APPENDIX_MEDIUM_GRIDS
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.experiments.representations import (
    CONFIGS,
    ENVIRONMENTS,
    OVERLAP,
    feature_config,
    feature_paths,
    load_features,
    representations,
)
from afford.validation import PositiveInt, frozen

__all__ = [
    "ENVIRONMENTS",
    "SIZES",
    "ParametersConfig",
    "accuracy_table",
    "best_per_behaviour",
    "cv_rows",
    "figure16_rows",
    "figure18_rows",
    "findings",
    "n_values",
    "render",
    "run",
    "spread_rows",
]

#: Go-forward's name (drawn beside the best / median / worst of Figure 16).
GO_FORWARD = behaviour_name(0.0)


@frozen
class ParametersConfig(ExperimentConfig):
    """The Appendix's datasets and grids.

    Attributes
    ----------
    boxes_episodes : int
        Episodes of the hanging-box dataset (``body-size``'s, so the cached one is shared).
    simple_episodes : int
        Episodes of the simple objects' dataset (``clutter``'s).
    n_grid : tuple of int
        The numbers of features, capped per representation by :func:`n_values`.
    C_grid : tuple of float
        The linear SVM's costs.
    cv : int
        Cross-validation folds.
    n_iterations : int or "all"
        ReliefF's m ("all": every training episode once, m = N).
    """

    boxes_episodes: PositiveInt
    simple_episodes: PositiveInt
    n_grid: Counts
    C_grid: PositiveFloats
    cv: Folds
    n_iterations: Literal["all"] | PositiveInt


#: The config per scale. Quick: 3 folds, 4 n and m = N keep the 6 x 2 x 7 cross-validations
#: within ~40 s on the 2-core machine; paper: the paper's 5 folds and m = 1000, n up to 640,
#: one cost (each further C adds about as much SVM time again, docs/experiments.md).
SIZES: dict[str, ParametersConfig] = {
    scale: ParametersConfig(
        boxes_episodes=body_size.SIZES[scale].episodes,
        simple_episodes=clutter.SIZES[scale].episodes,
        n_grid=grid,
        C_grid=(250.0,),
        cv=cv,
        n_iterations=m,
    )
    for scale, grid, cv, m in (
        ("quick", [5, 20, 80, 320], 3, "all"),
        ("paper", [5, 10, 20, 40, 80, 160, 320, 640], 5, 1000),
    )
}


def n_values(grid: Sequence[int], n_features: int) -> list[int]:
    """The numbers of features tried for a representation of ``n_features``: the grid's values
    below it, then ``n_features`` itself if it is within the grid's largest (all features)."""
    values = [int(n) for n in grid if n < n_features]
    return values + ([int(n_features)] if n_features <= max(grid) else [])


# -- cross-validation -------------------------------------------------------------------------


def cv_rows(
    X: np.ndarray,
    y: np.ndarray,
    *,
    ns: Sequence[int],
    C_grid: Sequence[float],
    cv: int,
    n_iterations: Any,
    seed: int,
) -> list[dict[str, Any]]:
    """Cross-validated scores of one behaviour for every (n, C): rows ``n``, ``C``,
    ``accuracy``, ``accuracy_std`` (over folds), ``balanced_accuracy``, ``baseline``; the scores
    are None where the rarer outcome has fewer than 2 examples."""
    from sklearn.exceptions import ConvergenceWarning

    from afford.learning import LearningConfig
    from afford.learning.search import cv_grid

    y = np.asarray(y).astype(np.int64)
    if np.bincount(y, minlength=2).min() < 2:
        empty = dict.fromkeys(("accuracy", "accuracy_std", "balanced_accuracy", "baseline"))
        return [{"n": int(n), "C": float(C), **empty} for n in ns for C in C_grid]
    config = LearningConfig(n_iterations=n_iterations, random_state=seed)
    with warnings.catch_warnings():
        # liblinear at C = 250 on a few features may stop at its iteration limit; the scores
        # are what they are, and the warning would repeat thousands of times.
        warnings.simplefilter("ignore", ConvergenceWarning)
        scores = cv_grid(
            np.asarray(X, np.float64),
            y,
            config=config,
            selections=[(int(n), None) for n in ns],
            C_values=list(C_grid),
            cv=cv,
        )
    acc, bal = scores["accuracy"], scores["balanced_accuracy"]
    baseline = float(scores["baseline"].mean())
    return [
        {
            "n": int(n),
            "C": float(C),
            "accuracy": float(acc[:, s, c].mean()),
            "accuracy_std": float(acc[:, s, c].std()),
            "balanced_accuracy": float(bal[:, s, c].mean()),
            "baseline": baseline,
        }
        for s, n in enumerate(ns)
        for c, C in enumerate(C_grid)
    ]


def accuracy_table(ctx: ExperimentContext, env: str, dataset: Path) -> list[dict[str, Any]]:
    """Every (config, behaviour, n, C) score of ``env`` (rows with ``environment``, ``config``,
    ``behaviour`` and :func:`cv_rows`' keys), each behaviour's cross-validation cached.

    The 6 x 7 cross-validations run on ``ctx.workers`` processes (:meth:`ExperimentContext.
    memo_map`): ReliefF is parallel already, but the SVM fits, two thirds of the time at
    paper scale, are one thread each. The largest representations go first, so that the last
    round does not leave a core waiting on one 20 x 20 job.
    """
    from afford.io.datasets import open_dataset

    sizes = ctx.sizes
    names = open_dataset(dataset).behaviour_names
    paths = feature_paths(ctx, dataset, list(CONFIGS))
    largest_first = sorted(CONFIGS, key=lambda c: -feature_config(c).vector_length)
    jobs, order = [], []
    for config in largest_first:
        ns = n_values(sizes["n_grid"], feature_config(config).vector_length)
        for b in range(len(names)):
            key = {
                "dataset": dataset.name,
                "config": CONFIGS[config],
                "behaviour": b,
                "ns": ns,
                "C": sizes["C_grid"],
                "cv": sizes["cv"],
                "m": sizes["n_iterations"],
            }
            path = paths[config]
            task = (str(dataset), None if path is None else str(path), b, ns, dict(sizes), ctx.seed)
            jobs.append(("parameters-cv", key, task))
            order.append((config, b))
    scored = dict(zip(order, ctx.memo_map(_cv_job, jobs, f"{env}: cross-validations"), strict=True))
    return [
        {"environment": env, "config": config, "behaviour": behaviour, **r}
        for config in CONFIGS
        for b, behaviour in enumerate(names)
        for r in scored[config, b]
    ]


def _cv_job(task: tuple) -> list[dict[str, Any]]:
    """:func:`cv_rows` of one (representation, behaviour), in a worker: the features are read
    back from their cache, so that no array is pickled."""
    from afford.io.datasets import open_dataset

    dataset, path, b, ns, sizes, seed = task
    dataset = Path(dataset)
    X = load_features(dataset, None if path is None else Path(path))
    data = open_dataset(dataset)
    y = np.asarray(data.outcomes[:, b])[np.asarray(data.done, bool)] > 0
    return cv_rows(
        X,
        y.astype(np.int64),
        ns=ns,
        C_grid=sizes["C_grid"],
        cv=sizes["cv"],
        n_iterations=sizes["n_iterations"],
        seed=seed,
    )


# -- summaries --------------------------------------------------------------------------------


def _best(rows: Sequence[dict[str, Any]]) -> dict[str, Any] | None:
    """The row of the highest accuracy; ties: fewer features, then the smaller C."""
    scored = [r for r in rows if r["accuracy"] is not None]
    if not scored:
        return None
    return min(scored, key=lambda r: (-r["accuracy"], r["n"], r["C"]))


def best_per_behaviour(rows: Sequence[dict[str, Any]], *, over: str = "nC") -> list[dict]:
    """Per (environment, config, behaviour) the best row over ``n`` and ``C`` (``over="nC"``,
    Figure 17) or, per ``n`` too, the best over ``C`` only (``over="C"``)."""
    keys = ("environment", "config", "behaviour") + (("n",) if over == "C" else ())
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    best = (_best(g) for g in groups.values())
    return [dict(b) for b in best if b is not None]


def figure16_rows(rows: Sequence[dict[str, Any]], env: str = "boxes") -> list[dict[str, Any]]:
    """Figure 16: per config and ``n``, the ``best``, ``median`` and ``worst`` accuracy over the
    behaviours (each at its best C), with the ``best_behaviour``, ``worst_behaviour`` and
    go-forward's (:data:`GO_FORWARD`) accuracy; behaviours without scores left out."""
    per_n = best_per_behaviour([r for r in rows if r["environment"] == env], over="C")
    out = []
    for config in CONFIGS:
        ns = sorted({r["n"] for r in per_n if r["config"] == config})
        for n in ns:
            cell = [r for r in per_n if r["config"] == config and r["n"] == n]
            acc = np.array([r["accuracy"] for r in cell])
            forward = [r["accuracy"] for r in cell if r["behaviour"] == GO_FORWARD]
            out.append(
                {
                    "config": config,
                    "n": n,
                    "best": float(acc.max()),
                    "median": float(np.median(acc)),
                    "worst": float(acc.min()),
                    "best_behaviour": cell[int(np.argmax(acc))]["behaviour"],
                    "worst_behaviour": cell[int(np.argmin(acc))]["behaviour"],
                    "go_forward": forward[0] if forward else None,
                }
            )
    return out


def spread_rows(best: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per environment and config, Figure 17's per-behaviour best accuracies summarised:
    ``mean``, ``worst``, ``best``, ``range`` (best - worst: how uneven over behaviours) and
    ``std``, with ``behaviours`` (how many had scores)."""
    out = []
    for env in dict.fromkeys(r["environment"] for r in best):
        for config in CONFIGS:
            acc = np.array(
                [r["accuracy"] for r in best if r["environment"] == env and r["config"] == config]
            )
            if acc.size == 0:
                continue
            out.append(
                {
                    "environment": env,
                    "config": config,
                    "mean": float(acc.mean()),
                    "worst": float(acc.min()),
                    "best": float(acc.max()),
                    "range": float(acc.max() - acc.min()),
                    "std": float(acc.std()),
                    "behaviours": int(acc.size),
                }
            )
    return out


def figure18_rows(rows: Sequence[dict[str, Any]], config: str = OVERLAP) -> dict[str, list]:
    """Figure 18 for ``config``: ``curve`` rows (environment, behaviour, n, accuracy at the best
    C) and ``mean`` rows (environment, n, mean accuracy over the behaviours), and ``best_n``
    rows (environment, behaviour, n, accuracy: the best n, fewer on ties), ``mean_best_n`` per
    environment."""
    curve = best_per_behaviour([r for r in rows if r["config"] == config], over="C")
    curve = [{k: r[k] for k in ("environment", "behaviour", "n", "C", "accuracy")} for r in curve]
    mean, best_n, mean_best_n = [], [], {}
    for env in dict.fromkeys(r["environment"] for r in curve):
        mine = [r for r in curve if r["environment"] == env]
        for n in sorted({r["n"] for r in mine}):
            acc = [r["accuracy"] for r in mine if r["n"] == n]
            mean.append({"environment": env, "n": n, "mean_accuracy": float(np.mean(acc))})
        for behaviour in dict.fromkeys(r["behaviour"] for r in mine):
            top = _best([r for r in mine if r["behaviour"] == behaviour])
            best_n.append(
                {
                    "environment": env,
                    "behaviour": behaviour,
                    "n": top["n"],
                    "accuracy": top["accuracy"],
                }
            )
        mean_best_n[env] = float(np.mean([r["n"] for r in best_n if r["environment"] == env]))
    return {"curve": curve, "mean": mean, "best_n": best_n, "mean_best_n": mean_best_n}


def findings(
    fig16: Sequence[dict], best: Sequence[dict], spread: Sequence[dict], mean_best_n: Mapping
) -> list[dict[str, Any]]:
    """The Appendix's findings (:data:`afford.experiments.paper.APPENDIX_FINDINGS`), each as a
    rule on our numbers: rows ``key``, ``finding`` (the paper's words), ``holds``, ``detail``."""
    single = [c for c in CONFIGS if c != OVERLAP]
    # 1: the best single-layer resolution by its best median (over n) is a medium one.
    top_median = {c: max(r["median"] for r in fig16 if r["config"] == c) for c in single}
    winner = max(single, key=lambda c: (top_median[c], -single.index(c)))
    # 2: no one resolution is best (ties included) for every behaviour, on boxes.
    boxes = [r for r in best if r["environment"] == "boxes" and r["config"] in single]
    winners = []
    for behaviour in dict.fromkeys(r["behaviour"] for r in boxes):
        acc = {r["config"]: r["accuracy"] for r in boxes if r["behaviour"] == behaviour}
        winners.append({c for c, a in acc.items() if a == max(acc.values())})
    common = set.intersection(*winners) if winners else set()
    by = {(r["environment"], r["config"]): r for r in spread}

    def lead(env: str) -> float:
        """How far the overlap's worst behaviour is above the best single layer's worst."""
        return by[env, OVERLAP]["worst"] - max(by[env, c]["worst"] for c in single)

    def even(env: str, label: str) -> tuple[bool, str]:
        # "Better and more invariant": no behaviour left behind, i.e. the highest accuracy of
        # the hardest behaviour. The range alone would favour 1x1, evenly mediocre.
        o = by[env, OVERLAP]
        top = max(single, key=lambda c: by[env, c]["worst"])
        return lead(env) >= 0, (
            f"{label}: worst behaviour {100 * o['worst']:.1f} % with the overlap, "
            f"{100 * by[env, top]['worst']:.1f} % at best without ({top}); range over the "
            f"behaviours {100 * o['range']:.1f} points with the overlap, "
            f"{100 * min(by[env, c]['range'] for c in single):.1f} at least without"
        )

    rows = [
        (
            "medium_best",
            winner in APPENDIX_MEDIUM_GRIDS,
            f"best median accuracy on boxes: {winner} ({100 * top_median[winner]:.1f} %)",
        ),
        (
            "no_single_best",
            not common,
            "a resolution best for every behaviour on boxes: "
            + (", ".join(sorted(common)) if common else "none"),
        ),
        ("overlap_even_boxes", *even("boxes", "boxes")),
        ("overlap_even_simple", *even("simple", "all simple objects")),
        (
            "overlap_more_evident",
            lead("simple") > lead("boxes"),
            f"the overlap's worst behaviour above the best single layer's: "
            f"{100 * lead('boxes'):.1f} points on boxes, {100 * lead('simple'):.1f} on all "
            "simple objects",
        ),
        (
            "more_features_simple",
            mean_best_n["simple"] > mean_best_n["boxes"],
            f"mean best n ({OVERLAP}): {mean_best_n['boxes']:.1f} on boxes, "
            f"{mean_best_n['simple']:.1f} on all simple objects",
        ),
    ]
    return [
        {"key": k, "finding": APPENDIX_FINDINGS[k], "holds": bool(h), "detail": d}
        for k, h, d in rows
    ]


#: The keys of Figure 17's rows.
FIGURE17_KEYS = ("environment", "config", "behaviour", "n", "C", "accuracy", "balanced_accuracy")


# -- the run ----------------------------------------------------------------------------------


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Recompute the representations' features, cross-validate, summarise: every number of
    the report and its figures in the results (:func:`render` draws them)."""
    from afford.learning import LearningConfig

    sizes = ctx.sizes
    datasets = {
        env: ctx.dataset(sampler, sizes[f"{env}_episodes"])
        for env, (sampler, _) in ENVIRONMENTS.items()
    }
    rows = [r for env, path in datasets.items() for r in accuracy_table(ctx, env, path)]
    fig16 = figure16_rows(rows)
    best = best_per_behaviour(rows)
    fig17 = [{k: r[k] for k in FIGURE17_KEYS} for r in best]
    spread = spread_rows(best)
    fig18 = figure18_rows(rows)
    found = findings(fig16, best, spread, fig18["mean_best_n"])
    results = {
        "datasets": {env: path.name for env, path in datasets.items()},
        "environments": {env: {"sampler": s, "paper": p} for env, (s, p) in ENVIRONMENTS.items()},
        "representations": representations(),
        "n_neighbors": LearningConfig().n_neighbors,
        "accuracy": rows,
        "figure16": fig16,
        "figure17": fig17,
        "spread": spread,
        "figure18": fig18,
        "findings": found,
        "findings_holding": sum(f["holds"] for f in found),
        "findings_total": len(found),
    }
    return ExperimentOutput(
        results=results,
        headline=headlines(fig16, spread, fig18["mean_best_n"], found),
    )


#: The figures of the report.
FIGURES = ("figure16.png", "figure17.png", "figure18.png")


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: Figures 16-18 into ``folder``, the body returned.

    Parameters
    ----------
    results : dict
        :func:`run`'s results as ``results.json`` holds them.
    folder : path
        Where the three figures are written.

    Returns
    -------
    Rendered
    """
    from afford.experiments.parameters_plot import (
        parameters_markdown,
        save_figure16,
        save_figure17,
        save_figure18,
    )

    folder = Path(folder)
    # The representations as run, in their order (the panels and bar groups follow it).
    configs = [r["config"] for r in results["representations"]]
    save_figure16(results["figure16"], folder / FIGURES[0], configs=configs)
    save_figure17(results["figure17"], folder / FIGURES[1], configs=configs)
    save_figure18(results["figure18"], folder / FIGURES[2])
    markdown = parameters_markdown(results, results["sizes"])
    return Rendered(markdown=markdown, figures=list(FIGURES))


def headlines(
    fig16: Sequence[dict], spread: Sequence[dict], mean_best_n: Mapping, found: Sequence[dict]
) -> list[Headline]:
    """The rows ``afford reproduce`` sets beside the paper (which gives figures, no numbers)."""
    out = [
        Headline(
            name=f"boxes: best median accuracy, {c}",
            unit="%",
            ours=max(r["median"] for r in fig16 if r["config"] == c),
        )
        for c in CONFIGS
    ]
    for env, label in (("boxes", "boxes"), ("simple", "all simple objects")):
        worst = {r["config"]: r["worst"] for r in spread if r["environment"] == env}
        out.append(
            Headline(name=f"{label}: worst behaviour, {OVERLAP}", unit="%", ours=worst[OVERLAP])
        )
        out.append(
            Headline(
                name=f"{label}: worst behaviour, best single-layer grid",
                unit="%",
                ours=max(v for c, v in worst.items() if c != OVERLAP),
            )
        )
        out.append(
            Headline(name=f"{label}: mean best n, {OVERLAP}", unit="", ours=mean_best_n[env])
        )
    out.append(
        Headline(
            name=f"the Appendix's {len(found)} findings holding",
            unit="",
            ours=float(sum(f["holds"] for f in found)),
        )
    )
    return out
