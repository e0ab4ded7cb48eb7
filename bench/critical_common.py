"""The critical-value diagnoses' shared helpers (issue 28): the committed results, reading a
sweep, the sweep's scans and noise draws, the trees read on them, the cached runs and context.

``bench/diagnose_critical.py`` and the diagnoses beside it (``diagnose_ramp_mix``,
``diagnose_ramp_family``, ``diagnose_path_features``, ...) import these; nothing here runs by
itself. Nothing under ``reproduction/`` is written.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


RUNS = ROOT / "reproduction" / "runs"


#: Per experiment: the sampler, the rows' key, the unit of the results, the shown scale and
#: unit, and the +-band of "near the boundary" in the results' unit.
EXPERIMENTS = {
    "ramps": dict(sampler="ramp", rows="critical_slopes", unit="deg", k=1.0, shown="deg", band=2.0),
    "gaps": dict(sampler="gap", rows="critical_widths", unit="m", k=100.0, shown="cm", band=0.02),
}


INNER = (2, 3, 4)  # turn-20, turn+0, turn+20: the paper's tables' three behaviours (arrows)


def say(*args: Any) -> None:
    print(*args, file=sys.stderr, flush=True)


def side_rows(results: dict[str, Any], rows_key: str, side: str) -> list[dict[str, Any]]:
    """A committed ``ramps`` or ``gaps`` result's sweep rows of one side: ``random`` (the
    paper's setup; its rows also hold the actual values), ``active`` (the active run's SVM) or
    ``trees`` (the trees beside it)."""
    if side == "random":
        return results[rows_key]
    return results["active"]["rows"] if side == "active" else results["active"]["trees"]["rows"]


def load_results(experiment: str, seed: int) -> dict[str, Any] | None:
    """The committed paper-scale results of one experiment and seed (None if absent)."""
    path = RUNS / f"seed-{seed}" / experiment / "results.json"
    if not path.exists():
        return None
    return json.loads(path.read_text(encoding="utf-8"))


def first_failing(values: np.ndarray, afforded: np.ndarray) -> float | None:
    """The sweep's reading now: the first value not afforded (None: none)."""
    fails = np.flatnonzero(~afforded)
    return None if fails.size == 0 else float(values[fails[0]])


def mae(pairs: list[tuple[float | None, float | None]], k: float) -> dict[str, Any]:
    """MAE (shown unit) over the pairs with both known, their count, the one-sided cells
    (one value None, the other not), the signed mean and the median absolute error."""
    both = [(p, a) for p, a in pairs if p is not None and a is not None]
    one = sum((p is None) != (a is None) for p, a in pairs)
    if not both:
        return {"mae": None, "cells": 0, "one_sided": one}
    d = np.array([(p - a) * k for p, a in both])
    return {
        "mae": round(float(np.abs(d).mean()), 3),
        "cells": len(both),
        "one_sided": int(one),
        "signed": round(float(d.mean()), 3),
        "median_abs": round(float(np.median(np.abs(d))), 3),
    }


def sweep_scenes(name: str, r: dict[str, Any]) -> list[Any]:
    from afford.experiments import gaps, ramps

    spec = ramps.SPEC if name == "ramps" else gaps.SPEC
    values = [float(v) for v in r["sweep"]["values"]]
    return [spec.build(v, float(o)) for o in r["sweep"]["orientations_deg"] for v in values]


def sweep_images(name: str, seed: int, r: dict[str, Any], scans: int):
    """Yield (scene index, draw, (360, 360) float32 image) for the committed sweep's scenes:
    draw 0 with the committed sweep's noise seeds, draw d >= 1 with ``label#d``'s. One ray
    cast per scene, noise drawn ``scans`` times, down-scaled as the experiment scans."""
    from afford.experiments.sweeps import scene_seed
    from afford.geometry import ScannerSpec, downscale
    from afford.sim.scanner import add_noise, cast_rays
    from afford.sim.world import World

    label = r["sweep"]["label"]
    scenes = sweep_scenes(name, r)
    if len(scenes) != r["sweep"]["n_scenes"]:
        raise RuntimeError(f"{name}: {len(scenes)} scenes, the committed sweep had {r['sweep']}")
    scanner = ScannerSpec()
    started = time.perf_counter()
    for k, scene in enumerate(scenes):
        world = World(scene)
        world.settle()
        raw = cast_rays(world, scanner)
        for d in range(scans):
            seed_k = scene_seed(seed, label if d == 0 else f"{label}#{d}", k)
            rng = np.random.default_rng(np.random.SeedSequence(int(seed_k)))
            yield k, d, downscale(add_noise(raw, scanner, rng), scanner)
        if k % 50 == 0:
            say(f"  {name} scans: {k}/{len(scenes)} ({time.perf_counter() - started:.0f} s)")


