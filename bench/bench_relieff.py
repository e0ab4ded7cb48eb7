"""ReliefF speed: afford's numba ReliefF against skrebate 0.8.4, side by side in one run.

Synthetic data with planted informative features: X uniform in [0, 1] (float32), label =
[sum of 20 planted features + Gaussian noise > median]. Prints a Markdown table.

    python bench/bench_relieff.py                 # ours at N = 2000 and 5000, skrebate at 2000
    python bench/bench_relieff.py --no-skrebate   # ours only (seconds)

skrebate always uses every sample (m = N), so ours is timed both at m = 1000 (the paper's) and
at m = N (the same computation as skrebate's; its weights are compared too).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np


def planted(n_samples: int, n_features: int, n_informative: int, seed: int):
    rng = np.random.default_rng(seed)
    X = rng.random((n_samples, n_features), dtype=np.float32)
    informative = rng.choice(n_features, n_informative, replace=False)
    score = X[:, informative].sum(axis=1) + rng.normal(0.0, 1.0, n_samples)
    return X, (score > np.median(score)).astype(np.int64), informative


def found(weights: np.ndarray, informative: np.ndarray) -> int:
    top = np.argsort(-weights, kind="stable")[: informative.size]
    return int(np.intersect1d(top, informative).size)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[2000, 5000])
    parser.add_argument("--features", type=int, default=3900)
    parser.add_argument("--iterations", type=int, default=1000)
    parser.add_argument("--skrebate-n", type=int, default=2000, help="N for skrebate")
    parser.add_argument("--no-skrebate", action="store_true")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    from afford.learning import relieff_weights

    # Compile (or load the cache) outside the timings.
    X, y, _ = planted(50, 20, 5, 0)
    relieff_weights(X, y, n_iterations=10)
    relieff_weights(X.astype(np.float64), y, n_iterations=10)

    rows = []
    skrebate_row = None
    for n in args.sizes:
        X, y, informative = planted(n, args.features, 20, seed=n)
        for m, label in ((args.iterations, str(args.iterations)), (None, "N (all)")):
            times = []
            for _ in range(args.repeats if m is not None else 1):
                start = time.perf_counter()
                weights = relieff_weights(X, y, n_iterations=m, n_neighbors=10, random_state=0)
                times.append(time.perf_counter() - start)
            rows.append(
                {
                    "impl": "afford (numba)",
                    "n": n,
                    "m": label,
                    "s": min(times),
                    "found": found(weights, informative),
                    "weights": weights,
                }
            )
        if n == args.skrebate_n and not args.no_skrebate:
            from skrebate import ReliefF as SkrebateReliefF

            start = time.perf_counter()
            reference = SkrebateReliefF(n_neighbors=10, n_features_to_select=20).fit(
                X.astype(np.float64), y
            )
            seconds = time.perf_counter() - start
            ours_all = next(r for r in rows if r["n"] == n and r["m"] == "N (all)")
            skrebate_row = {
                "impl": "skrebate 0.8.4",
                "n": n,
                "m": "N (all)",
                "s": seconds,
                "found": found(reference.feature_importances_, informative),
                "data_type": reference.data_type,
                "max_diff": float(
                    np.abs(reference.feature_importances_ - ours_all["weights"]).max()
                ),
            }
            rows.append(skrebate_row)

    print(
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
        f"F = {args.features}, k = 10, 20 planted features; best of {args.repeats} for m = "
        f"{args.iterations}"
    )
    print()
    print("| implementation | N | m | seconds | planted in top 20 | vs skrebate |")
    print("|---|---:|---:|---:|---:|---:|")
    for row in rows:
        ratio = ""
        if skrebate_row is not None and row["n"] == skrebate_row["n"] and row is not skrebate_row:
            ratio = f"{skrebate_row['s'] / row['s']:.0f} x faster"
        print(
            f"| {row['impl']} | {row['n']} | {row['m']} | {row['s']:.2f} | {row['found']}/20 "
            f"| {ratio} |"
        )
    if skrebate_row is not None:
        print()
        print(
            f"skrebate data_type = {skrebate_row['data_type']!r}; max |w_ours(m=N) - w_skrebate| "
            f"= {skrebate_row['max_diff']:.1e}"
        )


if __name__ == "__main__":
    main()
