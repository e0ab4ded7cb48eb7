"""``economy`` (paper 5.3, Figure 8, Table 4, 5.3.2): do learned affordances give perceptual
economy? On the ``clutter`` experiment's cached 5.1 dataset and model:

* accuracy against the number ``n`` of ReliefF features (1, 2, 4, ..., 2048, all 3900) per
  behaviour by cross-validation (:func:`afford.learning.search.cv_grid`: ReliefF once per fold,
  its ranking serving every ``n``), and the smallest ``n`` within 1 point of the best (the
  paper: at most 10 % of the features suffice);
* Figure 8 (relevance per grid cell, :mod:`afford.experiments.economy_plot`), Table 4 (the 20
  most relevant features, named by :mod:`afford.perception.layout`), and 5.3.2's shares of
  distance / lateral-shape (theta) / longitudinal-shape (phi) features among the top 20 and 320,
  from the learned model's ReliefF weights (on all episodes);
* the economy measured: ``predict_image`` (only the features the model uses) against computing
  all 3900 features and predicting, on the learned model.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments import clutter
from afford.experiments.config import Counts, LearnedConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.paper import ECONOMY_MAX_FEATURE_SHARE, ECONOMY_TOP20_SHARES
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.perception.layout import GROUPS, FeatureConfig, feature_table
from afford.validation import PositiveInt, frozen

__all__ = [
    "SIZES",
    "EconomyConfig",
    "TOLERANCE",
    "n_grid",
    "accuracy_curve",
    "smallest_within",
    "top_features",
    "category_shares",
    "time_predictions",
    "time_extraction",
    "run",
    "render",
]

#: How far below the best accuracy an ``n`` may be and still count as enough (1 point).
TOLERANCE = 0.01


def n_grid(vector_length: int) -> list[int]:
    """``1, 2, 4, ...`` below ``vector_length``, then ``vector_length`` itself (all features)."""
    grid = [1 << k for k in range(int(vector_length).bit_length()) if 1 << k < vector_length]
    return [*grid, int(vector_length)]


@frozen
class EconomyConfig(LearnedConfig):
    """The ``clutter`` experiment's dataset and model (:class:`LearnedConfig`, so both are
    shared), the ``n`` grid, the tops of 5.3.2 and the timing.

    Attributes
    ----------
    n_grid : tuple of int
        The numbers of features of the accuracy curve.
    tops : tuple of int
        The tops whose features are placed and counted by kind (5.3.2).
    timing_images : int
        How many of the dataset's range images are timed.
    timing_repeats : int
        How often.
    """

    n_grid: Counts
    tops: Counts
    timing_images: PositiveInt
    timing_repeats: PositiveInt


#: The config per scale.
SIZES: dict[str, EconomyConfig] = {
    scale: EconomyConfig(
        episodes=sizes.episodes,
        n_relevant=sizes.n_relevant,
        C=sizes.C,
        cv=sizes.cv,
        n_grid=n_grid(FeatureConfig().vector_length),
        tops=(20, 320),
        timing_images=images,
        timing_repeats=5,
    )
    for (scale, sizes), images in zip(clutter.SIZES.items(), (10, 50), strict=True)
}


def accuracy_curve(
    X: np.ndarray, Y: np.ndarray, *, config: Any, n_values: Sequence[int], cv: int, names: Sequence
) -> list[dict[str, Any]]:
    """Cross-validated accuracy of each behaviour with the top ``n`` ReliefF features.

    Parameters
    ----------
    X : (N, F) float, the features; Y : (N, k) 0/1, the outcomes
    config : afford.learning.LearningConfig
        ReliefF's ``m``, ``k``, the seed of ReliefF and the folds, the SVM's ``C``; its
        ``n_relevant`` is replaced by each of ``n_values``.
    n_values : sequence of int, the numbers of features; names : the behaviours' names
    cv : int
        Folds (``cross_validate``'s: the curve at the model's ``n`` is ``clutter``'s accuracy).

    Returns
    -------
    list of dict
        One row per behaviour and ``n``: ``behaviour``, ``n``, ``accuracy`` and ``accuracy_std``
        (over folds), ``balanced_accuracy``, ``baseline`` (majority of the training folds);
        the scores are None for a behaviour whose rarer outcome has fewer than 2 examples.
    """
    from afford.learning.evaluation import outcome_matrix
    from afford.learning.search import cv_grid

    X = np.asarray(X, dtype=np.float64)
    Y = outcome_matrix(Y, X.shape[0])
    rows = []
    for b, name in enumerate(names):
        if np.bincount(Y[:, b], minlength=2).min() < 2:
            empty = {"accuracy": None, "accuracy_std": None, "balanced_accuracy": None}
            rows += [{"behaviour": name, "n": int(n), **empty, "baseline": None} for n in n_values]
            continue
        scores = cv_grid(
            X,
            Y[:, b],
            config=config,
            selections=[(int(n), None) for n in n_values],
            C_values=[config.C],
            cv=cv,
        )
        accuracy, balanced = scores["accuracy"][:, :, 0], scores["balanced_accuracy"][:, :, 0]
        baseline = float(scores["baseline"].mean())
        rows += [
            {"behaviour": name, "n": int(n), "accuracy": float(accuracy[:, s].mean())}
            | {"accuracy_std": float(accuracy[:, s].std()), "baseline": baseline}
            | {"balanced_accuracy": float(balanced[:, s].mean())}
            for s, n in enumerate(n_values)
        ]
    return rows


def smallest_within(
    rows: Sequence[dict], names: Sequence[str], *, vector_length: int, tolerance: float = TOLERANCE
) -> list[dict[str, Any]]:
    """Per behaviour the smallest ``n`` whose accuracy is within ``tolerance`` of its best.

    Returns
    -------
    list of dict
        ``behaviour``, ``n``, ``accuracy`` (at that n), ``best_n`` (the smallest n with the
        best accuracy), ``best_accuracy``, ``share`` (``n / vector_length``); None values for a
        behaviour without scores.
    """
    out = []
    for name in names:
        curve = sorted((r for r in rows if r["behaviour"] == name), key=lambda r: r["n"])
        scored = [r for r in curve if r["accuracy"] is not None]
        if not scored:
            keys = ("n", "accuracy", "best_n", "best_accuracy", "share")
            out.append({"behaviour": name, **dict.fromkeys(keys)})
            continue
        best = max(r["accuracy"] for r in scored)
        best_row = next(r for r in scored if r["accuracy"] == best)
        # The float tolerance keeps an accuracy exactly 1 point below the best (a fold mean of
        # counts) on the "within" side.
        enough = next(r for r in scored if r["accuracy"] >= best - tolerance - 1e-12)
        out.append(
            {
                "behaviour": name,
                "n": enough["n"],
                "accuracy": enough["accuracy"],
                "best_n": best_row["n"],
                "best_accuracy": best,
                "share": enough["n"] / vector_length,
            }
        )
    return out


def _ranking(weights: np.ndarray) -> np.ndarray:
    """Feature indices by weight, highest first; ties: lower index first (``ReliefF.ranking_``)."""
    return np.argsort(-np.asarray(weights, dtype=np.float64), kind="stable")


def top_features(
    relevance: np.ndarray, names: Sequence[str], feature_config: FeatureConfig, *, top: int = 20
) -> list[dict[str, Any]]:
    """The ``top`` most relevant features of each behaviour (Table 4), named by the layout.

    Parameters
    ----------
    relevance : (k, F) float
        ReliefF weights per behaviour (``AffordanceModel.relevance_``); a behaviour whose
        weights are all 0 (one outcome only) has no rows.

    Returns
    -------
    list of dict
        ``behaviour``, ``rank`` (1 first), ``index``, ``name`` (:func:`feature_name`), ``type``
        (``"distance"``, ``"theta"`` or ``"phi"``), ``cell`` (``"L<layer> r<row>c<col>"``),
        ``layer``, ``row``, ``col``, ``stat`` (distance), ``lo_deg`` / ``hi_deg`` (a bin's
        range; None for distance), ``weight``.
    """
    table = feature_table(feature_config)
    rows = []
    for weights, name in zip(np.asarray(relevance), names, strict=True):
        if not np.any(weights):
            continue
        for rank, index in enumerate(_ranking(weights)[:top], start=1):
            rec = table[index]
            histogram = rec["group"] != "distance"
            rows.append(
                {
                    "behaviour": name,
                    "rank": rank,
                    "index": int(index),
                    "name": str(rec["name"]),
                    "type": str(rec["group"]),
                    "cell": f"L{rec['layer']} r{rec['row']}c{rec['col']}",
                    "layer": int(rec["layer"]),
                    "row": int(rec["row"]),
                    "col": int(rec["col"]),
                    "stat": str(rec["stat"]),
                    "lo_deg": float(rec["lo_deg"]) if histogram else None,
                    "hi_deg": float(rec["hi_deg"]) if histogram else None,
                    "weight": float(weights[index]),
                }
            )
    return rows


def category_shares(
    relevance: np.ndarray,
    names: Sequence[str],
    feature_config: FeatureConfig,
    *,
    tops: Sequence[int] = (20, 320),
) -> list[dict[str, Any]]:
    """Shares of distance / theta / phi features among each behaviour's top ``n`` (5.3.2).

    Returns
    -------
    list of dict
        ``behaviour``, ``top``, and the share of each group of
        :data:`afford.perception.layout.GROUPS` among its top ``top`` features (they sum to 1).
    """
    groups = feature_table(feature_config)["group"]
    rows = []
    for weights, name in zip(np.asarray(relevance), names, strict=True):
        if not np.any(weights):
            continue
        ranking = _ranking(weights)
        for top in tops:
            chosen = groups[ranking[:top]]
            rows.append(
                {
                    "behaviour": name,
                    "top": int(top),
                    **{g: float(np.mean(chosen == g)) for g in GROUPS},
                }
            )
    return rows


def _base_shares(feature_config: FeatureConfig) -> dict[str, float]:
    """The shares of the groups among all features (what a random selection would hold)."""
    groups = feature_table(feature_config)["group"]
    return {g: float(np.mean(groups == g)) for g in GROUPS}


def time_predictions(model: Any, images: np.ndarray, *, repeats: int) -> dict[str, Any]:
    """The economy measured: ``predict_image`` against all features then the SVMs.

    Each way is run once on every image to warm up (compiled kernels, caches), then
    ``repeats`` times over all images; a repeat's time is divided by the images.

    Parameters
    ----------
    model : afford.learning.AffordanceModel
    images : (n, H, W) float32, range images; repeats : int

    Returns
    -------
    dict
        ``images``, ``repeats``, ``features_used`` (the union over behaviours),
        ``features_all``, ``selected_ms`` and ``all_ms`` (median per image over the repeats),
        ``selected_ms_runs`` and ``all_ms_runs`` (every repeat), ``speedup``, and ``agree``:
        whether both ways predicted the same for every image (they must).
    """
    from afford.perception import extract_features

    config, scanner = model.perception_configs()

    def selected(image: np.ndarray) -> np.ndarray:
        return np.asarray(model.predict_image(image), dtype=bool)

    def everything(image: np.ndarray) -> np.ndarray:
        vector = extract_features(image, feature_config=config, scanner=scanner)
        return np.asarray(model.decision_function(vector[None, :]) > 0.0).reshape(-1)

    agree = all(np.array_equal(selected(im), everything(im)) for im in images)
    runs: dict[str, list[float]] = {"selected": [], "all": []}
    for _ in range(repeats):
        for key, way in (("selected", selected), ("all", everything)):
            start = time.perf_counter()
            for image in images:
                way(image)
            runs[key].append(1e3 * (time.perf_counter() - start) / len(images))
    selected_ms, all_ms = float(np.median(runs["selected"])), float(np.median(runs["all"]))
    return {
        "images": int(len(images)),
        "repeats": int(repeats),
        "features_used": int(model.union_features_.size),
        "features_all": int(model.n_features_in_),
        "selected_ms": selected_ms,
        "all_ms": all_ms,
        "selected_ms_runs": runs["selected"],
        "all_ms_runs": runs["all"],
        "speedup": all_ms / selected_ms,
        "agree": bool(agree),
    }


def time_extraction(
    images: np.ndarray, select: np.ndarray | None, model: Any, *, repeats: int
) -> float:
    """Median time per image (ms) of computing the features ``select`` (None: all) of
    ``images`` with the model's feature config and scanner, after one warm-up pass."""
    from afford.perception import FeatureExtractor

    config, scanner = model.perception_configs()
    extractor = FeatureExtractor(config, scanner, select=select)
    for image in images:
        extractor(image)
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        for image in images:
            extractor(image)
        runs.append(1e3 * (time.perf_counter() - start) / len(images))
    return float(np.median(runs))


def _behaviour_curve(task: tuple[str, int, str, Any, list[int], int]) -> list[dict[str, Any]]:
    """One behaviour's :func:`accuracy_curve` on the dataset at ``task[0]``."""
    from afford.io.datasets import open_dataset

    path, b, name, config, n_values, cv = task
    data = open_dataset(path)
    X, Y = data.features[data.done], data.outcomes[data.done][:, [b]]
    return accuracy_curve(X, Y, config=config, n_values=n_values, cv=cv, names=[name])


def _curve(
    ctx: ExperimentContext, dataset: Any, grid: list[int], names: list[str]
) -> list[dict[str, Any]]:
    """:func:`accuracy_curve` at ``grid`` and the model's ``n_relevant`` (to check against
    ``clutter``), one behaviour per worker process, each memoised as it finishes."""
    import dataclasses

    from afford.learning import LearningConfig

    sizes = ctx.sizes
    config = LearningConfig(n_relevant=sizes["n_relevant"], C=sizes["C"])
    n_values = sorted({*grid, sizes["n_relevant"]})
    jobs = [
        (
            f"economy-curve-{b}",
            {"dataset": dataset.name, "behaviour": name, "config": dataclasses.asdict(config)}
            | {"n_values": n_values, "cv": sizes["cv"]},
            (str(dataset), b, name, config, n_values, sizes["cv"]),
        )
        for b, name in enumerate(names)
    ]
    curves = ctx.memo_map(_behaviour_curve, jobs, f"accuracy against n ({len(n_values)} values)")
    return [row for rows in curves for row in rows]


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Learn (cached), cross-validate every n, rank and place the features, time predictions:
    every number of the report and its figures in the results (:func:`render` draws them)."""
    from afford.behaviours import BEHAVIOUR_ANGLES_DEG
    from afford.config import to_dict
    from afford.errors import InputError
    from afford.experiments.economy_plot import (
        cell_relevance,
        fine_relevance,
        paper_numbers,
        relevance_rows,
    )
    from afford.io.datasets import open_dataset

    sizes = ctx.sizes
    # The datasets of ctx.dataset have the default feature layout: check before exploring.
    length = FeatureConfig().vector_length
    grid = [int(n) for n in sizes["n_grid"]]
    if grid != sorted(set(grid)) or grid[0] < 1 or grid[-1] != length:
        raise InputError("n_grid", grid, f"must rise from 1 or more to all {length} features")
    dataset, learned, accuracy = clutter.learn_sampler(ctx, "clutter")
    model = learned.model
    names = [row["name"] for row in accuracy]
    feature_config = model.perception_configs()[0] or FeatureConfig()
    rows = _curve(ctx, dataset, grid, names)
    curve = [r for r in rows if r["n"] in grid]
    at_model = [r for r in rows if r["n"] == sizes["n_relevant"]]
    smallest = smallest_within(curve, names, vector_length=length)
    relevance = model.relevance_
    top20 = top_features(relevance, names, feature_config, top=20)
    shares = category_shares(relevance, names, feature_config, tops=sizes["tops"])
    cells = cell_relevance(relevance, model.selected_features_, feature_config)
    fine = fine_relevance(cells, feature_config)
    data = open_dataset(dataset)
    picked = np.flatnonzero(data.done)[: sizes["timing_images"]]
    images = np.stack([np.asarray(data.range_images[int(i)]) for i in picked])
    ctx.say(0, 1, f"timing predictions on {len(images)} range images")
    reps = sizes["timing_repeats"]
    timing = time_predictions(model, images, repeats=reps)
    # The features an image must yield if each behaviour used only its smallest n within
    # 1 point (its top n by the learned model's ReliefF ranking).
    chosen = [
        _ranking(w)[: row["n"]]
        for w, row in zip(relevance, smallest, strict=True)
        if row["n"] is not None and np.any(w)
    ]
    union = np.unique(np.concatenate(chosen)) if chosen else np.zeros(0, np.int64)
    timing["curve_features"] = int(union.size)
    timing["curve_share"] = union.size / length
    timing["used_share"] = timing["features_used"] / length
    for key, select in (("curve", union), ("used", model.union_features_), ("all", None)):
        timing[f"extract_{key}_ms"] = time_extraction(images, select, model, repeats=reps)
    timing["predict_overhead_ms"] = timing["selected_ms"] - timing["extract_used_ms"]
    ctx.say(1, 1, "timed")

    angles = dict(zip(names, BEHAVIOUR_ANGLES_DEG, strict=False)) if len(names) == 7 else {}
    go_forward = next((n for n, a in angles.items() if a == 0.0), names[0])
    cell_rows, band_rows = relevance_rows(cells, fine, names, angles, feature_config)
    scored = [r for r in smallest if r["n"] is not None]
    gf_shares = next((r for r in shares if r["behaviour"] == go_forward and r["top"] == 20), None)
    results = {
        "dataset": dataset.name,
        "model": learned.path.name,
        "behaviours": names,
        "go_forward": go_forward,
        "vector_length": length,
        "tolerance": TOLERANCE,
        "clutter_accuracy": accuracy,
        "at_model_n": at_model,
        "accuracy_vs_n": curve,
        "smallest_n_within_1pt": smallest,
        "largest_share": max((r["share"] for r in scored), default=None),
        "mean_smallest_n": float(np.mean([r["n"] for r in scored])) if scored else None,
        "behaviours_within_paper_share": sum(
            r["share"] <= ECONOMY_MAX_FEATURE_SHARE for r in scored
        ),
        "top20": top20,
        "category_shares": shares,
        "category_base": _base_shares(feature_config),
        "cell_relevance": cell_rows,
        "bands": band_rows,
        "economy": timing,
        "paper": paper_numbers(length),
        # The layout Figure 8's cells are drawn on (render has no model to ask).
        "feature_config": to_dict(feature_config),
    }
    headline = [
        Headline(
            name="largest smallest n within 1 point, share of the features",
            unit="%",
            ours=results["largest_share"],
            paper=ECONOMY_MAX_FEATURE_SHARE,
        ),
        Headline(name="mean smallest n within 1 point", unit="", ours=results["mean_smallest_n"]),
        *(
            Headline(
                name=f"go-forward top 20: {group} share",
                unit="%",
                ours=None if gf_shares is None else gf_shares[group],
                paper=ECONOMY_TOP20_SHARES[group],
            )
            for group in GROUPS
        ),
        Headline(name="predict_image, features used", unit="ms", ours=timing["selected_ms"]),
        Headline(name="all 3900 features, then predict", unit="ms", ours=timing["all_ms"]),
    ]
    return ExperimentOutput(
        results=results,
        headline=headline,
    )


#: The figures of the report.
FIGURES = ("accuracy_vs_n.png", "relevance.png")


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: both figures into ``folder``, the body returned.

    Parameters
    ----------
    results : dict
        :func:`run`'s results as ``results.json`` holds them.
    folder : path
        Where ``accuracy_vs_n.png`` and ``relevance.png`` are written.

    Returns
    -------
    Rendered
    """
    from afford._files import atomic_savefig
    from afford.config import from_dict
    from afford.experiments.economy_plot import (
        cells_from_rows,
        curve_figure,
        fine_relevance,
        markdown,
        relevance_figure,
    )

    folder = Path(folder)
    names = results["behaviours"]
    feature_config = from_dict(FeatureConfig, results["feature_config"])
    curve = curve_figure(
        results["accuracy_vs_n"],
        results["smallest_n_within_1pt"],
        paper_share=results["paper"]["max_feature_share"],
    )
    atomic_savefig(folder / FIGURES[0], curve, dpi=120)
    cells = cells_from_rows(results["cell_relevance"], names, feature_config.n_cells)
    fine = fine_relevance(cells, feature_config)
    atomic_savefig(folder / FIGURES[1], relevance_figure(fine, names, feature_config), dpi=120)
    return Rendered(markdown=markdown(results["sizes"], results), figures=list(FIGURES))
