"""``body-size`` (paper 5.2.1, Figure 6): affordances relative to the body's size.

Explore the hanging sampler (0-12 boxes of 5-20 cm fixed in the 1 m^3 in front of the robot),
learn ReliefF + a linear SVM per behaviour with 160 features, and report the 5-fold
cross-validated accuracy (the paper: about 90 %). Then shift one hanging box over two planes
(:mod:`afford.experiments.hanging_grid`), and at each position set the go-forward prediction on
the scan of the scene beside the physics' outcome: their agreement over each grid, and the
critical points of the collision boundary (drive-under height, pass-through half-width,
go-forward depth), actual and predicted, beside the body dimension each scales with.

:func:`critical_points` is the part other experiments reuse (``bodies``: other robots, and one
body's model on another body's scans; ``boundary``: the grids' physics).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from afford.experiments.config import LearnedConfig
from afford.experiments.context import ExperimentContext
from afford.experiments.hanging_grid import (
    BOX_SIZE_M,
    CRITICAL_POINTS,
    GO_FORWARD,
    PLANES,
    body_dimension,
    critical_lines,
    draw_robot,
    grid_sweeps,
    grid_to_json,
    plane_arrays,
    summarise_lines,
)
from afford.experiments.paper import ACCURACY
from afford.experiments.registry import ExperimentOutput, Headline, Rendered
from afford.validation import PositiveFloat, frozen

__all__ = [
    "GRID_LABEL",
    "SIZES",
    "BodySizeConfig",
    "critical_points",
    "grid_figure",
    "render",
    "run",
]


@frozen
class BodySizeConfig(LearnedConfig):
    """The hanging dataset, its model (:class:`LearnedConfig`) and the grids' spacing.

    Attributes
    ----------
    step_m : float
        Spacing of the box positions on the grids (the paper: 3 cm).
    """

    step_m: PositiveFloat


#: The config per scale.
SIZES: dict[str, BodySizeConfig] = {
    "quick": BodySizeConfig(episodes=300, n_relevant=160, C=250.0, cv=5, step_m=0.08),
    "paper": BodySizeConfig(episodes=5000, n_relevant=160, C=250.0, cv=5, step_m=0.03),
}

#: The critical points' names in the report.
TITLES = {
    "drive_under_height": "drive-under height",
    "pass_through_half_width": "pass-through half-width",
    "go_forward_depth": "go-forward depth",
}

#: The sweeps' label of the default body's grids (shared with ``boundary``).
GRID_LABEL = "hanging-grid"
#: The report's figures: the accuracy bars and Figure 6.
FIGURES = ("accuracy.png", "figure6.png")


def critical_points(
    ctx: ExperimentContext, *, model: Any, robot: Any = None, label: str, step_m: float
) -> dict[str, Any]:
    """Figure 6's grids for ``robot``, ``model``'s go-forward predictions on their scans, and
    the critical points of the actual and the predicted collision boundary.

    Parameters
    ----------
    ctx : ExperimentContext
    model : AffordanceModel
        Predicts the seven behaviours (column 3, go-forward, is used); it may have been learned
        by another body.
    robot : RobotSpec, optional
        The body that meets the boxes (the default robot if omitted): the physics, the scans and
        the grids' extent are its own.
    label : str
        The sweeps' name prefix (cached sweeps are shared by callers with the same label, robot
        and step).
    step_m : float
        Spacing of the box positions, metres.

    Returns
    -------
    dict
        ``critical_points``: per point ``name``, ``actual_m`` and ``predicted_m`` (the median
        over the grid lines the physics' boundary crosses, see
        :func:`~afford.experiments.hanging_grid.critical_lines`), ``body_m`` and
        ``body_dimension``, ``actual_ratio``/``predicted_ratio`` (to ``body_m``),
        ``actual_all_m``/``predicted_all_m`` (the value that holds on every line),
        ``resolution_m``, ``n_lines``, ``n_predicted_undefined`` and ``lines``;
        ``grids``: ``{"top": ..., "side": ...}`` as
        :func:`~afford.experiments.hanging_grid.grid_to_json`; ``agreement`` per grid;
        ``robot``, ``label``, ``box_size_m``, ``step_m``.
    """
    from afford.config import to_dict
    from afford.sim.robot import RobotSpec

    body = robot if robot is not None else RobotSpec()
    grids = grid_sweeps(ctx, robot=robot, label=label, step_m=step_m)
    afforded: dict[str, np.ndarray] = {}
    json_grids: dict[str, Any] = {}
    for plane in PLANES:
        grid = grids[plane]
        features = grid.features
        margins = np.asarray(model.decision_function(features)).reshape(len(features), -1)
        predicted = np.asarray(model.predict(features)).reshape(len(features), -1)
        go = predicted[:, GO_FORWARD].astype(bool)
        cells = np.zeros(grid.placed.shape, dtype=bool)
        cells[grid.placed] = go
        afforded[plane] = cells
        json_grids[plane] = grid_to_json(grid, go, margins[:, GO_FORWARD])
    lines = critical_lines(grids, afforded)
    rows = []
    for name, _plane, dimension in CRITICAL_POINTS:
        actual, predicted = (
            summarise_lines(lines[name], "actual_m"),
            summarise_lines(lines[name], "predicted_m"),
        )
        size = body_dimension(body, name)
        known = actual["median"] is not None and predicted["median"] is not None
        difference = predicted["median"] - actual["median"] if known else None
        rows.append(
            {
                "name": name,
                "actual_m": actual["median"],
                "predicted_m": predicted["median"],
                "body_m": size,
                "body_dimension": dimension,
                "actual_ratio": None if actual["median"] is None else actual["median"] / size,
                "predicted_ratio": (
                    None if predicted["median"] is None else predicted["median"] / size
                ),
                "difference_m": difference,
                "difference_steps": None if difference is None else difference / float(step_m),
                "actual_all_m": actual["all"],
                "predicted_all_m": predicted["all"],
                "resolution_m": float(step_m),
                "n_lines": len(lines[name]),
                "n_predicted_undefined": predicted["n_undefined"],
                "lines": lines[name],
            }
        )
    return {
        "critical_points": rows,
        "grids": json_grids,
        "agreement": {plane: json_grids[plane]["agreement"] for plane in PLANES},
        "robot": to_dict(body),
        "label": label,
        "box_size_m": BOX_SIZE_M,
        "step_m": float(step_m),
    }


# -- Figure 6 ---------------------------------------------------------------------------------


def draw_plane(ax: Any, grid: dict[str, Any], robot: Any) -> None:
    """One panel of Figure 6 on ``ax``: predicted not-traversable positions grey, positions
    where go-forward fails in the physics dotted red, the actual collision boundary as a red
    line, the robot at its start (solid) and where the 0.70 m drive ends (dashed)."""
    from matplotlib.colors import ListedColormap

    from afford.behaviours import DRIVE_DISTANCE_M

    x, v, actual, predicted = plane_arrays(grid)
    step = float(grid["step_m"])
    x_edges = np.append(x - step / 2, x[-1] + step / 2)
    v_edges = np.append(v - step / 2, v[-1] + step / 2)
    cmap = ListedColormap(["0.6", "white"])
    # Blank (not simulated) positions: the box would overlap the robot at the start.
    ax.set_facecolor("#dfe6ee")
    ax.pcolormesh(
        x_edges,
        v_edges,
        np.ma.masked_invalid(predicted),
        cmap=cmap,
        vmin=0,
        vmax=1,
        edgecolors="0.85",
        linewidth=0.2,
    )
    rows, cols = np.nonzero(actual == 0)
    ax.plot(x[cols], v[rows], ".", color="tab:red", markersize=2.5, label="fails in physics")
    if np.nanmin(actual) < 0.5 < np.nanmax(actual):
        ax.contour(x, v, np.ma.masked_invalid(actual), levels=[0.5], colors="tab:red")
    plane = grid["plane"]
    draw_robot(ax, robot, plane)
    draw_robot(ax, robot, plane, dx=DRIVE_DISTANCE_M, linestyle="--", edgecolor="0.3")
    ax.set_aspect("equal")
    ax.set_xlim(x_edges[0], x_edges[-1])
    ax.set_ylim(min(v_edges[0], 0.0), v_edges[-1])
    ax.set_xlabel("x (m), forward")
    ax.set_ylabel("y (m), left" if plane == "top" else "z (m)")


def grid_figure(result: dict[str, Any], robot: Any = None, *, title: str = "") -> Any:
    """Figure 6 from :func:`critical_points`' result: (a) top view, (b) side view.

    Parameters
    ----------
    result : dict
        :func:`critical_points`' return value.
    robot : RobotSpec, optional
        The body of the grids (default robot if omitted).
    title : str

    Returns
    -------
    matplotlib.figure.Figure
        Two axes; positions are the box's centre, each cell one step wide.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from afford.sim.robot import RobotSpec

    robot = robot if robot is not None else RobotSpec()
    figure = Figure(figsize=(11, 7.8))
    grids = result["grids"]
    for k, plane in enumerate(PLANES):
        ax = figure.add_subplot(2, 1, k + 1)
        draw_plane(ax, grids[plane], robot)
        fixed = ", ".join(
            f"{key[0]} = {value:.3f} m" for key, value in grids[plane]["fixed"].items()
        )
        view = "top view" if plane == "top" else "side view"
        ax.set_title(
            f"({'ab'[k]}) {view}, box centre at {fixed}: agreement "
            f"{100 * (grids[plane]['agreement'] or 0):.1f} % of {grids[plane]['n_placed']}",
            fontsize=9,
        )
    handles = [
        Patch(facecolor="0.6", edgecolor="0.85", label="predicted not traversable"),
        Patch(facecolor="white", edgecolor="0.85", label="predicted traversable"),
        Patch(facecolor="#dfe6ee", label="not placed (overlaps the robot)"),
        Line2D([], [], marker=".", color="tab:red", linestyle="", label="fails in physics"),
        Line2D([], [], color="tab:red", label="actual collision boundary"),
        Line2D([], [], color="0.3", linestyle="--", label="robot after the 0.70 m drive"),
    ]
    figure.legend(handles=handles, loc="lower center", ncol=3, fontsize=8)
    figure.suptitle(
        title
        or f"go-forward with one hanging {100 * result['box_size_m']:.0f} cm box, "
        f"{100 * result['step_m']:.0f} cm steps (positions = box centres)",
        fontsize=10,
    )
    figure.tight_layout(rect=(0, 0.07, 1, 0.97))
    return figure


