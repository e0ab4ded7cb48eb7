"""Pictures of scenes: the top view (a room's walls, the robot at its start pose), the seven
behaviours' paths coloured by outcome, and navigation paths coloured by event.

Drawn with matplotlib's object API on a given ``Axes`` or a new ``Figure`` (never pyplot, never
a change of the process's backend), saved atomically with :func:`afford._files.atomic_savefig`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib import patches
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from afford._files import atomic_savefig, check_writable
from afford.behaviours import BEHAVIOUR_ANGLES_DEG, DRIVE_DISTANCE_M
from afford.sim.footprint import footprint_corners, rotate
from afford.sim.room import ROBOT_FOOTPRINT_M, Start
from afford.sim.scene import Box, Cylinder, Gap, HangingBox, Ramp, Scene, SceneObject, Sphere

if TYPE_CHECKING:
    from afford.sim.episode import EpisodeResult

__all__ = [
    "FILL",
    "ROBOT_FOOTPRINT_M",
    "WALL_COLOUR",
    "draw_top_view",
    "draw_path",
    "top_view",
    "save_top_view",
    "outcome_view",
    "save_outcome_view",
]

#: Fill colour of each object kind.
FILL = {
    "box": "#8c6d4f",
    "sphere": "#4f7cac",
    "cylinder": "#7a5c99",
    "ramp": "#b8a040",
    "gap": "#303030",
    "hanging_box": "#c06060",
    "table": "#9c7a54",
    "chair": "#6a8f5a",
}
#: Fill colour of a room's walls.
WALL_COLOUR = "#4a4a4a"
SUCCESS_COLOUR, FAILURE_COLOUR, UNKNOWN_COLOUR = "#2e9e44", "#d62728", "0.5"
MARGIN_M = 0.15


def _plot_bounds(
    scene: Scene, robot_footprint: tuple[float, float], trajectories: Any
) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)`` holding the robot, the behaviour ends, objects and paths; in a
    room, its walls and the paths."""
    if scene.room is not None:
        x0, x1, y0, y1 = scene.room.outer_bounds()
        for path in trajectories or ():
            for x, y in np.asarray(path, dtype=float).reshape(-1, 2):
                x0, x1, y0, y1 = min(x0, x), max(x1, x), min(y0, y), max(y1, y)
        return x0 - MARGIN_M, x1 + MARGIN_M, y0 - MARGIN_M, y1 + MARGIN_M
    xs = [-robot_footprint[0] / 2, robot_footprint[0] / 2]
    ys = [-robot_footprint[1] / 2, robot_footprint[1] / 2]
    for a in BEHAVIOUR_ANGLES_DEG:
        xs.append(DRIVE_DISTANCE_M * math.cos(math.radians(a)))
        ys.append(DRIVE_DISTANCE_M * math.sin(math.radians(a)))
    for obj in scene.objects:
        if isinstance(obj, Gap):
            xs.append(obj.center[0])
            ys.append(obj.center[1])
            continue
        for x, y in footprint_corners(obj):
            xs.append(x)
            ys.append(y)
    for path in trajectories or ():
        for x, y in path:
            xs.append(float(x))
            ys.append(float(y))
    return min(xs) - MARGIN_M, max(xs) + MARGIN_M, min(ys) - MARGIN_M, max(ys) + MARGIN_M


def _rect(cx: float, cy: float, sx: float, sy: float, yaw: float, **style: Any) -> Any:
    """A rectangle centred on ``(cx, cy)``: anchored at its lower-left corner, rotated by yaw."""
    dx, dy = rotate(-sx / 2, -sy / 2, yaw)
    return patches.Rectangle((cx + dx, cy + dy), sx, sy, angle=yaw, **style)


