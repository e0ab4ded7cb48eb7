"""What do ramps met on their ascent cost on the paper's scenes, and does a mix keep both?

Issue 28, deliverable 3. The ``ramp-ascent`` sampler's scenes (docs/scenes.md) read Table 1's
sweep far better than the paper's ``ramp`` sampler's, but they are not the paper's scenes. This
learns the experiments' trees (``afford.experiments.sweep_active.active_trees``: ReliefF's 320,
the mean of five) on three training sets of a seed's paper-scale ``ramps`` caches: the first
``--half`` episodes of the random ``ramp`` run, the first ``--half`` of the ``ramp-ascent`` run,
and both together (twice ``--half``). Each is read on ``--draws`` noise draws of the committed
sweep (the MAE over seven behaviours and over the paper's three) and scored on the ``ramp``
run's remaining episodes, which none of them learned from (accuracy and balanced accuracy, the
mean over the seven behaviours). Labels are the physics', features the scan's, as always.

    nice python bench/diagnose_ramp_mix.py --seed 0 --cache DIR [--half 2500] [--draws 4] \\
        [--json out.json]

``DIR`` is the ``ramps`` experiment's data folder at paper scale (``afford experiment ramps
--scale paper --seed S --out OUT`` writes it to ``OUT/data``), which holds both runs; about 2
minutes on 2 cores (the sweep's noise draws cached under ``DIR/scans`` by the other diagnoses;
a few minutes more without). Nothing under ``reproduction/`` is written. docs/experiments.md,
"Ramps met on their ascent", has the numbers.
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
    committed_runs,
    say,
    sweep_draws,
    trees_read,
    write_report,
)


def episodes(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """``(features (n, 3900), afforded (n, 7) int8)`` of a dataset's finished episodes, as
    ``afford learn`` reads them."""
    from afford.commands.learning import load_training_data

    data = load_training_data(path)
    return data["X"], data["Y"]


def scores(model: Any, X: np.ndarray, Y: np.ndarray) -> dict[str, float]:
    """Mean accuracy and balanced accuracy over the behaviours of ``model`` on ``(X, Y)``
    (``afford.experiments.sweep_sampler.behaviour_scores``, the experiment's own scoring)."""
    from afford.experiments.sweep_sampler import behaviour_scores

    got = behaviour_scores(model, X, Y)
    return {
        "heldout_accuracy": round(got["mean_accuracy"], 4),
        "heldout_balanced_accuracy": round(got["mean_balanced_accuracy"], 4),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cache", type=Path, required=True, help="the experiment's data folder")
    parser.add_argument("--half", type=int, default=2500, help="episodes taken from each run")
    parser.add_argument("--draws", type=int, default=4)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    from afford.experiments.representations import compute_features
    from afford.geometry import ScannerSpec
    from afford.perception import FeatureConfig

    name, e = "ramps", EXPERIMENTS["ramps"]
    r, runs = committed_runs(name, args.seed, args.cache)
    placed = sorted((args.cache / "datasets").glob(f"ramp-ascent-5000-s{args.seed}-*.zarr"))
    if len(placed) != 1:
        raise SystemExit(
            f"--cache: expected one ramp-ascent-5000-s{args.seed}-*.zarr, got {placed}"
        )
    Xr, Yr = episodes(runs["random"])
    Xa, Ya = episodes(placed[0])
    n = args.half
    if not 0 < n < len(Xr) or n > len(Xa):
        raise SystemExit(f"--half: must be in 1..{min(len(Xr) - 1, len(Xa))} (got {n})")
    images = sweep_draws(name, args.seed, r, args.draws, args.cache)
    every = np.ones(images.shape[1], bool)
    sweeps = [compute_features(d, every, [FeatureConfig()], ScannerSpec())[0] for d in images]
    values = np.asarray(r["sweep"]["values"], dtype=float)
    rows = r[e["rows"]]
    held_X, held_Y = Xr[n:], Yr[n:]
    training = {
        f"ramp {n}": (Xr[:n], Yr[:n]),
        f"ramp-ascent {n}": (Xa[:n], Ya[:n]),
        f"ramp {n} + ramp-ascent {n}": (np.vstack([Xr[:n], Xa[:n]]), np.vstack([Yr[:n], Ya[:n]])),
    }
    report: dict[str, Any] = {"experiment": name, "seed": args.seed, "draws": args.draws}
    report |= {"half": n, "heldout": f"ramp episodes {n}..{len(Xr) - 1}", "rows": []}
    for side, (X, Y) in training.items():
        model, read = trees_read(X, Y, sweeps, rows, values, e)
        row = {"training": side, "episodes": int(len(X)), **scores(model, held_X, held_Y), **read}
        say(row)
        report["rows"].append(row)
    write_report(report, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
