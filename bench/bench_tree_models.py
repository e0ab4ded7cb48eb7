"""One boosted model per behaviour against the mean of K, each stopped early on its own split.

``afford learn --learner hgb --tree-models K`` (``BoostingConfig(n_models=K)``) averages the
log-odds of K models fitted on the same episodes (and the same ReliefF selection), each
stopping early on its own tenth of them (seeds 0, 1, ...): that split is the trees' one source
of randomness. This measures, on a real dataset, what the averaging buys and costs: the
held-out accuracy and balanced accuracy of each single model (seeds 0 to max(K) - 1: the
spread the split alone makes) and of the averaged models, and the whole seven-behaviour fit's
wall time on one thread (ReliefF included). The held-out episodes are the dataset's last
``--held-out`` share, never trained on; scores are the mean over the behaviours.

    python bench/bench_tree_models.py --data runs/clutter.zarr [--features 320] \\
        [--models 3 5] [--held-out 0.2] [--json out.json]

Prints a Markdown table for docs/benchmarks.md ("Averaged boosted models").
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_tree_features import dataset_arguments, held_out_split  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = dataset_arguments(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    parser.add_argument(
        "--features", default="320", help="ReliefF's n per behaviour, or 'all' (every feature)"
    )
    parser.add_argument("--models", type=int, nargs="+", default=[3, 5])
    args = parser.parse_args(argv)
    from afford import versions
    from afford.learning import BoostedAffordanceModel, BoostingConfig
    from afford.learning.evaluation import evaluate_model

    n_relevant = None if args.features == "all" else int(args.features)
    X, Y, cut = held_out_split(args.data, args.held_out)

    def fit(config: BoostingConfig) -> dict:
        started = time.perf_counter()
        model = BoostedAffordanceModel(config, n_threads=1).fit(X[:cut], Y[:cut])
        fit_s = time.perf_counter() - started
        held_out = evaluate_model(model, X[cut:], Y[cut:])["mean"]  # the behaviours' mean
        row = {
            "random_state": config.random_state,
            "n_models": config.n_models,
            "fit_s": round(fit_s, 1),
            "trees": int(model.n_trees_.sum()),
            "accuracy": held_out["accuracy"],
            "balanced_accuracy": held_out["balanced_accuracy"],
        }
        print(json.dumps(row), flush=True)
        return row

    singles = [
        fit(BoostingConfig(n_relevant=n_relevant, random_state=seed))
        for seed in range(max(args.models))
    ]
    averaged = [fit(BoostingConfig(n_relevant=n_relevant, n_models=k)) for k in args.models]
    on = "every feature" if n_relevant is None else f"ReliefF's {n_relevant}"
    print(
        f"\n{args.data.name}: {cut} training, {len(X) - cut} held-out episodes, trees on "
        f"{on}; one thread, "
        f"{platform.processor() or platform.machine()}, load {os.getloadavg()[0]:.1f}\n"
    )
    accuracy = [100 * r["accuracy"] for r in singles]
    balanced = [100 * r["balanced_accuracy"] for r in singles]
    base = float(np.mean([r["fit_s"] for r in singles]))
    print("| model | fit (7 behaviours) | ratio | trees | held-out accuracy | balanced |")
    print("|---|---:|---:|---:|---:|---:|")
    print(
        f"| one, seeds 0-{len(singles) - 1} (mean; min-max) | {base:.1f} s | 1.00 | "
        f"{np.mean([r['trees'] for r in singles]):.0f} | {np.mean(accuracy):.2f} % "
        f"({min(accuracy):.2f}-{max(accuracy):.2f}) | {np.mean(balanced):.2f} % "
        f"({min(balanced):.2f}-{max(balanced):.2f}) |"
    )
    for r in averaged:
        print(
            f"| the mean of {r['n_models']} | {r['fit_s']} s | {r['fit_s'] / base:.2f} | "
            f"{r['trees']} | {100 * r['accuracy']:.2f} % | {100 * r['balanced_accuracy']:.2f} % |"
        )
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                {
                    "data": str(args.data),
                    "n_relevant": n_relevant,
                    "singles": singles,
                    "averaged": averaged,
                    "versions": versions(),
                },
                indent=1,
            )
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
