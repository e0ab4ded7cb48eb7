"""afford.data: the interaction repository (paper 4.2, Algorithm 1) on disk.

* :func:`explore` (module :mod:`afford.data.exploration`) runs the exploration phase into a
  zarr v3 dataset, in parallel (a local process pool or Ray), resumable and exactly
  reproducible;
* :func:`open_dataset` reads one back (arrays, scenes, metadata); the format and its reader
  belong to :mod:`afford.io.datasets`, re-exported here;
* :func:`summarise_dataset` (module :mod:`afford.data.summary`) summarises one;
  :func:`afford.data.plot.dataset_figure` draws a few of its episodes.

Modules: ``records`` (run config, episode seed and record, one episode), ``runs`` (making a run
config, resume checks), ``exploration``, ``active``, ``scoring`` and ``selection`` (``--strategy
active``: rounds, each round's model, the episodes kept from its pool), ``backends``, ``store``
(the writer), ``durable`` (fsync), ``interrupts`` (Ctrl-C), ``summary``, ``plot``. See
``docs/dataset.md`` and ``docs/exploration.md``.
"""

from afford.data.exploration import explore
from afford.data.interrupts import ExplorationInterrupted
from afford.data.records import EpisodeRecord, RunConfig, episode_seed, explore_episode
from afford.data.summary import summarise_dataset
from afford.io.datasets import Dataset, open_dataset

__all__ = [
    "Dataset",
    "EpisodeRecord",
    "ExplorationInterrupted",
    "RunConfig",
    "episode_seed",
    "explore",
    "explore_episode",
    "open_dataset",
    "summarise_dataset",
]
