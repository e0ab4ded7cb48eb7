"""How sharp is the physics' own critical value? The sweep's obstacle moved by what a scan
hardly sees.

Issue 28, deliverable 3. ``diagnose_ramp_cells.py`` found that the trees' remaining error on the
ramps is an error per cell that every seed shares. A model reads a scan, and a scan hardly
tells an obstacle from the same obstacle moved by a centimetre or turned by a degree; where the
physics' critical value moves with such a change, a model can follow it only as far as its
reading of the scan resolves the change (``--model`` measures how far).

For each of the sweep's orientations and the three behaviours nearest straight ahead
(turn-20, turn+0, turn+20), the actual critical value (the first swept value at which the
behaviour fails, as the experiment reads it) is measured again with the obstacle

- moved along its ascent (``ramps``) or its normal (``gaps``) by -2, -1, +1, +2 cm (the
  clearance to the body 8-12 cm, not 10),
- moved across it by -5 and +5 cm (``ramps`` only: the ramp is 2 m wide, its side walls stay
  out of reach; a trench spans the floor),
- turned by -1 and +1 deg about the robot (placed as the experiment places it).

Physics only: nothing scanned or fitted (the models' predictions are the committed
``results.json``'s). Reported: per perturbation, the MAE of its critical values against the
committed sweep's (what the physics itself disagrees by), and the MAE of the committed models'
predictions (the paper's setup, the active run's SVM and its trees) against each placement's
physics, and over the sweep's cells split by the physics alone: the gentle ones, whose critical
value stays within ``--steep`` (1 deg, 1 cm) over every placement, and the steep ones, where it
moves by more (or fails in one placement and never in another).

    nice python bench/diagnose_sweep_physics.py --experiment ramps --seeds 0 1 2 [--json out]
    nice python bench/diagnose_sweep_physics.py --experiment gaps --seeds 0 1 2
    nice python bench/diagnose_sweep_physics.py --model M --model-seed 0 --side trees

About a minute (ramps, two cores: 9 placements x 7 orientations x 61 slopes x 3 behaviours).

``--model M`` (a model file: the experiment's cached model under its data folder's
``models/``) also scans five placements (the sweep's, along -+2 cm, turned -+1 deg) with the
sweep's own noise seeds (``--model-seed``: the run's seed; at the sweep's placement the
predictions are the committed run's, which is checked when that side's are given as
``--side``), and reports how far the model's predicted critical value moves with the obstacle
against how far the physics' moves: a model that sees the change follows it (gain 1), one
that cannot does not (gain 0). About 8 minutes on two cores.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from afford.behaviours import BEHAVIOUR_NAMES
from afford.experiments import gaps, ramps
from afford.experiments.critical import critical_value
from afford.experiments.sweep_tables import grid
from afford.experiments.sweeps import simulate_scenes
from afford.sim.scene import Scene

sys.path.insert(0, str(Path(__file__).resolve().parent))
from critical_common import EXPERIMENTS as UNITS  # noqa: E402
from critical_common import load_results, say, side_rows  # noqa: E402

THREE = ("turn-20", "turn+0", "turn+20")
#: (name, along the ascent or normal m, across it m, turned deg); the first is the sweep's own
#: placement.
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


def moved(scene: Scene, along_m: float, across_m: float) -> Scene:
    """``scene`` (the experiment's, one obstacle or the bare floor) with its obstacle moved
    ``along_m`` along its yaw (a ramp's ascent, a trench's normal) and ``across_m`` across it:
    the experiment's own placement, then the move."""
    if not scene.objects or (along_m, across_m) == (0.0, 0.0):
        return scene
    (obstacle,) = scene.objects
    yaw = math.radians(obstacle.yaw_deg)
    x, y = obstacle.center
    x += along_m * math.cos(yaw) - across_m * math.sin(yaw)
    y += along_m * math.sin(yaw) + across_m * math.cos(yaw)
    shifted = dataclasses.replace(obstacle, center=(round(x, 9), round(y, 9)))
    return dataclasses.replace(scene, objects=(shifted,), name=f"{scene.name}, moved")


def placed(spec: Any) -> Any:
    """``build(value, orientation_deg, along_m, across_m, turned_deg)``: the scene of ``spec``
    (the experiment's ``SPEC``) at the turned orientation, its obstacle then :func:`moved`."""
    return lambda v, o, along, across, turned: moved(spec.build(v, o + turned), along, across)


#: Per experiment (beside ``critical_common.EXPERIMENTS``' rows, units and scale): its
#: scenes, swept values (from ``SIZES["paper"]``, from ``value_min`` on) and placements. A
#: trench spans the floor, so the gaps have no "across".
EXPERIMENTS: dict[str, dict[str, Any]] = {
    "ramps": {
        "build": placed(ramps.SPEC),
        "values": lambda c: grid(0.0, c.slope_max_deg, c.slope_step_deg),
        "value_min": 10.0,  # deg: below it none of the three fails (the committed sweep)
        "sizes": ramps.SIZES,
        "placements": PLACEMENTS,
    },
    "gaps": {
        "build": placed(gaps.SPEC),
        "values": lambda c: grid(0.0, c.width_max_m, c.width_step_m),
        "value_min": 0.0,
        "sizes": gaps.SIZES,
        "placements": tuple(p for p in PLACEMENTS if p[2] == 0.0),
    },
}


def critical_values(
    e: dict[str, Any],
    placement: tuple[str, float, float, float],
    orientations: list[float],
    values: list[float],
    behaviours: tuple[int, ...],
    workers: int,
) -> dict[tuple[float, str], float | None]:
    """Per (orientation, behaviour name): the first swept value that fails in the physics."""
    _name, along, across, turned = placement
    scenes = [e["build"](v, o, along, across, turned) for o in orientations for v in values]
    result = simulate_scenes(
        scenes, seed=0, label="sweep physics", behaviours=behaviours, scan=False, workers=workers
    )
    out = {}
    n = len(values)
    for i, orientation in enumerate(orientations):
        for b in behaviours:
            outcome = result.success[i * n : (i + 1) * n, b]
            out[(orientation, BEHAVIOUR_NAMES[b])] = critical_value(values, outcome)["critical"]
    return out


#: A cell whose critical value moves by more than this over the placements is steep (deg, cm).
STEEP = 1.0
#: The placements the model is read on (each scanned: the whole sweep).
MODEL_PLACEMENTS = ("sweep", "along -2 cm", "along +2 cm", "turned -1 deg", "turned +1 deg")


def model_reading(
    e: dict[str, Any],
    model_path: Path,
    seed: int,
    orientations: list[float],
    values: list[float],
    workers: int,
) -> dict[str, dict[str, dict]]:
    """Per placement of :data:`MODEL_PLACEMENTS`: the physics' and the model's critical values
    per (orientation, behaviour), the whole sweep scanned with its own noise seeds."""
    from afford.io.models import load_model

    model = load_model(model_path)
    behaviours = tuple(BEHAVIOUR_NAMES.index(name) for name in THREE)
    label = f"{e['name']}-critical"  # the experiment's sweep label: its noise seeds
    n = len(values)
    out = {}
    for name, along, across, turned in e["placements"]:
        if name not in MODEL_PLACEMENTS:
            continue
        started = time.perf_counter()
        scenes = [e["build"](v, o, along, across, turned) for o in orientations for v in values]
        result = simulate_scenes(
            scenes, seed=seed, label=label, behaviours=behaviours, workers=workers
        )
        predicted = np.asarray(model.predict(result.features)) > 0
        actual, guess = {}, {}
        for i, orientation in enumerate(orientations):
            for b in behaviours:
                cells = slice(i * n, (i + 1) * n)
                key = (orientation, BEHAVIOUR_NAMES[b])
                actual[key] = critical_value(values, result.success[cells, b])["critical"]
                guess[key] = critical_value(values, predicted[cells, b])["critical"]
        out[name] = {"actual": actual, "predicted": guess}
        say(f"{name}, scanned: {time.perf_counter() - started:.0f} s")
    return out


def follows(reading: dict[str, dict[str, dict]], k: float) -> dict[str, Any]:
    """How the model's critical value moves with the physics' from the sweep's placement: the
    least-squares gain of the model's moves on the physics' (through 0), over every moved
    placement and cell with all four values; the MAE against each placement's own physics.
    Values in the shown unit (``k`` times the experiment's)."""
    base = reading["sweep"]
    moves_physics, moves_model = [], []
    per = {}
    for name, r in reading.items():
        per[name] = k * mae(r["predicted"], r["actual"])[0]
        if name == "sweep":
            continue
        for key, a in r["actual"].items():
            values = (a, r["predicted"][key], base["actual"][key], base["predicted"][key])
            if None in values:
                continue
            moves_physics.append(a - base["actual"][key])
            moves_model.append(r["predicted"][key] - base["predicted"][key])
    x, y = np.array(moves_physics), np.array(moves_model)
    gain = float(x @ y / (x @ x)) if x @ x > 0 else None
    return {
        "mae_by_placement": per,
        "gain": gain,
        "physics_moves_mean_abs": k * float(np.abs(x).mean()),
        "model_moves_mean_abs": k * float(np.abs(y).mean()),
        "pairs": int(x.size),
    }


def mae(a: dict, b: dict) -> tuple[float | None, int]:
    """MAE over the keys with a value in both, and how many."""
    pairs = [(a[k], b[k]) for k in a if a[k] is not None and b.get(k) is not None]
    if not pairs:
        return None, 0
    return float(np.mean([abs(x - y) for x, y in pairs])), len(pairs)


def predictions(
    e: dict[str, Any], results: dict[str, Any], side: str, key: str = "predicted"
) -> dict[tuple[float, str], float | None]:
    """The committed run's predicted (or, ``key="actual"``, actual) critical values of the
    three behaviours for one side."""
    return {
        (r["orientation_deg"], r["behaviour"]): r[f"{key}_{e['unit']}"]
        for r in side_rows(results, e["rows"], side)
        if r["behaviour"] in THREE
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", choices=tuple(EXPERIMENTS), default="ramps")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    parser.add_argument(
        "--value-min",
        type=float,
        default=None,
        help="sweep from this value (the experiment's unit; ramps: 10 deg, below which none of "
        "the three fails; gaps: 0)",
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--steep", type=float, default=STEEP, help="in deg or cm")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--model", type=Path, default=None, help="a model file to read")
    parser.add_argument("--model-seed", type=int, default=0, help="the run's seed (noise)")
    parser.add_argument(
        "--side", choices=("random", "active", "trees"), default=None, help="the model's side"
    )
    args = parser.parse_args(argv)

    name = args.experiment
    e = {**UNITS[name], **EXPERIMENTS[name], "name": name}
    k, shown = e["k"], e["shown"]
    paper = e["sizes"]["paper"]
    orientations = [float(o) for o in paper.orientations_deg]
    lowest = args.value_min if args.value_min is not None else e["value_min"]
    values = [v for v in e["values"](paper) if v >= lowest]
    behaviours = tuple(BEHAVIOUR_NAMES.index(b) for b in THREE)
    placements = e["placements"]
    physics: dict[str, dict] = {}
    for placement in placements:
        started = time.perf_counter()
        physics[placement[0]] = critical_values(
            e, placement, orientations, values, behaviours, args.workers
        )
        say(f"{placement[0]}: {time.perf_counter() - started:.0f} s")

    sweep = physics["sweep"]
    committed = load_results(name, args.seeds[0])
    if committed is not None and predictions(e, committed, "random", "actual") != sweep:
        raise SystemExit("the sweep's placement does not reproduce the committed physics")
    keys = sorted(sweep)
    # A cell is steep where some placement's critical value is more than --steep from
    # another's (or fails in one and never in another): a property of the physics alone.
    spread = {}
    for key in keys:
        found = [physics[p[0]][key] for p in placements]
        spread[key] = None if None in found else k * (max(found) - min(found))
    steep = {key for key in keys if spread[key] is None or spread[key] > args.steep + 1e-9}

    out: dict[str, Any] = {
        "experiment": name,
        "unit": shown,
        "placements": {},
        "cells": {},
        "models": {},
        "steep": args.steep,
    }
    say(f"\nphysics against the sweep's own placement, three behaviours ({shown}):")
    for placement, *_ in placements[1:]:
        value, n = mae(physics[placement], sweep)
        out["placements"][placement] = {"mae": k * value, "cells": n}
        say(f"  {placement:>14}: {k * value:.2f} {shown} over {n} cells")
    out["physics_mae"] = k * float(np.mean([mae(physics[p[0]], sweep)[0] for p in placements[1:]]))
    say(f"  mean over the placements: {out['physics_mae']:.2f} {shown}")
    for key in keys:
        out["cells"][f"{key[0]:+g} {key[1]}"] = {
            "critical": [physics[p[0]][key] for p in placements],
            "steep": key in steep,
        }
    failing = [key for key in keys if sweep[key] is not None]
    say(
        f"  steep cells (critical values over {args.steep:g} {shown} apart over the "
        f"{len(placements)} placements): {len(steep & set(failing))} of the {len(failing)} "
        "that fail"
    )

    say("\nthe committed models (seeds " + ", ".join(map(str, args.seeds)) + "):")
    for side in ("random", "active", "trees"):
        against_sweep, against_each, flat, sharp = [], [], [], []
        for seed in args.seeds:
            results = load_results(name, seed)
            if results is None:
                continue
            guess = predictions(e, results, side)
            against_sweep.append(mae(guess, sweep)[0])
            against_each.append(np.mean([mae(guess, physics[p[0]])[0] for p in placements]))
            for key in keys:
                if None not in (guess[key], sweep[key]):
                    (sharp if key in steep else flat).append(abs(guess[key] - sweep[key]))
        row = {
            "against_sweep": k * float(np.mean(against_sweep)),
            "against_each_placement": k * float(np.mean(against_each)),
            "gentle_cells_mae": k * float(np.mean(flat)),
            "steep_cells_mae": k * float(np.mean(sharp)),
            "gentle_cells": len(flat) // len(against_sweep),
            "steep_cells": len(sharp) // len(against_sweep),
            "seeds": len(against_sweep),
        }
        out["models"][side] = row
        say(
            f"  {side:>6}: against the sweep {row['against_sweep']:.2f}, against each "
            f"placement (mean) {row['against_each_placement']:.2f} {shown}; on the gentle "
            f"cells {row['gentle_cells_mae']:.2f} ({row['gentle_cells']} a seed), on the steep "
            f"{row['steep_cells_mae']:.2f} ({row['steep_cells']})"
        )
    if args.model is not None:
        full = e["values"](paper)
        reading = model_reading(e, args.model, args.model_seed, orientations, full, args.workers)
        if args.side is not None:
            committed = load_results(name, args.model_seed)
            if predictions(e, committed, args.side) != reading["sweep"]["predicted"]:
                raise SystemExit(f"--model {args.model} does not read the sweep as {args.side}")
        out["model"] = {"path": args.model.name, "seed": args.model_seed, **follows(reading, k)}
        m = out["model"]
        say(f"\nthe model {args.model.name}:")
        for placement, value in m["mae_by_placement"].items():
            say(f"  {placement:>14}: MAE {value:.2f} {shown} against its own physics")
        say(
            f"  moves: physics {m['physics_moves_mean_abs']:.2f}, model "
            f"{m['model_moves_mean_abs']:.2f} {shown} (mean |move|), gain {m['gain']:.2f} "
            f"over {m['pairs']} pairs"
        )
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
