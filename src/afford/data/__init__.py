"""afford.data: the interaction repository (paper 4.2, Algorithm 1) on disk.

* :func:`explore` runs the exploration phase into a zarr v3 dataset, in parallel (a local
  process pool or Ray), resumable and exactly reproducible;
* :func:`open_dataset` reads one back (arrays, scenes, metadata);
* :func:`info` summarises one.

See ``docs/dataset.md`` for the layout.
"""

from afford.data.dataset import Dataset, open_dataset
from afford.data.episode import EpisodeRecord, RunConfig, episode_seed, explore_episode
from afford.data.explore import explore
from afford.data.info import info

__all__ = [
    "Dataset",
    "EpisodeRecord",
    "RunConfig",
    "episode_seed",
    "explore",
    "explore_episode",
    "info",
    "open_dataset",
]
