"""Sequential forward selection (paper 7.1's sequentialfs): the fast wrapper against scikit-learn.

Part 1, side by side on a subproblem both finish: the first ``--sub-episodes`` episodes, the
``--sub-candidates`` candidates (every 3900/200-th feature), ``--sub-steps`` steps, 10 folds,
``LinearSVC(C=250, dual=False)`` on min-max features: afford's ``SequentialForwardSelector``
and scikit-learn's ``SequentialFeatureSelector(make_pipeline(MinMaxScaler(), LinearSVC(...)),
direction="forward", cv=10)``: selected features, accuracy per step, seconds, ratio.

Part 2, the full problem measured in part: the first ``--steps`` steps over all 3900 candidates
on all episodes, then the cost of one step with 5, 10 and 19 features already selected (on a
sample of candidates, scaled to 3900), summed over the 20 steps by linear interpolation.

    python bench/bench_wrapper.py --dataset DATA/datasets/clutter-5000-s0-....zarr
    python bench/bench_wrapper.py            # synthetic 5000 x 3900 data, 13 % label noise
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

C = 250.0
CV = 10


def problem(args) -> tuple[np.ndarray, np.ndarray, str]:
    """Go-forward (turn+0) of a clutter dataset, or synthetic data of its shape."""
    if args.dataset:
        from afford.io.datasets import open_dataset

        data = open_dataset(args.dataset)
        column = data.behaviour_names.index("turn+0")
        return data.features[:], data.outcomes[:, column].astype(np.int64), str(args.dataset)
    rng = np.random.default_rng(0)
    X = rng.random((5000, 3900)).astype(np.float32)
    score = X[:, :40] @ rng.normal(size=40)
    y = (score > np.median(score)).astype(np.int64)
    flip = rng.random(y.size) < 0.13
    y[flip] = 1 - y[flip]
    return X, y, "synthetic 5000 x 3900, 40 informative features, 13 % flipped"


def side_by_side(X, y, args) -> None:
    import warnings

    from sklearn.exceptions import ConvergenceWarning
    from sklearn.feature_selection import SequentialFeatureSelector
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import MinMaxScaler
    from sklearn.svm import LinearSVC

    from afford.learning.wrapper import SequentialForwardSelector

    columns = np.linspace(0, X.shape[1] - 1, args.sub_candidates).astype(np.int64)
    Xs, ys = X[: args.sub_episodes][:, columns], y[: args.sub_episodes]
    # Compile the kernels outside the timing.
    SequentialForwardSelector(n_features=1, cv=3).fit(Xs[:60, :3], ys[:60])
    start = time.perf_counter()
    fast = SequentialForwardSelector(n_features=args.sub_steps, cv=CV, C=C).fit(Xs, ys)
    t_fast = time.perf_counter() - start
    svm = make_pipeline(MinMaxScaler(), LinearSVC(C=C, dual=False))
    ref = SequentialFeatureSelector(
        svm, n_features_to_select=args.sub_steps, direction="forward", cv=CV, n_jobs=1
    )
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConvergenceWarning)
        ref.fit(Xs, ys)
    t_ref = time.perf_counter() - start
    fits = args.sub_steps * args.sub_candidates * CV
    print(
        f"\n## Side by side: {args.sub_episodes} episodes x {args.sub_candidates} candidates x "
        f"{args.sub_steps} steps x {CV} folds (~{fits} fits)\n"
    )
    print("| selector | selected (candidate columns, in order) | seconds | fits/s |")
    print("|---|---|---:|---:|")
    print(
        f"| afford SequentialForwardSelector | {columns[fast.selected_].tolist()} | "
        f"{t_fast:.2f} | {fits / t_fast:,.0f} |"
    )
    ref_sel = sorted(columns[ref.get_support()].tolist())
    print(f"| sklearn SequentialFeatureSelector | {ref_sel} (a set) | {t_ref:.1f} | "
          f"{fits / t_ref:,.0f} |")  # fmt: skip
    same = sorted(columns[fast.selected_].tolist()) == ref_sel
    print(f"\nsame features: {same}; accuracy per step (afford): "
          f"{np.round(fast.scores_ * 100, 2).tolist()}; speed ratio {t_ref / t_fast:.0f} x; "
          f"liblinear convergence warnings: {len(caught)}")  # fmt: skip


def full_problem(X, y, args) -> None:
    from sklearn.model_selection import StratifiedKFold

    from afford.learning.wrapper import SequentialForwardSelector, fold_accuracies

    F = X.shape[1]
    print(f"\n## Full problem in part: {X.shape[0]} episodes x {F} candidates x {CV} folds\n")
    start, cpu = time.perf_counter(), time.process_time()
    sel = SequentialForwardSelector(n_features=args.steps, cv=CV, C=C).fit(X, y)
    t_steps, c_steps = time.perf_counter() - start, time.process_time() - cpu
    print(f"first {args.steps} steps: {t_steps:.1f} s ({c_steps:.1f} s CPU), "
          f"selected {sel.selected_.tolist()}, "
          f"accuracy {np.round(sel.scores_ * 100, 2).tolist()}")  # fmt: skip
    splits = list(StratifiedKFold(CV).split(X, y))
    rng = np.random.default_rng(1)
    # Wall seconds and CPU seconds (all threads) per step of 3900 candidates; on a machine
    # shared with other work the CPU time / 2 is what two free cores would take.
    per_step = {0: t_steps / args.steps}
    cpu_step = {0: c_steps / args.steps}
    print("\n| features selected | candidates timed | seconds | seconds for 3900 "
          "| CPU s for 3900 |")  # fmt: skip
    print("|---:|---:|---:|---:|---:|")
    for s in (5, 10, 19):
        selected = rng.choice(F, s, replace=False)
        candidates = np.setdiff1d(np.arange(F), selected)[:: max(1, F // args.sample)]
        start, cpu = time.perf_counter(), time.process_time()
        fold_accuracies(X, y, selected, candidates, splits, C)
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
        per_step[s] = seconds * (F - s) / candidates.size
        cpu_step[s] = cpu * (F - s) / candidates.size
        print(f"| {s} | {candidates.size} | {seconds:.1f} | {per_step[s]:.1f} | "
              f"{cpu_step[s]:.1f} |")  # fmt: skip
    known = sorted(per_step)
    total = sum(np.interp(s, known, [per_step[k] for k in known]) for s in range(20))
    total_cpu = sum(np.interp(s, known, [cpu_step[k] for k in known]) for s in range(20))
    print(f"\n20 steps, extrapolated: {total:.0f} s = {total / 60:.1f} min wall here; "
          f"{total_cpu:.0f} s CPU = {total_cpu / 120:.1f} min on two free cores")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", help="a clutter dataset (.zarr); synthetic data without")
    parser.add_argument("--sub-episodes", type=int, default=300)
    parser.add_argument("--sub-candidates", type=int, default=200)
    parser.add_argument("--sub-steps", type=int, default=3)
    parser.add_argument("--steps", type=int, default=2, help="full steps timed in part 2")
    parser.add_argument("--sample", type=int, default=400, help="candidates timed per step")
    parser.add_argument("--no-full", action="store_true", help="part 1 only")
    args = parser.parse_args()
    X, y, what = problem(args)
    print(f"# bench_wrapper: {what}; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")  # fmt: skip
    side_by_side(X, y, args)
    if not args.no_full:
        full_problem(X, y, args)
    print(f"\nload average at the end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
