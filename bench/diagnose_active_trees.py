"""Does active exploration reach random's 5000-episode accuracy in a third with the trees?

Issue 28's goal for the ``active`` experiment is measured with the paper's learner. This asks
the same of boosted trees (``afford learn --learner hgb --tree-features N``), on the committed
``active`` runs' own datasets: per setup (clutter, ramp, gap, hanging), the trees fitted on the
random run's 5000 episodes (the target), on its first 1666, and on the active run's first 1666
and all 5000, each scored on the setup's held-out random episodes (the experiment's, the same
1000), the accuracy averaged over the seven behaviours as the experiment does. Nothing is
explored: the datasets are read from the experiment's data folder (``afford experiment active
--scale paper --seed S --out DIR`` writes them to ``DIR/data``).

    nice python bench/diagnose_active_trees.py --data runs/active/seed-0/data --seed 0 \\
        [--tree-features 320] [--tree-models 1] [--json out.json]

``--tree-models K``: each behaviour's trees the mean of K models stopped early on their own
splits (``afford learn --tree-models K``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

SETUPS = ("clutter", "ramp", "gap", "hanging")
THIRD = 1666


def one(path: Path) -> Path:
    """The single dataset a glob names, or a clear error."""
    found = sorted(path.parent.glob(path.name))
    if len(found) != 1:
        raise SystemExit(f"--data: expected one dataset {path.name}, found {len(found)}")
    return found[0]


def main(argv: list[str] | None = None) -> int:
    from critical_common import tree_models_argument

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, required=True, help="the active experiment's data")
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--tree-features", type=int, default=320)
    tree_models_argument(parser)
    parser.add_argument(
        "--setups", default=",".join(SETUPS), help="comma-separated, of " + ", ".join(SETUPS)
    )
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    from afford.experiments.active import SIZES, TOLERANCE
    from afford.io.datasets import open_dataset
    from afford.learning import BoostedAffordanceModel, BoostingConfig
    from afford.learning.evaluation import evaluate_model

    offset = SIZES["paper"].held_out_offset + args.seed
    folder = args.data / "datasets"
    rows = []
    setups = args.setups.split(",")
    if not set(setups) <= set(SETUPS):
        raise SystemExit(f"--setups {args.setups}: each one of {', '.join(SETUPS)}")
    for setup in setups:
        s = args.seed
        random = one(folder / f"{setup}-5000-s{s}-*.zarr")
        active = one(folder / f"{setup}-active-5000-s{s}-*.zarr")
        held = open_dataset(one(folder / f"{setup}-1000-s{offset}-*.zarr"))
        Xt, Yt = np.asarray(held.features), np.asarray(held.outcomes)
        row: dict = {"setup": setup, "seed": s, "tree_features": args.tree_features}
        row["tree_models"] = args.tree_models
        for name, path, n in (
            ("random_5000", random, 5000),
            (f"random_{THIRD}", random, THIRD),
            (f"active_{THIRD}", active, THIRD),
            ("active_5000", active, 5000),
        ):
            data = open_dataset(path)
            X = np.asarray(data.features[:n], dtype=np.float32)
            Y = np.asarray(data.outcomes[:n]).astype(np.int64)
            started = time.perf_counter()
            config = BoostingConfig(n_relevant=args.tree_features, n_models=args.tree_models)
            model = BoostedAffordanceModel(config, n_threads=1).fit(X, Y)
            row[name] = evaluate_model(model, Xt, Yt)["mean"]["accuracy"]
            row[f"{name}_fit_s"] = round(time.perf_counter() - started, 1)
        row["active_reaches_at_a_third"] = bool(
            row[f"active_{THIRD}"] >= row["random_5000"] - TOLERANCE
        )
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    text = json.dumps({"seed": args.seed, "rows": rows}, indent=1)
    if args.json is not None:
        args.json.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