def _draw_object(ax: Axes, obj: SceneObject, span: float) -> None:
    """One object's footprint (a gap as a band ``span`` metres long)."""
    colour = FILL[obj.kind]
    cx, cy = obj.center[0], obj.center[1]
    # The look of a solid object seen from above; some kinds change a detail of it.
    solid = {"facecolor": colour, "edgecolor": "black", "lw": 0.6, "alpha": 0.85, "zorder": 2}
    if isinstance(obj, Gap):
        # A band across the whole plot: a very long rectangle along the trench line.
        band = {**solid, "alpha": 0.35, "edgecolor": colour, "lw": 0.8, "zorder": 1}
        ax.add_patch(_rect(cx, cy, obj.width, span, obj.yaw_deg, **band))
    elif isinstance(obj, Box):
        ax.add_patch(_rect(cx, cy, obj.size[0], obj.size[1], obj.yaw_deg, **solid))
    elif isinstance(obj, HangingBox):
        hatched = {"facecolor": "none", "edgecolor": colour, "hatch": "////", "lw": 0.8}
        ax.add_patch(_rect(cx, cy, obj.size[0], obj.size[1], obj.yaw_deg, **hatched, zorder=3))
        label = {"fontsize": 5, "ha": "center", "va": "center", "color": colour, "zorder": 6}
        ax.annotate(f"z={obj.center[2]:.2f}", (cx, cy), **label)
    elif isinstance(obj, Sphere):
        ax.add_patch(patches.Circle((cx, cy), obj.radius, **solid))
    elif isinstance(obj, Cylinder):
        if obj.lying:
            style = {**solid, "alpha": 0.6}
            ax.add_patch(_rect(cx, cy, obj.length, 2 * obj.radius, obj.axis_yaw_deg, **style))
        else:
            ax.add_patch(patches.Circle((cx, cy), obj.radius, **{**solid, "lw": 1.2}))
    elif isinstance(obj, Ramp):
        style = {**solid, "alpha": 0.5}
        ax.add_patch(_rect(cx, cy, obj.length, obj.width, obj.yaw_deg, **style))
        ux, uy = rotate(obj.length * 0.35, 0.0, obj.yaw_deg)
        arrow = {"arrowstyle": "->", "color": "black", "lw": 1.0}
        ax.annotate(
            "", xy=(cx + ux, cy + uy), xytext=(cx - ux, cy - uy), zorder=3, arrowprops=arrow
        )
        label = {"fontsize": 6, "ha": "center", "va": "bottom", "zorder": 6}
        ax.annotate(f"{obj.slope_deg:.0f}°", (cx, cy), **label)
    else:  # Table, Chair: their parts, tops faint so legs show through
        for part in obj.parts():
            top = part.name in ("top", "seat")
            ax.add_patch(
                _rect(
                    part.center[0],
                    part.center[1],
                    part.size[0],
                    part.size[1],
                    part.yaw_deg,
                    facecolor=colour,
                    edgecolor="black",
                    lw=0.4,
                    alpha=0.25 if top else 0.9,
                    zorder=2 if top else 3,
                )
            )


def _draw_walls(ax: Axes, scene: Scene) -> None:
    """A room's four walls, solid."""
    if scene.room is None:
        return
    style = {"facecolor": WALL_COLOUR, "edgecolor": "black", "lw": 0.4, "zorder": 2}
    for wall in scene.room.walls():
        ax.add_patch(
            _rect(wall.center[0], wall.center[1], wall.size[0], wall.size[1], 0.0, **style)
        )


