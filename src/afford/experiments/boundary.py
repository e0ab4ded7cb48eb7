"""``boundary`` (paper 7.2, Figure 15): go-forward at the collision boundary, against the number
of features.

The accuracies of 5.1 depend on how the test scenes are drawn: most random scenes are far from
any boundary and easy. Here one hanging box is placed near the robot's actual collision boundary
for go-forward, within a 10 cm band on either side of it (Figure 15(a)). The boundary is the one
the physics drew in ``body-size``'s two grids (the same cached sweeps): the midpoints between
neighbouring grid positions of which one fails and the other succeeds. Each box is one scene;
its ground truth is go-forward in the physics, its prediction the go-forward classifier's on
the scan of the same scene, trained on the hanging dataset with the top n in
{20, 40, 80, 160, 320} ReliefF features (the paper: 65 % at 20, 85 % at 320).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments import body_size
from afford.experiments.boundary_active import active_boundary, active_boundary_markdown
from afford.experiments.config import Counts, ExperimentConfig, Folds
from afford.experiments.context import ExperimentContext, cache_key
from afford.experiments.formatting import percent
from afford.experiments.hanging_grid import (
    BOX_SIZE_M,
    GO_FORWARD,
    PLANES,
    Grid,
    boundary_points,
    box_scene,
    draw_robot,
    grid_sweeps,
    outcomes_to_json,
    overlaps_robot,
    plane_arrays,
    plane_points,
)
from afford.experiments.paper import BOUNDARY_ACCURACY
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import PositiveFloat, PositiveInt, frozen

__all__ = ["SIZES", "BoundaryConfig", "band_positions", "render", "run"]


@frozen
class BoundaryConfig(ExperimentConfig):
    """The hanging dataset and its models' search, the boxes near the boundary.

    Attributes
    ----------
    episodes : int
        Episodes of the hanging dataset (``body-size``'s at this scale).
    C : float
        The linear SVMs' regularisation.
    cv : int
        Cross-validation folds.
    n_grid : tuple of int
        The numbers of features of the models compared.
    band_m : float
        How near the boundary a box lies.
    boxes_per_plane : int
        Boxes placed in each of the two planes (half on the grid's failing side of the
        boundary, half on its succeeding side).
    grid_step_m : float
        The spacing of ``body-size``'s grids at this scale (so the cached sweeps are shared).
    active_round : int
        The side-by-side active exploration (issue 28): episodes per round of an active
        hanging run of ``episodes`` (a pool of two rounds; ``boundary_active``).
    active_n_relevant : int
        The features of the models that score its candidates (``body-size``'s learner's).
    """

    episodes: PositiveInt
    C: PositiveFloat
    cv: Folds
    n_grid: Counts
    band_m: PositiveFloat
    boxes_per_plane: PositiveInt
    grid_step_m: PositiveFloat
    active_round: PositiveInt
    active_n_relevant: PositiveInt


#: The config per scale, ``body-size``'s dataset and grids.
SIZES: dict[str, BoundaryConfig] = {
    scale: BoundaryConfig(
        episodes=sizes.episodes,
        C=sizes.C,
        cv=sizes.cv,
        n_grid=(20, 40, 80, 160, 320),
        band_m=0.10,
        boxes_per_plane=boxes,
        grid_step_m=sizes.step_m,
        active_round=round_size,
        active_n_relevant=sizes.n_relevant,
    )
    for (scale, sizes), boxes, round_size in zip(
        body_size.SIZES.items(), (24, 150), (150, 256), strict=True
    )
}

#: The report's figures: Figure 15(b) and 15(a).
FIGURES = ("accuracy_vs_n.png", "setup.png")
#: Candidate positions drawn per try; and the most tries before giving up on filling a stratum.
BATCH, MAX_TRIES = 4096, 200


def band_positions(
    grid: Grid, robot: Any, rng: np.random.Generator, *, n: int, band_m: float
) -> dict[str, np.ndarray]:
    """``n`` box positions in ``grid``'s plane within ``band_m`` of its actual boundary.

    Positions are drawn uniformly over the grid's extent (continuous, so between the grid's
    positions too), kept when the box does not overlap the robot at the start and its centre
    is within ``band_m`` of the nearest boundary point (:func:`boundary_points`), and
    stratified by the outcome of the nearest simulated grid position: half where the grid
    fails (inside the boundary), half where it succeeds. That side only balances the draw; each
    box's ground truth is its own physics.

    Returns
    -------
    dict
        ``centres`` (n, 3) box centres; ``distance_m`` (n,) to the boundary; ``grid_side``
        (n,) bool, the nearest grid position's outcome (True: succeeds).
    """
    points = boundary_points(grid)
    if points.size == 0:
        raise ValueError(f"the {grid.plane} grid has no collision boundary")
    rows, cols = np.nonzero(grid.placed)
    cells = np.stack([grid.x_m[cols], grid.v_m[rows]], axis=1)
    outcome = grid.success[rows, cols]
    want = {False: n // 2, True: n - n // 2}
    taken: dict[bool, list[tuple[np.ndarray, float]]] = {False: [], True: []}
    lo = np.array([grid.x_m[0], grid.v_m[0]])
    hi = np.array([grid.x_m[-1], grid.v_m[-1]])
    for _ in range(MAX_TRIES):
        if all(len(taken[k]) >= want[k] for k in want):
            break
        candidates = lo + (hi - lo) * rng.random((BATCH, 2))
        centres = plane_points(grid.plane, candidates[:, 0], candidates[:, 1], grid.fixed_m)
        free = ~overlaps_robot(robot, centres)
        distance = np.min(np.linalg.norm(candidates[:, None] - points[None], axis=2), axis=1)
        nearest = np.argmin(np.linalg.norm(candidates[:, None] - cells[None], axis=2), axis=1)
        for k in np.flatnonzero(free & (distance <= band_m)):
            side = bool(outcome[nearest[k]])
            if len(taken[side]) < want[side]:
                taken[side].append((centres[k], float(distance[k])))
    if any(len(taken[k]) < want[k] for k in want):
        raise ValueError(f"could not place {n} boxes in the {grid.plane} grid's band")
    chosen = taken[False] + taken[True]
    return {
        "centres": np.array([c for c, _ in chosen]),
        "distance_m": np.array([d for _, d in chosen]),
        "grid_side": np.array([False] * want[False] + [True] * want[True]),
    }


def _classifiers(
    ctx: ExperimentContext, dataset: Any, features: np.ndarray, key: dict[str, Any]
) -> list[dict[str, Any]]:
    """Per n of ``ctx.sizes["n_grid"]``: the go-forward classifier trained on all of
    ``dataset`` with the top n features, its predictions on ``features``, and its 5-fold
    cross-validated scores on the dataset itself (cached in ``ctx.memo``)."""
    sizes = ctx.sizes

    def compute() -> list[dict[str, Any]]:
        from afford.io.datasets import open_dataset
        from afford.learning import LearningConfig
        from afford.learning.pipeline import BehaviourClassifier
        from afford.learning.search import cv_grid, cv_summary

        data = open_dataset(dataset)
        done = data.done
        X = np.asarray(data.features[:][done])
        y = np.asarray(data.outcomes[:][done])[:, GO_FORWARD].astype(np.int64)
        n_grid = [int(n) for n in sizes["n_grid"]]
        config = LearningConfig(C=float(sizes["C"]))
        # The cross-validation of afford.learning.evaluation.cross_validate, for every n at
        # once: one ReliefF per fold ranks the features for all of them.
        grid = cv_grid(
            X.astype(np.float64),
            y,
            config=config,
            selections=[(n, None) for n in n_grid],
            C_values=[config.C],
            cv=sizes["cv"],
        )
        rows = []
        for k, n in enumerate(n_grid):
            ctx.say(k, len(n_grid), f"go-forward with the top {n} features")
            # The same pipeline and settings as the models of ctx.learned (ReliefF, then a
            # linear SVM), for go-forward alone.
            classifier = BehaviourClassifier(dataclasses.replace(config, n_relevant=n)).fit(X, y)
            scores = cv_summary(grid, k)
            rows.append(
                {
                    "n": int(n),
                    "predicted": (classifier.predict(features) == 1).tolist(),
                    "margin": classifier.decision_function(features).round(6).tolist(),
                    "majority": int(np.argmax(classifier.class_counts_)),
                    "cv_accuracy": scores["accuracy"],
                    "cv_balanced_accuracy": scores["balanced_accuracy"],
                    "cv_baseline": scores["baseline"],
                }
            )
        return rows

    return ctx.memo("boundary-classifiers", {"dataset": dataset.name, **key}, compute)


def _paper(results: dict[str, Any]) -> list[tuple[int, float]]:
    """The paper's accuracies ``(n, accuracy)`` recorded in the results, by n (its two ends)."""
    return sorted((int(n), float(v)) for n, v in results["paper"].items())


