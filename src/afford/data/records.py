"""What an exploration run is made of: its configuration, its episodes' seeds and records.

:class:`RunConfig` is everything the episodes depend on, :func:`episode_seed` the seed of
episode ``k``, :class:`EpisodeRecord` what one episode stores, and :func:`explore_episode` runs
one episode (Algorithm 1, lines 2-9). Episode ``k`` of a run depends on the run's configuration
and on ``k`` alone (never on which worker runs it, nor in what order), so a dataset is the same
whatever the backend, the number of workers and the interruptions.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from typing import Any

import numpy as np

from afford.errors import InputError
from afford.io.datasets import config_objects
from afford.jsondata import json_ready

#: How the per-episode seed is derived, recorded in every dataset's attributes.
EPISODE_SEED_RULE = (
    "numpy.random.SeedSequence(seed, spawn_key=(k,)).generate_state(1, numpy.uint64)[0]"
)


def episode_seed(seed: int, index: int) -> int:
    """The seed of episode ``index`` of a run with global seed ``seed``.

    It is derived from ``(seed, index)`` only (:data:`EPISODE_SEED_RULE`): the scene is sampled
    from it and the episode (scanner noise, physics) is run with it.

    Parameters
    ----------
    seed : int
        The run's global seed, >= 0.
    index : int
        The episode index, >= 0.

    Returns
    -------
    int
        A seed in ``[0, 2**64)``.
    """
    sequence = np.random.SeedSequence(seed, spawn_key=(index,))
    return int(sequence.generate_state(1, np.uint64)[0])


@dataclasses.dataclass(frozen=True, kw_only=True)
class RunConfig:
    """Everything that determines the episodes of an exploration run.

    The configs are kept as plain JSON dicts (``afford.config.to_dict`` of the dataclasses) so
    that the run config pickles cheaply to workers and compares exactly with a stored dataset's
    attributes on resume.

    Parameters
    ----------
    sampler : str
        Scene sampler name (``afford.sim.samplers.SAMPLERS``).
    params : dict
        Sampler parameters.
    seed : int
        Global seed, >= 0.
    n_episodes : int
        Episodes in the run, >= 1.
    block_size : int
        Episodes per block: the unit of work of a worker and the chunk length along episodes.
    robot, scanner, sim, features : dict
        ``RobotSpec``, ``ScannerSpec``, ``SimConfig`` and ``FeatureConfig`` as dicts.
    exploration : dict or None
        None: random exploration (Algorithm 1). Otherwise the strategy's settings, as the
        dataset's ``exploration`` attribute holds them (``afford.data.active``); they are then
        part of :meth:`identity`.
    """

    sampler: str
    params: dict[str, Any] = dataclasses.field(default_factory=dict)
    seed: int
    n_episodes: int
    block_size: int = 16
    robot: dict[str, Any] = dataclasses.field(default_factory=dict)
    scanner: dict[str, Any] = dataclasses.field(default_factory=dict)
    sim: dict[str, Any] = dataclasses.field(default_factory=dict)
    features: dict[str, Any] = dataclasses.field(default_factory=dict)
    exploration: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.sampler, str) or not self.sampler:
            raise InputError("--sampler", self.sampler, "must be a non-empty name")
        for name, field in (
            ("seed", "--seed"),
            ("n_episodes", "--episodes"),
            ("block_size", "--block-size"),
        ):
            value = getattr(self, name)
            low = 0 if name == "seed" else 1
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
                raise InputError(field, value, f"must be an integer >= {low}")
            object.__setattr__(self, name, int(value))
        # Plain JSON (tuples as lists, NumPy scalars as numbers), as the dataset's attributes
        # will hold them: a resume then compares like with like.
        for name in ("params", "robot", "scanner", "sim", "features"):
            where = "feature_config" if name == "features" else name
            plain = json_ready(getattr(self, name), where=where, allow_nan=False)
            if not isinstance(plain, dict):
                raise InputError(where, getattr(self, name), "must be a dict")
            object.__setattr__(self, name, plain)
        if self.exploration is not None:
            plain = json_ready(self.exploration, where="exploration", allow_nan=False)
            if not isinstance(plain, dict):
                raise InputError("exploration", self.exploration, "must be a dict")
            object.__setattr__(self, "exploration", plain)

    @property
    def n_blocks(self) -> int:
        """Number of blocks (the last one may be shorter)."""
        return math.ceil(self.n_episodes / self.block_size)

    def block_range(self, block: int) -> range:
        """Episode indices of ``block``."""
        if not 0 <= block < self.n_blocks:
            raise IndexError(f"block {block} out of range 0..{self.n_blocks - 1}")
        start = block * self.block_size
        return range(start, min(start + self.block_size, self.n_episodes))

    def identity(self) -> dict[str, Any]:
        """What the episodes' data depend on (the block size does not change the data).

        A random run's identity is what it was before strategies existed, so its
        ``dataset_id`` is unchanged; an active run's adds its ``exploration`` settings.
        """
        identity = {
            "sampler": self.sampler,
            "params": self.params,
            "seed": self.seed,
            "n_episodes": self.n_episodes,
            "robot": self.robot,
            "scanner": self.scanner,
            "sim": self.sim,
            "feature_config": self.features,
        }
        if self.exploration is not None:
            identity["exploration"] = self.exploration
        return identity


@dataclasses.dataclass(frozen=True, kw_only=True)
class EpisodeRecord:
    """What one episode puts into the repository: the percept and the seven results.

    Attributes
    ----------
    index : int
        Episode index ``k``.
    episode_seed : int
        Its seed (:func:`episode_seed`).
    range_image : ndarray, shape (rows, cols), float32
        The processed range image in metres (360 x 360 by default).
    features : ndarray, shape (n_features,), float32
        The feature vector ``f_k`` (3900 by default).
    outcomes : ndarray, shape (n_behaviours,), int8
        1 where behaviour ``b^i`` succeeded (traversable), 0 where it failed.
    effects : ndarray, shape (n_behaviours, n_effects), float32
        What each behaviour achieved (``afford.sim.episode.EFFECT_NAMES``).
    scene_json : str
        The scene, as ``Scene.to_json()``, so that the episode can be rebuilt and re-run.
    extras : dict
        Per-episode values of a strategy's own arrays, by array path (active exploration's
        ``active/candidate`` and ``active/uncertainty``); empty for random exploration.
    """

    index: int
    episode_seed: int
    range_image: np.ndarray
    features: np.ndarray
    outcomes: np.ndarray
    effects: np.ndarray
    scene_json: str
    extras: dict[str, Any] = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True, eq=False)
class ScannedScene:
    """A scene sampled from a seed, its world settled and scanned, its features computed: an
    episode before its behaviours (:func:`scan_scene`, :func:`finish_scanned`).

    Attributes
    ----------
    seed : int
        The seed the scene was sampled and scanned with (the episode's seed).
    scene : afford.sim.scene.Scene
    start : afford.sim.episode.EpisodeStart
        The settled world and its range image.
    features : ndarray, shape (n_features,), float32
    """

    seed: int
    scene: Any
    start: Any
    features: np.ndarray


@functools.lru_cache(maxsize=8)
def _configs(robot: str, scanner: str, sim: str, features: str) -> tuple[Any, Any, Any, Any]:
    """Config objects from their JSON texts, built once per process."""
    return config_objects(*(json.loads(text) for text in (robot, scanner, sim, features)))


def run_configs(run: RunConfig) -> tuple[Any, Any, Any, Any]:
    """The run's ``(RobotSpec, ScannerSpec, SimConfig, FeatureConfig)`` objects."""
    return _configs(
        *(json.dumps(d, sort_keys=True) for d in (run.robot, run.scanner, run.sim, run.features))
    )


def scan_scene(seed: int, run: RunConfig) -> ScannedScene:
    """Sample the scene of ``seed``, settle and scan it, compute its features (Algorithm 1,
    lines 2-4): all an episode does before its behaviours, with the run's configs.

    Parameters
    ----------
    seed : int
        An episode seed (:func:`episode_seed`, or an active run's candidate seed).
    run : RunConfig

    Returns
    -------
    ScannedScene
    """
    from afford.perception import extract_features
    from afford.sim.episode import start_episode
    from afford.sim.samplers import sample_scene

    robot, scanner, sim, feature_config = run_configs(run)
    scene = sample_scene(run.sampler, seed=seed, params=run.params)
    start = start_episode(scene, seed=seed, robot=robot, scanner=scanner, sim=sim)
    image = np.asarray(start.range_image, dtype=np.float32)
    features = extract_features(image, feature_config=feature_config, scanner=scanner)
    return ScannedScene(
        seed=int(seed),
        scene=scene,
        start=start,
        features=np.asarray(features, dtype=np.float32),
    )


def finish_scanned(
    index: int, scanned: ScannedScene, extras: dict[str, Any] | None = None
) -> EpisodeRecord:
    """Run the seven behaviours of a scanned scene (Algorithm 1, lines 5-9): episode ``index``.

    Each starts from the settled state the scan was taken in; the record is the one
    :func:`explore_episode` makes of the same seed.
    """
    from afford.sim.episode import finish_episode

    result = finish_episode(scanned.start)
    return EpisodeRecord(
        index=index,
        episode_seed=scanned.seed,
        range_image=np.asarray(result.range_image, dtype=np.float32),
        features=scanned.features,
        outcomes=np.asarray(result.success, dtype=bool).astype(np.int8),
        effects=np.asarray(result.effects, dtype=np.float32),
        scene_json=scanned.scene.to_json(),
        extras=dict(extras or {}),
    )


def explore_episode(index: int, run: RunConfig) -> EpisodeRecord:
    """Run episode ``index`` of ``run``: sample a scene, scan, compute features, try 7 behaviours.

    Algorithm 1, lines 2-9: the robot is put in a random environment (from the episode's own
    seed), makes a 3D scan, computes ``f_k``, then performs each behaviour from the same start
    state (the world is reset between behaviours by the simulator) and records its result.
    The episodes of a random run, and of an active run's first round; a later round's episode
    is the same of its own (candidate) seed, ``ds.episode_seed[k]``.

    Parameters
    ----------
    index : int
        Episode index, ``0 <= index < run.n_episodes``.
    run : RunConfig

    Returns
    -------
    EpisodeRecord
    """
    if not 0 <= index < run.n_episodes:
        raise IndexError(f"episode {index} out of range 0..{run.n_episodes - 1}")
    return finish_scanned(index, scan_scene(episode_seed(run.seed, index), run))
