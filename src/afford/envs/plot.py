"""Pictures of navigation runs: the room from above with the path coloured by events (paper
Figures 11 and 12), and the range images of marked situations with the afforded behaviours
drawn on them (Figure 13).

Matplotlib's object API only (an Agg canvas per figure; never pyplot, never a change of the
process's backend).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from afford.behaviours import BEHAVIOUR_ANGLES_DEG
from afford.geometry import ScannerSpec, angles_deg

__all__ = [
    "EVENT_COLOURS",
    "curve_figure",
    "draw_run",
    "figure_rgb",
    "path_figure",
    "run_figure",
    "runs_figure",
    "situations_figure",
]

#: Colour of a step's path by what happened.
EVENT_COLOURS = {
    "behaviour": "#2e9e44",  # one of the seven, succeeded
    "heading": "#1f77b4",  # a heading between two behaviours (cautious), succeeded
    "recovery": "0.55",  # nothing afforded: turned in place
    "collision": "#d62728",  # the motion failed in physics
    "pushed": "#ff7f0e",  # a free object pushed out of the way
}


def figure_rgb(figure: Figure) -> np.ndarray:
    """The figure's pixels, (H, W, 3) uint8."""
    canvas = figure.canvas if isinstance(figure.canvas, FigureCanvasAgg) else None
    canvas = canvas or FigureCanvasAgg(figure)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _scene_axes(scene: Any, robot: Any, figsize: tuple[float, float]) -> tuple[Figure, Any]:
    from afford.sim.plot import draw_top_view

    figure = Figure(figsize=figsize)
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    footprint = robot.footprint_m if robot is not None else None
    kw = {} if footprint is None else {"robot_footprint": tuple(footprint)}
    draw_top_view(ax, scene, **kw)
    return figure, ax


def path_figure(
    scene: Any, paths: Sequence[np.ndarray], *, robot: Any = None, figsize=(6.0, 5.0)
) -> Figure:
    """The room from above with the body path so far (``paths``: (T, >= 2) arrays)."""
    figure, ax = _scene_axes(scene, robot, figsize)
    for path in paths:
        xy = np.asarray(path, dtype=float).reshape(len(path), -1)[:, :2]
        ax.plot(xy[:, 0], xy[:, 1], color="black", lw=1.2, zorder=7)
    figure.tight_layout()
    return figure


def draw_run(ax: Any, run: Any, *, marks: Sequence[int] = ()) -> None:
    """Draw a run's path on a top view: each step coloured by its event, collisions as red
    crosses where they stopped, pushed objects ringed, and the ``marks`` (step indices)
    numbered 1, 2, ... at the step's start."""
    for record in run.steps:
        xy = np.asarray(record.trajectory, dtype=float).reshape(-1, 3)[:, :2]
        if not record.success:
            colour = EVENT_COLOURS["collision"]
        else:
            colour = EVENT_COLOURS[record.kind]
        if len(xy):
            ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.4, zorder=7)
        if not record.success:
            end = record.end_pose
            ax.plot(end[0], end[1], marker="x", color=colour, ms=6, mew=1.6, zorder=8)
        elif record.kind == "recovery":
            start = record.start_pose
            ax.plot(start[0], start[1], marker="o", mfc="none", color=colour, ms=5, zorder=8)
    for name, start in run.initial_objects.items():
        end = run.final_objects.get(name)
        if end is None or np.hypot(*(np.asarray(end)[:2] - np.asarray(start)[:2])) <= 0.10:
            continue
        ax.annotate(
            "",
            xy=(end[0], end[1]),
            xytext=(start[0], start[1]),
            arrowprops={"arrowstyle": "->", "color": EVENT_COLOURS["pushed"], "lw": 1.4},
            zorder=8,
        )
    for number, step in enumerate(marks, start=1):
        pose = run.steps[step].start_pose
        ax.annotate(
            f"({number})",
            (pose[0], pose[1]),
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=8,
            weight="bold",
            zorder=9,
        )
    handles = [
        Line2D([], [], color=EVENT_COLOURS["behaviour"], label="behaviour"),
        Line2D([], [], color=EVENT_COLOURS["heading"], label="heading between two"),
        Line2D([], [], color=EVENT_COLOURS["collision"], marker="x", label="failed (collision)"),
        Line2D(
            [], [], color=EVENT_COLOURS["recovery"], marker="o", ls="", label="nothing afforded"
        ),
        Line2D([], [], color=EVENT_COLOURS["pushed"], label="object pushed"),
    ]
    goal = getattr(run, "goal", None)
    if goal is not None:
        reached = bool(getattr(run, "goal_reached", False))
        label = "goal (reached)" if reached else "goal (not reached)"
        ax.plot(*goal, marker="*", ms=14, color="gold", mec="black", ls="", zorder=10)
        handles.append(
            Line2D([], [], marker="*", ms=10, color="gold", mec="black", ls="", label=label)
        )
    ax.legend(handles=handles, loc="upper right", fontsize="x-small", framealpha=0.7)


