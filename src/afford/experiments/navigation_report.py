"""The ``navigation`` experiment's report from its results: the tables as Markdown and Figures
11-13 (and the ball passage) redrawn from the runs they show, kept apart from the computing in
:mod:`afford.experiments.navigation`.

The figures draw whole runs: every control tick of room 0's aggressive and cautious runs and of
the three ball-passage runs (some 57 000 ticks a seed at paper scale), and the scans of the
cautious run's marked situations (six 360 x 360 range images). That is megabytes, too much for
``results.json``, so it lies beside it in the report folder, in :data:`DRAWN_FILE` (an npz, see
:func:`drawn_data`); ``results["drawn"]`` holds what is small (each drawn run's scene, marks,
pushable objects and goal) and ``results["data_files"]`` names the file. :func:`report` reads
both and nothing else: a report re-renders from its ``results.json`` and its
:data:`DRAWN_FILE`.
"""

from __future__ import annotations

import dataclasses
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["DRAWN_FILE", "ROOM_RUNS", "drawn_data", "figure_names", "report", "save_drawn"]

#: The file beside ``results.json`` that holds the drawn runs' steps and the situations' scans.
DRAWN_FILE = "drawn_runs.npz"

#: Per step of a drawn run, the arrays kept (``<run>_<name>`` in :data:`DRAWN_FILE`).
_STEP_ARRAYS = ("ticks", "start_pose", "end_pose", "success", "kind", "reason", "rotate_deg")

#: The drawn runs: room 0 by the aggressive and the cautious controller (Figures 11, 12), and
#: the ball passage by each goal controller (``passage-<controller>``).
ROOM_RUNS = (("aggressive", "Figure 11"), ("cautious", "Figure 12"))


@dataclasses.dataclass(frozen=True, kw_only=True)
class _Step:
    """What :func:`afford.envs.plot.draw_run` reads of a step."""

    trajectory: np.ndarray
    start_pose: np.ndarray
    end_pose: np.ndarray
    success: bool
    kind: str


@dataclasses.dataclass(frozen=True, kw_only=True)
class _Run:
    """What :func:`afford.envs.plot.run_figure` and ``runs_figure`` read of a run."""

    scene: Any
    controller: str
    seed: int
    steps: tuple[_Step, ...]
    initial_objects: dict[str, list[float]]
    final_objects: dict[str, list[float]]
    goal: tuple[float, float] | None
    goal_reached: bool


