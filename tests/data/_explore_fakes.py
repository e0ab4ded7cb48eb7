"""Deterministic stand-ins for the episode function, to test the store's mechanics quickly.

Module-level functions, so that they pickle to spawned workers. Each depends on
``(run.seed, index, run.params)`` only, like the real episode.
"""

from __future__ import annotations

import json
import os
import signal
import time

import numpy as np

from afford.data.records import EpisodeRecord, RunConfig, episode_seed

#: The configs a fake run records (stand-ins: the fake episodes read none of them).
CONFIGS = {
    "robot": {"mass": 1},
    "scanner": {"max_range_m": 8.0},
    "sim": {"dt": 0.005},
    "features": {"grid": 5},
}

IMAGE_SHAPE = (6, 10)
N_FEATURES = 12
N_EFFECTS = 3


def fake_episode(index: int, run: RunConfig) -> EpisodeRecord:
    """A cheap episode: random arrays from the episode seed."""
    seed = episode_seed(run.seed, index)
    rng = np.random.default_rng(seed)
    scale = float(run.params.get("scale", 1.0))
    fail_at = os.environ.get("AFFORD_FAKE_FAIL_AT")
    if fail_at is not None and int(fail_at) == index:
        raise RuntimeError("injected failure")
    return EpisodeRecord(
        index=index,
        episode_seed=seed,
        range_image=rng.uniform(0.3, 8.0, size=IMAGE_SHAPE).astype(np.float32),
        features=(scale * rng.normal(size=N_FEATURES)).astype(np.float32),
        outcomes=(rng.random(7) < 0.6).astype(np.int8),
        effects=rng.normal(size=(7, N_EFFECTS)).astype(np.float32),
        scene_json=json.dumps({"episode": index, "params": run.params}),
    )


fake_episode.effect_names = ["dx_m", "dy_m", "dyaw_deg"]


def slow_episode(index: int, run: RunConfig) -> EpisodeRecord:
    """:func:`fake_episode`, slowed down so that a run can be killed midway."""
    time.sleep(0.08)
    return fake_episode(index, run)


slow_episode.effect_names = fake_episode.effect_names


def swallowing_episode(index: int, run: RunConfig) -> EpisodeRecord:
    """:func:`fake_episode`, but episode 4 gets a Ctrl-C and swallows its KeyboardInterrupt.

    As Cython's module initialisation does when the signal lands in it.
    """
    if index == 4:
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass
    return fake_episode(index, run)


swallowing_episode.effect_names = fake_episode.effect_names


def run_fake(out, *, episodes: int = 6, block_size: int = 3, **kwargs):
    """``explore`` of the fake sampler at ``out``: seed 3, one worker, :func:`fake_episode`,
    :data:`CONFIGS`; ``kwargs`` override any of them."""
    from afford.data import explore

    options = dict(
        sampler="fake",
        episodes=episodes,
        seed=3,
        block_size=block_size,
        workers=1,
        episode_fn=fake_episode,
        **CONFIGS,
    )
    options.update(kwargs)
    return explore(out=out, **options)
