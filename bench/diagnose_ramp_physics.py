"""How sharp is the physics' own critical slope? The sweep's ramp moved by what a scan hardly sees.

Issue 28, deliverable 3, the ramps. ``diagnose_ramp_cells.py`` found that the trees' remaining
error is an error per cell that every seed shares. A model reads a scan, and a scan hardly
tells a ramp from the same ramp moved by a centimetre or turned by a degree; where the
physics' critical slope moves with such a change, a model can follow it only as far as its
reading of the scan resolves the change (``--model`` measures how far).

For each of the sweep's orientations and the three behaviours nearest straight ahead
(turn-20, turn+0, turn+20), the actual critical slope (the first swept slope at which the
behaviour fails, as the experiment reads it) is measured again with the ramp

- moved along its ascent by -2, -1, +1, +2 cm (the clearance to the body 8-12 cm, not 10),
- moved across it by -5 and +5 cm (the ramp is 2 m wide: its side walls stay out of reach),
- turned by -1 and +1 deg about the robot (placed as the experiment places it).

Physics only: nothing scanned or fitted (the models' predictions are the committed
``results.json``'s). Reported: per perturbation, the MAE of its critical
slopes against the committed sweep's (what the physics itself disagrees by), and the MAE
of the committed models' predictions (the paper's setup, the active run's SVM and its trees)
against each placement's physics, and over the sweep's cells split by the physics alone: the
gentle ones, whose critical slope stays within 1 deg over all nine placements, and the steep
ones, where it moves by more (or fails in one placement and never in another).

    nice python bench/diagnose_ramp_physics.py --seeds 0 1 2 3 [--json out.json]
    nice python bench/diagnose_ramp_physics.py --model M --model-seed 0

About a minute on two cores (9 placements x 7 orientations x 61 slopes x 3 behaviours).

``--model M`` (a model file: the experiment's cached model under its data folder's
``models/``) also scans five placements (the sweep's, along -+2 cm, turned -+1 deg) with the
sweep's own noise seeds (``--model-seed``: the run's seed; at the sweep's placement the
predictions are the committed run's, which is checked when that side's are given as
``--side``), and reports how far the model's predicted critical slope moves with the ramp
against how far the physics' moves: a model that sees the change follows it (gain 1), one
that cannot does not (gain 0). About 8 minutes on two cores.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from afford.behaviours import BEHAVIOUR_NAMES
from afford.experiments.critical import critical_value
from afford.experiments.ramps import (
    RAMP_CLEARANCE_M,
    RAMP_LENGTH_M,
    RAMP_WIDTH_M,
    SIZES,
    ramp_scene,
)
from afford.experiments.sweep_tables import front_reach_m, grid
from afford.experiments.sweeps import simulate_scenes
from afford.sim.robot import RobotSpec
from afford.sim.scene import Ramp, Scene

sys.path.insert(0, str(Path(__file__).resolve().parent))
from diagnose_critical import load_results, say  # noqa: E402

THREE = ("turn-20", "turn+0", "turn+20")
#: (name, along the ascent m, across it m, turned deg); the first is the sweep's own placement.
PLACEMENTS = (
    ("sweep", 0.0, 0.0, 0.0),
    ("along -2 cm", -0.02, 0.0, 0.0),
    ("along -1 cm", -0.01, 0.0, 0.0),
    ("along +1 cm", 0.01, 0.0, 0.0),
    ("along +2 cm", 0.02, 0.0, 0.0),
    ("across -5 cm", 0.0, -0.05, 0.0),
    ("across +5 cm", 0.0, 0.05, 0.0),
    ("turned -1 deg", 0.0, 0.0, -1.0),
    ("turned +1 deg", 0.0, 0.0, 1.0),
)


def placed_ramp(
    slope_deg: float, orientation_deg: float, along_m: float, across_m: float, turned_deg: float
) -> Scene:
    """:func:`ramp_scene`'s ramp, moved ``along_m`` along its ascent and ``across_m`` across it,
    its orientation turned by ``turned_deg`` (placed for the turned orientation)."""
    if (along_m, across_m) == (0.0, 0.0):
        return ramp_scene(slope_deg=slope_deg, orientation_deg=orientation_deg + turned_deg)
    if slope_deg == 0.0:
        return Scene(objects=(), name="floor")
    orientation = orientation_deg + turned_deg
    robot = RobotSpec()
    mid = front_reach_m(robot, orientation) + RAMP_CLEARANCE_M + RAMP_LENGTH_M / 2 + along_m
    yaw = math.radians(orientation)
    x = mid * math.cos(yaw) - across_m * math.sin(yaw)
    y = mid * math.sin(yaw) + across_m * math.cos(yaw)
    ramp = Ramp(
        center=(round(x, 9), round(y, 9)),
        width=RAMP_WIDTH_M,
        length=RAMP_LENGTH_M,
        slope_deg=slope_deg,
        yaw_deg=orientation,
    )
    return Scene(objects=(ramp,), name=f"ramp {slope_deg:g} deg, moved")


def critical_slopes(
    placement: tuple[str, float, float, float],
    orientations: list[float],
    slopes: list[float],
    behaviours: tuple[int, ...],
    workers: int,
) -> dict[tuple[float, str], float | None]:
    """Per (orientation, behaviour name): the first swept slope that fails in the physics."""
    _name, along, across, turned = placement
    scenes = [placed_ramp(s, o, along, across, turned) for o in orientations for s in slopes]
    result = simulate_scenes(
        scenes, seed=0, label="ramp physics", behaviours=behaviours, scan=False, workers=workers
    )
    out = {}
    n = len(slopes)
    for i, orientation in enumerate(orientations):
        for b in behaviours:
            outcome = result.success[i * n : (i + 1) * n, b]
            out[(orientation, BEHAVIOUR_NAMES[b])] = critical_value(slopes, outcome)["critical"]
    return out


#: A cell whose critical slope moves by more than this over the placements is steep, deg.
STEEP_DEG = 1.0
#: The placements the model is read on (each scanned: 567 scenes).
MODEL_PLACEMENTS = ("sweep", "along -2 cm", "along +2 cm", "turned -1 deg", "turned +1 deg")


def model_reading(
    model_path: Path, seed: int, orientations: list[float], slopes: list[float], workers: int
) -> dict[str, dict[str, dict]]:
    """Per placement of :data:`MODEL_PLACEMENTS`: the physics' and the model's critical slopes
    per (orientation, behaviour), the whole sweep scanned with its own noise seeds."""
    from afford.io.models import load_model

    model = load_model(model_path)
    behaviours = tuple(BEHAVIOUR_NAMES.index(name) for name in THREE)
    n = len(slopes)
    out = {}
    for name, along, across, turned in PLACEMENTS:
        if name not in MODEL_PLACEMENTS:
            continue
        started = time.perf_counter()
        scenes = [placed_ramp(v, o, along, across, turned) for o in orientations for v in slopes]
        result = simulate_scenes(
            scenes, seed=seed, label="ramps-critical", behaviours=behaviours, workers=workers
        )
        predicted = np.asarray(model.predict(result.features)) > 0
        actual, guess = {}, {}
        for i, orientation in enumerate(orientations):
            for b in behaviours:
                cells = slice(i * n, (i + 1) * n)
                key = (orientation, BEHAVIOUR_NAMES[b])
                actual[key] = critical_value(slopes, result.success[cells, b])["critical"]
                guess[key] = critical_value(slopes, predicted[cells, b])["critical"]
        out[name] = {"actual": actual, "predicted": guess}
        say(f"{name}, scanned: {time.perf_counter() - started:.0f} s")
    return out


def follows(reading: dict[str, dict[str, dict]]) -> dict[str, Any]:
    """How the model's critical slope moves with the physics' from the sweep's placement: the
    least-squares gain of the model's moves on the physics' (through 0), over every moved
    placement and cell with all four values; the MAE against each placement's own physics."""
    base = reading["sweep"]
    moves_physics, moves_model = [], []
    per = {}
    for name, r in reading.items():
        per[name] = mae(r["predicted"], r["actual"])[0]
        if name == "sweep":
            continue
        for k, a in r["actual"].items():
            values = (a, r["predicted"][k], base["actual"][k], base["predicted"][k])
            if None in values:
                continue
            moves_physics.append(a - base["actual"][k])
            moves_model.append(r["predicted"][k] - base["predicted"][k])
    x, y = np.array(moves_physics), np.array(moves_model)
    gain = float(x @ y / (x @ x)) if x @ x > 0 else None
    return {
        "mae_by_placement_deg": per,
        "gain": gain,
        "physics_moves_mean_abs_deg": float(np.abs(x).mean()),
        "model_moves_mean_abs_deg": float(np.abs(y).mean()),
        "pairs": int(x.size),
    }


