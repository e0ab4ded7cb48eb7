"""``afford demo``: the main job at small scale, with pictures.

Samples a few clutter scenes, scans each, runs the seven behaviours under physics and writes a
report folder: the scene from above with the seven paths coloured by outcome, the range image,
and a Markdown summary. (When the learning parts are installed it grows into the whole loop:
see :func:`run_demo`.)
"""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path
from typing import Any

from afford import versions
from afford._files import atomic_write_json, atomic_write_text
from afford.config import to_dict
from afford.errors import InputError


@dataclasses.dataclass(frozen=True, kw_only=True)
class DemoConfig:
    """What the demo does.

    Parameters
    ----------
    n_scenes : int
        Scenes sampled, simulated and drawn.
    seed : int
        The one seed everything is derived from.
    sampler : str
        Scene sampler (``clutter`` by default).
    """

    n_scenes: int = 3
    seed: int = 0
    sampler: str = "clutter"

    def __post_init__(self) -> None:
        if isinstance(self.n_scenes, bool) or not isinstance(self.n_scenes, int) \
                or self.n_scenes < 1:
            raise InputError("--scenes", self.n_scenes, "must be a positive integer")


def run_demo(out: str | os.PathLike, *, config: DemoConfig | None = None,
             overwrite: bool = False, progress: Any = None) -> dict[str, Any]:
    """Run the demo and write its report folder ``out``.

    Parameters
    ----------
    out : path
        Report folder to create (refused if it exists, unless ``overwrite``).
    config : DemoConfig
    progress : callable, optional
        ``progress(done, total, message)`` is called as work advances (the CLI draws a bar).

    Returns
    -------
    dict
        Summary: per scene, the outcomes; paths of the files written.
    """
    import numpy as np

    from afford.sim.commands import episode_summary, save_outcome_view, save_range_view
    from afford.sim.episode import run_episode
    from afford.sim.samplers import sample_scene
    from afford.sim.scene import save_scene

    config = config or DemoConfig()
    out = Path(out)
    if out.exists() and not overwrite:
        raise InputError("--out", str(out), "exists; pass --overwrite to replace it")
    if not out.parent.is_dir():
        raise InputError("--out", str(out), "its folder does not exist")
    out.mkdir(exist_ok=True)
    from afford.geometry import ScannerSpec

    scanner = ScannerSpec()
    started = time.perf_counter()
    scenes = []
    lines = ["# afford demo", "",
             f"{config.n_scenes} `{config.sampler}` scenes (seed {config.seed}); in each the "
             "robot scans, then tries its seven move behaviours (rotate -60..+60 deg, then "
             "drive 0.70 m) from the same start. Outcomes come from the physics alone.", ""]
    for k in range(config.n_scenes):
        if progress:
            progress(k, config.n_scenes, f"scene {k}")
        episode_seed = int(np.random.SeedSequence(config.seed, spawn_key=(k,))
                           .generate_state(1, np.uint64)[0])
        scene = sample_scene(config.sampler, seed=episode_seed)
        result = run_episode(scene, seed=episode_seed)
        stem = f"scene{k:02d}"
        save_scene(scene, out / f"{stem}.json", overwrite=True)
        save_outcome_view(scene, result, out / f"{stem}_outcomes.png")
        save_range_view(result.range_image, out / f"{stem}_range.png", scanner,
                        title=f"scene {k}: range image (m)")
        summary = episode_summary(scene, result, episode_seed)
        scenes.append(summary)
        marks = " ".join("✓" if b["success"] else "✗" for b in summary["behaviours"])
        lines += [f"## Scene {k} ({summary['n_objects']} objects)", "",
                  f"Behaviours 0..6 (right to left): {marks}", "",
                  f"![outcomes]({stem}_outcomes.png) ![range image]({stem}_range.png)", ""]
    if progress:
        progress(config.n_scenes, config.n_scenes, "done")
    wall = time.perf_counter() - started
    lines += ["", f"Wall time: {wall:.1f} s. Versions: " + ", ".join(
        f"{k} {v}" for k, v in versions().items()), ""]
    atomic_write_text(out / "README.md", "\n".join(lines))
    report = {"out": str(out), "config": to_dict(config), "scenes": scenes,
              "wall_s": wall, "versions": versions()}
    atomic_write_json(out / "summary.json", report)
    return report