def _accuracy_figure(results: dict[str, Any]) -> Any:
    """Accuracy against n at the boundary, with the paper's two ends (Figure 15(b))."""
    from matplotlib.figure import Figure

    rows = results["by_n"]
    figure = Figure(figsize=(6.4, 4.0))
    ax = figure.add_subplot()
    n = [r["n"] for r in rows]
    ax.plot(n, [100 * r["accuracy"] for r in rows], "o-", label="accuracy at the boundary")
    ax.plot(
        n, [100 * r["balanced_accuracy"] for r in rows], "s-", label="balanced, at the boundary"
    )
    ax.plot(n, [100 * r["baseline"] for r in rows], "--", color="0.5", label="majority baseline")
    cv = [np.nan if r["cv_accuracy"] is None else 100 * r["cv_accuracy"] for r in rows]
    ax.plot(n, cv, "^:", color="tab:green", label="5-fold CV on the hanging dataset")
    active = results.get("active")
    if active is not None:
        # Beyond the paper: the active run's SVM and the trees at the same n (issue 28).
        ax.plot(
            n,
            [100 * r["accuracy"] for r in active["by_n"]],
            "v-",
            color="tab:purple",
            label="active exploration (SVM)",
        )
        by_n = active.get("trees", {}).get("by_n")
        if by_n is not None:
            for side, style in (("random", "x--"), ("active", "P-")):
                ax.plot(
                    n,
                    [100 * r["accuracy"] for r in by_n[side]],
                    style,
                    color="tab:red",
                    alpha=0.55 if side == "random" else 1.0,
                    label=f"boosted trees, {side} run",
                )
    paper = _paper(results)
    ax.plot(
        [p[0] for p in paper],
        [100 * p[1] for p in paper],
        "kD--",
        label="paper (Figure 15(b), the text's two ends)",
    )
    ax.set_xscale("log", base=2)
    ax.set_xticks(n, [str(v) for v in n])
    ax.set_xlabel("number of relevant features n")
    ax.set_ylabel("go-forward accuracy (%)")
    ax.set_ylim(0, 100)
    ax.grid(lw=0.3)
    ax.legend(fontsize=8, loc="lower right")
    figure.tight_layout()
    return figure