def mae(a: dict, b: dict) -> tuple[float | None, int]:
    """MAE over the keys with a value in both, and how many."""
    pairs = [(a[k], b[k]) for k in a if a[k] is not None and b.get(k) is not None]
    if not pairs:
        return None, 0
    return float(np.mean([abs(x - y) for x, y in pairs])), len(pairs)


def predictions(results: dict[str, Any], side: str) -> dict[tuple[float, str], float | None]:
    """The committed run's predicted critical slopes of the three behaviours for one side."""
    rows = {
        "random": results["critical_slopes"],
        "active": results["active"]["rows"],
        "trees": results["active"]["trees"]["rows"],
    }[side]
    return {
        (r["orientation_deg"], r["behaviour"]): r["predicted_deg"]
        for r in rows
        if r["behaviour"] in THREE
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    parser.add_argument("--slope-min-deg", type=float, default=10.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--steep-deg", type=float, default=STEEP_DEG)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--model", type=Path, default=None, help="a model file to read")
    parser.add_argument("--model-seed", type=int, default=0, help="the run's seed (noise)")
    parser.add_argument(
        "--side", choices=("random", "active", "trees"), default=None, help="the model's side"
    )
    args = parser.parse_args(argv)

    paper = SIZES["paper"]
    orientations = [float(o) for o in paper.orientations_deg]
    slopes = [
        s for s in grid(0.0, paper.slope_max_deg, paper.slope_step_deg) if s >= args.slope_min_deg
    ]
    behaviours = tuple(BEHAVIOUR_NAMES.index(name) for name in THREE)
    physics: dict[str, dict] = {}
    for placement in PLACEMENTS:
        started = time.perf_counter()
        physics[placement[0]] = critical_slopes(
            placement, orientations, slopes, behaviours, args.workers
        )
        say(f"{placement[0]}: {time.perf_counter() - started:.0f} s")

    sweep = physics["sweep"]
    # the committed sweep starts at slope 0; below slope_min_deg nothing of the three fails
    committed = load_results("ramps", args.seeds[0])
    if committed is not None:
        same = {
            (r["orientation_deg"], r["behaviour"]): r["actual_deg"]
            for r in committed["critical_slopes"]
            if r["behaviour"] in THREE
        }
        if same != sweep:
            raise SystemExit("the sweep's placement does not reproduce the committed physics")
    keys = sorted(sweep)
    # A cell is steep where some placement's critical slope is more than args.steep_deg from
    # another's (or fails in one and never in another): a property of the physics alone.
    spread = {}
    for k in keys:
        values = [physics[p[0]][k] for p in PLACEMENTS]
        spread[k] = None if None in values else max(values) - min(values)
    steep = {k for k in keys if spread[k] is None or spread[k] > args.steep_deg}

    out: dict[str, Any] = {"placements": {}, "cells": {}, "models": {}, "steep_deg": args.steep_deg}
    say("\nphysics against the sweep's own placement, three behaviours:")
    for name, *_ in PLACEMENTS[1:]:
        value, n = mae(physics[name], sweep)
        out["placements"][name] = {"mae_deg": value, "cells": n}
        say(f"  {name:>14}: {value:.2f} deg over {n} cells")
    others = [mae(physics[p[0]], sweep)[0] for p in PLACEMENTS[1:]]
    out["physics_mae_deg"] = float(np.mean(others))
    say(f"  mean over the placements: {out['physics_mae_deg']:.2f} deg")
    for k in keys:
        out["cells"][f"{k[0]:+g} {k[1]}"] = {
            "critical_deg": [physics[p[0]][k] for p in PLACEMENTS],
            "steep": k in steep,
        }
    failing = [k for k in keys if sweep[k] is not None]
    say(
        f"  steep cells (the nine placements' critical slopes over {args.steep_deg:g} deg apart): "
        f"{len(steep & set(failing))} of the {len(failing)} that fail"
    )

    say("\nthe committed models (seeds " + ", ".join(map(str, args.seeds)) + "):")
    for side in ("random", "active", "trees"):
        against_sweep, against_each, flat, sharp = [], [], [], []
        for seed in args.seeds:
            results = load_results("ramps", seed)
            if results is None:
                continue
            guess = predictions(results, side)
            against_sweep.append(mae(guess, sweep)[0])
            against_each.append(np.mean([mae(guess, physics[p[0]])[0] for p in PLACEMENTS]))
            for k in keys:
                if None not in (guess[k], sweep[k]):
                    (sharp if k in steep else flat).append(abs(guess[k] - sweep[k]))
        row = {
            "against_sweep_deg": float(np.mean(against_sweep)),
            "against_each_placement_deg": float(np.mean(against_each)),
            "gentle_cells_deg": float(np.mean(flat)),
            "steep_cells_deg": float(np.mean(sharp)),
            "gentle_cells": len(flat) // len(against_sweep),
            "steep_cells": len(sharp) // len(against_sweep),
            "seeds": len(against_sweep),
        }
        out["models"][side] = row
        say(
            f"  {side:>6}: against the sweep {row['against_sweep_deg']:.2f}, against each "
            f"placement (mean) {row['against_each_placement_deg']:.2f} deg; on the gentle "
            f"cells {row['gentle_cells_deg']:.2f} ({row['gentle_cells']} a seed), on the steep "
            f"{row['steep_cells_deg']:.2f} ({row['steep_cells']})"
        )
    if args.model is not None:
        full = grid(0.0, paper.slope_max_deg, paper.slope_step_deg)
        reading = model_reading(args.model, args.model_seed, orientations, full, args.workers)
        if args.side is not None:
            committed = load_results("ramps", args.model_seed)
            if predictions(committed, args.side) != reading["sweep"]["predicted"]:
                raise SystemExit(f"--model {args.model} does not read the sweep as {args.side}")
        out["model"] = {"path": args.model.name, "seed": args.model_seed, **follows(reading)}
        m = out["model"]
        say(f"\nthe model {args.model.name}:")
        for name, value in m["mae_by_placement_deg"].items():
            say(f"  {name:>14}: MAE {value:.2f} deg against its own physics")
        say(
            f"  moves: physics {m['physics_moves_mean_abs_deg']:.2f}, model "
            f"{m['model_moves_mean_abs_deg']:.2f} deg (mean |move|), gain {m['gain']:.2f} "
            f"over {m['pairs']} pairs"
        )
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
