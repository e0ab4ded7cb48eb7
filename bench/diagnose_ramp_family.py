"""Would training on the sweep's own family of ramps read the critical slopes to the paper's
1.2 deg?

Issue 28, deliverable 3, the training distribution, at its limit. The ``ramp`` sampler draws a
ramp 0.4-1.5 m wide and long anywhere ahead; the sweep that scores the critical slopes places one
2.0 x 1.2 m ramp 10 cm beyond the body's reach, its centre on the line of its ascent through the
robot (``afford.experiments.ramps.SPEC``). Training on the large ramps of a seed's random run was
worth a little (``diagnose_ramp_cells.py --large``). This draws ``--episodes`` scenes of the
sweep's family itself: the sweep's ramp at a slope uniform in 0..40 deg and an orientation
uniform in -45..45 deg (the sweep's ranges, continuous, so no scene is a sweep scene), moved
along its ascent by up to ``--jitter`` m either way and across it by up to ``--across`` m (the
move of ``diagnose_sweep_physics.moved``), and with ``--width`` and ``--length`` ranges its size
drawn too (its low edge kept where the sweep puts it). It runs the seven behaviours in each
under physics and scans it (``afford.experiments.sweeps.simulate_scenes``: the labels are the
physics' as always, the features the range image's), learns the experiments' trees on them
(ReliefF's 320, the mean of five) and reads the committed sweep on ``--draws`` noise draws,
beside the same trees on the seed's committed random run of the paper's sampler. With
``--sampler-near LOW HIGH`` and/or ``--sampler-width LOW HIGH`` the trees learn instead from a
run of the paper's ``ramp`` sampler whose ramps' near edge (their width) is drawn in LOW..HIGH m
(explored into ``DIR/datasets``). With ``--sampler-ascent LOW HIGH`` they learn from the
sampler's ramps (its yaws, widths or ``--sampler-width``'s, lengths and slopes) placed on their
ascent instead: the low edge LOW..HIGH m beyond the body's reach along the ascent, the centre
within the sampler's y range of the ascent's line through the robot (how the ``ramp-ascent``
sampler places them; simulated and cached like the family).

A training set drawn from the scoring sweep's family is the most a distribution could give, not
a setup to adopt: it would read only this sweep well.

    nice python bench/diagnose_ramp_family.py --seed 0 --cache DIR [--episodes 5000] \\
        [--jitter 0.03] [--across 0.05] [--width 0.4 2.0] [--length 0.4 1.5] [--draws 4] \
        [--sampler-ascent 0.0 0.2 --sampler-width 0.4 2.0] [--json out.json]

``DIR`` is the ``ramps`` experiment's data folder (``afford experiment ramps --scale paper --seed
S --out OUT`` writes it to ``OUT/data``), which holds the committed random run; the family's
episodes (about 10 minutes on 2 cores for 5000) and the sweep's images are cached under
``DIR/scans``. Nothing under ``reproduction/`` is written. docs/experiments.md, "What keeps the
critical values off", has the numbers.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from critical_common import (  # noqa: E402
    EXPERIMENTS,
    committed_runs,
    context_for,
    say,
    sweep_draws,
    trees_read,
    write_report,
)
from diagnose_sweep_physics import moved  # noqa: E402

SLOPES_DEG = (0.0, 40.0)
ORIENTATIONS_DEG = (-45.0, 45.0)


def family_scene(slope: float, orientation: float, along: float, across: float, size: Any) -> Any:
    """The sweep's scene at ``slope`` and ``orientation``, its ramp moved and, with ``size``
    (width, length in m), resized about its low edge."""
    import dataclasses
    import math

    from afford.experiments import ramps

    scene = ramps.SPEC.build(slope, orientation)
    if size is not None and scene.objects:
        (ramp,) = scene.objects
        width, length = size
        yaw = math.radians(ramp.yaw_deg)
        grow = (length - ramp.length) / 2  # the low edge stays: the centre moves up the ascent
        x, y = ramp.center[0] + grow * math.cos(yaw), ramp.center[1] + grow * math.sin(yaw)
        ramp = dataclasses.replace(ramp, center=(x, y), width=width, length=length)
        scene = dataclasses.replace(scene, objects=(ramp,))
    return moved(scene, along, across)


def ascent_scene(
    slope: float, yaw: float, width: float, length: float, distance: float, across: float
) -> Any:
    """The ``ramp`` sampler's ramp placed on its ascent, as ``ramp-ascent`` places it
    (``afford.sim.samplers.ramp_ascent.ramp_on_ascent``), but beyond the reach of the robot's
    footprint (``RobotSpec().footprint_m``, as the sweep measures it) rather than the samplers'
    keep-clear half sizes; its centre rounded to 1e-9 m."""
    import dataclasses

    from afford.sim.robot import RobotSpec
    from afford.sim.samplers.ramp_ascent import ramp_on_ascent
    from afford.sim.scene import Scene

    length_m, width_m = RobotSpec().footprint_m
    ramp = ramp_on_ascent(
        yaw_deg=yaw,
        width_m=width,
        length_m=length,
        slope_deg=slope,
        distance_m=distance,
        across_m=across,
        half_length_m=length_m / 2,
        half_width_m=width_m / 2,
    )
    centre = tuple(round(v, 9) for v in ramp.center)
    return Scene(objects=(dataclasses.replace(ramp, center=centre),), name="ramp on its ascent")


def family(args: Any) -> dict:
    """``{"success": (n, 7) bool, "features": (n, 3900) float32, "draws": (n, 6)}`` of the
    sweep family's scenes (slope, orientation, along, across, width, length per scene; the last
    two NaN for the sweep's own size), or with ``--sampler-ascent`` of the sampler's ramps on
    their ascent (slope, yaw, width, length, distance, across). Cached."""
    from afford.experiments.sweeps import simulate_scenes
    from afford.sim.samplers.params import RampParams

    n, sized = args.episodes, args.width is not None
    rng = np.random.default_rng(np.random.SeedSequence([args.seed, 28]))
    if args.sampler_ascent is not None:
        p = RampParams()
        key = f"s{args.seed}-n{n}-ascent-d{args.sampler_ascent[0]:g}_{args.sampler_ascent[1]:g}"
        if args.sampler_width is not None:
            key += f"-w{args.sampler_width[0]:g}_{args.sampler_width[1]:g}"
        draws = np.column_stack(
            [
                rng.uniform(*p.slope_range_deg, n),
                rng.uniform(*p.yaw_range_deg, n),
                rng.uniform(*(args.sampler_width or p.width_range_m), n),
                rng.uniform(*p.length_range_m, n),
                rng.uniform(*args.sampler_ascent, n),
                rng.uniform(*p.y_range_m, n),
            ]
        )
        scenes = [ascent_scene(*map(float, d)) for d in draws]
    else:
        key = f"s{args.seed}-n{n}-j{args.jitter:g}-a{args.across:g}"
        if sized:
            key += f"-w{args.width[0]:g}_{args.width[1]:g}-l{args.length[0]:g}_{args.length[1]:g}"
        draws = np.column_stack(
            [
                rng.uniform(*SLOPES_DEG, n),
                rng.uniform(*ORIENTATIONS_DEG, n),
                rng.uniform(-args.jitter, args.jitter, n),
                rng.uniform(-args.across, args.across, n),
                rng.uniform(*args.width, n) if sized else np.full(n, np.nan),
                rng.uniform(*args.length, n) if sized else np.full(n, np.nan),
            ]
        )
        scenes = [
            family_scene(*map(float, d[:4]), (float(d[4]), float(d[5])) if sized else None)
            for d in draws
        ]
    path = args.cache / "scans" / f"ramp-family-{key}.npz"
    if path.exists():
        return dict(np.load(path))
    seed, workers = args.seed, args.workers
    started = time.perf_counter()

    def progress(done: int, total: int) -> None:
        if done % 500 < 32:
            say(f"  family: {done}/{total} ({time.perf_counter() - started:.0f} s)")

    result = simulate_scenes(
        scenes, seed=seed, label="ramp-family", workers=workers, progress=progress
    )
    out = {"success": result.success, "features": result.features, "draws": draws}
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **out)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cache", type=Path, required=True, help="the experiment's data folder")
    parser.add_argument("--episodes", type=int, default=5000)
    parser.add_argument("--jitter", type=float, default=0.03, help="m along the ascent, +-")
    parser.add_argument("--across", type=float, default=0.05, help="m across the ascent, +-")
    parser.add_argument("--width", type=float, nargs=2, default=None, help="m (default 2.0)")
    parser.add_argument("--length", type=float, nargs=2, default=None, help="m (default 1.2)")
    parser.add_argument("--no-baseline", action="store_true", help="skip the random run's fit")
    parser.add_argument(
        "--sampler-near",
        type=float,
        nargs=2,
        default=None,
        help="instead of the family: the ramp sampler, its near_edge_x_range_m this (m)",
    )
    parser.add_argument(
        "--sampler-width",
        type=float,
        nargs=2,
        default=None,
        help="instead of the family: the ramp sampler, its width_range_m this (m)",
    )
    parser.add_argument(
        "--sampler-ascent",
        type=float,
        nargs=2,
        default=None,
        metavar=("LOW", "HIGH"),
        help="instead of the family: the ramp sampler's ramps on their ascent, the low edge "
        "LOW..HIGH m beyond the body's reach (m)",
    )
    parser.add_argument("--draws", type=int, default=4)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    from afford.experiments.representations import compute_features
    from afford.geometry import ScannerSpec
    from afford.io.datasets import open_dataset
    from afford.perception import FeatureConfig

    name, e = "ramps", EXPERIMENTS["ramps"]
    r, runs = committed_runs(name, args.seed, args.cache)
    started = time.perf_counter()
    if (args.width is None) != (args.length is None):
        raise SystemExit("--width and --length: give both or neither")
    if args.sampler_ascent is None and (
        args.sampler_near is not None or args.sampler_width is not None
    ):
        # The paper's sampler, its ramps drawn nearer or wider.
        ctx = context_for(args.seed, args.cache, workers=args.workers)
        params = {}
        if args.sampler_near is not None:
            params["near_edge_x_range_m"] = tuple(args.sampler_near)
        if args.sampler_width is not None:
            params["width_range_m"] = tuple(args.sampler_width)
        run = open_dataset(ctx.dataset(e["sampler"], args.episodes, params=params))
        kept = np.asarray(run.done)
        success = np.asarray(run.outcomes[:][kept]) == 1
        fam = {"features": np.asarray(run.features[:][kept]), "success": success}
    else:
        fam = family(args)
    say(f"family: {len(fam['success'])} scenes ({time.perf_counter() - started:.0f} s)")
    images = sweep_draws(name, args.seed, r, args.draws, args.cache)
    every = np.ones(images.shape[1], bool)
    sweeps = [compute_features(d, every, [FeatureConfig()], ScannerSpec())[0] for d in images]
    training = {}
    if not args.no_baseline:
        data = open_dataset(runs["random"])
        done = np.asarray(data.done)
        X = np.asarray(data.features[:][done])
        training["random"] = X, (np.asarray(data.outcomes[:][done]) == 1).astype(np.int8)
    training["family"] = np.asarray(fam["features"]), np.asarray(fam["success"]).astype(np.int8)
    values = np.asarray(r["sweep"]["values"], dtype=float)
    rows = r[e["rows"]]
    report: dict[str, Any] = {"experiment": name, "seed": args.seed, "draws": args.draws}
    report |= {"episodes": args.episodes, "jitter_m": args.jitter, "across_m": args.across}
    report |= {"width_m": args.width, "length_m": args.length}
    readings = []
    for side, (X, Y) in training.items():
        _model, read = trees_read(X, Y, sweeps, rows, values, e)
        row = {
            "training": side,
            "episodes": int(len(X)),
            "fit_s": read.pop("fit_s"),
            "success_rate_by_behaviour": [round(float(v), 3) for v in Y.mean(axis=0)],
            **read,
        }
        say(row)
        readings.append(row)
    write_report(report | {"rows": readings}, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