def _setup_figure(results: dict[str, Any]) -> Any:
    """Figure 15(a): the grids' physics, their boundary, and the boxes placed in the band,
    those the classifier with the most features gets wrong marked."""
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    from afford.config import from_dict
    from afford.sim.robot import RobotSpec

    robot = from_dict(RobotSpec, results["robot"], where="robot")
    band_m = results["band_m"]
    figure = Figure(figsize=(10, 7.4))
    for k, plane in enumerate(PLANES):
        grid, boxes = results["grids"][plane], results["boxes"][plane]
        ax = figure.add_subplot(2, 1, k + 1)
        x, v, shown, _ = plane_arrays(grid)
        step = float(grid["step_m"])
        x_edges = np.append(x - step / 2, x[-1] + step / 2)
        v_edges = np.append(v - step / 2, v[-1] + step / 2)
        ax.set_facecolor("0.9")
        ax.pcolormesh(
            x_edges,
            v_edges,
            np.ma.masked_invalid(shown),
            cmap=ListedColormap(["#f4c7c3", "white"]),
            vmin=0,
            vmax=1,
        )
        ax.contour(x, v, np.ma.masked_invalid(shown), levels=[0.5], colors="tab:red")
        centres = np.asarray(boxes["centres"], dtype=np.float64).reshape(-1, 3)
        success = np.asarray(boxes["success"], dtype=bool)
        column = 1 if plane == "top" else 2
        for ok, style in ((False, {"color": "tab:red"}), (True, {"mfc": "none", "color": "b"})):
            pick = success == ok
            label = "box: fails in physics" if not ok else "box: succeeds in physics"
            ax.plot(centres[pick, 0], centres[pick, column], "o", ms=4, label=label, **style)
        wrong = np.asarray(boxes["predicted_max_n"], dtype=bool) != success
        ax.plot(
            centres[wrong, 0],
            centres[wrong, column],
            "ks",
            ms=7,
            mfc="none",
            label="misclassified with the most features",
        )
        draw_robot(ax, robot, plane)
        ax.set_aspect("equal")
        ax.set_xlim(x_edges[0], x_edges[-1])
        ax.set_ylim(min(v_edges[0], 0.0), v_edges[-1])
        ax.set_xlabel("x (m), forward")
        ax.set_ylabel("y (m), left" if plane == "top" else "z (m)")
        ax.set_title(
            f"({'ab'[k]}) {'top' if plane == 'top' else 'side'} view: {len(success)} boxes "
            f"within {100 * band_m:.0f} cm of the actual boundary (red line; pink: the grid "
            "fails)",
            fontsize=9,
        )
        if k == 0:
            ax.legend(fontsize=7, loc="upper left")
    figure.tight_layout()
    return figure


