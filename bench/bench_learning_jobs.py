"""The boosted trees' fits on one process against two (``n_jobs``, ``afford learn --workers``).

Fits the trees the experiments put beside the active side (``active_trees()``: ReliefF's 320
per behaviour, the mean of five models, one OpenMP thread each) on a dataset's done episodes,
side by side in one run, and checks that every way gives the same trees:

- here: ``n_jobs=1``, the 35 member fits one after the other in this process;
- two processes as afford runs them (``afford.learning.jobs.run_jobs``: loky workers that keep
  freed memory for reuse, ``keep_freed_memory``);
- two processes without that (plain joblib ``Parallel`` over the same member fits): the
  worker's malloc gives each ~1 MB histogram back to the system when freed, and page faults
  take half of each fit;

then the same for a 5-fold cross-validation (``learn(..., cv=5)``). The first call of each
two-process way starts fresh workers; the times are of the calls after it.

    python bench/bench_learning_jobs.py --data runs/ramp.zarr [--repeat 2] [--json out.json] \
        [--no-plain] [--no-cv]

Prints a Markdown table for docs/benchmarks.md ("The trees' fits on two processes").
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", required=True, help="an exploration dataset (.zarr)")
    parser.add_argument("--repeat", type=int, default=2, help="timed calls of each way (best)")
    parser.add_argument("--json", default=None, help="also write the rows here")
    parser.add_argument(
        "--no-plain", action="store_true", help="skip plain joblib (at paper scale: minutes)"
    )
    parser.add_argument("--no-cv", action="store_true", help="skip the cross-validation rows")
    args = parser.parse_args(argv)
    from joblib import Parallel, delayed, parallel_config
    from joblib.externals.loky import get_reusable_executor

    from afford import versions
    from afford.commands.learning import load_training_data
    from afford.experiments.sweep_active import active_trees
    from afford.learning import learn
    from afford.learning.boosting import BoostedBehaviourClassifier, fit_member
    from afford.learning.jobs import run_jobs

    data = load_training_data(args.data)
    X, Y = data["X"], np.asarray(data["Y"], dtype=np.int64)
    config = active_trees()
    plans = [BoostedBehaviourClassifier(config, 1).plan_fit(X, y) for y in Y.T]
    calls = [call for plan in plans for call in plan.calls(1)]

    def plain_joblib() -> list:
        with parallel_config(backend="loky", inner_max_num_threads=1):
            return Parallel(n_jobs=2)(delayed(fit_member)(*call) for call in calls)

    ways = {
        "one process": lambda: [fit_member(*call) for call in calls],
        "two processes (afford's run_jobs)": lambda: run_jobs(fit_member, calls, 2),
        "two processes, plain joblib": plain_joblib,
    }
    if args.no_plain:
        del ways["two processes, plain joblib"]
    reference = None
    rows = []
    for name, way in ways.items():
        # Fresh workers for each way: a worker that ran afford's keeps its malloc settings.
        get_reusable_executor().shutdown(wait=True)
        if name != "one process":
            way()  # start the workers
        times = []
        for _ in range(args.repeat):
            started, cpu = time.perf_counter(), os.times()
            members = way()
            after = os.times()
            times.append((time.perf_counter() - started, after.system - cpu.system))
        reference = members if reference is None else reference
        same = all(
            np.array_equal(a.value, b.value) and np.array_equal(a.feature, b.feature)
            for a, b in zip(reference, members, strict=True)
        )
        wall, sys_s = min(times)
        rows.append({"what": f"{len(calls)} member fits, {name}", "wall_s": wall, "same": same})
    for jobs in () if args.no_cv else (1, 2):
        learn(X[:60], Y[:60], config=config, cv=2, n_threads=1, n_jobs=jobs)  # workers up
        started = time.perf_counter()
        result = learn(X, Y, config=config, cv=5, n_threads=1, n_jobs=jobs)
        wall = time.perf_counter() - started
        if jobs == 1:
            cv_reference = result.behaviours
        rows.append(
            {
                "what": f"learn(cv=5): 5 folds and the fit, n_jobs={jobs}",
                "wall_s": wall,
                "same": result.behaviours == cv_reference,
            }
        )
    base = {r["what"].split(",")[0]: r["wall_s"] for r in rows if "one process" in r["what"]}
    print(f"{len(X)} episodes of {args.data}; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores; afford {versions()['afford']}\n")  # fmt: skip
    print("| fits | wall, s | against one process | the same trees |")
    print("|---|---:|---:|---|")
    first_cv = next((r["wall_s"] for r in rows if "n_jobs=1" in r["what"]), None)
    for r in rows:
        one = first_cv if r["what"].startswith("learn") else next(iter(base.values()))
        print(f"| {r['what']} | {r['wall_s']:.1f} | {one / r['wall_s']:.2f} x | {r['same']} |")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump({"data": args.data, "rows": rows, "versions": versions()}, handle, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