def drawn_data(
    runs: Mapping[str, Any], *, situations: str = "cautious"
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The drawn runs as ``results["drawn"]`` and the arrays of :data:`DRAWN_FILE`.

    Parameters
    ----------
    runs : mapping of str to afford.envs.rollout.NavigationRun
        By name (``aggressive``, ``cautious``, ``passage-<controller>``); room runs keep the
        scans of their marked situations (``NavigationRun.images``).
    situations : str
        The run whose marked situations' scans Figure 13 shows.

    Returns
    -------
    drawn : dict
        Per run ``scene`` (its dict), ``controller``, ``seed``, ``steps``, ``marks`` (the steps
        whose scans were kept), ``initial_objects`` / ``final_objects`` (x, y, z of the pushable
        ones), ``goal``, ``goal_reached``; and ``situations``, the run Figure 13 shows.
    arrays : dict of str to ndarray
        Per run ``<name>_trajectory`` (every tick's x, y, yaw, all steps one after another),
        ``<name>_ticks`` (ticks per step), ``_start_pose`` / ``_end_pose`` (n, 6),
        ``_success``, ``_kind``, ``_reason``, ``_rotate_deg``, ``_considered`` (n, 7); and
        ``situations`` (the marked scans, float32, in step order).
    """
    drawn: dict[str, Any] = {"situations": situations, "runs": {}}
    arrays: dict[str, np.ndarray] = {}
    for name, run in runs.items():
        steps = run.steps
        drawn["runs"][name] = {
            "scene": run.scene.to_dict(),
            "controller": run.controller,
            "seed": run.seed,
            "steps": len(steps),
            "marks": sorted(run.images),
            "initial_objects": {k: np.asarray(v).tolist() for k, v in run.initial_objects.items()},
            "final_objects": {k: np.asarray(v).tolist() for k, v in run.final_objects.items()},
            "goal": None if run.goal is None else list(run.goal),
            "goal_reached": bool(run.goal_reached),
        }
        trajectories = [np.asarray(s.trajectory, dtype=float).reshape(-1, 3) for s in steps]
        arrays[f"{name}_trajectory"] = np.concatenate(trajectories or [np.zeros((0, 3))])
        arrays[f"{name}_ticks"] = np.array([len(t) for t in trajectories], dtype=np.int64)
        arrays[f"{name}_start_pose"] = np.array([s.start_pose for s in steps], float).reshape(-1, 6)
        arrays[f"{name}_end_pose"] = np.array([s.end_pose for s in steps], float).reshape(-1, 6)
        arrays[f"{name}_success"] = np.array([s.success for s in steps], dtype=bool)
        arrays[f"{name}_kind"] = np.array([s.kind for s in steps], dtype=str)
        arrays[f"{name}_reason"] = np.array([s.reason for s in steps], dtype=str)
        arrays[f"{name}_rotate_deg"] = np.array([s.rotate_deg for s in steps], dtype=float)
        arrays[f"{name}_considered"] = np.array([s.considered for s in steps], bool).reshape(-1, 7)
    marked = runs[situations].images
    scans = [np.asarray(marked[k], dtype=np.float32) for k in sorted(marked)]
    arrays["situations"] = np.stack(scans) if scans else np.zeros((0, 0, 0), np.float32)
    return drawn, arrays


def save_drawn(folder: Path, arrays: Mapping[str, np.ndarray]) -> Path:
    """Write :func:`drawn_data`'s arrays to ``folder / DRAWN_FILE`` atomically (compressed)."""
    from afford._files import atomic_write_bytes

    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return atomic_write_bytes(Path(folder) / DRAWN_FILE, buffer.getvalue())


def _load_drawn(folder: Path) -> dict[str, np.ndarray]:
    from afford.errors import InputError

    path = Path(folder) / DRAWN_FILE
    try:
        with np.load(path, allow_pickle=False) as stored:
            return {k: stored[k] for k in stored.files}
    except (OSError, ValueError) as error:
        # A report folder copied without it cannot redraw its runs: say which file is missing.
        reason = f"holds no readable {DRAWN_FILE}, the runs its figures draw ({error})"
        raise InputError("--render", str(folder), reason) from None


def _run(name: str, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> _Run:
    from afford.sim.scene import Scene

    ends = np.cumsum(arrays[f"{name}_ticks"])
    trajectories = np.split(arrays[f"{name}_trajectory"], ends[:-1]) if len(ends) else []
    steps = tuple(
        _Step(
            trajectory=trajectory,
            start_pose=arrays[f"{name}_start_pose"][k],
            end_pose=arrays[f"{name}_end_pose"][k],
            success=bool(arrays[f"{name}_success"][k]),
            kind=str(arrays[f"{name}_kind"][k]),
        )
        for k, trajectory in enumerate(trajectories)
    )
    goal = meta["goal"]
    return _Run(
        scene=Scene.from_dict(meta["scene"]),
        controller=meta["controller"],
        seed=meta["seed"],
        steps=steps,
        initial_objects=meta["initial_objects"],
        final_objects=meta["final_objects"],
        goal=None if goal is None else (goal[0], goal[1]),
        goal_reached=meta["goal_reached"],
    )


def figure_names(drawn: Mapping[str, Any]) -> list[str]:
    """The figures :func:`report` draws from ``results["drawn"]``, in the report's order."""
    names = ["passage.png"] + [f"{name}.png" for name, _ in ROOM_RUNS]
    if drawn["runs"][drawn["situations"]]["marks"]:
        names.append("situations.png")
    return names


def _figures(drawn: Mapping[str, Any], folder: Path) -> list[str]:
    from afford._files import atomic_savefig
    from afford.envs.plot import run_figure, runs_figure, situations_figure

    arrays = _load_drawn(folder)
    metas = drawn["runs"]
    passage = [_run(n, m, arrays) for n, m in metas.items() if n.startswith("passage-")]
    titles = [
        f"{r.controller}: goal {'reached' if r.goal_reached else 'not reached'}"
        f" ({len(r.steps)} steps)"
        for r in passage
    ]
    atomic_savefig(folder / "passage.png", runs_figure(passage, titles=titles), dpi=110)
    for name, paper_figure in ROOM_RUNS:
        run = _run(name, metas[name], arrays)
        title = f"{paper_figure}: {name}, room 0, {len(run.steps)} steps"
        figure = run_figure(run, marks=metas[name]["marks"], title=title)
        atomic_savefig(folder / f"{name}.png", figure, dpi=120)
    name = drawn["situations"]
    marks = metas[name]["marks"]
    if marks:
        kind, reason = arrays[f"{name}_kind"], arrays[f"{name}_reason"]
        rotate, considered = arrays[f"{name}_rotate_deg"], arrays[f"{name}_considered"]
        figure = situations_figure(
            list(arrays["situations"]),
            [tuple(bool(v) for v in considered[k]) for k in marks],
            [None if kind[k] == "recovery" else float(rotate[k]) for k in marks],
            titles=[f"({n}) step {k}: {kind[k]}, {reason[k]}" for n, k in enumerate(marks, 1)],
        )
        atomic_savefig(folder / "situations.png", figure, dpi=100)
    return figure_names(drawn)


def _start_markdown(start: Mapping[str, Any]) -> str:
    from afford.behaviours import BEHAVIOUR_NAMES

    def pct(values: Sequence[float]) -> str:
        return " | ".join(f"{100 * v:.0f} %" for v in values)

    return "\n".join(
        [
            "| at the rooms' start poses | " + " | ".join(BEHAVIOUR_NAMES) + " |",
            "|---|" + "---:|" * len(BEHAVIOUR_NAMES),
            f"| accuracy | {pct(start['accuracy'])} |",
            f"| afforded in physics | {pct(start['true_rate'])} |",
            f"| predicted afforded | {pct(start['predicted_rate'])} |",
        ]
    )


def _table(
    rows: Mapping[str, Mapping[str, Any]], controllers: Sequence[str], metrics: Sequence[Any]
) -> str:
    header = "| quantity (mean ± sd over rooms) | " + " | ".join(controllers) + " |"
    lines = [header, "|---|" + "---:|" * len(controllers)]
    for key, label, unit in metrics:
        cells = []
        for name in controllers:
            spread = rows[name]["per_room"][key]
            if spread["mean"] is None:
                cells.append("-")
            else:
                cells.append(f"{spread['mean']:.2f} ± {spread['std']:.2f}")
        lines.append(f"| {label}{f' ({unit})' if unit else ''} | " + " | ".join(cells) + " |")
    for key, label in (
        ("pooled_collisions_per_100m", "collisions"),
        ("pooled_move_failures_per_100m", "failed moves"),
        ("pooled_recovery_failures_per_100m", "failed recoveries"),
    ):
        pooled = [rows[name][key] for name in controllers]
        lines.append(
            f"| {label} per 100 m, pooled | "
            + " | ".join("-" if v is None else f"{v:.1f}" for v in pooled)
            + " |"
        )
    return "\n".join(lines)


def report(
    results: Mapping[str, Any],
    folder: Path,
    *,
    controllers: Sequence[str],
    metrics: Sequence[tuple[str, str, str]],
) -> tuple[str, list[str]]:
    """The report's Markdown body and its figures (written into ``folder``), from
    ``results.json``'s content and the folder's :data:`DRAWN_FILE` alone.

    Parameters
    ----------
    results : mapping
        ``results.json``'s content.
    folder : Path
        The report folder: :data:`DRAWN_FILE` is read from it, the figures written into it.
    controllers, metrics : sequence
        The table's columns and rows (``navigation.CONTROLLERS`` and ``METRICS``; passed in,
        as that module imports this one).

    Returns
    -------
    markdown : str
        The body of ``report.md``.
    figures : list of str
        The PNG files written (:func:`figure_names`).
    """
    from afford.experiments.navigation_goals import goal_table, passage_table

    sizes, start = results["sizes"], results["start_accuracy"]
    goals, accuracy = results["goals"], results["model_accuracy"]
    figures = _figures(results["drawn"], Path(folder))
    body = "\n".join(
        [
            "## Navigation in office rooms",
            "",
            f"{sizes['rooms']} office rooms (sampler `office`), {sizes['steps']} steps per "
            f"controller, the same rooms, start poses and scanner noise for all five. The model "
            f"is the `clutter` experiment's model ({sizes['episodes']} episodes, "
            f"{sizes['n_relevant']} features, C = "
            f"{sizes['C']:g}; mean 5-fold accuracy {100 * accuracy:.1f} %): "
            "it never met furniture. A collision is an executed motion that failed in physics; "
            "see docs/navigation.md for every definition and the controllers' rules.",
            "",
            _table(results["controllers"], controllers, metrics),
            "",
            "How well the model perceives in the rooms: its predictions at each room's start pose "
            "against each behaviour tried there in physics (the clutter scenes it learned from "
            "are objects on an open floor; a room has walls and furniture within range):",
            "",
            _start_markdown(start),
            "",
            f"Mean accuracy at the start poses: {100 * start['mean_accuracy']:.1f} % over "
            f"{start['rooms']} rooms, against {100 * accuracy:.1f} % "
            "cross-validated on clutter; "
            f"{start['false_afforded']} predictions of afforded where physics failed, "
            f"{start['missed']} of not afforded where it succeeded.",
            "",
            "The paper shows these runs as pictures and describes them (no numbers): the "
            "aggressive robot goes under the high table and between its legs, refuses the "
            "coffee table and the shelf, and errs once at a coat hanger; the cautious one "
            "refuses a single afforded behaviour between two blocked ones.",
            "",
            "### To a goal",
            "",
            f"In the first {sizes['goal_rooms']} rooms a goal drawn from the room's seed (a "
            f"floor cell where the robot fits, at least {goals['min_distance_m']:g} m from the "
            "start, reachable among the static things), at most "
            f"{sizes['goal_steps']} steps; reached within {goals['goal_radius_m']:g} m. SPL is "
            "success weighted by the shortest collision-free path over the path driven.",
            "",
            goal_table(goals["runs"])[0],
            "",
            "A passage that only balls block (a wall of fixed boxes with one 1 m gap, two balls "
            f"in it, the goal 1.8 m beyond; at most {sizes['passage_steps']} steps): the "
            "learned robots may push through, to the obstacle avoider a ball is a wall.",
            "",
            passage_table(results["passage"]["runs"])[0],
            "",
            "![the ball passage](passage.png)",
            "",
            "![aggressive](aggressive.png)",
            "",
            "![cautious](cautious.png)",
            "",
            "![situations](situations.png)" if "situations.png" in figures else "",
        ]
    )
    return body, figures