def boundary_boxes(
    ctx: ExperimentContext, grids: Any, robot: Any
) -> tuple[dict[str, dict[str, Any]], np.ndarray, np.ndarray, np.ndarray]:
    """The boxes near each plane's boundary, simulated (go-forward) and scanned (cached sweeps).

    Returns
    -------
    placed : dict
        Per plane, :func:`band_positions`' arrays with ``success`` (n,) bool, each box's own
        physics, and ``scene_key``.
    F : ndarray, shape (n_boxes, 3900)
        The boxes' features, the planes in :data:`PLANES` order.
    y : ndarray, shape (n_boxes,), bool
        Go-forward succeeded.
    plane_of : ndarray, shape (n_boxes,), str
        Each box's plane.
    """
    sizes = ctx.sizes
    placed: dict[str, dict[str, Any]] = {}
    features, actual, plane_of = [], [], []
    for plane in PLANES:
        boxes = band_positions(
            grids[plane],
            robot,
            ctx.rng(f"boundary-{plane}"),
            n=sizes["boxes_per_plane"],
            band_m=sizes["band_m"],
        )
        scenes = [
            box_scene(c, name=f"boundary {plane} box at {c[0]:.3f} {c[1]:.3f} {c[2]:.3f}")
            for c in boxes["centres"]
        ]
        sweep = ctx.sweep(f"boundary-{plane}", scenes, behaviours=(GO_FORWARD,))
        boxes["success"] = sweep.success[:, GO_FORWARD]
        boxes["scene_key"] = cache_key({"scenes": [s.to_dict() for s in scenes]})
        placed[plane] = boxes
        features.append(sweep.features)
        actual.append(boxes["success"])
        plane_of += [plane] * len(scenes)
    F, y = np.concatenate(features), np.concatenate(actual)
    return placed, F, y, np.array(plane_of)


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Place the boxes, simulate and scan them, train per n: every number of the report (the
    grids' physics and each box's outcome and prediction for Figure 15(a) too) in the results."""
    from afford.config import to_dict
    from afford.learning.evaluation import behaviour_scores
    from afford.sim.robot import RobotSpec

    sizes = ctx.sizes
    robot = RobotSpec()
    grids = grid_sweeps(ctx, label=body_size.GRID_LABEL, step_m=sizes["grid_step_m"])
    placed, F, y, plane_of = boundary_boxes(ctx, grids, robot)
    dataset = ctx.dataset("hanging", sizes["episodes"])
    key = {
        "boxes": [placed[p]["scene_key"] for p in PLANES],
        "n_grid": sizes["n_grid"],
        "C": sizes["C"],
        "cv": sizes["cv"],
    }
    classifiers = _classifiers(ctx, dataset, F, key)
    rows = []
    for c in classifiers:
        predicted = np.asarray(c["predicted"], dtype=bool)
        scores = behaviour_scores(y, predicted, majority=c["majority"])
        per_plane = {
            f"accuracy_{p}": float(np.mean(predicted[plane_of == p] == y[plane_of == p]))
            for p in PLANES
        }
        rows.append(
            {
                "n": c["n"],
                **{k: scores[k] for k in ("accuracy", "balanced_accuracy", "baseline")},
                **per_plane,
                "false_afforded": int(np.sum(predicted & ~y)),
                "false_blocked": int(np.sum(~predicted & y)),
                "errors": int(np.sum(predicted != y)),
                "confusion": scores["confusion"],
                "cv_accuracy": c["cv_accuracy"],
                "cv_balanced_accuracy": c["cv_balanced_accuracy"],
                "cv_baseline": c["cv_baseline"],
            }
        )
    active = active_boundary(ctx, F, y, rows, random_dataset=dataset)
    last = np.asarray(classifiers[-1]["predicted"], dtype=bool)
    start = 0
    boxes_json: dict[str, Any] = {}
    for plane in PLANES:
        boxes = placed[plane]
        count = len(boxes["success"])
        success = np.asarray(boxes["success"], dtype=bool)
        boxes_json[plane] = {
            "n_boxes": count,
            "inside": int(np.sum(~success)),
            "outside": int(np.sum(success)),
            "grid_side_agrees": float(np.mean(boxes["grid_side"] == success)),
            "centres": boxes["centres"].round(6).tolist(),
            "distance_m": boxes["distance_m"].round(6).tolist(),
            "grid_side": boxes["grid_side"].tolist(),
            "success": success.tolist(),
            # Figure 15(a) marks the boxes the classifier with the most features gets wrong.
            "predicted_max_n": last[start : start + count].tolist(),
        }
        start += count
    by_n = {r["n"]: r for r in rows}
    n_boxes = int(y.size)
    inside, outside = int(np.sum(~y)), int(np.sum(y))
    headline = []
    for n, paper in sorted(BOUNDARY_ACCURACY.items()):
        ours = by_n.get(n)
        headline.append(
            Headline(
                name=f"boundary accuracy, {n} features",
                unit="%",
                ours=None if ours is None else ours["accuracy"],
                paper=paper,
            )
        )
        headline.append(
            Headline(
                name=f"boundary balanced accuracy, {n} features",
                unit="%",
                ours=None if ours is None else ours["balanced_accuracy"],
            )
        )
    headline.append(Headline(name="boxes inside the boundary", unit="", ours=inside))
    headline.append(Headline(name="boxes outside the boundary", unit="", ours=outside))
    # After the rows earlier runs have, so that an index over old and new runs lines them up.
    most = max(BOUNDARY_ACCURACY)
    at_most = next((r for r in active["by_n"] if r["n"] == most), None)
    headline.append(
        Headline(
            name=f"boundary accuracy, {most} features, active exploration",
            unit="%",
            ours=None if at_most is None else at_most["accuracy"],
            paper=BOUNDARY_ACCURACY[most],
        )
    )
    headline.extend(
        Headline(
            name=f"boundary accuracy, boosted trees, {side}",
            unit="%",
            ours=active["trees"][side]["accuracy"],
        )
        for side in ("random", "active")
    )
    trees_at_most = {side: active["trees"]["by_n"][side][-1] for side in ("random", "active")}
    headline.extend(
        Headline(
            name=f"boundary accuracy, {most} features, boosted trees, {side}",
            unit="%",
            ours=trees_at_most[side]["accuracy"] if trees_at_most[side]["n"] == most else None,
            paper=BOUNDARY_ACCURACY[most],
        )
        for side in ("random", "active")
    )
    results = {
        "dataset": dataset.name,
        "band_m": sizes["band_m"],
        "box_size_m": BOX_SIZE_M,
        "grid_label": body_size.GRID_LABEL,
        "n_boxes": n_boxes,
        "inside": inside,
        "outside": outside,
        "boxes": boxes_json,
        "by_n": rows,
        "paper": {str(k): v for k, v in BOUNDARY_ACCURACY.items()},
        # From the fewest to the most features, ours and the paper's (its two ends).
        "accuracy_change": rows[-1]["accuracy"] - rows[0]["accuracy"],
        "paper_change": BOUNDARY_ACCURACY[max(BOUNDARY_ACCURACY)]
        - BOUNDARY_ACCURACY[min(BOUNDARY_ACCURACY)],
        # Figure 15(a)'s background: body-size's grids (the same cached physics) and the body.
        "robot": to_dict(robot),
        "grids": {plane: outcomes_to_json(grids[plane]) for plane in PLANES},
        "active": active,
    }
    return ExperimentOutput(
        results=results,
        headline=headline,
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: Figure 15(b) and 15(a) into ``folder``, the body
    returned."""
    from afford._files import atomic_savefig

    folder = Path(folder)
    atomic_savefig(folder / "accuracy_vs_n.png", _accuracy_figure(results), dpi=120)
    atomic_savefig(folder / "setup.png", _setup_figure(results), dpi=120)
    return Rendered(markdown=_markdown(results["sizes"], results), figures=list(FIGURES))