def run_figure(
    run: Any, *, robot: Any = None, marks: Sequence[int] = (), title: str | None = None
) -> Figure:
    """Figure 11/12: the room from above with the run drawn by :func:`draw_run`."""
    figure, ax = _scene_axes(run.scene, robot, (7.0, 6.0))
    draw_run(ax, run, marks=marks)
    ax.set_title(title or f"{run.controller}, seed {run.seed}: {len(run.steps)} steps", fontsize=9)
    figure.tight_layout()
    return figure


def runs_figure(
    runs: Sequence[Any], *, titles: Sequence[str], robot: Any = None, panel_in: float = 4.2
) -> Figure:
    """Several runs side by side, each in its room from above (e.g. the controllers driving to
    one goal in the same room)."""
    from afford.sim.plot import draw_top_view

    figure = Figure(figsize=(panel_in * len(runs), panel_in * 0.9))
    FigureCanvasAgg(figure)
    footprint = robot.footprint_m if robot is not None else None
    kw = {} if footprint is None else {"robot_footprint": tuple(footprint)}
    for k, (run, title) in enumerate(zip(runs, titles, strict=True)):
        ax = figure.add_subplot(1, len(runs), k + 1)
        draw_top_view(ax, run.scene, **kw)
        draw_run(ax, run)
        ax.set_title(title, fontsize=9)
        if k:
            legend = ax.get_legend()
            if legend is not None:
                legend.remove()
    figure.tight_layout()
    return figure


def curve_figure(summaries: Any, *, labels: Sequence[str] | None = None) -> Figure:
    """Failed moves per 100 m over a run, window by window (``summary["failure_curve"]``), for
    one summary or several drawn together (e.g. with and without learning while driving)."""
    runs = [summaries] if isinstance(summaries, dict) else list(summaries)
    labels = labels or [s.get("config", {}).get("controller", "run") for s in runs]
    figure = Figure(figsize=(6.0, 3.4))
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    for summary, label in zip(runs, labels, strict=True):
        curve = summary["failure_curve"]
        ends = [w["last_step"] + 1 for w in curve if w["move_failures_per_100m"] is not None]
        rates = [
            w["move_failures_per_100m"] for w in curve if w["move_failures_per_100m"] is not None
        ]
        ax.plot(ends, rates, marker="o", label=label)
    ax.set_xlabel("steps (end of each window)")
    ax.set_ylabel("failed moves per 100 m")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    figure.tight_layout()
    return figure


def _behaviour_columns(scanner: ScannerSpec) -> list[int]:
    """The image column looking along each behaviour's heading (alpha = 90 + heading)."""
    alpha, _ = angles_deg(scanner)
    return [int(np.argmin(np.abs(alpha - (90.0 + a)))) for a in BEHAVIOUR_ANGLES_DEG]


def situations_figure(
    images: Sequence[np.ndarray],
    afforded: Sequence[Sequence[bool] | None],
    chosen: Sequence[float | None],
    *,
    titles: Sequence[str] | None = None,
    scanner: ScannerSpec | None = None,
) -> Figure:
    """Figure 13: range images of marked situations, each behaviour's heading drawn on it as an
    arrow (green afforded, red not), the heading taken in black.

    Parameters
    ----------
    images : sequence of (360, 360) arrays
        The scans (m).
    afforded : sequence of 7 bools (or None)
        What was perceived as afforded in each.
    chosen : sequence of float or None
        The heading taken (deg, positive left), None for a turn in place.
    """
    from afford.perception.plot import draw_range_image

    scanner = scanner or ScannerSpec()
    n = len(images)
    cols = min(3, max(1, n))
    rows = (n + cols - 1) // cols
    figure = Figure(figsize=(3.6 * cols, 3.4 * rows))
    FigureCanvasAgg(figure)
    alpha, _ = angles_deg(scanner)
    columns = _behaviour_columns(scanner)
    height = images[0].shape[0] if n else 0
    for k, image in enumerate(images):
        ax = figure.add_subplot(rows, cols, k + 1)
        draw_range_image(ax, image, scanner)
        flags = afforded[k]
        for i, column in enumerate(columns):
            # A behaviour the sensor could not judge (None: a partial field of view) is grey.
            ok = None if flags is None or flags[i] is None else bool(flags[i])
            colour = "0.6" if ok is None else ("#2e9e44" if ok else "#d62728")
            ax.annotate(
                "",
                xy=(column, height * 0.62),
                xytext=(column, height * 0.95),
                arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 2.0},
            )
        if chosen[k] is not None:
            column = int(np.argmin(np.abs(alpha - (90.0 + float(chosen[k])))))
            ax.axvline(column, color="black", lw=1.0, ls="--")
        ax.set_title(titles[k] if titles else f"({k + 1})", fontsize=8)
        ax.set_xlabel("")
        ax.set_ylabel("")
    figure.tight_layout()
    return figure
