"""One episode of Algorithm 1: build the world, scan, then try each of the seven behaviours.

Every behaviour starts from the same settled state of robot and objects; the scan is taken from
that state. All randomness (here: the range noise) comes from the episode's seed.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from afford.geometry import ScannerSpec, downscale
from afford.sim.execution import EFFECT_NAMES, N_BEHAVIOURS, BehaviourResult, run_behaviour
from afford.sim.robot import RobotSpec
from afford.sim.scanner import add_noise, cast_rays
from afford.sim.world import SimConfig, World

__all__ = [
    "EFFECT_NAMES",
    "EpisodeResult",
    "EpisodeStart",
    "SimConfig",
    "finish_episode",
    "run_episode",
    "start_episode",
]


@dataclasses.dataclass(frozen=True)
class EpisodeResult:
    """What one episode recorded.

    Attributes
    ----------
    range_image : ndarray, shape scanner.image_shape (360, 360), float32
        The scan taken before acting (metres; ``max_range_m`` = no return).
    success : ndarray, shape (7,), bool
        Outcome of each behaviour.
    effects : ndarray, shape (7, len(EFFECT_NAMES)), float32
        Effect of each behaviour (see :data:`afford.sim.execution.EFFECT_NAMES`).
    behaviours : tuple of BehaviourResult
        The full results, with reasons and trajectories.
    raw_scan : ndarray or None
        The raw 720 x 720 scan, if asked for.
    """

    range_image: np.ndarray
    success: np.ndarray
    effects: np.ndarray
    behaviours: tuple[BehaviourResult, ...]
    raw_scan: np.ndarray | None = None

    @property
    def reasons(self) -> tuple[str, ...]:
        """Why each behaviour ended as it did."""
        return tuple(b.reason for b in self.behaviours)


@dataclasses.dataclass(frozen=True, eq=False)
class EpisodeStart:
    """The first half of an episode: the settled world and the scan taken in it.

    :func:`finish_episode` runs the behaviours from it; the two together are
    :func:`run_episode`. Active exploration scans many candidate scenes this way and finishes
    only the ones it chooses (``afford.data.active``), with the very world and scan an
    uninterrupted :func:`run_episode` would have used.

    Attributes
    ----------
    world : World
        Settled: its start state is the one every behaviour starts from.
    range_image : ndarray, shape scanner.image_shape (360, 360), float32
        The scan (metres; ``max_range_m`` = no return).
    raw_scan : ndarray
        The raw scan before down-scaling (720 x 720 for the KURT3D; the image itself for a
        lidar or a depth camera).
    """

    world: World
    range_image: np.ndarray
    raw_scan: np.ndarray


def start_episode(
    scene: Any,
    *,
    seed: int,
    robot: RobotSpec | None = None,
    scanner: ScannerSpec | None = None,
    sim: SimConfig | None = None,
) -> EpisodeStart:
    """Build and settle the world of ``scene`` and scan it: an episode up to its behaviours.

    Parameters are :func:`run_episode`'s. The scan is the whole of the episode's randomness
    (its range noise, from ``seed``); the behaviours draw none, so an episode finished later
    (:func:`finish_episode`) is the same as one run straight through.
    """
    scanner = scanner or ScannerSpec()
    world = World(scene, robot=robot, sim=sim)
    world.settle()
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    if isinstance(scanner, ScannerSpec):
        raw = add_noise(cast_rays(world, scanner), scanner, rng)
        image = downscale(raw, scanner)
    else:
        # A lidar or a depth camera: its own rays, the robot's body never among its returns.
        from afford.sim.sensor_rays import scan_sensor

        image = scan_sensor(world, scanner, rng)
        raw = image
    return EpisodeStart(world=world, range_image=image, raw_scan=raw)


def finish_episode(
    start: EpisodeStart,
    *,
    behaviours: tuple[int, ...] | None = None,
    keep_raw: bool = False,
) -> EpisodeResult:
    """Run the behaviours of an episode begun with :func:`start_episode`.

    Each behaviour starts from the world's settled start state (the scan never moves it), so
    the result equals :func:`run_episode`'s for the same scene and seed.

    Parameters
    ----------
    start : EpisodeStart
    behaviours, keep_raw
        As in :func:`run_episode`.
    """
    which = tuple(range(N_BEHAVIOURS)) if behaviours is None else tuple(behaviours)
    success = np.zeros(N_BEHAVIOURS, dtype=bool)
    effects = np.full((N_BEHAVIOURS, len(EFFECT_NAMES)), np.nan, dtype=np.float32)
    results = []
    for index in which:
        result = run_behaviour(start.world, index)
        success[index] = result.success
        effects[index] = result.effect
        results.append(result)
    return EpisodeResult(
        range_image=start.range_image,
        success=success,
        effects=effects,
        behaviours=tuple(results),
        raw_scan=start.raw_scan.astype(np.float32) if keep_raw else None,
    )


def run_episode(
    scene: Any,
    *,
    seed: int,
    robot: RobotSpec | None = None,
    scanner: ScannerSpec | None = None,
    sim: SimConfig | None = None,
    behaviours: tuple[int, ...] | None = None,
    keep_raw: bool = False,
) -> EpisodeResult:
    """Run one episode in ``scene``: :func:`start_episode`, then :func:`finish_episode`.

    Parameters
    ----------
    scene : afford.sim.scene.Scene
    seed : int
        Seeds the range noise (the physics is deterministic).
    robot, scanner, sim : optional
        Specs; the paper's defaults when omitted. ``scanner`` is any sensor of
        :mod:`afford.sensors` (the KURT3D's ``ScannerSpec`` by default).
    behaviours : tuple of int, optional
        Which behaviours to run (all seven by default); the others are recorded as failures
        with NaN effects.
    keep_raw : bool
        Also return the raw 720 x 720 scan.
    """
    start = start_episode(scene, seed=seed, robot=robot, scanner=scanner, sim=sim)
    return finish_episode(start, behaviours=behaviours, keep_raw=keep_raw)