def _markdown(sizes: dict[str, Any], results: dict[str, Any]) -> str:
    """The body of the report, from ``results``' numbers."""
    rows, boxes = results["by_n"], results["boxes"]
    table = [
        "| n | accuracy | balanced accuracy | majority baseline | top view | side view | "
        "predicted traversable, fails | predicted blocked, succeeds | 5-fold CV on the "
        "dataset |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        table.append(
            f"| {r['n']} | {percent(r['accuracy'])} | {percent(r['balanced_accuracy'])} | "
            f"{percent(r['baseline'])} | {percent(r['accuracy_top'])} | "
            f"{percent(r['accuracy_side'])} | {r['false_afforded']} | {r['false_blocked']} | "
            f"{percent(r['cv_accuracy'])} |"
        )
    planes = [
        f"- {p}: {b['n_boxes']} boxes, {b['inside']} fail in physics (inside), {b['outside']} "
        f"succeed (outside); the nearest grid position's outcome agrees with the box's own "
        f"physics for {percent(b['grid_side_agrees'])}."
        for p, b in boxes.items()
    ]
    first, final = rows[0], rows[-1]
    (fewest, at_fewest), (most, at_most) = _paper(results)[0], _paper(results)[-1]
    return "\n".join(
        [
            "## Set-up (Figure 15(a))",
            "",
            f"The actual collision boundary is read from `body-size`'s two grids "
            f"({100 * sizes['grid_step_m']:.0f} cm steps, the same cached physics): the "
            "midpoints between neighbouring positions of which one fails go-forward and the "
            f"other succeeds. {sizes['boxes_per_plane']} boxes per grid plane "
            f"({100 * results['box_size_m']:.0f} cm cubes as in Figure 6; top view at the "
            "chassis' mid-height, side view at y = 0) are placed at random positions, on or "
            "between the grid's positions, whose centre lies within "
            f"{100 * sizes['band_m']:.0f} cm of that boundary and whose box does not overlap "
            "the robot at the start; half are drawn where the nearest grid position fails, "
            "half where it succeeds. Each box's ground truth is go-forward in its own scene in "
            "the physics.",
            "",
            f"{results['n_boxes']} boxes: {results['inside']} inside the boundary (go-forward "
            f"fails), {results['outside']} "
            "outside (it succeeds).",
            "",
            *planes,
            "",
            "![set-up](setup.png)",
            "",
            "## Accuracy against the number of features (Figure 15(b))",
            "",
            f"The go-forward classifier (ReliefF top n, linear SVM, C = {sizes['C']:g}) trained "
            f"on all {sizes['episodes']} hanging episodes, tested on the boxes' scans. The "
            f"paper gives {percent(at_fewest)} at n = {fewest} and {percent(at_most)} at "
            f"n = {most}. The last column is the same "
            "setting's 5-fold cross-validated accuracy on the hanging dataset itself (most of "
            "its scenes are far from any boundary).",
            "",
            *table,
            "",
            f"From n = {first['n']} to n = {final['n']} the accuracy at the boundary changes by "
            f"{100 * results['accuracy_change']:+.1f} points ({percent(first['accuracy'])} to "
            f"{percent(final['accuracy'])}); the paper's by "
            f"{100 * results['paper_change']:+.0f} points. With n = {final['n']}, "
            f"{final['false_afforded']} of the {final['errors']} errors are boxes predicted "
            "traversable that block go-forward in the physics; the top view (boxes beside and "
            f"ahead at the chassis' height) scores {percent(final['accuracy_top'])}, the side "
            f"view (boxes ahead, over and under) {percent(final['accuracy_side'])}.",
            "",
            "![accuracy against n](accuracy_vs_n.png)",
            *active_boundary_markdown(results),
        ]
    )
