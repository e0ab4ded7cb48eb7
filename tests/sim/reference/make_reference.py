"""Write the behaviour reference set: 40 scenes (8 per sampler) x 7 behaviours = 280 behaviours.

Run once with afford 0.2.0 (``python tests/sim/reference/make_reference.py``); the test
``test_reference.py`` replays it and requires outcomes, reasons, effects, trajectories and the
range image to be bit-identical. The scenes are stored as JSON, so the replay depends on the
world, the scanner and the behaviours, not on the samplers (which are checked separately).
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

from afford.sim.episode import run_episode
from afford.sim.samplers import sample_scene

SAMPLERS = ("clutter", "hanging", "ramp", "gap", "furniture")
SCENES_PER_SAMPLER = 8
HERE = Path(__file__).parent


def digest(array: np.ndarray) -> str:
    """sha256 of an array's bytes (C order, its own dtype)."""
    return hashlib.sha256(np.ascontiguousarray(array).tobytes()).hexdigest()


def record(scene_dict: dict, seed: int) -> dict:
    from afford.sim.scene import Scene

    episode = run_episode(Scene.from_dict(scene_dict), seed=seed)
    return {
        "seed": seed,
        "scene": scene_dict,
        "success": [bool(s) for s in episode.success],
        "reasons": list(episode.reasons),
        "effects": [[float(v) for v in b.effect] for b in episode.behaviours],
        "trajectory_sha256": [digest(b.trajectory) for b in episode.behaviours],
        "trajectory_shape": [list(b.trajectory.shape) for b in episode.behaviours],
        "range_image_sha256": digest(episode.range_image),
    }


def main() -> None:
    import afford

    cases = []
    for sampler in SAMPLERS:
        for k in range(SCENES_PER_SAMPLER):
            seed = 1000 + k
            scene = sample_scene(sampler, seed=seed)
            cases.append({"sampler": sampler, **record(scene.to_dict(), seed)})
    out = {"afford": afford.__version__, "versions": afford.versions(), "cases": cases}
    (HERE / "behaviours_v020.json").write_text(json.dumps(out, indent=1) + "\n")
    print(f"{sum(len(c['success']) for c in cases)} behaviours", file=sys.stderr)


if __name__ == "__main__":
    main()
