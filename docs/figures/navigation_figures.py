"""Two pictures of docs/navigation.md ("Office rooms: afford as it is now"): failed moves over
the run with and without learning while driving, and the passage that only balls block.

Run from the repository root after the runs of that section (its commands write
``runs/<controller>-<seed>`` and ``runs/<controller>-online-<seed>``, each with ``--json``
output saved beside it as ``.json``)::

    python docs/figures/navigation_figures.py RUNS

It writes ``docs/figures/navigation-learning.png`` (the rooms pooled window by window: all
failed moves over all distance) and ``docs/figures/ball-passage-rooms.png`` (the three
controllers driving to the goal behind the ball passage with the ``rooms-svm`` model, 25 steps;
their outcomes are printed), atomically.
"""

from __future__ import annotations

import glob
import json
import sys
from pathlib import Path
from typing import Any

from afford._files import atomic_savefig
from afford.envs.metrics import per_100m
from afford.envs.plot import curve_figure, runs_figure
from afford.experiments.navigation_goals import GOAL_CONTROLLERS, ball_passage, run_goal
from afford.io.pretrained import model_path

OUT = Path(__file__).resolve().parent


def pooled(paths: list[str]) -> dict[str, Any]:
    """One summary whose ``failure_curve`` pools the runs window by window."""
    runs = [json.loads(Path(p).read_text()) for p in paths]
    if not runs:
        raise SystemExit(f"no runs: {paths}")
    curve = []
    for w in range(max(len(r["failure_curve"]) for r in runs)):
        windows = [r["failure_curve"][w] for r in runs if len(r["failure_curve"]) > w]
        distance = sum(x["distance_m"] for x in windows)
        failed = sum(x["move_failures"] for x in windows)
        curve.append(
            {
                "last_step": windows[0]["last_step"],
                "move_failures_per_100m": per_100m(failed, distance),
            }
        )
    return {"failure_curve": curve}


def main(runs_dir: str) -> None:
    def runs(pattern: str) -> list[str]:
        return sorted(glob.glob(str(Path(runs_dir) / pattern)))

    summaries = [
        pooled(runs("aggressive-[0-9]*.json")),
        pooled(runs("aggressive-online-*.json")),
        pooled(runs("cautious-[0-9]*.json")),
        pooled(runs("cautious-online-*.json")),
    ]
    labels = [
        "aggressive (rooms)",
        "aggressive, --learn-online (rooms-svm)",
        "cautious (rooms)",
        "cautious, --learn-online (rooms-svm)",
    ]
    figure = curve_figure(summaries, labels=labels)
    figure.axes[0].set_title(
        f"office rooms pooled ({len(runs('aggressive-[0-9]*.json'))})", fontsize=9
    )
    atomic_savefig(OUT / "navigation-learning.png", figure, dpi=110)
    model = str(model_path("rooms-svm"))
    goals = [run_goal((0, 0, name, model, 25, ball_passage(), True)) for name in GOAL_CONTROLLERS]
    for run in goals:
        print(
            run["controller"],
            "goal reached:",
            run["goal_reached"],
            "steps:",
            run["steps"],
            "spl:",
            run["spl"],
            "pushed:",
            run["pushed_objects"],
        )
    titles = [
        f"{r['controller']}: goal {'reached' if r['goal_reached'] else 'not reached'} "
        f"({r['steps']} steps)"
        for r in goals
    ]
    atomic_savefig(
        OUT / "ball-passage-rooms.png",
        runs_figure([r["run"] for r in goals], titles=titles),
        dpi=100,
    )


if __name__ == "__main__":
    main(sys.argv[1])
