"""Boosted trees on every feature against trees on ReliefF's n most relevant, side by side.

``afford learn --learner hgb`` fits each behaviour's trees on all 3900 features by default;
``--tree-features N`` (``BoostingConfig(n_relevant=N)``) first keeps the N features the paper's
learner selects for that behaviour (min-max scaling, ReliefF). This measures what that costs
and buys on a real dataset: the whole seven-behaviour fit's wall time on one thread (ReliefF
included), and the accuracy and balanced accuracy of the fitted model on held-out episodes
(the dataset's last ``--held-out`` share, never trained on; the mean over the behaviours).
The fits alternate (all, then each N) so that a shared machine's load falls on both alike.

    python bench/bench_tree_features.py --data runs/clutter.zarr [--features 160 320] \\
        [--held-out 0.2] [--json out.json]

Prints a Markdown table for docs/benchmarks.md ("Boosted trees on the relevant features").
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402


def dataset_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The held-out benches' shared flags: ``--data``, ``--held-out``, ``--json``."""
    parser.add_argument("--data", type=Path, required=True, help="an exploration dataset")
    parser.add_argument("--held-out", type=float, default=0.2)
    parser.add_argument("--json", type=Path, default=None)
    return parser


def held_out_split(path: Path, held_out: float) -> tuple[np.ndarray, np.ndarray, int]:
    """The finished episodes' features (n, F) float32 and outcomes (n, 7) 0/1, and the row
    where the last ``held_out`` share, never trained on, begins."""
    from afford.io.datasets import open_dataset

    data = open_dataset(path)
    done = np.flatnonzero(np.asarray(data.done))
    X = np.asarray(data.features[:][done], dtype=np.float32)
    Y = (np.asarray(data.outcomes[:][done]) == 1).astype(np.int8)
    return X, Y, int(round(len(done) * (1 - held_out)))


def main(argv: list[str] | None = None) -> int:
    parser = dataset_arguments(argparse.ArgumentParser(description=__doc__.split("\n")[0]))
    parser.add_argument("--features", type=int, nargs="+", default=[160, 320])
    args = parser.parse_args(argv)
    from afford import versions
    from afford.learning import BoostedAffordanceModel, BoostingConfig
    from afford.learning.evaluation import evaluate_model

    X, Y, cut = held_out_split(args.data, args.held_out)
    rows = []
    for n in (None, *args.features):
        started = time.perf_counter()
        model = BoostedAffordanceModel(BoostingConfig(n_relevant=n), n_threads=1)
        model.fit(X[:cut], Y[:cut])
        fit_s = time.perf_counter() - started
        held_out = evaluate_model(model, X[cut:], Y[cut:])["mean"]  # the behaviours' mean
        rows.append(
            {
                "n_relevant": n,
                "fit_s": round(fit_s, 1),
                "trees": int(model.n_trees_.sum()),
                "features_read": int(model.union_features_.size),
                "accuracy": held_out["accuracy"],
                "balanced_accuracy": held_out["balanced_accuracy"],
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    base = rows[0]["fit_s"]
    print(
        f"\n{args.data.name}: {cut} training, {len(X) - cut} held-out episodes; one thread, "
        f"{platform.processor() or platform.machine()}, load {os.getloadavg()[0]:.1f}\n"
    )
    print(
        "| trees on | fit (7 behaviours) | ratio | trees | features read | held-out accuracy "
        "| balanced |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        name = "every feature" if r["n_relevant"] is None else f"ReliefF's {r['n_relevant']}"
        print(
            f"| {name} | {r['fit_s']} s | {r['fit_s'] / base:.2f} | {r['trees']} | "
            f"{r['features_read']} | {100 * r['accuracy']:.1f} % | "
            f"{100 * r['balanced_accuracy']:.1f} % |"
        )
    if args.json is not None:
        args.json.write_text(
            json.dumps({"data": str(args.data), "rows": rows, "versions": versions()}, indent=1)
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
