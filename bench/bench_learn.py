"""``afford learn`` end to end, this tree against another revision, side by side in one run.

On a synthetic dataset written through ``afford.data.explore`` with a stand-in episode (3900
float32 features, each behaviour a planted linear rule on 30 features, 13 % of outcomes flipped),
so that it measures the learning code alone; ``--data PATH`` runs it on a real dataset instead.

Each run is the command line, ``afford learn DATA --out M --cv 5 [--search] --json``, in a fresh
process: this tree's, and ``--baseline`` (a git revision, by default afford 0.2.0's learning,
extracted to a temporary directory) alternately, after one warm-up each (numba compiles once).
Then the search as scikit-learn's ``GridSearchCV`` (:func:`afford.learning.grid_search`, ReliefF
cached with ``memory``) plus the final fit, in this process. Prints Markdown tables and whether
the two trees chose and scored the same.

    python bench/bench_learn.py                       # 600 synthetic episodes
    python bench/bench_learn.py --episodes 5000       # the size of the paper's data (long)
    python bench/bench_learn.py --data runs/clutter.zarr
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

N_FEATURES = 3900
ROOT = Path(__file__).resolve().parents[1]
CLI = "import sys; from afford.cli import main; sys.exit(main(sys.argv[1:]))"


def planted_episode(index, run):
    """Features uniform in [0, 1]; behaviour b succeeds by a planted linear rule, 13 % flipped."""
    from afford.data.records import EpisodeRecord, episode_seed

    seed = episode_seed(run.seed, index)
    rng = np.random.default_rng(seed)
    features = rng.random(N_FEATURES).astype(np.float32)
    rules = np.random.default_rng(12345)  # the same rule for every episode
    outcomes = np.zeros(7, np.int8)
    for b in range(7):
        columns = rules.choice(N_FEATURES, 30, replace=False)
        weights = rules.normal(0.0, 1.0, 30)
        outcomes[b] = (features[columns] - 0.5) @ weights > 0.0
    flip = rng.random(7) < 0.13
    outcomes[flip] = 1 - outcomes[flip]
    return EpisodeRecord(
        index=index,
        episode_seed=seed,
        range_image=np.full((4, 4), 8.0, np.float32),
        features=features,
        outcomes=outcomes,
        effects=np.zeros((7, 1), np.float32),
        scene_json="{}",
    )


planted_episode.effect_names = ["none"]


def extract(revision: str, into: Path) -> Path:
    """``src/afford`` of a git revision, extracted under ``into`` (returns the src folder)."""
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", revision, "src/afford"], capture_output=True, check=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into / "src"


def cli_learn(src: Path, data: Path, out: Path, extra: list[str]) -> tuple[float, dict]:
    """Wall time and JSON result of ``afford learn`` run from the tree ``src``."""
    env = dict(os.environ, PYTHONPATH=str(src))
    command = [sys.executable, "-c", CLI, "learn", str(data), "--out", str(out), "--overwrite"]
    start = time.perf_counter()
    done = subprocess.run(
        [*command, "--json", *extra], env=env, capture_output=True, text=True, check=True
    )
    return time.perf_counter() - start, json.loads(done.stdout)


def grid_search_learn(data: Path, cv: int) -> tuple[float, list[dict]]:
    """The search as GridSearchCV per behaviour (ReliefF cached per fold); its refit of the
    chosen pipeline on all episodes is the final fit."""
    from afford.io.datasets import open_dataset
    from afford.learning import SearchConfig, grid_search

    start = time.perf_counter()
    dataset = open_dataset(data)
    done = np.asarray(dataset.done, bool)
    X = np.asarray(dataset.features)[done]
    Y = np.asarray(dataset.outcomes)[done].astype(np.int64)
    search = SearchConfig(cv=cv)
    chosen = []
    with tempfile.TemporaryDirectory() as cache:
        for b in range(Y.shape[1]):
            searcher = grid_search(Y[:, b], search=search, memory=cache)
            searcher.fit(X, Y[:, b])
            best = searcher.best_index_
            params = searcher.cv_results_["params"][best]
            n, C = params["select__n_features_to_select"], params["svm__C"]
            accuracy = float(searcher.cv_results_["mean_test_accuracy"][best])
            chosen.append({"n_features": n, "C": C, "accuracy": accuracy})
    return time.perf_counter() - start, chosen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="an exploration dataset (default: synthetic)")
    parser.add_argument("--episodes", type=int, default=600)
    parser.add_argument("--baseline", default="79b3cb9", help="git revision to compare with")
    parser.add_argument("--no-gridsearch", action="store_true")
    parser.add_argument("--json", help="also write the results as JSON here")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        data = Path(args.data) if args.data else tmp / "planted.zarr"
        if args.data is None:
            from afford.data import explore

            start = time.perf_counter()
            explore(
                out=data,
                sampler="planted",
                episodes=args.episodes,
                seed=0,
                workers=1,
                block_size=100,
                episode_fn=planted_episode,
            )
            print(f"(synthetic dataset written in {time.perf_counter() - start:.1f} s)")
        trees = {
            "this tree": ROOT / "src",
            f"baseline {args.baseline}": extract(args.baseline, tmp),
        }
        for src in trees.values():  # warm-up: numba compiles the kernels of each tree once
            cli_learn(src, data, tmp / "warm.npz", ["--cv", "0", "--iterations", "20"])
        runs = [
            ("fixed n = 320, C = 250: 5-fold CV + fit", []),
            ("search 6 n x 5 C + fit", ["--search"]),
        ]
        rows = []
        for label, extra in runs:
            for tree, src in trees.items():
                seconds, result = cli_learn(src, data, tmp / "model.npz", ["--cv", "5", *extra])
                rows.append({"run": label, "tree": tree, "seconds": seconds, "result": result})
        grid = None
        if not args.no_gridsearch:
            seconds, chosen = grid_search_learn(data, cv=5)
            grid = {"seconds": seconds, "chosen": chosen}

    n_samples = rows[0]["result"]["n_samples"]
    print(
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load {os.getloadavg()[0]:.1f}; {n_samples} episodes"
    )
    print()
    print("| run | tree | wall (s) | mean CV accuracy | mean balanced | mean baseline |")
    print("|---|---|---:|---:|---:|---:|")
    for row in rows:
        mean = row["result"]["mean"]
        print(
            f"| {row['run']} | {row['tree']} | {row['seconds']:.1f} | {mean['accuracy']:.4f} | "
            f"{mean['balanced_accuracy']:.4f} | {mean['baseline']:.4f} |"
        )
    if grid is not None:
        mean = np.mean([c["accuracy"] for c in grid["chosen"]])
        print(
            f"| search 6 n x 5 C + fit | this tree, GridSearchCV | {grid['seconds']:.1f} "
            f"| {mean:.4f} | | |"
        )
    print()
    for label, _ in runs:
        pair = [r["result"]["behaviours"] for r in rows if r["run"] == label]
        keys = ("n_features", "C", "n_selected", "accuracy", "balanced_accuracy", "baseline")
        same = all([a[k] for k in keys] == [b[k] for k in keys] for a, b in zip(*pair, strict=True))
        print(f"{label}: both trees chose and scored the same per behaviour: {same}")
    if grid is not None:
        searched = [r["result"]["behaviours"] for r in rows if r["run"] == runs[1][0]][0]
        same = all(
            (c["n_features"], c["C"]) == (s["n_features"], s["C"])
            and abs(c["accuracy"] - s["accuracy"]) < 1e-12
            for c, s in zip(grid["chosen"], searched, strict=True)
        )
        print(f"GridSearchCV chose and scored as the hand loop: {same}")
    if args.json:
        Path(args.json).write_text(json.dumps({"runs": rows, "grid_search": grid}, indent=2))


if __name__ == "__main__":
    main()
