"""What keeps the boundary experiment's accuracy (Figure 15(b)) off the paper's 85 %: measured.

Issue 28, deliverable 3, for the collision boundary. The boxes near the boundary are the
committed ``boundary`` run's (placed by the run's seed, simulated and scanned once, read back
from the experiment's cache); only the training side varies, and nothing is chosen on the
boxes. The go-forward classifier is the experiment's (ReliefF top n, a linear SVM, C = 250),
trained on:

* the first 1250, 2500 and 5000 episodes of the random hanging run (the learning curve: is it
  the amount of data?);
* the active hanging run of 5000 (the experiment's active side), and both runs together
  (10,000 interactions: does data near the boundary keep helping?);
* more features than Figure 15's largest n (640, 1280: is it the features?);
* a cost of 2 on a false "afforded" (``LearningConfig.false_afforded_cost``: is it the prior?
  most errors are boxes called traversable);
* with ``--learner hgb``, instead: boosted trees on all 3900 features (``afford learn --learner
  hgb``'s, one thread) and on ReliefF's 320 most relevant (the SVM's selection at 320, the
  experiment's trees at n = 320) on the random run, the active run and both (is it the
  learner?), each read at 0 and at the training prior's log-odds (is it the prior?).

Each row: the accuracy on the boxes, the balanced accuracy, and the false "afforded" and false
"blocked" counts. Run (from the repository root, with the ``boundary`` experiment's data
folder of a paper-scale run, ``afford experiment boundary --scale paper --seed S --out DIR``
writes it to ``DIR/data``)::

    nice python bench/diagnose_boundary.py --data runs/boundary/seed-0/data --seed 0 \\
        --json runs/diagnose/boundary-0.json

Where the errors lie: ``python bench/diagnose_boundary.py --bands
reproduction/runs/seed-0/boundary/results.json [...]`` reads the committed runs' boxes (their
distance to the grid's collision boundary, their physics and the paper's learner's prediction
at the largest n) and prints, per 2 cm band inside and outside the boundary, the share called
wrong; nothing is fitted.

Nothing is explored or simulated that the run did not cache (a missing cache is an error, not
a run of hours). docs/experiments.md, "What keeps the critical values off", has the numbers.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

GO_FORWARD = 3


def boxes(ctx: Any) -> tuple[np.ndarray, np.ndarray]:
    """The committed run's boxes: features (n, 3900) and go-forward's physics (n,) bool."""
    from afford.experiments import body_size
    from afford.experiments.boundary import boundary_boxes
    from afford.experiments.hanging_grid import grid_sweeps
    from afford.sim.robot import RobotSpec

    grids = grid_sweeps(ctx, label=body_size.GRID_LABEL, step_m=ctx.sizes["grid_step_m"])
    _, F, y, _ = boundary_boxes(ctx, grids, RobotSpec())
    return np.asarray(F), np.asarray(y, dtype=bool)


def training(path: Path, first: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    from afford.io.datasets import open_dataset

    data = open_dataset(path)
    done = np.asarray(data.done)
    if not done.all():
        raise SystemExit(f"{path} has unfinished episodes")
    n = done.size if first is None else first
    X = np.asarray(data.features[:n], dtype=np.float32)
    y = np.asarray(data.outcomes[:n])[:, GO_FORWARD].astype(np.int64)
    return X, y


def score(X: np.ndarray, y: np.ndarray, F: np.ndarray, truth: np.ndarray, **settings: Any):
    """The experiment's go-forward classifier (``LearningConfig(**settings)``) fitted on
    (X, y), scored on the boxes."""
    from afford.learning import LearningConfig
    from afford.learning.pipeline import BehaviourClassifier

    started = time.perf_counter()
    predicted = BehaviourClassifier(LearningConfig(**settings)).fit(X, y).predict(F) == 1
    return {**box_scores(predicted, truth), "fit_s": round(time.perf_counter() - started, 1)}


def score_trees(
    X: np.ndarray,
    y: np.ndarray,
    F: np.ndarray,
    truth: np.ndarray,
    n_relevant: int | None,
    n_models: int = 1,
) -> dict[str, dict[str, Any]]:
    """Boosted trees (``afford learn --learner hgb [--tree-features n_relevant]``, one thread)
    fitted once on (X, y), scored on the boxes read at log-odds 0 and (``"prior"``) at the
    training prior's log-odds; ``n_models``: the mean of that many models stopped early on
    their own splits (``--tree-models``)."""
    from afford.learning import BoostingConfig
    from afford.learning.boosting import BoostedBehaviourClassifier

    started = time.perf_counter()
    config = BoostingConfig(n_relevant=n_relevant, n_models=n_models)
    margins = BoostedBehaviourClassifier(config, n_threads=1).fit(X, y).decision_function(F)
    fit_s = round(time.perf_counter() - started, 1)
    prior = float(np.mean(y == 1))
    return {
        name: {**box_scores(margins > threshold, truth), "fit_s": fit_s}
        for name, threshold in (("0", 0.0), ("prior", float(np.log(prior / (1 - prior)))))
    }


def box_scores(predicted: np.ndarray, truth: np.ndarray) -> dict[str, Any]:
    """Accuracy, balanced accuracy and the false "afforded" / "blocked" counts on the boxes."""
    recall = [float(np.mean(predicted[truth == v] == v)) for v in (False, True)]
    return {
        "accuracy": float(np.mean(predicted == truth)),
        "balanced_accuracy": float(np.mean(recall)),
        "false_afforded": int(np.sum(predicted & ~truth)),
        "false_blocked": int(np.sum(~predicted & truth)),
    }


def bands(paths: list[Path], width_m: float = 0.02) -> list[dict[str, Any]]:
    """Per band of distance to the collision boundary, over the runs' boxes: how many lie
    inside (fail in the physics) and outside, and the share of each the model called wrong."""
    distance, success, predicted = [], [], []
    for path in paths:
        boxes = json.loads(path.read_text())["boxes"]
        for plane in boxes.values():
            distance += plane["distance_m"]
            success += plane["success"]
            predicted += plane["predicted_max_n"]
    d, s, p = np.asarray(distance), np.asarray(success, bool), np.asarray(predicted, bool)
    rows = []
    n_bands = max(1, int(np.ceil(d.max() / width_m - 1e-9)))
    for k in range(n_bands):
        lo = k * width_m
        # The last band holds its upper edge too (a box at the band's full width).
        band = (d >= lo) & ((d < lo + width_m) | (k == n_bands - 1))
        inside, outside = band & ~s, band & s
        rows.append(
            {
                "from_m": round(float(lo), 3),
                "to_m": round(float(lo + width_m), 3),
                "inside": int(inside.sum()),
                "inside_called_afforded": float(p[inside].mean()) if inside.any() else None,
                "outside": int(outside.sum()),
                "outside_called_blocked": float((~p[outside]).mean()) if outside.any() else None,
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    from critical_common import tree_models_argument

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, help="the boundary run's data dir")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument(
        "--learner", choices=("svm", "hgb"), default="svm", help="the rows' go-forward classifier"
    )
    parser.add_argument(
        "--tree-features",
        nargs="+",
        default=["all", "320"],
        help="with --learner hgb: the trees' features, 'all' or ReliefF's N (default: both)",
    )
    tree_models_argument(parser)
    parser.add_argument(
        "--bands", type=Path, nargs="+", default=None, help="committed results.json files"
    )
    args = parser.parse_args(argv)
    if args.bands is not None:
        from critical_common import write_report

        write_report({"runs": [str(p) for p in args.bands], "bands": bands(args.bands)}, args.json)
        return 0
    if args.data is None:
        raise SystemExit("--data: the boundary run's data dir is required without --bands")
    folder = args.data / "datasets"
    found = {
        kind: sorted(folder.glob(f"hanging-{kind}5000-s{args.seed}-*.zarr"))
        for kind in ("", "active-")
    }
    if not all(len(paths) == 1 for paths in found.values()):
        raise SystemExit(
            f"--data {args.data}: no single random and active hanging run of seed "
            f"{args.seed} ({found})"
        )
    random_path, active_path = found[""][0], found["active-"][0]
    from critical_common import context_for, write_report

    from afford.experiments import boundary

    ctx = context_for(args.seed, args.data, name="boundary", sizes=boundary.SIZES["paper"].sizes())
    F, truth = boxes(ctx)
    rows: list[dict[str, Any]] = []

    def add(name: str, y: np.ndarray, settings: dict[str, Any], scores: dict[str, Any]) -> None:
        rows.append({"training": name, "episodes": int(len(y)), **settings, **scores})
        print(json.dumps(rows[-1]), file=sys.stderr, flush=True)

    def add_svm(name: str, X: np.ndarray, y: np.ndarray, **settings: Any) -> None:
        settings = {"C": 250.0, **settings}
        add(name, y, settings, score(X, y, F, truth, **settings))

    X, y = training(random_path)
    Xa, ya = training(active_path)
    both = np.concatenate([X, Xa]), np.concatenate([y, ya])
    if args.learner == "hgb":
        for name, data in (("random", (X, y)), ("active", (Xa, ya)), ("random + active", both)):
            for n in (None if f == "all" else int(f) for f in args.tree_features):
                for threshold, scores in score_trees(*data, F, truth, n, args.tree_models).items():
                    settings = {
                        "learner": "hgb",
                        "n_relevant": n,
                        "n_models": args.tree_models,
                        "threshold": threshold,
                    }
                    add(name, data[1], settings, scores)
    else:
        for first in (1250, 2500):
            add_svm("random", *training(random_path, first), n_relevant=320)
        for name, data in (("random", (X, y)), ("active", (Xa, ya)), ("random + active", both)):
            for n in (320, 640) if name != "random" else (320, 640, 1280):
                add_svm(name, *data, n_relevant=n)
            add_svm(name, *data, n_relevant=320, false_afforded_cost=2.0)
    report = {
        "seed": args.seed,
        "boxes": int(truth.size),
        "inside": int(np.sum(~truth)),
        "datasets": {"random": random_path.name, "active": active_path.name},
        "rows": rows,
    }
    write_report(report, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