def sweep_draws(name: str, seed: int, r: dict[str, Any], draws: int, cache: Path) -> np.ndarray:
    """(draws, n_scenes, 360, 360) float32 images of the committed sweep's scenes. Cached."""
    path = cache / "scans" / f"{name}-s{seed}-images-x{draws}.npy"
    if path.exists():
        return np.load(path)
    out = np.zeros((draws, r["sweep"]["n_scenes"], 360, 360), np.float32)
    for k, d, image in sweep_images(name, seed, r, draws):
        out[d, k] = image
    path.parent.mkdir(parents=True, exist_ok=True)
    np.save(path, out)
    return out


def sweep_scans(name: str, seed: int, r: dict[str, Any], scans: int, cache: Path) -> np.ndarray:
    """(n_scenes, scans, 3900) float32 features of :func:`sweep_images`. Cached."""
    from afford.perception import extract_features

    path = cache / "scans" / f"{name}-s{seed}-x{scans}.npy"
    if path.exists():
        return np.load(path)
    out = np.zeros((r["sweep"]["n_scenes"], scans, 3900), np.float32)
    for k, d, image in sweep_images(name, seed, r, scans):
        out[k, d] = extract_features(image)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.save(path, out)
    return out


def tree_models_argument(parser: argparse.ArgumentParser) -> None:
    """The diagnoses' ``--tree-models K`` (``afford learn --tree-models``)."""
    parser.add_argument(
        "--tree-models",
        type=int,
        default=1,
        help="with --learner hgb: the mean of K trees models stopped early on their own splits",
    )


def sweep_mae(
    rows: list[dict[str, Any]], values: np.ndarray, predicted: np.ndarray, e: dict, reader=None
) -> dict[str, Any]:
    """MAE of predicted critical values from ``predicted`` (n_scenes, 7) afforded (bool) or, with
    ``reader``, margins, against the committed actual ones."""
    n = values.size
    orientations = sorted({r["orientation_deg"] for r in rows})
    pairs, inner = [], []
    for row in rows:
        i = orientations.index(row["orientation_deg"])
        b = row["behaviour_index"]
        column = predicted[i * n : (i + 1) * n, b]
        p = reader(values, column) if reader is not None else first_failing(values, column)
        pairs.append((p, row[f"actual_{e['unit']}"]))
        if b in INNER:
            inner.append(pairs[-1])
    return {**mae(pairs, e["k"]), "inner3": mae(inner, e["k"])["mae"]}


def read_draws(rows, values, margins, e, threshold: np.ndarray | float = 0.0) -> dict[str, Any]:
    """The sweep read from ``margins`` (n_scenes, scans, 7), afforded above ``threshold``: each
    draw's MAE (and over the three inner behaviours) and their means over the draws."""
    draws = [sweep_mae(rows, values, margins[:, d] > threshold, e) for d in range(margins.shape[1])]
    return {
        "draws": draws,
        "mean_mae": round(float(np.mean([d["mae"] for d in draws])), 3),
        "mean_inner3": round(float(np.mean([d["inner3"] for d in draws])), 3),
        "mean_signed": round(float(np.mean([d["signed"] for d in draws])), 3),
    }


