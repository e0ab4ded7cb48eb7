"""A learnable stand-in for the episode function, to test learn/evaluate end to end quickly.

Module level so that it pickles to workers. Outcome of behaviour ``b``: success when its own three
features sum above 1.2, plus noise; the other features are noise.
"""

from __future__ import annotations

import json

import numpy as np

from afford.data.records import EpisodeRecord, RunConfig, episode_seed

IMAGE_SHAPE = (6, 10)
N_FEATURES = 40
N_EFFECTS = 2


def learnable_episode(index: int, run: RunConfig) -> EpisodeRecord:
    seed = episode_seed(run.seed, index)
    rng = np.random.default_rng(seed)
    features = rng.random(N_FEATURES).astype(np.float32)
    score = features[:21].reshape(7, 3).sum(axis=1) + rng.normal(0.0, 0.2, 7)
    return EpisodeRecord(
        index=index,
        episode_seed=seed,
        range_image=rng.uniform(0.3, 8.0, size=IMAGE_SHAPE).astype(np.float32),
        features=features,
        outcomes=(score > 1.2).astype(np.int8),
        effects=rng.normal(size=(7, N_EFFECTS)).astype(np.float32),
        scene_json=json.dumps({"episode": index}),
    )


learnable_episode.effect_names = ["dx_m", "dyaw_deg"]
