"""Is it the features' resolution (the histograms' bins, the grid's cells) that keeps the
predicted critical values off?

Issue 28, deliverable 3, the features. The paper's features histogram the two angles of the
surface normals in 18 bins of 20 deg (``FeatureConfig.n_bins``); the ramps' critical slopes are
23.5 deg head-on, and the error to explain is ~1.7 deg over three behaviours. This computes
the features again with finer (or coarser) bins from the range images the datasets keep (the
same scans, the same noise), or on a finer grid of cells (``--grid``: 10 x 10 instead of 5 x 5,
at 18 bins), re-scans the committed sweep's scenes keeping their images (draw
0: the committed sweep's noise seeds, so at 18 bins the features are the committed ones, which
is checked), fits the same learner on each and reads the sweep as the experiment does (the
first refused value).

    nice python bench/diagnose_bins.py --experiment ramps --seed 0 --cache DIR \\
        [--bins 18 36] [--grid 10] [--learner hgb|svm] [--json out.json]

``DIR`` is the experiment's data folder (``afford experiment ramps --scale paper --seed S --out
OUT`` writes it to ``OUT/data``), which holds the random and the active run; nothing is
explored (a missing run is an error). Learners: ``hgb`` the trees beside the active side
(``afford.experiments.sweep_active.active_trees``: ReliefF's 320, the mean of five), ``svm`` the
paper's (ReliefF's 160, C = 250). Each row: the MAE over the seven behaviours and over turn-20,
turn+0, turn+20, and the signed error. Nothing under ``reproduction/`` is written.
docs/experiments.md, "What keeps the critical values off", has the numbers.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from critical_common import (  # noqa: E402
    EXPERIMENTS,
    committed_runs,
    say,
    sweep_draws,
    sweep_mae,
    write_report,
)


def feature_configs(bins: list[int], grids: list[int]) -> dict[tuple[int, int], Any]:
    """Per (grid_size, n_bins): the FeatureConfig, the paper's but for the one changed."""
    from afford.perception import FeatureConfig

    configs = {(5, n): FeatureConfig(n_bins=n) for n in bins}
    configs.update({(g, 18): FeatureConfig(grid_size=g) for g in grids})
    return configs


def featurize(images: Any, done: np.ndarray, configs: dict) -> dict[Any, np.ndarray]:
    """Per key of ``configs``, (n_done, F) float32 features of the images (the ``parameters``
    experiment's :func:`~afford.experiments.representations.compute_features`: the images read
    once for every config)."""
    from afford.experiments.representations import compute_features
    from afford.geometry import ScannerSpec

    computed = compute_features(images, done, list(configs.values()), ScannerSpec())
    return dict(zip(configs, computed, strict=True))


def margins_of(learner: str, X: np.ndarray, Y: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(n_scenes, 7) margins of the learner fitted on (X, Y), on the sweep's features F."""
    from afford.experiments.sweep_active import active_trees
    from afford.learning import BoostedAffordanceModel, LearningConfig
    from afford.learning.pipeline import BehaviourClassifier

    if learner == "hgb":
        model = BoostedAffordanceModel(active_trees(), n_threads=1).fit(X, Y.astype(np.int8))
        return np.asarray(model.decision_function(F))
    config = LearningConfig(n_relevant=160, C=250.0)
    return np.stack(
        [BehaviourClassifier(config).fit(X, Y[:, b]).decision_function(F) for b in range(7)], 1
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--experiment", choices=tuple(EXPERIMENTS), default="ramps")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cache", type=Path, required=True, help="the experiment's data folder")
    parser.add_argument("--bins", type=int, nargs="+", default=[18, 36])
    parser.add_argument(
        "--grid", type=int, nargs="*", default=[], help="grid sizes, at 18 bins (5: the paper's)"
    )
    parser.add_argument("--learner", choices=("hgb", "svm"), default="hgb")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    from afford.io.datasets import open_dataset

    name, e = args.experiment, EXPERIMENTS[args.experiment]
    r, runs = committed_runs(name, args.seed, args.cache)
    started = time.perf_counter()
    images = sweep_draws(name, args.seed, r, 1, args.cache)[0]  # draw 0: the committed noise
    say(f"sweep images: {images.shape} ({time.perf_counter() - started:.0f} s)")
    configs = feature_configs(args.bins, args.grid)
    sweep = featurize(images, np.ones(len(images), bool), configs)
    values = np.asarray(r["sweep"]["values"], dtype=float)
    rows = r[e["rows"]]
    training = {}
    for side, path in runs.items():
        data = open_dataset(path)
        done = np.asarray(data.done)
        features = featurize(data.range_images, done, configs)
        if (5, 18) in features:  # the paper's: the datasets' own features, to the bit
            if not np.array_equal(features[5, 18], np.asarray(data.features[:][done])):
                raise RuntimeError(f"{path.name}: its features are not its images' at 18 bins")
        training[side] = features, (np.asarray(data.outcomes[:][done]) == 1).astype(np.int64)
    report: dict[str, Any] = {"experiment": name, "seed": args.seed, "learner": args.learner}
    report["rows"] = []
    for key in configs:
        grid_size, n_bins = key
        F = sweep[key]
        for side, (features, Y) in training.items():
            X = features[key]
            t0 = time.perf_counter()
            predicted = margins_of(args.learner, X, Y, F) > 0
            read = sweep_mae(rows, values, predicted, e)
            row = {
                "grid_size": grid_size,
                "n_bins": n_bins,
                "features": int(X.shape[1]),
                "training": side,
                "mae": read["mae"],
                "inner3": read["inner3"],
                "signed": read["signed"],
                "cells": read["cells"],
                "fit_s": round(time.perf_counter() - t0, 1),
            }
            report["rows"].append(row)
            say(row)
    write_report(report, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