def prior_costs(Y: np.ndarray, first: int) -> np.ndarray:
    """Per behaviour, the failures' weight that makes the success share of the episodes ``Y``
    (n, 7) read as that of their first ``first`` (an active run's random first round):
    ``((1 - p0) / (1 - p)) / (p0 / p)``, both shares clipped to [0.001, 0.999]."""
    first_share = Y[:first].mean(axis=0).clip(1e-3, 1 - 1e-3)
    whole = Y.mean(axis=0).clip(1e-3, 1 - 1e-3)
    return ((1 - first_share) / (1 - whole)) / (first_share / whole)


def draws_summary(reads: list[dict[str, Any]]) -> dict[str, Any]:
    """One model's :func:`sweep_mae` readings on several noise draws of a sweep: each draw's MAE
    over seven and over three behaviours, and their means."""
    mae = [x["mae"] for x in reads]
    inner3 = [x["inner3"] for x in reads]
    return {
        "mae_by_draw": mae,
        "inner3_by_draw": inner3,
        "mae": round(float(np.mean(mae)), 3),
        "inner3": round(float(np.mean(inner3)), 3),
    }


def trees_read(
    X: np.ndarray,
    Y: np.ndarray,
    sweeps: list[np.ndarray],
    rows: list[dict[str, Any]],
    values: np.ndarray,
    e: dict[str, Any],
) -> tuple[Any, dict[str, Any]]:
    """The experiments' trees (``active_trees``) fitted on ``(X, Y)`` and read on each of
    ``sweeps`` (one feature array per noise draw of the committed sweep): the model, and its
    ``fit_s`` (fit and reads, seconds) beside :func:`draws_summary`'s readings."""
    from afford.experiments.sweep_active import active_trees
    from afford.learning import BoostedAffordanceModel

    started = time.perf_counter()
    model = BoostedAffordanceModel(active_trees(), n_threads=2).fit(X, Y)
    reads = [sweep_mae(rows, values, np.asarray(model.decision_function(F)) > 0, e) for F in sweeps]
    return model, {"fit_s": round(time.perf_counter() - started, 1), **draws_summary(reads)}


def committed_runs(name: str, seed: int, cache: Path) -> tuple[dict[str, Any], dict[str, Path]]:
    """A committed experiment's results and its random and active runs in the data folder
    ``cache`` (``{"random": path, "active": path}``); SystemExit when either is missing, since
    exploring them here would take hours at paper scale."""
    from afford.experiments.sweep_active import active_settings

    e = EXPERIMENTS[name]
    r = load_results(name, seed)
    if r is None:
        raise SystemExit(f"--seed {seed}: no committed {name} results")
    sizes = r["sizes"]
    episodes = int(sizes["episodes"])
    for kind in ("", "active-"):
        pattern = f"{e['sampler']}-{kind}{episodes}-s{seed}-*.zarr"
        if not list((cache / "datasets").glob(pattern)):
            raise SystemExit(f"--cache {cache}: no {pattern} (the experiment's runs)")
    ctx = context_for(seed, cache)
    settings = active_settings(sizes["active_round"], n_relevant=sizes["n_relevant"], C=sizes["C"])
    runs = {
        "random": ctx.dataset(e["sampler"], episodes),
        "active": ctx.dataset(e["sampler"], episodes, active=settings),
    }
    return r, runs


def context_for(
    seed: int,
    cache: Path,
    *,
    name: str = "diagnose",
    sizes: dict[str, Any] | None = None,
    workers: int = 1,
) -> Any:
    """A paper-scale experiment context on the data folder ``cache`` (one worker unless
    told)."""
    from afford.experiments.context import ExperimentContext

    return ExperimentContext(
        name=name,
        scale="paper",
        seed=seed,
        folder=cache / "folder",
        data_dir=cache,
        sizes=dict(sizes or {}),
        workers=workers,
    )


def datasets_for(seed: int, episodes: int, cache: Path) -> dict[str, Path]:
    """The cached datasets (explored into ``cache`` if missing, one process)."""
    ctx = context_for(seed, cache)
    return {name: ctx.dataset(e["sampler"], episodes) for name, e in EXPERIMENTS.items()}


def write_report(report: dict[str, Any], path: Path | None) -> None:
    """Print the report as JSON and, given a ``path``, write it there too."""
    text = json.dumps(report, indent=1, default=float)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    print(text)