def _draw_robot(ax: Axes, robot_footprint: tuple[float, float], start: Start | None) -> None:
    """The robot at ``start`` (None: the origin facing +x) with its heading, and the seven
    behaviour directions."""
    length, width = robot_footprint
    body = {"facecolor": "#dddddd", "edgecolor": "black", "lw": 1.0, "zorder": 4}
    x, y, yaw = (0.0, 0.0, 0.0) if start is None else (start.x, start.y, start.yaw_deg)
    if start is None:  # as it always was drawn, so that old pictures stay the same
        ax.add_patch(patches.Rectangle((-length / 2, -width / 2), length, width, **body))
    else:
        ax.add_patch(_rect(x, y, length, width, yaw, **body))
    heading = {"arrowstyle": "->", "color": "black", "lw": 1.2}
    hx, hy = rotate(length / 2, 0.0, yaw)
    ax.annotate("", xy=(x + hx, y + hy), xytext=(x, y), zorder=5, arrowprops=heading)
    label = {"fontsize": 6, "ha": "center", "va": "center", "color": "0.3", "zorder": 6}
    for i, angle in enumerate(BEHAVIOUR_ANGLES_DEG):
        ex, ey = rotate(DRIVE_DISTANCE_M, 0.0, angle + yaw)
        ax.plot([x, x + ex], [y, y + ey], ls=":", color="0.45", lw=0.8, zorder=4)
        ax.annotate(str(i), (x + ex * 1.06, y + ey * 1.06), **label)


def draw_top_view(
    ax: Axes,
    scene: Scene,
    *,
    robot_footprint: tuple[float, float] = ROBOT_FOOTPRINT_M,
    trajectories: Sequence[Any] | None = None,
    outcomes: Sequence[bool] | None = None,
) -> Axes:
    """Draw a scene from above on a matplotlib ``Axes`` (x to the right, y up the page).

    Every object's footprint is drawn (hanging boxes hatched, gaps as shaded bands across the
    plotted area, ramps with an arrow uphill, tables and chairs by their parts), a room's
    walls (then the room sets the plotted area), the robot at the scene's start pose (by
    default the origin facing +x), the seven behaviour directions from there (rotate
    ``(i - 3) * 20`` deg, then 0.7 m forward; positive = left), and optional trajectories.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    scene : Scene
        What to draw.
    robot_footprint : tuple of 2 float
        The robot's (length, width) in metres, centred on its body centre.
    trajectories : sequence of (T, 2) arrays, optional
        Body-centre paths (x, y) in metres, e.g. one per behaviour.
    outcomes : sequence of bool, optional
        One per trajectory: green for success, red for failure (grey when absent).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``.
    """
    x0, x1, y0, y1 = _plot_bounds(scene, robot_footprint, trajectories)
    span = 2.0 * (abs(x0) + abs(x1) + abs(y0) + abs(y1)) + 10.0
    _draw_walls(ax, scene)
    for obj in scene.objects:
        _draw_object(ax, obj, span)
    _draw_robot(ax, robot_footprint, scene.start)
    for k, path in enumerate(trajectories or ()):
        xy = np.asarray(path, dtype=float).reshape(-1, 2)
        if outcomes is None or k >= len(outcomes):
            colour = UNKNOWN_COLOUR
        else:
            colour = SUCCESS_COLOUR if bool(outcomes[k]) else FAILURE_COLOUR
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.4, zorder=5)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, forward)")
    ax.set_ylabel("y (m, left)")
    ax.set_title(scene.name or (scene.sampler or "scene"), fontsize=8)
    ax.grid(True, lw=0.3, alpha=0.5)
    return ax


