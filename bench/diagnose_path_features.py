"""Does a representation beyond the paper's, height maps along each behaviour's path, read the
critical values closer?

Issue 28, deliverable 3, the representation. The paper's features are per cell of a grid laid
on the range image, so a ramp met 40-60 deg off the heading falls in the image's edge cells and
a slanted ramp's edge crosses cells the body never drives over. This computes, from the range
images the datasets keep, a second representation: for each behaviour, the scan's points in
the body's frame (origin at the body centre, about which it turns in place) turned by the
behaviour's angle, so that its 0.70 m drive runs along +x; the corridor the body sweeps
(``--strips`` across it, by default a strip under each wheel track and one between; x from
-0.1 to 1.3 m in steps of ``--dx``) cut into cells; per cell the highest and the mean point
height and the log of the point count (empty: -1, -1, 0). Seven corridors of 28 x 3 cells x 3
numbers: 1,764 features per scan. Only the range image goes in, as for the paper's features.

Each variant is learned by the experiments' trees beside the active side
(``afford.experiments.sweep_active.active_trees``: ReliefF's 320 per behaviour, the mean of
five) on the seed's committed random and active runs, and read on ``--draws`` noise draws of
the committed sweep (draw 0: the committed sweep's noise seeds) as the experiment reads it (the
first refused value): ``paper`` (the datasets' own 3,900 features), ``path`` (the height maps
alone) and ``paper+path`` (both, ReliefF choosing among 5,664).

    nice python bench/diagnose_path_features.py --experiment ramps --seed 0 --cache DIR \\
        [--draws 4] [--dx 0.05] [--strips -0.25 -0.08 0.08 0.25] [--json out.json]

``DIR`` is the experiment's data folder (``afford experiment ramps --scale paper --seed S --out
OUT`` writes it to ``OUT/data``), which holds the random and the active run; nothing is
explored (a missing run is an error). The sweep's images and the runs' height maps are cached
under ``DIR/scans``. About 10 minutes a seed on 2 cores. Nothing under ``reproduction/`` is
written. docs/experiments.md, "What keeps the critical values off", has the numbers.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from critical_common import (  # noqa: E402
    EXPERIMENTS,
    INNER,
    committed_runs,
    say,
    sweep_draws,
    trees_read,
    write_report,
)

#: The corridor along the drive, in the turned body frame (m): from just behind the body
#: centre to past the body's front after the 0.70 m drive (0.70 + 0.215, with room to see
#: what the front wheels meet).
X_START_M, X_END_M = -0.1, 1.3
VARIANTS = ("paper", "path", "paper+path")


@numba.njit(cache=True)
def _height_maps(xs, ys, zs, valid, cos_t, sin_t, dx, strips, out):
    n_behaviours, n_x = out.shape[0], out.shape[1]
    n_strips = strips.size - 1
    count = np.zeros((n_behaviours, n_x, n_strips))
    total = np.zeros((n_behaviours, n_x, n_strips))
    highest = np.full((n_behaviours, n_x, n_strips), -1.0)
    for i in range(xs.size):
        if not valid[i]:
            continue
        for b in range(n_behaviours):
            along = cos_t[b] * xs[i] + sin_t[b] * ys[i]
            across = -sin_t[b] * xs[i] + cos_t[b] * ys[i]
            if along < X_START_M or along >= X_END_M:
                continue
            if across <= strips[0] or across >= strips[n_strips]:
                continue
            ix = min(int((along - X_START_M) / dx), n_x - 1)
            iy = 0
            while across >= strips[iy + 1]:
                iy += 1
            count[b, ix, iy] += 1.0
            total[b, ix, iy] += zs[i]
            highest[b, ix, iy] = max(highest[b, ix, iy], zs[i])
    for b in range(n_behaviours):
        for ix in range(n_x):
            for iy in range(n_strips):
                n = count[b, ix, iy]
                out[b, ix, 3 * iy] = highest[b, ix, iy]
                out[b, ix, 3 * iy + 1] = total[b, ix, iy] / n if n > 0 else -1.0
                out[b, ix, 3 * iy + 2] = np.log1p(n)


def path_features(images: Any, done: np.ndarray, dx_m: float, strips_m: list[float]) -> np.ndarray:
    """(n_done, 7 * n_x * 3 * n_strips) float32 height maps of the done images (module doc).

    ``images``: (n, 360, 360) ranges (m), an array or a zarr array read one image at a time.
    """
    from afford.behaviours import BEHAVIOUR_ANGLES_DEG
    from afford.geometry import ScannerSpec, unit_directions
    from afford.sim.robot import RobotSpec

    spec, robot = ScannerSpec(), RobotSpec()
    directions = unit_directions(spec).reshape(-1, 3)
    turns = np.deg2rad(np.asarray(BEHAVIOUR_ANGLES_DEG))
    strips = np.asarray(strips_m, dtype=float)
    n_x = int(round((X_END_M - X_START_M) / dx_m))
    rows = np.flatnonzero(done)
    out = np.zeros((rows.size, len(turns), n_x, 3 * (strips.size - 1)), np.float32)
    maps = np.zeros(out.shape[1:])
    for j, k in enumerate(rows):
        ranges = np.asarray(images[int(k)], dtype=np.float64).reshape(-1)
        p = directions * ranges[:, None]  # scanner frame: x forward, y up, z right
        _height_maps(
            p[:, 0] + robot.scanner_forward_m,
            -p[:, 2],
            p[:, 1] + robot.scanner_height_m,
            ranges < spec.max_range_m,
            np.cos(turns),
            np.sin(turns),
            dx_m,
            strips,
            maps,
        )
        out[j] = maps
    return out.reshape(rows.size, -1)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--experiment", choices=tuple(EXPERIMENTS), default="ramps")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cache", type=Path, required=True, help="the experiment's data folder")
    parser.add_argument("--draws", type=int, default=4)
    parser.add_argument("--dx", type=float, default=0.05, help="cell length along the path (m)")
    parser.add_argument(
        "--strips", type=float, nargs="+", default=[-0.25, -0.08, 0.08, 0.25], help="m, left +"
    )
    parser.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS))
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    from afford.experiments.representations import compute_features
    from afford.geometry import ScannerSpec
    from afford.io.datasets import open_dataset
    from afford.perception import FeatureConfig

    name, e = args.experiment, EXPERIMENTS[args.experiment]
    r, runs = committed_runs(name, args.seed, args.cache)
    tag = f"dx{args.dx:g}-strips{'_'.join(f'{s:g}' for s in args.strips)}"
    images = sweep_draws(name, args.seed, r, args.draws, args.cache)
    every = np.ones(images.shape[1], bool)
    sweeps = []
    for draw in images:
        paper = compute_features(draw, every, [FeatureConfig()], ScannerSpec())[0]
        path = path_features(draw, every, args.dx, args.strips)
        sweeps.append({"paper": paper, "path": path, "paper+path": np.hstack([paper, path])})
    values = np.asarray(r["sweep"]["values"], dtype=float)
    rows = r[e["rows"]]
    report: dict[str, Any] = {"experiment": name, "seed": args.seed, "draws": args.draws}
    report |= {"dx_m": args.dx, "strips_m": args.strips, "rows": []}
    for side, run in runs.items():
        data = open_dataset(run)
        done = np.asarray(data.done)
        Y = (np.asarray(data.outcomes[:][done]) == 1).astype(np.int8)
        cached = args.cache / "scans" / f"{run.name}-path-{tag}.npy"
        if cached.exists():
            maps = np.load(cached)
        else:
            started = time.perf_counter()
            maps = path_features(data.range_images, done, args.dx, args.strips)
            np.save(cached, maps)
            say(f"{side}: height maps {maps.shape} ({time.perf_counter() - started:.0f} s)")
        paper = np.asarray(data.features[:][done])
        training = {"paper": paper, "path": maps, "paper+path": np.hstack([paper, maps])}
        for variant in args.variants:
            X = training[variant]
            _model, read = trees_read(X, Y, [s[variant] for s in sweeps], rows, values, e)
            fit_s = read.pop("fit_s")
            row = {
                "training": side,
                "variant": variant,
                "features": int(X.shape[1]),
                **read,
                "fit_s": fit_s,
            }
            report["rows"].append(row)
            say(row)
    report["inner3_behaviours"] = list(INNER)
    write_report(report, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
