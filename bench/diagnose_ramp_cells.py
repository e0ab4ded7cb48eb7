"""Is the ramps' remaining error the same in every seed, cell by cell? And is it the ramps' size?

Issue 28, deliverable 3, the ramps. Two questions the other diagnoses leave:

``--committed`` (the default; nothing fitted): from the committed paper-scale ``ramps`` runs
(``reproduction/runs/seed-S/ramps/results.json``, seeds 0-3), for the paper's setup (random,
SVM), the active run's SVM and the trees beside it, over the cells of turn-20, turn+0 and
turn+20 that have a predicted and an actual critical slope in every seed: the MAE, the MAE of
the per-cell error averaged over the seeds (what every seed shares), the scatter of each seed
around that mean, and the share of cells whose error has the same sign in every seed. Each seed
has its own training episodes and its own sweep noise, so an error every seed shares is the
model's reading of that scene, not the draw of the data or of the noise. Per angle between
the behaviour's drive and the ramp's ascent, the mean error over the seeds.

``--large --data DIR --seed S``: the sweep's ramp is 2.0 m wide and 1.2 m long, the sampler's
0.4-1.5 m both ways. The trees beside the active side (``active_trees()``) fitted on the random
run's episodes whose ramp is at least 1.0 m wide and 0.8 m long, against the same number drawn
at random from the run, and against the whole run, each read on the four noise draws of the
sweep (``diagnose_critical.py``'s cached scans under ``DIR``, the experiment's data folder).

    python bench/diagnose_ramp_cells.py [--json out.json]
    nice python bench/diagnose_ramp_cells.py --large --data runs/ramps/seed-0/data --seed 0
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from critical_common import (  # noqa: E402
    EXPERIMENTS,
    load_results,
    read_draws,
    side_rows,
    sweep_scans,
    write_report,
)

THREE = ("turn-20", "turn+0", "turn+20")
TURN_DEG = {"turn-20": -20.0, "turn+0": 0.0, "turn+20": 20.0}


def errors(results: dict[str, Any], side: str) -> dict[tuple[float, str], float]:
    """Per (orientation, behaviour) of the three: predicted - actual critical slope, deg."""
    truth = results["critical_slopes"]
    predicted = side_rows(results, "critical_slopes", side)
    out = {}
    for actual, mine in zip(truth, predicted, strict=True):
        if mine["behaviour"] in THREE and None not in (actual["actual_deg"], mine["predicted_deg"]):
            out[(actual["orientation_deg"], mine["behaviour"])] = (
                mine["predicted_deg"] - actual["actual_deg"]
            )
    return out


def committed(seeds: list[int]) -> dict[str, Any]:
    """What the seeds share, cell by cell, for each side (see the module's docstring)."""
    runs = [load_results("ramps", s) for s in seeds]
    if any(r is None for r in runs):
        raise SystemExit(f"no committed ramps results for every seed of {seeds}")
    out: dict[str, Any] = {"seeds": seeds}
    for side in ("random", "active", "trees"):
        per_seed = [errors(r, side) for r in runs]
        cells = sorted(set.intersection(*(set(e) for e in per_seed)))
        E = np.array([[e[c] for c in cells] for e in per_seed])  # (seeds, cells)
        shared = E.mean(axis=0)
        same_sign = np.all(E > 0, axis=0) | np.all(E < 0, axis=0)
        # The angle between the behaviour's drive and the ramp's ascent, folded to >= 0.
        angle = np.array([abs(o - TURN_DEG[b]) for o, b in cells])
        by_angle = {
            f"{a:g}": round(float(shared[angle == a].mean()), 2) for a in sorted(set(angle))
        }
        out[side] = {
            "cells": len(cells),
            "mae": round(float(np.abs(E).mean()), 3),
            "shared_mae": round(float(np.abs(shared).mean()), 3),
            "scatter_around_shared": round(float(np.abs(E - shared).mean()), 3),
            "same_sign_share": round(float(same_sign.mean()), 3),
            "mean_error_by_angle_deg": by_angle,
        }
    return out


def large(data: Path, seed: int) -> dict[str, Any]:
    """The trees on the run's large ramps, on as many drawn at random, and on all of it."""
    from afford.experiments.sweep_active import active_trees
    from afford.io.datasets import open_dataset
    from afford.learning import BoostedAffordanceModel

    e = EXPERIMENTS["ramps"]
    r = load_results("ramps", seed)
    (path,) = sorted((data / "datasets").glob(f"ramp-{r['sizes']['episodes']}-s{seed}-*.zarr"))
    F = sweep_scans("ramps", seed, r, 4, data)
    values = np.asarray(r["sweep"]["values"], dtype=float)
    dataset = open_dataset(path)
    done = np.flatnonzero(np.asarray(dataset.done))
    X = np.asarray(dataset.features[:][done], dtype=np.float32)
    Y = (np.asarray(dataset.outcomes[:][done]) == 1).astype(np.int8)
    ramps = [dataset.scene(int(i)).objects[0] for i in done]  # the sampler's one ramp
    width = np.array([ramp.width for ramp in ramps])
    length = np.array([ramp.length for ramp in ramps])
    big = (width >= 1.0) & (length >= 0.8)
    drawn = np.zeros(big.size, bool)
    drawn[np.random.default_rng(seed).choice(big.size, int(big.sum()), replace=False)] = True
    flat = F.reshape(-1, F.shape[-1])
    out: dict[str, Any] = {"dataset": path.name, "seed": seed}
    for name, rows in (("large", big), ("as many at random", drawn), ("all", np.ones_like(big))):
        model = BoostedAffordanceModel(active_trees(), n_threads=1).fit(X[rows], Y[rows])
        margins = np.asarray(model.decision_function(flat)).reshape(F.shape[0], F.shape[1], 7)
        read = read_draws(r[e["rows"]], values, margins, e)
        out[name] = {
            "episodes": int(rows.sum()),
            **{k: read[k] for k in ("mean_mae", "mean_inner3", "mean_signed")},
        }
        print(name, out[name], file=sys.stderr, flush=True)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="0,1,2,3", help="--committed: the committed seeds")
    parser.add_argument("--large", action="store_true")
    parser.add_argument("--data", type=Path, default=None, help="--large: the data folder")
    parser.add_argument("--seed", type=int, default=0, help="--large: the run's seed")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.large:
        if args.data is None:
            raise SystemExit("--large needs --data (the ramps experiment's data folder)")
        report = large(args.data, args.seed)
    else:
        report = committed([int(s) for s in args.seeds.split(",")])
    write_report(report, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