def draw_path(
    ax: Axes,
    xy: Any,
    *,
    events: Sequence[str] | None = None,
    colors: Mapping[str, Any] | None = None,
    color: Any = "black",
    lw: float = 1.4,
    legend: bool = False,
) -> LineCollection:
    """Draw a path on a top view, each segment coloured by its event.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        A top view (:func:`draw_top_view`), or any axes in metres.
    xy : array-like, shape (T, 2)
        The path's points (x, y), metres, in order.
    events : sequence of str, length T - 1, optional
        What happened along each segment ``xy[k] -> xy[k + 1]`` (e.g. ``"success"``,
        ``"collision"``). None: every segment in ``color``.
    colors : mapping of str to colour, optional
        The colour of each event; an event not in it is drawn in ``color``.
    color : colour
        Colour of segments without an event colour.
    lw : float
        Line width, points.
    legend : bool
        Add a legend entry per event (in order of first appearance).

    Returns
    -------
    matplotlib.collections.LineCollection
        The segments, in order (one per segment, ``T - 1`` of them).

    Raises
    ------
    ValueError
        If ``xy`` is not (T, 2) or ``events`` is not one per segment.
    """
    points = np.asarray(xy, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"xy must have shape (T, 2), got {points.shape}")
    n_segments = max(len(points) - 1, 0)
    if events is not None and len(events) != n_segments:
        raise ValueError(f"events must be one per segment ({n_segments}), got {len(events)}")
    colors = colors or {}
    labels = list(events) if events is not None else [None] * n_segments
    segment_colours = [colors.get(label, color) if label else color for label in labels]
    segments = np.stack([points[:-1], points[1:]], axis=1) if n_segments else np.zeros((0, 2, 2))
    lines = LineCollection(segments, colors=segment_colours or [color], linewidths=lw, zorder=7)
    ax.add_collection(lines)
    if len(points):
        ax.plot(*points[0], marker="o", color=color, ms=4, zorder=8)
    if legend and events is not None:
        seen = dict.fromkeys(labels)
        handles = [
            Line2D([], [], color=colors.get(label, color), lw=lw, label=label) for label in seen
        ]
        ax.legend(handles=handles, loc="upper right", fontsize="x-small", framealpha=0.7)
    return lines


def top_view(scene: Scene, *, figsize: tuple[float, float] = (6, 5), **kw: Any) -> Figure:
    """A figure of :func:`draw_top_view` (an Agg canvas; not registered with pyplot).

    ``**kw`` goes to :func:`draw_top_view` (``trajectories``, ``outcomes``, ``robot_footprint``).
    """
    figure = Figure(figsize=figsize)
    FigureCanvasAgg(figure)
    draw_top_view(figure.add_subplot(), scene, **kw)
    figure.tight_layout()
    return figure


def save_top_view(
    scene: Scene, path: str | os.PathLike, *, overwrite: bool = False, dpi: int = 150, **kw: Any
) -> Path:
    """Write :func:`top_view` of ``scene`` to ``path`` atomically (format from the suffix).

    Parameters
    ----------
    overwrite : bool
        Replace an existing file.
    dpi : int
        Resolution.
    **kw
        Passed to :func:`draw_top_view` (``trajectories``, ``outcomes``, ``robot_footprint``).

    Raises
    ------
    InputError
        If ``path`` exists and ``overwrite`` is false, or its folder does not exist.
    """
    path = check_writable(path, overwrite=overwrite, field="path")
    return atomic_savefig(path, top_view(scene, **kw), dpi=dpi)


def outcome_view(scene: Scene, result: EpisodeResult) -> Figure:
    """The scene from above with each behaviour's path, green if it succeeded, red if not.

    Parameters
    ----------
    scene : Scene
    result : afford.sim.episode.EpisodeResult
        Its ``behaviours`` give the trajectories ((T, >= 2) arrays, x and y first) and outcomes.
    """
    trajectories = [np.asarray(b.trajectory)[:, :2] for b in result.behaviours]
    outcomes = [bool(b.success) for b in result.behaviours]
    figure = top_view(scene, figsize=(6.5, 6.0), trajectories=trajectories, outcomes=outcomes)
    n_ok = sum(outcomes)
    figure.axes[0].set_title(
        f"{n_ok} of {len(outcomes)} behaviours succeeded (green) / failed (red)"
    )
    figure.tight_layout()
    return figure


def save_outcome_view(scene: Scene, result: EpisodeResult, path: str | os.PathLike) -> Path:
    """Write :func:`outcome_view` to ``path`` atomically (130 dpi; replaces an existing file)."""
    return atomic_savefig(path, outcome_view(scene, result), dpi=130)
