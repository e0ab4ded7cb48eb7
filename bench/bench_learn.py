"""``afford learn`` end to end on 5000 episodes: 5-fold CV and the fit, with and without search.

By default on a synthetic dataset written through ``afford.data.explore`` with a stand-in episode
(5000 x 3900 float32 features, planted informative features, 13 % label noise), so that it
measures the learning code alone; ``--data PATH`` runs it on a real exploration dataset instead.

    python bench/bench_learn.py                    # synthetic, no search
    python bench/bench_learn.py --search           # also the 6 x 5 grid search per behaviour
    python bench/bench_learn.py --data runs/clutter.zarr --search
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

N_FEATURES = 3900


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", help="an exploration dataset (default: synthetic)")
    parser.add_argument("--episodes", type=int, default=5000)
    parser.add_argument("--search", action="store_true")
    parser.add_argument("--json", help="also write the learn results as JSON here")
    args = parser.parse_args()

    from afford.learning import learn

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        data = args.data
        if data is None:
            from afford.data import explore

            start = time.perf_counter()
            data = tmp / "planted.zarr"
            explore(
                out=data,
                sampler="planted",
                episodes=args.episodes,
                seed=0,
                workers=1,
                block_size=250,
                episode_fn=planted_episode,
            )
            print(f"(synthetic dataset written in {time.perf_counter() - start:.1f} s)")
        runs = [("fixed n = 320, C = 250, 5-fold CV + fit", {"search": False})]
        if args.search:
            runs.append(("search 6 n x 5 C per behaviour (5-fold) + fit", {"search": True}))
        results = []
        for name, options in runs:
            start = time.perf_counter()
            result = learn(data, tmp / "model.npz", cv=5, overwrite=True, **options)
            results.append((name, time.perf_counter() - start, result))

    print(
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
        f"{results[0][2]['n_samples']} episodes of {results[0][2]['dataset_id']}"
    )
    print()
    print("| run | wall (s) | mean CV accuracy | mean balanced | mean baseline |")
    print("|---|---:|---:|---:|---:|")
    for name, seconds, result in results:
        mean = result["mean"]
        print(
            f"| {name} | {seconds:.1f} | {mean['accuracy']:.3f} | "
            f"{mean['balanced_accuracy']:.3f} | {mean['baseline']:.3f} |"
        )
    print()
    print("| behaviour | " + " | ".join(name for name, _, _ in results) + " |")
    print("|---|" + "---:|" * len(results))
    for b in range(7):
        cells = []
        for _, _, result in results:
            row = result["behaviours"][b]
            acc = "-" if row["accuracy"] is None else f"{row['accuracy']:.3f}"
            cells.append(f"{acc} (n={row['n_features']}, C={row['C']:g})")
        print(f"| {results[0][2]['behaviours'][b]['name']} | " + " | ".join(cells) + " |")
    if args.json:
        Path(args.json).write_text(json.dumps([r for _, _, r in results], indent=2))


if __name__ == "__main__":
    main()
