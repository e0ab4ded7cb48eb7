"""``rooms`` (after paper 5.5): where the shipped model errs in office rooms, and what helps.

Held-out ``office`` episodes from poses near things and walls (the office sampler with a small
``start_clearance_m`` and ``start_wall_margin_m``, :data:`ROOM_PARAMS`): Algorithm 1's episode,
a scan and the seven behaviours tried in the physics from the start pose. Each packaged model
(:data:`MODELS`: ``general``, and ``rooms`` where it ships) predicts from the scan; its errors
are broken down, behaviour cell by behaviour cell, by the situation the scene's geometry puts
the robot in (:mod:`afford.sim.clearance`; for measurement only, never a label or a feature):
how near the nearest thing comes to the behaviour's path and what it is, how near a wall comes,
how many objects stand within 2 m, and where the nearest thing lies in the scan. The models are
also tried on 24 hand-built single-object situations
(:mod:`afford.experiments.rooms_situations`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import Strict

from afford.experiments.config import ExperimentConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import Field, NonNegativeInt, PositiveInt, frozen

__all__ = [
    "DIMENSIONS",
    "MODELS",
    "ROOM_PARAMS",
    "SIZES",
    "RoomsConfig",
    "breakdown",
    "cell_situations",
    "model_rows",
    "office_kind",
    "run",
]

#: The models compared, by their packaged names (one that does not ship is left out).
MODELS: tuple[str, ...] = ("general", "rooms")

#: The office sampler's parameters of the test episodes: things may stand 0.35 m from the start
#: point (the robot's bounding circle is 0.287 m), the robot 0.05 m from a wall.
ROOM_PARAMS: dict[str, Any] = {"start_clearance_m": 0.35, "start_wall_margin_m": 0.05}


@frozen
class RoomsConfig(ExperimentConfig):
    """The office test episodes and the single-object situations.

    Attributes
    ----------
    test_episodes : int
        Office episodes, explored at the run's seed plus ``held_out_offset``.
    held_out_offset : int
        See ``test_episodes``.
    situation_things : int
        How many of the eight single-object situation things (three placements each) are
        tried.
    """

    test_episodes: PositiveInt
    held_out_offset: NonNegativeInt
    situation_things: Annotated[int, Strict(), Field(ge=1, le=8)]


#: The config per scale.
SIZES: dict[str, RoomsConfig] = {
    "quick": RoomsConfig(test_episodes=8, held_out_offset=200, situation_things=1),
    "paper": RoomsConfig(test_episodes=500, held_out_offset=200, situation_things=8),
}

#: The situation dimensions of a behaviour cell, with their bands in report order.
DIMENSIONS: dict[str, tuple[str, ...]] = {
    "path": ("in the path", "0-0.1 m", "0.1-0.3 m", "0.3-0.6 m", ">= 0.6 m"),
    "wall": ("in the path", "0-0.3 m", "0.3-1 m", ">= 1 m"),
    "crowd": ("0-2", "3-5", "6-8", ">= 9"),
    "view": (
        "ahead (< 45 deg)",
        "side (45-70 deg)",
        "edge (>= 70 deg)",
        "behind the scanner",
        "nothing within 0.3 m",
    ),
    "kind": (),  # the kinds that occur, most cells first
}

#: What each dimension bands, for the report.
DIMENSION_TITLES: dict[str, str] = {
    "path": "the gap from the behaviour's swept path to the nearest thing (wall or object)",
    "wall": "the gap from the behaviour's swept path to the nearest wall",
    "crowd": "scene objects within 2 m of the body centre",
    "view": "where the nearest thing within 0.3 m of the path lies in the scan (bearing from "
    "the scanner of its nearest point in front of it)",
    "kind": "what the nearest thing within 0.3 m of the path is",
}


def office_kind(obj: Any) -> str:
    """What an office scene's object is, from its build (the office sampler's things)."""
    kind = obj.kind
    if kind == "table":
        if obj.height >= 1.0:
            return "shelf"
        return "high table" if obj.height - obj.top_thickness > 0.48 else "coffee table"
    if kind == "hanging_box":
        return "shelf"
    if kind == "sphere":
        return "ball"
    if kind == "cylinder":
        if obj.lying:
            return "lying cylinder"
        return "coat stand" if obj.radius <= 0.03 else "bin"
    if kind == "box" and min(obj.size[:2]) <= 0.05 and obj.size[2] <= 0.06:
        return "coat stand"
    return kind


def _band(value: float, edges: Sequence[float], names: Sequence[str]) -> str:
    """``names[0]`` for 0, then the band of ``edges`` holding ``value``."""
    if value <= 0.0:
        return names[0]
    for edge, name in zip(edges, names[1:], strict=False):
        if value < edge:
            return name
    return names[-1]


def cell_situations(scene: Any, angles_deg: Sequence[float]) -> dict[str, list[str]]:
    """The situation of each behaviour cell of one episode, band by band.

    Parameters
    ----------
    scene : afford.sim.scene.Scene
        The episode's scene (its ``start`` is the robot's pose).
    angles_deg : sequence of float
        The behaviours' turns, degrees.

    Returns
    -------
    dict
        For each key of :data:`DIMENSIONS`, the band of each behaviour (a list of
        ``len(angles_deg)`` str).
    """
    from afford.sim.clearance import path_gaps, quad_gaps, scan_bearing_deg, to_body

    kept, gaps = path_gaps(scene, angles_deg)
    walls = np.array([ob.index < 0 for ob in kept], bool)
    k = len(angles_deg)
    out: dict[str, list[str]] = {name: [] for name in DIMENSIONS}
    origin = np.array([[[0.01, 0.01], [-0.01, 0.01], [-0.01, -0.01], [0.01, -0.01]]])
    near = set()
    for ob in kept:
        if ob.index >= 0:
            gap = quad_gaps(to_body(ob.corners, scene.start)[None], origin)[0, 0]
            if gap < 2.0:
                near.add(ob.index)
    crowd = DIMENSIONS["crowd"][min(3, len(near) // 3)]
    for j in range(k):
        column = gaps[:, j] if kept else np.array([np.inf])
        nearest = int(np.argmin(column))
        gap = float(column[nearest])
        out["path"].append(_band(gap, (0.1, 0.3, 0.6), DIMENSIONS["path"]))
        wall_gap = float(gaps[walls, j].min()) if walls.any() else np.inf
        out["wall"].append(_band(wall_gap, (0.3, 1.0), DIMENSIONS["wall"]))
        out["crowd"].append(crowd)
        if not kept or gap >= 0.3:
            out["view"].append(DIMENSIONS["view"][-1])
            out["kind"].append("nothing within 0.3 m")
            continue
        ob = kept[nearest]
        out["kind"].append("wall" if ob.index < 0 else office_kind(scene.objects[ob.index]))
        bearing = scan_bearing_deg(to_body(ob.corners, scene.start))
        if bearing is None:
            out["view"].append(DIMENSIONS["view"][3])
        else:
            b = abs(bearing)
            out["view"].append(DIMENSIONS["view"][0 if b < 45 else 1 if b < 70 else 2])
    return out


def breakdown(
    labels: np.ndarray, predicted: np.ndarray, actual: np.ndarray, order: Sequence[str] = ()
) -> list[dict[str, Any]]:
    """Errors per situation band, over every behaviour cell and per behaviour.

    Parameters
    ----------
    labels : (n, 7) str
        Each cell's band.
    predicted, actual : (n, 7) bool
        The model's predictions and the physics' outcomes.
    order : sequence of str
        The bands in report order; bands that occur and are not in it follow, most cells first.

    Returns
    -------
    list of dict
        Per band that occurs: ``band``, ``cells``, ``traversable_share``, ``errors``,
        ``false_afforded``, ``false_not_afforded``, ``false_afforded_rate`` (false afforded
        over the cells that failed in the physics; None where none did), ``error_rate`` and
        ``behaviours``: per behaviour ``cells`` and ``errors``.
    """
    labels = np.asarray(labels)
    predicted, actual = np.asarray(predicted, bool), np.asarray(actual, bool)
    seen, counts = np.unique(labels, return_counts=True)
    rest = sorted((b for b in seen if b not in order), key=lambda b: -counts[list(seen).index(b)])
    rows = []
    for band in [b for b in order if b in seen] + rest:
        sel = labels == band
        p, a = predicted[sel], actual[sel]
        failed = int(np.sum(~a))
        fa = int(np.sum(p & ~a))
        rows.append(
            {
                "band": str(band),
                "cells": int(sel.sum()),
                "traversable_share": float(a.mean()),
                "errors": int(np.sum(p != a)),
                "false_afforded": fa,
                "false_not_afforded": int(np.sum(~p & a)),
                "false_afforded_rate": fa / failed if failed else None,
                "error_rate": float(np.mean(p != a)),
                "behaviours": [
                    {
                        "cells": int(sel[:, b].sum()),
                        "errors": int(np.sum(sel[:, b] & (predicted[:, b] != actual[:, b]))),
                    }
                    for b in range(labels.shape[1])
                ],
            }
        )
    return rows


def model_rows(predicted: np.ndarray, actual: np.ndarray, names: Sequence[str]) -> list[dict]:
    """Per behaviour: ``name``, ``accuracy``, ``false_afforded_rate`` (false afforded over
    the episodes where it failed in the physics; None where none did), ``false_afforded``,
    ``false_not_afforded``, ``traversable_share``, ``n``.

    Parameters
    ----------
    predicted, actual : (n, 7) bool
    names : sequence of str
    """
    rows = []
    for b, name in enumerate(names):
        p, a = predicted[:, b], actual[:, b]
        failed = int(np.sum(~a))
        rows.append(
            {
                "name": name,
                "accuracy": float(np.mean(p == a)),
                "false_afforded_rate": float(np.sum(p & ~a) / failed) if failed else None,
                "false_afforded": int(np.sum(p & ~a)),
                "false_not_afforded": int(np.sum(~p & a)),
                "traversable_share": float(np.mean(a)),
                "n": int(a.shape[0]),
            }
        )
    return rows


def _packaged(name: str) -> Any:
    """The packaged model ``name``, or None where it does not ship."""
    from afford.io.models import read_model
    from afford.io.pretrained import model_path

    path = model_path(name)
    return read_model(path).model if path.exists() else None


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Explore the held-out room episodes and the situations, predict with each packaged
    model, and break the errors down."""
    from afford.behaviours import BEHAVIOUR_ANGLES_DEG, BEHAVIOUR_NAMES
    from afford.experiments.rooms_situations import situation_scenes, situation_scores
    from afford.io.datasets import open_dataset

    sizes = ctx.sizes
    seed = ctx.seed + int(sizes["held_out_offset"])
    path = ctx.dataset("office", int(sizes["test_episodes"]), params=ROOM_PARAMS, seed=seed)
    data = open_dataset(path)
    done = np.flatnonzero(data.done)
    features = data.features[done]
    actual = np.asarray(data.outcomes[done]).astype(bool)
    labels: dict[str, list[list[str]]] = {name: [] for name in DIMENSIONS}
    with ctx.timed("geometry"):
        for k in done:
            cells = cell_situations(data.scene(int(k)), BEHAVIOUR_ANGLES_DEG)
            for name in DIMENSIONS:
                labels[name].append(cells[name])
    scenes, situation_names = situation_scenes(int(sizes["situation_things"]))
    sweep = ctx.sweep("rooms situations", scenes)
    models: dict[str, Any] = {}
    for name in MODELS:
        model = _packaged(name)
        if model is None:
            continue
        predicted = np.asarray(model.predict(features)).astype(bool)
        on_situations = np.asarray(model.predict(sweep.features)).astype(bool)
        models[name] = {
            "behaviours": model_rows(predicted, actual, BEHAVIOUR_NAMES),
            "mean_accuracy": float(np.mean(predicted == actual)),
            "false_afforded_rate": float(np.sum(predicted & ~actual) / max(1, np.sum(~actual))),
            "breakdown": {
                dim: breakdown(np.array(labels[dim]), predicted, actual, DIMENSIONS[dim])
                for dim in DIMENSIONS
            },
            "situations": situation_scores(on_situations, sweep.success),
        }
    results = {
        "dataset": path.name,
        "episodes": int(done.size),
        "room_params": ROOM_PARAMS,
        "test_seed": seed,
        "behaviour_names": list(BEHAVIOUR_NAMES),
        "traversable_share": [float(v) for v in actual.mean(axis=0)],
        "situations": {
            "names": situation_names,
            "success": sweep.success.astype(int).tolist(),
            "reasons": sweep.reasons,
        },
        "models": models,
    }
    headline = []
    for name, r in models.items():
        s = r["situations"]
        headline += [
            Headline(
                name=f"{name}: rooms, mean accuracy of seven", unit="%", ours=r["mean_accuracy"]
            ),
            Headline(
                name=f"{name}: rooms, false-afforded rate", unit="%", ours=r["false_afforded_rate"]
            ),
            Headline(name=f"{name}: situations, cells right", unit="%", ours=s["cells_share"]),
        ]
    return ExperimentOutput(results=results, headline=headline)


#: The figures of the report.
FIGURES = ("rooms.png",)


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: the figures into ``folder``, the body returned."""
    from afford.experiments.rooms_report import report  # imports this module's constants

    markdown, figures = report(results, DIMENSION_TITLES, Path(folder))
    return Rendered(markdown=markdown, figures=figures)
