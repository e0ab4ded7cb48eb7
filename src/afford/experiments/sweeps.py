"""Many hand-made scenes through the physics and the scanner, in parallel: the experiments' sweeps.

An experiment's ground truth is what the robot achieves in the physics (``run_behaviour`` in
the scene), never a geometric rule; its predictions come from the model on the scan of the same
scene. :func:`simulate_scenes` does both for a list of scenes: for each scene it builds the
world once, lets it settle, takes the scan (with the scanner's range noise, seeded per scene)
and computes its features, then runs the asked behaviours from the same start state.

Scenes are independent, so they are spread over worker processes in chunks (the local backend's
one-thread-per-process rule applies); the results do not depend on the number of workers.
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["SweepResult", "label_digest", "scene_seed", "simulate_scenes"]

#: Scenes per task: large enough that a worker's start-up and the transfers stay small beside
#: the physics (~50 ms a behaviour), small enough that the progress bar moves.
CHUNK = 8


@dataclasses.dataclass(frozen=True, kw_only=True)
class SweepResult:
    """What :func:`simulate_scenes` measured.

    Attributes
    ----------
    success : (n, 7) bool
        Outcome of each behaviour in each scene (False where not run: see ``ran``).
    ran : (7,) bool
        Which behaviours were run.
    reasons : list of n lists of 7 str
        Why each behaviour ended as it did (``""`` where not run).
    features : (n, F) float32 or None
        The features of each scene's scan (None when no scans were asked for).
    """

    success: np.ndarray
    ran: np.ndarray
    reasons: list[list[str]]
    features: np.ndarray | None

    def arrays(self) -> dict[str, np.ndarray]:
        """The result as arrays (for a cache file)."""
        out = {
            "success": self.success,
            "ran": self.ran,
            "reasons": np.array(self.reasons, dtype="U16").reshape(self.success.shape),
        }
        if self.features is not None:
            out["features"] = self.features
        return out

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> SweepResult:
        """The inverse of :meth:`arrays`."""
        features = arrays.get("features")
        return cls(
            success=np.asarray(arrays["success"], dtype=bool),
            ran=np.asarray(arrays["ran"], dtype=bool),
            reasons=[[str(r) for r in row] for row in np.asarray(arrays["reasons"])],
            features=None if features is None else np.asarray(features, dtype=np.float32),
        )


def label_digest(label: str) -> int:
    """A stable 32-bit number of a text label (SHA-256's first 4 bytes): a spawn key."""
    return int.from_bytes(hashlib.sha256(label.encode("utf-8")).digest()[:4], "little")


def scene_seed(seed: int, label: str, index: int) -> int:
    """The seed of scene ``index`` of the sweep ``label`` in a run with seed ``seed``.

    Derived from the three alone (a stable digest of the label), so a sweep's scans are the
    same whatever the workers and the order.
    """
    sequence = np.random.SeedSequence(int(seed), spawn_key=(label_digest(label), int(index)))
    return int(sequence.generate_state(1, np.uint64)[0])


def _chunk(task: tuple[list[dict], list[int], dict | None, tuple[int, ...], bool]) -> list[Any]:
    """Simulate a chunk of scenes (as JSON dicts, so the task pickles cheaply).

    Run in this process it changes no thread settings: capping numba's threads here would stop
    a later parallel ReliefF in the same process from using its own.
    """
    from afford.config import from_dict
    from afford.geometry import ScannerSpec, downscale
    from afford.perception import extract_features
    from afford.sim.execution import run_behaviour
    from afford.sim.robot import RobotSpec
    from afford.sim.scanner import add_noise, cast_rays
    from afford.sim.scene import Scene
    from afford.sim.world import World

    scenes, seeds, robot_dict, behaviours, scan = task
    robot = from_dict(RobotSpec, robot_dict) if robot_dict is not None else RobotSpec()
    scanner = ScannerSpec()
    rows = []
    for scene_dict, seed in zip(scenes, seeds, strict=True):
        scene = Scene.from_dict(scene_dict)
        world = World(scene, robot=robot)
        world.settle()
        features = None
        if scan:
            rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
            image = downscale(add_noise(cast_rays(world, scanner), scanner, rng), scanner)
            features = np.asarray(extract_features(image), dtype=np.float32)
        outcomes = {}
        for index in behaviours:
            result = run_behaviour(world, index)
            outcomes[index] = (bool(result.success), result.reason)
        rows.append((outcomes, features))
    return rows


def simulate_scenes(
    scenes: Sequence[Any],
    *,
    seed: int,
    label: str,
    behaviours: Sequence[int] = tuple(range(7)),
    robot: Any = None,
    scan: bool = True,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SweepResult:
    """Run ``behaviours`` in each scene under physics, and scan it.

    Parameters
    ----------
    scenes : sequence of afford.sim.scene.Scene
    seed : int
        The run's seed: scene ``k``'s range noise comes from ``scene_seed(seed, label, k)``.
    label : str
        The sweep's name (part of the noise seeds).
    behaviours : sequence of int
        Which of the seven behaviours to run in every scene.
    robot : RobotSpec, optional
        The body (the default robot if omitted).
    scan : bool
        Also scan each scene and compute its 3900 features.
    workers : int, optional
        Processes (default: the cores this process may run on; 1: in this process).
    progress : callable, optional
        ``progress(done, total)`` in scenes.

    Returns
    -------
    SweepResult
    """
    from afford.config import to_dict

    behaviours = tuple(int(b) for b in behaviours)
    n = len(scenes)
    dicts = [s.to_dict() for s in scenes]
    seeds = [scene_seed(seed, label, k) for k in range(n)]
    robot_dict = None if robot is None else to_dict(robot)
    tasks = [
        (dicts[i : i + CHUNK], seeds[i : i + CHUNK], robot_dict, behaviours, scan)
        for i in range(0, n, CHUNK)
    ]
    if workers is None:
        from afford._system import available_cores

        workers = available_cores()
    workers = max(1, min(int(workers), len(tasks) or 1))
    say = progress or (lambda done, total: None)
    rows: list[Any] = []
    say(0, n)
    if workers == 1:
        for task in tasks:
            rows.extend(_chunk(task))
            say(len(rows), n)
    else:
        from afford.data.warm import warm_pool

        # Kept warm for the next sweep: an experiment's sweeps are many and short.
        with warm_pool(workers) as pool:
            for chunk in pool.map(_chunk, tasks):
                rows.extend(chunk)
                say(len(rows), n)
    success = np.zeros((n, 7), dtype=bool)
    reasons = [[""] * 7 for _ in range(n)]
    ran = np.zeros(7, dtype=bool)
    ran[list(behaviours)] = True
    features = []
    for k, (outcomes, feats) in enumerate(rows):
        for index, (ok, reason) in outcomes.items():
            success[k, index] = ok
            reasons[k][index] = reason
        features.append(feats)
    stacked = None
    if scan:
        stacked = np.stack(features) if n else np.zeros((0, 3900), np.float32)
    return SweepResult(success=success, ran=ran, reasons=reasons, features=stacked)