# -- the report -------------------------------------------------------------------------------


def _cm(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f} cm"


def _ratio(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def critical_markdown(rows: list[dict[str, Any]]) -> str:
    """A Markdown table of :func:`critical_points`' ``critical_points``."""
    lines = [
        "| critical point | actual | predicted | body dimension | actual / body | "
        "predicted / body | on every line: actual / predicted | lines |",
        "|---|---:|---:|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {TITLES[r['name']]} | {_cm(r['actual_m'])} | {_cm(r['predicted_m'])} "
            f"| {_cm(r['body_m'])} (`{r['body_dimension']}`) | {_ratio(r['actual_ratio'])} | "
            f"{_ratio(r['predicted_ratio'])} | {_cm(r['actual_all_m'])} / "
            f"{_cm(r['predicted_all_m'])} | {r['n_lines']} |"
        )
    return "\n".join(lines)


def agreement_markdown(grids: dict[str, Any]) -> str:
    """A Markdown table of each grid's agreement and errors."""
    lines = [
        "| grid | positions placed | fail in physics | predicted to fail | agreement | "
        "predicted traversable, fails | predicted blocked, succeeds |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for plane in PLANES:
        g = grids[plane]
        lines.append(
            f"| {plane} | {g['n_placed']} (of {g['n_positions']}) | {g['n_actual_fail']} | "
            f"{g['n_predicted_fail']} | {100 * (g['agreement'] or 0):.1f} % | "
            f"{g['false_afforded']} | {g['false_blocked']} |"
        )
    return "\n".join(lines)


def _differences(rows: list[dict[str, Any]]) -> str:
    """One sentence per critical point: predicted minus actual, from the numbers."""
    out = []
    for r in rows:
        name = TITLES[r["name"]]
        if r["actual_m"] is None or r["predicted_m"] is None:
            out.append(
                f"- {name}: not defined on the grid (actual {_cm(r['actual_m'])}, "
                f"predicted {_cm(r['predicted_m'])})."
            )
            continue
        diff = r["difference_m"]
        out.append(
            f"- {name}: predicted {_cm(abs(diff))} {'larger' if diff >= 0 else 'smaller'} than "
            f"the actual ({r['difference_steps']:+.1f} grid steps); actual = "
            f"{_ratio(r['actual_ratio'])} x, predicted = {_ratio(r['predicted_ratio'])} x the "
            "body dimension."
        )
    return "\n".join(out)


def setup_numbers(robot: Any, sizes: dict[str, Any]) -> dict[str, Any]:
    """The set-up's numbers that the report states (all recorded in ``results.json``)."""
    from afford.behaviours import DRIVE_DISTANCE_M
    from afford.config import to_dict
    from afford.experiments.hanging_grid import (
        BEYOND_DRIVE_M,
        BEYOND_SIDE_M,
        HEIGHT_FACTOR,
        START_MARGIN_M,
    )
    from afford.sim.samplers import resolve_params

    z = robot.ground_clearance_m + robot.body_height_m / 2
    return {
        "sampler_params": to_dict(resolve_params("hanging", None)),
        "box_size_m": BOX_SIZE_M,
        "box_yaw_deg": 0.0,
        "paper_step_m": 0.03,
        "step_m": sizes["step_m"],
        "drive_distance_m": DRIVE_DISTANCE_M,
        "top_box_z_m": z,
        "top_box_z_range_m": [z - BOX_SIZE_M / 2, z + BOX_SIZE_M / 2],
        "chassis_z_range_m": [
            robot.ground_clearance_m,
            robot.ground_clearance_m + robot.body_height_m,
        ],
        "side_y_m": 0.0,
        "height_factor": HEIGHT_FACTOR,
        "side_top_m": HEIGHT_FACTOR * robot.height_m,
        "beyond_drive_m": BEYOND_DRIVE_M,
        "beyond_side_m": BEYOND_SIDE_M,
        "start_margin_m": START_MARGIN_M,
    }


def _markdown(
    sizes: dict[str, Any], rows: list[dict[str, Any]], result: dict[str, Any], setup: dict
) -> str:
    """The body of the report."""
    from afford.experiments.clutter import accuracy_markdown

    p = setup["sampler_params"]
    lo, hi = setup["top_box_z_range_m"]
    c_lo, c_hi = setup["chassis_z_range_m"]
    return "\n".join(
        [
            "## Accuracy per behaviour",
            "",
            f"{sizes['cv']}-fold cross-validation on {sizes['episodes']} episodes of the hanging "
            f"sampler ({p['min_objects']}-{p['max_objects']} boxes with sides of "
            f"{_cm(p['side_range_m'][0])}-{_cm(p['side_range_m'][1])}, fixed in x "
            f"{p['x_range_m'][0]:g}..{p['x_range_m'][1]:g} m, y {p['y_range_m'][0]:g}.."
            f"{p['y_range_m'][1]:g} m, z {p['z_range_m'][0]:g}..{p['z_range_m'][1]:g} m), the "
            f"{sizes['n_relevant']} most relevant features (ReliefF) and C = {sizes['C']:g} for "
            f"every behaviour. The paper reports about {100 * ACCURACY['body-size']:.0f} %. Read "
            "the accuracy beside the balanced accuracy and the majority baseline.",
            "",
            accuracy_markdown(rows),
            "",
            "![accuracy per behaviour](accuracy.png)",
            "",
            "## Figure 6: one box shifted around the robot",
            "",
            f"One hanging cube with sides of {_cm(setup['box_size_m'])} (yaw "
            f"{setup['box_yaw_deg']:g} deg) is placed at every position of two grids with "
            f"{_cm(setup['step_m'])} steps (the paper: {_cm(setup['paper_step_m'])}); each "
            "position is one scene. Go-forward (turn by zero, then drive "
            f"{setup['drive_distance_m']:.2f} m) is run in the physics, and the model above "
            "predicts it from the scan of the same scene. (a) top view: the box centre at z = "
            f"{setup['top_box_z_m']:.4f} m, the chassis' mid-height (the box spans {lo:.4f} to "
            f"{hi:.4f} m, inside the chassis' {c_lo:.3f} to {c_hi:.3f} m); (b) side view: y = "
            f"{setup['side_y_m']:g}, the box's bottom from the floor to "
            f"{setup['height_factor']:g} x the robot's height ({setup['side_top_m']:.2f} m). x "
            f"runs from the body's rear to {setup['beyond_drive_m']:.2f} m past the end of the "
            f"drive; y out to the box's inner edge {setup['beyond_side_m']:.2f} m beyond the "
            "body's side. Positions where the box would overlap the robot's bounding box "
            f"({_cm(setup['start_margin_m'])} margin) at the start are not simulated (blank).",
            "",
            agreement_markdown(result["grids"]),
            "",
            "![Figure 6](figure6.png)",
            "",
            "## Critical points",
            "",
            "Read along the grid lines that the physics' collision boundary crosses (lines with "
            "at least one position where go-forward fails); the same lines are read for the "
            "prediction. Each point is the median over those lines (the value that holds on "
            "every line, their maximum, beside it), to one grid step. A line on which go-forward "
            "is afforded at every position (only possible for the prediction) counts as its "
            "innermost position: the boundary is predicted to lie at or inside it.",
            "",
            "- **drive-under height**: per column (x) of the side grid, the lowest box bottom "
            "from which go-forward succeeds at every higher position; it scales with the "
            "robot's height (top of the scanner housing).",
            "- **pass-through half-width**: per column (x) of the top grid and side (left, "
            "right), the smallest |y| of the box's inner edge from which go-forward succeeds at "
            "every position farther out; it scales with half the robot's overall width.",
            "- **go-forward depth**: per row (box bottom) of the side grid, the x of the box's "
            "near face at the farthest position where go-forward fails; it scales with the drive "
            "distance plus the robot's half-length (its nose at the end of the drive).",
            "",
            critical_markdown(result["critical_points"]),
            "",
            _differences(result["critical_points"]),
        ]
    )


def run(ctx: ExperimentContext) -> ExperimentOutput:
    """Explore, learn with cross-validation, sweep the two grids: every number of the report
    (the grids' outcomes and predictions for Figure 6 too) in the results."""
    from afford.experiments.clutter import learn_sampler
    from afford.sim.robot import RobotSpec

    sizes = ctx.sizes
    dataset, learned, rows = learn_sampler(ctx, "hanging")
    result = critical_points(ctx, model=learned.model, label=GRID_LABEL, step_m=sizes["step_m"])
    setup = setup_numbers(RobotSpec(), sizes)
    top, side = result["grids"]["top"], result["grids"]["side"]
    mean = learned.mean
    headline = [
        Headline(
            name="mean accuracy", unit="%", ours=mean["accuracy"], paper=ACCURACY["body-size"]
        ),
        Headline(name="mean balanced accuracy", unit="%", ours=mean["balanced_accuracy"]),
        Headline(name="mean majority baseline", unit="%", ours=mean["baseline"]),
        Headline(name="top-view grid agreement", unit="%", ours=top["agreement"]),
        Headline(name="side-view grid agreement", unit="%", ours=side["agreement"]),
    ]
    for r in result["critical_points"]:
        name = TITLES[r["name"]]
        headline.append(Headline(name=f"{name}, actual", unit="m", ours=r["actual_m"]))
        headline.append(Headline(name=f"{name}, predicted", unit="m", ours=r["predicted_m"]))
    return ExperimentOutput(
        results={
            "dataset": dataset.name,
            "accuracy": rows,
            "mean": mean,
            "setup": setup,
            **result,
        },
        headline=headline,
    )


def render(results: dict[str, Any], folder: Path) -> Rendered:
    """The report from ``results.json`` alone: the accuracy bars and Figure 6 into ``folder``
    (the grids' body rebuilt from the recorded ``robot``), the body returned."""
    from afford._files import atomic_savefig
    from afford.config import from_dict
    from afford.experiments.figures import save_accuracy_figure
    from afford.sim.robot import RobotSpec

    folder = Path(folder)
    sizes, rows = results["sizes"], results["accuracy"]
    save_accuracy_figure(
        rows,
        folder / "accuracy.png",
        title=f"body-size: {sizes['cv']}-fold cross-validation on {sizes['episodes']} "
        "hanging-box episodes",
    )
    robot = from_dict(RobotSpec, results["robot"], where="robot")
    atomic_savefig(folder / "figure6.png", grid_figure(results, robot), dpi=120)
    return Rendered(
        markdown=_markdown(sizes, rows, results, results["setup"]), figures=list(FIGURES)
    )
